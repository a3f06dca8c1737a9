//! A small safe layer over Embree 4's C API (`embree4-sys`): a device, scenes of sphere
//! points, cone curves and triangles, single-ray queries and packets of eight.
//!
//! `embree4-rs` wraps triangle meshes and user geometry but keeps the device handle
//! private, so the geometry types it does not wrap (spheres, cone curves) are built here
//! on a device of our own; user geometry uses `embree4-rs` (see [`crate::user`]).

use std::ptr::null_mut;

use embree4_sys as sys;
use glam::{DVec3, Vec3};
use texfrac_geometry::Ray;

/// An Embree call failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Embree: {what} failed: {code:?}")]
pub struct EmbreeError {
    /// What was being done.
    pub what: &'static str,
    /// Embree's error code.
    pub code: sys::RTCError,
}

/// An Embree device.
pub struct Device {
    handle: sys::RTCDevice,
}

// Embree devices are thread-safe (the API is documented as such for queries).
unsafe impl Send for Device {}
unsafe impl Sync for Device {}

impl Device {
    /// A device with Embree's default configuration.
    pub fn new() -> Result<Self, EmbreeError> {
        let handle = unsafe { sys::rtcNewDevice(std::ptr::null()) };
        if handle.is_null() {
            return Err(EmbreeError {
                what: "rtcNewDevice",
                code: sys::RTCError::UNKNOWN,
            });
        }
        Ok(Device { handle })
    }

    /// The library's version, as `major.minor.patch` (the library actually loaded, not
    /// the headers compiled against).
    pub fn version(&self) -> String {
        let v = unsafe { sys::rtcGetDeviceProperty(self.handle, sys::RTCDeviceProperty::VERSION) };
        format!("{}.{}.{}", v / 10000, (v / 100) % 100, v % 100)
    }

    fn check(&self, what: &'static str) -> Result<(), EmbreeError> {
        let code = unsafe { sys::rtcGetDeviceError(self.handle) };
        if code == sys::RTCError::NONE {
            Ok(())
        } else {
            Err(EmbreeError { what, code })
        }
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        unsafe { sys::rtcReleaseDevice(self.handle) };
    }
}

/// A scene being built.
pub struct SceneBuilder<'d> {
    device: &'d Device,
    handle: sys::RTCScene,
}

/// The geometry kinds used here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `RTC_GEOMETRY_TYPE_SPHERE_POINT`.
    Spheres,
    /// `RTC_GEOMETRY_TYPE_CONE_LINEAR_CURVE`.
    Cones,
    /// `RTC_GEOMETRY_TYPE_TRIANGLE`.
    Triangles,
}

impl<'d> SceneBuilder<'d> {
    /// An empty scene; `robust` sets `RTC_SCENE_FLAG_ROBUST` (Embree documents that
    /// without it rays may slip through the shared edges of triangles).
    pub fn new(device: &'d Device, robust: bool) -> Result<Self, EmbreeError> {
        let handle = unsafe { sys::rtcNewScene(device.handle) };
        device.check("rtcNewScene")?;
        if robust {
            unsafe { sys::rtcSetSceneFlags(handle, sys::RTCSceneFlags::ROBUST) };
            device.check("rtcSetSceneFlags")?;
        }
        Ok(SceneBuilder { device, handle })
    }

    fn attach(&mut self, geometry: sys::RTCGeometry) -> Result<u32, EmbreeError> {
        unsafe { sys::rtcCommitGeometry(geometry) };
        self.device.check("rtcCommitGeometry")?;
        let id = unsafe { sys::rtcAttachGeometry(self.handle, geometry) };
        unsafe { sys::rtcReleaseGeometry(geometry) };
        self.device.check("rtcAttachGeometry")?;
        Ok(id)
    }

