//! The scene as the shading step sees it: objects found through a BVH, bump mapping and
//! textures applied at shaded hits.

use glam::DVec2;
use glam::DVec3;
use texfrac_geometry::{BasicHit, Bvh, Hit, Ray, RayDifferential};
use texfrac_scene::texture::Footprint;
use texfrac_scene::{Object, Scene};
use texfrac_shading::{Light, Material, World};

/// A [`Scene`] ready for rays: its bounded objects in a [`Bvh`] (SAH), unbounded ones
/// (infinite planes) tested apart, both in object order on ties. Scenes of at most
/// [`SceneWorld::LINEAR_UP_TO`] bounded objects are scanned instead: a tree over so few
/// boxes prunes nothing a box test would not, and its walk costs more than the tests.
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
    /// The BVH's primitive `k` is `bounded[k]`: an object and its index.
    bounded: Vec<(u32, &'s Object)>,
    /// The objects scanned in file order: all of them without a BVH, else those without
    /// finite bounds.
    scanned: Vec<(u32, &'s Object)>,
    /// Whether some material reads its texture or bump through a filter: without one, a
    /// hit's footprint would feed no lookup, and it is not computed.
    footprints: bool,
}

impl<'s> SceneWorld<'s> {
    /// Most bounded objects that are scanned rather than put in a BVH: two of the BVH's
    /// leaves (4 objects each). Measured on the quadrics figure (3 bounded objects, 16
    /// samples a pixel): the scan is 12% faster than a one-leaf tree.
    pub const LINEAR_UP_TO: usize = 8;

    /// Builds the BVH over `scene`'s objects (or scans a scene of few objects).
    pub fn new(scene: &'s Scene) -> Self {
        let (bounded, scanned): (Vec<_>, Vec<_>) =
            Self::numbered(scene).partition(|(_, o)| o.bounds().is_finite());
        if bounded.len() <= Self::LINEAR_UP_TO {
            return Self::linear(scene);
        }
        let boxes: Vec<_> = bounded.iter().map(|(_, o)| o.bounds()).collect();
        SceneWorld {
            scene,
            bvh: Some(Bvh::build(&boxes)),
            bounded,
            scanned,
            footprints: filters_any(scene),
        }
    }

    /// Tests every object in turn (the reference path).
    pub fn linear(scene: &'s Scene) -> Self {
        SceneWorld {
            scene,
            bvh: None,
            bounded: Vec::new(),
            scanned: Self::numbered(scene).collect(),
            footprints: filters_any(scene),
        }
    }

    fn numbered(scene: &'s Scene) -> impl Iterator<Item = (u32, &'s Object)> {
        (0u32..).zip(&scene.objects)
    }

    /// The scene.
    pub fn scene(&self) -> &'s Scene {
        self.scene
    }

    /// Whether some material filters its lookups, so hits need their footprints.
    pub(crate) fn footprints(&self) -> bool {
        self.footprints
    }

    fn object(&self, id: u32) -> &'s Object {
        &self.scene.objects[id as usize]
    }

    /// The nearest object hit in `(0, t_max)`, the lowest-numbered on a tie.
    fn nearest(&self, ray: &Ray, t_max: f64) -> Option<(u32, BasicHit)> {
        let inv = DVec3::ONE / ray.dir;
        let mut best: Option<(u32, BasicHit)> = None;
        let mut t_near = t_max;
        // In file order, asking each object for a strictly nearer hit keeps the first of
        // equally near ones.
        for &(i, o) in &self.scanned {
            if o.bounds()
                .hit_interval_inv(ray.origin, inv, t_near)
                .is_none()
            {
                continue;
            }
            if let Some(b) = o.shape().basic_intersect(ray, t_near) {
                t_near = b.t;
                best = Some((i, b));
            }
        }
        if let Some(bvh) = &self.bvh {
            // The tree visits objects out of file order: each is asked for hits up to and
            // including the nearest so far, and wins a tie when it comes first in the file.
            bvh.closest(ray, t_near, |k, tn| {
                let (i, o) = self.bounded[k as usize];
                o.bounds().hit_interval_inv(ray.origin, inv, tn)?;
                let b = o.shape().basic_intersect(ray, next_up(tn))?;
                let wins = match best {
                    None => b.t < tn,
                    Some((j, ref bb)) => b.t < bb.t || (b.t == bb.t && i < j),
                };
                if wins {
                    best = Some((i, b));
                }
                (b.t < tn).then_some(b.t)
            });
        }
        best
    }
}

