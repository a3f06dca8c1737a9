//! The paper's visible-priority renderer: surfaces subdivided into sub-pixel pieces, each
//! piece shaded at one point, visibility resolved per pixel by depth.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use texfrac_framebuffer::{Framebuffer, Pixel};
use texfrac_geometry::{Camera, Hit, Part, Ray, Shape, parts_of};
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
/// Pieces up to this many pixels across that come near no pixel centre are dropped with
/// their descendants ([`covers_any`])...
const CULL_PIXELS: f64 = 4.0;
/// ...where "near" allows this many pixels beyond the emit tolerance and twice the bulge.
const CULL_MARGIN: f64 = 0.02;

/// One pixel's candidate from one piece (the `piece`-th piece of its batch of tasks that
/// covers a pixel centre).
struct Fragment {
    index: u32,
    depth: f64,
    piece: u32,
}

/// What one batch of consecutive tasks left: the fragments of its pieces, in task order,
/// and each piece's task and centre `(u, v)`.
#[derive(Default)]
struct Pieces {
    fragments: Vec<Fragment>,
    uvs: Vec<(u32, DVec2)>,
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
/// across its long direction only); each piece covers the pixels whose centres its
/// projected quad covers, at the depth of its centre, and each pixel keeps the nearest.
/// Every piece that some pixel kept is then shaded once, at its centre, with the full
/// pipeline (Phong, shadow rays against the scene, texture, bump, mirror and refraction
/// rays): hidden pieces cost no shading, and the picture is the one shading every piece
/// and painting nearest first would give. Pixels covered by nothing show the background.
/// The AOVs are the shaded point's. The result is deterministic: pieces are merged in a
/// fixed order.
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
    let emitted = AtomicU64::new(0);
    let non_finite = AtomicU64::new(0);
    let total = tasks.len() as u32;
    // Tasks go in batches of consecutive ones (a terrain has a task a face): the
    // batch's output is its tasks' in order, so the result is the same for any batch size.
    let batch = (tasks.len() / 512).max(1);
    let pieces: Vec<Pieces> = tasks
        .par_chunks(batch)
        .enumerate()
        .map(|(b, chunk)| {
            let mut out = Pieces::default();
            let mut count = 0;
            for (k, task) in chunk.iter().enumerate() {
                if cancel.is_cancelled() {
                    return out;
                }
                let obj = &scene.objects[task.object as usize];
                let mut walker = Walker {
                    camera: &camera,
                    shape: obj.shape(),
                    task,
                    index: (b * batch + k) as u32,
                    out: &mut out,
                    pieces: 0,
                };
                walker.start();
                count += walker.pieces;
            }
            emitted.fetch_add(count, Ordering::Relaxed);
            let n = done.fetch_add(chunk.len(), Ordering::Relaxed) + chunk.len();
            progress(n as u32, total);
            out
        })
        .collect();
    if cancel.is_cancelled() {
        return Err(RenderError::Cancelled);
    }
    // Visibility: each pixel keeps the nearest fragment (the first of equally near ones,
    // in task order), then the pieces kept anywhere are shaded, each once.
    let n = s.width as usize * s.height as usize;
    let mut nearest = vec![(f64::INFINITY, u32::MAX, u32::MAX); n];
    for (b, p) in pieces.iter().enumerate() {
        for f in &p.fragments {
            let e = &mut nearest[f.index as usize];
            if f.depth < e.0 {
                *e = (f.depth, b as u32, f.piece);
            }
        }
    }
    // Every piece gets a global number (batch by batch); the visible ones are listed and
    // shaded in parallel, one item each, so a task with many visible pieces does not
    // hold up the rest (a terrain's pieces come from 100,000 one-face tasks, a Bezier
    // figure's from a few crowded ones).
    let mut first = Vec::with_capacity(pieces.len());
    let mut count = 0usize;
    for p in &pieces {
        first.push(count);
        count += p.uvs.len();
    }
    // `slot[g]`: where piece `g` is in the list of visible pieces (`u32::MAX`: hidden).
    let mut slot = vec![u32::MAX; count];
    let mut visible = Vec::new();
    for &(_, b, piece) in &nearest {
        if b != u32::MAX {
            let g = &mut slot[first[b as usize] + piece as usize];
            if *g == u32::MAX {
                *g = visible.len() as u32;
                visible.push((b, piece));
            }
        }
    }
    let scales: Vec<f64> = scene
        .objects
        .iter()
        .map(|o| o.shape().bounds().max_extent_abs().min(f64::MAX))
        .collect();
    let shaded: Vec<Option<Pixel>> = visible
        .par_iter()
        .map(|&(b, piece)| {
            if cancel.is_cancelled() {
                return None;
            }
            let (t, uv) = pieces[b as usize].uvs[piece as usize];
            let task = &tasks[t as usize];
            let obj = &scene.objects[task.object as usize];
            let shader = Shader {
                scene,
                camera: &camera,
                tracer: &tracer,
                shape: obj.shape(),
                scale: scales[task.object as usize],
                task,
            };
            let mut bad = 0;
            let p = shader.shade(uv, &mut bad);
            if bad > 0 {
                non_finite.fetch_add(bad, Ordering::Relaxed);
            }
            p
        })
        .collect();
    if cancel.is_cancelled() {
        return Err(RenderError::Cancelled);
    }
    // Each pixel its kept piece's shade, or the background (what compositing into a
    // `DepthBuffer` gives), in parallel.
    let width = s.width as usize;
    let pixels: Vec<Pixel> = nearest
        .par_iter()
        .enumerate()
        .map(|(i, &(_, b, piece))| {
            let kept = (b != u32::MAX)
                .then(|| shaded[slot[first[b as usize] + piece as usize] as usize])
                .flatten();
            kept.unwrap_or_else(|| {
                let (x, y) = ((i % width) as u32, (i / width) as u32);
                Pixel {
                    color: scene
                        .background(camera.primary_ray(x, y).dir)
                        .as_vec3()
                        .to_array(),
                    ..Pixel::BACKGROUND
                }
            })
        })
        .collect();
    let fb = Framebuffer::from_pixels(s.width, s.height, pixels);
    let stats = RenderStats {
        camera_rays: emitted.into_inner(),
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
    camera: &'a Camera,
    shape: &'a dyn Shape,
    task: &'a Task,
    /// The task's index in the list of tasks.
    index: u32,
    out: &'a mut Pieces,
    pieces: u64,
}

/// Shades the pieces of one task.
struct Shader<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    tracer: &'a Whitted,
    shape: &'a dyn Shape,
    /// Largest coordinate of the shape's bounds, for shaded points' error bounds.
    scale: f64,
    task: &'a Task,
}

