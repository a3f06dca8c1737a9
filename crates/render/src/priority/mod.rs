//! The paper's visible-priority renderer: surfaces subdivided into sub-pixel pieces, each
//! piece shaded at one point, visibility resolved per pixel by depth.
//!
//! Four phases, each a function here: [`subdivide`] every task into pieces and their
//! fragments, [`resolve`] each pixel's nearest fragment, [`shade_visible`] each piece some
//! pixel kept, once, and [`composite`] the pixels.

mod flat;
mod raster;
mod shade;
mod subdivide;

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use glam::DVec2;
use rayon::prelude::*;
use texfrac_framebuffer::{Framebuffer, Pixel};
use texfrac_geometry::{Camera, Part};
use texfrac_scene::{PRIORITY_NEEDS_BOUNDS, PRIORITY_NO_TILE_SETS, Scene, ShapeSpec};
use texfrac_shading::{Whitted, World};

use crate::{Control, RenderError, RenderStats, SceneWorld, prepare};
use shade::Shader;
use subdivide::Walker;

/// One pixel's candidate from one piece (the `piece`-th piece of its batch of tasks that
/// covers a pixel centre).
pub(super) struct Fragment {
    pub(super) index: u32,
    pub(super) depth: f64,
    pub(super) piece: u32,
}

/// What one batch of consecutive tasks left: the fragments of its pieces, in task order,
/// each piece's task and centre `(u, v)`, and, when some material filters its lookups,
/// each piece's footprint (none is kept otherwise: it would feed no lookup, and a piece's
/// record is a third the size without it).
#[derive(Default)]
pub(super) struct Pieces {
    pub(super) fragments: Vec<Fragment>,
    pub(super) uvs: Vec<(u32, DVec2)>,
    pub(super) footprints: Vec<PieceFootprint>,
}

/// A piece's `(d(u, v)/dx, d(u, v)/dy)`: how its own `(u, v)` extent maps onto the image,
/// inverted, and where the first pixel centre it covers lies from its projected centre
/// (`None` where its projection is degenerate).
pub(super) type PieceFootprint = Option<([DVec2; 2], DVec2)>;

/// A part of an object and a rectangle (or, for mesh faces, triangle) of its domain.
#[derive(Clone, Copy)]
pub(super) struct Task {
    pub(super) object: u32,
    pub(super) part: Part,
    pub(super) lo: DVec2,
    pub(super) size: DVec2,
}

/// Most visible pieces one parallel job shades. Without a cap rayon splits a loop into
/// about as many runs as there are threads, and a thread that finishes a cheap run (floor)
/// cannot take over part of a costly one (a mirror): on the Bezier figure one thread of
/// two was busy 84 ms, the other 27 ms.
const SHADE_JOB: usize = 256;
/// Most pixels one parallel job composites, for the same reason as [`SHADE_JOB`].
const COMPOSITE_JOB: usize = 4096;

/// Each pixel's nearest fragment: `(depth, batch, piece)`, `u32::MAX` for none.
type Nearest = Vec<(f64, u32, u32)>;

