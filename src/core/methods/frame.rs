//! The common frame every reference method is compared in: reflectance under CIE D65, seen by the
//! CIE 1931 2° observer, with linear-sRGB targets, on the default grid (380–780 nm, 5 nm).
//!
//! Most published methods (Smits, Jakob & Hanika, Mallett & Yuksel, Otsu et al., Burns) are
//! defined for reflectances under D65 and sRGB; putting the paper's method in the same frame makes
//! their errors comparable. A target here is the linear-sRGB response of a reflectance ρ:
//!
//!   t_c = Σᵢ ρ(λᵢ) · r̄_c(λᵢ) · D65(λᵢ) / N · Δλ,   N = Σᵢ D65(λᵢ) · ȳ(λᵢ) · Δλ,
//!
//! so ρ ≡ 1 gives the D65 white, t ≈ (1, 1, 1), and an sRGB pixel in [0, 1]³ is a target as it is.

use crate::core::error::Result;
use crate::core::spectra::colorimetry::{Lab, Xyz};
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::space::{load_response, Achieved, Mode, ResponseSpace, Target};
use crate::core::spectra::srgb::LinearSrgb;

/// Reflectance under D65, linear sRGB, default grid (module doc).
#[derive(Debug, Clone)]
pub struct Frame {
    /// The response space: linear-sRGB curves weighted by D65 and normalised.
    pub space: ResponseSpace,
}

/// The response set of the frame.
pub const RESPONSE: &str = "srgb";
/// The mode of the frame.
pub const MODE: &str = "reflectance:d65";

impl Frame {
    /// The frame on the default grid.
    pub fn new() -> Result<Self> {
        Self::on_grid(&WavelengthGrid::default())
    }

    /// The frame on another grid (the curves are resampled).
    pub fn on_grid(grid: &WavelengthGrid) -> Result<Self> {
        let space = ResponseSpace::new(&load_response(RESPONSE)?, grid, Mode::parse(MODE)?)?;
        Ok(Self { space })
    }

    /// The wavelength grid.
    pub fn grid(&self) -> &WavelengthGrid {
        self.space.grid()
    }

    /// The number of samples.
    pub fn samples(&self) -> usize {
        self.grid().len()
    }

    /// The target of a linear-sRGB pixel (the identity up to the white's rounding).
    pub fn target_of_srgb(&self, rgb: LinearSrgb) -> Target {
        self.space.target_from_linear_srgb(rgb)
    }

    /// The colour of a known reflectance, to be matched: A·ρ as a [`Target`] (the test sets'
    /// targets are the colours of their true spectra).
    pub fn target_of(&self, rho: &[f64]) -> Target {
        self.space.target_of(rho)
    }

    /// The colour a recovered reflectance gives: A·ρ as an [`Achieved`].
    pub fn achieved_by(&self, rho: &[f64]) -> Achieved {
        self.space.achieved(rho)
    }

    /// XYZ of a reflectance under D65 (Y = 1 for ρ ≡ 1).
    pub fn xyz_of_spectrum(&self, rho: &[f64]) -> Xyz {
        let v = self.space.xyz.response(rho);
        Xyz([v[0], v[1], v[2]])
    }

    /// XYZ of a target colour.
    pub fn xyz_of_target(&self, target: &Target) -> Xyz {
        self.space.xyz_of(&target.0)
    }

    /// CIELAB of an XYZ against the D65 white of the frame.
    pub fn lab(&self, xyz: Xyz) -> Lab {
        xyz.to_lab(self.space.white)
    }

    /// ΔE₀₀ between the target and the colour of `rho`.
    pub fn delta_e(&self, target: &Target, rho: &[f64]) -> f64 {
        self.space.delta_e(&target.0, &self.achieved_by(rho).0)
    }

    /// The 24 measured ColorChecker reflectances on the frame's grid (the truth of the report's
    /// first test set and of the methods' round-trip tests).
    pub fn colorchecker(&self) -> Vec<Vec<f64>> {
        crate::core::spectra::builtin::reflectances("colorchecker")
            .expect("a built-in set")
            .on_grid(self.grid())
            .values
    }

    /// The 3×L response matrix A (rows: channels), Δλ folded in: A·ρ is the target.
    pub fn response_rows(&self) -> Vec<Vec<f64>> {
        let step = self.grid().step_nm();
        self.space
            .effective
            .values
            .iter()
            .map(|c| c.iter().map(|v| v * step).collect())
            .collect()
    }
}

/// Spectral root-mean-square difference √(Σᵢ (aᵢ − bᵢ)² / L).
pub fn rmse(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().max(1) as f64;
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_is_one_and_srgb_pixels_are_targets() {
        let f = Frame::new().unwrap();
        let white = f.target_of(&vec![1.0; f.samples()]);
        for c in &white.0 {
            assert!((c - 1.0).abs() < 2e-3, "{white:?}");
        }
        let t = f.target_of_srgb(LinearSrgb([0.2, 0.5, 0.7]));
        for (a, b) in t.0.iter().zip([0.2, 0.5, 0.7]) {
            assert!((a - b).abs() < 2e-3, "{t:?}");
        }
        let rows = f.response_rows();
        let rho: Vec<f64> = (0..f.samples())
            .map(|i| (i as f64 * 0.1).sin().abs())
            .collect();
        for (c, row) in rows.iter().enumerate() {
            let dot: f64 = row.iter().zip(&rho).map(|(a, b)| a * b).sum();
            assert!((dot - f.target_of(&rho).0[c]).abs() < 1e-12);
        }
    }
}
