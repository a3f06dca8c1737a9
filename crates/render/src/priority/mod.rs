//! The paper's visible-priority renderer: surfaces subdivided into sub-pixel pieces, each
//! piece shaded at one point, visibility resolved per pixel by depth.
//!
//! Three phases, each a function here: [`subdivide`] every task into pieces, one a pixel
//! (their fragments), [`resolve`] each pixel's nearest fragment, and [`shade_pixels`]:
//! each pixel's kept piece shaded, or the background.

mod flat;
mod raster;
mod shade;
mod subdivide;

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use glam::DVec2;
use rayon::prelude::*;
use texfrac_framebuffer::{Framebuffer, Pixel};
use texfrac_geometry::{Camera, Part};
use texfrac_scene::Scene;
use texfrac_shading::{Whitted, World};

use crate::{Control, RenderError, RenderStats, SceneWorld, Window, prepare};
use shade::Shader;
use subdivide::Walker;

/// One pixel's candidate: the piece of its batch of tasks at the same place in the
/// batch's lists, `depth` from the eye.
pub(super) struct Fragment {
    pub(super) index: u32,
    pub(super) depth: f64,
}

/// What one batch of consecutive tasks left, in task order: its pieces, each one pixel's
/// (its fragment), with its task and `(u, v)`, and, when some material filters its
/// lookups, its footprint (none is kept otherwise: it would feed no lookup, and a
/// piece's record is a third the size without it).
#[derive(Default)]
pub(super) struct Pieces {
    pub(super) fragments: Vec<Fragment>,
    pub(super) uvs: Vec<(u32, DVec2)>,
    pub(super) footprints: Vec<PieceFootprint>,
}

impl Pieces {
    /// Adds the piece pixel `index` sees of task `task`, at `uv` and `depth`, with its
    /// footprint when `footprint` is `Some` (footprints are kept).
    fn push(
        &mut self,
        (index, depth): (u32, f64),
        (task, uv): (u32, DVec2),
        footprint: Option<PieceFootprint>,
    ) {
        self.fragments.push(Fragment { index, depth });
        self.uvs.push((task, uv));
        if let Some(f) = footprint {
            self.footprints.push(f);
        }
    }
}

/// A piece's `(d(u, v)/dx, d(u, v)/dy)`: how its `(u, v)` change from pixel to pixel
/// (`None` where its projection is degenerate).
pub(super) type PieceFootprint = Option<[DVec2; 2]>;

/// A part of an object and a rectangle (or, for mesh faces, triangle) of its domain: 16
/// bytes, since a terrain has a task a face (at 48, filling the list took the terrain
/// figure 3 ms).
#[derive(Clone, Copy)]
pub(super) struct Task {
    pub(super) object: u32,
    pub(super) part: Part,
    /// Which of the part's 4 x 4 rectangles (`4 a + b` for the one from `(a, b) / 4`), or
    /// `None` for a mesh face's whole triangle.
    cell: Option<u8>,
}

impl Task {
    /// The task's domain: its lower corner and its sides in `(u, v)`.
    pub(super) fn domain(&self) -> (DVec2, DVec2) {
        match self.cell {
            Some(c) => (
                DVec2::new(f64::from(c / 4), f64::from(c % 4)) * 0.25,
                DVec2::splat(0.25),
            ),
            None => (DVec2::ZERO, DVec2::ONE),
        }
    }
}

/// Most pixels one parallel job shades. Without a cap rayon splits a loop into about as
/// many runs as there are threads, and a thread that finishes a cheap run (sky, floor)
/// cannot take over part of a costly one (a mirror): on the Bezier figure one thread of
/// two was busy 84 ms, the other 27 ms.
const PIXEL_JOB: usize = 256;

/// Each pixel's nearest fragment: `(depth, batch, piece)`, `u32::MAX` for none.
type Nearest = Vec<(f64, u32, u32)>;

