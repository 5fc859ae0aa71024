//! The image engine: a whole image's spectra, computed only where a view or an export reads them.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`linear`] | images decoded to linear RGB, whatever the file held |
//! | [`distinct`] | the distinct colours of an image or a view of it, and which one each pixel is |
//! | [`pixel`] | the outcome of one pixel, a pixel's target, distinct colours of a plain list |
//! | [`engine`] | every distinct colour of a view solved once, in parallel, cancellable, with progress |
//! | [`region`] | a rectangle of pixels summarised per wavelength |
//! | [`slices`] | monochromatic slices S(x, y, λ) as in the paper's Fig. 2 |
//! | [`scene`] | the built-in scene: a chart rendered from real spectra |
//! | [`synthetic`] | generated photo-like images for benchmarks and tests |
//! | [`spectral_cube`] | spectral images read as truth (ENVI, spectral EXR, band folders), a value per pixel per band |
//! | [`cube_truth`] | a cube's spectra on the working grid (the resampling rule) and the picture they make |

pub mod cube_truth;
pub mod distinct;
pub mod engine;
pub mod linear;
pub mod pixel;
pub mod region;
pub mod scene;
pub mod slices;
pub mod spectral_cube;
pub mod synthetic;

// The group's entry points, so callers (the CLI, the tests) need not know which file holds them.
pub use linear::LinearImage;
pub use pixel::{pixel_target, PixelRect, StatusCounts};
pub use region::{solve_region, RegionResult};
pub use scene::Scene;
pub use slices::compute_slices;
