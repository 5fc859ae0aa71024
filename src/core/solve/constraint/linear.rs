//! The feasible set of a chain of constraints as linear inequalities, for the exact programmes
//! (the metamer envelope, [`crate::core::metamers::envelope`], and the reachability programme,
//! [`crate::core::solve::region_reach`]).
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

    /// The region as rows over `width` unknowns (the first L are S; a programme may have more,
    /// left at 0 here): the samples fixed by lᵢ = uᵢ as equalities Sᵢ = lᵢ, then Sᵢ ≤ uᵢ,
    /// −Sᵢ ≤ −lᵢ and ±(Sᵢ₊₁ − Sᵢ) ≤ D wherever finite, as inequalities G·x ≤ h. The envelope's
    /// programmes and the reachability programme both build on these.
    pub fn rows(&self, width: usize) -> LinearRows {
        let l = self.lower.len();
        let row = |entries: &[(usize, f64)]| {
            let mut r = vec![0.0; width];
            for &(i, v) in entries {
                r[i] = v;
            }
            r
        };
        let mut out = LinearRows::default();
        for i in 0..l {
            if self.lower[i] == self.upper[i] {
                out.equalities.push(row(&[(i, 1.0)]));
                out.equal_to.push(self.lower[i]);
                continue;
            }
            if self.upper[i].is_finite() {
                out.inequalities.push(row(&[(i, 1.0)]));
                out.at_most.push(self.upper[i]);
            }
            if self.lower[i].is_finite() {
                out.inequalities.push(row(&[(i, -1.0)]));
                out.at_most.push(-self.lower[i]);
            }
        }
        if self.max_step.is_finite() {
            for i in 0..l.saturating_sub(1) {
                for sign in [1.0, -1.0] {
                    out.inequalities.push(row(&[(i + 1, sign), (i, -sign)]));
                    out.at_most.push(self.max_step);
                }
            }
        }
        out
    }

    /// The first sample whose bounds do not meet (lᵢ > uᵢ): then the set is empty.
    pub fn empty_at(&self) -> Option<usize> {
        self.lower.iter().zip(&self.upper).position(|(l, u)| l > u)
    }
}

/// [`LinearRegion::rows`]: equalities E·x = e and inequalities G·x ≤ h.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinearRows {
    /// E, one row per fixed sample.
    pub equalities: Vec<Vec<f64>>,
    /// e.
    pub equal_to: Vec<f64>,
    /// G.
    pub inequalities: Vec<Vec<f64>>,
    /// h.
    pub at_most: Vec<f64>,
}
