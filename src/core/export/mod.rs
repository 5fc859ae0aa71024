//! What goes to disk: every file written whole or not at all (through
//! [`crate::core::partial_file`]).
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`cube_file`] | spectral cubes streamed block by block as OpenEXR or ENVI |
//! | [`cube_export`] | an image's cube, and a pick's or a region's spectra as CSV |
//! | [`slice_png`] | monochromatic slices of a whole image as greyscale PNGs |
//! | [`batch_npz`] | a batch's results as NumPy `.npz` arrays, or its spectra as one `.npy` |

pub mod batch_npz;
pub mod cube_export;
pub mod cube_file;
pub mod slice_png;

// The group's entry points, so callers (the CLI, the tests) need not know which file holds them.
pub use cube_export::export_cube;
pub use cube_file::CubeFormat;
pub use slice_png::{write_slice_pngs, Depth, SliceRequest};
