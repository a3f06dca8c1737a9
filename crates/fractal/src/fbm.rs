//! One entry to every fBm generator, as the command line and the Python module call them.

use std::str::FromStr;

use crate::{FractalError, Schedule};

/// Which generator makes an fBm sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FbmMethod {
    /// Recursive midpoint displacement ([`midpoint_1d`](crate::midpoint_1d),
    /// [`midpoint_2d`](crate::midpoint_2d)), with a [`Schedule`].
    Midpoint,
    /// Exact fBm by circulant embedding ([`exact_fbm_1d`](crate::exact_fbm_1d)), 1-D only.
    Exact,
    /// Spectral synthesis ([`spectral_2d`](crate::spectral_2d)), 2-D only.
    Spectral,
}

impl FromStr for FbmMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "midpoint" => Ok(FbmMethod::Midpoint),
            "exact" => Ok(FbmMethod::Exact),
            "spectral" => Ok(FbmMethod::Spectral),
            other => Err(format!(
                "must be midpoint, exact or spectral, got {other:?}"
            )),
        }
    }
}

/// An fBm sample to make: a trace (`dim` 1) or a square grid (`dim` 2) of `2^levels + 1`
/// samples a side, by `method`.
///
/// ```
/// use texfrac_fractal::{FbmMethod, FbmSpec};
/// let spec = FbmSpec { dim: 2, method: FbmMethod::Spectral, schedule: None, levels: 5,
///                      h: 0.7, sigma: 1.0, seed: 3 };
/// let z = spec.generate().unwrap();
/// assert_eq!(z.len(), spec.row_len() * spec.row_len());
/// assert_eq!(z, texfrac_fractal::spectral_2d(5, 0.7, 1.0, 3).unwrap());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FbmSpec {
    /// 1 (a trace) or 2 (a height grid).
    pub dim: u8,
    /// The generator.
    pub method: FbmMethod,
    /// The variance schedule of [`FbmMethod::Midpoint`] (`None`: [`Schedule::Exact`]);
    /// the other generators are exact and refuse one.
    pub schedule: Option<Schedule>,
    /// Subdivision levels `L`.
    pub levels: u32,
    /// Hurst exponent, in `(0, 1)`.
    pub h: f64,
    /// Standard deviation of the increment over the whole domain's side.
    pub sigma: f64,
    /// Seed.
    pub seed: u64,
}

impl FbmSpec {
    /// The samples, row-major in 2-D; every size and parameter checked before anything is
    /// allocated.
    pub fn generate(&self) -> Result<Vec<f64>, FractalError> {
        let unsupported = |field, reason| Err(FractalError::Unsupported { field, reason });
        if self.schedule.is_some() && self.method != FbmMethod::Midpoint {
            return unsupported(
                "schedule",
                "applies to the midpoint method only (the other generators are exact)",
            );
        }
        let schedule = self.schedule.unwrap_or(Schedule::Exact);
        let (levels, h, sigma, seed) = (self.levels, self.h, self.sigma, self.seed);
        match (self.dim, self.method) {
            (1, FbmMethod::Midpoint) => crate::midpoint_1d(levels, h, sigma, schedule, seed),
            (1, FbmMethod::Exact) => crate::exact_fbm_1d(levels, h, sigma, seed),
            (1, FbmMethod::Spectral) => unsupported(
                "method",
                "spectral synthesis makes 2-D grids: set dim to 2, or method to exact for an exact 1-D trace",
            ),
            (2, FbmMethod::Midpoint) => crate::midpoint_2d(levels, h, sigma, schedule, seed),
            (2, FbmMethod::Spectral) => crate::spectral_2d(levels, h, sigma, seed),
            (2, FbmMethod::Exact) => unsupported(
                "method",
                "the exact generator is 1-D only: set method to spectral for a crease-free 2-D grid",
            ),
            (d, _) => Err(FractalError::Dimension(d)),
        }
    }

    /// Samples a row: `2^levels + 1` in 2-D, 1 for a trace.
    pub fn row_len(&self) -> usize {
        if self.dim == 1 {
            1
        } else {
            (1usize << self.levels.min(usize::BITS - 2)) + 1
        }
    }

    /// The generator in words, for reports: `midpoint displacement, exact schedule`.
    pub fn describe(&self) -> String {
        match self.method {
            FbmMethod::Midpoint => format!(
                "midpoint displacement, {} schedule",
                self.schedule.unwrap_or(Schedule::Exact).name()
            ),
            FbmMethod::Exact => "exact, circulant embedding".to_owned(),
            FbmMethod::Spectral => "spectral synthesis".to_owned(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(dim: u8, method: FbmMethod, schedule: Option<Schedule>) -> FbmSpec {
        FbmSpec {
            dim,
            method,
            schedule,
            levels: 4,
            h: 0.6,
            sigma: 1.0,
            seed: 2,
        }
    }

    #[test]
    fn each_combination_reaches_its_generator_or_names_what_to_change() {
        let ok = spec(1, FbmMethod::Midpoint, Some(Schedule::Paper));
        assert_eq!(
            ok.generate().unwrap(),
            crate::midpoint_1d(4, 0.6, 1.0, Schedule::Paper, 2).unwrap()
        );
        assert_eq!(
            spec(1, FbmMethod::Midpoint, None).generate().unwrap(),
            crate::midpoint_1d(4, 0.6, 1.0, Schedule::Exact, 2).unwrap()
        );
        assert_eq!(spec(2, FbmMethod::Midpoint, None).row_len(), 17);
        let field = |s: FbmSpec| s.generate().unwrap_err().field();
        assert_eq!(
            field(spec(1, FbmMethod::Exact, Some(Schedule::Paper))),
            "schedule"
        );
        assert_eq!(field(spec(1, FbmMethod::Spectral, None)), "method");
        assert_eq!(field(spec(2, FbmMethod::Exact, None)), "method");
        assert_eq!(field(spec(3, FbmMethod::Midpoint, None)), "dim");
        assert_eq!("exact".parse::<FbmMethod>(), Ok(FbmMethod::Exact));
        assert!("fast".parse::<FbmMethod>().is_err());
    }
}
