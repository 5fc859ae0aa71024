//! Named sets of curves, sampled at increasing wavelengths, and their resampling onto a grid.
//!
//! A [`CurveSet`] is what a file holds: any increasing wavelengths, one or more curves.
//! [`Curves`] are the same curves on a [`WavelengthGrid`], which is what the solver uses.
//! Resampling is linear interpolation between samples and zero outside the sampled range: a curve
//! says nothing about wavelengths it was not measured at, and zero is the value that adds no signal.

use crate::core::error::{Error, Result};
use crate::core::spectra::grid::WavelengthGrid;

/// Curves sampled at increasing wavelengths, as read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSet {
    /// The built-in name or the path it came from.
    pub name: String,
    /// Increasing sample wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// One label per curve (the CSV header).
    pub labels: Vec<String>,
    /// `columns[c][i]` is curve `c` at `wavelengths_nm[i]`.
    pub columns: Vec<Vec<f64>>,
}

/// Curves on a uniform grid: what the solver, the colorimetry and the views use.
#[derive(Debug, Clone, PartialEq)]
pub struct Curves {
    /// Where they came from (a built-in name or a path), for messages and settings.
    pub name: String,
    /// The grid they are sampled on.
    pub grid: WavelengthGrid,
    /// One label per curve.
    pub labels: Vec<String>,
    /// `values[c][i]` is curve `c` at grid sample `i`.
    pub values: Vec<Vec<f64>>,
    /// True when the source samples did not coincide with the grid, so values were interpolated.
    pub resampled: bool,
}

impl CurveSet {
    /// The number of curves.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// True when there are no curves.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// Only the curves at `indices`, in that order.
    pub fn select(&self, indices: &[usize]) -> CurveSet {
        CurveSet {
            name: self.name.clone(),
            wavelengths_nm: self.wavelengths_nm.clone(),
            labels: indices.iter().map(|&i| self.labels[i].clone()).collect(),
            columns: indices.iter().map(|&i| self.columns[i].clone()).collect(),
        }
    }

    /// A curve set from samples held in memory (the Python package's arrays), checked as the CSV
    /// loader checks a file: at least one curve and two samples, strictly increasing finite
    /// wavelengths, one finite value per wavelength in every curve, one label per curve.
    pub fn from_samples(
        name: &str,
        wavelengths_nm: Vec<f64>,
        labels: Vec<String>,
        columns: Vec<Vec<f64>>,
    ) -> Result<CurveSet> {
        let bad = |why: String| Error::BadArgument(format!("curves `{name}`: {why}"));
        if columns.is_empty() {
            return Err(bad("no curves".into()));
        }
        if labels.len() != columns.len() {
            return Err(bad(format!(
                "{} labels for {} curves",
                labels.len(),
                columns.len()
            )));
        }
        if wavelengths_nm.len() < 2 {
            return Err(bad(format!(
                "{} wavelength(s): a curve needs at least two samples to be interpolated",
                wavelengths_nm.len()
            )));
        }
        if let Some(i) = wavelengths_nm.iter().position(|w| !w.is_finite()) {
            return Err(bad(format!(
                "wavelength {i} is {}: wavelengths must be finite nm",
                wavelengths_nm[i]
            )));
        }
        if let Some(i) = wavelengths_nm.windows(2).position(|w| w[1] <= w[0]) {
            return Err(bad(format!(
                "wavelengths must increase strictly: {} nm (sample {i}) is followed by {} nm",
                wavelengths_nm[i],
                wavelengths_nm[i + 1]
            )));
        }
        for (c, column) in columns.iter().enumerate() {
            if column.len() != wavelengths_nm.len() {
                return Err(Error::Mismatch {
                    what: format!("samples in curve {c} (`{}`) of `{name}`", labels[c]),
                    expected: wavelengths_nm.len(),
                    found: column.len(),
                });
            }
            if let Some(i) = column.iter().position(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "curve {c} (`{}`) is {} at {} nm: every value must be finite",
                    labels[c], column[i], wavelengths_nm[i]
                )));
            }
        }
        Ok(CurveSet {
            name: name.to_string(),
            wavelengths_nm,
            labels,
            columns,
        })
    }

    /// The curve whose label is `label`.
    pub fn column(&self, label: &str) -> Option<&[f64]> {
        self.labels
            .iter()
            .position(|l| l == label)
            .map(|i| self.columns[i].as_slice())
    }

    /// These curves on `grid`: linear interpolation between samples, zero outside the sampled range.
    pub fn on_grid(&self, grid: &WavelengthGrid) -> Curves {
        let xs = grid.wavelengths_nm();
        let exact = xs.iter().all(|&x| {
            self.wavelengths_nm
                .binary_search_by(|w| w.total_cmp(&x))
                .is_ok()
        });
        Curves {
            name: self.name.clone(),
            grid: *grid,
            labels: self.labels.clone(),
            values: self
                .columns
                .iter()
                .map(|col| {
                    xs.iter()
                        .map(|&x| interpolate(&self.wavelengths_nm, col, x))
                        .collect()
                })
                .collect(),
            resampled: !exact,
        }
    }
}

