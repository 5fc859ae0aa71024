//! The feasible set of a chain of constraints as linear inequalities, for the exact programmes
//! (the metamer envelope, [`crate::core::metamers::envelope`]).
//!
//! Every set constraint of Metamer is linear in S: per-sample bounds lᵢ ≤ Sᵢ ≤ uᵢ (S ≥ 0, a box,
//! a band, which fixes Sᵢ = 0 outside it) and a limit |Sᵢ₊₁ − Sᵢ| ≤ D on neighbouring samples
//! (the slope). A chain's set is the intersection of its links' sets, so each link narrows one
//! [`LinearRegion`]: bounds are intersected and the tightest slope limit wins. Operators such as
//! smoothing have no set and cannot be written this way.

use crate::core::spectra::grid::WavelengthGrid;

/// { S : lower ≤ S ≤ upper sample by sample, |Sᵢ₊₁ − Sᵢ| ≤ max_step }.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearRegion {
    /// lᵢ, −∞ where unbounded below.
    pub lower: Vec<f64>,
    /// uᵢ, +∞ where unbounded above.
    pub upper: Vec<f64>,
    /// D, +∞ for no slope limit.
    pub max_step: f64,
}

impl LinearRegion {
    /// All of ℝᴸ: no constraint on `samples` samples.
    pub fn everything(samples: usize) -> Self {
        Self {
            lower: vec![f64::NEG_INFINITY; samples],
            upper: vec![f64::INFINITY; samples],
            max_step: f64::INFINITY,
        }
    }

    /// Intersects with lo ≤ Sᵢ ≤ hi at the samples `keep` selects.
    pub fn bound(&mut self, lo: f64, hi: f64, grid: &WavelengthGrid, keep: impl Fn(f64) -> bool) {
        for i in 0..self.lower.len() {
            if keep(grid.wavelength_nm(i)) {
                self.lower[i] = self.lower[i].max(lo);
                self.upper[i] = self.upper[i].min(hi);
            }
        }
    }

    /// Intersects with |Sᵢ₊₁ − Sᵢ| ≤ d.
    pub fn limit_step(&mut self, d: f64) {
        self.max_step = self.max_step.min(d);
    }

    /// The first sample whose bounds do not meet (lᵢ > uᵢ): then the set is empty.
    pub fn empty_at(&self) -> Option<usize> {
        self.lower.iter().zip(&self.upper).position(|(l, u)| l > u)
    }
}
