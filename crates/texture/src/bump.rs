//! Blinn's bump mapping: perturbation functions and the perturbed normal.

use std::sync::Arc;

use glam::{DVec2, DVec3};

use crate::{Footprint, HeightTable, LinearMap, Wrap};

/// How the sine bump meets a pixel's footprint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SineFilter {
    /// `F` at the lookup point, whatever the footprint.
    None,
    /// Each factor `sin(K2 p)` replaced by its mean over the footprint's box,
    /// `sin(K2 p) sin(z) / z` with `z = K2` times the box's half-width, down to zero at
    /// `z = pi` (where the box holds a whole period) and zero beyond: frequencies finer
    /// than the footprint fade out (the default).
    #[default]
    Fade,
}

/// How a height table is read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TableFilter {
    /// Bilinear at the lookup point, whatever the footprint.
    Bilinear,
    /// The table's MIP levels around the footprint's size, bilinear on each and blended.
    Trilinear,
    /// The exact mean of the bilinear table over the footprint's parallelogram (as the
    /// image filter `box` reads colours), its gradient by central differences of that mean
    /// one texel wide: the mean over the pixel of what the point lookup's gradient is
    /// (the default).
    #[default]
    Box,
}

/// A perturbation function `F`, evaluated at a surface's parameters `(p1, p2)` (for
/// example `(theta, phi)` on a sphere, `(theta, h)` on a cylinder), returning `F` and its
/// partial derivatives with respect to those parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Bump {
    /// The paper's `F(theta, phi) = k1 sin(k2 theta) sin(k2 phi)`, over the parameters
    /// themselves, with analytic derivatives. Integer `k2` keeps `F` continuous across
    /// the seam `theta = +-pi`.
    Sine {
        /// Amplitude `K1`, in the surface's length units.
        k1: f64,
        /// Frequency `K2`.
        k2: f64,
        /// Point value or faded.
        filter: SineFilter,
    },
    /// `F = amplitude * table(x_i, y_i)`: a lookup table (a height-map image, or seeded
    /// fractal noise) over texture space, reached through the material's [`LinearMap`];
    /// derivatives by central differences one texel wide, carried to the parameters by
    /// the chain rule.
    Table {
        /// The heights.
        table: Arc<HeightTable>,
        /// Scale of the heights, in the surface's length units.
        amplitude: f64,
        /// How texture coordinates outside the square are treated.
        wrap: Wrap,
        /// Point lookup or MIP levels.
        filter: TableFilter,
    },
}

impl Bump {
    /// `F` and `(dF/dp1, dF/dp2)` at parameters `params`; `map` places the texture square
    /// for table-driven functions.
    pub fn eval(&self, params: DVec2, map: &LinearMap) -> (f64, DVec2) {
        match self {
            Bump::Sine { k1, k2, .. } => {
                let (s1, c1) = (k2 * params.x).sin_cos();
                let (s2, c2) = (k2 * params.y).sin_cos();
                (
                    k1 * s1 * s2,
                    DVec2::new(k1 * k2 * c1 * s2, k1 * k2 * s1 * c2),
                )
            }
            Bump::Table {
                table,
                amplitude,
                wrap,
                ..
            } => {
                let (f, g) = table.sample_with_gradient(map.to_texture(params), *wrap);
                (amplitude * f, amplitude * g * map.texture_per_param())
            }
        }
    }

