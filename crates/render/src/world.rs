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
    /// Whether some object's shape shares work between coherent rays.
    packets: bool,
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
            packets: packets_pay(scene),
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
            packets: packets_pay(scene),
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

    /// Whether tracing coherent rays together ([`SceneWorld::shading_hits`],
    /// [`World::occluded_packet`]) pays here: when some object's shape shares work between
    /// them ([`Shape::gains_from_packets`](texfrac_geometry::Shape::gains_from_packets)).
    /// Elsewhere packets give the same bits at a cost (copies, and shading twice to learn
    /// the shadow rays).
    pub(crate) fn packets_pay(&self) -> bool {
        self.packets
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
            bvh.closest(ray, t_near, |k, tn| self.offer(ray, inv, k, tn, &mut best));
        }
        best
    }

    /// Offers the tree's object `k` to `best`, the ray's nearest hit so far, for the
    /// tree's walk (which answers it the distance to go on with). The tree visits objects
    /// out of file order: each is asked for hits up to and including the nearest so far,
    /// and wins a tie when it comes first in the file.
    #[inline(always)]
    fn offer(
        &self,
        ray: &Ray,
        inv: DVec3,
        k: u32,
        tn: f64,
        best: &mut Option<(u32, BasicHit)>,
    ) -> Option<f64> {
        let (i, o) = self.bounded[k as usize];
        o.bounds().hit_interval_inv(ray.origin, inv, tn)?;
        let b = o.shape().basic_intersect(ray, next_up(tn))?;
        let wins = match best {
            None => b.t < tn,
            Some((j, bb)) => b.t < bb.t || (b.t == bb.t && i < *j),
        };
        if wins {
            *best = Some((i, b));
        }
        (b.t < tn).then_some(b.t)
    }

    /// [`SceneWorld::nearest`] for up to [`Bvh::PACKET`] rays at once, `best[k]` for
    /// `rays[k]`, the same bits: each scanned object tests, as one packet, the rays whose
    /// bounds test it passes, with each ray's nearest distance so far, and the tree is
    /// walked by the packet.
    fn nearest_packet(&self, rays: &[Ray], best: &mut [Option<(u32, BasicHit)>; Bvh::PACKET]) {
        let inv = inverses(rays);
        let mut t_near = [f64::INFINITY; Bvh::PACKET];
        *best = [None; Bvh::PACKET];
        let mut found = [None; Bvh::PACKET];
        for &(i, o) in &self.scanned {
            let some = SomeRays::of(o, rays, &inv, |k| Some(t_near[k]));
            let hits = &mut found[..some.count];
            o.shape()
                .basic_intersect_packet(some.rays(), some.t_max(), hits);
            for (&k, hit) in some.lanes().iter().zip(hits.iter()) {
                if let Some(b) = hit {
                    t_near[k] = b.t;
                    best[k] = Some((i, *b));
                }
            }
        }
        if let Some(bvh) = &self.bvh {
            let mut ignored = [None; Bvh::PACKET];
            let test = |k: usize, prim, tn| self.offer(&rays[k], inv[k], prim, tn, &mut best[k]);
            bvh.closest_packet(rays, &t_near[..rays.len()], test, &mut ignored);
        }
    }

    /// [`World::occluded`] for up to [`Bvh::PACKET`] rays at once: each scanned object
    /// tests, as one packet, the rays still unblocked whose bounds test it passes.
    fn occluded_few(&self, rays: &[Ray], t_max: &[f64], blocked: &mut [bool]) {
        let inv = inverses(rays);
        blocked.fill(false);
        let mut answers = [false; Bvh::PACKET];
        for &(_, o) in &self.scanned {
            let some = SomeRays::of(o, rays, &inv, |k| (!blocked[k]).then_some(t_max[k]));
            let answers = &mut answers[..some.count];
            o.shape()
                .occluded_packet(some.rays(), some.t_max(), answers);
            for (&k, &b) in some.lanes().iter().zip(answers.iter()) {
                blocked[k] |= b;
            }
        }
        for (k, b) in blocked.iter_mut().enumerate() {
            *b = *b || self.tree_blocks(&rays[k], inv[k], t_max[k]);
        }
    }

    /// Whether an object of the tree blocks `ray` (whose direction's reciprocal is `inv`)
    /// before `t_max`.
    fn tree_blocks(&self, ray: &Ray, inv: DVec3, t_max: f64) -> bool {
        self.bvh.as_ref().is_some_and(|bvh| {
            bvh.any(ray, t_max, |k, _| {
                blocks(self.bounded[k as usize].1, ray, inv, t_max)
            })
        })
    }

    /// Each ray's nearest hit as [`World::shading_hit_with`] gives it at `t_max` infinite
    /// and with the differential `diff`, bit for bit: `hits[k]` for `rays[k]`, at most
    /// [`Bvh::PACKET`] of them, found together ([`SceneWorld::nearest_packet`]). A pixel's
    /// samples are such a packet.
    pub(crate) fn shading_hits(
        &self,
        rays: &[Ray],
        diff: &RayDifferential,
        hits: &mut [Option<Hit>],
    ) {
        let mut nearest = [None; Bvh::PACKET];
        self.nearest_packet(rays, &mut nearest);
        for ((out, ray), found) in hits.iter_mut().zip(rays).zip(&nearest) {
            *out = None;
            if let Some((i, b)) = found {
                self.record(out, ray, *i, b, true, Some(diff));
            }
        }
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
        self.record(&mut out, ray, i, &b, bumped, diff);
        out
    }

    /// Writes into `out` the full record of object `i`'s hit `b` on `ray`, with the
    /// footprint `diff` makes there and the shading step's bump when `bumped`.
    #[inline(always)]
    fn record(
        &self,
        out: &mut Option<Hit>,
        ray: &Ray,
        i: u32,
        b: &BasicHit,
        bumped: bool,
        diff: Option<&RayDifferential>,
    ) {
        let h = out.insert(self.object(i).shape().hit_record(ray, b));
        h.object_id = i;
        // Shapes report no footprint: it is written only when there is one, since
        // assigning even `None` copies the whole field.
        if let Some(d) = diff.filter(|_| self.footprints) {
            h.differentials = d.at_hit(ray, h);
        }
        if bumped {
            self.bump(h);
        }
    }
}

