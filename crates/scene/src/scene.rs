//! The validated scene model and its ray queries.

use glam::{DVec2, DVec3};
use std::sync::Arc;
use texfrac_geometry::{
    Aabb, Camera, Caps, Cone, Cylinder, GeometryError, Part, Plane, Shape, Sphere, ThetaRange,
    Transform, Transformed,
};
use texfrac_geometry::{BezierSurface, SphereSet, TriangleMesh};
use texfrac_shading::{BumpShading, Light, Material};
use texfrac_texture::{
    Bump, ColorRamp, Footprint, LinearMap, SurfaceMap, SurfaceParams, TextureLayer,
};

use crate::limits;

/// A value of the model that breaks a rule: which field (its key in the scene file) and
/// why. The file loader turns it into a [`crate::SceneError`] with the field's position.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct FieldError {
    /// The field's key, as written in scene files.
    pub field: &'static str,
    /// Why the value is refused.
    pub reason: String,
}

impl FieldError {
    fn new(field: &'static str, reason: impl Into<String>) -> Self {
        Self {
            field,
            reason: reason.into(),
        }
    }
}

/// Where the camera is and what it sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: DVec3,
    /// Point looked at (the image centre).
    pub look_at: DVec3,
    /// Upward direction of the image.
    pub up: DVec3,
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

/// How to render: image size, sampling and recursion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Samples per pixel (stratified jittered; 1 means one ray through each pixel centre).
    pub spp: u32,
    /// Reflection/refraction bounces after the primary hit.
    pub max_depth: u32,
    /// Seed of the sample jitter.
    pub seed: u64,
    /// Whether lights cast shadows.
    pub shadows: bool,
    /// Which renderer draws the scene.
    pub renderer: Renderer,
    /// How bump-perturbed normals are shaded (Blinn's, or with Mitsuba 3's shadowing term
    /// and flipping).
    pub bump_shading: BumpShading,
}

/// The two ways texfrac draws a scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Renderer {
    /// Ray tracing: a ray (or several) through every pixel (`texfrac-render`'s ray
    /// tracer).
    #[default]
    Raytrace,
    /// The paper's visible-priority sort of sub-pixel surface pieces.
    Priority,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            spp: 1,
            max_depth: 5,
            seed: 0,
            shadows: true,
            renderer: Renderer::Raytrace,
            bump_shading: BumpShading::Blinn,
        }
    }
}

impl RenderSettings {
    /// Checks the settings against the [`limits`]; on failure names the offending field
    /// and the reason, including the cap and how to stay within it.
    pub fn check(&self) -> Result<(), FieldError> {
        // Advice for a value over its cap; one below 1 needs none.
        let over = |v: u32, cap: u32, advice: &str| {
            if v > cap {
                format!(" {}", limits::within(advice))
            } else {
                String::new()
            }
        };
        for (field, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > limits::MAX_DIMENSION {
                return Err(FieldError::new(
                    field,
                    format!(
                        "must be between 1 and {} pixels, got {v}{}",
                        limits::MAX_DIMENSION,
                        over(v, limits::MAX_DIMENSION, "ask for a smaller image")
                    ),
                ));
            }
        }
        let pixels = u64::from(self.width) * u64::from(self.height);
        if pixels > limits::MAX_PIXELS {
            return Err(FieldError::new(
                "width",
                format!(
                    "{}x{} = {pixels} pixels is over the cap of {} {}",
                    self.width,
                    self.height,
                    limits::MAX_PIXELS,
                    limits::within("ask for a smaller image")
                ),
            ));
        }
        if self.spp == 0 || self.spp > limits::MAX_SPP {
            return Err(FieldError::new(
                "spp",
                format!(
                    "must be between 1 and {}, got {}{}",
                    limits::MAX_SPP,
                    self.spp,
                    over(self.spp, limits::MAX_SPP, "ask for fewer samples a pixel")
                ),
            ));
        }
        if self.max_depth > limits::MAX_DEPTH {
            return Err(FieldError::new(
                "max_depth",
                format!(
                    "must be at most {}, got {} {}",
                    limits::MAX_DEPTH,
                    self.max_depth,
                    limits::within("ask for fewer bounces")
                ),
            ));
        }
        Ok(())
    }
}

