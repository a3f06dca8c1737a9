//! fBm at several Hurst exponents by each generator, and the exponents estimated back.
//!
//! `cargo run -p texfrac-fractal --example fbm_hurst`

use texfrac_fractal::{
    FractalError, Moment, Schedule, exact_fbm_1d, hurst_fit, hurst_variogram, midpoint_1d,
};

const LEVELS: u32 = 14; // 16385 samples a trace
const SEEDS: u64 = 8;

fn mean(f: impl Fn(u64) -> Result<f64, FractalError>) -> Result<f64, FractalError> {
    let mut sum = 0.0;
    for seed in 0..SEEDS {
        sum += f(seed)?;
    }
    Ok(sum / SEEDS as f64)
}

fn main() -> Result<(), FractalError> {
    let lags = [1, 2, 4, 8, 16];
    println!(
        "mean estimate of h over {SEEDS} seeds, {} samples a trace",
        (1 << LEVELS) + 1
    );
    println!(
        "   h   exact (variogram)  exact (madogram fit)  midpoint exact sched.  midpoint paper sched."
    );
    for h in [0.2, 0.35, 0.5, 0.65, 0.8] {
        let exact = mean(|s| exact_fbm_1d(LEVELS, h, 1.0, s).map(|x| hurst_variogram(&x)))?;
        let mado = mean(|s| {
            exact_fbm_1d(LEVELS, h, 1.0, s).map(|x| hurst_fit(&x, &lags, Moment::Madogram))
        })?;
        let mid_exact =
            mean(|s| midpoint_1d(LEVELS, h, 1.0, Schedule::Exact, s).map(|x| hurst_variogram(&x)))?;
        let mid_paper =
            mean(|s| midpoint_1d(LEVELS, h, 1.0, Schedule::Paper, s).map(|x| hurst_variogram(&x)))?;
        println!("{h:5.2}  {exact:17.3}  {mado:20.3}  {mid_exact:21.3}  {mid_paper:21.3}");
    }
    Ok(())
}
