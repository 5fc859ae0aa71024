//! An exact solver for the same problem under bounds: the minimum-norm spectrum that matches the
//! colour,   min ½‖S‖²  subject to  A·S = t,  lo ≤ S ≤ hi   (lo = 0, hi = ∞ for S ≥ 0),
//! by a semismooth Newton method on its dual (N unknowns, one per channel).
//!
//! With the Lagrangian ½‖S‖² − yᵀ(A·S − t), the minimising S for a given y is the projection
//! S(y) = clip(Aᵀy, lo, hi), and the dual g(y) = ½‖S(y)‖² − yᵀ(A·S(y) − t) is concave with gradient
//! ∇g(y) = t − A·S(y), the colour error. A zero of F(y) = A·S(y) − t is a solution. F is piecewise
//! smooth; its generalised Jacobian is J = A·D·Aᵀ with D = diag(1 where lo < (Aᵀy)ᵢ < hi, else 0).
//! Each iteration solves (J + μI)·Δ = −F (μ = 1e-12·trace(AAᵀ) guards a singular J when few samples
//! are free) and backtracks on g (Armijo) — Qi & Sun, "A nonsmooth version of Newton's method",
//! Math. Programming 58, 1993; the dual view is Malick's, SIAM J. Matrix Anal. Appl. 26, 2004.
//!
//! It starts from the unconstrained solution y₀ = (AAᵀ)⁻¹t. Where it cannot finish (targets near
//! the long-wavelength end of the spectral locus, where many samples have nearly the same
//! chromaticity and J is nearly singular) the caller falls back to bounded least squares
//! ([`crate::core::solve::bvls`]), which reaches an exact, sparser solution or proves the target unreachable.

use nalgebra::{DMatrix, DVector};

/// The outcome of the Newton iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonResult {
    /// S(y) at the last iterate.
    pub values: Vec<f64>,
    /// Iterations made.
    pub iterations: usize,
    /// ‖A·S − t‖ at the end.
    pub residual: f64,
    /// Whether the residual reached the threshold.
    pub converged: bool,
}

/// Runs the dual Newton method (module doc) until ‖A·S − t‖ ≤ `threshold` or `max_iterations`.
/// `a` is N×L row-major, already including Δλ.
pub fn dual_newton(
    a: &[Vec<f64>],
    t: &[f64],
    lo: f64,
    hi: f64,
    threshold: f64,
    max_iterations: usize,
) -> NewtonResult {
    let l = a.first().map_or(0, Vec::len);
    dual_newton_within(a, t, &vec![lo; l], &vec![hi; l], threshold, max_iterations)
}

/// [`dual_newton`] with a bound per sample, lo_i ≤ S_i ≤ hi_i (lo_i ≤ hi_i): the same method,
/// S(y)_i = clip((Aᵀy)_i, lo_i, hi_i) and D free where lo_i < (Aᵀy)_i < hi_i. The least change to
/// a spectrum S₀ that reaches t within the box [lo, hi] is this problem in D = S − S₀, with the
/// bounds lo − S₀, hi − S₀ and the target t − A·S₀ ([`crate::core::solve::system::System::least_change`]).
pub fn dual_newton_within(
    a: &[Vec<f64>],
    t: &[f64],
    lo: &[f64],
    hi: &[f64],
    threshold: f64,
    max_iterations: usize,
) -> NewtonResult {
    let n = a.len();
    let l = a.first().map_or(0, Vec::len);
    let am = DMatrix::from_fn(n, l, |c, i| a[c][i]);
    let tv = DVector::from_column_slice(t);
    let project = |y: &DVector<f64>| -> DVector<f64> {
        let mut z = am.transpose() * y;
        for (i, v) in z.iter_mut().enumerate() {
            *v = v.clamp(lo[i], hi[i]);
        }
        z
    };
    let gram = &am * am.transpose();
    let mut y = gram
        .clone()
        .try_inverse()
        .map(|g| g * &tv)
        .unwrap_or_else(|| DVector::zeros(n));
    let mut s = project(&y);
    let mut f = &am * &s - &tv;
    let mut iterations = 0;
    while f.norm() > threshold && iterations < max_iterations {
        iterations += 1;
        let j = generalised_jacobian(&am, &(am.transpose() * &y), lo, hi);
        let mu = 1e-12 * gram.trace().max(f64::MIN_POSITIVE);
        let jr = &j + DMatrix::identity(n, n) * mu;
        let Some(delta) = jr.lu().solve(&(-&f)) else {
            break;
        };
        // Backtracking on the concave dual along Δ.
        let g0 = dual_value(&am, &tv, &y, &s);
        let slope = -f.dot(&delta); // ∇g·Δ = −F·Δ
        let along = |alpha: f64| {
            let y1 = &y + &delta * alpha;
            let s1 = project(&y1);
            dual_value(&am, &tv, &y1, &s1)
        };
        let Some(alpha) = armijo_step(along, g0, slope) else {
            break;
        };
        y = &y + &delta * alpha;
        s = project(&y);
        f = &am * &s - &tv;
        if !f.norm().is_finite() {
            break;
        }
    }
    let residual = f.norm();
    NewtonResult {
        values: s.iter().copied().collect(),
        iterations,
        residual,
        converged: residual <= threshold,
    }
}

