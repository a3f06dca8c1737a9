//! The comparison: the same seeded rays at one of our shapes and at Embree's
//! representation of it, tallied per ray family.

use glam::DVec3;
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg64;
#[cfg(feature = "embree")]
use rayon::prelude::*;
use serde::Serialize;
use texfrac_geometry::{Part, Ray, Shape};
use texfrac_report::Percentiles;

#[cfg(feature = "embree")]
use crate::rt::{Device, EmbreeError, SceneBuilder};

/// Unit roundoff of single precision, `2^-24`: Embree stores and computes in f32.
pub const F32_U: f64 = 1.0 / 16_777_216.0;

/// How Embree represents the shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Representation {
    /// Embree's own analytic primitive (sphere point, cone curve): agreement limited by
    /// single precision only.
    Analytic,
    /// A triangle tessellation inscribed in our surface, no point of it farther than
    /// `sagitta` from the surface (a bound computed for the tessellation).
    Tessellated {
        /// Largest distance between the tessellation and the true surface.
        sagitta: f64,
        /// Largest angle between a triangle's normal and the surface's, radians.
        normal_dev: f64,
    },
    /// The very same triangles as ours (our mesh is built from the f32 vertices given
    /// to Embree): agreement limited by single precision only.
    SameTriangles,
}

/// Embree's geometry for a case.
#[derive(Clone, Debug)]
pub enum EmbreeGeometry {
    /// Sphere points `(x, y, z, r)`.
    Spheres(Vec<[f32; 4]>),
    /// Capped cone segments.
    Cones(Vec<[[f32; 4]; 2]>),
    /// A triangle mesh.
    Triangles {
        /// Vertices.
        positions: Vec<[f32; 3]>,
        /// Indices.
        triangles: Vec<[u32; 3]>,
    },
}

/// One shape to compare.
pub struct Case {
    /// Name in the report.
    pub name: String,
    /// What it is, for the report.
    pub description: String,
    /// Our shape, in world space.
    pub ours: Box<dyn Shape>,
    /// Embree's stand-in.
    pub embree: EmbreeGeometry,
    /// How the two relate.
    pub representation: Representation,
    /// Centre and radius of a sphere bounding the shape: the scene scale `S`.
    pub center: DVec3,
    /// Bounding radius.
    pub scale: f64,
    /// Smallest radius of curvature of the surface (for the silhouette band); the scene
    /// scale for flat shapes.
    pub min_radius: f64,
    /// The surface's smallest radius of curvature near a point, when it varies (a cone
    /// toward its apex); `None` means [`Case::min_radius`] everywhere.
    pub radius_at: Option<fn(&Case, DVec3) -> f64>,
    /// Segments bounding a tessellation (its open rim, seams between parts), near which
    /// the tessellation and the surface part ways by up to the sagitta.
    pub boundary: Vec<(DVec3, DVec3)>,
    /// Circular edges of analytic solids (the rims where caps meet a body): centre, unit
    /// axis, radius. Hits within single-precision reach of a rim may land on either side.
    pub rims: Vec<(DVec3, DVec3, f64)>,
    /// For a tessellation: the `n` of its `n x n` grid per part and the shortest cell
    /// edge in world units, to tell hits near a mesh edge (where f32 rounding decides
    /// between neighbouring triangles, or lets a ray through at long range).
    pub grid: Option<(usize, f64)>,
    /// The surface's implicit distance (signed, exact in f64) for analytic shapes: an
    /// oracle independent of both intersectors that decides, when the two disagree by
    /// more than the threshold, which one left the surface.
    pub implicit: Option<Box<dyn Fn(DVec3) -> f64 + Send + Sync>>,
    /// Whether rays from inside make sense (a closed convex solid).
    pub closed: bool,
    /// `false` when Embree's stand-in is known to be inexact here (a cone curve with a
    /// zero radius): then only our side is judged, by the implicit oracle and the slips,
    /// and the comparison is reported for information.
    pub embree_trusted: bool,
    /// Whether the scene is built with `RTC_SCENE_FLAG_ROBUST`.
    pub robust: bool,
}