/// A corner of a piece: its point on the surface (`None` where the surface has none) and
/// that point's projection (`None` behind the eye). Children get the corners they share
/// with their parent and siblings instead of evaluating them again; a corner is a function
/// of its `(u, v)` alone, and every `(u, v)` here is a dyadic fraction computed exactly,
/// so a shared corner is the very value its own evaluation would give.
#[derive(Clone, Copy)]
struct Corner {
    p: Option<DVec3>,
    px: Option<DVec2>,
}

/// The corners' projections (the first `corners.len()` entries), or `None` when one is
/// behind the eye.
fn projected(corners: &[Corner]) -> Option<[DVec2; 4]> {
    let mut px = [DVec2::ZERO; 4];
    for (q, c) in px.iter_mut().zip(corners) {
        *q = c.px?;
    }
    Some(px)
}

/// The corners' `(u, v)` of the piece `lo, size` (3 of them for a triangle domain).
fn corner_uvs(lo: DVec2, size: DVec2, tri: bool) -> [DVec2; 4] {
    if tri {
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
    }
}

impl Walker<'_> {
    fn point(&self, uv: DVec2) -> Option<DVec3> {
        self.shape.point(self.task.part, uv)
    }

    fn corner(&self, uv: DVec2) -> Corner {
        let p = self.point(uv);
        Corner {
            p,
            px: p.and_then(|p| self.camera.project(p)).map(|x| x.0),
        }
    }

    /// Subdivides the task's domain from the top.
    fn start(&mut self) {
        let (lo, size) = (self.task.lo, self.task.size);
        let uvs = corner_uvs(lo, size, self.task.part.is_triangle());
        let corners = uvs.map(|uv| self.corner(uv));
        self.split(lo, size, 0, corners, f64::INFINITY);
    }

    /// Subdivides the piece with lower corner `lo` and sides `size` (for triangle domains,
    /// where both sides are equal: the triangle `lo, lo + (s, 0), lo + (0, s)` when `s > 0`,
    /// mirrored when `s < 0`), whose corners (in [`corner_uvs`] order) are `corners`, and
    /// whose parent's centre was `parent_bulge` pixels off its corners' mean (infinite for
    /// none).
    fn split(
        &mut self,
        lo: DVec2,
        size: DVec2,
        level: u32,
        corners: [Corner; 4],
        parent_bulge: f64,
    ) {
        let tri = self.task.part.is_triangle();
        // Fixed-size corner lists (3 for triangles, 4 for squares): no allocation a piece.
        let n = if tri { 3 } else { 4 };
        let corners_uv = corner_uvs(lo, size, tri);
        let corners_uv = &corners_uv[..n];
        let centre_uv = corners_uv.iter().copied().sum::<DVec2>() / n as f64;
        let mut points = [DVec3::ZERO; 4];
        for (q, c) in points.iter_mut().zip(&corners[..n]) {
            let Some(p) = c.p else {
                return;
            };
            *q = p;
        }
        let points = &points[..n];
        // The corners' projections and their bounds, when all are in front of the eye.
        let front = projected(&corners[..n]).map(|px| (px, bounds(&px[..n])));
        // A small piece whose corners' polygon comes near no pixel centre would draw
        // nothing and neither would its descendants (see the test before splitting below;
        // a piece bulges about a quarter as much as its parent): done before its centre is
        // evaluated, which is most of a piece's cost.
        if let (true, Some((px, (min, max)))) = (parent_bulge <= BULGE_PIXELS, front) {
            let tol = BULGE_PIXELS + 2.0 * parent_bulge + CULL_MARGIN;
            if (max - min).max_element() <= CULL_PIXELS
                && !covers_any(&px[..n], (min, max), tol, self.camera)
            {
                return;
            }
        }
        // The centre's position decides the split; its derivatives are needed only if the
        // piece is drawn (`emit`).
        let centre = self.corner(centre_uv);
        let Some(centre_p) = centre.p else {
            return;
        };
        let (eye, forward) = (self.camera.eye(), self.camera.forward());
        if points
            .iter()
            .chain([&centre_p])
            .all(|&p| (p - eye).dot(forward) <= 0.0)
        {
            return; // wholly behind the eye
        }
        let (Some((px, corner_bounds)), Some(cpx)) = (front, centre.px) else {
            // Partly behind the eye: split to find the part in front, up to a limit.
            if level < NEAR_LEVEL {
                let domain = (lo, size, level);
                self.children(domain, (true, true), corners, centre, f64::INFINITY);
            }
            return;
        };
        let px = &px[..n];
        // Off screen entirely: nothing to draw.
        let (min, max) = (corner_bounds.0.min(cpx), corner_bounds.1.max(cpx));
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
            // A small, nearly flat piece whose quad comes near no pixel centre: its
            // descendants lie inside it (exactly so on a plane or a triangle, where the
            // projection of a sub-piece is inside the projection of the piece; within twice
            // the centre's bulge on a curved surface, allowed for), so none would cover a
            // pixel centre either. Most pieces of a floor seen at a grazing angle end so.
            let tol = BULGE_PIXELS + 2.0 * bulge + CULL_MARGIN;
            if extent <= CULL_PIXELS
                && bulge <= BULGE_PIXELS
                && !covers_any(px, (min, max), tol, self.camera)
            {
                return;
            }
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
            self.children((lo, size, level), axes, corners, centre, bulge);
            return;
        }
        self.emit(px, corner_bounds, centre_uv, centre_p);
    }

    /// Splits the piece `lo, size` at `level` (`domain`) with `corners` and centre `centre`
    /// into halves along the chosen axes (triangles into four), evaluating only the new
    /// corners; `bulge` is the piece's (see [`Walker::split`]).
    fn children(
        &mut self,
        (lo, size, level): (DVec2, DVec2, u32),
        axes: (bool, bool),
        corners: [Corner; 4],
        centre: Corner,
        bulge: f64,
    ) {
        let h = 0.5 * size;
        let l = level + 1;
        let at = |a: f64, b: f64| lo + DVec2::new(a, b);
        let [c0, c1, c2, c3] = corners;
        if self.task.part.is_triangle() {
            // Midpoint subdivision into four triangles (the middle one mirrored): corners
            // a = c0, b = c1, c = c2 and the edges' midpoints.
            let ab = self.corner(at(h.x, 0.0));
            let ca = self.corner(at(0.0, h.y));
            let bc = self.corner(at(h.x, h.y));
            self.split(lo, h, l, [c0, ab, ca, c3], bulge);
            self.split(at(h.x, 0.0), h, l, [ab, c1, bc, c3], bulge);
            self.split(at(0.0, h.y), h, l, [ca, bc, c2, c3], bulge);
            self.split(lo + h, -h, l, [bc, ca, ab, c3], bulge);
            return;
        }
        // Corners run lo, lo + (su, 0), lo + size, lo + (0, sv).
        match axes {
            (true, false) => {
                let s = DVec2::new(h.x, size.y);
                let (bottom, top) = (self.corner(at(h.x, 0.0)), self.corner(at(h.x, size.y)));
                self.split(lo, s, l, [c0, bottom, top, c3], bulge);
                self.split(at(h.x, 0.0), s, l, [bottom, c1, c2, top], bulge);
            }
            (false, true) => {
                let s = DVec2::new(size.x, h.y);
                let (left, right) = (self.corner(at(0.0, h.y)), self.corner(at(size.x, h.y)));
                self.split(lo, s, l, [c0, c1, right, left], bulge);
                self.split(at(0.0, h.y), s, l, [left, right, c2, c3], bulge);
            }
            _ => {
                let bottom = self.corner(at(h.x, 0.0));
                let right = self.corner(at(size.x, h.y));
                let top = self.corner(at(h.x, size.y));
                let left = self.corner(at(0.0, h.y));
                self.split(lo, h, l, [c0, bottom, centre, left], bulge);
                self.split(at(h.x, 0.0), h, l, [bottom, c1, right, centre], bulge);
                self.split(at(0.0, h.y), h, l, [left, centre, top, c3], bulge);
                self.split(at(h.x, h.y), h, l, [centre, right, c2, top], bulge);
            }
        }
    }

    /// Writes a fragment, at the depth of the piece's centre `centre` (at `centre_uv`),
    /// for every pixel whose centre its projected polygon `px` (with bounds `px_bounds`)
    /// covers, widened by the bulge tolerance.
    fn emit(&mut self, px: &[DVec2], px_bounds: (DVec2, DVec2), centre_uv: DVec2, centre: DVec3) {
        self.pieces += 1;
        let w = i64::from(self.camera.width());
        let (camera, out, index) = (self.camera, &mut *self.out, self.index);
        let mut depth = None;
        find_covered(px, px_bounds, BULGE_PIXELS, camera, |x, y| {
            let d = *depth.get_or_insert_with(|| {
                out.uvs.push((index, centre_uv));
                (centre - camera.eye()).length()
            });
            out.fragments.push(Fragment {
                index: (y * w + x) as u32,
                depth: d,
                piece: (out.uvs.len() - 1) as u32,
            });
            false
        });
    }
}

