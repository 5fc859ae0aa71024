//! Burns 2020: the smoothest reflectance of a colour, "smoothest" meaning the least sum of squared
//! slopes of the log reflectance, found by Newton's method on the Lagrange (KKT) conditions. LLSS
//! keeps ρ > 0 through ρ = e^z; ILLSS also keeps ρ ≤ 1 by fixing samples that exceed 1 at 1 and
//! solving again.
//!
//! S. A. Burns, "Numerical methods for smoothest reflectance reconstruction", Color Research &
//! Application 45(1):8–21, 2020. doi:10.1002/col.22437
//!
//! **LLSS** (least log slope squared). With ρᵢ = e^{zᵢ} on the L grid samples and the frame's 3×L
//! response A (Δλ folded in), it solves
//!
//!   minimise  Σᵢ (z_{i+1} − zᵢ)² = zᵀDz   subject to  A·e^z = t,
//!
//! D = ΔᵀΔ (tridiagonal: 1, 2, …, 2, 1 on the diagonal, −1 beside it). The Lagrangian
//! zᵀDz + μᵀ(A·e^z − t) is stationary where F(z, μ) = 0,
//!
//! ```text
//!   F = [ g ]  =  [ 2Dz + e^z ∘ Aᵀμ ]
//!       [ r ]     [ A·e^z − t       ],
//! ```
//!
//! and each Newton step solves the (L+3)×(L+3) system J·(Δz, Δμ) = −F,
//!
//! ```text
//!   [ 2D + diag(e^z ∘ Aᵀμ)   diag(e^z)·Aᵀ ] [ Δz ]      [ 2Dz + e^z ∘ Aᵀμ ]
//!   [ A·diag(e^z)            0            ] [ Δμ ]  = − [ A·e^z − t       ],
//! ```
//!
//! from z = 0, μ = 0 (ρ ≡ 1). The first step's J depends on A alone, so its inverse is computed
//! once per frame; later steps use block elimination of J's tridiagonal-plus-border structure in
//! O(L) (`structured_step`, checked against J), and a dense LU where that elimination is unsafe.
//! A step is halved (up to 30 times) until it is finite, keeps |zᵢ| ≤ 50 and lowers ‖F‖² by the
//! Armijo margin (the Newton direction always descends ‖F‖², so this only damps, never redirects);
//! when no halving works the iteration stops where it is, unconverged.
//!
//! **ILLSS** (iterative LLSS, 0 < ρ ≤ 1), as we read the paper (its text was not re-checked when
//! this was written): solve LLSS; if some ρᵢ > 1, fix those samples at ρᵢ = 1 (zᵢ = 0: they leave
//! the unknowns and their rows of F, and stay in the slope sum as constants) and solve again,
//! adding samples until none exceeds 1. Samples once fixed are never released: a greedy active
//! set, not a certified minimiser of the bounded problem. A run stopped short returns its iterate
//! clipped to ρ ≤ 1 (unconverged), so ILLSS never answers outside (0, 1]. Each re-solve starts from the previous z
//! and μ (the fixed samples set to 0) rather than from ρ ≡ 1, which saves steps; our choice.
//!
//! Stopping: converged when ‖r‖ ≤ [`Accuracy::threshold`] and the stationarity of the free samples
//! meets the same relative tolerance, ‖g‖ ≤ tol · max(1, ‖2Dz‖ + ‖e^z ∘ Aᵀμ‖). One iteration is
//! one Newton step; the cap counts all steps (for ILLSS, over all its solves).
//!
//! Assumes: ρ > 0 (LLSS, unbounded above) or 0 < ρ ≤ 1 (ILLSS); any illuminant and observer, through
//! the frame's A; a uniform grid (the slope is a difference of neighbours, so the weighting is per
//! sample, not per nm). Failure mode: a target outside the open cone {A·ρ : ρ > 0} has no LLSS
//! solution — black, anything of non-positive luminance, colours beyond the spectrum locus — and
//! one outside {A·ρ : 0 < ρ ≤ 1} (e.g. brighter than white) has no ILLSS solution; either gives
//! the last finite iterate with `converged = false`. A target of non-positive luminance Y is never
//! reported converged, even when the iterate (ρ ≡ e^{−33} for black) meets the absolute floor.