/// A shape as the scene file describes it, in world terms.
#[derive(Clone, Debug)]
pub enum ShapeSpec {
    /// Sphere of `radius` about `center`, poles along world +y (before `transform`).
    Sphere {
        /// Centre.
        center: DVec3,
        /// Radius.
        radius: f64,
        /// Azimuths kept.
        theta: ThetaRange,
    },
    /// Cylinder from `base` to `base + axis`.
    Cylinder {
        /// Centre of the bottom end.
        base: DVec3,
        /// From the bottom end's centre to the top end's; its length is the height.
        axis: DVec3,
        /// Radius.
        radius: f64,
        /// End caps.
        caps: Caps,
        /// Azimuths kept.
        theta: ThetaRange,
    },
    /// Cone (frustum) from `base` (radius `radius_base`) to `base + axis` (`radius_top`).
    Cone {
        /// Centre of the bottom end.
        base: DVec3,
        /// From the bottom end's centre to the top end's.
        axis: DVec3,
        /// Radius at `base`.
        radius_base: f64,
        /// Radius at `base + axis` (0 for a pointed cone).
        radius_top: f64,
        /// End caps.
        caps: Caps,
        /// Azimuths kept.
        theta: ThetaRange,
    },
    /// A surface of bicubic Bezier patches (control points `[i][j]`, `i` along `u`).
    Bezier {
        /// Each patch's 16 control points.
        patches: Arc<Vec<[[DVec3; 4]; 4]>>,
    },
    /// A set of spheres read from a point file (`shape = "spheres"`): each exactly the
    /// `Sphere` of its radius at its centre, so a set renders as the same spheres given
    /// one object each would.
    Spheres {
        /// The file it came from (for exporters and messages).
        path: String,
        /// The spheres.
        set: Arc<SphereSet>,
        /// Each sphere's colour (linear RGB, in the set's order, `Part::Sphere(k)` wearing
        /// the `k`-th), worn instead of the material's `color`, when the file gives them.
        colors: Option<Arc<Vec<[f32; 3]>>>,
    },
    /// A triangle mesh read from a file.
    Mesh {
        /// The file it came from (for exporters and messages).
        path: String,
        /// The mesh.
        mesh: Arc<TriangleMesh>,
    },
    /// A terrain tile set on disk (`texfrac terrain --tile`), read tile by tile as rays
    /// reach it.
    TileSet {
        /// The folder as the scene file names it.
        path: String,
        /// The shape.
        shape: Arc<texfrac_tiles::TileSetShape>,
    },
    /// A fractal terrain by the paper's triangle subdivision: the unit-square terrain of
    /// `params`, stretched to `size.x` (along x) by `size.y` (along z), centred on `center`,
    /// heights along y (plus `center.y`).
    Terrain {
        /// Generator parameters.
        params: texfrac_fractal::TerrainParams,
        /// Centre of the square.
        center: DVec3,
        /// Extents along x and z.
        size: DVec2,
        /// Height below which the terrain was flooded flat, if any.
        sea_level: Option<f64>,
        /// The generated mesh, in world units.
        mesh: Arc<TriangleMesh>,
    },
    /// Plane through `point` with normal `normal`; a `size.x` by `size.y` rectangle when
    /// `size` is given.
    Plane {
        /// A point of the plane (the rectangle's centre).
        point: DVec3,
        /// Normal (the side that faces the viewer does not matter: shading is two-sided).
        normal: DVec3,
        /// Full extents of the rectangle, or `None` for an infinite plane.
        size: Option<DVec2>,
    },
}