/// Renders `scene` by the paper's visible-priority method.
///
/// Every surface (quadric bodies and caps, finite planes, Bezier patches, mesh triangles)
/// is split through its own `(u, v)` parameterisation until each piece projects smaller
/// than a pixel, or up to 8 pixels across where it is as flat as such a piece (a piece
/// long in one direction and short in the other is halved across its long direction
/// only). A piece that stops is cut along the pixels: each pixel centre its projected
/// polygon covers gets a piece of its own, the pre-image of that centre in the piece, at
/// that point's depth (flat parts are cut so from the top, along their pixels' rays).
/// Each pixel keeps the nearest piece, which is then shaded at its `(u, v)` with the
/// full pipeline (Phong, shadow rays against the scene, texture, bump, mirror and
/// refraction rays): hidden pieces cost no shading, and the picture is the one shading
/// every piece and painting nearest first would give. Pixels covered by nothing show the
/// background. The AOVs are the shaded point's. The result is deterministic: pieces are
/// merged in a fixed order. A [`Control::window`] keeps the fragments of its pixels alone
/// and shades those; the pieces it walks are the whole image's, less the mesh faces' that
/// come near none of its pixels ([`Walker`]'s culls), so its pixels keep their bits.
/// Progress counts tasks of surface work; cancelling is checked before each task and
/// each pixel's shading.
pub(crate) fn render(
    scene: &Scene,
    control: &Control<'_>,
) -> Result<(Framebuffer, RenderStats), RenderError> {
    let (camera, tracer) = prepare(scene)?;
    let window = control.pixels(&scene.settings)?;
    let refused = scene
        .objects
        .iter()
        .find_map(|o| Some((o, o.spec.priority_refusal()?)));
    if let Some((o, (_, reason))) = refused {
        return Err(RenderError::Unsupported {
            object: o.name.clone(),
            reason,
        });
    }
    let world = control.world(scene);
    let tasks = tasks(scene);
    // The world is built (its BVH takes a while for many objects): no tasks yet.
    control.report(0, tasks.len() as u64, "surface tasks");
    let drawn = (&camera, window);
    let (pieces, made) = subdivide(scene, drawn, &tasks, world.footprints(), control);
    if control.cancelled() {
        return Err(RenderError::Cancelled);
    }
    let nearest = resolve(&window, &pieces);
    let non_finite = AtomicU64::new(0);
    let fb = shade_pixels(
        (&world, drawn, &tracer),
        (&tasks, &pieces, &nearest),
        control,
        &non_finite,
    );
    if control.cancelled() {
        return Err(RenderError::Cancelled);
    }
    let stats = RenderStats {
        primary_rays: 0,
        pieces: made,
        non_finite: non_finite.into_inner(),
    };
    Ok((fb, stats))
}

/// Phase 1: every task subdivided into pieces (in batches of consecutive tasks, in
/// parallel) as `camera` sees them, with their footprints when `footprints`; returns each
/// batch's pieces and the fragments of `window`'s pixels, and how many pieces were drawn.
fn subdivide(
    scene: &Scene,
    (camera, window): (&Camera, Window),
    tasks: &[Task],
    footprints: bool,
    control: &Control<'_>,
) -> (Vec<Pieces>, u64) {
    let done = AtomicUsize::new(0);
    let emitted = AtomicU64::new(0);
    let total = tasks.len() as u64;
    // Tasks go in batches of consecutive ones (a terrain has a task a face): the
    // batch's output is its tasks' in order, so the result is the same for any batch size.
    // Each batch is a job of its own, so a thread whose batches were cheap takes over
    // some of a crowded one's neighbours (a Bezier figure's pieces come from a few tasks).
    let batch = (tasks.len() / 512).max(1);
    let pieces = tasks
        .par_chunks(batch)
        .with_max_len(1)
        .enumerate()
        .map(|(b, chunk)| {
            let mut out = Pieces::default();
            let mut count = 0;
            for (k, task) in chunk.iter().enumerate() {
                if control.cancelled() {
                    return out;
                }
                let obj = &scene.objects[task.object as usize];
                let mut walker = Walker {
                    camera,
                    window,
                    shape: obj.shape(),
                    task,
                    index: (b * batch + k) as u32,
                    footprints,
                    out: &mut out,
                    pieces: 0,
                };
                walker.start();
                count += walker.pieces;
            }
            emitted.fetch_add(count, Ordering::Relaxed);
            let n = done.fetch_add(chunk.len(), Ordering::Relaxed) + chunk.len();
            control.report(n as u64, total, "surface tasks");
            out
        })
        .collect();
    (pieces, emitted.into_inner())
}

