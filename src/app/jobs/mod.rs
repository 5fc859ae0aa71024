//! The explorer's background work: each feature starts its job when the view needs it (`ensure`),
//! takes its result between frames (`poll`), and cancels it when a newer setting makes it stale. The
//! UI thread never runs a long computation.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`job`] | a background job with progress and cancel, on threads or inline (for tests) |
//! | [`live_run`] | the paper's cycle stepped live at a chosen speed, with its trace |
//! | [`slices`] | the slices view: a preview, then the view's resolution |
//! | [`compare`] | the reference methods on the pick |
//! | [`envelope`] | the pick's metamer envelope |
//! | [`mismatch`] | the mismatch view's spectra and swatches |
//! | [`body`] | the pick's mismatch body (coarse, then exact) and the metamer of a point in it |
//! | [`error_map`] | a spectral image's every pixel recovered and scored against its truth |
//! | [`export`] | slice PNGs, cubes and the selection's spectra as files |
//! | [`pin`] | A of the A/B view, from the current pick or solved again from a session |

pub mod body;
pub mod compare;
pub mod envelope;
pub mod error_map;
pub mod export;
pub mod job;
pub mod live_run;
pub mod mismatch;
pub mod pin;
pub mod slices;
