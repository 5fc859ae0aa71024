//! Bounded-variable least squares: the nearest colour a constraint can reach.
//!
//! Solves   min ½‖A·x − b‖²   subject to   lo ≤ xᵢ ≤ hi   (hi may be +∞: non-negative least squares)
//! by the active-set method of Stark & Parker, "Bounded-variable least-squares: an algorithm and
//! applications", Computational Statistics 10, 1995 — Lawson & Hanson's NNLS (1974, ch. 23) with
//! two bounds. Each variable is at its lower bound, at its upper bound, or free. At the optimum the
//! KKT conditions hold: with w = Aᵀ(b − A·x) (the negative gradient), wᵢ ≤ 0 where xᵢ = lo,
//! wᵢ ≥ 0 where xᵢ = hi, and wᵢ = 0 where xᵢ is free. The method frees the variable that most
//! violates them, solves the least-squares problem over the free variables (minimum-norm, by SVD,
//! since with N channels and L ≫ N samples it is underdetermined), and steps back to the feasible
//! box when that solution leaves it, fixing the variables that hit a bound.
//!
//! Here A is the N×L matrix of the effective response curves (times Δλ), b the target: A·x* is the
//! reachable colour nearest to the target, and ‖A·x* − b‖ is the distance from the target to the
//! set of colours the constraint allows (the cone of non-negative spectra, or the object-colour
//! solid for [0, 1]). The set is closed and convex, so that distance decides reachability.

use nalgebra::{DMatrix, DVector};

/// Where a variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bound {
    Lower,
    Upper,
    Free,
}

/// The result: the minimiser and how the method ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvls {
    /// The minimiser x* (within the bounds).
    pub x: Vec<f64>,
    /// A·x*, the nearest reachable colour.
    pub nearest: Vec<f64>,
    /// ‖A·x* − b‖.
    pub distance: f64,
    /// Outer iterations (variables freed).
    pub iterations: usize,
    /// True when the KKT conditions hold to the tolerance; false when it stopped without proving
    /// that (the iteration cap, or a degenerate step), and then `distance` is only an upper bound.
    pub optimal: bool,
}

/// Solves the bounded least-squares problem (module doc). `a` is N×L row-major (`a[c][i]`).
///
/// The columns are first scaled to unit length (x̂ᵢ = ‖Aᵢ‖·xᵢ, with the bounds scaled alike), so
/// that the optimality test weighs every wavelength alike: at the ends of the spectrum the columns
/// are tiny and nearly parallel, and unscaled they would pass the test while the colour is still off.
pub fn bvls(a: &[Vec<f64>], b: &[f64], lo: f64, hi: f64) -> Bvls {
    let n = a.len();
    let l = a.first().map_or(0, Vec::len);
    let norms: Vec<f64> = (0..l)
        .map(|i| (0..n).map(|c| a[c][i] * a[c][i]).sum::<f64>().sqrt())
        .collect();
    // A zero column adds no colour: fix its variable at the bound nearest 0.
    let scaled: Vec<Vec<f64>> = a
        .iter()
        .map(|row| {
            row.iter()
                .zip(&norms)
                .map(|(v, n)| if *n > 0.0 { v / n } else { 0.0 })
                .collect()
        })
        .collect();
    let los: Vec<f64> = norms
        .iter()
        .map(|n| {
            if *n > 0.0 {
                lo * n
            } else {
                0.0f64.clamp(lo, hi)
            }
        })
        .collect();
    let his: Vec<f64> = norms
        .iter()
        .map(|n| {
            if *n > 0.0 {
                hi * n
            } else {
                0.0f64.clamp(lo, hi)
            }
        })
        .collect();
    let mut r = bvls_bounds(&scaled, b, &los, &his, &mut |_, _| {});
    for (x, n) in r.x.iter_mut().zip(&norms) {
        // Unscaling may land an ulp outside the box: clamp it back.
        *x = if *n > 0.0 {
            (*x / n).clamp(lo, hi)
        } else {
            0.0f64.clamp(lo, hi)
        };
    }
    r
}