use super::linear::check_target;
use super::{Accuracy, Frame, Recover, Recovery};
use crate::core::error::{Error, Result};
use crate::core::spectra::space::Target;
use nalgebra::{DMatrix, DVector};

type Vector = DVector<f64>;

/// The largest |zᵢ| a trial step may reach before it counts as blowing up (e^50 ≈ 5·10²¹).
const Z_LIMIT: f64 = 50.0;
/// Halvings of a Newton step tried before the iteration gives up.
const HALVINGS: usize = 30;
/// The Armijo margin on ‖F‖².
const ARMIJO: f64 = 1e-4;
/// How far above 1 an ILLSS sample may be before it is fixed at 1.
const BOUND_SLACK: f64 = 1e-12;

/// What both methods share: the response, the luminance row and the accuracy.
#[derive(Debug, Clone)]
struct Newton {
    /// The 3×L response A.
    a: DMatrix<f64>,
    /// Y of a target is `luminance · t` (Y > 0 is necessary for ρ > 0 to reach it).
    luminance: [f64; 3],
    accuracy: Accuracy,
    /// The last three columns of J⁻¹ at the start (z = 0, μ = 0, every sample free). There
    /// F = (0, A·1 − t), so the first step of every target is −first·(A·1 − t): J there depends
    /// on A alone, and its tridiagonal block 2D is singular, which the structured step cannot take.
    first: DMatrix<f64>,
}

/// The KKT residual at one iterate, with the scale its stationarity is measured against.
struct Residual {
    /// F = (g, r); gᵢ = 0 for fixed samples.
    f: Vector,
    /// ‖2Dz‖ + ‖e^z ∘ Aᵀμ‖ over the free samples.
    scale: f64,
}

/// 2Dz, the gradient of Σᵢ (z_{i+1} − zᵢ)².
fn slope_gradient(z: &Vector) -> Vector {
    let l = z.len();
    DVector::from_fn(l, |i, _| {
        let left = if i > 0 { z[i] - z[i - 1] } else { 0.0 };
        let right = if i + 1 < l { z[i] - z[i + 1] } else { 0.0 };
        2.0 * (left + right)
    })
}

impl Newton {
    fn new(frame: &Frame, accuracy: Accuracy) -> Result<Self> {
        let rows = frame.response_rows();
        let l = frame.samples();
        if rows.len() != 3 || l < 2 {
            return Err(Error::BadArgument(format!(
                "Burns 2020 needs 3 channels and at least 2 samples, got {} and {l}",
                rows.len()
            )));
        }
        let y = |c: usize| {
            let mut t = vec![0.0; 3];
            t[c] = 1.0;
            frame.xyz_of_target(&Target(t)).0[1]
        };
        let mut newton = Self {
            a: DMatrix::from_fn(3, l, |c, i| rows[c][i]),
            luminance: [y(0), y(1), y(2)],
            accuracy,
            first: DMatrix::zeros(l + 3, 3),
        };
        let j0 = newton.jacobian(&DVector::zeros(l), &DVector::zeros(3), &vec![true; l]);
        let inverse = j0.lu().try_inverse().ok_or_else(|| {
            Error::BadArgument(
                "Burns 2020: the response spans too few colours (J is singular at ρ ≡ 1)".into(),
            )
        })?;
        newton.first = inverse.columns(l, 3).into_owned();
        Ok(newton)
    }