/// Phase 2, visibility: each pixel of `window` keeps the nearest fragment (the first of
/// equally near ones, in task order).
fn resolve(window: &Window, pieces: &[Pieces]) -> Nearest {
    let mut nearest = vec![(f64::INFINITY, u32::MAX, u32::MAX); window.pixels()];
    for (b, p) in pieces.iter().enumerate() {
        for (piece, f) in p.fragments.iter().enumerate() {
            let e = &mut nearest[f.index as usize];
            if f.depth < e.0 {
                *e = (f.depth, b as u32, piece as u32);
            }
        }
    }
    nearest
}

/// Phase 3: each pixel's kept piece shaded there (a piece is one pixel's, so each is
/// shaded once), or the background, in parallel: `window`'s pixels, in its framebuffer.
fn shade_pixels(
    (world, (camera, window), tracer): (&SceneWorld<'_>, (&Camera, Window), &Whitted),
    (tasks, pieces, nearest): (&[Task], &[Pieces], &Nearest),
    control: &Control<'_>,
    non_finite: &AtomicU64,
) -> Framebuffer {
    let scene = world.scene();
    let scales: Vec<f64> = scene
        .objects
        .iter()
        .map(|o| o.bounds().max_extent_abs().min(f64::MAX))
        .collect();
    let shade = |b: u32, piece: u32| {
        let batch = &pieces[b as usize];
        let (t, uv) = batch.uvs[piece as usize];
        let footprint = batch.footprints.get(piece as usize).copied().flatten();
        let task = &tasks[t as usize];
        let shader = Shader {
            world,
            camera,
            tracer,
            shape: scene.objects[task.object as usize].shape(),
            scale: scales[task.object as usize],
            task,
        };
        let mut bad = 0;
        let p = shader.shade(uv, footprint, &mut bad);
        if bad > 0 {
            non_finite.fetch_add(bad, Ordering::Relaxed);
        }
        p
    };
    let pixels: Vec<Pixel> = nearest
        .par_iter()
        .with_max_len(PIXEL_JOB)
        .enumerate()
        .map(|(i, &(_, b, piece))| {
            let kept = (b != u32::MAX && !control.cancelled())
                .then(|| shade(b, piece))
                .flatten();
            kept.unwrap_or_else(|| {
                let (x, y) = window.pixel(i);
                Pixel {
                    color: world
                        .background(camera.primary_ray(x, y).dir)
                        .as_vec3()
                        .to_array(),
                    ..Pixel::BACKGROUND
                }
            })
        })
        .collect();
    Framebuffer::from_pixels(window.width, window.height, pixels)
}

/// The work units: every part of every object, square domains cut 4 x 4 so the two
/// threads share even a single large surface; each mesh face one task.
fn tasks(scene: &Scene) -> Vec<Task> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        for part in o.shape().parts().iter() {
            let object = i as u32;
            if part.is_triangle() {
                out.push(Task {
                    object,
                    part,
                    cell: None,
                });
                continue;
            }
            out.extend((0..16).map(|c| Task {
                object,
                part,
                cell: Some(c),
            }));
        }
    }
    out
}