/// The active-set method with a bound pair per variable (`lo[i] ≤ x[i] ≤ hi[i]`).
///
/// `observe` sees x and every variable's state after each inner step, so that the tests can hold
/// the method to its invariants, which its result alone cannot show (a wrong step is corrected
/// by later ones): x stays in the box, ½‖A·x − b‖² never rises, and no free variable sits on a
/// bound (the step fixes every variable it leaves there).
fn bvls_bounds(
    a: &[Vec<f64>],
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
    observe: &mut impl FnMut(&DVector<f64>, &[Bound]),
) -> Bvls {
    let n = a.len();
    let l = a.first().map_or(0, Vec::len);
    let am = DMatrix::from_fn(n, l, |c, i| a[c][i]);
    let bv = DVector::from_column_slice(b);
    // w = Aᵀ(b − A·x) is computed with rounding of about ε·‖A‖·‖b‖; a KKT violation must stand
    // out of that. (A looser test stops early when the solution needs large amplitudes.)
    let tol = 1e-14 * am.norm() * bv.norm().max(f64::MIN_POSITIVE);
    // Every variable starts at a bound (the lower one where it is finite), so that the KKT test
    // below sees all of them; a variable with neither bound finite has no bound to start at and
    // is never limited, so it is fixed at 0 and then freed by the test like any other.
    let mut x = DVector::from_fn(l, |i, _| start_value(lo[i], hi[i]));
    let mut state: Vec<Bound> = (0..l)
        .map(|i| {
            if hi[i].is_finite() && !lo[i].is_finite() {
                Bound::Upper
            } else {
                Bound::Lower
            }
        })
        .collect();
    // For an unbounded variable "Lower" means "at 0, free to move either way".
    let unbounded: Vec<bool> = (0..l)
        .map(|i| !lo[i].is_finite() && !hi[i].is_finite())
        .collect();
    let max_outer = 3 * l + 10;
    let mut iterations = 0;
    let mut optimal = false;
    // A variable freed and at once sent back to its bound must not be picked again in the same
    // round, or the method cycles (Stark & Parker's safeguard).
    let mut just_failed: Option<usize> = None;
    while iterations < max_outer {
        let w = am.transpose() * (&bv - &am * &x);
        let violation = |i: usize| violation(state[i], unbounded[i], w[i], tol);
        let Some(j) = most_violating(l, violation, just_failed) else {
            // Optimal only if nothing violates the KKT conditions — not even the variable that
            // was just sent back (then the method is stuck, and says so).
            optimal = just_failed.and_then(violation).is_none();
            break;
        };
        iterations += 1;
        state[j] = Bound::Free;
        just_failed = None;
        // Inner loop: least squares over the free variables, stepping back into the box.
        for _ in 0..=l {
            let free: Vec<usize> = (0..l).filter(|&i| state[i] == Bound::Free).collect();
            if free.is_empty() {
                break;
            }
            let fixed_part =
                &am * x.map_with_location(|i, _, v| if state[i] == Bound::Free { 0.0 } else { v });
            let rhs = &bv - fixed_part;
            let af = DMatrix::from_fn(n, free.len(), |c, k| am[(c, free[k])]);
            let z = match af
                .clone()
                .svd(true, true)
                .solve(&rhs, 1e-15 * af.norm().max(f64::MIN_POSITIVE))
            {
                Ok(z) => z,
                Err(_) => break,
            };
            if free
                .iter()
                .enumerate()
                .all(|(k, &i)| strictly_inside(z[k], lo[i], hi[i]))
            {
                for (k, &i) in free.iter().enumerate() {
                    x[i] = z[k];
                }
                observe(&x, &state);
                break;
            }
            // Step from x toward z as far as the box allows; the variable that limits the step
            // (the blocking one) is fixed at its bound exactly, whatever rounding left.
            let (alpha, blocking) = longest_step(&free, &x, &z, lo, hi);
            for (k, &i) in free.iter().enumerate() {
                x[i] += alpha * (z[k] - x[i]);
            }
            // Fix the blocking variable, and any other that is at a bound to rounding.
            let mut moved = false;
            for &i in &free {
                let (lo, hi) = (lo[i], hi[i]);
                let near = |b: f64| {
                    (x[i] - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(x[i].abs()).max(1.0)
                };
                let side = match blocking {
                    Some((b, side)) if b == i => Some(side),
                    _ if lo.is_finite() && near(lo) => Some(Bound::Lower),
                    _ if hi.is_finite() && near(hi) => Some(Bound::Upper),
                    _ => None,
                };
                match side {
                    Some(Bound::Lower) => {
                        x[i] = lo;
                        state[i] = Bound::Lower;
                        moved = true;
                    }
                    Some(Bound::Upper) => {
                        x[i] = hi;
                        state[i] = Bound::Upper;
                        moved = true;
                    }
                    _ => {}
                }
            }
            observe(&x, &state);
            if state[j] != Bound::Free {
                just_failed = Some(j);
            }
            if !moved {
                break;
            }
        }
    }
    let nearest = &am * &x;
    let distance = (&nearest - &bv).norm();
    Bvls {
        x: x.iter().copied().collect(),
        nearest: nearest.iter().copied().collect(),
        distance,
        iterations,
        optimal,
    }
}

/// Where a variable starts: at its lower bound where that is finite, else at its upper bound,
/// else (unbounded) at 0.
fn start_value(lo: f64, hi: f64) -> f64 {
    if lo.is_finite() {
        lo
    } else if hi.is_finite() {
        hi
    } else {
        0.0
    }
}

/// How far a variable violates its KKT condition (module doc), if it does: wᵢ above the
/// tolerance at a lower bound, below −tolerance at an upper bound, |wᵢ| above it for an unbounded
/// variable held at 0. `None` for a free variable, or one whose condition holds to the tolerance
/// (a w of exactly ±tol holds).
fn violation(state: Bound, unbounded: bool, w: f64, tol: f64) -> Option<f64> {
    match state {
        Bound::Lower if unbounded && w.abs() > tol => Some(w.abs()),
        Bound::Lower if w > tol => Some(w),
        Bound::Upper if w < -tol => Some(-w),
        _ => None,
    }
}

/// The variable to free next: of the `l` variables, the one with the largest `violation`, except
/// `skip` (the variable just sent back, which must wait a round: Stark & Parker's guard against
/// cycling). Of equal violations the last. `None` when no other variable violates its condition.
fn most_violating(
    l: usize,
    violation: impl Fn(usize) -> Option<f64>,
    skip: Option<usize>,
) -> Option<usize> {
    (0..l)
        .filter(|&i| Some(i) != skip)
        .filter_map(|i| violation(i).map(|v| (i, v)))
        .max_by(|p, q| p.1.total_cmp(&q.1))
        .map(|(i, _)| i)
}

/// lo < v < hi: a least-squares value that the box accepts as it is (one on a bound is fixed there
/// by the step instead).
fn strictly_inside(v: f64, lo: f64, hi: f64) -> bool {
    v > lo && v < hi
}

/// The ratio test of one inner step: the largest α in [0, 1] for which x + α·(z − x) stays in
/// the box on every free variable, and the variable that limits it, with the bound it reaches.
///
/// ```text
///     αᵢ = (xᵢ − loᵢ) / (xᵢ − zᵢ)   where zᵢ ≤ loᵢ,      αᵢ = (hiᵢ − xᵢ) / (zᵢ − xᵢ)   where zᵢ ≥ hiᵢ,
///     α = min(1, minᵢ αᵢ)
/// ```
///
/// (numerators clipped at 0 for an x an ulp outside its box, denominators at the smallest
/// positive float for a z that equals x). Of several variables limiting at the same α the first
/// (in the order of `free`) is the blocking one; a variable whose z lies on its bound limits too,
/// at α = 1. `z[k]` is the unconstrained solution for variable `free[k]`.
fn longest_step(
    free: &[usize],
    x: &DVector<f64>,
    z: &DVector<f64>,
    lo: &[f64],
    hi: &[f64],
) -> (f64, Option<(usize, Bound)>) {
    let mut alpha = 1.0f64;
    let mut blocking: Option<(usize, Bound)> = None;
    for (k, &i) in free.iter().enumerate() {
        let (xi, zi, lo, hi) = (x[i], z[k], lo[i], hi[i]);
        let limit = if zi <= lo {
            Some((
                (xi - lo).max(0.0) / (xi - zi).max(f64::MIN_POSITIVE),
                Bound::Lower,
            ))
        } else if zi >= hi {
            Some((
                (hi - xi).max(0.0) / (zi - xi).max(f64::MIN_POSITIVE),
                Bound::Upper,
            ))
        } else {
            None
        };
        if let Some((a, side)) = limit {
            if a < alpha || blocking.is_none() {
                alpha = alpha.min(a);
                blocking = Some((i, side));
            }
        }
    }
    (alpha.clamp(0.0, 1.0), blocking)
}

/// A proven lower bound on the distance from `b` to the reachable set R = {A·x : lo ≤ x ≤ hi},
/// from the nearest point `p` found: with the outward normal y = b − p,
///
/// ```text
///     d(b, R) ≥ (yᵀb − h_R(y)) / ‖y‖,   h_R(y) = max over x in the box of yᵀA·x = Σᵢ max(lo·sᵢ, hi·sᵢ),  sᵢ = yᵀAᵢ
/// ```
///
/// (the supporting half-space {z : yᵀz ≤ h_R(y)} contains R). A positive bound is a certificate
/// that b cannot be reached, independent of whether the search for `p` finished. For an unbounded
/// side (hi = ∞) a column with sᵢ > 0 makes h infinite, except that sᵢ up to 1e-12·‖y‖·‖Aᵢ‖ is
/// taken as rounding of 0 — so the bound is proven to that rounding, not exactly; against the
/// tolerances in use (≥ 1e-15 relative, 1e-6 by default) the difference does not decide a case.
/// Returns 0 when there is no certificate.
pub fn distance_lower_bound(a: &[Vec<f64>], b: &[f64], p: &[f64], lo: f64, hi: f64) -> f64 {
    let y: Vec<f64> = b.iter().zip(p).map(|(b, p)| b - p).collect();
    let ny = y.iter().map(|v| v * v).sum::<f64>().sqrt();
    if ny == 0.0 {
        return 0.0;
    }
    let l = a.first().map_or(0, Vec::len);
    let mut h = 0.0;
    for i in 0..l {
        let s: f64 = (0..a.len()).map(|c| y[c] * a[c][i]).sum();
        let na = (0..a.len()).map(|c| a[c][i] * a[c][i]).sum::<f64>().sqrt();
        let s = if s.abs() <= 1e-12 * ny * na { 0.0 } else { s };
        let term = if s > 0.0 {
            hi * s
        } else if s < 0.0 {
            lo * s
        } else {
            0.0
        };
        if !term.is_finite() {
            return 0.0;
        }
        h += term;
    }
    let yb: f64 = y.iter().zip(b).map(|(y, b)| y * b).sum();
    ((yb - h) / ny).max(0.0)
}

#[cfg(test)]
mod tests;