    /// `F` and its parameter gradient as seen over a pixel whose footprint in the
    /// parameters is `dparams`, by the bump's filter; [`Bump::eval`] for the point filters
    /// or a footprint of no extent. The gradient is the derivative of the filtered `F`
    /// (the footprint held fixed), so the shading shows the surface the filter made.
    pub fn eval_filtered(
        &self,
        params: DVec2,
        dparams: &Footprint,
        map: &LinearMap,
    ) -> (f64, DVec2) {
        if dparams.is_point() {
            return self.eval(params, map);
        }
        match self {
            Bump::Sine {
                k1,
                k2,
                filter: SineFilter::Fade,
            } => {
                let half = dparams.box_half_widths();
                let fade = DVec2::new(box_fade(k2 * half.x), box_fade(k2 * half.y));
                let (s1, c1) = (k2 * params.x).sin_cos();
                let (s2, c2) = (k2 * params.y).sin_cos();
                let (f1, f2) = (s1 * fade.x, s2 * fade.y);
                (
                    k1 * f1 * f2,
                    DVec2::new(k1 * k2 * c1 * fade.x * f2, k1 * k2 * f1 * c2 * fade.y),
                )
            }
            Bump::Table {
                table,
                amplitude,
                wrap,
                filter: filter @ (TableFilter::Trilinear | TableFilter::Box),
            } => {
                let per_param = map.texture_per_param();
                let fp = dparams.scaled(per_param);
                let st = map.to_texture(params);
                let (f, g) = table.filtered_with_gradient(st, &fp, *filter, *wrap);
                (amplitude * f, amplitude * g * per_param)
            }
            _ => self.eval(params, map),
        }
    }

    /// Whether the bump's filter is a point lookup (`none`, `bilinear`), which ignores
    /// footprints.
    pub fn is_point_filter(&self) -> bool {
        matches!(
            self,
            Bump::Sine {
                filter: SineFilter::None,
                ..
            } | Bump::Table {
                filter: TableFilter::Bilinear,
                ..
            }
        )
    }

    /// The same bump read by its point lookup: what the peers, which do not filter, are
    /// compared against.
    pub fn point_sampled(&self) -> Self {
        let mut b = self.clone();
        match &mut b {
            Bump::Sine { filter, .. } => *filter = SineFilter::None,
            Bump::Table { filter, .. } => *filter = TableFilter::Bilinear,
        }
        b
    }
}

/// The mean of `sin` over `[x - z, x + z]` is `sin(x)` times this, `sin(z) / z`, kept down
/// to its first zero at `z = pi` and zero beyond (the later lobes would turn bumps into
/// dents).
fn box_fade(z: f64) -> f64 {
    let z = z.abs();
    if z < 1e-4 {
        1.0 - z * z / 6.0
    } else if z < std::f64::consts::PI {
        z.sin() / z
    } else {
        0.0
    }
}

/// Blinn's perturbed normal: the unit normal of the surface displaced by `F` along its
/// outward normal, to first order in `F`.
///
/// With `N = P_u x P_v` and `n` its outward unit normal, the displaced surface
/// `P* = P + F n` has `P*_u ~ P_u + F_u n`, `P*_v ~ P_v + F_v n` (dropping `F n_u` and
/// `F n_v`), so
///
/// `N* = N + D`, `D = F_u (n x P_v) - F_v (n x P_u)`,
///
/// which for `n = N / |N|` is the paper's `D = [F_u (N x P_v) - F_v (N x P_u)] / |N|`.
/// The result is turned to the side of `n_out` (so a mirroring transform, which turns
/// `P_u x P_v` inward, still gives bumps, not dents). Where `P_u x P_v` vanishes (a
/// sphere's pole, a cone's apex) the perturbation is undefined and `n_out` is returned:
/// never NaN.
///
/// ```
/// use texfrac_texture::glam::DVec3;
/// use texfrac_texture::blinn_normal;
/// // A flat patch P(u, v) = (u, v, 0) with F rising along u: the normal tilts toward -u.
/// let n = blinn_normal(DVec3::X, DVec3::Y, DVec3::Z, 0.5, 0.0);
/// let want = DVec3::new(-0.5, 0.0, 1.0).normalize();
/// assert!((n - want).length() < 1e-15);
/// ```
pub fn blinn_normal(dpdu: DVec3, dpdv: DVec3, n_out: DVec3, f_u: f64, f_v: f64) -> DVec3 {
    let n = dpdu.cross(dpdv);
    let len = n.length();
    if !(len > 0.0 && len.is_finite() && f_u.is_finite() && f_v.is_finite()) {
        return n_out;
    }
    // Displace along the outward unit normal (N / |N| turned outward): P*_u x P*_v then
    // has N's orientation, and `side` turns it outward.
    let side = if n.dot(n_out) >= 0.0 { 1.0 } else { -1.0 };
    let outward = side * n / len;
    let d = f_u * outward.cross(dpdv) - f_v * outward.cross(dpdu);
    let perturbed = (n + d) * side;
    let l = perturbed.length();
    if l > 0.0 && l.is_finite() {
        perturbed / l
    } else {
        n_out
    }
}