/// Families of rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RayFamily {
    /// From a sphere of radius `3 S` toward a uniform point of the bounding ball.
    Inward,
    /// From that sphere toward a random point of the surface.
    AtSurface,
    /// Nearly tangent: through a random surface point at 0.01 to 3 degrees to the
    /// tangent plane.
    Grazing,
    /// From inside a closed shape, uniform directions.
    Inside,
    /// Along a random axis (both signs), from outside the bounding box.
    AxisParallel,
    /// From `10^4 S` away toward a uniform point of the bounding ball.
    Far,
}

impl RayFamily {
    /// Every family, in report order.
    pub const ALL: [RayFamily; 6] = [
        RayFamily::Inward,
        RayFamily::AtSurface,
        RayFamily::Grazing,
        RayFamily::Inside,
        RayFamily::AxisParallel,
        RayFamily::Far,
    ];
}

fn unit_vector(rng: &mut impl Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length_squared();
        if l > 1e-6 && l <= 1.0 {
            return v / l.sqrt();
        }
    }
}

fn in_ball(rng: &mut impl Rng) -> DVec3 {
    unit_vector(rng) * rng.random_range(0.0f64..1.0).cbrt()
}

/// A random point of the shape's surface and its outward normal: a random part, and a
/// random `(u, v)` of it (barycentric for mesh faces).
fn surface_point(shape: &dyn Shape, parts: &[Part], rng: &mut impl Rng) -> SurfaceSample {
    loop {
        let part = parts[rng.random_range(0..parts.len())];
        let (mut u, mut v) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
        if matches!(part, Part::Face(_)) && u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let uv = glam::DVec2::new(u, v);
        if let Some(s) = shape.surface(part, uv) {
            return SurfaceSample {
                p: s.p,
                n: s.n,
                part,
                uv,
            };
        }
    }
}

/// A random point of a surface: where it is, the normal there, and its part and `(u, v)`.
struct SurfaceSample {
    p: DVec3,
    n: DVec3,
    part: Part,
    uv: glam::DVec2,
}

/// Rounds a ray to what Embree stores (f32 origin and direction), so both sides trace
/// exactly the same ray and differences are the intersectors' own.
fn f32_ray(origin: DVec3, dir: DVec3) -> Ray {
    Ray::new(
        origin.as_vec3().as_dvec3(),
        dir.normalize().as_vec3().as_dvec3(),
    )
}

/// A ray and, when it was aimed through a point of the surface, the distance to that
/// point: a correct intersector must hit at or before it.
#[derive(Clone, Copy, Debug)]
pub struct TestRay {
    /// The ray (f32-exact origin and direction).
    pub ray: Ray,
    /// Distance to the surface point it passes through and the cosine between the ray
    /// and the surface normal there, if it was aimed at one.
    pub target: Option<(f64, f64)>,
    /// The part and `(u, v)` of that point.
    pub target_at: Option<(Part, glam::DVec2)>,
}

fn aimed(origin: DVec3, at: &SurfaceSample) -> TestRay {
    let ray = f32_ray(origin, at.p - origin);
    let t = (at.p - ray.origin).dot(ray.dir) / ray.dir.length_squared();
    let cos = at.n.dot(ray.dir.normalize()).abs();
    TestRay {
        ray,
        target: Some((t, cos)),
        target_at: Some((at.part, at.uv)),
    }
}

fn free(ray: Ray) -> TestRay {
    TestRay {
        ray,
        target: None,
        target_at: None,
    }
}

