//! Variance schedules and the keyed Gaussian source shared by the generators.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::{Pcg32, Pcg64};

use crate::FractalError;

/// How the spread of a midpoint's displacement shrinks as the subdivision goes deeper.
///
/// Every midpoint generator here places a new point at the mean of the points it splits
/// (its "parents") and adds a Gaussian of standard deviation `sigma * r^h * c`, where `r`
/// is the distance from the new point to its parents, measured in units of the whole
/// domain's side, and `c` is the schedule's constant:
///
/// * [`Schedule::Paper`]: `c = 1`. In 1-D the first midpoint (`r = 1/2`) gets `2^-h sigma`
///   and every further level multiplies the spread by `2^-h`, which is the paper's printed
///   algorithm read with `sigma` as a standard deviation; for terrain it is the paper's
///   variance `(l/2)^(2h)` for an edge of length `l`.
/// * [`Schedule::Exact`]: `c = sqrt(1 - 2^(2h-2))` (Saupe's schedule). It is the
///   conditional standard deviation of fBm's midpoint given its two ends, so in 1-D every
///   increment over one level-`n` cell has variance exactly `sigma^2 2^(-2nh)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Schedule {
    /// The paper's reading: spread `sigma r^h`.
    Paper,
    /// Saupe's exact-increment schedule: spread `sigma r^h sqrt(1 - 2^(2h-2))`.
    #[default]
    Exact,
}

impl Schedule {
    /// The schedule's constant `c` for Hurst exponent `h`.
    pub fn factor(self, h: f64) -> f64 {
        match self {
            Schedule::Paper => 1.0,
            Schedule::Exact => (1.0 - 2f64.powf(2.0 * h - 2.0)).sqrt(),
        }
    }

    /// Standard deviation of the displacement of a point at distance `r` from its parents.
    pub fn spread(self, sigma: f64, h: f64, r: f64) -> f64 {
        sigma * r.powf(h) * self.factor(h)
    }

    /// Standard deviation of the independent end values (1-D) or corners (2-D, terrain)
    /// that the subdivision starts from: `sigma` for the paper (its `N(0, sigma)`), and
    /// `sigma / sqrt 2` for the exact schedule, so that the difference of two ends has
    /// variance `sigma^2`, as fBm's increment over the whole domain's side must.
    pub fn end_spread(self, sigma: f64) -> f64 {
        match self {
            Schedule::Paper => sigma,
            Schedule::Exact => sigma * std::f64::consts::FRAC_1_SQRT_2,
        }
    }

    /// The name used on the command line and in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Schedule::Paper => "paper",
            Schedule::Exact => "exact",
        }
    }
}

impl std::str::FromStr for Schedule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "paper" => Ok(Schedule::Paper),
            "exact" => Ok(Schedule::Exact),
            _ => Err(format!(
                "unknown schedule `{s}` (expected `paper` or `exact`)"
            )),
        }
    }
}

/// Checks the parameters every generator shares.
pub(crate) fn check_common(h: f64, sigma: f64) -> Result<(), FractalError> {
    if !(h > 0.0 && h < 1.0) {
        return Err(FractalError::Hurst(h));
    }
    if !(sigma.is_finite() && sigma >= 0.0) {
        return Err(FractalError::Sigma(sigma));
    }
    Ok(())
}

pub(crate) fn check_levels(levels: u32, max: u32) -> Result<(), FractalError> {
    if levels == 0 || levels > max {
        return Err(FractalError::Levels { got: levels, max });
    }
    Ok(())
}

/// A sequential stream of standard Gaussians for generators that draw in a fixed order.
pub(crate) struct Gaussians(Pcg64);

impl Gaussians {
    pub(crate) fn new(seed: u64) -> Self {
        Gaussians(Pcg64::seed_from_u64(seed))
    }
    pub(crate) fn next(&mut self) -> f64 {
        StandardNormal.sample(&mut self.0)
    }
}

/// SplitMix64's finaliser: a bijective avalanche on 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A standard Gaussian that is a pure function of `seed` and `keys`: the keys are hashed
/// into the state of a PCG32 generator, from which `rand_distr`'s ziggurat sampler draws.
/// Terrain uses it with the level and the edge's endpoint coordinates as keys, so an edge
/// shared by two triangles gets one displacement whichever triangle reaches it first.
pub fn keyed_gaussian(seed: u64, keys: &[u64]) -> f64 {
    let mut h = mix(seed);
    for &k in keys {
        h = mix(h ^ k);
    }
    let mut rng = Pcg32::new(h, 0x0a02_bdbf_7bb3_c0a7);
    StandardNormal.sample(&mut rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedules() {
        assert_eq!(Schedule::Paper.spread(2.0, 0.5, 0.25), 1.0);
        // Exact at h = 1/2 is Levy's construction of Brownian motion: sd sqrt(r / 2).
        let s = Schedule::Exact.spread(1.0, 0.5, 0.25);
        assert!((s - (0.125f64).sqrt()).abs() < 1e-15);
        assert_eq!("paper".parse::<Schedule>(), Ok(Schedule::Paper));
        assert!("nope".parse::<Schedule>().is_err());
    }

    #[test]
    fn keyed_gaussians_depend_on_every_key() {
        let a = keyed_gaussian(1, &[2, 3]);
        assert_eq!(a, keyed_gaussian(1, &[2, 3]));
        assert_ne!(a, keyed_gaussian(1, &[3, 2]));
        assert_ne!(a, keyed_gaussian(2, &[2, 3]));
        assert_ne!(a, keyed_gaussian(1, &[2, 4]));
    }
}
