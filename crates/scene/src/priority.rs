//! The paper's visible-priority renderer: surfaces subdivided into sub-pixel pieces, each
//! piece shaded at one point, visibility resolved per pixel by depth.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use texfrac_framebuffer::{DepthBuffer, Framebuffer, Pixel};
use texfrac_geometry::{Camera, Hit, Part, Ray, Shape, SurfacePoint, parts_of};
use texfrac_shading::{Whitted, World};

use crate::render::{Cancel, RenderError, RenderStats, prepare};
use crate::{Scene, ShapeSpec};

/// Deepest subdivision of a part's domain (each level halves one side or both).
const MAX_LEVEL: u32 = 30;
/// Deepest subdivision of pieces that reach behind the eye: beyond it they are dropped
/// (they are at most `2^-12` of their part across, at the edge of the view).
const NEAR_LEVEL: u32 = 12;
/// A piece is small enough when its projection spans at most this many pixels...
const PIECE_PIXELS: f64 = 1.0;
/// ...and its projected centre is within this many pixels of its corners' mean: the
/// bound on how far a piece's flat quad is from the surface, by which the rasterisation
/// of each piece is widened so neighbouring pieces of different sizes leave no cracks.
const BULGE_PIXELS: f64 = 0.05;

/// One pixel's candidate from one piece.
struct Fragment {
    index: u32,
    depth: f64,
    pixel: Pixel,
}

/// A part of an object and a rectangle (or, for mesh faces, triangle) of its domain.
#[derive(Clone, Copy)]
struct Task {
    object: u32,
    part: Part,
    lo: DVec2,
    size: DVec2,
}

/// Renders `scene` by the paper's visible-priority method.
///
/// Every surface (quadric bodies and caps, finite planes, Bezier patches, mesh triangles)
/// is split through its own `(u, v)` parameterisation until the projection of each piece
/// is smaller than a pixel (a piece long in one direction and short in the other is halved
/// across its long direction only); each piece is shaded once, at its centre, with the full
/// pipeline (Phong, shadow rays against the scene, texture, bump, mirror and refraction
/// rays), and written to the pixels whose centres its projected quad covers, nearest
/// first by depth. Pixels covered by nothing show the background. The AOVs are the shaded
/// point's. The result is deterministic: pieces are merged in a fixed order.
pub fn render_priority(
    scene: &Scene,
    progress: &(dyn Fn(u32, u32) + Sync),
) -> Result<(Framebuffer, RenderStats), RenderError> {
    render_priority_cancellable(scene, progress, &Cancel::new())
}

/// [`render_priority`] that stops early, with [`RenderError::Cancelled`], once `cancel`
/// is set (checked before each task of surface pieces).
pub fn render_priority_cancellable(
    scene: &Scene,
    progress: &(dyn Fn(u32, u32) + Sync),
    cancel: &Cancel,
) -> Result<(Framebuffer, RenderStats), RenderError> {
    let s = scene.settings;
    let (camera, tracer) = prepare(scene)?;
    for o in &scene.objects {
        if let ShapeSpec::Plane { size: None, .. } = o.spec {
            return Err(RenderError::Unsupported(format!(
                "{}: the priority renderer needs finite planes (give the plane a `size`)",
                o.name
            )));
        }
    }
    let tasks = tasks(scene);

    let done = AtomicUsize::new(0);
    let pieces = AtomicU64::new(0);
    let non_finite = AtomicU64::new(0);
    let total = tasks.len() as u32;
    let fragments: Vec<Vec<Fragment>> = tasks
        .par_iter()
        .map(|task| {
            let mut out = Vec::new();
            if cancel.is_cancelled() {
                return out;
            }
            let obj = &scene.objects[task.object as usize];
            let mut walker = Walker {
                scene,
                camera: &camera,
                tracer: &tracer,
                shape: obj.shape(),
                scale: obj.shape().bounds().max_extent_abs().min(f64::MAX),
                task,
                out: &mut out,
                pieces: 0,
                non_finite: 0,
            };
            walker.split(task.lo, task.size, 0);
            pieces.fetch_add(walker.pieces, Ordering::Relaxed);
            non_finite.fetch_add(walker.non_finite, Ordering::Relaxed);
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(n as u32, total);
            out
        })
        .collect();
    if cancel.is_cancelled() {
        return Err(RenderError::Cancelled);
    }
    let mut zbuffer = DepthBuffer::new(s.width, s.height);
    for f in fragments.into_iter().flatten() {
        zbuffer.offer(f.index as usize, f.depth, f.pixel);
    }
    let fb = zbuffer.finish(|x, y| {
        scene
            .background(camera.primary_ray(x, y).dir)
            .as_vec3()
            .to_array()
    });
    let stats = RenderStats {
        camera_rays: pieces.into_inner(),
        non_finite: non_finite.into_inner(),
    };
    Ok((fb, stats))
}

