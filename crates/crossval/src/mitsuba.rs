//! Mitsuba 3: rendering the AOV and diffuse exports, texfrac's own primary hits and
//! diffuse oracle, and comparing the two.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::Path;
use std::process::Command;

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use texfrac_export::{MitsubaMode, MitsubaOptions, Refusal, to_mitsuba};
use texfrac_framebuffer::ExrChannels;
use texfrac_geometry::Hit;
use texfrac_render::SceneWorld;
use texfrac_report::Percentiles;
use texfrac_scene::{Scene, ShapeSpec};
use texfrac_shading::{BumpShading, Light, Material, World, phong};

use crate::compare::{compare_diffuse, diff_view, view};
use crate::run::{io, refusals_apart, write_png};
use crate::{Error, MitsubaResult};

/// texfrac's primary hit (bump applied) through every pixel centre, row-major.
pub fn primary_hits(scene: &Scene) -> Result<Vec<Option<Hit>>, Error> {
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let (w, h) = (scene.settings.width, scene.settings.height);
    let world = SceneWorld::new(scene);
    Ok((0..w * h)
        .into_par_iter()
        .map(|k| world.shading_hit(&cam.primary_ray(k % w, k / w), f64::INFINITY))
        .collect())
}

/// texfrac's diffuse-only image of `scene` in Mitsuba's terms: every surface white
/// Lambertian (`kd = 1`, no ambient or highlight), lights falling off as `1 / r^2`,
/// shading by texfrac's own [`phong`] at its own primary hits (bumps, two-sided normals,
/// shadow rays), with bumps shaded as Mitsuba's `bumpmap` shades them by default
/// ([`BumpShading::Shadowed`]: the shadowing term and flipped normals), so only the
/// fall-off is new.
pub fn diffuse_oracle(scene: &Scene, hits: &[Option<Hit>]) -> Result<Vec<[f32; 3]>, Error> {
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let w = scene.settings.width;
    let world = SceneWorld::new(scene);
    let white = Material {
        color: DVec3::ONE,
        ka: 0.0,
        kd: 1.0,
        ks: 0.0,
        reflect: 0.0,
        transmit: 0.0,
        ..Material::default()
    };
    Ok(hits
        .par_iter()
        .enumerate()
        .map(|(k, hit)| {
            let Some(hit) = hit else {
                return [0.0; 3];
            };
            let k = k as u32;
            let ray = cam.primary_ray(k % w, k / w);
            let lights: Vec<Light> = scene
                .lights
                .iter()
                .map(|l| match *l {
                    Light::Point {
                        position,
                        intensity,
                    } => Light::Point {
                        position,
                        intensity: intensity / (position - hit.p).length_squared(),
                    },
                    d => d,
                })
                .collect();
            let c = phong(
                &white,
                DVec3::ONE,
                hit,
                ray.dir,
                DVec3::ZERO,
                &lights,
                BumpShading::Shadowed,
                |i, h, l| {
                    !scene.settings.shadows
                        || !match lights[i] {
                            Light::Point { position, .. } => {
                                world.occluded(&h.spawn_ray_to(position), 1.0)
                            }
                            Light::Directional { .. } => {
                                world.occluded(&h.spawn_ray(l), f64::INFINITY)
                            }
                        }
                },
            );
            c.as_vec3().to_array()
        })
        .collect())
}

/// Cosine between the geometric normal and a light below which Mitsuba 3.9.1's `bumpmap`
/// is not Blinn's model. Probed through Mitsuba's own Python API at one pixel of the
/// bump sphere, with the perturbed normal fixed: its diffuse value is Blinn's `n' . l`
/// times 0.983 at a geometric cosine of 0.59, 0.81 at 0.19, 0.58 at 0.095 and 0.047 at
/// 0.005 (and exactly Blinn's with a zero bump map). At 0.6 and above the factor is within
/// 2% of 1, under the 3% the comparison counts.
pub const BUMP_GRAZING_COS: f64 = 0.6;

