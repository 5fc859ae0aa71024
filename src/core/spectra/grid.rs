//! Uniform wavelength grids and the paper's integration rule.
//!
//! The paper samples every spectrum and curve piecewise-constantly (5 nm steps). On a grid
//! λᵢ = λ₀ + i·Δλ, i = 0 … n−1, the integral of a product of two sampled functions is
//!
//! ```text
//!     ∫ S(λ) c(λ) dλ  ≈  Σᵢ S(λᵢ) · c(λᵢ) · Δλ
//! ```
//!
//! [`integrate`] is that one rule, used everywhere: by the solver, by the reported colours and by
//! the tests, so no two parts of the program disagree about what "the colour of a spectrum" is.

use crate::core::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A uniform grid of wavelengths in nm: `start_nm + i · step_nm` for `i` in `0..count`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WavelengthGrid {
    start_nm: f64,
    step_nm: f64,
    count: usize,
}

impl Default for WavelengthGrid {
    /// 380–780 nm at 5 nm: 81 samples, the paper's grid.
    fn default() -> Self {
        Self {
            start_nm: 380.0,
            step_nm: 5.0,
            count: 81,
        }
    }
}

impl WavelengthGrid {
    /// A grid of `count` samples from `start_nm` in steps of `step_nm`.
    ///
    /// Errors unless the start is finite, the step finite and > 0, and there are at least two samples.
    pub fn new(start_nm: f64, step_nm: f64, count: usize) -> Result<Self> {
        if !start_nm.is_finite() || start_nm < 0.0 {
            return Err(Error::BadGrid(format!(
                "start {start_nm} nm must be a finite wavelength ≥ 0"
            )));
        }
        if !(step_nm.is_finite() && step_nm > 0.0) {
            return Err(Error::BadGrid(format!(
                "step {step_nm} nm must be finite and > 0"
            )));
        }
        if count < 2 {
            return Err(Error::BadGrid(format!(
                "{count} sample(s): at least 2 are needed"
            )));
        }
        Ok(Self {
            start_nm,
            step_nm,
            count,
        })
    }

    /// The grid from `start_nm` to `end_nm` inclusive in steps of `step_nm`; the range must be a whole number of steps.
    pub fn from_range(start_nm: f64, end_nm: f64, step_nm: f64) -> Result<Self> {
        let steps = (end_nm - start_nm) / step_nm;
        if !steps.is_finite() || steps < 1.0 || (steps - steps.round()).abs() > 1e-9 {
            return Err(Error::BadGrid(format!(
                "{start_nm}–{end_nm} nm is not a whole number (≥ 1) of {step_nm} nm steps"
            )));
        }
        Self::new(start_nm, step_nm, steps.round() as usize + 1)
    }

    /// The first wavelength, nm.
    pub fn start_nm(&self) -> f64 {
        self.start_nm
    }

    /// The spacing Δλ, nm.
    pub fn step_nm(&self) -> f64 {
        self.step_nm
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Always false: a grid has at least two samples.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The last wavelength, nm.
    pub fn end_nm(&self) -> f64 {
        self.wavelength_nm(self.count - 1)
    }

    /// The wavelength of sample `i`, nm.
    pub fn wavelength_nm(&self, i: usize) -> f64 {
        self.start_nm + i as f64 * self.step_nm
    }

    /// All wavelengths, nm.
    pub fn wavelengths_nm(&self) -> Vec<f64> {
        (0..self.count).map(|i| self.wavelength_nm(i)).collect()
    }

    /// The index of the sample nearest to `nm`, if `nm` lies within half a step of the grid.
    pub fn nearest_index(&self, nm: f64) -> Option<usize> {
        let x = (nm - self.start_nm) / self.step_nm;
        if !x.is_finite() || x < -0.5 || x > self.count as f64 - 0.5 {
            return None;
        }
        Some((x.round().max(0.0) as usize).min(self.count - 1))
    }

    /// Σᵢ a(λᵢ)·b(λᵢ)·Δλ, the paper's piecewise-constant rule for ∫ a(λ) b(λ) dλ on this grid.
    pub fn integrate(&self, a: &[f64], b: &[f64]) -> f64 {
        integrate(a, b, self.step_nm)
    }
}

/// Σᵢ aᵢ·bᵢ·Δλ: the piecewise-constant integral of a product of two sampled functions.
///
/// The slices must have the same length (checked in debug builds; callers validate sizes once,
/// when a problem is set up, so the hot loop does not).
///
/// The sum is taken in four interleaved partial sums, which lets the compiler vectorise it (a
/// single running sum must be added strictly in order); it is the solver's innermost loop.
#[inline]
pub fn integrate(a: &[f64], b: &[f64], step_nm: f64) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3]) + tail) * step_nm
}

