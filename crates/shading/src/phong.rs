//! The Phong model and the mirror and refraction directions.

use glam::DVec3;
use texfrac_geometry::Hit;

use crate::{Light, Material};

/// Mirror direction of `d` about the unit normal `n`: `d - 2 (d.n) n`.
#[inline]
pub fn reflect(d: DVec3, n: DVec3) -> DVec3 {
    d - 2.0 * d.dot(n) * n
}

/// Refracted direction of unit `d` through a surface with unit normal `n` facing against
/// `d`, for relative index `eta = n_from / n_to` (Snell's law); `None` on total internal
/// reflection.
#[inline]
pub fn refract(d: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(eta * d + (eta * cos_i - cos_t) * n)
}

/// How shading treats a normal that a bump map has perturbed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BumpShading {
    /// Blinn's: the perturbed normal as it is, and where it turns away from the viewer the
    /// geometric normal instead (the paper's figures; the default).
    #[default]
    Blinn,
    /// As Mitsuba 3 shades bump maps by default: a perturbed normal turned away from the
    /// viewer is flipped (its tangential part mirrored about the unperturbed normal), and
    /// each light's contribution is multiplied by the shadowing term of Estevez et al.
    /// 2019 ([`bump_shadowing`]), which darkens the bumps' terminator smoothly instead of
    /// cutting it off.
    Shadowed,
}

/// The bump-terminator shadowing term of Estevez et al. (Ray Tracing Gems, 2019):
/// `G = 2 / (1 + sqrt(1 + alpha^2 tan^2 theta_l))`, with `alpha^2 = min(tan^2 theta_p / 8,
/// 1)`, `theta_p` the angle of the perturbed normal `n` from the unperturbed one `n0` and
/// `theta_l` that of the light direction `l` from `n0` (all unit vectors). It is 1 for an
/// unperturbed normal or a light overhead and falls toward 0 as the light sinks to the
/// horizon of a strongly perturbed point.
pub fn bump_shadowing(n0: DVec3, n: DVec3, l: DVec3) -> f64 {
    let tan2 = |a: DVec3| {
        let c2 = n0.dot(a).powi(2);
        ((1.0 - c2).max(0.0) / c2).min(f64::MAX)
    };
    let alpha2 = (0.125 * tan2(n)).min(1.0);
    2.0 / (1.0 + (1.0 + alpha2 * tan2(l)).sqrt())
}

