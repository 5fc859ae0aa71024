//! LO ≤ S(λ) ≤ HI: a box, e.g. [0, 1] for a reflectance.

use super::Constraint;
use crate::core::spectra::grid::WavelengthGrid;
use std::sync::Arc;

/// Clips every sample into [lo, hi] (the Euclidean projection onto the box).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxBound {
    lo: f64,
    hi: f64,
}

impl BoxBound {
    /// The box [lo, hi]; both finite and lo < hi.
    pub fn new(lo: f64, hi: f64) -> Result<Self, String> {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err("the bounds must be finite".into());
        }
        if lo >= hi {
            return Err(format!("LO = {lo} must be below HI = {hi}"));
        }
        Ok(Self { lo, hi })
    }

    /// The lower bound.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// The upper bound.
    pub fn hi(&self) -> f64 {
        self.hi
    }
}

impl Constraint for BoxBound {
    fn scaled(&self, factor: f64) -> Arc<dyn Constraint> {
        Arc::new(Self {
            lo: self.lo * factor,
            hi: self.hi * factor,
        })
    }

    fn spec(&self) -> String {
        format!("box:{},{}", self.lo, self.hi)
    }

    fn apply(&self, values: &mut [f64], _grid: &WavelengthGrid) {
        for v in values {
            *v = v.clamp(self.lo, self.hi);
        }
    }

    fn violation(&self, values: &[f64], _grid: &WavelengthGrid) -> f64 {
        values
            .iter()
            .fold(0.0, |m, &v| m.max(self.lo - v).max(v - self.hi))
    }

    fn bounds(&self) -> Option<(f64, f64)> {
        Some((self.lo, self.hi))
    }
}
