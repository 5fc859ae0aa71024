//! Chains of constraints, applied in the order given.
//!
//! One pass applies each constraint in turn. The last one then holds exactly, but an earlier one
//! may be broken by a later one (a band's zeros can break a slope limit). So a chain of several
//! repeats the pass — alternating projections, which converge for convex sets that intersect —
//! until every constraint holds to [`Chain::TOLERANCE`] (relative to the spectrum's scale) or
//! [`Chain::MAX_PASSES`] is reached. Sets with no spectrum in common (a band with box:0.1,1) cannot
//! all hold: then the last one holds, and the solver reports the colour it reaches honestly.

use super::{parse_constraint, Constraint, LinearRegion};
use crate::core::error::Result;
use crate::core::spectra::grid::WavelengthGrid;
use std::sync::Arc;

/// Constraints applied in order; empty means no constraint.
#[derive(Debug, Clone, Default)]
pub struct Chain {
    links: Vec<Arc<dyn Constraint>>,
}

impl Chain {
    /// Violations below this, times (1 + max |S|), count as satisfied.
    pub const TOLERANCE: f64 = 1e-12;
    /// The most passes a chain of several constraints makes per application.
    pub const MAX_PASSES: usize = 200;

    /// No constraint.
    pub fn none() -> Self {
        Self::default()
    }

    /// A chain of the given constraints, in order.
    pub fn new(links: Vec<Arc<dyn Constraint>>) -> Self {
        Self { links }
    }

    /// A chain from command-line spellings, in order (`none` entries add nothing).
    pub fn parse<S: AsRef<str>>(specs: &[S]) -> Result<Self> {
        let mut links: Vec<Arc<dyn Constraint>> = Vec::new();
        for s in specs {
            if let Some(c) = parse_constraint(s.as_ref())? {
                links.push(Arc::from(c));
            }
        }
        Ok(Self { links })
    }

    /// The chain for spectra multiplied by `factor` > 0 ([`Constraint::scaled`], link by link).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            links: self.links.iter().map(|c| c.scaled(factor)).collect(),
        }
    }

    /// The constraints in order.
    pub fn links(&self) -> &[Arc<dyn Constraint>] {
        &self.links
    }

    /// True when there is no constraint.
    pub fn is_empty(&self) -> bool {
        self.links.is_empty()
    }

    /// The spellings in order (`["none"]` for an empty chain).
    pub fn specs(&self) -> Vec<String> {
        if self.links.is_empty() {
            return vec!["none".into()];
        }
        self.links.iter().map(|c| c.spec()).collect()
    }

    /// Applies the chain in place (module doc for how a chain of several is repeated).
    pub fn apply(&self, values: &mut [f64], grid: &WavelengthGrid) {
        match self.links.as_slice() {
            [] => {}
            [only] => only.apply(values, grid),
            links => {
                for _ in 0..Self::MAX_PASSES {
                    for c in links {
                        c.apply(values, grid);
                    }
                    if self.violation(values, grid) <= Self::TOLERANCE * (1.0 + max_abs(values)) {
                        break;
                    }
                }
            }
        }
    }

    /// When every link is a plain bound, their intersection [lo, hi] (unbounded for no constraint);
    /// `None` when any link is something else (slope, smoothing, band) or the bounds do not meet.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        let mut b = (f64::NEG_INFINITY, f64::INFINITY);
        for link in &self.links {
            let (lo, hi) = link.bounds()?;
            b = (b.0.max(lo), b.1.min(hi));
        }
        (b.0 <= b.1).then_some(b)
    }

    /// The chain's feasible set as linear inequalities (the intersection of its links' sets), or
    /// the spelling of the first link that is an operator and has no set.
    pub fn linear_region(
        &self,
        grid: &WavelengthGrid,
    ) -> std::result::Result<LinearRegion, String> {
        let mut region = LinearRegion::everything(grid.len());
        for link in &self.links {
            if !link.narrow(&mut region, grid) {
                return Err(link.spec());
            }
        }
        Ok(region)
    }

    /// The largest violation of any constraint in the chain.
    pub fn violation(&self, values: &[f64], grid: &WavelengthGrid) -> f64 {
        self.links
            .iter()
            .fold(0.0, |m, c| m.max(c.violation(values, grid)))
    }
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, v| m.max(v.abs()))
}
