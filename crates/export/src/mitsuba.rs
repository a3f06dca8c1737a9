//! Writing a scene for Mitsuba 3.
//!
//! Mitsuba's world is right-handed with our camera convention (`lookat` with the same eye,
//! target and up, vertical field of view), so nothing is mirrored. A full, untransformed
//! sphere becomes Mitsuba's analytic `sphere`, turned so that its local `z` is our `y` and
//! its `(u, v) = (phi / 2 pi, theta / pi)` is our `(theta / 2 pi, (pi/2 - phi) / pi)`;
//! every other shape is tessellated from its own `P(u, v)` on an `n x n` grid per part
//! (meshes as they are), written as binary PLY with normals and our `(u, v)`.
//!
//! Two kinds of scene:
//! - [`MitsubaMode::Aov`]: the `aov` integrator (depth, shading and geometric normals,
//!   position, uv). Mitsuba measures `depth` from the near clip plane, so `near_clip` is
//!   1e-5.
//! - [`MitsubaMode::Diffuse`]: what Mitsuba can say about light: every surface white and
//!   Lambertian (`twosided` `diffuse`, reflectance 1), direct light only (`path`,
//!   `max_depth` 2), point lights that fall off as `1 / r^2`. Mitsuba's Lambertian BRDF is
//!   `rho / pi`, so its intensities are ours times pi. A bump function becomes Mitsuba's
//!   `bumpmap` over a float bitmap of `F` sampled on the surface's `(u, v)`: its normal
//!   `(P_u + F_u n) x (P_v + F_v n)` is Blinn's first-order formula, which makes it an
//!   oracle for ours.
//!
//! At one sample a pixel the sample sits at the pixel centre (see [`sampler`]), as
//! texfrac's primary rays do; with more, a box filter makes Mitsuba's values pixel
//! averages.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::{DAffine3, DMat3, DVec2, DVec3};
use texfrac_meshio::{PlyMesh, write_ply};
use texfrac_scene::{Object, Scene, ShapeSpec};
use texfrac_shading::Light;

use crate::bundle::{SideFile, write_bundle};
use crate::povray::Declared;
use crate::{ExportError, Refusal};

/// The sensor's `near_clip`: Mitsuba's `depth` AOV is the distance from the near clip
/// plane, `t - near_clip / cos(angle to the view axis)`.
pub const MITSUBA_NEAR_CLIP: f64 = 1e-5;

/// Which Mitsuba scene to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MitsubaMode {
    /// Geometry AOVs.
    Aov,
    /// White Lambertian surfaces under the scene's lights with `1 / r^2` fall-off, bumps
    /// as `bumpmap`.
    Diffuse,
}

/// How to write a Mitsuba scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MitsubaOptions {
    /// Grid cells along each parameter of a tessellated part.
    pub grid: usize,
    /// Samples per pixel.
    pub spp: u32,
    /// Which scene.
    pub mode: MitsubaMode,
    /// Width of bump bitmaps (height is half of it on spheres, equal on other shapes).
    pub bitmap: u32,
}

impl Default for MitsubaOptions {
    fn default() -> Self {
        Self {
            grid: 128,
            spp: 64,
            mode: MitsubaMode::Aov,
            bitmap: 2048,
        }
    }
}

/// A mesh the Mitsuba scene refers to, to be written as PLY beside the XML.
#[derive(Clone, Debug, Default)]
pub struct ExportMesh {
    /// File name (relative to the XML).
    pub file: String,
    /// Vertex positions, world space.
    pub positions: Vec<[f32; 3]>,
    /// Vertex normals, world space (empty: flat shading).
    pub normals: Vec<[f32; 3]>,
    /// Our surface parameters `(u, v)` at the vertices (empty for meshes, which have none).
    pub uvs: Vec<[f32; 2]>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
}