/// Whether object `o` blocks `ray` (whose direction's reciprocal is `inv`) before `t_max`:
/// its bounds first, then its shape.
fn blocks(o: &Object, ray: &Ray, inv: DVec3, t_max: f64) -> bool {
    o.bounds()
        .hit_interval_inv(ray.origin, inv, t_max)
        .is_some()
        && o.shape().occluded(ray, t_max)
}

/// The reciprocals of the directions of up to [`Bvh::PACKET`] rays (1 past the last).
fn inverses(rays: &[Ray]) -> [DVec3; Bvh::PACKET] {
    std::array::from_fn(|k| rays.get(k).map_or(DVec3::ONE, |r| DVec3::ONE / r.dir))
}

/// Of a packet, the rays an object is to test: those with a distance to go (`limit(k)`
/// for ray `k`) whose box test against the object's bounds passes before it, with their
/// distances and their places in the packet.
struct SomeRays {
    rays: [Ray; Bvh::PACKET],
    t_max: [f64; Bvh::PACKET],
    lanes: [usize; Bvh::PACKET],
    count: usize,
}

impl SomeRays {
    #[inline(always)]
    fn of(
        o: &Object,
        rays: &[Ray],
        inv: &[DVec3; Bvh::PACKET],
        limit: impl Fn(usize) -> Option<f64>,
    ) -> Self {
        let mut some = SomeRays {
            rays: [rays[0]; Bvh::PACKET],
            t_max: [0.0; Bvh::PACKET],
            lanes: [0; Bvh::PACKET],
            count: 0,
        };
        let bounds = o.bounds();
        for (k, ray) in rays.iter().enumerate() {
            let Some(t) = limit(k) else { continue };
            if bounds.hit_interval_inv(ray.origin, inv[k], t).is_some() {
                let m = some.count;
                (some.rays[m], some.t_max[m], some.lanes[m]) = (*ray, t, k);
                some.count += 1;
            }
        }
        some
    }

    fn rays(&self) -> &[Ray] {
        &self.rays[..self.count]
    }

    fn t_max(&self) -> &[f64] {
        &self.t_max[..self.count]
    }

    fn lanes(&self) -> &[usize] {
        &self.lanes[..self.count]
    }
}