/// Local Phong illumination at `hit` seen along `view_dir` (the direction the eye ray
/// travels), from `lights`, with `ambient` the ambient light `Ia` and `od` the surface
/// colour there (the material's colour, or that colour with a texture blended in).
///
/// Lighting uses the shading normal `hit.ns` (perturbed by a bump map, if any), treated
/// as `bump` says; which side of the surface the eye and the lights are on is decided by
/// the geometric normal, which is also the unperturbed one (bumps apply to surfaces
/// without vertex normals). `visible(light_index, hit, dir_to_light)` answers the shadow
/// question; pass `|_, _, _| true` for no shadows.
#[allow(clippy::too_many_arguments)]
pub fn phong(
    m: &Material,
    od: DVec3,
    hit: &Hit,
    view_dir: DVec3,
    ambient: DVec3,
    lights: &[Light],
    bump: BumpShading,
    mut visible: impl FnMut(usize, &Hit, DVec3) -> bool,
) -> DVec3 {
    let v = -view_dir.normalize();
    // Two-sided: the side of the surface the viewer is on.
    let facing = if hit.ng.dot(v) >= 0.0 { 1.0 } else { -1.0 };
    let n0 = hit.ng * facing;
    let mut n = hit.ns * facing;
    if n.dot(v) < 0.0 {
        // A perturbed normal turned away from the eye.
        n = match bump {
            BumpShading::Blinn => n0,
            BumpShading::Shadowed => (2.0 * n.dot(n0) * n0 - n).normalize(),
        };
    }
    // Bumps perturb bodies and patches, whose unbumped shading normal is the geometric
    // one; a mesh face's differs by its vertex normals, which are no bump.
    let bumped = hit.ns != hit.ng && !hit.part.is_triangle();
    let shadowing = bump == BumpShading::Shadowed && bumped;
    let mut c = m.ka * ambient * od;
    for (i, light) in lights.iter().enumerate() {
        let Some((l, il)) = light.toward(hit.p) else {
            continue;
        };
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 || hit.ng.dot(l) * facing <= 0.0 || !visible(i, hit, l) {
            continue;
        }
        let r = reflect(-l, n);
        let spec = if m.ks > 0.0 {
            m.ks * r.dot(v).max(0.0).powf(m.shininess)
        } else {
            0.0
        };
        let g = if shadowing {
            bump_shadowing(n0, n, l)
        } else {
            1.0
        };
        c += g * il * (m.kd * n_dot_l * od + DVec3::splat(spec));
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use glam::DVec2;
    use texfrac_geometry::Part;

    fn flat_hit(n: DVec3) -> Hit {
        Hit {
            t: 1.0,
            p: DVec3::ZERO,
            p_error: 1e-15,
            ng: n,
            ns: n,
            uv: DVec2::ZERO,
            dpdu: DVec3::X,
            dpdv: DVec3::NEG_Z,
            part: Part::Body,
            object_id: 0,
            differentials: None,
        }
    }

    #[test]
    fn phong_terms_match_the_formula() {
        let m = Material {
            color: DVec3::new(1.0, 0.5, 0.25),
            ka: 0.2,
            kd: 0.6,
            ks: 0.4,
            shininess: 8.0,
            ..Material::default()
        };
        let hit = flat_hit(DVec3::Y);
        // Light at 60 degrees from the normal in the x-y plane; eye along the mirror direction.
        let l = DVec3::new(3f64.sqrt() / 2.0, 0.5, 0.0);
        let light = Light::Point {
            position: l * 10.0,
            intensity: DVec3::splat(2.0),
        };
        let eye_dir = DVec3::new(-l.x, l.y, 0.0); // from the point toward the eye
        let c = phong(
            &m,
            m.color,
            &hit,
            -eye_dir,
            DVec3::ONE,
            &[light],
            BumpShading::Blinn,
            |_, _, _| true,
        );
        let want = 0.2 * m.color + 2.0 * (0.6 * 0.5 * m.color + DVec3::splat(0.4));
        assert_relative_eq!((c - want).length(), 0.0, epsilon = 1e-12);
        // Eye along the normal, 60 degrees off the mirror direction: highlight cos(60)^8.
        let eye2 = DVec3::new(0.0, 1.0, 0.0);
        let c2 = phong(
            &m,
            m.color,
            &hit,
            -eye2,
            DVec3::ONE,
            &[light],
            BumpShading::Blinn,
            |_, _, _| true,
        );
        let want2 =
            0.2 * m.color + 2.0 * (0.6 * 0.5 * m.color + DVec3::splat(0.4 * 0.5f64.powi(8)));
        assert_relative_eq!((c2 - want2).length(), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn shadowed_or_backlit_gives_ambient_only() {
        let m = Material::default();
        let hit = flat_hit(DVec3::Y);
        let light = Light::Directional {
            direction: DVec3::NEG_Y,
            intensity: DVec3::ONE,
        };
        let ambient = m.ka * m.color;
        let dark = phong(
            &m,
            m.color,
            &hit,
            DVec3::NEG_Y,
            DVec3::ONE,
            &[light],
            BumpShading::Blinn,
            |_, _, _| false,
        );
        assert_relative_eq!((dark - ambient).length(), 0.0, epsilon = 1e-15);
        let below = Light::Directional {
            direction: DVec3::Y,
            intensity: DVec3::ONE,
        };
        let back = phong(
            &m,
            m.color,
            &hit,
            DVec3::NEG_Y,
            DVec3::ONE,
            &[below],
            BumpShading::Blinn,
            |_, _, _| true,
        );
        assert_relative_eq!((back - ambient).length(), 0.0, epsilon = 1e-15);
        // Seen from below with the light below: two-sided shading lights the underside.
        let under = phong(
            &m,
            m.color,
            &hit,
            DVec3::Y,
            DVec3::ONE,
            &[below],
            BumpShading::Blinn,
            |_, _, _| true,
        );
        assert!(under.x > ambient.x + 0.5);
    }

    #[test]
    fn bump_shadowing_is_estevez_term() {
        let n0 = DVec3::Y;
        let l45 = DVec3::new(1.0, 1.0, 0.0).normalize();
        assert_eq!(bump_shadowing(n0, n0, l45), 1.0, "unperturbed");
        // tan^2 theta_p = 8 gives alpha^2 = 1; a light at 45 degrees has tan^2 = 1.
        let tilted = DVec3::new(8f64.sqrt(), 1.0, 0.0).normalize();
        let g = bump_shadowing(n0, tilted, l45);
        assert!((g - 2.0 / (1.0 + 2f64.sqrt())).abs() < 1e-12, "{g}");
        assert!(
            (bump_shadowing(n0, tilted, n0) - 1.0).abs() < 1e-15,
            "light overhead"
        );
        let low = DVec3::new(1.0, 0.01, 0.0).normalize();
        assert!(
            bump_shadowing(n0, tilted, low) < 0.03,
            "light at the horizon"
        );
    }

    #[test]
    fn shadowed_bumps_flip_a_normal_turned_away_and_dim_grazing_light() {
        let m = Material {
            ka: 0.0,
            ks: 0.0,
            ..Material::default()
        };
        let mut hit = flat_hit(DVec3::Y);
        // Perturbed 60 degrees toward +x; the eye low on the -x side sees it turned away.
        hit.ns = DVec3::new(3f64.sqrt() / 2.0, 0.5, 0.0);
        let view = DVec3::new(1.0, -0.2, 0.0); // travelling toward +x and down
        let light = Light::Directional {
            direction: DVec3::new(-0.5, -1.0, 0.0).normalize(),
            intensity: DVec3::ONE,
        };
        let shade = |b| {
            phong(
                &m,
                DVec3::ONE,
                &hit,
                view,
                DVec3::ZERO,
                &[light],
                b,
                |_, _, _| true,
            )
        };
        // Blinn shades with the geometric normal there; flipped, the normal leans to -x
        // by as much, and the shadowing term dims what light it still gets.
        let l = light.toward(DVec3::ZERO).unwrap().0;
        let flipped = DVec3::new(-(3f64.sqrt()) / 2.0, 0.5, 0.0);
        let want = m.kd * flipped.dot(l) * bump_shadowing(DVec3::Y, flipped, l);
        assert!((shade(BumpShading::Blinn).x - m.kd * DVec3::Y.dot(l)).abs() < 1e-12);
        assert!((shade(BumpShading::Shadowed).x - want).abs() < 1e-12);
    }

    #[test]
    fn refraction_obeys_snell_and_reflects_totally() {
        let n = DVec3::Y;
        let d = DVec3::new(0.6, -0.8, 0.0);
        let t = refract(d, n, 1.0 / 1.5).unwrap();
        assert_relative_eq!(t.length(), 1.0, epsilon = 1e-12);
        let (sin_i, sin_t) = (d.x, t.x);
        assert_relative_eq!(sin_i, 1.5 * sin_t, epsilon = 1e-12);
        let steep = DVec3::new(0.8, -0.6, 0.0);
        assert!(
            refract(steep, n, 1.5).is_none(),
            "0.8 * 1.5 > 1: total internal reflection"
        );
        assert!(refract(d, n, 1.5).is_some(), "0.6 * 1.5 < 1");
        assert_relative_eq!(
            (reflect(d, n) - DVec3::new(0.6, 0.8, 0.0)).length(),
            0.0,
            epsilon = 1e-15
        );
    }
}
