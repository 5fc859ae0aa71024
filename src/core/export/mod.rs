//! What goes to disk: every file written whole or not at all.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`partial_file`] | a file written under a temporary name and renamed into place when complete |
//! | [`cube_file`] | spectral cubes streamed block by block as OpenEXR or ENVI |
//! | [`cube_export`] | an image's cube, and a pick's or a region's spectra as CSV |
//! | [`slice_png`] | monochromatic slices of a whole image as greyscale PNGs |

pub mod cube_export;
pub mod cube_file;
pub mod partial_file;
pub mod slice_png;