impl ShapeSpec {
    /// Builds the shape in object space and its placement, `user * placement`.
    pub fn build(&self, user: &Transform) -> Result<Box<dyn Shape>, GeometryError> {
        Ok(match *self {
            ShapeSpec::Sphere {
                center,
                radius,
                theta,
            } => {
                let s = Sphere::new(radius)?.with_theta(theta);
                Box::new(Transformed::new(s, *user * Transform::translate(center)?))
            }
            ShapeSpec::Cylinder {
                base,
                axis,
                radius,
                caps,
                theta,
            } => {
                let s = Cylinder::new(radius, axis.length())?
                    .with_caps(caps)
                    .with_theta(theta);
                Box::new(Transformed::new(
                    s,
                    *user * Transform::frame_y_to(base, axis)?,
                ))
            }
            ShapeSpec::Cone {
                base,
                axis,
                radius_base,
                radius_top,
                caps,
                theta,
            } => {
                let s = Cone::new(radius_base, radius_top, axis.length())?
                    .with_caps(caps)
                    .with_theta(theta);
                Box::new(Transformed::new(
                    s,
                    *user * Transform::frame_y_to(base, axis)?,
                ))
            }
            ShapeSpec::Plane {
                point,
                normal,
                size,
            } => {
                let s = match size {
                    Some(sz) => Plane::rectangle(0.5 * sz.x, 0.5 * sz.y)?,
                    None => Plane::infinite(),
                };
                Box::new(Transformed::new(
                    s,
                    *user * Transform::frame_y_to(point, normal)?,
                ))
            }
            ShapeSpec::Bezier { ref patches } => {
                Box::new(Transformed::new(BezierSurface::new(patches)?, *user))
            }
            ShapeSpec::Mesh { ref mesh, .. } | ShapeSpec::Terrain { ref mesh, .. } => {
                Box::new(Transformed::new(mesh.clone(), *user))
            }
            // Unwrapped when not moved: an identity around the set would cost a matrix
            // product a ray and normalise each normal once more.
            ShapeSpec::Spheres { ref set, .. } if *user == Transform::IDENTITY => {
                Box::new(set.clone())
            }
            ShapeSpec::Spheres { ref set, .. } => Box::new(Transformed::new(set.clone(), *user)),
            ShapeSpec::TileSet { ref shape, .. } => {
                Box::new(Transformed::new(shape.clone(), *user))
            }
        })
    }

    /// How the shape's `(u, v)` give its natural parameters: `params = origin + scale *
    /// uv`, where the parameters are `(theta, phi)` on a sphere (radians; `phi` the
    /// latitude), `(theta, h)` on a cylinder or cone body (`h` the height along the
    /// axis), and `(u, v)` themselves on a plane.
    pub fn params(&self) -> SurfaceParams {
        use std::f64::consts::PI;
        match *self {
            ShapeSpec::Sphere { .. } | ShapeSpec::Spheres { .. } => {
                let theta = self.azimuths();
                SurfaceParams {
                    origin: DVec2::new(theta.min(), -0.5 * PI),
                    scale: DVec2::new(theta.span(), PI),
                }
            }
            ShapeSpec::Cylinder { axis, theta, .. } | ShapeSpec::Cone { axis, theta, .. } => {
                SurfaceParams {
                    origin: DVec2::new(theta.min(), 0.0),
                    scale: DVec2::new(theta.span(), axis.length()),
                }
            }
            ShapeSpec::Plane { .. }
            | ShapeSpec::Bezier { .. }
            | ShapeSpec::Mesh { .. }
            | ShapeSpec::Terrain { .. }
            | ShapeSpec::TileSet { .. } => SurfaceParams {
                origin: DVec2::ZERO,
                scale: DVec2::ONE,
            },
        }
    }

    /// Why the visible-priority renderer cannot draw this shape, with the key of the
    /// object's table that is to blame, or `None` when it can.
    pub fn priority_refusal(&self) -> Option<(&'static str, &'static str)> {
        match self {
            _ if !self.is_bounded() => Some(("size", PRIORITY_NEEDS_BOUNDS)),
            ShapeSpec::TileSet { .. } => Some(("tiles", PRIORITY_NO_TILE_SETS)),
            ShapeSpec::Spheres { .. } => Some(("shape", PRIORITY_NO_SPHERE_SETS)),
            _ => None,
        }
    }