/// The paper's worked example, derived again: `D` for the sphere
/// `x = R cos(theta) cos(phi)`, `y = R sin(theta) cos(phi)`, `z = R sin(phi)` (in the
/// paper's coordinates, poles on z) with `F = K1 sin(K2 theta) sin(K2 phi)`.
///
/// With `e_theta = (-sin theta, cos theta, 0)` and
/// `e_phi = (-cos theta sin phi, -sin theta sin phi, cos phi)`, `N = R^2 cos(phi) e_r`,
/// `N x P_phi = -R^3 cos(phi) e_theta` and `N x P_theta = R^3 cos^2(phi) e_phi`, so
///
/// `D = -R (F_theta e_theta + cos(phi) F_phi e_phi)`
/// `  = -R K1 K2 [cos(K2 theta) sin(K2 phi) e_theta + cos(phi) sin(K2 theta) cos(K2 phi) e_phi]`.
///
/// (The printed expansion has slips; this is checked against [`blinn_normal`] with
/// numeric derivatives in the tests.)
pub fn paper_sphere_d(radius: f64, theta: f64, phi: f64, k1: f64, k2: f64) -> DVec3 {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    let e_theta = DVec3::new(-st, ct, 0.0);
    let e_phi = DVec3::new(-ct * sp, -st * sp, cp);
    let f_theta = k1 * k2 * (k2 * theta).cos() * (k2 * phi).sin();
    let f_phi = k1 * k2 * (k2 * theta).sin() * (k2 * phi).cos();
    -radius * (f_theta * e_theta + cp * f_phi * e_phi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn vec3() -> impl Strategy<Value = DVec3> {
        (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0).prop_map(|(x, y, z)| DVec3::new(x, y, z))
    }

    /// The paper's sphere in its own coordinates: P, P_theta, P_phi.
    fn paper_sphere(r: f64, theta: f64, phi: f64) -> (DVec3, DVec3, DVec3) {
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        (
            r * DVec3::new(ct * cp, st * cp, sp),
            r * DVec3::new(-st * cp, ct * cp, 0.0),
            r * DVec3::new(-ct * sp, -st * sp, cp),
        )
    }

    proptest! {
        /// Property 1: F = 0 leaves the normal along N (outward); nothing is ever NaN,
        /// degenerate tangents included.
        #[test]
        fn zero_bump_keeps_the_normal_and_nothing_is_nan(
            pu in vec3(), pv in vec3(), fu in -1e3f64..1e3, fv in -1e3f64..1e3,
            degenerate in 0usize..4,
        ) {
            let (pu, pv) = match degenerate {
                1 => (DVec3::ZERO, pv),
                2 => (pu, pu * 2.0),
                _ => (pu, pv),
            };
            let n = pu.cross(pv);
            let n_out = if n.length() > 0.0 { n.normalize() } else { DVec3::Y };
            let flat = blinn_normal(pu, pv, n_out, 0.0, 0.0);
            prop_assert!((flat - n_out).length() < 1e-12, "{flat} vs {n_out}");
            let bumped = blinn_normal(pu, pv, n_out, fu, fv);
            prop_assert!(bumped.is_finite() && (bumped.length() - 1.0).abs() < 1e-12);
            prop_assert!(bumped.dot(n_out) > 0.0, "a bump turns the normal less than 90 degrees");
            let mirrored = blinn_normal(pu, pv, -n_out, fu, fv);
            prop_assert!(mirrored.dot(-n_out) > 0.0);
        }

        /// Property 3: the closed-form D of the paper's sphere equals the general formula
        /// fed with numeric F_theta, F_phi (central differences, step 1e-5: truncation
        /// error ~ (K2 h)^2 / 6 ~ 1e-9 relative, rounding ~ 1e-11).
        #[test]
        fn paper_sphere_d_matches_the_general_formula(
            r in 0.1f64..10.0, theta in -3.1f64..3.1, phi in -1.5f64..1.5,
            k1 in 1e-3f64..1.0, k2 in 1u32..16,
        ) {
            let k2 = f64::from(k2);
            let (_, pt, pp) = paper_sphere(r, theta, phi);
            let bump = Bump::Sine { k1, k2, filter: SineFilter::None };
            let map = LinearMap::from_corners(0.0, 1.0, 0.0, 1.0).unwrap();
            let f = |t: f64, p: f64| bump.eval(DVec2::new(t, p), &map).0;
            let h = 1e-5;
            let ft = (f(theta + h, phi) - f(theta - h, phi)) / (2.0 * h);
            let fp = (f(theta, phi + h) - f(theta, phi - h)) / (2.0 * h);
            let n = pt.cross(pp);
            let general = (ft * n.cross(pp) - fp * n.cross(pt)) / n.length();
            let closed = paper_sphere_d(r, theta, phi, k1, k2);
            let scale = r * k1 * k2;
            prop_assert!((general - closed).length() <= 1e-7 * scale, "{general} vs {closed}");
            // And blinn_normal with the analytic derivatives is N + D, normalised.
            let (_, g) = bump.eval(DVec2::new(theta, phi), &map);
            let n_star = blinn_normal(pt, pp, n.normalize(), g.x, g.y);
            let want = (n + closed).normalize();
            prop_assert!((n_star - want).length() < 1e-9);
        }

        /// Property 4: scaling u by a constant (and F's argument with it) leaves the
        /// perturbed normal unchanged: P_u and F_u both scale by 1/a, and N* only by 1/a
        /// as a whole.
        #[test]
        fn reparameterisation_invariance(
            pu in vec3(), pv in vec3(), fu in -5.0f64..5.0, fv in -5.0f64..5.0,
            a in prop_oneof![-100.0f64..-0.01, 0.01f64..100.0],
        ) {
            let n = pu.cross(pv);
            prop_assume!(n.length() > 1e-3 * pu.length() * pv.length());
            let n_out = n.normalize();
            let base = blinn_normal(pu, pv, n_out, fu, fv);
            let scaled = blinn_normal(pu / a, pv, n_out, fu / a, fv);
            prop_assert!((base - scaled).length() < 1e-10, "{base} vs {scaled}");
        }
    }

    #[test]
    fn table_gradient_reaches_the_parameters_by_the_chain_rule() {
        // Heights rising along x_i: F = amplitude * x_i (texel centres 0..1 over 4 texels).
        let t = HeightTable::new(4, 1, vec![0.125, 0.375, 0.625, 0.875]).unwrap();
        let bump = Bump::Table {
            table: Arc::new(t),
            amplitude: 2.0,
            wrap: Wrap::Clamp,
            filter: TableFilter::Bilinear,
        };
        // theta = pi x_i - pi: dx_i/dtheta = 1/pi.
        let map = LinearMap::paper_cylinder(1.0).unwrap();
        let (f, g) = bump.eval(DVec2::new(-std::f64::consts::FRAC_PI_2, 0.5), &map);
        assert!((f - 1.0).abs() < 1e-12);
        assert!((g.x - 2.0 / std::f64::consts::PI).abs() < 1e-12, "{g}");
    }
}
