//! Spectra and the curves that see them: the bottom layer, which every other group reads.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`grid`] | uniform wavelength grids and the paper's integration rule Σ S(λᵢ)·c(λᵢ)·Δλ |
//! | [`curve_set`] | named curves at any wavelengths ([`curve_set::CurveSet`]) and on a grid ([`curve_set::Curves`]) |
//! | [`csv_curves`] | curve sets read from CSV, every problem reported with its file and line |
//! | [`colour_rows`] | files of colours, one per row (`reconstruct --rgb-file`) |
//! | [`colour_input`] | what a user's colour numbers are (a target, linear or encoded sRGB) and the target they name |
//! | [`colour_npy`] | colours from a NumPy `.npy` array (`reconstruct --rgb-file X.npy`) |
//! | [`builtin`] | the built-in response sets, illuminants and reflectances (`assets/curves/`) |
//! | [`basis`] | the basis functions the solver moves along |
//! | [`luminance`] | which ȳ sets reflectance mode's scale (the observer's own, CIE 1931's or a camera channel) and which XYZ colours are reported in |
//! | [`space`] | response spaces: curves, emission or reflectance mode, the mapping of pixels and XYZ into them |
//! | [`colorimetry`] | XYZ, xyY, CIELAB and ΔE2000 |
//! | [`srgb`] | the sRGB transfer function and matrix |

pub mod basis;
pub mod builtin;
pub mod colorimetry;
pub mod colour_input;
pub mod colour_npy;
pub mod colour_rows;
pub mod csv_curves;
pub mod curve_set;
pub mod grid;
pub mod luminance;
pub mod space;
pub mod srgb;

// The group's entry points, so callers (the CLI, the tests) need not know which file holds them.
pub use colorimetry::{delta_e_2000, Lab, Xyz};
pub use curve_set::{CurveSet, Curves};
pub use grid::WavelengthGrid;
pub use space::{Achieved, Mode, ResponseSpace, Target};
pub use srgb::{EncodedSrgb, LinearSrgb};