    /// The azimuths a sphere, cylinder or cone keeps (every one for the spheres of a set
    /// and for the other shapes).
    pub fn azimuths(&self) -> ThetaRange {
        match *self {
            ShapeSpec::Sphere { theta, .. }
            | ShapeSpec::Cylinder { theta, .. }
            | ShapeSpec::Cone { theta, .. } => theta,
            _ => ThetaRange::FULL,
        }
    }

    /// `false` for an infinite plane, the one shape without finite bounds (which the
    /// visible-priority renderer cannot subdivide: see [`PRIORITY_NEEDS_BOUNDS`]).
    pub fn is_bounded(&self) -> bool {
        !matches!(self, ShapeSpec::Plane { size: None, .. })
    }

    /// The shape's name as written in scene files.
    pub fn kind(&self) -> &'static str {
        match self {
            ShapeSpec::Sphere { .. } => "sphere",
            ShapeSpec::Cylinder { .. } => "cylinder",
            ShapeSpec::Cone { .. } => "cone",
            ShapeSpec::Plane { .. } => "plane",
            ShapeSpec::Bezier { .. } => "bezier",
            ShapeSpec::Mesh { .. } => "mesh",
            ShapeSpec::Spheres { .. } => "spheres",
            ShapeSpec::Terrain { .. } | ShapeSpec::TileSet { .. } => "terrain",
        }
    }
}

/// Where a table starts in its scene file, for messages about what it describes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Origin {
    /// The scene file's name as given.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// The limits a scene's `[verify]` table may set for its cross-validation, each with what
/// it bounds. `psnr_db` is a least value; the rest are largest values.
pub const VERIFY_LIMITS: &[(&str, &str)] = &[
    (
        "povray_psnr_db",
        "least PSNR against POV-Ray away from silhouettes, dB",
    ),
    (
        "povray_over",
        "largest fraction of pixels more than 8 codes from POV-Ray's",
    ),
    ("povray_flip", "largest mean FLIP against POV-Ray"),
    (
        "mitsuba_depth_p99",
        "largest 99th percentile of Mitsuba's relative depth error",
    ),
    (
        "mitsuba_normal_p99_deg",
        "largest 99th percentile of the normal angle to Mitsuba's, degrees",
    ),
    (
        "mitsuba_diffuse_over",
        "largest fraction of pixels more than 3% from Mitsuba's diffuse render",
    ),
];

/// A limit set by a scene's `[verify]` table, with the reason the file gives for it.
#[derive(Clone, Debug, PartialEq)]
pub struct VerifyLimit {
    /// One of [`VERIFY_LIMITS`]' names.
    pub name: &'static str,
    /// The limit.
    pub limit: f64,
    /// Why this scene needs it.
    pub reason: String,
    /// Where the file sets it.
    pub origin: Origin,
}

/// One object of a scene.
#[derive(Clone, Debug)]
pub struct Object {
    /// Name given in the file (or `object[i]`).
    pub name: String,
    /// The shape as described.
    pub spec: ShapeSpec,
    /// The extra transform applied after the shape's own placement; for an instance, its
    /// placement times the prototype's own transform, so that `spec` and `transform`
    /// describe it as a standalone object would.
    pub transform: Transform,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// Where the material's texture square lies on this object, when the material has a
    /// texture or a bump function.
    pub surface: Option<SurfaceMap>,
    /// Where the file describes it (`None` for objects built in code).
    pub origin: Option<Origin>,
    /// For an instance (`[[instance]]`), the object it places and where.
    pub instance: Option<Box<Instance>>,
    shape: Arc<dyn Shape>,
    bounds: Aabb,
}