impl Shader<'_> {
    /// The piece with centre `uv`, shaded there; `None` where the surface has no point.
    /// Counts a radiance that is not finite (written black) in `bad`.
    fn shade(&self, uv: DVec2, bad: &mut u64) -> Option<Pixel> {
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
        // Shade what a ray would: meshes with vertex normals interpolate them.
        if let Some(n) = self.shape.shading_normal(self.task.part, uv) {
            hit.ns = if n.dot(hit.ng) < 0.0 { -n } else { n };
        }
        self.scene.apply_bump(&mut hit);
        let c = self.tracer.shade(self.scene, &ray, &hit);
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

/// The bounds `(min, max)` of the points `px`.
fn bounds(px: &[DVec2]) -> (DVec2, DVec2) {
    px.iter()
        .fold((px[0], px[0]), |(a, b), &p| (a.min(p), b.max(p)))
}

/// Calls `f(x, y)` for the pixels of the image whose centres lie inside the polygon `px`
/// (with bounds `(min, max)`) or within `tol` of it, row by row, until `f` returns `true`;
/// returns whether it did.
fn find_covered(
    px: &[DVec2],
    (min, max): (DVec2, DVec2),
    tol: f64,
    camera: &Camera,
    mut f: impl FnMut(i64, i64) -> bool,
) -> bool {
    let (w, h) = (i64::from(camera.width()), i64::from(camera.height()));
    let x0 = ceil_i(min.x - 0.5 - tol).max(0);
    let x1 = floor_i(max.x - 0.5 + tol).min(w - 1);
    let y0 = ceil_i(min.y - 0.5 - tol).max(0);
    let y1 = floor_i(max.y - 0.5 + tol).min(h - 1);
    if x0 > x1 || y0 > y1 {
        return false;
    }
    let edges = Edges::new(px);
    for y in y0..=y1 {
        for x in x0..=x1 {
            if edges.covers(DVec2::new(x as f64 + 0.5, y as f64 + 0.5), tol) && f(x, y) {
                return true;
            }
        }
    }
    false
}

/// Whether some pixel centre lies inside the polygon `px` (with bounds `bounds`) or within
/// `tol` of it.
fn covers_any(px: &[DVec2], bounds: (DVec2, DVec2), tol: f64, camera: &Camera) -> bool {
    find_covered(px, bounds, tol, camera, |_, _| true)
}

/// `v.ceil() as i64` without a library call (x86-64's baseline has no rounding
/// instruction, and this runs for every piece).
#[inline]
fn ceil_i(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) < v { t + 1 } else { t }
}

