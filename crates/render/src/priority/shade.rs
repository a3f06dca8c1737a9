//! Shading: each visible piece shaded once, at its centre, through the same world as
//! the ray tracer.

use glam::DVec2;
use texfrac_framebuffer::Pixel;
use texfrac_geometry::{Camera, Hit, HitDifferentials, Ray, Shape};
use texfrac_shading::{Whitted, World};

use super::{PieceFootprint, Task};
use crate::SceneWorld;

/// Shades the pieces of one task.
pub(super) struct Shader<'a> {
    pub(super) world: &'a SceneWorld<'a>,
    pub(super) camera: &'a Camera,
    pub(super) tracer: &'a Whitted,
    pub(super) shape: &'a dyn Shape,
    /// Largest coordinate of the shape's bounds, for shaded points' error bounds.
    pub(super) scale: f64,
    pub(super) task: &'a Task,
}

impl Shader<'_> {
    /// The piece with centre `uv` and footprint `footprint`, shaded there; `None` where the
    /// surface has no point. Counts a radiance that is not finite (written black) in
    /// `bad`.
    pub(super) fn shade(
        &self,
        uv: DVec2,
        footprint: PieceFootprint,
        bad: &mut u64,
    ) -> Option<Pixel> {
        let s = self.shape.surface(self.task.part, uv)?;
        let p = s.p;
        let eye = self.camera.eye();
        let ray = Ray::new(eye, p - eye);
        let dist = (p - eye).length();
        let mut hit = Hit::on_surface(
            1.0,
            self.task.part,
            uv,
            s,
            texfrac_geometry::gamma(64) * (p.abs().max_element() + self.scale),
        );
        hit.object_id = self.task.object;
        hit.differentials = footprint.map(|[duvdx, duvdy]| {
            // The eye ray's change per pixel, for the rays a mirror or glass sends on; `ray`
            // is `dist` long, so its direction changes `dist` times as much.
            let seen = self.camera.project(p).map(|q| q.0);
            let turn = seen.map_or(Default::default(), |q| {
                self.camera.ray_differential(q.x, q.y)
            });
            HitDifferentials {
                dpdx: s.dpdu * duvdx.x + s.dpdv * duvdx.y,
                dpdy: s.dpdu * duvdy.x + s.dpdv * duvdy.y,
                duvdx,
                duvdy,
                dir_dx: dist * turn.dir_dx,
                dir_dy: dist * turn.dir_dy,
                // The piece is the pixel's own: its lookups centre on the pixel.
                pixel_offset: DVec2::ZERO,
            }
        });
        // Shade what a ray would: meshes with vertex normals interpolate them.
        if let Some(n) = self.shape.shading_normal(self.task.part, uv) {
            hit.ns = if n.dot(hit.ng) < 0.0 { -n } else { n };
        }
        self.world.bump(&mut hit);
        let c = self.tracer.shade(self.world, &ray, &hit);
        let color = if c.is_finite() {
            c.as_vec3().to_array()
        } else {
            *bad += 1;
            [0.0; 3]
        };
        Some(Pixel {
            color,
            depth: dist as f32,
            normal: hit.ns.as_vec3().to_array(),
            uv: uv.as_vec2().to_array(),
            id: self.task.object + 1,
        })
    }
}
