//! The `[camera]`, `[render]` and `[[light]]` tables.

use texfrac_shading::{BumpShading, Light};

use super::locate::{Ctx, FieldPath};
use super::model::{FileCamera, FileLight, FileRender, FileVerify};
use crate::scene::{CameraSpec, RenderSettings, Renderer, VerifyLimit};
use crate::{SceneError, limits};
use glam::DVec3;

pub(super) fn camera(
    ctx: &Ctx<'_>,
    cp: &FieldPath,
    c: &FileCamera,
) -> Result<CameraSpec, SceneError> {
    let camera = CameraSpec {
        eye: ctx.finite3(&cp.key("eye"), c.eye)?,
        look_at: ctx.finite3(&cp.key("look_at"), c.look_at)?,
        up: ctx.nonzero3(&cp.key("up"), c.up.unwrap_or([0.0, 1.0, 0.0]))?,
        fov_deg: c.fov_deg,
    };
    let fov = camera.fov_deg;
    if !(fov > 0.0 && fov < 180.0) {
        return Err(ctx.err(
            &cp.key("fov_deg"),
            format!(
                "vertical field of view must lie strictly between 0 and 180 degrees, got {fov}"
            ),
        ));
    }
    let view = camera.look_at - camera.eye;
    if view.length_squared() == 0.0 {
        return Err(ctx.err(&cp.key("look_at"), "must differ from `eye`"));
    }
    if view.normalize().cross(camera.up.normalize()).length() < 1e-9 {
        return Err(ctx.err(&cp.key("up"), "must not be parallel to the view direction"));
    }
    Ok(camera)
}

pub(super) fn render_settings(
    ctx: &Ctx<'_>,
    rp: &FieldPath,
    r: &FileRender,
) -> Result<RenderSettings, SceneError> {
    let d = RenderSettings::default();
    let options = [
        ("raytrace", Renderer::Raytrace),
        ("priority", Renderer::Priority),
    ];
    let given = r.renderer.as_deref();
    let renderer = ctx.choice(&rp.key("renderer"), "renderer", given, &options, d.renderer)?;
    let shading = [
        ("blinn", BumpShading::Blinn),
        ("shadowed", BumpShading::Shadowed),
    ];
    let bump_shading = ctx.choice(
        &rp.key("bump_shading"),
        "bump_shading",
        r.bump_shading.as_deref(),
        &shading,
        d.bump_shading,
    )?;
    let settings = RenderSettings {
        width: r.width.unwrap_or(d.width),
        height: r.height.unwrap_or(d.height),
        spp: r.spp.unwrap_or(d.spp),
        max_depth: r.max_depth.unwrap_or(d.max_depth),
        seed: r.seed.unwrap_or(d.seed),
        shadows: r.shadows.unwrap_or(d.shadows),
        renderer,
        bump_shading,
    };
    settings
        .check()
        .map_err(|e| ctx.err(&rp.key(e.field), e.reason))?;
    Ok(settings)
}

/// The background colour and the ambient light, from `[render]`.
pub(super) fn environment(
    ctx: &Ctx<'_>,
    rp: &FieldPath,
    r: &FileRender,
) -> Result<(DVec3, DVec3), SceneError> {
    let background = ctx.color(&rp.key("background"), r.background.unwrap_or([0.0; 3]))?;
    let ambient = ctx.color(&rp.key("ambient"), r.ambient.unwrap_or([1.0; 3]))?;
    Ok((background, ambient))
}

pub(super) fn lights(
    ctx: &Ctx<'_>,
    lp: &FieldPath,
    list: &[FileLight],
) -> Result<Vec<Light>, SceneError> {
    ctx.at_most(
        lp,
        "lights",
        (list.len(), limits::MAX_LIGHTS),
        "use fewer lights",
    )?;
    list.iter()
        .enumerate()
        .map(|(i, l)| light(ctx, &lp.index(i), l))
        .collect()
}

/// One light; keys of the other kind were refused by the schema check.
fn light(ctx: &Ctx<'_>, lp: &FieldPath, l: &FileLight) -> Result<Light, SceneError> {
    let color = ctx.color(&lp.key("color"), l.color.unwrap_or([1.0; 3]))?;
    let intensity = ctx.non_negative(&lp.key("intensity"), l.intensity.unwrap_or(1.0))?;
    Ok(match l.kind.as_str() {
        "point" => {
            let pos = ctx.required(lp, l.position, "position")?;
            Light::Point {
                position: ctx.finite3(&lp.key("position"), pos)?,
                intensity: color * intensity,
            }
        }
        "directional" => {
            let dir = ctx.required(lp, l.direction, "direction")?;
            Light::Directional {
                direction: ctx.nonzero3(&lp.key("direction"), dir)?,
                intensity: color * intensity,
            }
        }
        other => {
            return Err(ctx.err(
                &lp.key("type"),
                format!("unknown light type `{other}`, expected `point` or `directional`"),
            ));
        }
    })
}

/// The `[verify]` table's limits: finite, not negative, each with a reason.
pub(super) fn verify(
    ctx: &Ctx<'_>,
    vp: &FieldPath,
    v: &FileVerify,
) -> Result<Vec<VerifyLimit>, SceneError> {
    let mut limits = Vec::new();
    for (name, given) in v.given() {
        let Some(l) = given else { continue };
        let path = vp.key(name);
        if !(l.limit.is_finite() && l.limit >= 0.0) {
            return Err(ctx.err(
                &path.key("limit"),
                format!("must be finite and >= 0, got {}", l.limit),
            ));
        }
        if l.reason.trim().is_empty() {
            return Err(ctx.err(
                &path.key("reason"),
                "must say why this scene needs its own limit",
            ));
        }
        limits.push(VerifyLimit {
            name,
            limit: l.limit,
            reason: l.reason.trim().to_owned(),
            origin: ctx.origin(&path),
        });
    }
    Ok(limits)
}