/// The dual objective g(y) = ½‖S‖² − yᵀ(A·S − t), for S = S(y) = clip(Aᵀy, lo, hi) (module doc).
fn dual_value(am: &DMatrix<f64>, tv: &DVector<f64>, y: &DVector<f64>, s: &DVector<f64>) -> f64 {
    0.5 * s.norm_squared() - y.dot(&(am * s - tv))
}

/// The Armijo rule on a function to maximise: the first α of 1, ½, ¼, … (40 tries) with
/// g(α) ≥ g₀ + c·α·max(slope, 0), c = 10⁻⁴, where `slope` is the predicted rise per unit α
/// (∇g·Δ) and `g(α)` the objective a fraction α along the step. `None` when no try rises enough.
fn armijo_step(g: impl Fn(f64) -> f64, g0: f64, slope: f64) -> Option<f64> {
    const SUFFICIENT: f64 = 1e-4;
    let mut alpha = 1.0;
    for _ in 0..40 {
        if g(alpha) >= g0 + SUFFICIENT * alpha * slope.max(0.0) {
            return Some(alpha);
        }
        alpha *= 0.5;
    }
    None
}

/// J = A·D·Aᵀ = Σ aᵢaᵢᵀ over the samples i free at z = Aᵀy, i.e. strictly inside (lo, hi) (aᵢ is
/// column i of A). A sample at a bound is clipped: S(y) does not move with y there.
fn generalised_jacobian(
    am: &DMatrix<f64>,
    z: &DVector<f64>,
    lo: &[f64],
    hi: &[f64],
) -> DMatrix<f64> {
    let n = am.nrows();
    let mut j = DMatrix::zeros(n, n);
    for (i, &zi) in z.iter().enumerate() {
        if zi > lo[i] && zi < hi[i] {
            let col = am.column(i);
            j += col * col.transpose();
        }
    }
    j
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Columns (1, 0), (0, 1), (1, 1).
    fn a() -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0])
    }

    #[test]
    fn the_dual_is_half_the_squared_norm_less_the_multiplied_colour_error() {
        // y = (0.5, −1): Aᵀy = (0.5, −1, −0.5), clipped to S ≥ 0: S = (0.5, 0, 0). A·S − t =
        // (0.5, 0) − (1, 2) = (−0.5, −2), yᵀ of it = −0.25 + 2 = 1.75, ½‖S‖² = 0.125.
        let (y, t) = (
            DVector::from_vec(vec![0.5, -1.0]),
            DVector::from_vec(vec![1.0, 2.0]),
        );
        let s = DVector::from_vec(vec![0.5, 0.0, 0.0]);
        assert_eq!(dual_value(&a(), &t, &y, &s), 0.125 - 1.75);
    }

    #[test]
    fn the_armijo_rule_takes_the_first_halving_that_rises_enough() {
        // g(y) = −(y − 1)² from y = 0 (g₀ = −1, g′ = 2). A step Δ = 2 lands on g = −1 again: no
        // rise, so it halves to the maximum, α = ½.
        assert_eq!(
            armijo_step(|a| -(2.0 * a - 1.0).powi(2), -1.0, 4.0),
            Some(0.5)
        );
        // Δ = 10 overshoots far: α = 1, ½, ¼ fall below g₀; α = ⅛ gives y = 1.25, g = −1/16.
        assert_eq!(
            armijo_step(|a| -(10.0 * a - 1.0).powi(2), -1.0, 20.0),
            Some(0.125)
        );
        // A rise must be a fraction 10⁻⁴ of the prediction: g = g₀ + 0.5·10⁻⁴·α·slope falls
        // short at every α; at 2·10⁻⁴ it is accepted at once.
        assert_eq!(armijo_step(|a| 0.5e-4 * a * 8.0, 0.0, 8.0), None);
        assert_eq!(armijo_step(|a| 2e-4 * a * 8.0, 0.0, 8.0), Some(1.0));
        // No predicted rise (slope ≤ 0): not falling is enough.
        assert_eq!(armijo_step(|_| 3.0, 3.0, -1.0), Some(1.0));
        // A function that rises only very near 0 is found after many halvings (2⁻³⁷ < 10⁻¹¹);
        // one that never rises gives no step.
        let tiny = armijo_step(|a| if a < 1e-11 { 1.0 } else { -1.0 }, 0.0, 0.0);
        assert_eq!(tiny, Some(0.5f64.powi(37)));
        assert_eq!(armijo_step(|a| -a, 0.0, 1.0), None);
    }

    #[test]
    fn the_jacobian_sums_the_columns_strictly_inside_the_bounds() {
        let z = DVector::from_vec(vec![0.5, 0.0, 2.0]);
        // In [0, 1] only sample 0 is free (sample 1 sits on the lower bound, sample 2 above).
        let j = generalised_jacobian(&a(), &z, &[0.0; 3], &[1.0; 3]);
        assert_eq!(j, DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]));
        // Without an upper bound sample 2 is free too: (1, 0)(1, 0)ᵀ + (1, 1)(1, 1)ᵀ.
        let j = generalised_jacobian(&a(), &z, &[0.0; 3], &[f64::INFINITY; 3]);
        assert_eq!(j, DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 1.0]));
        // On the upper bound is not free either; a box that no sample reaches frees nothing.
        let j = generalised_jacobian(&a(), &z, &[-1.0; 3], &[2.0; 3]);
        assert_eq!(j, DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]));
        assert_eq!(
            generalised_jacobian(&a(), &z, &[3.0; 3], &[4.0; 3]),
            DMatrix::zeros(2, 2)
        );
    }
}