    /// The first Newton step from z = 0, μ = 0 with every sample free, where F = (0, r).
    fn first_step(&self, z: &Vector, mu: &Vector, free: &[bool], f: &Vector) -> Option<Vector> {
        let at_start =
            z.iter().all(|v| *v == 0.0) && mu.iter().all(|v| *v == 0.0) && free.iter().all(|x| *x);
        at_start.then(|| -(&self.first * f.rows(self.samples(), 3)))
    }

    fn samples(&self) -> usize {
        self.a.ncols()
    }

    /// F(z, μ) with the rows of fixed samples zeroed (module doc).
    fn residual(&self, t: &Vector, z: &Vector, mu: &Vector, free: &[bool]) -> Residual {
        let l = self.samples();
        let rho = z.map(f64::exp);
        let pull = rho.component_mul(&self.a.tr_mul(mu));
        let slope = slope_gradient(z);
        let mut f = DVector::zeros(l + 3);
        let (mut slope_sq, mut pull_sq) = (0.0, 0.0);
        for i in (0..l).filter(|&i| free[i]) {
            f[i] = slope[i] + pull[i];
            slope_sq += slope[i] * slope[i];
            pull_sq += pull[i] * pull[i];
        }
        f.rows_mut(l, 3).copy_from(&(&self.a * &rho - t));
        Residual {
            f,
            scale: slope_sq.sqrt() + pull_sq.sqrt(),
        }
    }

    /// ∂F/∂(z, μ); a fixed sample's row is the identity's and its column is zero elsewhere, so its
    /// Δzᵢ = 0 and it drops out of the system.
    fn jacobian(&self, z: &Vector, mu: &Vector, free: &[bool]) -> DMatrix<f64> {
        let l = self.samples();
        let rho = z.map(f64::exp);
        let atmu = self.a.tr_mul(mu);
        let mut j = DMatrix::zeros(l + 3, l + 3);
        for i in 0..l {
            if !free[i] {
                j[(i, i)] = 1.0;
                continue;
            }
            let mut diagonal = rho[i] * atmu[i];
            for k in [i.wrapping_sub(1), i + 1].into_iter().filter(|&k| k < l) {
                diagonal += 2.0;
                if free[k] {
                    j[(i, k)] = -2.0;
                }
            }
            j[(i, i)] = diagonal;
            for c in 0..3 {
                j[(i, l + c)] = rho[i] * self.a[(c, i)];
                j[(l + c, i)] = rho[i] * self.a[(c, i)];
            }
        }
        j
    }

