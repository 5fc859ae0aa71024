//! Targets of extreme magnitude, solved in the normal range of f64.
//!
//! The solvers sum squares: a target of 1e200 overflows ‖t‖² (1e400 > f64::MAX) and one of
//! 1e-300 underflows it to 0, so either would "converge" at step 0. But the problem is
//! homogeneous under a joint scaling: S satisfies A·S = t inside the constraint C exactly when
//! S/s satisfies A·(S/s) = t/s inside C/s (bounds and slope limits divided by s,
//! [`crate::core::solve::constraint::Constraint::scaled`]), with the tolerance's absolute part
//! divided by s too. With s a power of two every division is exact, so the scaled problem is the
//! same problem, bit for bit. A target whose largest |component| lies outside [2⁻¹⁰⁰, 2¹⁰⁰] is
//! therefore solved as t/s with s = 2^⌊log₂ max|tᵢ|⌋; the spectrum is multiplied back by s, and
//! its colour, residual and status are recomputed from that spectrum against the original target.
//! A spectrum that overflows f64 when multiplied back is refused ([`Error::Unrepresentable`]).
//!
//! **Beyond the bounds' reach.** Scaling divides finite bounds by s too: a target of 1e300 under
//! `box:0,1` becomes one of ~1 under a box of width 1e-300, where the linear programmes and bounded
//! least squares lose their footing (the envelope called it "on the edge", `reconstruct` gave the
//! cycle's iterate with no nearest reachable spectrum, where 1e10 gave `infeasible` with it). Under
//! bounds lo ≤ S ≤ hi every colour has |c_j| = |Σᵢ a_ji·Sᵢ| ≤ Σᵢ |a_ji|·m with m = max(|lo|, |hi|),
//! so its norm is at most R = ‖(Σᵢ |a_ji|·m)_j‖, and a target with ‖t‖ > R is at least ‖t‖ − R away
//! from every reachable colour ([`System::beyond_reach`]: a proof that needs no solve, at any
//! scale). Such a target is solved as its own direction brought to 2¹⁰·R ([`solve_beyond_reach`]),
//! where the same solvers decide it as they decide 1e10: the nearest reachable colour of a far
//! point of a polytope is the one nearest its direction from far enough (the projection of ρ·d is
//! the same for every ρ beyond some ρ₀), and the record's colour, residual and distances are then
//! recomputed against the target as given.

use crate::core::error::{Error, Result};
use crate::core::solve::outcome::Solution;
use crate::core::solve::settings::SolverSettings;
use crate::core::solve::system::{Reachability, System};
use crate::core::spectra::space::{Achieved, Target};

/// Targets whose largest |component| is within 2^±this are solved as they are.
pub const NORMAL_EXPONENT: i32 = 100;

/// 2^−NORMAL_EXPONENT and 2^(NORMAL_EXPONENT + 1): the range of max |tᵢ| solved as it is.
const NORMAL_LOW: f64 = 1.0 / (1u128 << NORMAL_EXPONENT) as f64;
const NORMAL_HIGH: f64 = (1u128 << (NORMAL_EXPONENT + 1)) as f64;

/// The power of two s that brings `target` into the normal range, or `None` when it is in range
/// already (or black, or not finite: those are the callers' errors to report).
pub fn scale_of(target: &Target) -> Option<f64> {
    let m = max_abs(&target.0);
    // (`max` skips a NaN, so the components are checked one by one.)
    if m == 0.0 || target.0.iter().any(|v| !v.is_finite()) {
        return None;
    }
    // The common case without a logarithm: ⌊log₂ m⌋ ∈ [−100, 100] ⇔ 2⁻¹⁰⁰ ≤ m < 2¹⁰¹ (both
    // bounds powers of two, so exact).
    if (NORMAL_LOW..NORMAL_HIGH).contains(&m) {
        return None;
    }
    let e = m.log2().floor() as i32;
    // A subnormal target (below 2⁻¹⁰²²) is divided by the smallest normal power of two instead
    // of its own: 2^e would underflow `powi` to 0 there, and the quotient is in range anyway.
    (e.abs() > NORMAL_EXPONENT).then(|| 2f64.powi(e.max(f64::MIN_EXP - 1)))
}

/// max |vᵢ|.
pub fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// `target` / s.
pub fn scaled_target(target: &Target, s: f64) -> Target {
    Target(target.0.iter().map(|v| v / s).collect())
}

/// The solver settings for the scaled problem: the absolute tolerance divided by s (the relative
/// one is scale-free).
pub fn scaled_settings(settings: &SolverSettings, s: f64) -> SolverSettings {
    let mut out = *settings;
    out.tolerance.abs = settings.tolerance.abs.map(|a| a / s);
    out
}

impl System {
    /// R, the largest norm of a colour the bounds reach can have (module doc); `None` for chains
    /// that are not bounds only and for unbounded bounds.
    pub fn bounds_reach(&self) -> Option<f64> {
        let (lo, hi) = self.constraint.bounds()?;
        let m = lo.abs().max(hi.abs());
        m.is_finite().then(|| {
            crate::core::spectra::space::euclidean(
                self.response.values.iter().map(|row| {
                    row.iter().map(|a| a.abs()).sum::<f64>() * m * self.grid().step_nm()
                }),
            )
        })
    }

