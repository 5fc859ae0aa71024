//! The science of Metamer, shared by the command line, the explorer and the tests.
//!
//! No UI crate is imported anywhere below this module: `cargo test --no-default-features` builds
//! and tests it alone. The groups, bottom layer first; each imports only from the groups above it
//! in this list (and from the foundation: [`error`], [`partial_file`], [`names`]):
//!
//! | group        | what it holds |
//! |--------------|---------------|
//! | [`error`]    | the one error type every fallible call returns |
//! | [`partial_file`] | every file written whole or not at all: a temporary renamed into place |
//! | [`names`]    | one table per named choice: spelling and help of each variant |
//! | [`spectra`]  | wavelength grids, curve sets and their CSV files, built-in data, bases, response spaces, colorimetry, sRGB |
//! | [`solve`]    | the system, the paper's cycle, the exact solvers, constraints, the solver dispatcher, progress and cancel |
//! | [`methods`]  | the reference methods, one module per author + year, and their common frame |
//! | [`image`]    | the image engine: linear images, distinct colours, whole-image solves, regions, slices, the built-in scene |
//! | [`export`]   | spectral cubes (EXR, ENVI, CSV), slice PNGs |
//! | [`metamers`] | the metamer set: envelope, mismatch across viewings |
//! | [`figure`]   | plots as data, and their SVG |
//! | [`report`]   | error against run time, the stress suite and their tables and plots |
//!
//! Where this differs from DESIGN.md's tree, and why: atomic files ([`partial_file`]) sit beside
//! [`error`] rather than in [`export`], because layers below `export` write files too (the Jakob
//! table cache in [`methods`]); progress and cancel ([`solve::control`]) sit in [`solve`] because
//! the envelope in [`metamers`] uses them without any image; one table per named choice
//! ([`names`]) is shared by every layer that spells a choice.

pub mod error;
pub mod export;
pub mod figure;
pub mod image;
pub mod metamers;
pub mod methods;
pub mod names;
pub mod partial_file;
pub mod report;
pub mod solve;
pub mod spectra;