/// `v.floor() as i64`, as [`ceil_i`].
#[inline]
fn floor_i(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) > v { t - 1 } else { t }
}

/// A convex polygon (3 or 4 corners, either winding) prepared for many point tests: its
/// edges and its orientation, computed once.
struct Edges {
    a: [DVec2; 4],
    e: [DVec2; 4],
    n: usize,
    sign: f64,
}

impl Edges {
    fn new(poly: &[DVec2]) -> Self {
        let n = poly.len();
        let mut out = Edges {
            a: [DVec2::ZERO; 4],
            e: [DVec2::ZERO; 4],
            n,
            sign: 1.0,
        };
        let mut area = 0.0;
        for i in 0..n {
            let b = poly[if i + 1 == n { 0 } else { i + 1 }];
            area += poly[i].perp_dot(b);
            out.a[i] = poly[i];
            out.e[i] = b - poly[i];
        }
        out.sign = if area >= 0.0 { 1.0 } else { -1.0 };
        out
    }

    /// `true` when point `c` lies inside the polygon or within `tol` (>= 0) of it: on
    /// the inner side of every edge, or less than `tol` outside it. The distance is
    /// divided out only for a point outside an edge (inside, it is not negative, and a
    /// degenerate edge, where it is 0, passes either way).
    fn covers(&self, c: DVec2, tol: f64) -> bool {
        (0..self.n).all(|i| {
            let side = self.sign * self.e[i].perp_dot(c - self.a[i]);
            if side >= 0.0 {
                return true;
            }
            let len = self.e[i].length();
            len == 0.0 || side / len >= -tol
        })
    }
}
