//! Long work with the GIL released that Ctrl-C still stops.
//!
//! Python delivers a signal only to a thread that runs Python code, so work done in Rust with the
//! GIL released would ignore Ctrl-C until it ends. [`cancellable`] runs the work on a scoped
//! thread while the calling thread waits for it to finish, waking every [`POLL`] meanwhile to ask
//! Python for pending signals; on one
//! (KeyboardInterrupt) it raises the work's cancel flag, waits for the work to see it, and returns
//! the Python error.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// How often the waiting thread asks Python for signals.
const POLL: Duration = Duration::from_millis(50);

/// `work(cancel)` with the GIL released; `cancel` is set when Python receives a signal whose
/// handler raises (Ctrl-C), and that error is returned once the work has stopped.
pub(crate) fn cancellable<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let mut interrupted: Option<PyErr> = None;
    let done = py.detach(|| {
        std::thread::scope(|scope| {
            // The worker says it is done on a channel, so the wait ends as soon as it is (a
            // short call costs no poll interval), and otherwise wakes every POLL.
            let (finished, wait) = mpsc::channel::<()>();
            let flag = &cancel;
            let worker = scope.spawn(move || {
                let out = work(flag);
                let _ = finished.send(());
                out
            });
            while let Err(RecvTimeoutError::Timeout) = wait.recv_timeout(POLL) {
                if interrupted.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        cancel.store(true, Ordering::Relaxed);
                        interrupted = Some(e);
                    }
                }
            }
            worker.join()
        })
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    done.map_err(|_| PyRuntimeError::new_err("the computation panicked (a bug in Metamer)"))
}
