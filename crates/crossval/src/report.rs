//! The HTML report: per scene, the images side by side, the checks with their reasons,
//! what was not compared and the baseline's verdict; first a table of every scene.

use std::fmt::Write as _;

use crate::{CaseReport, Check, PeerSource, Report};
use texfrac_report::Percentiles;

use texfrac_report::html::{self, Page};
use texfrac_report::html_escape as esc;

fn db(v: Option<f64>) -> String {
    v.map_or("infinite (identical pixels)".into(), |v| {
        format!("{v:.1} dB")
    })
}

fn pct(p: &Percentiles, scale: f64, unit: &str) -> String {
    if p.n == 0 {
        return "-".into();
    }
    format!(
        "{:.2e} / {:.2e} / {:.2e}{unit}",
        p.p50 * scale,
        p.p99 * scale,
        p.max * scale
    )
}

/// A measured value or limit, readable at any magnitude.
fn num(v: f64) -> String {
    if v.is_infinite() {
        "identical".into()
    } else if v == 0.0 {
        "0".into()
    } else if (0.01..10_000.0).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.2e}")
    }
}

fn check_row(c: &Check) -> String {
    let from = match &c.source {
        crate::LimitSource::Figure => "figure".to_owned(),
        crate::LimitSource::Default => "default".to_owned(),
        crate::LimitSource::Scene(at) => format!("[verify] at {at}"),
    };
    format!(
        "<tr class={}><td>{}<br><small>{}</small></td><td>{}</td><td>{} {}</td><td>{}</td><td class=why>{} <small>({})</small></td></tr>",
        if c.passed { "ok" } else { "bad" },
        esc(c.name),
        esc(&c.what),
        num(c.value),
        if c.at_least { "&ge;" } else { "&le;" },
        num(c.limit),
        if c.passed { "pass" } else { "FAIL" },
        esc(&c.reason),
        esc(&from)
    )
}

fn source_note(s: Option<PeerSource>) -> &'static str {
    match s {
        Some(PeerSource::Baseline) => " (stored render from the baseline)",
        _ => "",
    }
}

/// One of case `f`'s images, shown 256 pixels wide with the image's own aspect ratio
/// (its size in the attributes, so the page keeps its layout while it loads).
fn img(f: &CaseReport, file: &str, caption: &str) -> String {
    format!(
        "<figure><img src=\"{}/{file}\" width=\"{}\" height=\"{}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>",
        esc(&f.name),
        f.width,
        f.height
    )
}