/// What an instance places: its prototype, whose shape (and the BVH inside it) every
/// instance of it shares, and the placement of that prototype in the world.
#[derive(Clone, Debug)]
pub struct Instance {
    /// The placed object, as it stands without the instance (a `template` object is not
    /// drawn itself).
    pub of: Arc<Object>,
    /// World from the prototype's world: applied after the prototype's own transform.
    pub placement: Transform,
}

/// A material as the scene holds it: the Phong coefficients plus optional texture,
/// bump function and texture placement.
#[derive(Clone, Debug)]
pub struct SceneMaterial {
    /// Name in the file.
    pub name: String,
    /// Phong coefficients and colour.
    pub phong: Material,
    /// Texture blended into the colour.
    pub texture: Option<TextureLayer>,
    /// Perturbation of the shading normal.
    pub bump: Option<Bump>,
    /// Where the texture square goes on each shape.
    pub mapping: MappingSpec,
    /// Colour by world height (`y` of the hit point) instead of `phong.color`.
    pub ramp: Option<ColorRamp>,
}

impl SceneMaterial {
    /// Why a set of spheres that colours each sphere cannot wear this material, if it
    /// cannot: a texture or a height ramp would colour them otherwise.
    pub fn clash_with_colors(&self) -> Option<&'static str> {
        match (&self.texture, &self.ramp) {
            (Some(_), _) => Some("its material cannot also have a texture (drop one of the two)"),
            (_, Some(_)) => {
                Some("its material cannot also colour by height (drop `ramp` or the colours)")
            }
            _ => None,
        }
    }

    /// Where this material's texture square lies on a shape of `spec` (by its mapping),
    /// when the material has a texture or a bump function to place.
    pub fn surface_on(&self, spec: &ShapeSpec) -> Result<Option<SurfaceMap>, MappingError> {
        if self.texture.is_none() && self.bump.is_none() {
            return Ok(None);
        }
        Ok(Some(SurfaceMap {
            params: spec.params(),
            map: self.mapping.resolve(spec)?,
        }))
    }
}

/// Which natural-parameter values the texture square's edges land on (the paper's corner
/// correspondence), as given in a material's `mapping` table; anything not given defaults
/// to the shape's own full range, with the texture's top row (`y_i = 0`) at the top of the
/// shape.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MappingSpec {
    /// `theta` at `x_i = 0` and `x_i = 1`, radians (spheres, cylinders, cones).
    pub theta: Option<[f64; 2]>,
    /// Latitude `phi` at `y_i = 0` and `y_i = 1`, radians (spheres).
    pub phi: Option<[f64; 2]>,
    /// Height `h` at `y_i = 0` and `y_i = 1` (cylinders, cones).
    pub h: Option<[f64; 2]>,
    /// Plane `u` at `x_i = 0` and `x_i = 1`.
    pub u: Option<[f64; 2]>,
    /// Plane `v` at `y_i = 0` and `y_i = 1`.
    pub v: Option<[f64; 2]>,
}

/// One natural parameter a [`MappingSpec`] can place.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MappingParam {
    /// The azimuth `theta`.
    Theta,
    /// A sphere's latitude `phi`.
    Phi,
    /// The height `h` along a cylinder's or cone's axis.
    H,
    /// A plane's, patch's or mesh's `u`.
    U,
    /// A plane's, patch's or mesh's `v`.
    V,
}

/// Why a [`MappingSpec`] does not place a texture square on a shape.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MappingError {
    /// The spec sets a parameter the shape does not have.
    #[error("does not apply to a {shape}")]
    NotAParameter {
        /// The parameter.
        param: MappingParam,
        /// The shape's kind.
        shape: &'static str,
    },
    /// The corners give no invertible map.
    #[error("{0}")]
    Degenerate(String),
}

