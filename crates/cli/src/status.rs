//! What the user sees besides the outputs: lines on stderr, text on stdout, and failures
//! with the exit status each maps to (0 success, 2 bad input, 1 an output that cannot be
//! written or a check that failed, 130 interrupted).

use std::io::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};

use texfrac_render::Cancel;

/// Set by the first Ctrl-C (SIGINT/SIGTERM); a second one exits at once.
pub(crate) static INTERRUPTED: Cancel = Cancel::new();

/// `--quiet`: no "wrote" and timing lines.
pub(crate) static QUIET: AtomicBool = AtomicBool::new(false);

/// A line for stderr about what was done (silenced by `--quiet`).
pub(crate) fn note(line: &str) {
    if !QUIET.load(Ordering::Relaxed) {
        say(line);
    }
}

/// Writes `line` to stderr. A closed stderr (`texfrac render ... 2>&1 | head -1`) is not
/// a reason to stop: the command goes on to write its files and exits as it would have.
pub(crate) fn say(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// Writes `text` to stdout. A reader that stopped reading (`texfrac scene x | head`) is
/// not an error: the rest is dropped and the command ends quietly.
pub(crate) fn print_out(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(failed(format!("cannot write to standard output: {e}"))),
    }
}

/// A failure and the exit status it maps to.
pub(crate) struct Failure {
    pub(crate) code: u8,
    pub(crate) message: String,
}

pub(crate) fn bad_input(message: impl Into<String>) -> Failure {
    Failure {
        code: 2,
        message: message.into(),
    }
}

pub(crate) fn failed(message: impl Into<String>) -> Failure {
    Failure {
        code: 1,
        message: message.into(),
    }
}

pub(crate) fn interrupted() -> Failure {
    Failure {
        code: 130,
        message: "interrupted: nothing written".into(),
    }
}

/// Checks that `path` has extension `ext` and that its directory exists, before any work.
pub(crate) fn check_output(path: &std::path::Path, ext: &str, flag: &str) -> Result<(), Failure> {
    let ok = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if !ok {
        return Err(bad_input(format!(
            "{flag} {}: expected a .{ext} file",
            path.display()
        )));
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if !dir.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: directory {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    Ok(())
}
