//! Cross-validation of texfrac's figures against POV-Ray 3.7 and Mitsuba 3.
//!
//! Each built-in figure is exported from the scene model (nobody writes `.pov` or `.xml`
//! by hand: [`texfrac_export::to_povray`], [`texfrac_export::to_mitsuba`]), rendered by the
//! external renderer and by texfrac, and compared per pixel:
//!
//! - **POV-Ray** renders the same Phong model, so the images are compared directly (linear
//!   8-bit output, `File_Gamma=1.0`): PSNR and the fraction of pixels more than
//!   [`compare::OVER_CODES`] codes apart away from silhouettes (silhouettes counted apart),
//!   and NVIDIA's FLIP.
//! - **Mitsuba** has no Phong model, so it checks geometry and light: its `aov` integrator's
//!   depth, position, shading normal and uv against texfrac's primary hits, and a
//!   diffuse-only render (white Lambertian surfaces, `1 / r^2` lights, Mitsuba's `bumpmap`
//!   for bump functions) against texfrac's own intersections, normals, bumps and shadows
//!   shaded the same way ([`diffuse_oracle`]).
//!
//! Every limit sits beside its figure in [`THRESHOLDS`] with the reason for it; a figure
//! outside one fails the run. [`run`] drives it all and returns the [`Report`], which
//! [`report::to_html`] turns into the page with the images side by side.
//!
//! # Example
//!
//! ```no_run
//! use texfrac_crossval::{Options, run};
//! let report = run(&Options::quick(), std::path::Path::new("target/crossval"), &|s| eprintln!("{}", s.what))?;
//! assert!(report.passed());
//! # Ok::<(), texfrac_crossval::Error>(())
//! ```

#![warn(missing_docs)]

pub mod compare;
pub mod report;
mod run;

pub use run::{
    BUMP_GRAZING_COS, Check, Error, FigureReport, MitsubaResult, Options, PixelConvention,
    PovLimits, PovResult, Report, THRESHOLDS, Threshold, bump_model_mask, compare_mitsuba,
    compare_povray, diffuse_oracle, figure_scene, judge, povray_command, povray_pixel_centres,
    primary_hits, run, threshold,
};