impl MappingSpec {
    /// The linear map for `spec`'s shape, or which parameter does not apply to it.
    pub fn resolve(&self, spec: &ShapeSpec) -> Result<LinearMap, MappingError> {
        use MappingParam::{H, Phi, Theta, U, V};
        use std::f64::consts::FRAC_PI_2;
        let forbid = |params: &[(MappingParam, bool)]| match params.iter().find(|p| p.1) {
            Some(&(param, _)) => Err(MappingError::NotAParameter {
                param,
                shape: spec.kind(),
            }),
            None => Ok(()),
        };
        let ([x0, x1], [y0, y1]) = match *spec {
            ShapeSpec::Sphere { .. } | ShapeSpec::Spheres { .. } => {
                let theta = spec.azimuths();
                forbid(&[
                    (H, self.h.is_some()),
                    (U, self.u.is_some()),
                    (V, self.v.is_some()),
                ])?;
                (
                    self.theta.unwrap_or([theta.min(), theta.max()]),
                    self.phi.unwrap_or([FRAC_PI_2, -FRAC_PI_2]),
                )
            }
            ShapeSpec::Cylinder { theta, axis, .. } | ShapeSpec::Cone { theta, axis, .. } => {
                forbid(&[
                    (Phi, self.phi.is_some()),
                    (U, self.u.is_some()),
                    (V, self.v.is_some()),
                ])?;
                (
                    self.theta.unwrap_or([theta.min(), theta.max()]),
                    self.h.unwrap_or([axis.length(), 0.0]),
                )
            }
            ShapeSpec::Plane { .. }
            | ShapeSpec::Bezier { .. }
            | ShapeSpec::Mesh { .. }
            | ShapeSpec::Terrain { .. }
            | ShapeSpec::TileSet { .. } => {
                forbid(&[
                    (Theta, self.theta.is_some()),
                    (Phi, self.phi.is_some()),
                    (H, self.h.is_some()),
                ])?;
                (self.u.unwrap_or([0.0, 1.0]), self.v.unwrap_or([1.0, 0.0]))
            }
        };
        LinearMap::from_corners(x0, x1, y0, y1).map_err(|e| MappingError::Degenerate(e.to_string()))
    }
}

impl Object {
    /// Builds an object, failing when the shape's parameters are invalid. `surface` places
    /// the material's texture square on it (see [`MappingSpec::resolve`]).
    pub fn new(
        name: String,
        spec: ShapeSpec,
        transform: Transform,
        material: usize,
        surface: Option<SurfaceMap>,
    ) -> Result<Self, GeometryError> {
        let shape: Arc<dyn Shape> = Arc::from(spec.build(&transform)?);
        let bounds = shape.bounds();
        Ok(Self {
            name,
            spec,
            transform,
            material,
            surface,
            origin: None,
            instance: None,
            shape,
            bounds,
        })
    }

    /// An instance named `name` of `prototype` placed by `placement`: the prototype's
    /// shape under one more transform, shared rather than copied, wearing its material.
    /// Fails when the two transforms compose to a singular one.
    pub fn instance(
        name: String,
        prototype: Arc<Object>,
        placement: Transform,
    ) -> Result<Self, GeometryError> {
        let transform = Transform::from_affine(placement.affine() * prototype.transform.affine())?;
        let shape: Arc<dyn Shape> = Arc::new(Transformed::new(prototype.shape.clone(), placement));
        Ok(Self {
            name,
            spec: prototype.spec.clone(),
            transform,
            material: prototype.material,
            surface: prototype.surface,
            origin: None,
            bounds: shape.bounds(),
            shape,
            instance: Some(Box::new(Instance {
                of: prototype,
                placement,
            })),
        })
    }

    /// The placed shape.
    pub fn shape(&self) -> &dyn Shape {
        self.shape.as_ref()
    }

    /// The placed shape, to share.
    pub fn shared_shape(&self) -> Arc<dyn Shape> {
        self.shape.clone()
    }

    /// The colour `part` wears under material `m` before textures: the sphere's own in a
    /// set with colours, else the material's.
    pub fn base_color(&self, m: &SceneMaterial, part: Part) -> DVec3 {
        match (&self.spec, part) {
            (
                ShapeSpec::Spheres {
                    colors: Some(c), ..
                },
                Part::Sphere(k),
            ) => DVec3::from(c[k as usize].map(f64::from)),
            _ => m.phong.color,
        }
    }