/// Pixels of bumped surfaces where Mitsuba's bump model parts from Blinn's, counted apart
/// in the diffuse comparison: where a light is above the geometric horizon but within
/// [`BUMP_GRAZING_COS`] of it (Mitsuba's shadowing term attenuates there), and where the
/// perturbed normal faces away from the eye (Blinn's shading takes the geometric normal
/// there, Mitsuba flips the perturbed one). The diffuse oracle shades as Mitsuba does
/// ([`BumpShading::Shadowed`]), so these pixels agree as well (on the bump sphere at 512,
/// 0.05% of them over 3%, against 26.3% under Blinn's shading); they stay apart so that
/// what the two models' agreement rests on is reported on its own.
pub fn bump_model_mask(scene: &Scene, hits: &[Option<Hit>]) -> Result<Vec<bool>, Error> {
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let w = scene.settings.width;
    Ok(hits
        .iter()
        .enumerate()
        .map(|(k, hit)| {
            let Some(hit) = hit else { return false };
            let o = &scene.objects[hit.object_id as usize];
            if scene.materials[o.material].bump.is_none() || hit.ns == hit.ng {
                return false;
            }
            let v = -cam.primary_ray(k as u32 % w, k as u32 / w).dir.normalize();
            let facing = if hit.ng.dot(v) >= 0.0 { 1.0 } else { -1.0 };
            let ng = hit.ng * facing;
            let away = (hit.ns * facing).dot(v) < 0.0;
            let grazing = scene.lights.iter().any(|l| {
                l.toward(hit.p).is_some_and(|(d, _)| {
                    let c = ng.dot(d);
                    c > 0.0 && c < BUMP_GRAZING_COS
                })
            });
            away || grazing
        })
        .collect())
}

fn channel<'a>(ch: &'a ExrChannels, name: &str, fig: &str) -> Result<&'a [f32], Error> {
    ch.get(name)
        .map(Vec::as_slice)
        .ok_or_else(|| Error::Renderer {
            renderer: "Mitsuba",
            figure: fig.into(),
            reason: format!("no channel {name} in its output"),
        })
}

/// Mitsuba's `(u, v)` at a hit of object `o` in our `(u, v)`: the analytic sphere's
/// `(phi / 2 pi, theta / pi)` about its turned frame, or our own on tessellations.
fn mitsuba_uv_to_ours(scene: &Scene, o: usize, uv: DVec2) -> Option<DVec2> {
    let obj = &scene.objects[o];
    match &obj.spec {
        _ if texfrac_export::written_as_analytic_spheres(obj) => {
            let theta = obj.spec.azimuths();
            let t0 = theta.min();
            let th = TAU * uv.x;
            let th = t0 + (th - t0).rem_euclid(TAU);
            let phi = FRAC_PI_2 - PI * uv.y;
            Some(DVec2::new((th - t0) / theta.span(), (phi + FRAC_PI_2) / PI))
        }
        ShapeSpec::Mesh { .. }
        | ShapeSpec::Terrain { .. }
        | ShapeSpec::Plane { size: None, .. } => None,
        _ => Some(uv),
    }
}

/// How Mitsuba is run: the interpreter, the driver script and samples a pixel.
#[derive(Clone, Debug)]
pub(crate) struct MitsubaRun {
    pub python: std::path::PathBuf,
    pub driver: std::path::PathBuf,
    pub spp: u32,
}

/// Mitsuba's AOV channels, its diffuse channels summed over the lights, and its run time
/// in seconds.
type MitsubaImages = (ExrChannels, ExrChannels, f64);

