//! Our shapes inside Embree's BVH as user geometry (through `embree4-rs`): a whole
//! figure traced by Embree's traversal calling our intersectors must give the picture our
//! own traversal gives.

use embree4_rs::geometry::{UserGeometry, UserGeometryImpl};
use embree4_rs::{Device, Scene, SceneOptions};
use embree4_sys::{RTCBounds, RTCRayHit, RTCRayQueryContext};
use glam::DVec3;
use serde::Serialize;
use texfrac_geometry::{Aabb, Ray, Shape};
use texfrac_render::SceneWorld;
use texfrac_shading::World;

use crate::rt::{f32_exact, single_ray};

/// `b` as Embree's f32 box, widened by a millionth before rounding to f32 (relative
/// rounding error 6e-8), so the box still holds the shape.
fn embree_bounds(b: &Aabb) -> RTCBounds {
    let down = |v: f64| (v - v.abs() * 1e-6 - 1e-30) as f32;
    let up = |v: f64| (v + v.abs() * 1e-6 + 1e-30) as f32;
    RTCBounds {
        lower_x: down(b.min.x),
        lower_y: down(b.min.y),
        lower_z: down(b.min.z),
        align0: 0.0,
        upper_x: up(b.max.x),
        upper_y: up(b.max.y),
        upper_z: up(b.max.z),
        align1: 0.0,
    }
}

/// One of our shapes as Embree user data. `embree4-rs` copies the user data bitwise on
/// every callback (`ptr::read`), so it must be plain data with no destructor: a
/// reference, which is `Copy`. Public for the benchmark that races Embree's BVH over our
/// shapes against ours (crates/bench).
#[derive(Clone, Copy)]
pub struct OurShape<'a> {
    /// The shape whose tests Embree calls.
    pub shape: &'a dyn Shape,
    /// Answer only what `rtcIntersect1` answers of its own geometry (the distance, by
    /// [`Shape::basic_intersect`]), leaving the normal and `(u, v)` unset, as a race
    /// between the two BVHs needs; else the full hit record's normal and `(u, v)`.
    pub basic: bool,
}

impl UserGeometryImpl for OurShape<'_> {
    fn bounds(&self) -> RTCBounds {
        embree_bounds(&self.shape.bounds())
    }

    fn intersect(
        &self,
        geom_id: u32,
        prim_id: u32,
        _ctx: &RTCRayQueryContext,
        ray_hit: &mut RTCRayHit,
    ) {
        let r = &ray_hit.ray;
        let ray = Ray::new(
            DVec3::new(r.org_x.into(), r.org_y.into(), r.org_z.into()),
            DVec3::new(r.dir_x.into(), r.dir_y.into(), r.dir_z.into()),
        );
        let t_max = f64::from(r.tfar);
        let (t, record) = if self.basic {
            match self.shape.basic_intersect(&ray, t_max) {
                Some(b) => (b.t, None),
                None => return,
            }
        } else {
            match self.shape.intersect(&ray, t_max) {
                Some(h) => (h.t, Some(h)),
                None => return,
            }
        };
        let t = t as f32;
        // f32 rounding may take t to tfar itself; Embree keeps the nearest hit.
        if t < ray_hit.ray.tfar && t > ray_hit.ray.tnear {
            ray_hit.ray.tfar = t;
            if let Some(h) = record {
                ray_hit.hit.Ng_x = h.ng.x as f32;
                ray_hit.hit.Ng_y = h.ng.y as f32;
                ray_hit.hit.Ng_z = h.ng.z as f32;
                ray_hit.hit.u = h.uv.x as f32;
                ray_hit.hit.v = h.uv.y as f32;
            }
            ray_hit.hit.primID = prim_id;
            ray_hit.hit.geomID = geom_id;
        }
    }
}

/// How the two traversals agree on a figure's primary rays.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MixedAgreement {
    /// Figure.
    pub figure: String,
    /// Pixels (one primary ray each).
    pub pixels: u64,
    /// Pixels where one traversal saw an object and the other another or none.
    pub object_mismatches: u64,
    /// Of those, pixels where our two nearest objects' distances are within f32
    /// rounding (a tie Embree's f32 `tfar` cannot break).
    pub ties: u64,
    /// Largest `|t_embree - t_ours| / t_ours` where both saw the same object.
    pub t_rel_max: f64,
    /// Object index + 1 per pixel by our traversal (0 for background).
    #[serde(skip)]
    pub ours: Vec<u32>,
    /// The same by Embree's traversal.
    #[serde(skip)]
    pub embree: Vec<u32>,
}

/// Traces figure `name`'s primary rays at `width x height` through our scene and
/// through an Embree scene holding each object as user geometry.
pub fn mixed_scene(name: &str, width: u32, height: u32) -> Result<MixedAgreement, String> {
    let fig = texfrac_scene::figure(name).ok_or_else(|| format!("no figure `{name}`"))?;
    let mut scene = fig.scene().map_err(|e| e.to_string())?;
    scene.settings.width = width;
    scene.settings.height = height;
    let camera = scene.build_camera().map_err(|e| e.to_string())?;
    let world = SceneWorld::new(&scene);
    let device = Device::try_new(None).map_err(|e| e.to_string())?;
    let es = Scene::try_new(device, SceneOptions::default()).map_err(|e| e.to_string())?;
    let data: Vec<OurShape<'_>> = scene
        .objects
        .iter()
        .map(|o| OurShape {
            shape: o.shape(),
            basic: false,
        })
        .collect();
    // Geometries must stay alive (and `data` must not move) until the scene is dropped.
    let mut geoms = Vec::new();
    for d in &data {
        let g = UserGeometry::try_new(&es.device, d).map_err(|e| e.to_string())?;
        es.attach_geometry(&g).map_err(|e| e.to_string())?;
        geoms.push(g);
    }
    let es = es.commit().map_err(|e| e.to_string())?;
    let mut out = MixedAgreement {
        figure: name.to_owned(),
        ..Default::default()
    };
    for y in 0..height {
        for x in 0..width {
            // Both traversals get the same f32-exact ray.
            let ray = f32_exact(camera.primary_ray(x, y));
            let ours = world.intersect(&ray, f64::INFINITY);
            let rt = single_ray(ray.origin, ray.dir, f32::INFINITY);
            let theirs = es.intersect_1(rt, None).map_err(|e| e.to_string())?;
            let a = ours.as_ref().map_or(0, |h| h.object_id + 1);
            let b = theirs.map_or(0, |h| h.hit.geomID + 1);
            out.pixels += 1;
            out.ours.push(a);
            out.embree.push(b);
            if a != b {
                out.object_mismatches += 1;
                // A tie: the other object's hit is within f32 rounding of ours.
                let ta = ours.as_ref().map_or(f64::INFINITY, |h| h.t);
                let tb = theirs.map_or(f64::INFINITY, |h| f64::from(h.ray.tfar));
                if (ta - tb).abs() <= 4.0 * f64::from(f32::EPSILON) * ta.min(tb) {
                    out.ties += 1;
                }
            } else if let (Some(h), Some(e)) = (ours, theirs) {
                let rel = (f64::from(e.ray.tfar) - h.t).abs() / h.t;
                out.t_rel_max = out.t_rel_max.max(rel);
            }
        }
    }
    drop(es);
    drop(geoms);
    Ok(out)
}
