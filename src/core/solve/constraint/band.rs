//! S(λ) = 0 outside a wavelength band [LO, HI] nm.

use super::{Constraint, LinearRegion};
use crate::core::spectra::grid::WavelengthGrid;
use std::sync::Arc;

/// Zeroes every sample whose wavelength lies outside [lo_nm, hi_nm].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    lo_nm: f64,
    hi_nm: f64,
}

impl Band {
    /// The band [lo_nm, hi_nm]; both finite and lo_nm < hi_nm.
    pub fn new(lo_nm: f64, hi_nm: f64) -> Result<Self, String> {
        if !(lo_nm.is_finite() && hi_nm.is_finite()) {
            return Err("the band edges must be finite".into());
        }
        if lo_nm >= hi_nm {
            return Err(format!("LO = {lo_nm} nm must be below HI = {hi_nm} nm"));
        }
        Ok(Self { lo_nm, hi_nm })
    }

    fn outside(&self, nm: f64) -> bool {
        nm < self.lo_nm || nm > self.hi_nm
    }
}

impl Constraint for Band {
    fn scaled(&self, _factor: f64) -> Arc<dyn Constraint> {
        Arc::new(*self)
    }

    fn spec(&self) -> String {
        format!("band:{},{}", self.lo_nm, self.hi_nm)
    }

    fn apply(&self, values: &mut [f64], grid: &WavelengthGrid) {
        for (i, v) in values.iter_mut().enumerate() {
            if self.outside(grid.wavelength_nm(i)) {
                *v = 0.0;
            }
        }
    }

    fn violation(&self, values: &[f64], grid: &WavelengthGrid) -> f64 {
        values
            .iter()
            .enumerate()
            .filter(|(i, _)| self.outside(grid.wavelength_nm(*i)))
            .fold(0.0, |m, (_, v)| m.max(v.abs()))
    }

    fn narrow(&self, region: &mut LinearRegion, grid: &WavelengthGrid) -> bool {
        region.bound(0.0, 0.0, grid, |nm| self.outside(nm));
        true
    }
}