/// The pieces some pixel kept, numbered: `slot[first[b] + piece]` is the place in
/// `visible` of piece `piece` of batch `b` (`u32::MAX`: hidden).
struct Visible {
    first: Vec<usize>,
    slot: Vec<u32>,
    visible: Vec<(u32, u32)>,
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
/// fixed order. Progress counts tasks of surface work; cancelling is checked before each.
pub(crate) fn render(
    scene: &Scene,
    control: &Control<'_>,
) -> Result<(Framebuffer, RenderStats), RenderError> {
    let (camera, tracer) = prepare(scene)?;
    if let Some(o) = scene.objects.iter().find(|o| !o.spec.is_bounded()) {
        return Err(RenderError::Unsupported {
            object: o.name.clone(),
            reason: PRIORITY_NEEDS_BOUNDS,
        });
    }
    if let Some(o) = scene
        .objects
        .iter()
        .find(|o| matches!(o.spec, ShapeSpec::TileSet { .. }))
    {
        return Err(RenderError::Unsupported {
            object: o.name.clone(),
            reason: PRIORITY_NO_TILE_SETS,
        });
    }
    let world = control.world(scene);
    let tasks = tasks(scene);
    let (pieces, made) = subdivide(scene, &camera, &tasks, world.footprints(), control);
    if control.cancelled() {
        return Err(RenderError::Cancelled);
    }
    let nearest = resolve(scene, &pieces);
    let visible = number_visible(&pieces, &nearest);
    let non_finite = AtomicU64::new(0);
    let shaded = shade_visible(
        (&world, &camera, &tracer),
        &tasks,
        &pieces,
        &visible,
        control,
        &non_finite,
    );
    if control.cancelled() {
        return Err(RenderError::Cancelled);
    }
    let fb = composite(&world, &camera, &nearest, &visible, &shaded);
    let stats = RenderStats {
        primary_rays: 0,
        pieces: made,
        non_finite: non_finite.into_inner(),
    };
    Ok((fb, stats))
}

/// Phase 1: every task subdivided into pieces (in batches of consecutive tasks, in
/// parallel), with their footprints when `footprints`; returns each batch's pieces and
/// fragments, and how many pieces were drawn.
fn subdivide(
    scene: &Scene,
    camera: &Camera,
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

/// Phase 2, visibility: each pixel keeps the nearest fragment (the first of equally near
/// ones, in task order).
fn resolve(scene: &Scene, pieces: &[Pieces]) -> Nearest {
    let n = scene.settings.width as usize * scene.settings.height as usize;
    let mut nearest = vec![(f64::INFINITY, u32::MAX, u32::MAX); n];
    for (b, p) in pieces.iter().enumerate() {
        for f in &p.fragments {
            let e = &mut nearest[f.index as usize];
            if f.depth < e.0 {
                *e = (f.depth, b as u32, f.piece);
            }
        }
    }
    nearest
}

/// Every piece gets a global number (batch by batch), and the visible ones are listed in
/// the order pixels first keep them.
fn number_visible(pieces: &[Pieces], nearest: &Nearest) -> Visible {
    let mut first = Vec::with_capacity(pieces.len());
    let mut count = 0usize;
    for p in pieces {
        first.push(count);
        count += p.uvs.len();
    }
    let mut slot = vec![u32::MAX; count];
    let mut visible = Vec::new();
    for &(_, b, piece) in nearest {
        if b != u32::MAX {
            let g = &mut slot[first[b as usize] + piece as usize];
            if *g == u32::MAX {
                *g = visible.len() as u32;
                visible.push((b, piece));
            }
        }
    }
    Visible {
        first,
        slot,
        visible,
    }
}

/// Phase 3: the visible pieces shaded in parallel, one item each, so a task with many
/// visible pieces does not hold up the rest (a terrain's pieces come from 100,000
/// one-face tasks, a Bezier figure's from a few crowded ones).
fn shade_visible(
    (world, camera, tracer): (&SceneWorld<'_>, &Camera, &Whitted),
    tasks: &[Task],
    pieces: &[Pieces],
    visible: &Visible,
    control: &Control<'_>,
    non_finite: &AtomicU64,
) -> Vec<Option<Pixel>> {
    let scene = world.scene();
    let scales: Vec<f64> = scene
        .objects
        .iter()
        .map(|o| o.bounds().max_extent_abs().min(f64::MAX))
        .collect();
    visible
        .visible
        .par_iter()
        .with_max_len(SHADE_JOB)
        .map(|&(b, piece)| {
            if control.cancelled() {
                return None;
            }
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
        })
        .collect()
}

/// Phase 4: each pixel its kept piece's shade, or the background, in parallel.
fn composite(
    world: &SceneWorld<'_>,
    camera: &Camera,
    nearest: &Nearest,
    visible: &Visible,
    shaded: &[Option<Pixel>],
) -> Framebuffer {
    let s = world.scene().settings;
    let width = s.width as usize;
    let pixels: Vec<Pixel> = nearest
        .par_iter()
        .with_max_len(COMPOSITE_JOB)
        .enumerate()
        .map(|(i, &(_, b, piece))| {
            let kept = (b != u32::MAX)
                .then(|| shaded[visible.slot[visible.first[b as usize] + piece as usize] as usize])
                .flatten();
            kept.unwrap_or_else(|| {
                let (x, y) = ((i % width) as u32, (i / width) as u32);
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
    Framebuffer::from_pixels(s.width, s.height, pixels)
}

/// The work units: every part of every object, square domains cut 4 x 4 so the two
/// threads share even a single large surface; each mesh face one task.
fn tasks(scene: &Scene) -> Vec<Task> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        for part in o.shape().parts().iter() {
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