/// A one-channel float bitmap (a bump function's values), row `j` at `v = (j + 1/2) / h`.
#[derive(Clone, Debug)]
pub struct ExportBitmap {
    /// File name (relative to the XML), OpenEXR.
    pub file: String,
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Row-major values.
    pub data: Vec<f32>,
}

/// A scene for Mitsuba 3 and the files it reads.
#[derive(Clone, Debug)]
pub struct MitsubaExport {
    /// The XML text.
    pub xml: String,
    /// Meshes to write beside it.
    pub meshes: Vec<ExportMesh>,
    /// Bump bitmaps to write beside it.
    pub bitmaps: Vec<ExportBitmap>,
    /// Where each light's emitter stands in `xml` (diffuse scenes; empty for AOVs).
    emitters: Vec<std::ops::Range<usize>>,
}

/// One sample a pixel: the `stratified` sampler without jitter puts it at the pixel
/// centre, where texfrac's primary ray goes, so AOVs compare point for point; more: the
/// `independent` sampler, whose box-filtered result is the pixel average.
fn sampler(spp: u32) -> String {
    if spp <= 1 {
        "<sampler type=\"stratified\"><integer name=\"sample_count\" value=\"1\"/>\
         <boolean name=\"jitter\" value=\"false\"/></sampler>"
            .into()
    } else {
        format!(
            "<sampler type=\"independent\"><integer name=\"sample_count\" value=\"{spp}\"/></sampler>"
        )
    }
}