impl SceneWorld<'_> {
    /// The nearest hit's full record, with the footprint `diff` makes there and the
    /// shading step's bump when `bumped`: built in place, since a record is large and
    /// every camera ray makes one.
    #[inline]
    fn hit(
        &self,
        ray: &Ray,
        t_max: f64,
        bumped: bool,
        diff: Option<&RayDifferential>,
    ) -> Option<Hit> {
        let (i, b) = self.nearest(ray, t_max)?;
        let mut out = None;
        let h = out.insert(self.object(i).shape().hit_record(ray, &b));
        h.object_id = i;
        // Shapes report no footprint: it is written only when there is one, since
        // assigning even `None` copies the whole field.
        if let Some(d) = diff.filter(|_| self.footprints) {
            h.differentials = d.at_hit(ray, h);
        }
        if bumped {
            self.bump(h);
        }
        out
    }
}

/// Whether any material of `scene` reads a texture or a bump through a filter (not a
/// point lookup).
fn filters_any(scene: &Scene) -> bool {
    scene.materials.iter().any(|m| {
        m.texture
            .as_ref()
            .is_some_and(|l| !l.texture.is_point_filter())
            || m.bump.as_ref().is_some_and(|b| !b.is_point_filter())
    })
}

/// Where a lookup at `hit` is centred and its footprint in `(u, v)`: the hit's own `(u, v)`
/// and none (a point lookup) without differentials or for a point filter (`filtered`
/// false), else the pixel's centre (`HitDifferentials::pixel_uv`) and its steps.
fn lookup_at(hit: &Hit, filtered: bool) -> (DVec2, Footprint) {
    match hit.differentials {
        Some(d) if filtered => (d.pixel_uv(hit.uv), Footprint::new(d.duvdx, d.duvdy)),
        _ => (hit.uv, Footprint::POINT),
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
        self.hit(ray, t_max, false, None)
    }

    fn shading_hit_with(
        &self,
        ray: &Ray,
        t_max: f64,
        diff: Option<&RayDifferential>,
    ) -> Option<Hit> {
        self.hit(ray, t_max, true, diff)
    }

    fn normal_derivatives(&self, hit: &Hit) -> (DVec3, DVec3) {
        self.object(hit.object_id)
            .shape()
            .normal_derivatives(hit.part, hit.uv)
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        let inv = DVec3::ONE / ray.dir;
        let blocks = |o: &Object| {
            o.bounds()
                .hit_interval_inv(ray.origin, inv, t_max)
                .is_some()
                && o.shape().occluded(ray, t_max)
        };
        let tree = |bvh: &Bvh| bvh.any(ray, t_max, |k, _| blocks(self.bounded[k as usize].1));
        self.scanned.iter().any(|&(_, o)| blocks(o)) || self.bvh.as_ref().is_some_and(tree)
    }

    /// Blinn's perturbed normal from the object's bump function, read over the hit's
    /// footprint by the bump's filter, with `F`'s parameter gradient carried to `(u, v)` by
    /// the chain rule (the one bump step: the ray tracer's hits and the visible-priority
    /// renderer's pieces both come through here).
    #[inline]
    fn bump(&self, hit: &mut Hit) {
        let o = self.object(hit.object_id);
        let bump = self.scene.materials[o.material].bump.as_ref();
        let (uv, duv) = lookup_at(hit, bump.is_some_and(|b| !b.is_point_filter()));
        let frame = (hit.dpdu, hit.dpdv, hit.ng);
        if let Some(ns) = o.bumped_normal(bump, hit.part, (uv, &duv), frame) {
            hit.ns = ns;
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
                let (uv, duv) = lookup_at(hit, !layer.texture.is_point_filter());
                let fp = s.texture_footprint(&duv);
                layer.blend_filtered(m.phong.color, s.texture_point(uv), &fp)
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