    /// Copies `items` into a new buffer of `geometry`.
    fn buffer<T: Copy>(
        &self,
        geometry: sys::RTCGeometry,
        kind: sys::RTCBufferType,
        format: sys::RTCFormat,
        items: &[T],
    ) -> Result<(), EmbreeError> {
        let ptr = unsafe {
            sys::rtcSetNewGeometryBuffer(
                geometry,
                kind,
                0,
                format,
                std::mem::size_of::<T>(),
                items.len(),
            )
        };
        self.device.check("rtcSetNewGeometryBuffer")?;
        if ptr.is_null() {
            return Err(EmbreeError {
                what: "rtcSetNewGeometryBuffer",
                code: sys::RTCError::OUT_OF_MEMORY,
            });
        }
        // Embree's buffers are 16-byte aligned and hold `items.len()` items of this size.
        unsafe {
            std::ptr::copy_nonoverlapping(items.as_ptr(), ptr as *mut T, items.len());
        }
        Ok(())
    }

    fn new_geometry(&self, kind: sys::RTCGeometryType) -> Result<sys::RTCGeometry, EmbreeError> {
        let g = unsafe { sys::rtcNewGeometry(self.device.handle, kind) };
        self.device.check("rtcNewGeometry")?;
        Ok(g)
    }

    /// Analytic spheres `(x, y, z, radius)`, single precision.
    pub fn spheres(&mut self, points: &[[f32; 4]]) -> Result<u32, EmbreeError> {
        let g = self.new_geometry(sys::RTCGeometryType::SPHERE_POINT)?;
        self.buffer(
            g,
            sys::RTCBufferType::VERTEX,
            sys::RTCFormat::FLOAT4,
            points,
        )?;
        self.attach(g)
    }

    /// Capped cones, one a segment from `(x, y, z, r)` to `(x, y, z, r)`: Embree's
    /// `CONE_LINEAR_CURVE`, a quadric cone between the two radii closed by flat discs at
    /// both ends (no neighbour flags, so both ends of each segment are capped).
    pub fn cones(&mut self, segments: &[[[f32; 4]; 2]]) -> Result<u32, EmbreeError> {
        let g = self.new_geometry(sys::RTCGeometryType::CONE_LINEAR_CURVE)?;
        let vertices: Vec<[f32; 4]> = segments.iter().flatten().copied().collect();
        let index: Vec<u32> = (0..segments.len() as u32).map(|i| 2 * i).collect();
        let flags = vec![0u8; segments.len()];
        self.buffer(
            g,
            sys::RTCBufferType::VERTEX,
            sys::RTCFormat::FLOAT4,
            &vertices,
        )?;
        self.buffer(g, sys::RTCBufferType::INDEX, sys::RTCFormat::UINT, &index)?;
        self.buffer(g, sys::RTCBufferType::FLAGS, sys::RTCFormat::UCHAR, &flags)?;
        self.attach(g)
    }

    /// An indexed triangle mesh.
    pub fn triangles(
        &mut self,
        positions: &[[f32; 3]],
        triangles: &[[u32; 3]],
    ) -> Result<u32, EmbreeError> {
        let g = self.new_geometry(sys::RTCGeometryType::TRIANGLE)?;
        self.buffer(
            g,
            sys::RTCBufferType::VERTEX,
            sys::RTCFormat::FLOAT3,
            positions,
        )?;
        self.buffer(
            g,
            sys::RTCBufferType::INDEX,
            sys::RTCFormat::UINT3,
            triangles,
        )?;
        self.attach(g)
    }

    /// Builds the BVH.
    pub fn commit(self) -> Result<Scene<'d>, EmbreeError> {
        unsafe { sys::rtcCommitScene(self.handle) };
        self.device.check("rtcCommitScene")?;
        let s = Scene {
            device: self.device,
            handle: self.handle,
        };
        std::mem::forget(self);
        Ok(s)
    }
}

impl Drop for SceneBuilder<'_> {
    fn drop(&mut self) {
        unsafe { sys::rtcReleaseScene(self.handle) };
    }
}

/// A committed scene: queries from any thread.
pub struct Scene<'d> {
    device: &'d Device,
    handle: sys::RTCScene,
}

// rtcIntersect1 on a committed scene is thread-safe (Embree's API docs).
unsafe impl Send for Scene<'_> {}
unsafe impl Sync for Scene<'_> {}

impl Drop for Scene<'_> {
    fn drop(&mut self) {
        unsafe { sys::rtcReleaseScene(self.handle) };
    }
}