/// The most rows [`integrate_rows`] takes (its partial sums live on the stack).
pub const MAX_FUSED_CHANNELS: usize = 4;

/// `out[i]` = [`integrate`]`(a, rows[i·L .. (i+1)·L], step_nm)` for every row, in one pass over `a`.
///
/// Each row's partial sums are formed in exactly the order `integrate` forms them (four
/// interleaved sums over the chunks of four, the tail summed on its own, then
/// ((s₀ + s₁) + (s₂ + s₃) + tail)·Δλ), so the results are identical to it, bit for bit; only `a`
/// is read once instead of once per row. At most [`MAX_FUSED_CHANNELS`] rows.
///
/// Compiled twice ([`multiversion`]): for the baseline processor and for AVX2, chosen at run
/// time. Both multiply and add separately (Rust never fuses them on its own), so the AVX2 clone's
/// sums are the same, bit for bit, only four lanes to an instruction instead of two.
#[multiversion::multiversion(targets("x86_64+avx2"))]
pub fn integrate_rows(a: &[f64], rows: &[f64], step_nm: f64, out: &mut [f64]) {
    // (The count of rows as a constant, so that the partial sums stay in registers and the
    // chunks need no index checks.)
    match out.len() {
        0 => {}
        1 => integrate_n_rows::<1>(a, rows, step_nm, out),
        2 => integrate_n_rows::<2>(a, rows, step_nm, out),
        3 => integrate_n_rows::<3>(a, rows, step_nm, out),
        _ => integrate_n_rows::<4>(a, rows, step_nm, out),
    }
}

