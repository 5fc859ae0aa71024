//! S(λ) ≥ 0, the paper's constraint: every negative sample is set to 0.

use super::Constraint;
use crate::core::spectra::grid::WavelengthGrid;
use std::sync::Arc;

/// Sets every negative sample to 0 (the Euclidean projection onto the non-negative orthant).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonNegative;

impl Constraint for NonNegative {
    fn scaled(&self, _factor: f64) -> Arc<dyn Constraint> {
        Arc::new(*self)
    }

    fn spec(&self) -> String {
        "nonneg".into()
    }

    fn apply(&self, values: &mut [f64], _grid: &WavelengthGrid) {
        for v in values {
            *v = v.max(0.0);
        }
    }

    fn violation(&self, values: &[f64], _grid: &WavelengthGrid) -> f64 {
        values.iter().fold(0.0, |m, &v| m.max(-v))
    }

    fn bounds(&self) -> Option<(f64, f64)> {
        Some((0.0, f64::INFINITY))
    }
}
