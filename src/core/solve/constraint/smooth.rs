//! Smoothing: a Gaussian blur of the spectrum along wavelength.
//!
//! The operator: S'(λᵢ) = Σⱼ wᵢⱼ S(λⱼ) / Σⱼ wᵢⱼ with wᵢⱼ = exp(−(λᵢ − λⱼ)² / (2σ²)) for
//! |λᵢ − λⱼ| ≤ 3σ. Its strength parameter is σ in nm: the larger, the smoother. The weights are
//! renormalised over the samples that exist near the ends, so a constant spectrum is unchanged, and
//! every output is a weighted mean of inputs, so S ≥ 0 and any box are kept. It is an operator, not
//! a bound: it has no feasible set, and inside the solver's cycle it generally settles on a fixed
//! point that does not match the colour exactly (the solver reports that as a stall).

use super::Constraint;
use crate::core::spectra::grid::WavelengthGrid;
use std::sync::Arc;

/// A Gaussian blur of standard deviation `sigma_nm`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smooth {
    sigma_nm: f64,
}

impl Smooth {
    /// A blur of standard deviation σ > 0 nm.
    pub fn new(sigma_nm: f64) -> Result<Self, String> {
        if !(sigma_nm.is_finite() && sigma_nm > 0.0) {
            return Err(format!("SIGMA = {sigma_nm} nm must be finite and > 0"));
        }
        Ok(Self { sigma_nm })
    }
}

impl Constraint for Smooth {
    fn scaled(&self, _factor: f64) -> Arc<dyn Constraint> {
        Arc::new(*self)
    }

    fn spec(&self) -> String {
        format!("smooth:{}", self.sigma_nm)
    }

    fn apply(&self, values: &mut [f64], grid: &WavelengthGrid) {
        let n = values.len();
        let sigma_samples = self.sigma_nm / grid.step_nm();
        // Beyond the spectrum's own length a wider kernel changes nothing (and a huge σ would
        // overflow the index arithmetic).
        let radius = ((3.0 * sigma_samples).ceil().min(n as f64) as usize).min(n.saturating_sub(1));
        if radius == 0 {
            return;
        }
        let weights: Vec<f64> = (0..=radius)
            .map(|d| (-(d as f64).powi(2) / (2.0 * sigma_samples * sigma_samples)).exp())
            .collect();
        let input = values.to_vec();
        for (i, out) in values.iter_mut().enumerate() {
            let lo = i.saturating_sub(radius);
            let hi = (i + radius).min(n - 1);
            let (mut sum, mut norm) = (0.0, 0.0);
            for (j, x) in input.iter().enumerate().take(hi + 1).skip(lo) {
                let w = weights[i.abs_diff(j)];
                sum += w * x;
                norm += w;
            }
            *out = sum / norm;
        }
    }

    fn violation(&self, _values: &[f64], _grid: &WavelengthGrid) -> f64 {
        0.0
    }
}