/// Exports `scene` for Mitsuba into `dir` (the AOV scene, and the diffuse scene lit by
/// each light alone, see [`texfrac_export::MitsubaExport::lit_by`]), renders them all
/// in one run of the driver and returns the AOV channels, the diffuse channels summed
/// over the lights, and the run time; or, when the exporter cannot express part of the
/// scene, its refusals (the scene is then not compared with Mitsuba).
pub(crate) fn render_mitsuba(
    m: &MitsubaRun,
    scene: &Scene,
    name: &str,
    dir: &Path,
) -> Result<Result<MitsubaImages, Vec<Refusal>>, Error> {
    let opt = |mode| MitsubaOptions {
        spp: m.spp,
        mode,
        ..MitsubaOptions::default()
    };
    let export = |mode| refusals_apart(to_mitsuba(scene, &opt(mode)), name);
    let aov = match export(MitsubaMode::Aov)? {
        Ok(e) => e,
        Err(refusals) => return Ok(Err(refusals)),
    };
    let mut jobs: Vec<(std::path::PathBuf, std::path::PathBuf)> = Vec::new();
    let aov_dir = dir.join("mitsuba-aov");
    std::fs::create_dir_all(&aov_dir).map_err(io)?;
    let xml = aov_dir.join("scene.xml");
    aov.write(&xml).map_err(io)?;
    jobs.push((xml, dir.join("mitsuba-aov.exr")));
    // The diffuse scene with every light, its meshes and bitmaps made once; then a scene
    // file a light beside it, reading the same side files.
    let diffuse_dir = dir.join("mitsuba-diffuse");
    std::fs::create_dir_all(&diffuse_dir).map_err(io)?;
    let diffuse = match export(MitsubaMode::Diffuse)? {
        Ok(e) => e,
        Err(refusals) => return Ok(Err(refusals)),
    };
    diffuse.write(&diffuse_dir.join("scene.xml")).map_err(io)?;
    for i in 0..scene.lights.len() {
        let text = diffuse.lit_by(i).expect("an emitter a light");
        let xml = diffuse_dir.join(format!("scene-light{i}.xml"));
        texfrac_framebuffer::write_bytes_atomically(&xml, text.as_bytes()).map_err(io)?;
        jobs.push((xml, dir.join(format!("mitsuba-diffuse-light{i}.exr"))));
    }
    let start = std::time::Instant::now();
    let mut cmd = Command::new(&m.python);
    cmd.arg(&m.driver);
    for (xml, exr) in &jobs {
        cmd.arg(xml).arg(exr);
    }
    let out = cmd.output().map_err(io)?;
    let seconds = start.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(Error::Renderer {
            renderer: "Mitsuba",
            figure: name.into(),
            reason: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let (w, h) = (scene.settings.width, scene.settings.height);
    let read = |exr: &Path| -> Result<ExrChannels, Error> {
        let (ew, eh, ch) = texfrac_framebuffer::read_exr_channels(exr).map_err(io)?;
        if (ew, eh) != (w, h) {
            return Err(Error::Renderer {
                renderer: "Mitsuba",
                figure: name.into(),
                reason: format!("wrote a {ew}x{eh} image for a {w}x{h} scene"),
            });
        }
        Ok(ch)
    };
    let aov = read(&jobs[0].1)?;
    let mut diffuse: ExrChannels = ["R", "G", "B"]
        .iter()
        .map(|c| ((*c).to_owned(), vec![0.0f32; (w * h) as usize]))
        .collect();
    for (_, exr) in &jobs[1..] {
        let one = read(exr)?;
        for (c, sum) in diffuse.iter_mut() {
            let add = channel(&one, c, name)?;
            sum.iter_mut().zip(add).for_each(|(s, a)| *s += a);
        }
    }
    let plane = |c: &str| diffuse[c].as_slice();
    texfrac_framebuffer::write_exr_channels(
        &dir.join("mitsuba-diffuse.exr"),
        w,
        h,
        &[("R", plane("R")), ("G", plane("G")), ("B", plane("B"))],
    )
    .map_err(io)?;
    Ok(Ok((aov, diffuse, seconds)))
}

/// Mitsuba's AOV and diffuse renders (EXR channels) of `scene` against texfrac's render
/// `fb` (silhouettes `mask` apart); with `dir`, writes the diffuse images there.
pub fn compare_mitsuba(
    scene: &Scene,
    name: &str,
    fb: &texfrac_framebuffer::Framebuffer,
    mask: &[bool],
    aov: &ExrChannels,
    diffuse: &ExrChannels,
    dir: Option<&Path>,
) -> Result<MitsubaResult, Error> {
    let n = (fb.width() * fb.height()) as usize;
    if let Some((c, v)) = aov.iter().chain(diffuse).find(|(_, v)| v.len() != n) {
        return Err(Error::Figure(format!(
            "{name}: Mitsuba channel {c} has {} values for a {}x{} image",
            v.len(),
            fb.width(),
            fb.height()
        )));
    }
    let hits = primary_hits(scene)?;
    let cam = scene
        .build_camera()
        .map_err(|e| Error::Figure(e.to_string()))?;
    let (w, h) = (fb.width(), fb.height());
    let get = |n: &str| channel(aov, n, name);
    let depth = get("depth")?;
    let (sx, sy, sz) = (get("sn.x")?, get("sn.y")?, get("sn.z")?);
    let (px, py, pz) = (get("p.x")?, get("p.y")?, get("p.z")?);
    let (uu, uv_v) = (get("uv.u")?, get("uv.v")?);
    let (gx, gy, gz) = (get("gn.x")?, get("gn.y")?, get("gn.z")?);
    let (mut dz, mut dp, mut dn, mut dg, mut duv) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..(w * h) as usize {
        let Some(hit) = &hits[k] else { continue };
        if mask[k] || depth[k] <= 0.0 {
            continue;
        }
        let t = hit.t;
        // Mitsuba's depth starts at the near clip plane (near_clip along the view axis).
        let (x, y) = ((k as u32) % w, (k as u32) / w);
        let along = cam.primary_ray(x, y).dir.normalize().dot(cam.forward());
        let tm = f64::from(depth[k]) + texfrac_export::MITSUBA_NEAR_CLIP / along;
        dz.push((tm - t).abs() / t);
        let pm = DVec3::new(f64::from(px[k]), f64::from(py[k]), f64::from(pz[k]));
        dp.push((pm - hit.p).length() / t);
        let bumped = scene.materials[scene.objects[hit.object_id as usize].material]
            .bump
            .is_some();
        let reference = if bumped { hit.ng } else { hit.ns };
        let nm = DVec3::new(f64::from(sx[k]), f64::from(sy[k]), f64::from(sz[k]));
        if nm.length() > 0.5 {
            // |cos|: which way a tessellation's normals face is the winding's business.
            let c = (nm.normalize().dot(reference)).abs().min(1.0);
            dn.push(c.acos().to_degrees());
        }
        let gm = DVec3::new(f64::from(gx[k]), f64::from(gy[k]), f64::from(gz[k]));
        if gm.length() > 0.5 {
            let c = (gm.normalize().dot(hit.ng)).abs().min(1.0);
            dg.push(c.acos().to_degrees());
        }
        // uv where the parameterisation is smooth across the pixel's neighbourhood (no
        // seam or part change next to it).
        let smooth = (y.saturating_sub(1)..=(y + 1).min(h - 1)).all(|yy| {
            (x.saturating_sub(1)..=(x + 1).min(w - 1)).all(|xx| {
                hits[(yy * w + xx) as usize].as_ref().is_some_and(|n| {
                    n.part == hit.part && (n.uv - hit.uv).abs().max_element() < 0.05
                })
            })
        });
        if smooth {
            let m = DVec2::new(f64::from(uu[k]), f64::from(uv_v[k]));
            if let Some(ours) = mitsuba_uv_to_ours(scene, hit.object_id as usize, m) {
                duv.push((ours - hit.uv).abs().max_element());
            }
        }
    }
    let mr = channel(diffuse, "R", name)?;
    let mg = channel(diffuse, "G", name)?;
    let mb = channel(diffuse, "B", name)?;
    let theirs: Vec<[f32; 3]> = (0..mr.len()).map(|k| [mr[k], mg[k], mb[k]]).collect();
    let ours = diffuse_oracle(scene, &hits)?;
    let model = bump_model_mask(scene, &hits)?;
    let stats = compare_diffuse(&ours, &theirs, mask, &model);
    if let Some(dir) = dir {
        let plane = |c: usize| ours.iter().map(|p| p[c]).collect::<Vec<f32>>();
        texfrac_framebuffer::write_exr_channels(
            &dir.join("texfrac-diffuse.exr"),
            w,
            h,
            &[("R", &plane(0)), ("G", &plane(1)), ("B", &plane(2))],
        )
        .map_err(io)?;
        write_png(
            &view(&ours, w, h, stats.peak),
            &dir.join("texfrac-diffuse.png"),
        )?;
        write_png(
            &view(&theirs, w, h, stats.peak),
            &dir.join("mitsuba-diffuse.png"),
        )?;
        write_png(
            &diff_view(&ours, &theirs, w, h, stats.peak, 8.0),
            &dir.join("mitsuba-diffuse-diff.png"),
        )?;
    }
    Ok(MitsubaResult {
        depth_rel: Percentiles::of(&mut dz),
        position_rel: Percentiles::of(&mut dp),
        normal_deg: Percentiles::of(&mut dn),
        geo_normal_deg: Percentiles::of(&mut dg),
        uv: Percentiles::of(&mut duv),
        diffuse: stats,
        seconds: 0.0,
    })
}
