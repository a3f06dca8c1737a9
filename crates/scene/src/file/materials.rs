//! `[material.NAME]` tables: Phong coefficients, textures, bumps, mappings and ramps.

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::DVec2;
use texfrac_shading::Material;
use texfrac_texture::{
    Bump, ColorRamp, Filter, HeightTable, ImageTexture, PatternFilter, SineFilter, TableFilter,
    Texture, TextureError, TextureLayer, Wrap,
};

use super::locate::{Ctx, FieldPath, image_bytes};
use super::model::{FileBump, FileMapping, FileMaterial, FileTexture};
use crate::SceneError;
use crate::scene::{MappingSpec, SceneMaterial};

/// Every named material, in name order.
pub(super) fn materials(
    ctx: &Ctx<'_>,
    mp: &FieldPath,
    table: &BTreeMap<String, FileMaterial>,
) -> Result<Vec<SceneMaterial>, SceneError> {
    table
        .iter()
        .map(|(name, m)| material(ctx, &mp.key(name), name, m))
        .collect()
}

fn material(
    ctx: &Ctx<'_>,
    mp: &FieldPath,
    name: &str,
    m: &FileMaterial,
) -> Result<SceneMaterial, SceneError> {
    let def = Material::default();
    let phong = Material {
        color: ctx.color(&mp.key("color"), m.color.unwrap_or(def.color.to_array()))?,
        ka: m.ka.unwrap_or(def.ka),
        kd: m.kd.unwrap_or(def.kd),
        ks: m.ks.unwrap_or(def.ks),
        shininess: m.shininess.unwrap_or(def.shininess),
        reflect: m.reflect.unwrap_or(def.reflect),
        transmit: m.transmit.unwrap_or(def.transmit),
        ior: m.ior.unwrap_or(def.ior),
    };
    phong
        .validate()
        .map_err(|e| ctx.err(&mp.key(e.field), format!("{}, got {}", e.reason, e.value)))?;
    let texture = match &m.texture {
        Some(t) => Some(texture_layer(ctx, &mp.key("texture"), t)?),
        None => None,
    };
    let bump = match &m.bump {
        Some(b) => Some(bump_fn(ctx, &mp.key("bump"), b)?),
        None => None,
    };
    let mapping = match &m.mapping {
        Some(mm) => mapping_spec(ctx, &mp.key("mapping"), mm)?,
        None => MappingSpec::default(),
    };
    let ramp = match &m.ramp {
        Some(_) if m.texture.is_some() => {
            return Err(ctx.err(
                &mp.key("ramp"),
                "a material takes a texture or a ramp, not both",
            ));
        }
        Some(stops) => Some(ramp(ctx, &mp.key("ramp"), stops)?),
        None => None,
    };
    Ok(SceneMaterial {
        name: name.to_owned(),
        phong,
        texture,
        bump,
        mapping,
        ramp,
    })
}

fn ramp(ctx: &Ctx<'_>, rp: &FieldPath, stops: &[[f64; 4]]) -> Result<ColorRamp, SceneError> {
    let mut v = Vec::with_capacity(stops.len());
    for (k, st) in stops.iter().enumerate() {
        let sp = rp.index(k);
        if !st[0].is_finite() {
            return Err(ctx.err(&sp, format!("height must be finite, got {}", st[0])));
        }
        if k > 0 && st[0] <= stops[k - 1][0] {
            return Err(ctx.err(
                &sp,
                format!(
                    "heights must increase: {} follows {}",
                    st[0],
                    stops[k - 1][0]
                ),
            ));
        }
        v.push((st[0], ctx.color(&sp, [st[1], st[2], st[3]])?));
    }
    ColorRamp::new(v).map_err(|e| ctx.err(rp, e.to_string()))
}