/// Whether some object of `scene` has a shape that shares work between coherent rays.
fn packets_pay(scene: &Scene) -> bool {
    scene.objects.iter().any(|o| o.shape().gains_from_packets())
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
        self.scanned
            .iter()
            .any(|&(_, o)| blocks(o, ray, inv, t_max))
            || self.tree_blocks(ray, inv, t_max)
    }

    fn occluded_packet(&self, rays: &[Ray], t_max: &[f64], blocked: &mut [bool]) {
        assert_eq!(rays.len(), t_max.len(), "a t_max for each ray");
        assert_eq!(rays.len(), blocked.len(), "an answer for each ray");
        let n = Bvh::PACKET;
        for ((r, t), b) in rays
            .chunks(n)
            .zip(t_max.chunks(n))
            .zip(blocked.chunks_mut(n))
        {
            self.occluded_few(r, t, b);
        }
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
            return r.at(o.ramp_height(hit.p));
        }
        match (&m.texture, o.surface_for(hit.part)) {
            (Some(layer), Some(s)) => {
                let (uv, duv) = lookup_at(hit, !layer.texture.is_point_filter());
                let fp = s.texture_footprint(&duv);
                layer.blend_filtered(m.phong.color, s.texture_point(uv), &fp)
            }
            _ => o.base_color(m, hit.part),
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

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg32;
    use texfrac_scene::{FIGURES, parse_scene};

    use super::*;

    /// Thirty spheres in a row of pairs, each pair's two coincident (ties between
    /// objects), over an infinite floor: enough objects for the tree.
    fn many_objects() -> Scene {
        let mut text = String::from(
            "[camera]\neye = [0.0, 4.0, 12.0]\nlook_at = [0.0, 0.5, 0.0]\nfov_deg = 50.0\n\
             [render]\nwidth = 64\nheight = 48\n\
             [[light]]\ntype = \"point\"\nposition = [4.0, 9.0, 6.0]\n\
             [[object]]\nshape = \"plane\"\n",
        );
        for k in 0..30 {
            let (x, z) = (f64::from(k % 6) - 2.5, f64::from(k / 6) - 2.0);
            let sphere = format!("shape = \"sphere\"\ncenter = [{x}, 0.3, {z}]\nradius = 0.55\n");
            text.push_str(&format!("[[object]]\n{sphere}[[object]]\n{sphere}"));
        }
        parse_scene(&text, "many.toml").unwrap()
    }

    /// A pixel's samples found together are the hits each finds alone, record for record
    /// (compared as printed, which tells every distinct `f64` apart), and shaded together
    /// (their shadow rays asked together) the colours each gets alone, bit for bit: on
    /// every figure and on a scene walked through the tree, each also scanned; packets of
    /// one pixel's jittered samples, of pixels far apart, and of every size up to sixteen.
    #[test]
    fn packets_of_samples_find_the_hits_single_rays_find() {
        let mut scenes: Vec<Scene> = FIGURES.iter().map(|f| f.scene().unwrap()).collect();
        scenes.push(many_objects());
        let mut rng = Pcg32::seed_from_u64(3);
        for (scene, linear) in scenes.iter().flat_map(|s| [(s, false), (s, true)]) {
            let world = if linear {
                SceneWorld::linear(scene)
            } else {
                SceneWorld::new(scene)
            };
            let (camera, tracer) = crate::prepare(scene).unwrap();
            let (w, h) = (
                f64::from(scene.settings.width),
                f64::from(scene.settings.height),
            );
            let diff = camera.ray_differential(0.5 * w, 0.5 * h).scaled(0.25);
            for round in 0..300 {
                let n = 1 + round % Bvh::PACKET;
                let (cx, cy) = (rng.random::<f64>() * w, rng.random::<f64>() * h);
                let rays: Vec<Ray> = (0..n)
                    .map(|_| match round % 3 {
                        0 => camera.ray_through(rng.random::<f64>() * w, rng.random::<f64>() * h),
                        _ => camera.ray_through(cx + rng.random::<f64>(), cy + rng.random::<f64>()),
                    })
                    .collect();
                let mut hits = [const { None }; Bvh::PACKET];
                world.shading_hits(&rays, &diff, &mut hits[..n]);
                let mut colours = [DVec3::ZERO; Bvh::PACKET];
                tracer.shade_packet(&world, &rays, &hits[..n], &mut colours[..n]);
                for ((ray, packed), colour) in rays.iter().zip(&hits).zip(colours) {
                    let alone = world.shading_hit_with(ray, f64::INFINITY, Some(&diff));
                    assert_eq!(format!("{packed:?}"), format!("{alone:?}"), "{ray:?}");
                    let seen = tracer.radiance_with(&world, ray, &diff);
                    assert_eq!(
                        colour.to_array().map(f64::to_bits),
                        seen.to_array().map(f64::to_bits)
                    );
                }
            }
        }
    }
}