    /// The Newton step s with J·s = −F, by the structure of J: its free-sample block H is
    /// tridiagonal (2D + diag(e^z ∘ Aᵀμ)) and is bordered by the three columns B = diag(e^z)·Aᵀ,
    /// so block elimination costs O(L) instead of the dense LU's O(L³):
    ///
    ///   H·u = −g,  H·X = B  (the Thomas algorithm, four right-hand sides),
    ///   (Bᵀ·X)·Δμ = Bᵀ·u + r,   Δz = u − X·Δμ.
    ///
    /// H may be singular or indefinite (at μ = 0 it is 2D, whose null space is the constants), and
    /// the elimination does not pivot, so the step is checked against J itself: `None` (a tiny
    /// pivot, a singular 3×3, or ‖J·s + F‖ > 10⁻⁹·‖F‖) sends the caller to the dense LU.
    fn structured_step(
        &self,
        z: &Vector,
        mu: &Vector,
        free: &[bool],
        f: &Vector,
    ) -> Option<Vector> {
        let l = self.samples();
        let rho = z.map(f64::exp);
        let atmu = self.a.tr_mul(mu);
        // H's diagonal and off-diagonal (fixed samples: a row of the identity, no coupling).
        let mut d = vec![1.0; l];
        let mut e = vec![0.0; l - 1];
        for i in (0..l).filter(|&i| free[i]) {
            let neighbours = usize::from(i > 0) + usize::from(i + 1 < l);
            d[i] = rho[i] * atmu[i] + 2.0 * neighbours as f64;
        }
        for i in 0..l - 1 {
            if free[i] && free[i + 1] {
                e[i] = -2.0;
            }
        }
        let b = |i: usize, c: usize| {
            if free[i] {
                rho[i] * self.a[(c, i)]
            } else {
                0.0
            }
        };
        // Elimination without pivoting: pᵢ = dᵢ − eᵢ₋₁² / pᵢ₋₁.
        let scale = d.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let mut p = vec![0.0; l];
        for i in 0..l {
            p[i] = d[i]
                - if i > 0 {
                    e[i - 1] * e[i - 1] / p[i - 1]
                } else {
                    0.0
                };
            if !(p[i].is_finite() && p[i].abs() > 1e-12 * scale) {
                return None;
            }
        }
        let solve = |mut x: Vec<f64>| {
            for i in 1..l {
                x[i] -= e[i - 1] / p[i - 1] * x[i - 1];
            }
            x[l - 1] /= p[l - 1];
            for i in (0..l - 1).rev() {
                x[i] = (x[i] - e[i] * x[i + 1]) / p[i];
            }
            x
        };
        let u = solve((0..l).map(|i| -f[i]).collect());
        let x: Vec<Vec<f64>> = (0..3)
            .map(|c| solve((0..l).map(|i| b(i, c)).collect()))
            .collect();
        let schur = nalgebra::Matrix3::from_fn(|c, k| (0..l).map(|i| b(i, c) * x[k][i]).sum());
        let rhs = nalgebra::Vector3::from_fn(|c, _| {
            (0..l).map(|i| b(i, c) * u[i]).sum::<f64>() + f[l + c]
        });
        let dmu = schur.lu().solve(&rhs)?;
        let dz: Vec<f64> = (0..l)
            .map(|i| u[i] - (0..3).map(|k| x[k][i] * dmu[k]).sum::<f64>())
            .collect();
        // The check: ‖J·s + F‖ from the structure, row by row.
        let mut miss = 0.0;
        for i in 0..l {
            let mut row = d[i] * dz[i] + (0..3).map(|c| b(i, c) * dmu[c]).sum::<f64>();
            if i > 0 {
                row += e[i - 1] * dz[i - 1];
            }
            if i + 1 < l {
                row += e[i] * dz[i + 1];
            }
            miss += (row + f[i]).powi(2);
        }
        for c in 0..3 {
            miss += ((0..l).map(|i| b(i, c) * dz[i]).sum::<f64>() + f[l + c]).powi(2);
        }
        // (NaN fails the test too.)
        let close = miss.sqrt() <= 1e-9 * f.norm();
        if !close {
            return None;
        }
        Some(DVector::from_iterator(
            l + 3,
            dz.into_iter().chain(dmu.iter().copied()),
        ))
    }

    /// Whether an iterate meets the accuracy (module doc).
    fn met(&self, res: &Residual, threshold: f64) -> bool {
        let l = self.samples();
        res.f.rows(l, 3).norm() <= threshold
            && res.f.rows(0, l).norm() <= self.accuracy.rel_tolerance * res.scale.max(1.0)
    }