/// [`integrate_rows`] for N rows (inlined into each of its clones).
#[inline(always)]
fn integrate_n_rows<const N: usize>(a: &[f64], rows: &[f64], step_nm: f64, out: &mut [f64]) {
    let l = a.len();
    assert!(N <= MAX_FUSED_CHANNELS && rows.len() == N * l && out.len() == N);
    let row: [&[f64]; N] = std::array::from_fn(|i| &rows[i * l..(i + 1) * l]);
    let mut acc = [[0.0f64; 4]; N];
    let body = l - l % 4;
    for (j, x) in a[..body].chunks_exact(4).enumerate() {
        for (acc, row) in acc.iter_mut().zip(&row) {
            let y = &row[4 * j..4 * j + 4];
            for k in 0..4 {
                acc[k] += x[k] * y[k];
            }
        }
    }
    for ((o, s), row) in out.iter_mut().zip(&acc).zip(&row) {
        let tail: f64 = a[body..].iter().zip(&row[body..]).map(|(x, y)| x * y).sum();
        *o = ((s[0] + s[1]) + (s[2] + s[3]) + tail) * step_nm;
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn integrate_rows_is_integrate_bit_for_bit() {
        for l in [1usize, 4, 7, 81, 403] {
            let a: Vec<f64> = (0..l)
                .map(|i| ((i * 7919) % 97) as f64 / 13.0 - 3.0)
                .collect();
            let rows: Vec<f64> = (0..3 * l)
                .map(|i| ((i * 104729) % 89) as f64 / 7.0 - 5.0)
                .collect();
            let mut out = [0.0; 3];
            integrate_rows(&a, &rows, 5.0, &mut out);
            for (i, o) in out.iter().enumerate() {
                let want = integrate(&a, &rows[i * l..(i + 1) * l], 5.0);
                assert_eq!(o.to_bits(), want.to_bits(), "L = {l}, row {i}");
            }
        }
    }
    use super::*;

    #[test]
    fn default_grid_is_the_papers() {
        let g = WavelengthGrid::default();
        assert_eq!(g.len(), 81);
        assert_eq!(g.end_nm(), 780.0);
        assert_eq!(g, WavelengthGrid::from_range(380.0, 780.0, 5.0).unwrap());
    }

    #[test]
    fn bad_grids_are_refused() {
        assert!(WavelengthGrid::new(380.0, 0.0, 81).is_err());
        assert!(WavelengthGrid::new(380.0, f64::NAN, 81).is_err());
        assert!(WavelengthGrid::new(380.0, 5.0, 1).is_err());
        assert!(WavelengthGrid::from_range(380.0, 781.0, 5.0).is_err());
    }

    #[test]
    fn integral_of_constants_is_area() {
        let g = WavelengthGrid::new(400.0, 10.0, 11).unwrap();
        let one = vec![1.0; 11];
        let two = vec![2.0; 11];
        // Piecewise-constant: n samples of width Δλ, so 11 · 10 nm · 2.
        assert_eq!(g.integrate(&one, &two), 220.0);
    }

    #[test]
    fn nearest_index_rounds_and_bounds() {
        let g = WavelengthGrid::default();
        assert_eq!(g.nearest_index(552.4), Some(34));
        assert_eq!(g.nearest_index(378.0), Some(0));
        assert_eq!(g.nearest_index(300.0), None);
    }

    /// The grid's reach is half a step beyond each end, both ends included (378.5 nm and
    /// 782.5 nm on the paper's grid; the top one rounds up to 81 and is held at the last sample).
    #[test]
    fn nearest_index_reaches_half_a_step_past_each_end() {
        let g = WavelengthGrid::default();
        assert_eq!(g.nearest_index(377.5), Some(0));
        assert_eq!(g.nearest_index(377.4), None);
        assert_eq!(g.nearest_index(782.5), Some(80));
        assert_eq!(g.nearest_index(782.6), None);
        assert_eq!(g.nearest_index(780.0), Some(80));
        assert_eq!(g.nearest_index(f64::NAN), None);
        // On a grid that does not start at 0 and has another step: (nm − start) / step.
        let g = WavelengthGrid::new(400.0, 10.0, 31).unwrap();
        assert_eq!(g.nearest_index(544.0), Some(14));
        assert_eq!(g.nearest_index(546.0), Some(15));
    }

    /// Wavelengths are start + i·step, on a grid other than the default (so that neither the
    /// start nor the step could be a constant).
    #[test]
    fn wavelengths_are_start_plus_i_steps() {
        let g = WavelengthGrid::new(400.0, 10.0, 31).unwrap();
        assert_eq!((g.start_nm(), g.step_nm(), g.len()), (400.0, 10.0, 31));
        assert!(!g.is_empty());
        assert_eq!(g.wavelength_nm(7), 470.0);
        assert_eq!(g.end_nm(), 700.0);
        let all = g.wavelengths_nm();
        assert_eq!(all.len(), 31);
        assert_eq!((all[0], all[30]), (400.0, 700.0));
        let r = WavelengthGrid::from_range(400.0, 700.0, 10.0).unwrap();
        assert_eq!(r, g);
    }

    /// Each check of `new` and `from_range` refuses exactly what its doc says, and no more:
    /// a start of 0 nm, a single step and a range off by 1e-12 of a step are accepted.
    #[test]
    fn grid_limits_are_exact() {
        assert!(WavelengthGrid::new(0.0, 5.0, 2).is_ok());
        assert!(WavelengthGrid::new(-1.0, 5.0, 81).is_err());
        assert!(WavelengthGrid::new(f64::INFINITY, 5.0, 81).is_err());
        assert!(WavelengthGrid::new(f64::NAN, 5.0, 81).is_err());
        assert!(WavelengthGrid::new(380.0, -5.0, 81).is_err());
        assert!(WavelengthGrid::new(380.0, f64::INFINITY, 81).is_err());
        assert!(WavelengthGrid::new(380.0, 5.0, 0).is_err());
        assert_eq!(
            WavelengthGrid::from_range(380.0, 385.0, 5.0).unwrap().len(),
            2
        );
        assert!(WavelengthGrid::from_range(380.0, 380.0, 5.0).is_err());
        assert!(WavelengthGrid::from_range(780.0, 380.0, 5.0).is_err());
        assert_eq!(
            WavelengthGrid::from_range(380.0, 780.0 + 5e-12, 5.0)
                .unwrap()
                .len(),
            81
        );
        assert!(WavelengthGrid::from_range(380.0, 780.0 + 5e-8, 5.0).is_err());
        assert!(WavelengthGrid::from_range(380.0, 780.0, 0.0).is_err());
    }

    /// The rule Σᵢ aᵢ·bᵢ·Δλ against the sum written out, for every length from 1 to 13 (every
    /// remainder of the chunks of four) and values whose sum would show any sign or index slip.
    #[test]
    fn integrate_is_the_plain_sum_for_every_remainder() {
        for l in 1usize..=13 {
            let a: Vec<f64> = (0..l).map(|i| (i as f64 + 1.0) * 0.5).collect();
            let b: Vec<f64> = (0..l).map(|i| 3.0 - (i * i) as f64 * 0.25).collect();
            let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>() * 5.0;
            let got = integrate(&a, &b, 5.0);
            assert!(
                (got - plain).abs() <= 1e-12 * plain.abs().max(1.0),
                "L = {l}: {got} vs {plain}"
            );
        }
    }
}