fn figure(f: &CaseReport) -> String {
    let mut s = format!(
        "<section id=\"{}\"><h2>{} <small>({} renderer, {}&times;{})</small></h2><p class=cap>{}</p>",
        esc(&f.name),
        esc(&f.name),
        esc(&f.renderer),
        f.width,
        f.height,
        esc(&f.caption)
    );
    if !f.not_compared.is_empty() {
        s.push_str(&html::list(Some("bad"), &f.not_compared));
    }
    let _ = write!(
        s,
        "<div class=row>{}{}{}</div>",
        img(f, "texfrac.png", "texfrac"),
        if f.povray.is_some() {
            img(f, "povray.png", "POV-Ray 3.7")
        } else {
            String::new()
        },
        if f.mitsuba.is_some() {
            img(f, "mitsuba-diffuse.png", "Mitsuba 3 (diffuse only)")
        } else {
            String::new()
        }
    );
    if let Some(p) = &f.povray {
        let st = &p.stats;
        let _ = write!(
            s,
            "<h3>against POV-Ray{}</h3><div class=row>{}{}</div>\
             <p>PSNR {} away from silhouettes ({} pixels; {} overall), {:.3}% of pixels over 8 \
             codes (largest {}), FLIP mean {:.4}; {} silhouette pixels apart ({:.1}% of them over \
             8 codes). POV-Ray took {:.1} s.</p>",
            source_note(f.povray_source),
            img(f, "povray-diff.png", "|difference| &times; 8"),
            img(f, "povray-flip.png", "FLIP error"),
            db(st.psnr_db),
            st.pixels,
            db(st.psnr_all_db),
            100.0 * st.over_fraction,
            st.max_codes,
            st.flip_mean,
            st.silhouette_pixels,
            100.0 * st.silhouette_over_fraction,
            p.seconds,
        );
    }
    if let Some(m) = &f.mitsuba {
        let _ = write!(
            s,
            "<h3>against Mitsuba 3{}</h3><div class=row>{}{}{}</div>\
             <table><tr><th>AOV (median / p99 / max)</th><th></th></tr>\
             <tr><td>depth, relative</td><td>{}</td></tr>\
             <tr><td>position, relative to depth</td><td>{}</td></tr>\
             <tr><td>shading normal (unbumped), degrees</td><td>{}</td></tr>\
             <tr><td>geometric normal, degrees (facets on tessellations)</td><td>{}</td></tr>\
             <tr><td>uv (our units)</td><td>{}</td></tr>\
             <tr><td>diffuse render, |difference| / peak</td><td>{} (PSNR {}, {:.3}% over 3%)</td></tr></table>\
             <p>Mitsuba took {:.1} s for its renders (the AOVs, and the diffuse render one light at a time, summed).</p>",
            source_note(f.mitsuba_source),
            img(f, "texfrac-diffuse.png", "texfrac, diffuse 1/r&sup2;"),
            img(f, "mitsuba-diffuse.png", "Mitsuba 3, diffuse"),
            img(f, "mitsuba-diffuse-diff.png", "|difference| &times; 8"),
            pct(&m.depth_rel, 1.0, ""),
            pct(&m.position_rel, 1.0, ""),
            pct(&m.normal_deg, 1.0, ""),
            pct(&m.geo_normal_deg, 1.0, ""),
            pct(&m.uv, 1.0, ""),
            pct(&m.diffuse.error, 1.0, ""),
            db(m.diffuse.psnr_db),
            100.0 * m.diffuse.over_fraction,
            m.seconds,
        );
    }
    s.push_str(
        "<table class=checks><tr><th>check</th><th>measured</th><th>limit</th><th></th><th>why this limit</th></tr>",
    );
    for c in &f.checks {
        s.push_str(&check_row(c));
    }
    s.push_str("</table>");
    if let Some(b) = &f.baseline {
        let _ = write!(
            s,
            "<p>Against the baseline: {} regression(s); texfrac's render differs from the stored one in {} pixels.</p>",
            b.regressions.len(),
            b.texfrac_changed_pixels
                .map_or("(no stored render)".into(), |n| n.to_string())
        );
        if !b.regressions.is_empty() {
            s.push_str(&html::list(Some("bad"), &b.regressions));
        }
    }
    s.push_str("</section>");
    s
}

/// The report as a self-contained HTML page (images by relative path).
pub fn to_html(r: &Report) -> String {
    let mut page = Page::new("texfrac cross-validation", CSS);
    page.push("<h1>texfrac against POV-Ray and Mitsuba</h1>");
    page.push(&summary(r));
    page.push(
        "<table><tr><th>scene</th><th>POV-Ray PSNR</th><th>over 8 codes</th><th>FLIP</th>\
         <th>Mitsuba depth p99</th><th>normal p99 (&deg;)</th><th>diffuse over 3%</th><th>checks</th></tr>",
    );
    for f in &r.cases {
        page.push(&summary_row(f));
    }
    page.push("</table>");
    for f in &r.cases {
        page.push(&figure(f));
    }
    page.finish()
}

/// The report page's style sheet.
const CSS: &str = "body{font:14px/1.45 system-ui,sans-serif;margin:2em;max-width:1100px;color:#222}\
         .row{display:flex;gap:10px;flex-wrap:wrap}figure{margin:0}\
         img{width:256px;height:auto;image-rendering:pixelated;background:#000}\
         figcaption{text-align:center;font-size:12px;color:#555}\
         table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}\
         tr.ok td:last-child{color:#070}tr.bad td{background:#fdd}tr.bad td:last-child{color:#a00;font-weight:bold}\
         .why{color:#555;font-size:13px}.cap{color:#444}h2{margin-top:1.6em;border-top:1px solid #ddd;padding-top:.8em}\
         .summary{font-size:16px}ul.bad{color:#a00}";

