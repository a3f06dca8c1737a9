//! Building blocks shared by texfrac's cross-validation reports.
//!
//! `texfrac-report` holds what the image comparison (`texfrac-crossval`) and the
//! intersection comparison (`texfrac-embree`) both put in their reports, so that the two
//! need not depend on each other: [`Percentiles`] of a sample, [`html_escape`] for text
//! placed in HTML (element content and attribute values alike), and the [`html`] page
//! both reports are written into (its head and style, escaped lists, table rows).
//!
//! It must not depend on any other texfrac crate.
//!
//! # Example
//! ```
//! use texfrac_report::{Percentiles, html_escape};
//!
//! let p = Percentiles::of(&mut [3.0, 1.0, 2.0]);
//! assert_eq!((p.p50, p.max, p.n), (2.0, 3.0, 3));
//! assert_eq!(html_escape(r#"<a href="x">&</a>"#), "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;");
//!
//! let mut page = texfrac_report::html::Page::new("a & b", "td{padding:2px}");
//! page.push(&texfrac_report::html::list(Some("bad"), ["x < y"]));
//! assert_eq!(
//!     page.finish(),
//!     "<!doctype html><html lang=en><meta charset=utf-8><title>a &amp; b</title>\
//!      <style>td{padding:2px}</style><ul class=bad><li>x &lt; y</li></ul></html>\n"
//! );
//! ```

#![warn(missing_docs)]

pub mod html;

use serde::Serialize;

/// The median, 99th percentile and largest value of a sample (nearest rank), and its size.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest value.
    pub max: f64,
    /// Sample size.
    pub n: usize,
}

impl Default for Percentiles {
    /// The percentiles of an empty sample: all NaN, `n = 0`.
    fn default() -> Self {
        Self {
            p50: f64::NAN,
            p99: f64::NAN,
            max: f64::NAN,
            n: 0,
        }
    }
}

impl Percentiles {
    /// Of `v` (sorted in place); all NaN for an empty sample.
    pub fn of(v: &mut [f64]) -> Self {
        if v.is_empty() {
            return Self::default();
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Self {
            p50: at(0.5),
            p99: at(0.99),
            max: v[v.len() - 1],
            n: v.len(),
        }
    }
}

/// `text` with `&`, `<`, `>`, `"` and `'` replaced by character references, safe inside
/// HTML elements and quoted attribute values.
pub fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}