impl CurveSet {
    /// Like [`CurveSet::on_grid`], but outside the file's range each curve holds its end value
    /// instead of falling to zero: right for reflectances measured over a shorter range (the same
    /// rule as the ColorChecker data's 735–780 nm), wrong for response curves.
    pub fn on_grid_holding_ends(&self, grid: &WavelengthGrid) -> Curves {
        let (first, last) = (
            self.wavelengths_nm[0],
            self.wavelengths_nm[self.wavelengths_nm.len() - 1],
        );
        let mut c = self.on_grid(grid);
        for (col, out) in self.columns.iter().zip(c.values.iter_mut()) {
            for (v, x) in out.iter_mut().zip(grid.wavelengths_nm()) {
                *v = interpolate(&self.wavelengths_nm, col, x.clamp(first, last));
            }
        }
        c
    }
}

/// The linear interpolant of the samples `(xs, ys)` at `x`; zero outside `[xs[0], xs[last]]`.
///
/// `xs` must be strictly increasing (the CSV loader guarantees it). Between samples
/// xⱼ ≤ x ≤ xⱼ₊₁ the value is yⱼ + (yⱼ₊₁ − yⱼ)·(x − xⱼ)/(xⱼ₊₁ − xⱼ).
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 0 || x < xs[0] || x > xs[n - 1] {
        return 0.0;
    }
    // The first sample strictly greater than x; x lies in [xs[j-1], xs[j]].
    let j = xs.partition_point(|&w| w <= x);
    if j == 0 {
        return ys[0];
    }
    if j == n {
        return ys[n - 1];
    }
    let (x0, x1, y0, y1) = (xs[j - 1], xs[j], ys[j - 1], ys[j]);
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

impl Curves {
    /// The number of curves (channels).
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// The curves as the matrix A of A·S = colour: `A[c][i]` = c(λᵢ)·Δλ (the sum that stands for
    /// ∫ c(λ)·S(λ) dλ on the grid).
    pub fn matrix(&self) -> Vec<Vec<f64>> {
        let step = self.grid.step_nm();
        self.values
            .iter()
            .map(|row| row.iter().map(|v| v * step).collect())
            .collect()
    }

    /// True when there are no curves.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Errors unless these curves are on `grid` and there are `count` of them; `what` names them in the message.
    pub fn check_shape(&self, grid: &WavelengthGrid, count: usize, what: &str) -> Result<()> {
        if self.values.len() != count {
            return Err(Error::Mismatch {
                what: format!("number of {what} curves (`{}`)", self.name),
                expected: count,
                found: self.values.len(),
            });
        }
        for (c, v) in self.values.iter().enumerate() {
            if v.len() != grid.len() {
                return Err(Error::Mismatch {
                    what: format!("samples in {what} curve {c} (`{}`)", self.labels[c]),
                    expected: grid.len(),
                    found: v.len(),
                });
            }
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                return Err(Error::BadArgument(format!(
                    "{what} curve {c} (`{}`) holds the non-finite value {bad}",
                    self.labels[c]
                )));
            }
        }
        Ok(())
    }

    /// The response of spectrum `s` on each curve: cₖ = Σᵢ s(λᵢ)·curveₖ(λᵢ)·Δλ.
    pub fn response(&self, s: &[f64]) -> Vec<f64> {
        self.values
            .iter()
            .map(|c| self.grid.integrate(s, c))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(xs: &[f64], ys: &[f64]) -> CurveSet {
        CurveSet {
            name: "t".into(),
            wavelengths_nm: xs.to_vec(),
            labels: vec!["y".into()],
            columns: vec![ys.to_vec()],
        }
    }

    #[test]
    fn interpolation_is_linear_and_zero_outside() {
        let xs = [400.0, 410.0, 430.0];
        let ys = [1.0, 3.0, -1.0];
        assert_eq!(interpolate(&xs, &ys, 405.0), 2.0);
        assert_eq!(interpolate(&xs, &ys, 420.0), 1.0);
        assert_eq!(interpolate(&xs, &ys, 430.0), -1.0);
        assert_eq!(interpolate(&xs, &ys, 400.0), 1.0);
        assert_eq!(interpolate(&xs, &ys, 399.9), 0.0);
        assert_eq!(interpolate(&xs, &ys, 430.1), 0.0);
    }

    #[test]
    fn on_grid_flags_resampling() {
        let s = set(&[380.0, 390.0, 400.0], &[0.0, 1.0, 2.0]);
        let same = s.on_grid(&WavelengthGrid::new(380.0, 10.0, 3).unwrap());
        assert!(!same.resampled);
        assert_eq!(same.values[0], vec![0.0, 1.0, 2.0]);
        let fine = s.on_grid(&WavelengthGrid::new(380.0, 5.0, 6).unwrap());
        assert!(fine.resampled);
        assert_eq!(fine.values[0], vec![0.0, 0.5, 1.0, 1.5, 2.0, 0.0]);
        let held = s.on_grid_holding_ends(&WavelengthGrid::new(370.0, 5.0, 9).unwrap());
        assert_eq!(
            held.values[0],
            vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.5, 2.0, 2.0, 2.0]
        );
    }
}
