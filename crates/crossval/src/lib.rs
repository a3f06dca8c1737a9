//! Cross-validation of texfrac's renders against POV-Ray 3.7 and Mitsuba 3: of the
//! built-in figures, or of any scene file.
//!
//! Each scene is exported from the scene model (nobody writes `.pov` or `.xml` by hand:
//! [`texfrac_export::to_povray`], [`texfrac_export::to_mitsuba`]), rendered by the
//! external renderer and by texfrac, and compared per pixel:
//!
//! - **POV-Ray** renders the same Phong model, so the images are compared directly (linear
//!   8-bit output, `File_Gamma=1.0`): PSNR and the fraction of pixels more than
//!   [`compare::OVER_CODES`] codes apart away from silhouettes (silhouettes counted apart),
//!   and NVIDIA's FLIP.
//! - **Mitsuba** has no Phong model, so it checks geometry and light: its `aov` integrator's
//!   depth, position, shading normal and uv against texfrac's primary hits, and a
//!   diffuse-only render (white Lambertian surfaces, `1 / r^2` lights, Mitsuba's `bumpmap`
//!   for bump functions), one Mitsuba render a light summed, against texfrac's own
//!   intersections, normals, bumps and shadows shaded the same way ([`diffuse_oracle`]).
//!
//! Every limit has its reason ([`Limit`]): a figure's sit beside it in [`THRESHOLDS`], a
//! scene file gets [`SCENE_DEFAULTS`] unless its `[verify]` table sets its own. What an
//! exporter cannot express is reported per object as not compared. A run can be held
//! against a stored [`baseline`], and written as JUnit XML ([`to_junit`]). [`run`] drives
//! it all and returns the [`Report`], which [`report::to_html`] turns into the page with
//! the images side by side. POV-Ray and Mitsuba are found as [`peers`] says.
//!
//! # Example
//!
//! ```no_run
//! use texfrac_crossval::{Options, Subject, run};
//! let mut o = Options::quick();
//! o.subjects = vec![Subject::File("my-scene.toml".into())];
//! let report = run(&o, std::path::Path::new("target/crossval"), &|s| eprintln!("{}", s.what))?;
//! assert!(report.passed());
//! # Ok::<(), texfrac_crossval::Error>(())
//! ```

#![warn(missing_docs)]

pub mod baseline;
pub mod compare;
mod junit;
mod limits;
mod mitsuba;
pub mod peers;
mod povray;
pub mod report;
mod run;

// The integration tests (tests/it) build into this crate's one test binary beside its unit
// tests, and reach the crate by its name, as a user's code does.
#[cfg(test)]
extern crate self as texfrac_crossval;
#[cfg(test)]
#[path = "../tests/it/main.rs"]
mod it;

pub use junit::to_junit;
pub use limits::{
    Check, Limit, LimitSource, PovLimits, SCENE_DEFAULTS, THRESHOLDS, Threshold, figure_limits,
    judge, scene_limits, threshold,
};
pub use mitsuba::{
    BUMP_GRAZING_COS, bump_model_mask, compare_mitsuba, diffuse_oracle, primary_hits,
};
pub use povray::{PixelConvention, compare_povray, povray_command, povray_pixel_centres};
pub use run::{
    CaseReport, Error, MitsubaResult, Options, PeerSource, PovResult, Report, Subject,
    figure_scene, run, scene_files,
};