/// The run's summary: scenes, checks, peers and failures.
fn summary(r: &Report) -> String {
    let mut s = String::new();
    let checks: usize = r.cases.iter().map(|f| f.checks.len()).sum();
    let passed: usize = r
        .cases
        .iter()
        .map(|f| f.checks.iter().filter(|c| c.passed).count())
        .sum();
    let not_compared: usize = r.cases.iter().map(|f| f.not_compared.len()).sum();
    let _ = write!(
        s,
        "<p class=summary>{} scenes{}; {} of {} checks passed; {} things not compared{}.</p><p>{}; {}. \
         Images are shown sRGB-encoded; all comparisons are of the linear renders. Silhouette \
         pixels (an object change in the 3&times;3 neighbourhood) are counted apart.</p>",
        r.cases.len(),
        r.size.map_or(String::new(), |n| format!(
            " at {n} pixels on the longer side"
        )),
        passed,
        checks,
        not_compared,
        if r.passed() {
            ""
        } else {
            " &mdash; <b>FAILED</b>"
        },
        esc(r.povray_version.as_deref().unwrap_or("POV-Ray not run")),
        esc(r.mitsuba_version.as_deref().unwrap_or("Mitsuba not run"))
    );
    if let Some(c) = &r.povray_pixels {
        let _ = write!(
            s,
            "<p>POV-Ray's pixel convention, from a sphere on the view axis at 64&times;64: \
             {} ({} pixels differ from the left-right mirror image, {} from the top-bottom \
             one, {} by more than one code from texfrac's render).</p>",
            if c.centres {
                "rays through pixel centres, as texfrac's"
            } else {
                "<b>not</b> pixel centres"
            },
            c.asymmetric_x,
            c.asymmetric_y,
            c.differ_from_texfrac
        );
    }
    if !r.failures.is_empty() {
        s.push_str(&html::list(None, &r.failures));
    }
    s
}

/// A scene's row of the summary table, linked to its section.
fn summary_row(f: &CaseReport) -> String {
    let passed = f.checks.iter().filter(|c| c.passed).count();
    html::row(
        Some(if f.passed() { "ok" } else { "bad" }),
        [
            format!("<a href=\"#{}\">{}</a>", esc(&f.name), esc(&f.name)),
            f.povray
                .as_ref()
                .map_or("-".into(), |p| db(p.stats.psnr_db)),
            f.povray.as_ref().map_or("-".into(), |p| {
                format!("{:.3}%", 100.0 * p.stats.over_fraction)
            }),
            f.povray
                .as_ref()
                .map_or("-".into(), |p| format!("{:.4}", p.stats.flip_mean)),
            f.mitsuba
                .as_ref()
                .map_or("-".into(), |m| format!("{:.1e}", m.depth_rel.p99)),
            f.mitsuba
                .as_ref()
                .map_or("-".into(), |m| format!("{:.3}", m.normal_deg.p99)),
            f.mitsuba.as_ref().map_or("-".into(), |m| {
                format!("{:.2}%", 100.0 * m.diffuse.over_fraction)
            }),
            format!("{passed} / {}", f.checks.len()),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wide image is shown with its own aspect ratio: each `<img>` carries its size and
    /// the style fixes only the width.
    #[test]
    fn images_keep_their_aspect_ratio() {
        let case = CaseReport {
            name: "wide".into(),
            source: None,
            caption: "a wide scene".into(),
            renderer: "raytrace".into(),
            width: 480,
            height: 320,
            povray: None,
            povray_source: None,
            mitsuba: None,
            mitsuba_source: None,
            checks: Vec::new(),
            not_compared: Vec::new(),
            baseline: None,
            inputs: Vec::new(),
        };
        let report = Report {
            size: None,
            povray_version: None,
            mitsuba_version: None,
            povray_pixels: None,
            cases: vec![case],
            failures: Vec::new(),
        };
        let html = to_html(&report);
        let imgs: Vec<&str> = html.split("<img ").skip(1).collect();
        assert!(!imgs.is_empty(), "{html}");
        for img in imgs {
            assert!(img.contains("width=\"480\" height=\"320\""), "{img}");
        }
        let style = &html[html.find("img{").unwrap()..];
        let rule = &style[..style.find('}').unwrap()];
        assert!(rule.contains("height:auto"), "{rule}");
    }
}
