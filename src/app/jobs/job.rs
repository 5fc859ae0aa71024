//! Background work with progress and cancel.
//!
//! A [`Job`] runs a closure on a named thread. The closure gets a [`Progress`] to report the
//! fraction done and to learn that it was cancelled; each report and the result go over a channel,
//! and the worker asks egui to repaint only when it has news. Dropping the job cancels it.
//!
//! In [`Exec::Inline`] (tests) the closure runs at once on the calling thread, so a test sees
//! the result on the next frame, with no real thread or clock involved.

use crate::core::solve::control::Control;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};

/// Where jobs run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exec {
    /// On background threads (the app).
    Threads,
    /// Synchronously, when started (deterministic tests).
    Inline,
}

enum Message<T> {
    Progress(f32),
    Done(T),
}

/// What a job's closure is given.
pub struct Progress {
    sender: Mutex<Sender<Message<()>>>,
    cancel: Arc<AtomicBool>,
    ctx: egui::Context,
}

impl Progress {
    /// Reports the fraction done, 0–1, and asks for a repaint.
    pub fn report(&self, fraction: f32) {
        if let Ok(s) = self.sender.lock() {
            let _ = s.send(Message::Progress(fraction));
        }
        self.ctx.request_repaint();
    }

    /// True once the job was cancelled.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Runs `f` with a core [`Control`] that reports here and sees this job's cancel flag.
    pub fn with_control<R>(&self, f: impl FnOnce(&Control) -> R) -> R {
        let report = |x: f32| self.report(x);
        let control = Control {
            cancel: &self.cancel,
            progress: &report,
        };
        f(&control)
    }
}

/// A running (or finished) background computation of a `T`.
pub struct Job<T> {
    /// What it is doing, for the progress bar.
    pub label: String,
    progress: f32,
    progress_rx: Receiver<Message<()>>,
    result_rx: Receiver<Message<T>>,
    cancel: Arc<AtomicBool>,
    /// Set by [`Job::poll`] when the worker is gone without a result.
    lost: bool,
}

impl<T: Send + 'static> Job<T> {
    /// Starts `work` as `label`, on a thread named `metamer-<label>` or inline.
    pub fn start(
        label: &str,
        exec: Exec,
        ctx: &egui::Context,
        work: impl FnOnce(&Progress) -> T + Send + 'static,
    ) -> Self {
        let (progress_tx, progress_rx) = channel();
        let (result_tx, result_rx) = channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Progress {
            sender: Mutex::new(progress_tx),
            cancel: cancel.clone(),
            ctx: ctx.clone(),
        };
        let ctx2 = ctx.clone();
        let run = move || {
            let out = work(&progress);
            let _ = result_tx.send(Message::Done(out));
            ctx2.request_repaint();
        };
        match exec {
            Exec::Inline => run(),
            Exec::Threads => {
                let spawned = std::thread::Builder::new()
                    .name(format!("metamer-{label}"))
                    .spawn(run);
                if let Err(e) = spawned {
                    // No thread: nothing will arrive; the job reports itself as failed by never
                    // finishing, which the caller shows as a stuck progress bar. Log why.
                    eprintln!("metamer: cannot start a worker thread: {e}");
                }
            }
        }
        Self {
            label: label.to_string(),
            progress: 0.0,
            progress_rx,
            result_rx,
            cancel,
            lost: false,
        }
    }

    /// Takes the latest progress and, if it is done, the result.
    pub fn poll(&mut self) -> Option<T> {
        while let Ok(Message::Progress(p)) = self.progress_rx.try_recv() {
            self.progress = p;
        }
        match self.result_rx.try_recv() {
            Ok(Message::Done(t)) => Some(t),
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                self.lost = true;
                None
            }
            _ => None,
        }
    }

    /// True when the last [`Job::poll`] found the worker ended without a result (it panicked):
    /// the job will never finish. (Read from `poll`, so a result that arrives between the two
    /// calls is never taken and dropped here.)
    pub fn lost(&self) -> bool {
        self.lost
    }

    /// The fraction done, 0–1.
    pub fn progress(&self) -> f32 {
        self.progress
    }

    /// Asks the work to stop at its next check.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

impl<T> Drop for Job<T> {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Polls for up to 20 s (a panicking worker prints its backtrace first, which takes seconds
    /// in a debug build on a busy machine).
    fn wait_for<T: Send + 'static>(job: &mut Job<T>) -> Option<T> {
        for _ in 0..10_000 {
            if let Some(t) = job.poll() {
                return Some(t);
            }
            if job.lost() {
                return None;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        panic!("the job neither finished nor was lost");
    }

    #[test]
    fn a_result_is_taken_once_and_a_panicked_worker_is_lost() {
        let ctx = egui::Context::default();
        let mut done = Job::start("test-done", Exec::Threads, &ctx, |_| 42);
        assert_eq!(wait_for(&mut done), Some(42));
        assert!(!done.lost());
        let mut panics: Job<i32> = Job::start("test-panic", Exec::Threads, &ctx, |_| {
            panic!("a worker that dies (expected in this test)")
        });
        assert_eq!(wait_for(&mut panics), None);
        assert!(panics.lost());
    }
}