/// `n` seeded rays of `family` at `case`.
pub fn rays(case: &Case, family: RayFamily, n: usize, seed: u64) -> Vec<TestRay> {
    let parts: Vec<Part> = case.ours.parts().iter().collect();
    let mut rng = Pcg64::seed_from_u64(seed ^ (family as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let (c, s) = (case.center, case.scale);
    (0..n)
        .map(|_| match family {
            RayFamily::Inward => {
                let o = c + 3.0 * s * unit_vector(&mut rng);
                free(f32_ray(o, c + s * in_ball(&mut rng) - o))
            }
            RayFamily::AtSurface => {
                let o = c + 3.0 * s * unit_vector(&mut rng);
                aimed(o, &surface_point(case.ours.as_ref(), &parts, &mut rng))
            }
            RayFamily::Grazing => {
                let at = surface_point(case.ours.as_ref(), &parts, &mut rng);
                let (p, nrm) = (at.p, at.n);
                let t = (unit_vector(&mut rng) - nrm * nrm.dot(unit_vector(&mut rng)))
                    .reject_from(nrm)
                    .normalize_or(nrm.any_orthonormal_vector());
                let angle = rng.random_range(0.01f64..3.0).to_radians();
                let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                let d = t * angle.cos() + nrm * (side * angle.sin());
                aimed(p - 3.0 * s * d, &at)
            }
            RayFamily::Inside => {
                let p = surface_point(case.ours.as_ref(), &parts, &mut rng).p;
                // A convex solid holds every point between its centre and its surface.
                let o = c.lerp(p, rng.random_range(0.05..0.95));
                free(f32_ray(o, unit_vector(&mut rng)))
            }
            RayFamily::AxisParallel => {
                let axis = rng.random_range(0..3usize);
                let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                let mut d = DVec3::ZERO;
                d[axis] = sign;
                let mut o = c + s * in_ball(&mut rng);
                o[axis] = c[axis] - sign * 3.0 * s;
                free(f32_ray(o, d))
            }
            RayFamily::Far => {
                let o = c + 1e4 * s * unit_vector(&mut rng);
                free(f32_ray(o, c + s * in_ball(&mut rng) - o))
            }
        })
        .collect()
}

/// The tally of one ray family on one case.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Tally {
    /// Rays fired.
    pub rays: u64,
    /// Both hit.
    pub both_hit: u64,
    /// Both missed.
    pub both_miss: u64,
    /// Only we hit, outside the silhouette band.
    pub ours_only: u64,
    /// Only Embree hit, outside the silhouette band.
    pub embree_only: u64,
    /// Mismatches inside the silhouette band, or (meshes) within single-precision reach
    /// of an edge, counted apart; also rays both hit on different sheets there.
    pub band_mismatches: u64,
    /// Rays aimed through a surface point that we missed or hit beyond it (only for
    /// analytic shapes and identical triangles, where the point is on both surfaces).
    pub slips_ours: u64,
    /// The same for Embree: rays that went through the surface (for meshes, through an
    /// edge between triangles).
    pub slips_embree: u64,
    /// Both hit, at distances differing by more than the threshold, and not explained
    /// by Embree leaving the surface (see `embree_off_surface`).
    pub t_over: u64,
    /// Both hit at distances differing by more than the threshold where the implicit
    /// oracle puts our point on the surface (within 1e-9 of the coordinates' magnitude)
    /// and Embree's ten times farther off it.
    pub embree_off_surface: u64,
    /// Largest distance of Embree's hit point from the surface, relative to `S`, by the
    /// implicit oracle (analytic shapes).
    pub embree_residual_max: f64,
    /// The same for our hit points.
    pub ours_residual_max: f64,
    /// `|t_ours - t_embree| / S`.
    pub t_error: Percentiles,
    /// `|t_ours - t_embree|` in units of the threshold's scale (see [`threshold`]).
    pub t_error_ulps: Percentiles,
    /// `|p_ours - p_embree| / S`.
    pub point_error: Percentiles,
    /// Angle between the geometric normals, degrees (unsigned: Embree's sign convention
    /// differs between primitive types).
    pub normal_error_deg: Percentiles,
}

impl Tally {
    /// Mismatches outside the band.
    pub fn mismatches(&self) -> u64 {
        self.ours_only + self.embree_only
    }
}

/// The threshold on `|t_ours - t_embree|` for a ray from `origin` hitting at `t` with
/// `cos` the cosine between ray and normal, and its scale (one "ulp" of the comparison):
///
/// * single precision: Embree's f32 arithmetic on coordinates of magnitude up to
///   `m = |origin| + t + S` places the hit within a few `u m` (`u = 2^-24`) of the surface
///   along its normal, which a ray at cosine `cos` turns into `u m / cos` along the ray.
///   One unit of the comparison is `u m / max(cos, 0.01)`; 64 units are allowed (Embree's
///   sphere and curve intersectors subtract nearly equal f32 numbers, which costs a few
///   bits beyond the rounding of the inputs).
/// * tessellation: the triangles lie inside the surface by at most the sagitta along the
///   normal, so `sagitta / cos` along the ray more.
pub fn threshold(rep: &Representation, origin: DVec3, t: f64, cos: f64, scale: f64) -> (f64, f64) {
    let m = origin.length() + t + scale;
    let c = cos.abs().max(0.01);
    let unit = F32_U * m / c;
    let extra = match rep {
        Representation::Tessellated { sagitta, .. } => sagitta / c,
        _ => 0.0,
    };
    (64.0 * unit + extra, unit)
}

/// The silhouette band: a mismatch whose hitting side meets the surface at a cosine
/// below this is a grazing disagreement, expected from either side's rounding (or the
/// tessellation's sagitta), not a bug. A ray passing at distance `delta` inside the
/// silhouette of a surface with curvature radius `r` meets it at cosine about
/// `sqrt(2 delta / r)`; `delta` is 64 single-precision units of the coordinates'
/// magnitude, plus the sagitta for tessellations. Flat pieces (mesh faces, caps) get
/// their edges' share through the same formula with `r` the scene scale.
pub fn band(case: &Case, origin: DVec3) -> f64 {
    band_at(case, origin, case.min_radius)
}

fn band_at(case: &Case, origin: DVec3, radius: f64) -> f64 {
    let m = origin.length() + 4.0 * case.scale;
    let mut delta = 64.0 * F32_U * m;
    let mut tilt = 0.0;
    if let Representation::Tessellated {
        sagitta,
        normal_dev,
    } = case.representation
    {
        delta += sagitta;
        // Cosines are measured against each side's own normal, and a facet's normal is
        // up to `normal_dev` away from the surface's.
        tilt = normal_dev;
    }
    ((2.0 * delta / radius).sqrt() + tilt).min(1.0)
}

/// Whether a hit at `p` (cosine `cos` to the ray) is within the tessellation's reach of
/// one of its boundary segments: there the mesh edge and the surface's edge are up to a
/// sagitta apart, which a ray at cosine `cos` sees as `sagitta / cos` along the surface.
#[cfg(feature = "embree")]
fn near_boundary(case: &Case, origin: DVec3, p: DVec3, cos: f64) -> bool {
    let sagitta = match case.representation {
        Representation::Tessellated { sagitta, .. } => sagitta,
        _ => 0.0,
    };
    let m = origin.length() + 4.0 * case.scale;
    let reach = 2.0 * (sagitta + 64.0 * F32_U * m) / cos.max(0.01);
    let near_rim = case.rims.iter().any(|&(c, a, r)| {
        let q = p - c;
        let y = q.dot(a);
        ((q - y * a).length() - r).hypot(y) < reach
    });
    near_rim
        || case.boundary.iter().any(|&(a, b)| {
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            (a + t * ab - p).length() < reach
        })
}

/// The barycentric band around mesh edges: a hit whose smallest barycentric coordinate
/// is below this is within 64 single-precision units of the coordinates' magnitude of an
/// edge, relative to the mesh's shortest edge ([`Case::min_radius`] holds it for meshes).
pub fn edge_band(case: &Case, origin: DVec3) -> f64 {
    let m = origin.length() + 4.0 * case.scale;
    64.0 * F32_U * m / case.min_radius
}

/// Whether a hit at our `(u, v)` lies within single-precision reach (64 units of the
/// coordinates' magnitude, over the cosine) of an edge of the tessellation's grid: cell
/// sides `u, v = k / n` and the diagonals `u - v = k / n` the cells are split along.
#[cfg(feature = "embree")]
fn near_grid_edge(case: &Case, origin: DVec3, uv: glam::DVec2, cos: f64) -> bool {
    let Some((n, cell)) = case.grid else {
        return false;
    };
    let m = origin.length() + 4.0 * case.scale;
    let reach = 2.0 * 64.0 * F32_U * m / cos.max(0.01);
    let frac = |x: f64| {
        let f = (x * n as f64).fract();
        f.min(1.0 - f)
    };
    let d = frac(uv.x)
        .min(frac(uv.y))
        .min(frac(uv.x - uv.y).abs() / std::f64::consts::SQRT_2);
    d * cell < reach
}

/// Runs `n` rays of every applicable family at `case`; the result per family.
#[cfg(feature = "embree")]
pub fn compare(
    device: &Device,
    case: &Case,
    n: usize,
    seed: u64,
) -> Result<Vec<(RayFamily, Tally)>, EmbreeError> {
    let mut b = SceneBuilder::new(device, case.robust)?;
    match &case.embree {
        EmbreeGeometry::Spheres(s) => b.spheres(s)?,
        EmbreeGeometry::Cones(c) => b.cones(c)?,
        EmbreeGeometry::Triangles {
            positions,
            triangles,
        } => b.triangles(positions, triangles)?,
    };
    let scene = b.commit()?;
    // Set TEXFRAC_EMBREE_DEBUG to print every disagreement outside the bands.
    let debug = std::env::var_os("TEXFRAC_EMBREE_DEBUG").is_some();
    let mut out = Vec::new();
    for family in RayFamily::ALL {
        if family == RayFamily::Inside && !case.closed {
            continue;
        }
        let rays = rays(case, family, n, seed);
        let exact_target = !matches!(case.representation, Representation::Tessellated { .. });
        // Per ray: what the two sides found (and, beside it, who slipped).
        enum Outcome {
            BothMiss,
            OursOnly(bool),
            EmbreeOnly(bool),
            Both {
                dt: f64,
                over: bool,
                embree_off: bool,
                res: (f64, f64),
                ulps: f64,
                dp: f64,
                dn: f64,
            },
        }
        let outcomes: Vec<(Outcome, bool, bool)> = rays
            .par_iter()
            .map(|tr| {
                let ray = &tr.ray;
                let ours = case.ours.intersect(ray, f64::INFINITY);
                let theirs = scene.intersect(ray.origin, ray.dir, f32::INFINITY);
                let unit_dir = ray.dir.normalize();
                let band_cos = band(case, ray.origin);
                // Near an edge of a mesh face (barycentric coordinate within reach of
                // single-precision error): hits there may land on either neighbour.
                let near_edge = |b: [f64; 3]| {
                    matches!(case.representation, Representation::SameTriangles)
                        && b.iter().any(|&x| x.abs() < edge_band(case, ray.origin))
                };
                let ours_grazes = ours.as_ref().is_some_and(|h| {
                    let cos = h.ng.dot(unit_dir).abs();
                    let local = case.radius_at.map_or(band_cos, |f| {
                        band_at(case, ray.origin, f(case, h.p))
                    });
                    cos < band_cos.max(local)
                        || near_edge([1.0 - h.uv.x - h.uv.y, h.uv.x, h.uv.y])
                        || near_boundary(case, ray.origin, h.p, cos)
                        || near_grid_edge(case, ray.origin, h.uv, cos)
                });
                let theirs_grazes = theirs.is_some_and(|e| {
                    let n = e.ng.as_dvec3().normalize_or_zero();
                    let cos = n.dot(unit_dir).abs();
                    cos < band_cos
                        || near_boundary(case, ray.origin, ray.at(f64::from(e.t)), cos)
                        || near_edge([
                            1.0 - f64::from(e.u) - f64::from(e.v),
                            f64::from(e.u),
                            f64::from(e.v),
                        ])
                });
                // A ray aimed within single-precision reach of tangency may pass just
                // outside the surface once rounded to f32: no verdict (the band again).
                // Nor for one aimed within that reach of a mesh edge: grazing a convex
                // edge it may touch the solid at that one point, where a hit and a miss
                // are both right (found on a scaled octahedron placed twice: one target
                // 7e-8 from its equator, which both sides missed on one placement and
                // texfrac alone on the other).
                let at_edge = tr.target_at.is_some_and(|(part, uv)| {
                    part.is_triangle() && near_edge([1.0 - uv.x - uv.y, uv.x, uv.y])
                });
                let slip = |t: Option<f64>| match (exact_target, tr.target) {
                    (true, Some((target, cos))) if cos >= band_cos && !at_edge => {
                        let (limit, _) =
                            threshold(&case.representation, ray.origin, target, 0.01, case.scale);
                        t.is_none_or(|t| t > target + limit)
                    }
                    _ => false,
                };
                let (slip_ours, slip_theirs) = (
                    slip(ours.as_ref().map(|h| h.t)),
                    slip(theirs.map(|e| f64::from(e.t))),
                );
                let outcome = match (ours, theirs) {
                    (None, None) => Outcome::BothMiss,
                    (Some(h), None) => {
                        if !ours_grazes && debug {
                            eprintln!(
                                "{} {family:?}: only ours hit, t {} {:?} uv {} ng {} cos {} band {band_cos} o {} d {}",
                                case.name, h.t, h.part, h.uv, h.ng, h.ng.dot(unit_dir), ray.origin, ray.dir
                            );
                        }
                        Outcome::OursOnly(ours_grazes)
                    }
                    (None, Some(e)) => {
                        if !theirs_grazes && debug {
                            let pe = ray.at(f64::from(e.t));
                            let res = case.implicit.as_ref().map(|f| f(pe));
                            eprintln!(
                                "{} {family:?}: only Embree hit, t {} ng {} residual {res:?} o {} d {}",
                                case.name, e.t, e.ng, ray.origin, ray.dir
                            );
                        }
                        Outcome::EmbreeOnly(theirs_grazes)
                    }
                    (Some(h), Some(e)) => {
                        let te = f64::from(e.t);
                        let cos = h.ng.dot(unit_dir).abs();
                        let dt = (h.t - te).abs();
                        let (limit, unit) =
                            threshold(&case.representation, ray.origin, h.t, cos, case.scale);
                        let ne = e.ng.as_dvec3().normalize_or_zero();
                        let dn = h.ng.dot(ne).abs().min(1.0).acos().to_degrees();
                        if dt > limit && !(ours_grazes || theirs_grazes) && debug {
                            eprintln!(
                                "{} {family:?}: t ours {} ({:?}, ng {}, cos {cos:.3e}) embree {} (ng {}) o {} d {}",
                                case.name, h.t, h.part, h.ng, te, ne, ray.origin, ray.dir
                            );
                        }
                        if dt > limit && (ours_grazes || theirs_grazes) {
                            // Different sheets (one side grazed past a silhouette or
                            // edge and hit the surface behind): a band mismatch.
                            Outcome::OursOnly(true)
                        } else {
                            let pe = ray.at(te);
                            let res = case
                                .implicit
                                .as_ref()
                                .map_or((0.0, 0.0), |f| (f(h.p).abs(), f(pe).abs()));
                            let m = ray.origin.length() + h.t + case.scale;
                            let embree_off = dt > limit && res.0 < 1e-9 * m && res.1 > 10.0 * res.0;
                            Outcome::Both {
                                dt,
                                over: dt > limit && !embree_off,
                                embree_off,
                                res,
                                ulps: dt / unit,
                                dp: (h.p - ray.at(te)).length(),
                                dn,
                            }
                        }
                    }
                };
                (outcome, slip_ours, slip_theirs)
            })
            .collect();
        scene.check()?;
        let mut t = Tally {
            rays: rays.len() as u64,
            ..Tally::default()
        };
        let (mut dts, mut ulps, mut dps, mut dns) = (vec![], vec![], vec![], vec![]);
        for (o, slip_ours, slip_theirs) in outcomes {
            t.slips_ours += u64::from(slip_ours);
            t.slips_embree += u64::from(slip_theirs);
            match o {
                Outcome::BothMiss => t.both_miss += 1,
                Outcome::OursOnly(in_band) | Outcome::EmbreeOnly(in_band) if in_band => {
                    t.band_mismatches += 1
                }
                Outcome::OursOnly(_) => t.ours_only += 1,
                Outcome::EmbreeOnly(_) => t.embree_only += 1,
                Outcome::Both {
                    dt,
                    over,
                    embree_off,
                    res,
                    ulps: u,
                    dp,
                    dn,
                } => {
                    t.both_hit += 1;
                    t.t_over += u64::from(over);
                    t.embree_off_surface += u64::from(embree_off);
                    t.ours_residual_max = t.ours_residual_max.max(res.0 / case.scale);
                    t.embree_residual_max = t.embree_residual_max.max(res.1 / case.scale);
                    dts.push(dt / case.scale);
                    ulps.push(u);
                    dps.push(dp / case.scale);
                    dns.push(dn);
                }
            }
        }
        t.t_error = Percentiles::of(&mut dts);
        t.t_error_ulps = Percentiles::of(&mut ulps);
        t.point_error = Percentiles::of(&mut dps);
        t.normal_error_deg = Percentiles::of(&mut dns);
        out.push((family, t));
    }
    Ok(out)
}
