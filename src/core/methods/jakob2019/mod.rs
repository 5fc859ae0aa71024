//! Jakob & Hanika 2019: a reflectance as the sigmoid of a quadratic polynomial in wavelength, with
//! the three coefficients fitted per colour by Gauss–Newton in CIELAB ([`Jakob2019Fit`]) or looked
//! up in a precomputed 3×res³ coefficient table and interpolated ([`Jakob2019Table`]).
//!
//! Wenzel Jakob and Johannes Hanika, "A Low-Dimensional Function Space for Efficient Spectral
//! Upsampling", Computer Graphics Forum 38(2):147–155, 2019 (Eurographics 2019).
//! doi:10.1111/cgf.13626
//!
//! The function space, with the wavelength normalised to x = (λ − λ_first)/(λ_last − λ_first) ∈ [0, 1]
//! (as the authors do, so that the three coefficients are of comparable size):
//!
//!   ρ(λ) = S(c₀x² + c₁x + c₂),   S(z) = ½ + z / (2√(1 + z²)) ∈ (0, 1),   S'(z) = ½ (1 + z²)^(−3/2).
//!
//! Every spectrum of the space is smooth and strictly inside (0, 1), and the space holds flat,
//! rising, falling, band-pass and band-stop shapes; in the limit of large coefficients it reaches
//! the block spectra of the optimal colours, so every colour of the sRGB cube is (approximately)
//! reachable.
//!
//! Assumes: a reflectance (bounded in (0, 1)) in the frame's D65 / linear-sRGB space, on its grid
//! (380–780 nm at 5 nm by default; any grid works, the table cache is keyed by its length).
//! Failure mode: a colour outside the space cannot be matched: black (ρ > 0 everywhere), colours
//! outside the sRGB cube such as a monochromatic one, and, by a hair, the sRGB white (1, 1, 1)
//! itself (ρ ≡ 1 gives b = 0.99973 in this frame, so the best fit is ΔE₀₀ ≈ 5·10⁻³ away). The fit
//! then returns the nearest spectrum it found with `converged = false`, its coefficients growing
//! towards ±[`MAX_COEFFICIENT`] where the optimum lies at infinity.
//!
//! | file | what it holds |
//! |------|---------------|
//! | `fit.rs` | the sigmoid model and its Gauss–Newton fit per colour ([`Jakob2019Fit`]) |
//! | `table.rs` | the 3×res³ coefficient table and its trilinear look-up ([`Jakob2019Table`]) |
//! | `cache.rs` | the table's file in the cache folder: format, fingerprint, checksum |

use crate::core::methods::Accuracy;

/// The table's file, public so that a caller can tell where a table is kept and what it holds.
pub mod cache;
mod fit;
mod table;
#[cfg(test)]
mod tests;

pub use fit::{Jakob2019Fit, MAX_COEFFICIENT};
pub use table::Jakob2019Table;

/// The accuracy the table is filled with: tight, so the table's error is its interpolation's.
const TABLE_ACCURACY: Accuracy = Accuracy {
    rel_tolerance: 1e-8,
    max_iterations: 100,
};