    /// A lower bound on the distance from `target` to every colour the bounds reach, ‖t‖ − R,
    /// when it proves the target unreachable (exceeds `threshold`, and R itself, so that only a
    /// target well beyond the reach is taken); `None` otherwise ([`System::bounds_reach`]).
    pub fn beyond_reach(&self, target: &Target, threshold: f64) -> Option<f64> {
        let reach = self.bounds_reach()?;
        let bound = target.norm() - reach;
        (bound > threshold && bound > reach).then_some(bound)
    }

    /// The same system for spectra divided by s: the constraint divided by s, curves unchanged.
    pub fn scaled(&self, s: f64) -> System {
        System {
            constraint: self.constraint.scaled(1.0 / s),
            ..self.clone()
        }
    }
}

/// Takes a solution of the problem scaled by 1/s back to `target`: the spectrum (and the
/// reachability's colours and spectrum) multiplied by s, the colour and residual recomputed with
/// `system`'s curves, and `converged` kept only when the recomputed residual holds.
pub fn unscale(
    mut solution: Solution,
    s: f64,
    target: &Target,
    system: &System,
    threshold: f64,
) -> Result<Solution> {
    solution.values.iter_mut().for_each(|v| *v *= s);
    if solution.values.iter().any(|v| !v.is_finite()) {
        return Err(Error::Unrepresentable {
            magnitude: max_abs(&target.0),
        });
    }
    let achieved = Achieved(system.response.response(&solution.values));
    let residual = target.distance(&achieved);
    if !residual.is_finite() {
        return Err(Error::Unrepresentable {
            magnitude: max_abs(&target.0),
        });
    }
    solution.status = solution.status.checked(residual, threshold);
    solution.reachability = solution.reachability.map(|r| Reachability {
        nearest: r.nearest.iter().map(|v| v * s).collect(),
        distance: r.distance * s,
        distance_lower_bound: r.distance_lower_bound * s,
        spectrum: r.spectrum.iter().map(|v| v * s).collect(),
    });
    Ok(Solution {
        target: target.clone(),
        achieved,
        residual,
        threshold,
        ..solution
    })
}

/// A target of extreme magnitude beyond the bounds' reach (module doc), solved by `solve` as its
/// direction at 2¹⁰·R: `infeasible`, with the nearest reachable spectrum where `solve` gives it
/// (the fallback), its colour, residual and distances against `target` itself. `None` when the
/// target is not so far ([`System::beyond_reach`]).
pub fn solve_beyond_reach(
    system: &System,
    target: &Target,
    settings: &SolverSettings,
    solve: impl Fn(&Target) -> Result<Solution>,
) -> Option<Result<Solution>> {
    let threshold = settings.tolerance.threshold(target.norm());
    let bound = system.beyond_reach(target, threshold)?;
    // (R from the curves: ‖t‖ − bound would lose it to rounding at 1e300.)
    let reach = system.bounds_reach()?;
    let f = 1024.0 * reach / target.norm();
    let near = Target(target.0.iter().map(|v| v * f).collect());
    Some(solve(&near).map(|s| {
        let achieved = Achieved(system.response.response(&s.values));
        let residual = target.distance(&achieved);
        // The direction's nearest reachable colour, its distance from the target as given.
        let reachability = s.reachability.map(|r| Reachability {
            distance: target.distance(&Achieved(r.nearest.clone())),
            distance_lower_bound: bound,
            nearest: r.nearest,
            spectrum: r.spectrum,
        });
        Solution {
            target: target.clone(),
            achieved,
            residual,
            threshold,
            status: crate::core::solve::outcome::Status::Infeasible,
            reachability,
            ..s
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_target_beyond_two_to_the_hundred_is_scaled() {
        let of = |m: f64| scale_of(&Target(vec![0.25 * m, -m, 0.0]));
        // The largest |component| decides; 2^±100 itself is in range.
        assert_eq!(of(2f64.powi(100)), None);
        assert_eq!(of(2f64.powi(-100)), None);
        assert_eq!(of(1.5 * 2f64.powi(100)), None);
        // Just beyond: s = 2^⌊log₂ max|tᵢ|⌋, so t/s has its largest component in [1, 2).
        assert_eq!(of(2f64.powi(101)), Some(2f64.powi(101)));
        assert_eq!(of(0.75 * 2f64.powi(-100)), Some(2f64.powi(-101)));
        assert_eq!(of(1e300), Some(2f64.powi(996)));
        // Black and non-finite targets are the callers' to refuse.
        assert_eq!(of(0.0), None);
        assert_eq!(scale_of(&Target(vec![f64::NAN, 1e300])), None);
        assert_eq!(scale_of(&Target(vec![f64::INFINITY])), None);
    }

    #[test]
    fn the_absolute_tolerance_is_divided_by_the_scale() {
        let mut settings = SolverSettings::default();
        settings.tolerance.abs = Some(3.0);
        let scaled = scaled_settings(&settings, 0.25);
        assert_eq!(scaled.tolerance.abs, Some(12.0));
        assert_eq!(scaled.tolerance.rel, settings.tolerance.rel);
        assert_eq!(scaled.max_steps, settings.max_steps);
        settings.tolerance.abs = None;
        assert_eq!(scaled_settings(&settings, 0.25).tolerance.abs, None);
    }
}
