//! Long calls off the interpreter: work runs on its own thread with the GIL released,
//! while the calling thread wakes every 50 ms to run Python's signal handlers (so Ctrl-C
//! raises `KeyboardInterrupt` promptly) and to report progress.

use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

use pyo3::prelude::*;
use rayon::ThreadPool;
use texfrac_render::Cancel;

use crate::errors;

/// How often the waiting thread looks at signals and progress.
const POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a new thread, inside a rayon pool of `threads` threads (`None`: rayon's
/// global pool, one thread a core), and waits for it with the GIL released. Between
/// waits it calls `tick` (with the GIL) and checks for signals; when a signal handler
/// raises (Ctrl-C's `KeyboardInterrupt`), or `tick` fails, it sets the [`Cancel`] flag
/// that `work` is handed, and returns that error without waiting further: work that
/// looks at the flag stops at its next check, work that cannot (the fractal generators)
/// finishes in the background and its result is dropped.
pub fn run<T: Send + 'static>(
    py: Python<'_>,
    threads: Option<usize>,
    work: impl FnOnce(&Cancel) -> T + Send + 'static,
    mut tick: impl FnMut(Python<'_>) -> PyResult<()>,
) -> PyResult<T> {
    let pool = threads.map(pool_of).transpose()?;
    let cancel = Arc::new(Cancel::new());
    let (tx, rx) = mpsc::channel();
    let flag = Arc::clone(&cancel);
    std::thread::Builder::new()
        .name("texfrac-worker".into())
        .spawn(move || {
            let out = match pool {
                Some(p) => p.install(|| work(&flag)),
                None => work(&flag),
            };
            // The receiver is gone only when the caller stopped waiting (an interrupt).
            let _ = tx.send(out);
        })
        .map_err(|e| errors::render(format!("cannot start a worker thread: {e}")))?;
    let mut rx = rx;
    loop {
        let (got, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
        rx = back;
        match got {
            Ok(out) => return Ok(out),
            Err(RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals().and_then(|()| tick(py)) {
                    cancel.cancel();
                    return Err(e);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(errors::render("the worker thread panicked (a bug)".into()));
            }
        }
    }
}

/// A rayon pool of `threads` threads, built once for each count asked for and kept.
fn pool_of(threads: usize) -> PyResult<Arc<ThreadPool>> {
    if threads == 0 {
        return Err(errors::parameter("threads", "must be at least 1, got 0"));
    }
    /// The pools made so far, with their thread counts.
    type Pools = Mutex<Vec<(usize, Arc<ThreadPool>)>>;
    static POOLS: OnceLock<Pools> = OnceLock::new();
    let mut pools = POOLS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == threads) {
        return Ok(Arc::clone(p));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("texfrac-{i}"))
        .build()
        .map_err(|e| errors::render(format!("cannot start {threads} threads: {e}")))?;
    let pool = Arc::new(pool);
    pools.push((threads, Arc::clone(&pool)));
    Ok(pool)
}
