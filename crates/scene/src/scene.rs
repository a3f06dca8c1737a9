//! The validated scene model and its ray queries.

use glam::{DVec2, DVec3};
use texfrac_geometry::{
    Aabb, Camera, Caps, Cone, Cylinder, GeometryError, Hit, Plane, Ray, Shape, Sphere, ThetaRange,
    Transform, Transformed,
};
use texfrac_shading::{Light, Material, World};

use crate::limits;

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
        }
    }
}

impl RenderSettings {
    /// Checks the settings against the [`limits`]; on failure returns the offending field
    /// and the reason, including the cap and how to raise it.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let raise = "(a cap against typos: raise it in crates/scene/src/limits.rs)";
        for (field, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > limits::MAX_DIMENSION {
                return Err((
                    field,
                    format!(
                        "must be between 1 and {} pixels {raise}, got {v}",
                        limits::MAX_DIMENSION
                    ),
                ));
            }
        }
        let pixels = u64::from(self.width) * u64::from(self.height);
        if pixels > limits::MAX_PIXELS {
            return Err((
                "width",
                format!(
                    "{}x{} = {pixels} pixels is over the cap of {} {raise}",
                    self.width,
                    self.height,
                    limits::MAX_PIXELS
                ),
            ));
        }
        if self.spp == 0 || self.spp > limits::MAX_SPP {
            return Err((
                "spp",
                format!(
                    "must be between 1 and {} {raise}, got {}",
                    limits::MAX_SPP,
                    self.spp
                ),
            ));
        }
        if self.max_depth > limits::MAX_DEPTH {
            return Err((
                "max_depth",
                format!(
                    "must be at most {} {raise}, got {}",
                    limits::MAX_DEPTH,
                    self.max_depth
                ),
            ));
        }
        Ok(())
    }
}

/// A shape as the scene file describes it, in world terms.
#[derive(Clone, Copy, Debug, PartialEq)]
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
        })
    }

    /// The shape's name as written in scene files.
    pub fn kind(&self) -> &'static str {
        match self {
            ShapeSpec::Sphere { .. } => "sphere",
            ShapeSpec::Cylinder { .. } => "cylinder",
            ShapeSpec::Cone { .. } => "cone",
            ShapeSpec::Plane { .. } => "plane",
        }
    }
}

/// One object of a scene.
#[derive(Debug)]
pub struct Object {
    /// Name given in the file (or `object[i]`).
    pub name: String,
    /// The shape as described.
    pub spec: ShapeSpec,
    /// The extra transform applied after the shape's own placement.
    pub transform: Transform,
    /// Index into [`Scene::materials`].
    pub material: usize,
    shape: Box<dyn Shape>,
    bounds: Aabb,
}

impl Object {
    /// Builds an object, failing when the shape's parameters are invalid.
    pub fn new(
        name: String,
        spec: ShapeSpec,
        transform: Transform,
        material: usize,
    ) -> Result<Self, GeometryError> {
        let shape = spec.build(&transform)?;
        let bounds = shape.bounds();
        Ok(Self {
            name,
            spec,
            transform,
            material,
            shape,
            bounds,
        })
    }

    /// The placed shape.
    pub fn shape(&self) -> &dyn Shape {
        self.shape.as_ref()
    }
}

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
    /// Named materials; objects refer to them by index.
    pub materials: Vec<(String, Material)>,
    /// Objects; an object's index is its `object_id`.
    pub objects: Vec<Object>,
}

impl Scene {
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
    ) -> Result<(), (&'static str, String)> {
        let mut s = self.settings;
        s.width = width.unwrap_or(s.width);
        s.height = height.unwrap_or(s.height);
        s.spp = spp.unwrap_or(s.spp);
        s.check()?;
        self.settings = s;
        Ok(())
    }
}

impl World for Scene {
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        let mut best: Option<(usize, texfrac_geometry::BasicHit)> = None;
        let mut t_near = t_max;
        for (i, o) in self.objects.iter().enumerate() {
            if o.bounds.hit_interval(ray, t_near).is_none() {
                continue;
            }
            if let Some(b) = o.shape.basic_intersect(ray, t_near) {
                t_near = b.t;
                best = Some((i, b));
            }
        }
        best.map(|(i, b)| {
            let mut h = self.objects[i].shape.hit_record(ray, &b);
            h.object_id = i as u32;
            h
        })
    }

    fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.objects
            .iter()
            .any(|o| o.bounds.hit_interval(ray, t_max).is_some() && o.shape.occluded(ray, t_max))
    }

    fn material(&self, object_id: u32) -> &Material {
        &self.materials[self.objects[object_id as usize].material].1
    }

    fn lights(&self) -> &[Light] {
        &self.lights
    }

    fn ambient(&self) -> DVec3 {
        self.ambient
    }

    fn background(&self, _dir: DVec3) -> DVec3 {
        self.background
    }
}
