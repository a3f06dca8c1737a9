//! Where a texture square lies on a surface, and the bump step at a surface's own `(u, v)`.

use glam::{DVec2, DVec3};

use crate::{Bump, Footprint, LinearMap, blinn_normal};

/// The affine relation between a surface's own `(u, v)` (a hit's, in `[0, 1]` for the
/// bounded shapes) and the natural parameters the paper's maps and bumps are written in
/// (`(theta, phi)` on a sphere, `(theta, h)` on a cylinder or cone, radians and lengths):
/// `params = origin + scale * uv`, per component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceParams {
    /// Parameters at `uv = (0, 0)`.
    pub origin: DVec2,
    /// `d params / d uv`, per component.
    pub scale: DVec2,
}

impl SurfaceParams {
    /// Parameters that are the surface's `(u, v)` themselves.
    pub const UV: Self = Self {
        origin: DVec2::ZERO,
        scale: DVec2::ONE,
    };

    /// Natural parameters at `uv`.
    pub fn at(&self, uv: DVec2) -> DVec2 {
        self.origin + self.scale * uv
    }
}

/// A texture square placed on one surface: its natural parameters from `(u, v)`, and the
/// paper's linear map between those parameters and texture space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceMap {
    /// The surface's parameters.
    pub params: SurfaceParams,
    /// Texture space to parameters.
    pub map: LinearMap,
}

impl SurfaceMap {
    /// The texture square over `(u, v)` itself: texture point = parameters = `(u, v)`.
    pub const UV: Self = Self {
        params: SurfaceParams::UV,
        map: LinearMap {
            a: 1.0,
            b: 0.0,
            c: 1.0,
            d: 0.0,
        },
    };

    /// The texture point at the surface's `uv`.
    pub fn texture_point(&self, uv: DVec2) -> DVec2 {
        self.map.to_texture(self.params.at(uv))
    }

    /// A footprint in `(u, v)` carried to texture space (both maps are affine, so it
    /// scales per component).
    pub fn texture_footprint(&self, duv: &Footprint) -> Footprint {
        duv.scaled(self.params.scale * self.map.texture_per_param())
    }
}

impl Bump {
    /// Blinn's perturbed normal at a surface point given as a hit gives it: its own `uv`
    /// and `(P_u, P_v, n)` with `n` the outward normal. `F` is evaluated at the natural
    /// parameters `place` gives for `uv`, and its gradient is carried back to `(u, v)` by
    /// the chain rule (`dF/du = dF/dp1 * scale.x`, `dF/dv = dF/dp2 * scale.y`), so `P_u`
    /// and `P_v` are the surface's own derivatives; then [`blinn_normal`].
    ///
    /// ```
    /// use texfrac_texture::glam::{DVec2, DVec3};
    /// use texfrac_texture::{Bump, SurfaceMap};
    /// // A flat patch P(u, v) = (u, v, 0) bumped by F = 0.1 sin(4 u) sin(4 v) over (u, v).
    /// let bump = Bump::Sine { k1: 0.1, k2: 4.0, filter: Default::default() };
    /// let n = bump.normal_at(&SurfaceMap::UV, DVec2::new(0.1, 0.3), (DVec3::X, DVec3::Y, DVec3::Z));
    /// let (f_u, f_v) = (0.4 * (0.4f64).cos() * (1.2f64).sin(), 0.4 * (0.4f64).sin() * (1.2f64).cos());
    /// assert!((n - DVec3::new(-f_u, -f_v, 1.0).normalize()).length() < 1e-15);
    /// ```
    pub fn normal_at(&self, place: &SurfaceMap, uv: DVec2, frame: (DVec3, DVec3, DVec3)) -> DVec3 {
        self.filtered_normal_at(place, uv, &Footprint::POINT, frame)
    }

    /// [`Bump::normal_at`] for a pixel whose footprint in `(u, v)` is `duv`: `F` is read
    /// by the bump's filter ([`Bump::eval_filtered`]).
    pub fn filtered_normal_at(
        &self,
        place: &SurfaceMap,
        uv: DVec2,
        duv: &Footprint,
        (dpdu, dpdv, n): (DVec3, DVec3, DVec3),
    ) -> DVec3 {
        let dparams = duv.scaled(place.params.scale);
        let (_, grad) = self.eval_filtered(place.params.at(uv), &dparams, &place.map);
        let g = grad * place.params.scale;
        blinn_normal(dpdu, dpdv, n, g.x, g.y)
    }
}
