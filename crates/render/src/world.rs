//! The scene as the shading step sees it: objects found through a BVH, bump mapping and
//! textures applied at shaded hits.

use glam::DVec3;
use texfrac_geometry::{BasicHit, Bvh, Hit, Ray};
use texfrac_scene::{Object, Scene};
use texfrac_shading::{Light, Material, World};
use texfrac_texture::blinn_normal;

/// A [`Scene`] ready for rays: its bounded objects in a [`Bvh`] (SAH), unbounded ones
/// (infinite planes) tested apart, both in object order on ties.
///
/// Every query gives the answer a linear scan over the objects in file order would: the
/// nearest hit, and of hits at the same distance the first object's.
/// [`SceneWorld::linear`] is that scan, kept as the reference (tests hold the two to the
/// same bits; `tools/bench` times them against each other).
#[derive(Debug)]
pub struct SceneWorld<'s> {
    scene: &'s Scene,
    /// `None`: the linear scan.
    bvh: Option<Bvh>,
    /// The BVH's primitive `k` is object `bounded[k]`.
    bounded: Vec<u32>,
    /// Objects without finite bounds, in order.
    unbounded: Vec<u32>,
}

impl<'s> SceneWorld<'s> {
    /// Builds the BVH over `scene`'s objects.
    pub fn new(scene: &'s Scene) -> Self {
        let (bounded, unbounded): (Vec<u32>, Vec<u32>) = (0..scene.objects.len() as u32)
            .partition(|&i| scene.objects[i as usize].bounds().is_finite());
        let boxes: Vec<_> = bounded
            .iter()
            .map(|&i| scene.objects[i as usize].bounds())
            .collect();
        SceneWorld {
            scene,
            bvh: Some(Bvh::build(&boxes)),
            bounded,
            unbounded,
        }
    }

    /// Tests every object in turn (the reference path).
    pub fn linear(scene: &'s Scene) -> Self {
        SceneWorld {
            scene,
            bvh: None,
            bounded: Vec::new(),
            unbounded: (0..scene.objects.len() as u32).collect(),
        }
    }

    /// The scene.
    pub fn scene(&self) -> &'s Scene {
        self.scene
    }

    fn object(&self, id: u32) -> &'s Object {
        &self.scene.objects[id as usize]
    }

    /// The nearest object hit in `(0, t_max)`, the lowest-numbered on a tie.
    fn nearest(&self, ray: &Ray, t_max: f64) -> Option<(u32, BasicHit)> {
        let inv = DVec3::ONE / ray.dir;
        let mut best: Option<(u32, BasicHit)> = None;
        let mut t_near = t_max;
        // A hit at exactly `t_near` still wins when its object comes first, so each
        // object is asked for hits up to and including `t_near` (the first hit must be
        // nearer than `t_max`).
        let mut test = |i: u32, t_near: &mut f64| {
            let o = self.object(i);
            o.bounds().hit_interval_inv(ray.origin, inv, *t_near)?;
            let b = o.shape().basic_intersect(ray, next_up(*t_near))?;
            let wins = match best {
                None => b.t < *t_near,
                Some((j, ref bb)) => b.t < bb.t || (b.t == bb.t && i < j),
            };
            if wins {
                *t_near = b.t;
                best = Some((i, b));
            }
            Some(b.t)
        };
        for &i in &self.unbounded {
            test(i, &mut t_near);
        }
        if let Some(bvh) = &self.bvh {
            bvh.closest(ray, t_near, |k, tn| {
                let mut t = tn;
                test(self.bounded[k as usize], &mut t);
                (t < tn).then_some(t)
            });
        }
        best
    }
}

/// The next `f64` above a non-negative `t` (infinity stays).
fn next_up(t: f64) -> f64 {
    if t.is_finite() {
        f64::from_bits(t.to_bits() + 1)
    } else {
        t
    }
}

impl World for SceneWorld<'_> {
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        self.nearest(ray, t_max).map(|(i, b)| {
            let mut h = self.object(i).shape().hit_record(ray, &b);
            h.object_id = i;
            h
        })
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        let inv = DVec3::ONE / ray.dir;
        let blocks = |i: u32| {
            let o = self.object(i);
            o.bounds()
                .hit_interval_inv(ray.origin, inv, t_max)
                .is_some()
                && o.shape().occluded(ray, t_max)
        };
        self.unbounded.iter().any(|&i| blocks(i))
            || self
                .bvh
                .as_ref()
                .is_some_and(|bvh| bvh.any(ray, t_max, |k, _| blocks(self.bounded[k as usize])))
    }

    /// Blinn's perturbed normal from the object's bump function, with `F`'s parameter
    /// gradient carried to `(u, v)` by the chain rule (the one bump step: the ray tracer's
    /// hits and the visible-priority renderer's pieces both come through here).
    fn bump(&self, hit: &mut Hit) {
        let o = self.object(hit.object_id);
        let bump = &self.scene.materials[o.material].bump;
        if let (Some(bump), Some(s)) = (bump, o.surface_for(hit.part)) {
            let (_, grad) = bump.eval(s.params.at(hit.uv), &s.map);
            let g = grad * s.params.scale;
            hit.ns = blinn_normal(hit.dpdu, hit.dpdv, hit.ng, g.x, g.y);
        }
    }

    fn material(&self, object_id: u32) -> &Material {
        &self.scene.materials[self.object(object_id).material].phong
    }

    fn albedo(&self, hit: &Hit) -> DVec3 {
        let o = self.object(hit.object_id);
        let m = &self.scene.materials[o.material];
        if let Some(r) = &m.ramp {
            return r.at(hit.p.y);
        }
        match (&m.texture, o.surface_for(hit.part)) {
            (Some(layer), Some(s)) => {
                layer.blend(m.phong.color, s.map.to_texture(s.params.at(hit.uv)))
            }
            _ => m.phong.color,
        }
    }

    fn lights(&self) -> &[Light] {
        &self.scene.lights
    }

    fn ambient(&self) -> DVec3 {
        self.scene.ambient
    }

    fn background(&self, _dir: DVec3) -> DVec3 {
        self.scene.background
    }
}