fn xyz(v: DVec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

/// The scene for Mitsuba 3 (see the module notes). Fails with every object's refusal at
/// once (a terrain tile set).
pub fn to_mitsuba(scene: &Scene, opt: &MitsubaOptions) -> Result<MitsubaExport, ExportError> {
    let refusals: Vec<Refusal> = scene
        .objects
        .iter()
        .filter(|o| matches!(o.spec, ShapeSpec::TileSet { .. }))
        .map(|o| Refusal {
            renderer: "Mitsuba",
            object: o.name.clone(),
            origin: o.origin.clone(),
            what: crate::povray::TILE_SET_REFUSAL.into(),
        })
        .collect();
    if !refusals.is_empty() {
        return Err(ExportError::Unsupported(refusals));
    }
    let mut out = MitsubaExport {
        xml: header(scene, opt),
        meshes: Vec::new(),
        bitmaps: Vec::new(),
        emitters: Vec::new(),
    };
    if opt.mode == MitsubaMode::Diffuse {
        for l in &scene.lights {
            let start = out.xml.len();
            out.xml.push_str(&emitter(l));
            out.emitters.push(start..out.xml.len());
        }
    }
    let mut declared = Declared::new();
    for (k, o) in scene.objects.iter().enumerate() {
        object(scene, opt, (k, o), &mut declared, &mut out);
    }
    out.xml.push_str("</scene>\n");
    Ok(out)
}

/// The scene's opening, the integrator of `opt.mode` and the camera.
fn header(scene: &Scene, opt: &MitsubaOptions) -> String {
    let st = scene.settings;
    let c = scene.camera;
    let mut s = String::from("<scene version=\"3.0.0\">\n");
    match opt.mode {
        MitsubaMode::Aov => s.push_str(
            "  <integrator type=\"aov\"><string name=\"aovs\" \
             value=\"dd.y:depth,nn:sh_normal,gn:geo_normal,pp:position,uv:uv\"/></integrator>\n",
        ),
        // No `hide_emitters`: point and directional emitters are invisible to camera rays
        // anyway, and with it Mitsuba 3.9.1 crashes on scenes with instances.
        MitsubaMode::Diffuse => s.push_str(
            "  <integrator type=\"path\"><integer name=\"max_depth\" value=\"2\"/></integrator>\n",
        ),
    }
    let _ = writeln!(
        s,
        "  <sensor type=\"perspective\"><float name=\"near_clip\" value=\"{MITSUBA_NEAR_CLIP}\"/>\
         <float name=\"fov\" value=\"{}\"/>\
         <string name=\"fov_axis\" value=\"y\"/>\
         <transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform>\
         {}\
         <film type=\"hdrfilm\"><integer name=\"width\" value=\"{}\"/>\
         <integer name=\"height\" value=\"{}\"/><string name=\"pixel_format\" value=\"rgb\"/>\
         <rfilter type=\"box\"/></film></sensor>",
        c.fov_deg,
        xyz(c.eye),
        xyz(c.look_at),
        xyz(c.up),
        sampler(opt.spp),
        st.width,
        st.height
    );
    s
}

/// Light `l` as an emitter line, in Mitsuba's units (Lambertian `rho / pi`, so
/// intensities times pi).
fn emitter(l: &Light) -> String {
    match *l {
        Light::Point {
            position,
            intensity,
        } => format!(
            "  <emitter type=\"point\"><point name=\"position\" value=\"{}\"/>\
             <rgb name=\"intensity\" value=\"{}\"/></emitter>\n",
            xyz(position),
            xyz(intensity * PI)
        ),
        Light::Directional {
            direction,
            intensity,
        } => format!(
            "  <emitter type=\"directional\"><vector name=\"direction\" value=\"{}\"/>\
             <rgb name=\"irradiance\" value=\"{}\"/></emitter>\n",
            xyz(direction),
            xyz(intensity * PI)
        ),
    }
}

/// The BSDF of every surface in `mode`: none for AOVs; white two-sided Lambertian, bumped
/// by the float bitmap `bitmap` when given, for the diffuse render.
fn bsdf(mode: MitsubaMode, bitmap: Option<&str>) -> String {
    let diffuse = "<bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"1, 1, 1\"/></bsdf>";
    match (mode, bitmap) {
        (MitsubaMode::Aov, _) => String::new(),
        (MitsubaMode::Diffuse, None) => format!("<bsdf type=\"twosided\">{diffuse}</bsdf>"),
        // Front and back each bumped: Mitsuba's `twosided` shades the back side by
        // mirroring directions through the unperturbed tangent plane, which turns a bump
        // seen from behind into one raised toward the viewer; texfrac (and Blinn's
        // displacement along the surface normal) shows it from behind as a dent, which
        // the back side's negated bump gives.
        (MitsubaMode::Diffuse, Some(f)) => {
            let bumped = |scale: &str| {
                format!(
                    "<bsdf type=\"bumpmap\">{scale}<texture type=\"bitmap\">\
                     <string name=\"filename\" value=\"{f}\"/><boolean name=\"raw\" value=\"true\"/>\
                     <string name=\"filter_type\" value=\"bilinear\"/>\
                     <string name=\"wrap_mode\" value=\"repeat\"/></texture>{diffuse}</bsdf>"
                )
            };
            format!(
                "<bsdf type=\"twosided\">{}{}</bsdf>",
                bumped(""),
                bumped("<float name=\"scale\" value=\"-1\"/>")
            )
        }
    }
}

/// Object `o` (the `k`-th), written to `out`: an instance as an `instance` of its
/// prototype's `shapegroup` (written the first time it is met), anything else as its
/// shapes.
fn object(
    scene: &Scene,
    opt: &MitsubaOptions,
    (k, o): (usize, &Object),
    declared: &mut Declared,
    out: &mut MitsubaExport,
) {
    let Some(i) = &o.instance else {
        let shapes = shapes(scene, opt, &format!("o{k}"), o, out, false);
        out.xml.push_str(&shapes);
        return;
    };
    let id = declared.id(&i.of, |id| {
        let inner = shapes(scene, opt, &format!("p{id}"), &i.of, out, true);
        let _ = writeln!(
            out.xml,
            "  <shape type=\"shapegroup\" id=\"p{id}-group\">\n{inner}  </shape>"
        );
        Ok(())
    });
    let id = id.expect("tile sets are refused before");
    let place = match instanced(&i.of) {
        Some(_) => i.placement.affine() * i.of.transform.affine(),
        None => i.placement.affine(),
    };
    let _ = writeln!(
        out.xml,
        "  <shape type=\"instance\" id=\"o{k}\"><ref id=\"p{id}-group\"/><transform name=\"to_world\">\
         <matrix value=\"{}\"/></transform></shape>",
        matrix_value(place)
    );
}

/// The shapes of object `o` (its files and declarations named after `label`): an
/// analytic sphere, or its tessellated parts as PLY meshes, with the bump bitmaps the
/// diffuse render needs. In a `shapegroup` (`grouped`), a mesh that would be an instance
/// of itself ([`instanced`]) is written in its own frame, for the group's instances to
/// place.
fn shapes(
    scene: &Scene,
    opt: &MitsubaOptions,
    label: &str,
    o: &Object,
    out: &mut MitsubaExport,
    grouped: bool,
) -> String {
    let mut xml = String::new();
    let bump = scene.materials[o.material].bump.as_ref();
    let with_bump = opt.mode == MitsubaMode::Diffuse && bump.is_some() && o.surface.is_some();
    if let Some((center, radius)) = analytic_sphere(o) {
        let bitmap = with_bump.then(|| sphere_bump(scene, opt, label, o, out));
        let place = matrix_value(sphere_to_world(center, radius));
        let _ = writeln!(
            xml,
            "  <shape type=\"sphere\" id=\"{label}\"><transform name=\"to_world\"><matrix value=\"\
             {place}\"/></transform>{}</shape>",
            bsdf(opt.mode, bitmap.as_deref())
        );
        return xml;
    }
    if let ShapeSpec::Spheres { set, .. } = &o.spec {
        let bitmap = with_bump.then(|| sphere_bump(scene, opt, label, o, out));
        let look = bsdf(opt.mode, bitmap.as_deref());
        sphere_set(&mut xml, out, label, (o.transform.affine(), set), &look);
        return xml;
    }
    if !o.spec.is_bounded() {
        let _ = writeln!(
            xml,
            "  <shape type=\"rectangle\" id=\"{label}\"><transform name=\"to_world\"><matrix value=\"{}\"/></transform>{}</shape>",
            unbounded_plane_matrix(o),
            bsdf(opt.mode, None)
        );
        return xml;
    }
    for (i, mut mesh) in tessellate(o, opt.grid).into_iter().enumerate() {
        let file = format!("{label}-{i}.ply");
        let bitmap = (with_bump && !mesh.uvs.is_empty() && mesh_is_body(o, i)).then(|| {
            let f = format!("{label}-{i}-bump.exr");
            let w = opt.bitmap.max(2);
            out.bitmaps.push(sample_bitmap(&f, w, w, |uv| uv, o, scene));
            f
        });
        // Without vertex normals Mitsuba would interpolate normals of its own: a mesh
        // without them is flat-shaded, as texfrac shades it.
        let flat = if mesh.normals.is_empty() {
            "<boolean name=\"face_normals\" value=\"true\"/>"
        } else {
            ""
        };
        let ply = format!(
            "<shape type=\"ply\" id=\"{label}-{i}\"><string name=\"filename\" value=\"{file}\"/>{flat}{}</shape>",
            bsdf(opt.mode, bitmap.as_deref())
        );
        let _ = match instanced(o).filter(|_| !grouped) {
            Some(place) => writeln!(
                xml,
                "  <shape type=\"shapegroup\" id=\"{label}-{i}-group\">{ply}</shape>\
                 <shape type=\"instance\"><ref id=\"{label}-{i}-group\"/>\
                 <transform name=\"to_world\"><matrix value=\"{place}\"/></transform></shape>"
            ),
            None => writeln!(xml, "  {ply}"),
        };
        mesh.file = file;
        out.meshes.push(mesh);
    }
    xml
}

/// Half the side of the square that stands in for an infinite plane, in units of the
/// plane's own (u, v): Mitsuba's `rectangle` is intersected analytically, so its size
/// costs no precision, and nothing a camera sees lies beyond it.
const UNBOUNDED_HALF_SIDE: f64 = 1e6;

/// Mitsuba's unit sphere (poles on z) as texfrac's sphere of `radius` about `center`
/// (poles on y): Mitsuba's (x, y, z) go to our (z, x, y), scaled and moved.
fn sphere_to_world(center: DVec3, radius: f64) -> DAffine3 {
    let turn = DMat3::from_cols(DVec3::Z, DVec3::X, DVec3::Y);
    DAffine3::from_mat3_translation(turn * radius, center)
}

/// The bump bitmap of `o`'s spheres (one for all of them, as each sphere's `(u, v)` map
/// alike), added to `out`; its file name.
fn sphere_bump(
    scene: &Scene,
    opt: &MitsubaOptions,
    label: &str,
    o: &Object,
    out: &mut MitsubaExport,
) -> String {
    let file = format!("{label}-bump.exr");
    let (w, h) = (opt.bitmap.max(2), (opt.bitmap / 2).max(2));
    // Mitsuba's (u, v) to our (theta, phi).
    let params = |uv: DVec2| DVec2::new(TAU * uv.x, FRAC_PI_2 - PI * uv.y);
    out.bitmaps
        .push(sample_bitmap(&file, w, h, params, o, scene));
    file
}

/// A set of spheres (named after `label`, placed by `user`) as Mitsuba's analytic
/// spheres, one `sphere` shape each written to `xml`, all referring to one `look`
/// declared at the top of `out` (a `shapegroup` holds shapes only).
fn sphere_set(
    xml: &mut String,
    out: &mut MitsubaExport,
    label: &str,
    (user, set): (DAffine3, &texfrac_geometry::SphereSet),
    look: &str,
) {
    // The AOV scene's shapes wear no BSDF.
    let wears = if look.is_empty() {
        String::new()
    } else {
        let shared = look.replacen("<bsdf ", &format!("<bsdf id=\"{label}-look\" "), 1);
        let _ = writeln!(out.xml, "  {shared}");
        format!("<ref id=\"{label}-look\"/>")
    };
    for (j, &[x, y, z, r]) in set.spheres().iter().enumerate() {
        let place = matrix_value(user * sphere_to_world(DVec3::new(x, y, z), r));
        let _ = writeln!(
            xml,
            "  <shape type=\"sphere\" id=\"{label}-s{j}\"><transform name=\"to_world\">\
             <matrix value=\"{place}\"/></transform>{wears}</shape>"
        );
    }
}

/// Mitsuba's `rectangle` (the square `[-1, 1]^2` of local z = 0, normal +z) placed on
/// the infinite plane `o`: its local x and y along the plane's `u` and `v`, its normal
/// the plane's, centred on the plane's `(u, v) = (0, 0)`; row-major 4 x 4.
fn unbounded_plane_matrix(o: &Object) -> String {
    let at = |u: f64, v: f64| {
        o.shape()
            .surface(texfrac_geometry::Part::Body, DVec2::new(u, v))
            .expect("a plane has a body")
    };
    let origin = at(0.0, 0.0);
    let eu = (at(1.0, 0.0).p - origin.p) * UNBOUNDED_HALF_SIDE;
    let ev = (at(0.0, 1.0).p - origin.p) * UNBOUNDED_HALF_SIDE;
    matrix_value(DAffine3::from_cols(eu, ev, origin.n.normalize(), origin.p))
}

/// Affine map `a` as the `value` of Mitsuba's `matrix`: its 4 x 4 matrix, row by row.
fn matrix_value(a: DAffine3) -> String {
    let (x, y, z, t) = (
        a.matrix3.x_axis,
        a.matrix3.y_axis,
        a.matrix3.z_axis,
        a.translation,
    );
    format!(
        "{} {} {} {} {} {} {} {} {} {} {} {} 0 0 0 1",
        x.x, y.x, z.x, t.x, x.y, y.y, z.y, t.y, x.z, y.z, z.z, t.z
    )
}

/// For a smooth-shaded mesh placed by a transform: the transform as Mitsuba's row-major
/// 4 x 4 matrix, for an instance of the mesh in its own frame. Mitsuba maps and normalises
/// a mesh's vertex normals when it loads it, which under a non-uniform scale weights their
/// interpolation otherwise than texfrac (it interpolates in the mesh's frame and maps the
/// result); an instance's hits are mapped at the hit, as texfrac's are.
fn instanced(o: &Object) -> Option<String> {
    let a = o.transform.affine();
    let smooth = match &o.spec {
        ShapeSpec::Mesh { mesh, .. } | ShapeSpec::Terrain { mesh, .. } => mesh.normals().is_some(),
        _ => false,
    };
    if !smooth || a == DAffine3::IDENTITY {
        return None;
    }
    Some(matrix_value(a))
}

/// Whether `o` is written as Mitsuba's analytic `sphere`s (whose `(u, v)` are their own,
/// see the module notes): a full sphere with no transform of its own
/// ([`analytic_sphere`]) or a set of spheres; every other shape is tessellated and
/// carries our `(u, v)`.
pub fn written_as_analytic_spheres(o: &Object) -> bool {
    let o = o.instance.as_ref().map_or(o, |i| &i.of);
    analytic_sphere(o).is_some() || matches!(o.spec, ShapeSpec::Spheres { .. })
}

/// `Some((center, radius))` for a full sphere with no transform of its own, which is
/// written as one Mitsuba `sphere`.
pub fn analytic_sphere(o: &Object) -> Option<(DVec3, f64)> {
    match &o.spec {
        ShapeSpec::Sphere {
            center,
            radius,
            theta,
        } if theta.span() >= TAU - 1e-12 && o.transform.affine() == DAffine3::IDENTITY => {
            Some((*center, *radius))
        }
        _ => None,
    }
}

/// Whether tessellated part `i` of `o` is a body or patch (where bumps apply).
fn mesh_is_body(o: &Object, i: usize) -> bool {
    (o.shape().parts().iter().nth(i)).is_some_and(|p| o.surface_for(p).is_some())
}

/// `F` of `o`'s bump function over a `w x h` bitmap; `params_of` takes the bitmap's
/// `(u, v)` to the surface's natural parameters (identity: our `(u, v)`, then
/// [`texfrac_scene::SurfaceParams::at`]).
fn sample_bitmap(
    file: &str,
    w: u32,
    h: u32,
    params_of: impl Fn(DVec2) -> DVec2,
    o: &Object,
    scene: &Scene,
) -> ExportBitmap {
    let m = &scene.materials[o.material];
    let (bump, sm) = (
        m.bump.as_ref().expect("a bumped material"),
        o.surface.expect("a placed texture square"),
    );
    let sphere = written_as_analytic_spheres(o);
    let mut data = Vec::with_capacity((w * h) as usize);
    for j in 0..h {
        for i in 0..w {
            let uv = DVec2::new(
                (f64::from(i) + 0.5) / f64::from(w),
                (f64::from(j) + 0.5) / f64::from(h),
            );
            let params = if sphere {
                params_of(uv)
            } else {
                sm.params.at(params_of(uv))
            };
            data.push(bump.eval(params, &sm.map).0 as f32);
        }
    }
    ExportBitmap {
        file: file.into(),
        width: w,
        height: h,
        data,
    }
}

/// `o` as triangle meshes, one a part: meshes as they are, every other shape sampled at
/// its own `P(u, v)` on an `n x n` grid.
fn tessellate(o: &Object, n: usize) -> Vec<ExportMesh> {
    let f = |v: DVec3| v.as_vec3().to_array();
    if let ShapeSpec::Mesh { mesh, .. } | ShapeSpec::Terrain { mesh, .. } = &o.spec {
        let local = instanced(o).is_some();
        let nrm = match mesh.normals() {
            Some(ns) if local => ns.iter().map(|&v| f(v.normalize())).collect(),
            Some(ns) => ns
                .iter()
                .map(|&v| f(o.transform.normal(v).normalize()))
                .collect(),
            None => Vec::new(),
        };
        return vec![ExportMesh {
            positions: mesh
                .positions()
                .iter()
                .map(|&p| f(if local { p } else { o.transform.point(p) }))
                .collect(),
            normals: nrm,
            triangles: mesh.triangles().to_vec(),
            ..ExportMesh::default()
        }];
    }
    let shape = o.shape();
    let mut out = Vec::new();
    for part in shape.parts().iter() {
        let mut m = ExportMesh::default();
        for j in 0..=n {
            for i in 0..=n {
                let uv = DVec2::new(i as f64 / n as f64, j as f64 / n as f64);
                let sp = shape.surface(part, uv).expect("the part exists");
                m.positions.push(f(sp.p));
                m.normals.push(f(sp.n));
                m.uvs.push([uv.x as f32, uv.y as f32]);
            }
        }
        let w = (n + 1) as u32;
        for j in 0..n as u32 {
            for i in 0..n as u32 {
                let a = j * w + i;
                m.triangles.push([a, a + 1, a + w + 1]);
                m.triangles.push([a, a + w + 1, a + w]);
            }
        }
        out.push(m);
    }
    out
}

impl ExportMesh {
    /// The mesh as binary little-endian PLY (positions, normals and `u, v` when present).
    pub fn to_ply(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let mesh = PlyMesh {
            comment: "texfrac export",
            positions: &self.positions,
            // A mesh without normals is flat-shaded, one without (u, v) has none: PLY
            // properties with no values would be read as zeros.
            normals: (!self.normals.is_empty()).then_some(&self.normals[..]),
            uvs: (!self.uvs.is_empty()).then_some(&self.uvs[..]),
            triangles: &self.triangles,
        };
        write_ply(&mut bytes, &mesh).expect("writing to memory cannot fail");
        bytes
    }
}

impl SideFile for ExportMesh {
    fn name(&self) -> &str {
        &self.file
    }
    fn write_to(&self, path: &Path) -> Result<(), ExportError> {
        Ok(texfrac_framebuffer::write_bytes_atomically(
            path,
            &self.to_ply(),
        )?)
    }
}

impl SideFile for ExportBitmap {
    fn name(&self) -> &str {
        &self.file
    }
    fn write_to(&self, path: &Path) -> Result<(), ExportError> {
        let channels = [("Y", &self.data[..])];
        Ok(texfrac_framebuffer::write_exr_channels(
            path,
            self.width,
            self.height,
            &channels,
        )?)
    }
}

impl MitsubaExport {
    /// The diffuse scene's XML with light `i`'s emitter alone, reading the same meshes
    /// and bitmaps. With one unjittered sample a pixel Mitsuba estimates a pixel's direct
    /// light from a single emitter drawn for it, so a scene of several lights is rendered
    /// one light at a time.
    pub fn lit_by(&self, i: usize) -> Option<String> {
        let (first, last, one) = (
            self.emitters.first()?,
            self.emitters.last()?,
            self.emitters.get(i)?,
        );
        Some(format!(
            "{}{}{}",
            &self.xml[..first.start],
            &self.xml[one.clone()],
            &self.xml[last.end..]
        ))
    }

    /// Writes the XML to `xml` and its meshes and bitmaps beside it (each atomically);
    /// returns the paths written.
    pub fn write(&self, xml: &Path) -> Result<Vec<PathBuf>, ExportError> {
        let meshes = self.meshes.iter().map(|m| m as &dyn SideFile);
        let bitmaps = self.bitmaps.iter().map(|b| b as &dyn SideFile);
        let sides: Vec<&dyn SideFile> = meshes.chain(bitmaps).collect();
        write_bundle(xml, &self.xml, &sides)
    }
}
