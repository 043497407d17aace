//! Long work off the interpreter: it runs on a thread of its own while the calling thread
//! waits with the interpreter released, waking to look for Ctrl-C (a pending signal); on
//! one it asks the work to stop, waits for it, and raises the signal's exception.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// How often a waiting call looks for a signal.
const SIGNAL_POLL: Duration = Duration::from_millis(100);

/// `work(stop)` with the interpreter released; `stop` becomes true on Ctrl-C, and the
/// signal's exception (KeyboardInterrupt) is raised once the work has returned.
pub fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    match detached_or_interrupted(py, work)? {
        (_, Some(interrupt)) => Err(interrupt),
        (out, None) => Ok(out),
    }
}

/// [`detached`] that hands back what the work returned after an interrupt too, with the
/// signal's exception beside it.
pub fn detached_or_interrupted<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<(T, Option<PyErr>)> {
    detached_on(py, &AtomicBool::new(false), work)
}

/// [`detached_or_interrupted`] with the caller's stop flag (one that outlives the call: an
/// `Arc` shared with objects the work hands on).
pub fn detached_on<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<(T, Option<PyErr>)> {
    let finished = (Mutex::new(false), Condvar::new());
    std::thread::scope(|scope| {
        let finished = &finished;
        let handle = scope.spawn(move || {
            // Says "finished" when dropped: after the work, or as it unwinds.
            struct Done<'a>(&'a (Mutex<bool>, Condvar));
            impl Drop for Done<'_> {
                fn drop(&mut self) {
                    *self.0 .0.lock().unwrap_or_else(|p| p.into_inner()) = true;
                    self.0 .1.notify_all();
                }
            }
            let _done = Done(finished);
            work(stop)
        });
        let mut interrupt = None;
        loop {
            let ended = py.detach(|| {
                let (lock, moved) = finished;
                let done = lock.lock().unwrap_or_else(|p| p.into_inner());
                let (done, _) = moved
                    .wait_timeout_while(done, SIGNAL_POLL, |d| !*d)
                    .unwrap_or_else(|p| p.into_inner());
                *done
            });
            if ended {
                break;
            }
            if interrupt.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::SeqCst);
                    interrupt = Some(e);
                }
            }
        }
        let out = py
            .detach(|| handle.join())
            .map_err(|_| PyRuntimeError::new_err("a simulation thread panicked"))?;
        Ok((out, interrupt))
    })
}