fn list_or_none(names: &[&str]) -> String {
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

/// Why `wanted` names none of `materials`, with the names they have.
pub(crate) fn unknown_material(wanted: &str, materials: &[SceneMaterial]) -> String {
    let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    format!(
        "no material named `{wanted}` (defined: {})",
        list_or_none(&known)
    )
}

fn wrap_mode(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    w: &Option<String>,
    default: Wrap,
) -> Result<Wrap, SceneError> {
    let options = [
        ("repeat", Wrap::Repeat),
        ("clamp", Wrap::Clamp),
        ("mirror", Wrap::Mirror),
    ];
    ctx.choice(path, "wrap", w.as_deref(), &options, default)
}

/// The `filter` key of the texture or bump at `parent`: one of `options`, `default` when
/// it is absent.
fn filter_key<T: Copy>(
    ctx: &Ctx<'_>,
    parent: &FieldPath,
    given: &Option<String>,
    options: &[(&str, T)],
    default: T,
) -> Result<T, SceneError> {
    ctx.choice(
        &parent.key("filter"),
        "filter",
        given.as_deref(),
        options,
        default,
    )
}

fn texture_layer(
    ctx: &Ctx<'_>,
    tp: &FieldPath,
    t: &FileTexture,
) -> Result<TextureLayer, SceneError> {
    let weight = t.weight.unwrap_or(1.0);
    if !(0.0..=1.0).contains(&weight) {
        return Err(ctx.err(
            &tp.key("weight"),
            format!("must lie in [0, 1], got {weight}"),
        ));
    }
    let wrap = wrap_mode(ctx, &tp.key("wrap"), &t.wrap, Wrap::Repeat)?;
    let cells = |default: [f64; 2]| -> Result<DVec2, SceneError> {
        let c = t.cells.unwrap_or(default);
        if c.iter().all(|v| v.is_finite() && *v > 0.0) {
            Ok(DVec2::from_array(c))
        } else {
            Err(ctx.err(
                &tp.key("cells"),
                format!("must be two positive numbers, got {c:?}"),
            ))
        }
    };
    let bad = |key: &str, e: TextureError| ctx.err(&tp.key(key), e.to_string());
    let pattern_filter = || {
        let options = [("box", PatternFilter::Box), ("none", PatternFilter::None)];
        filter_key(ctx, tp, &t.filter, &options, PatternFilter::Box)
    };
    let texture = match t.kind.as_str() {
        "grid" => {
            let line = ctx.color(
                &tp.key("line_color"),
                t.line_color.unwrap_or([0.8, 0.05, 0.05]),
            )?;
            let fill = ctx.color(&tp.key("fill_color"), t.fill_color.unwrap_or([1.0; 3]))?;
            let grid = Texture::grid(cells([8.0, 8.0])?, t.line_width.unwrap_or(0.1), line, fill)
                .map_err(|e| bad("line_width", e))?;
            with_pattern_filter(grid, pattern_filter()?)
        }
        "checker" => {
            let [a, b] = t.colors.unwrap_or([[0.9; 3], [0.1; 3]]);
            let a = ctx.color(&tp.key("colors"), a)?;
            let b = ctx.color(&tp.key("colors"), b)?;
            let checker =
                Texture::checker(cells([8.0, 8.0])?, a, b).map_err(|e| bad("cells", e))?;
            with_pattern_filter(checker, pattern_filter()?)
        }
        "image" => {
            let pp = tp.key("path");
            let name = ctx.required(&tp.clone(), t.path.as_deref(), "path")?;
            let (bytes, full) = image_bytes(ctx, &pp, name)?;
            let image =
                ImageTexture::decode(&bytes, &full).map_err(|e| ctx.err(&pp, e.to_string()))?;
            let options = [
                ("box", Filter::Box),
                ("ewa", Filter::Ewa),
                ("trilinear", Filter::Trilinear),
                ("bilinear", Filter::Bilinear),
                ("nearest", Filter::Nearest),
            ];
            let filter = filter_key(ctx, tp, &t.filter, &options, Filter::Box)?;
            Texture::Image {
                image: Arc::new(image),
                filter,
            }
        }
        other => {
            return Err(ctx.err(
                &tp.key("type"),
                format!("unknown texture type `{other}`, expected `grid`, `checker` or `image`"),
            ));
        }
    };
    Ok(TextureLayer {
        texture,
        weight,
        wrap,
    })
}

/// `texture` (a grid or a checker) read through `filter`.
fn with_pattern_filter(mut texture: Texture, chosen: PatternFilter) -> Texture {
    if let Texture::Grid { filter, .. } | Texture::Checker { filter, .. } = &mut texture {
        *filter = chosen;
    }
    texture
}

fn bump_fn(ctx: &Ctx<'_>, bp: &FieldPath, b: &FileBump) -> Result<Bump, SceneError> {
    let finite = |key: &str, v: f64| -> Result<f64, SceneError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ctx.err(&bp.key(key), format!("must be finite, got {v}")))
        }
    };
    match b.kind.as_str() {
        "sine" => {
            let k1 = finite("k1", ctx.required(bp, b.k1, "k1")?)?;
            let k2 = finite("k2", ctx.required(bp, b.k2, "k2")?)?;
            let options = [("fade", SineFilter::Fade), ("none", SineFilter::None)];
            let filter = filter_key(ctx, bp, &b.filter, &options, SineFilter::Fade)?;
            Ok(Bump::Sine { k1, k2, filter })
        }
        "image" | "fbm" => {
            let amplitude = finite("amplitude", ctx.required(bp, b.amplitude, "amplitude")?)?;
            let wrap = wrap_mode(ctx, &bp.key("wrap"), &b.wrap, Wrap::Repeat)?;
            let options = [
                ("box", TableFilter::Box),
                ("trilinear", TableFilter::Trilinear),
                ("bilinear", TableFilter::Bilinear),
            ];
            let filter = filter_key(ctx, bp, &b.filter, &options, TableFilter::Box)?;
            let table = if b.kind == "image" {
                let pp = bp.key("path");
                let name = ctx.required(bp, b.path.as_deref(), "path")?;
                let (bytes, full) = image_bytes(ctx, &pp, name)?;
                HeightTable::decode(&bytes, &full).map_err(|e| ctx.err(&pp, e.to_string()))?
            } else {
                let levels = b.levels.unwrap_or(8);
                let h = b.h.unwrap_or(0.7);
                let z = texfrac_fractal::periodic_midpoint_2d(levels, h, b.seed.unwrap_or(0))
                    .map_err(|e| ctx.err(&bp.key(e.field()), e.to_string()))?;
                let n = 1usize << levels;
                HeightTable::new(n, n, z).map_err(|e| ctx.err(bp, e.to_string()))?
            };
            Ok(Bump::Table {
                table: Arc::new(table),
                amplitude,
                wrap,
                filter,
            })
        }
        other => Err(ctx.err(
            &bp.key("type"),
            format!("unknown bump type `{other}`, expected `sine`, `image` or `fbm`"),
        )),
    }
}

fn mapping_spec(ctx: &Ctx<'_>, mp: &FieldPath, m: &FileMapping) -> Result<MappingSpec, SceneError> {
    let pair =
        |key: &str, v: Option<[f64; 2]>, degrees: bool| -> Result<Option<[f64; 2]>, SceneError> {
            match v {
                None => Ok(None),
                Some([a, b]) if a.is_finite() && b.is_finite() && a != b => Ok(Some(if degrees {
                    [a.to_radians(), b.to_radians()]
                } else {
                    [a, b]
                })),
                Some(p) => Err(ctx.err(
                    &mp.key(key),
                    format!("must be two different finite numbers, got {p:?}"),
                )),
            }
        };
    Ok(MappingSpec {
        theta: pair("theta_deg", m.theta_deg, true)?,
        phi: pair("phi_deg", m.phi_deg, true)?,
        h: pair("h", m.h, false)?,
        u: pair("u", m.u, false)?,
        v: pair("v", m.v, false)?,
    })
}
