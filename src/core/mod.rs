//! The science of Metamer, shared by the command line, the explorer and the tests.
//!
//! No UI crate is imported anywhere below this module: `cargo test --no-default-features` builds
//! and tests it alone.

pub mod basis;
pub mod batch;
pub mod builtin;
pub mod bvls;
pub mod colorimetry;
pub mod constraint;
pub mod csv_curves;
pub mod cube_export;
pub mod cube_file;
pub mod curve_set;
pub mod dual_newton;
pub mod envelope;
pub mod error;
pub mod error_plot;
pub mod figure;
pub mod figure_svg;
pub mod grid;
pub mod image;
pub mod image_solve;
pub mod method_report;
pub mod methods;
pub mod mismatch;
pub mod palette;
pub mod partial_file;
pub mod reconstruct;
pub mod region;
pub mod scene;
pub mod slice_png;
pub mod slices;
pub mod solver;
pub mod space;
pub mod srgb;
pub mod stress;
pub mod stress_report;
pub mod synthetic;
pub mod system;