/// The work units: every part of every object, square domains cut 4 x 4 so the two
/// threads share even a single large surface; each mesh face one task.
fn tasks(scene: &Scene) -> Vec<Task> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        for part in parts_of(o.shape(), usize::MAX) {
            if part.is_triangle() {
                out.push(Task {
                    object: i as u32,
                    part,
                    lo: DVec2::ZERO,
                    size: DVec2::ONE,
                });
                continue;
            }
            for a in 0..4 {
                for b in 0..4 {
                    let lo = DVec2::new(f64::from(a), f64::from(b)) * 0.25;
                    out.push(Task {
                        object: i as u32,
                        part,
                        lo,
                        size: DVec2::splat(0.25),
                    });
                }
            }
        }
    }
    out
}

struct Walker<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    tracer: &'a Whitted,
    shape: &'a dyn Shape,
    /// Largest coordinate of the shape's bounds, for shaded points' error bounds.
    scale: f64,
    task: &'a Task,
    out: &'a mut Vec<Fragment>,
    pieces: u64,
    non_finite: u64,
}

impl Walker<'_> {
    fn point(&self, uv: DVec2) -> Option<DVec3> {
        self.shape.point(self.task.part, uv)
    }

    /// Subdivides the piece with lower corner `lo` and sides `size` (for triangle domains,
    /// where both sides are equal: the triangle `lo, lo + (s, 0), lo + (0, s)` when `s > 0`,
    /// mirrored when `s < 0`).
    fn split(&mut self, lo: DVec2, size: DVec2, level: u32) {
        let tri = self.task.part.is_triangle();
        // Fixed-size corner lists (3 for triangles, 4 for squares): no allocation a piece.
        let n = if tri { 3 } else { 4 };
        let corners_uv: [DVec2; 4] = if tri {
            [
                lo,
                lo + DVec2::new(size.x, 0.0),
                lo + DVec2::new(0.0, size.y),
                DVec2::ZERO,
            ]
        } else {
            [
                lo,
                lo + DVec2::new(size.x, 0.0),
                lo + size,
                lo + DVec2::new(0.0, size.y),
            ]
        };
        let corners_uv = &corners_uv[..n];
        let centre_uv = corners_uv.iter().copied().sum::<DVec2>() / n as f64;
        let mut corners = [DVec3::ZERO; 4];
        for (c, &uv) in corners.iter_mut().zip(corners_uv) {
            let Some(p) = self.point(uv) else {
                return;
            };
            *c = p;
        }
        let corners = &corners[..n];
        // The centre's position decides the split; its derivatives are needed only if the
        // piece is drawn (`emit`).
        let Some(centre) = self.point(centre_uv) else {
            return;
        };
        let (eye, forward) = (self.camera.eye(), self.camera.forward());
        if corners
            .iter()
            .chain([&centre])
            .all(|&p| (p - eye).dot(forward) <= 0.0)
        {
            return; // wholly behind the eye
        }
        let mut px = [DVec2::ZERO; 4];
        let mut in_front = true;
        for (q, &p) in px.iter_mut().zip(corners) {
            match self.camera.project(p) {
                Some(x) => *q = x.0,
                None => in_front = false,
            }
        }
        let px = &px[..n];
        let centre_px = self.camera.project(centre).map(|x| x.0);
        let (true, Some(cpx)) = (in_front, centre_px) else {
            // Partly behind the eye: split to find the part in front, up to a limit.
            if level < NEAR_LEVEL {
                self.children(lo, size, level, tri, (true, true));
            }
            return;
        };
        // Off screen entirely: nothing to draw.
        let (min, max) = px
            .iter()
            .fold((cpx, cpx), |(a, b), &p| (a.min(p), b.max(p)));
        let (w, h) = (
            f64::from(self.camera.width()),
            f64::from(self.camera.height()),
        );
        if max.x < -1.0 || max.y < -1.0 || min.x > w + 1.0 || min.y > h + 1.0 {
            return;
        }
        let extent = (max - min).max_element();
        let mean = px.iter().copied().sum::<DVec2>() / px.len() as f64;
        let bulge = (cpx - mean).length();
        if (extent > PIECE_PIXELS || bulge > BULGE_PIXELS) && level < MAX_LEVEL {
            // A piece long in one direction of its domain and short in the other (a floor
            // seen edge on) is halved across the long direction only: halving both would
            // make pieces far thinner than a pixel.
            let axes = if tri || bulge > BULGE_PIXELS {
                (true, true)
            } else {
                let along_u = (px[1] - px[0]).length().max((px[2] - px[3]).length());
                let along_v = (px[3] - px[0]).length().max((px[2] - px[1]).length());
                if along_u > 2.0 * along_v {
                    (true, false)
                } else if along_v > 2.0 * along_u {
                    (false, true)
                } else {
                    (true, true)
                }
            };
            self.children(lo, size, level, tri, axes);
            return;
        }
        self.emit(px, centre_uv);
    }

    fn children(&mut self, lo: DVec2, size: DVec2, level: u32, tri: bool, axes: (bool, bool)) {
        let h = 0.5 * size;
        if tri {
            // Midpoint subdivision into four triangles (the middle one mirrored).
            self.split(lo, h, level + 1);
            self.split(lo + DVec2::new(h.x, 0.0), h, level + 1);
            self.split(lo + DVec2::new(0.0, h.y), h, level + 1);
            self.split(lo + h, -h, level + 1);
            return;
        }
        match axes {
            (true, false) => {
                let s = DVec2::new(h.x, size.y);
                self.split(lo, s, level + 1);
                self.split(lo + DVec2::new(h.x, 0.0), s, level + 1);
            }
            (false, true) => {
                let s = DVec2::new(size.x, h.y);
                self.split(lo, s, level + 1);
                self.split(lo + DVec2::new(0.0, h.y), s, level + 1);
            }
            _ => {
                for (a, b) in [(0.0, 0.0), (h.x, 0.0), (0.0, h.y), (h.x, h.y)] {
                    self.split(lo + DVec2::new(a, b), h, level + 1);
                }
            }
        }
    }

    /// Shades the piece at its centre and writes every pixel whose centre its projected
    /// polygon covers (widened by the bulge tolerance).
    fn emit(&mut self, px: &[DVec2], centre_uv: DVec2) {
        self.pieces += 1;
        let (w, h) = (self.camera.width() as i64, self.camera.height() as i64);
        let (min, max) = px
            .iter()
            .fold((px[0], px[0]), |(a, b), &p| (a.min(p), b.max(p)));
        let x0 = ((min.x - 0.5 - BULGE_PIXELS).ceil() as i64).max(0);
        let x1 = ((max.x - 0.5 + BULGE_PIXELS).floor() as i64).min(w - 1);
        let y0 = ((min.y - 0.5 - BULGE_PIXELS).ceil() as i64).max(0);
        let y1 = ((max.y - 0.5 + BULGE_PIXELS).floor() as i64).min(h - 1);
        if x0 > x1 || y0 > y1 {
            return;
        }
        let mut shaded: Option<Pixel> = None;
        let mut depth = 0.0;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                if !covers(px, c, BULGE_PIXELS) {
                    continue;
                }
                let p = match shaded {
                    Some(p) => p,
                    None => {
                        let Some(centre) = self.shape.surface(self.task.part, centre_uv) else {
                            return;
                        };
                        let (p, d) = self.shade(centre_uv, centre);
                        shaded = Some(p);
                        depth = d;
                        p
                    }
                };
                self.out.push(Fragment {
                    index: (y * w + x) as u32,
                    depth,
                    pixel: p,
                });
            }
        }
    }

    fn shade(&mut self, uv: DVec2, s: SurfacePoint) -> (Pixel, f64) {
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
        // Shade what a ray would: meshes with vertex normals interpolate them.
        if let Some(n) = self.shape.shading_normal(self.task.part, uv) {
            hit.ns = if n.dot(hit.ng) < 0.0 { -n } else { n };
        }
        self.scene.apply_bump(&mut hit);
        let c = self.tracer.shade(self.scene, &ray, &hit);
        let color = if c.is_finite() {
            c.as_vec3().to_array()
        } else {
            self.non_finite += 1;
            [0.0; 3]
        };
        let pixel = Pixel {
            color,
            depth: dist as f32,
            normal: hit.ns.as_vec3().to_array(),
            uv: uv.as_vec2().to_array(),
            id: self.task.object + 1,
        };
        (pixel, dist)
    }
}

/// `true` when point `c` lies inside the convex polygon `poly` (either winding) or within
/// `tol` of it.
fn covers(poly: &[DVec2], c: DVec2, tol: f64) -> bool {
    let n = poly.len();
    let area: f64 = (0..n).map(|i| poly[i].perp_dot(poly[(i + 1) % n])).sum();
    let sign = if area >= 0.0 { 1.0 } else { -1.0 };
    (0..n).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let e = b - a;
        let len = e.length();
        if len == 0.0 {
            return true;
        }
        sign * e.perp_dot(c - a) / len >= -tol
    })
}
