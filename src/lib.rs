//! Metamer: reconstruct light spectra from RGB colours with the paper's iterative per-channel
//! method, and explore the metamers.
//!
//! [`core`] is the science, free of any UI crate; [`app`] (feature `gui`) is the egui explorer.

pub mod core;

#[cfg(feature = "gui")]
pub mod app;