/// What Embree reports for a hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmbreeHit {
    /// Distance along the (unit) ray direction.
    pub t: f32,
    /// Geometric normal as Embree returns it (not normalised; its sign is Embree's).
    pub ng: Vec3,
    /// Embree's `(u, v)` of the hit (barycentric `(b1, b2)` for triangles).
    pub u: f32,
    /// See `u`.
    pub v: f32,
    /// Primitive index.
    pub prim: u32,
    /// Geometry id.
    pub geom: u32,
}

impl Scene<'_> {
    /// The nearest hit along `origin + t dir`, `t` in `(0, t_far)` (`tnear = 0`), in
    /// single precision: the inputs are rounded to f32 as Embree stores them.
    pub fn intersect(&self, origin: DVec3, dir: DVec3, t_far: f32) -> Option<EmbreeHit> {
        let mut rh = sys::RTCRayHit {
            ray: single_ray(origin, dir, t_far),
            hit: sys::RTCHit {
                Ng_x: 0.0,
                Ng_y: 0.0,
                Ng_z: 0.0,
                u: 0.0,
                v: 0.0,
                primID: sys::RTC_INVALID_GEOMETRY_ID,
                geomID: sys::RTC_INVALID_GEOMETRY_ID,
                instID: [sys::RTC_INVALID_GEOMETRY_ID; 1],
            },
        };
        unsafe { sys::rtcIntersect1(self.handle, &mut rh, null_mut()) };
        (rh.hit.geomID != sys::RTC_INVALID_GEOMETRY_ID).then(|| EmbreeHit {
            t: rh.ray.tfar,
            ng: Vec3::new(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z),
            u: rh.hit.u,
            v: rh.hit.v,
            prim: rh.hit.primID,
            geom: rh.hit.geomID,
        })
    }

    /// Whether anything lies along `origin + t dir` for `t` in `(0, t_far)`
    /// (`rtcOccluded1`, single precision as [`Scene::intersect`]).
    pub fn occluded(&self, origin: DVec3, dir: DVec3, t_far: f32) -> bool {
        let mut ray = single_ray(origin, dir, t_far);
        unsafe { sys::rtcOccluded1(self.handle, &mut ray, null_mut()) };
        // Embree marks an occluded ray by setting its tfar to minus infinity.
        ray.tfar == f32::NEG_INFINITY
    }

    /// The nearest hits of up to eight rays at once (`rtcIntersect8`), each as
    /// [`Scene::intersect`] would report it; `coherent` passes
    /// `RTC_RAY_QUERY_FLAG_COHERENT`, Embree's hint for rays with nearby origins and
    /// directions such as a camera's. Packet queries are for scenes of triangles, or of
    /// at most four spheres: on more spheres (a tree with an inner node), alone or beside
    /// triangles, this Embree build jumps to address -1, coherent or not, as if it lacked
    /// the packet intersector for points (the tests keep to those scenes).
    ///
    /// # Panics
    /// When given more than eight rays.
    pub fn intersect8(
        &self,
        rays: &[(DVec3, DVec3)],
        t_far: f32,
        coherent: bool,
    ) -> [Option<EmbreeHit>; 8] {
        let (ray, valid) = packet8(rays, |_| t_far);
        // SAFETY: RTCHit8 is plain f32 and u32 arrays, for which zero is valid.
        let mut rh = sys::RTCRayHit8 {
            ray,
            hit: unsafe { std::mem::zeroed() },
        };
        for k in 0..rays.len() {
            rh.hit.geomID[k] = sys::RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID[k] = sys::RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][k] = sys::RTC_INVALID_GEOMETRY_ID;
        }
        let mut args = sys::RTCIntersectArguments {
            flags: query_flags(coherent),
            feature_mask: sys::RTCFeatureFlags::RTC_FEATURE_FLAG_ALL,
            context: null_mut(),
            filter: None,
            intersect: None,
        };
        unsafe { sys::rtcIntersect8(valid.0.as_ptr(), self.handle, &mut rh, &mut args) };
        std::array::from_fn(|k| {
            (k < rays.len() && rh.hit.geomID[k] != sys::RTC_INVALID_GEOMETRY_ID).then(|| {
                EmbreeHit {
                    t: rh.ray.tfar[k],
                    ng: Vec3::new(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]),
                    u: rh.hit.u[k],
                    v: rh.hit.v[k],
                    prim: rh.hit.primID[k],
                    geom: rh.hit.geomID[k],
                }
            })
        })
    }

    /// Whether anything blocks each of up to eight rays before `t_far[k]`
    /// (`rtcOccluded8`), each as [`Scene::occluded`] would answer it; `coherent` and the
    /// scenes it suits as for [`Scene::intersect8`].
    ///
    /// # Panics
    /// When given more than eight rays, or a different number of distances.
    pub fn occluded8(&self, rays: &[(DVec3, DVec3)], t_far: &[f32], coherent: bool) -> [bool; 8] {
        assert_eq!(rays.len(), t_far.len(), "a distance for each ray");
        let (mut r, valid) = packet8(rays, |k| t_far[k]);
        let mut args = sys::RTCOccludedArguments {
            flags: query_flags(coherent),
            feature_mask: sys::RTCFeatureFlags::RTC_FEATURE_FLAG_ALL,
            context: null_mut(),
            filter: None,
            occluded: None,
        };
        unsafe { sys::rtcOccluded8(valid.0.as_ptr(), self.handle, &mut r, &mut args) };
        // Embree marks an occluded ray by setting its tfar to minus infinity.
        std::array::from_fn(|k| k < rays.len() && r.tfar[k] == f32::NEG_INFINITY)
    }

    /// Whether the device reported an error since the last check (queries do not
    /// return errors one by one).
    pub fn check(&self) -> Result<(), EmbreeError> {
        self.device.check("a ray query")
    }
}