    /// The height a material's colour ramp reads at world point `p`: its `y`, in the
    /// prototype's frame for an instance (a ramp moves with its instance, as a texture
    /// does).
    pub fn ramp_height(&self, p: DVec3) -> f64 {
        match &self.instance {
            Some(i) => i.placement.inverse().point(p).y,
            None => p.y,
        }
    }

    /// World bounds of the placed shape (infinite for an infinite plane).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The shading normal that `bump` (this object's material's bump function) gives at
    /// `uv` of `part` for a pixel whose footprint in `(u, v)` is `duv`, where the surface
    /// has tangents and outward normal `frame = (dpdu, dpdv, n)`:
    /// [`Bump::filtered_normal_at`] under this object's [`SurfaceMap`]; `None` where no
    /// bump applies (no bump, or a part the texture square does not cover).
    pub fn bumped_normal(
        &self,
        bump: Option<&Bump>,
        part: Part,
        (uv, duv): (DVec2, &Footprint),
        frame: (DVec3, DVec3, DVec3),
    ) -> Option<DVec3> {
        Some(bump?.filtered_normal_at(self.surface_for(part)?, uv, duv, frame))
    }

    /// The texture placement that applies to `part`: textures and bumps cover bodies,
    /// Bezier patches and each sphere of a set; caps (whose `(u, v)` have no counterpart in
    /// the paper's maps) and mesh faces show the plain material.
    pub fn surface_for(&self, part: Part) -> Option<&SurfaceMap> {
        match part {
            Part::Body | Part::Patch(_) | Part::Sphere(_) => self.surface.as_ref(),
            Part::BottomCap | Part::TopCap | Part::Face(_) => None,
        }
    }
}

/// The name of the material of objects that name none.
pub(crate) const DEFAULT_MATERIAL: &str = "<default>";

/// Index of the implicit default material (white Phong defaults), added on first use.
pub(crate) fn default_material(materials: &mut Vec<SceneMaterial>) -> usize {
    if let Some(i) = materials.iter().position(|m| m.name == DEFAULT_MATERIAL) {
        return i;
    }
    materials.push(SceneMaterial {
        name: DEFAULT_MATERIAL.to_owned(),
        phong: Material::default(),
        texture: None,
        bump: None,
        mapping: MappingSpec::default(),
        ramp: None,
    });
    materials.len() - 1
}

/// Why the visible-priority renderer refuses a set of spheres.
pub const PRIORITY_NO_SPHERE_SETS: &str = "the priority renderer does not split sets of spheres \
     into pieces (a million spheres would be a million surfaces to subdivide): render it with \
     the ray tracer";

/// Why the visible-priority renderer refuses a terrain tile set.
pub const PRIORITY_NO_TILE_SETS: &str = "the priority renderer cannot split a terrain tile set \
     into pieces (it would evaluate every tile at once): render it with the ray tracer";

/// Why the visible-priority renderer refuses an unbounded shape: it subdivides every
/// surface into pieces smaller than a pixel, and an infinite plane has no end.
pub const PRIORITY_NEEDS_BOUNDS: &str = "the priority renderer needs finite planes: give this plane a `size` \
     (or render with `renderer = \"raytrace\"`)";

/// A validated scene, ready to render.
#[derive(Debug)]
pub struct Scene {
    /// Camera.
    pub camera: CameraSpec,
    /// Render settings.
    pub settings: RenderSettings,
    /// Colour of rays that hit nothing.
    pub background: DVec3,
    /// Ambient light `Ia`.
    pub ambient: DVec3,
    /// Lights.
    pub lights: Vec<Light>,
    /// Materials; objects refer to them by index.
    pub materials: Vec<SceneMaterial>,
    /// Objects; an object's index is its `object_id`.
    pub objects: Vec<Object>,
    /// Cross-validation limits the file sets (its `[verify]` table).
    pub verify: Vec<VerifyLimit>,
    /// The files the scene was built from besides its own text, in the order read: its
    /// images, meshes and patch files, and each tile set's `tiles.json` (not its tiles,
    /// which may be terabytes). Empty for built-in assets and scenes made in code.
    pub inputs: Vec<std::path::PathBuf>,
}