    /// Damped Newton from (z, μ) for at most `budget` steps, leaving z and μ at the last iterate:
    /// (steps taken, whether the accuracy was met).
    fn solve(
        &self,
        target: &Target,
        z: &mut Vector,
        mu: &mut Vector,
        free: &[bool],
        budget: usize,
    ) -> (usize, bool) {
        let (l, threshold) = (self.samples(), self.accuracy.threshold(target));
        let t = &DVector::from_column_slice(&target.0);
        let mut res = self.residual(t, z, mu, free);
        let mut steps = 0;
        loop {
            if self.met(&res, threshold) {
                return (steps, true);
            }
            if steps >= budget {
                break;
            }
            let step = self
                .first_step(z, mu, free, &res.f)
                .or_else(|| self.structured_step(z, mu, free, &res.f))
                .or_else(|| self.jacobian(z, mu, free).lu().solve(&(-&res.f)));
            let Some(step) = step else {
                break;
            };
            let merit = res.f.norm_squared();
            let mut alpha = 1.0;
            let mut accepted = None;
            for _ in 0..HALVINGS {
                let zt = &*z + step.rows(0, l) * alpha;
                let mt = &*mu + step.rows(l, 3) * alpha;
                let sane = zt.iter().all(|v| v.is_finite() && v.abs() <= Z_LIMIT)
                    && mt.iter().all(|v| v.is_finite());
                if sane {
                    let rt = self.residual(t, &zt, &mt, free);
                    if rt.f.norm_squared() <= (1.0 - ARMIJO * alpha) * merit {
                        accepted = Some((zt, mt, rt));
                        break;
                    }
                }
                alpha *= 0.5;
            }
            let Some((zt, mt, rt)) = accepted else {
                break;
            };
            (*z, *mu, res) = (zt, mt, rt);
            steps += 1;
        }
        (steps, false)
    }

    /// Whether the target has positive luminance (else no ρ > 0 reaches it).
    fn luminous(&self, target: &Target) -> bool {
        (0..3).map(|c| self.luminance[c] * target.0[c]).sum::<f64>() > 0.0
    }

    /// ρ = e^z as the recovery.
    fn recovery(z: &Vector, iterations: usize, converged: bool) -> Recovery {
        Recovery {
            values: z.iter().map(|v| v.exp()).collect(),
            iterations,
            converged,
        }
    }
}

/// Burns' LLSS: the smoothest positive reflectance, unbounded above (module doc).
#[derive(Debug, Clone)]
pub struct Llss(Newton);

/// Burns' ILLSS: the smoothest reflectance in (0, 1] by fixing samples at 1 (module doc).
#[derive(Debug, Clone)]
pub struct Illss(Newton);

impl Llss {
    /// LLSS in `frame` with `accuracy` (errors: a frame without 3 channels or 2 samples).
    pub fn new(frame: &Frame, accuracy: Accuracy) -> Result<Self> {
        Ok(Self(Newton::new(frame, accuracy)?))
    }
}

impl Illss {
    /// ILLSS in `frame` with `accuracy` (errors: as [`Llss::new`]).
    pub fn new(frame: &Frame, accuracy: Accuracy) -> Result<Self> {
        Ok(Self(Newton::new(frame, accuracy)?))
    }
}

impl Recover for Llss {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        let n = &self.0;
        let (mut z, mut mu) = (DVector::zeros(n.samples()), DVector::zeros(3));
        let free = vec![true; n.samples()];
        let (steps, met) = n.solve(target, &mut z, &mut mu, &free, n.accuracy.max_iterations);
        Ok(Newton::recovery(&z, steps, met && n.luminous(target)))
    }
}

impl Recover for Illss {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        let n = &self.0;
        let (mut z, mut mu) = (DVector::zeros(n.samples()), DVector::zeros(3));
        let mut free = vec![true; n.samples()];
        let mut steps = 0;
        // Each pass fixes at least one more sample, so there are at most L + 1 passes.
        loop {
            let budget = n.accuracy.max_iterations - steps;
            let (taken, met) = n.solve(target, &mut z, &mut mu, &free, budget);
            steps += taken;
            if !met {
                // Stopped short (cap or no progress): the iterate may still exceed 1 where no
                // pass has fixed it yet. The answer is not converged either way; it is returned
                // within the method's range, ρ ≤ 1, so that its promise of a reflectance holds.
                z.iter_mut().for_each(|v| *v = v.min(0.0));
                return Ok(Newton::recovery(&z, steps, false));
            }
            let over: Vec<usize> = (0..n.samples())
                .filter(|&i| free[i] && z[i].exp() > 1.0 + BOUND_SLACK)
                .collect();
            if over.is_empty() {
                return Ok(Newton::recovery(&z, steps, n.luminous(target)));
            }
            for i in over {
                free[i] = false;
                z[i] = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod tests;
