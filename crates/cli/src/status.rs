//! What the user sees besides the outputs: lines on stderr, text on stdout, and failures
//! with the exit status each maps to (0 success, 2 bad input, 1 an output that cannot be
//! written or a check that failed, 130 interrupted).

use std::io::{IsTerminal as _, Write as _};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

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

/// Whether progress is drawn: on a terminal, unless `--quiet` (in a pipe or a log the
/// bars would be noise; the timing lines say what was done).
pub(crate) fn progress_shown() -> bool {
    std::io::stderr().is_terminal() && !QUIET.load(Ordering::Relaxed)
}

/// Progress of a step that has no counts to give (reading and checking a scene file):
/// once it has taken a second, a spinner with what it is and how long it has run, until
/// the `Phase` is dropped. Nothing is drawn for quicker steps or where progress is not
/// shown.
pub(crate) struct Phase {
    /// Dropped to end the step, which wakes the thread that draws.
    running: Option<mpsc::Sender<()>>,
    drawer: Option<std::thread::JoinHandle<()>>,
}

/// How long a step runs before it shows progress.
const QUIET_FOR: Duration = Duration::from_secs(1);

impl Phase {
    pub(crate) fn start(what: String) -> Phase {
        if !progress_shown() {
            return Phase {
                running: None,
                drawer: None,
            };
        }
        let (running, ended) = mpsc::channel::<()>();
        let started = std::time::Instant::now();
        let drawer = std::thread::spawn(move || {
            if ended.recv_timeout(QUIET_FOR) != Err(mpsc::RecvTimeoutError::Timeout) {
                return;
            }
            let bar = ProgressBar::new_spinner().with_elapsed(started.elapsed());
            bar.set_style(
                ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                    .expect("static template"),
            );
            bar.set_message(what);
            bar.enable_steady_tick(Duration::from_millis(100));
            let _ = ended.recv();
            bar.finish_and_clear();
        });
        Phase {
            running: Some(running),
            drawer: Some(drawer),
        }
    }
}

impl Drop for Phase {
    fn drop(&mut self) {
        drop(self.running.take());
        if let Some(d) = self.drawer.take() {
            let _ = d.join();
        }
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