/// Up to eight rays in Embree's packet layout (`tnear = 0`, rounded to f32, ray `k` up to
/// `t_far(k)`) with the valid mask that marks them.
fn packet8(rays: &[(DVec3, DVec3)], t_far: impl Fn(usize) -> f32) -> (sys::RTCRay8, Valid8) {
    assert!(rays.len() <= 8, "a packet holds eight rays at most");
    // SAFETY: RTCRay8 is plain f32 and u32 arrays, for which zero is valid.
    let mut r: sys::RTCRay8 = unsafe { std::mem::zeroed() };
    let mut valid = Valid8([0; 8]);
    for (k, &(origin, dir)) in rays.iter().enumerate() {
        let (o, d) = (origin.as_vec3(), dir.as_vec3());
        valid.0[k] = -1;
        (r.org_x[k], r.org_y[k], r.org_z[k]) = (o.x, o.y, o.z);
        (r.dir_x[k], r.dir_y[k], r.dir_z[k]) = (d.x, d.y, d.z);
        r.tfar[k] = t_far(k);
        r.mask[k] = u32::MAX;
    }
    (r, valid)
}

/// Embree's hint for a packet: coherent (nearby origins and directions) or not.
fn query_flags(coherent: bool) -> sys::RTCRayQueryFlags {
    if coherent {
        sys::RTCRayQueryFlags::COHERENT
    } else {
        sys::RTCRayQueryFlags::INCOHERENT
    }
}

/// The valid mask of an eight-ray packet (-1 for a ray, 0 for none), 32-byte aligned as
/// Embree requires of packet arguments.
#[repr(C, align(32))]
struct Valid8([i32; 8]);

/// `r` with origin and direction rounded to f32, as both sides then see it.
pub fn f32_exact(r: Ray) -> Ray {
    Ray::new(r.origin.as_vec3().as_dvec3(), r.dir.as_vec3().as_dvec3())
}

/// One ray in Embree's layout, `tnear = 0`, rounded to f32.
pub fn single_ray(origin: DVec3, dir: DVec3, t_far: f32) -> sys::RTCRay {
    let (o, d) = (origin.as_vec3(), dir.as_vec3());
    sys::RTCRay {
        org_x: o.x,
        org_y: o.y,
        org_z: o.z,
        tnear: 0.0,
        dir_x: d.x,
        dir_y: d.y,
        dir_z: d.z,
        time: 0.0,
        tfar: t_far,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}