impl Scene {
    /// The same scene with every texture and bump read by its point lookup
    /// ([`Texture::point_sampled`](texfrac_texture::Texture::point_sampled),
    /// [`Bump::point_sampled`]): the images the peers, which do not filter, are compared
    /// against, and the ones the golden images hold.
    pub fn point_sampled(mut self) -> Scene {
        for m in &mut self.materials {
            if let Some(layer) = &mut m.texture {
                layer.texture = layer.texture.point_sampled();
            }
            m.bump = m.bump.as_ref().map(Bump::point_sampled);
        }
        self
    }

    /// Adds `set` as an object named `name` wearing material `material` (the default
    /// material, white Phong, for `None`) and, when given, each sphere its colour
    /// (`colors`, linear RGB in the set's order), unmoved: what a `shape = "spheres"` table
    /// gives, from spheres already in memory (Python's `texfrac.spheres`). Fails, naming
    /// what is wrong, for a sphere past a scene file's limits ([`crate::sphere_problem`]),
    /// colours of the wrong number or past their limits ([`crate::color_problem`]), a
    /// material the scene does not define, one whose mapping does not fit a sphere, or one
    /// with a texture or ramp for colours to clash with.
    pub fn add_spheres(
        &mut self,
        name: String,
        set: Arc<SphereSet>,
        colors: Option<Arc<Vec<[f32; 3]>>>,
        material: Option<&str>,
    ) -> Result<(), String> {
        let problem = set.spheres().iter().find_map(crate::sphere_problem);
        if let Some(why) = problem {
            return Err(format!("a sphere's {why}"));
        }
        if let Some(c) = &colors {
            if c.len() != set.len() {
                return Err(format!("{} colours for {} spheres", c.len(), set.len()));
            }
            if let Some((k, why)) =
                (c.iter().enumerate()).find_map(|(k, c)| Some((k, crate::color_problem(c)?)))
            {
                return Err(format!("colour {k}: {why}"));
            }
        }
        let m = match material {
            None => default_material(&mut self.materials),
            Some(wanted) => (self.materials.iter().position(|m| m.name == wanted))
                .ok_or_else(|| crate::file::materials::unknown_material(wanted, &self.materials))?,
        };
        if colors.is_some()
            && let Some(why) = self.materials[m].clash_with_colors()
        {
            return Err(format!("{name} gives each sphere its colour: {why}"));
        }
        let spec = ShapeSpec::Spheres {
            path: format!("<{name}>"),
            set,
            colors,
        };
        let surface =
            (self.materials[m].surface_on(&spec)).map_err(|e| format!("{e} (used by {name})"))?;
        let object =
            Object::new(name, spec, Transform::IDENTITY, m, surface).map_err(|e| e.to_string())?;
        self.objects.push(object);
        Ok(())
    }

    /// The camera for the current settings.
    pub fn build_camera(&self) -> Result<Camera, GeometryError> {
        Camera::look_at(
            self.camera.eye,
            self.camera.look_at,
            self.camera.up,
            self.camera.fov_deg.to_radians(),
            self.settings.width,
            self.settings.height,
        )
    }

    /// Replaces image size and samples per pixel, checking them against the limits.
    pub fn override_settings(
        &mut self,
        width: Option<u32>,
        height: Option<u32>,
        spp: Option<u32>,
    ) -> Result<(), FieldError> {
        let mut s = self.settings;
        s.width = width.unwrap_or(s.width);
        s.height = height.unwrap_or(s.height);
        s.spp = spp.unwrap_or(s.spp);
        s.check()?;
        self.settings = s;
        Ok(())
    }
}
