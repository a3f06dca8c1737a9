//! The switch for the long tests: with `TEXFRAC_SLOW_TESTS=1` (tools/test sets it) they
//! run in full; without it they run a shorter version and say so on the terminal, so a
//! local `cargo test` stays quick and never passes the short version off as the whole.

use std::io::Write as _;

/// `full` when `TEXFRAC_SLOW_TESTS=1`, else `quick`, with a note on the terminal that
/// `what` is `quick` this run.
pub fn or_quick<T: std::fmt::Display>(what: &str, full: T, quick: T) -> T {
    if std::env::var_os("TEXFRAC_SLOW_TESTS").is_some_and(|v| v == "1") {
        return full;
    }
    // Straight to the process's stderr: the test harness captures what `eprintln!` prints
    // and shows it only for a failing test.
    let _ = writeln!(
        std::io::stderr(),
        "note: {what} {quick}, not {full}: TEXFRAC_SLOW_TESTS=1 runs the long tests in full"
    );
    quick
}
