//! Progress and cancel for long work ([`Control`]), and the error a cancelled job returns.
//!
//! Every long computation of the core (an image solve, an export, an envelope, the report) takes a
//! [`Control`]: a flag the caller may set from any thread, checked between chunks of work, and a
//! progress callback the workers call with the fraction done.

use std::sync::atomic::{AtomicBool, Ordering};

/// Work was stopped by the caller before it finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

impl From<Cancelled> for crate::core::error::Error {
    fn from(_: Cancelled) -> Self {
        crate::core::error::Error::Cancelled
    }
}

/// How a long computation reports progress and learns it should stop.
pub struct Control<'a> {
    /// Set to true (from any thread) to stop at the next chunk.
    pub cancel: &'a AtomicBool,
    /// Called with the fraction done, 0–1, from worker threads.
    pub progress: &'a (dyn Fn(f32) + Sync),
}

impl Control<'_> {
    /// The same cancel flag without progress reports: for a part of the work whose progress the
    /// caller reports itself (a block of an export, a preview).
    pub fn silent(&self) -> Control<'_> {
        fn ignore(_: f32) {}
        Control {
            cancel: self.cancel,
            progress: &ignore,
        }
    }

    /// True once the caller asked to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}
