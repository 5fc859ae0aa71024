//! Tests of the core (the science), headless and without any UI crate: one module per subject.

mod carried_residual;
mod colorchecker;
mod constraint_contracts;
mod constraints;
mod csv_files;
mod cube_export;
mod delta_e;
mod engine_contracts;
mod envelope;
mod errors;
mod exact_contracts;
mod extreme_scales;
mod given_curves;
mod image_export;
mod image_work;
mod loader_mutations;
mod min_norm;
mod out_of_gamut;
mod pixel_contracts;
mod reference_clarabel;
mod reflectance_white;
mod scene;
mod slice_contracts;
mod solver_contracts;
mod stress;
mod targets;
