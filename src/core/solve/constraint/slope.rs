//! |S(λᵢ₊₁) − S(λᵢ)| ≤ D: a limit on the change between neighbouring samples.
//!
//! The operator: a forward pass Fᵢ₊₁ = clamp(Sᵢ₊₁, Fᵢ − D, Fᵢ + D) from F₀ = S₀, and a backward
//! pass Bᵢ₋₁ = clamp(Sᵢ₋₁, Bᵢ − D, Bᵢ + D) from the last sample. Each pass alone satisfies the limit
//! but favours one end of the spectrum; the set of spectra within the limit is convex, so their
//! mean S ← ½(F + B) also satisfies it, and treats both ends alike. Clamping toward a neighbour
//! never leaves the range [min S, max S], so the operator keeps S ≥ 0 and any box it was in.

use super::{Constraint, LinearRegion};
use crate::core::spectra::grid::WavelengthGrid;
use std::sync::Arc;

/// Limits the difference between neighbouring samples to `max_step` (in the spectrum's units per grid step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeLimit {
    max_step: f64,
}

impl SlopeLimit {
    /// The limit D > 0 on |S(λᵢ₊₁) − S(λᵢ)|.
    pub fn new(max_step: f64) -> Result<Self, String> {
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(format!("D = {max_step} must be finite and > 0"));
        }
        Ok(Self { max_step })
    }
}

impl Constraint for SlopeLimit {
    fn scaled(&self, factor: f64) -> Arc<dyn Constraint> {
        Arc::new(Self {
            max_step: self.max_step * factor,
        })
    }

    fn spec(&self) -> String {
        format!("slope:{}", self.max_step)
    }

    fn apply(&self, values: &mut [f64], _grid: &WavelengthGrid) {
        let n = values.len();
        if n < 2 {
            return;
        }
        let d = self.max_step;
        let mut forward = values.to_vec();
        for i in 1..n {
            forward[i] = forward[i].clamp(forward[i - 1] - d, forward[i - 1] + d);
        }
        let backward = values;
        for i in (0..n - 1).rev() {
            backward[i] = backward[i].clamp(backward[i + 1] - d, backward[i + 1] + d);
        }
        for (b, f) in backward.iter_mut().zip(&forward) {
            *b = 0.5 * (*b + f);
        }
    }

    fn violation(&self, values: &[f64], _grid: &WavelengthGrid) -> f64 {
        values
            .windows(2)
            .fold(0.0_f64, |m, w| m.max((w[1] - w[0]).abs() - self.max_step))
            .max(0.0)
    }

    fn narrow(&self, region: &mut LinearRegion, _grid: &WavelengthGrid) -> bool {
        region.limit_step(self.max_step);
        true
    }
}
