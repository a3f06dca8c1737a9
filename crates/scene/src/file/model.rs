//! The file model: what serde reads from a scene file before validation. Unknown keys
//! are errors, and every fixed-size array must have exactly its size (serde's own arrays
//! would drop extra elements silently).

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::{Deserializer, Error as _};

/// An array of exactly `N` elements.
struct Exactly<T, const N: usize>([T; N]);

struct Size(usize);

impl serde::de::Expected for Size {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of exactly {} elements", self.0)
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exactly<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<T>::deserialize(d)?;
        let len = v.len();
        v.try_into()
            .map(Exactly)
            .map_err(|_| D::Error::invalid_length(len, &Size(N)))
    }
}

fn exact<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    Exactly::<f64, N>::deserialize(d).map(|e| e.0)
}

fn opt_exact<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    exact(d).map(Some)
}

fn opt_colors<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[[f64; 3]; 2]>, D::Error> {
    let pair = Exactly::<Exactly<f64, 3>, 2>::deserialize(d)?;
    Ok(Some(pair.0.map(|c| c.0)))
}

fn opt_matrix<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[[f64; 4]; 4]>, D::Error> {
    let rows = Exactly::<Exactly<f64, 4>, 4>::deserialize(d)?;
    Ok(Some(rows.0.map(|r| r.0)))
}

fn opt_list<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<Vec<[f64; N]>>, D::Error> {
    let list = Vec::<Exactly<f64, N>>::deserialize(d)?;
    Ok(Some(list.into_iter().map(|e| e.0).collect()))
}

/// Bezier patches as the file gives them: each a list of control points.
type Patches = Vec<Vec<[f64; 3]>>;

fn opt_patches<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Patches>, D::Error> {
    let list = Vec::<Vec<Exactly<f64, 3>>>::deserialize(d)?;
    Ok(Some(
        list.into_iter()
            .map(|p| p.into_iter().map(|e| e.0).collect())
            .collect(),
    ))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileScene {
    pub camera: FileCamera,
    #[serde(default)]
    pub render: FileRender,
    #[serde(default)]
    pub light: Vec<FileLight>,
    #[serde(default)]
    pub material: BTreeMap<String, FileMaterial>,
    #[serde(default)]
    /// Each with where its table starts (its origin), since the span tree is not kept.
    pub object: Vec<toml::Spanned<FileObject>>,
    #[serde(default)]
    pub instance: Vec<toml::Spanned<FileInstance>>,
    #[serde(default)]
    pub verify: FileVerify,
}

/// The `[verify]` table: one optional limit a name of `VERIFY_LIMITS`.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct FileVerify {
    pub povray_psnr_db: Option<FileLimit>,
    pub povray_over: Option<FileLimit>,
    pub povray_flip: Option<FileLimit>,
    pub mitsuba_depth_p99: Option<FileLimit>,
    pub mitsuba_normal_p99_deg: Option<FileLimit>,
    pub mitsuba_diffuse_over: Option<FileLimit>,
}

impl FileVerify {
    /// The limits given, by name, in `VERIFY_LIMITS` order.
    pub fn given(&self) -> [(&'static str, Option<&FileLimit>); 6] {
        [
            ("povray_psnr_db", self.povray_psnr_db.as_ref()),
            ("povray_over", self.povray_over.as_ref()),
            ("povray_flip", self.povray_flip.as_ref()),
            ("mitsuba_depth_p99", self.mitsuba_depth_p99.as_ref()),
            (
                "mitsuba_normal_p99_deg",
                self.mitsuba_normal_p99_deg.as_ref(),
            ),
            ("mitsuba_diffuse_over", self.mitsuba_diffuse_over.as_ref()),
        ]
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileLimit {
    pub limit: f64,
    pub reason: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileCamera {
    #[serde(deserialize_with = "exact")]
    pub eye: [f64; 3],
    #[serde(deserialize_with = "exact")]
    pub look_at: [f64; 3],
    #[serde(default, deserialize_with = "opt_exact")]
    pub up: Option<[f64; 3]>,
    pub fov_deg: f64,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct FileRender {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    pub seed: Option<u64>,
    pub shadows: Option<bool>,
    pub renderer: Option<String>,
    pub bump_shading: Option<String>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub background: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub ambient: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileLight {
    #[serde(rename = "type")]
    pub kind: String,
    #[serde(default, deserialize_with = "opt_exact")]
    pub position: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub direction: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub color: Option<[f64; 3]>,
    pub intensity: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileMaterial {
    #[serde(default, deserialize_with = "opt_exact")]
    pub color: Option<[f64; 3]>,
    pub ka: Option<f64>,
    pub kd: Option<f64>,
    pub ks: Option<f64>,
    pub shininess: Option<f64>,
    pub reflect: Option<f64>,
    pub transmit: Option<f64>,
    pub ior: Option<f64>,
    pub texture: Option<FileTexture>,
    pub bump: Option<FileBump>,
    pub mapping: Option<FileMapping>,
    #[serde(default, deserialize_with = "opt_list")]
    pub ramp: Option<Vec<[f64; 4]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileTexture {
    #[serde(rename = "type")]
    pub kind: String,
    pub weight: Option<f64>,
    pub wrap: Option<String>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub cells: Option<[f64; 2]>,
    pub line_width: Option<f64>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub line_color: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub fill_color: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_colors")]
    pub colors: Option<[[f64; 3]; 2]>,
    pub path: Option<String>,
    pub filter: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileBump {
    #[serde(rename = "type")]
    pub kind: String,
    pub k1: Option<f64>,
    pub k2: Option<f64>,
    pub amplitude: Option<f64>,
    pub path: Option<String>,
    pub wrap: Option<String>,
    pub seed: Option<u64>,
    pub h: Option<f64>,
    pub levels: Option<u32>,
    pub filter: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileMapping {
    #[serde(default, deserialize_with = "opt_exact")]
    pub theta_deg: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub phi_deg: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub h: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub u: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub v: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileTransform {
    #[serde(default, deserialize_with = "opt_exact")]
    pub translate: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub rotate_deg: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub scale: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_matrix")]
    pub matrix: Option<[[f64; 4]; 4]>,
}

/// An `[[instance]]` table: a named object placed once more.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileInstance {
    pub object: String,
    pub name: Option<String>,
    pub transform: Option<FileTransform>,
}

/// Every object key of every shape; which belong to which shape is the schema's
/// business (`schema.rs`), checked before this model is read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileObject {
    pub shape: String,
    pub name: Option<String>,
    pub template: Option<bool>,
    pub material: Option<String>,
    pub transform: Option<FileTransform>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub center: Option<[f64; 3]>,
    pub radius: Option<f64>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub theta_deg: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub base: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub axis: Option<[f64; 3]>,
    pub caps: Option<String>,
    pub radius_base: Option<f64>,
    pub radius_top: Option<f64>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub point: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub normal: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "opt_exact")]
    pub size: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "opt_patches")]
    pub patches: Option<Patches>,
    pub path: Option<String>,
    pub h: Option<f64>,
    pub levels: Option<u32>,
    pub seed: Option<u64>,
    pub sigma: Option<f64>,
    pub schedule: Option<String>,
    pub sea_level: Option<f64>,
    pub tiles: Option<String>,
    pub level: Option<u32>,
}
