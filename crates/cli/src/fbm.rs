//! `texfrac fbm`: fractional Brownian motion samples as CSV, and the `--schedule` values
//! it shares with `texfrac terrain`.

use std::path::PathBuf;
use std::time::Instant;

use texfrac_fractal::{FbmMethod, FbmSpec, FractalError, Schedule};
use texfrac_framebuffer::write_atomically;

use crate::status::{Failure, INTERRUPTED, bad_input, check_output, failed, interrupted, note};

/// `texfrac fbm` arguments.
#[derive(clap::Args)]
pub(crate) struct FbmArgs {
    /// Hurst exponent, in (0, 1): smaller is rougher (graph dimension 2 - h).
    #[arg(long, allow_negative_numbers = true)]
    h: f64,
    /// Subdivision levels L: 2^L + 1 samples (a side, in 2-D).
    #[arg(long)]
    levels: u32,
    /// Seed of the random generator: the same seed gives the same bits.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Scale: the standard deviation of the increment over the whole interval.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    sigma: f64,
    /// Variance schedule of midpoint displacement (default exact: traces are measured
    /// against fBm's statistics; `texfrac terrain` defaults to the paper's, whose
    /// figures it draws).
    #[arg(long, value_enum)]
    schedule: Option<ScheduleArg>,
    /// Generator.
    #[arg(long, value_enum, default_value = "midpoint")]
    method: MethodArg,
    /// Dimension of the domain: 1 (a trace) or 2 (a height grid).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    dim: u8,
    /// Output CSV file.
    #[arg(long)]
    out: PathBuf,
}

/// `--schedule` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum ScheduleArg {
    /// The paper's reading: displacement sd sigma r^h (r = distance to the parents).
    Paper,
    /// Saupe's: sd sigma r^h sqrt(1 - 2^(2h-2)), exact increments over each cell.
    Exact,
}

impl From<ScheduleArg> for Schedule {
    fn from(s: ScheduleArg) -> Self {
        match s {
            ScheduleArg::Paper => Schedule::Paper,
            ScheduleArg::Exact => Schedule::Exact,
        }
    }
}

/// `--method` values of `texfrac fbm`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum MethodArg {
    /// Recursive midpoint displacement (1-D, or diamond-square in 2-D).
    Midpoint,
    /// Exact fBm by circulant embedding (1-D only).
    Exact,
    /// Spectral synthesis (2-D only; crease-free, periodic).
    Spectral,
}

/// A generator's parameter error, named by its command-line flag.
pub(crate) fn flag_error(e: &FractalError) -> Failure {
    bad_input(format!("--{}: {e}", e.field()))
}

pub(crate) fn run(a: FbmArgs) -> Result<(), Failure> {
    let out = a.out.as_path();
    check_output(out, "csv", "--out")?;
    let spec = FbmSpec {
        dim: a.dim,
        method: match a.method {
            MethodArg::Midpoint => FbmMethod::Midpoint,
            MethodArg::Exact => FbmMethod::Exact,
            MethodArg::Spectral => FbmMethod::Spectral,
        },
        schedule: a.schedule.map(Schedule::from),
        levels: a.levels,
        h: a.h,
        sigma: a.sigma,
        seed: a.seed,
    };
    let start = Instant::now();
    // Sizes are checked by the generators themselves, before they allocate.
    let values = spec.generate().map_err(|e| flag_error(&e))?;
    if INTERRUPTED.is_cancelled() {
        return Err(interrupted());
    }
    let width = spec.row_len();
    write_atomically(out, |file| {
        use std::io::Write;
        let io = |source| texfrac_framebuffer::FramebufferError::Io {
            path: out.to_path_buf(),
            source,
        };
        let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
        for row in values.chunks(width) {
            for (k, v) in row.iter().enumerate() {
                if k > 0 {
                    w.write_all(b",").map_err(io)?;
                }
                write!(w, "{v}").map_err(io)?;
            }
            w.write_all(b"\n").map_err(io)?;
        }
        w.flush().map_err(io)
    })
    .map_err(|e| failed(e.to_string()))?;
    note(&format!(
        "wrote {}: {} samples of {}-D fBm (h = {}, {}) in {:.2} s",
        out.display(),
        values.len(),
        a.dim,
        a.h,
        spec.describe(),
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}
