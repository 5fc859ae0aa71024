//! How a solve ended: its status, where its spectrum came from, what each step did, and the
//! solution every solver returns.

use crate::core::solve::system::Reachability;
use crate::core::spectra::space::{Achieved, Target};
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// ‖t − achieved‖ ≤ the tolerance.
    Converged,
    /// The step cap was reached while still making progress.
    StepCap,
    /// Progress stopped: the best residual did not improve by the required fraction over the stall
    /// window, or at its observed rate it could not reach the tolerance within the step cap.
    Stalled,
    /// The residual grew: the run ended above its starting residual ‖t − C(S₀)‖ (the relative
    /// residual says by how much), or passed [`DIVERGENCE_LIMIT`] times it. The cycle is
    /// Gauss–Seidel on the matrix Mᵢⱼ = ∫Base_j·cᵢ dλ and diverges when M is far from diagonally
    /// dominant (e.g. the Glassner basis); the dual basis cures it
    /// ([`crate::core::spectra::basis::dual_basis`]).
    Diverged,
    /// The constraint cannot reach the target: its distance to the reachable colours exceeds the
    /// tolerance (decided exactly for bound constraints; see [`Reachability`]).
    Infeasible,
}

/// A run whose residual passes this multiple of its starting residual has diverged, whatever
/// the stall test would later say (it stops before the values overflow).
pub const DIVERGENCE_LIMIT: f64 = 1e6;

/// Where a solution's spectrum came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Finish {
    /// The solver's own last iterate (the paper's cycle, or Newton's method).
    #[default]
    Solver,
    /// The cycle stalled on a colour the bounds can reach; the spectrum is the bounded
    /// least-squares one, which reaches it (status `converged` when its recomputed residual holds).
    /// The last resort, where the least change ([`Finish::LeastChange`]) does not finish.
    ExactFallback,
    /// The cycle stalled on a colour the bounds can reach; the spectrum is the cycle's own moved
    /// as little as reaching the colour within the bounds needs
    /// ([`crate::core::solve::system::System::least_change`]), so it keeps the settings' intent
    /// (smooth under a smooth basis). Status `converged`.
    LeastChange,
    /// The colour is out of the bounds' reach (status `infeasible`); the spectrum is the nearest
    /// reachable one, by bounded least squares, instead of wherever the cycle stopped.
    NearestReachable,
}

impl Finish {
    /// True when an exact solve finished a stalled cycle (the least change, or bounded least
    /// squares as the last resort): what the status counts call "by exact fallback".
    pub fn is_exact_fallback(&self) -> bool {
        matches!(self, Self::LeastChange | Self::ExactFallback)
    }

    /// The name used in outputs: `solver`, `least_change`, `exact_fallback`, `nearest_reachable`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Solver => "solver",
            Self::LeastChange => "least_change",
            Self::ExactFallback => "exact_fallback",
            Self::NearestReachable => "nearest_reachable",
        }
    }
}

impl Status {
    /// The status a run may report once its residual has been recomputed from its spectrum: a
    /// claimed `converged` stands only when ‖t − achieved‖ ≤ τ holds (a NaN residual is no match),
    /// and is `stalled` otherwise; every other status stands as it is.
    pub fn checked(self, residual: f64, threshold: f64) -> Status {
        match self {
            Self::Converged if residual > threshold || residual.is_nan() => Self::Stalled,
            s => s,
        }
    }

    /// The name used in outputs: `converged`, `step_cap`, `stalled`, `diverged`, `infeasible`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::StepCap => "step_cap",
            Self::Stalled => "stalled",
            Self::Diverged => "diverged",
            Self::Infeasible => "infeasible",
        }
    }
}

/// What one step did.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// 1-based step number.
    pub step: usize,
    /// The channel corrected.
    pub channel: usize,
    /// The multiple of Base_channel added (before the constraint).
    pub k: f64,
    /// t − achieved after the step and the constraint.
    pub residual: Vec<f64>,
    /// ‖residual‖.
    pub residual_norm: f64,
    /// Time since the run started.
    pub elapsed: Duration,
}

/// The outcome of a run; `achieved` and `residual` are recomputed from `values`.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The spectrum, one value per grid sample.
    pub values: Vec<f64>,
    /// The colour asked for.
    pub target: Target,
    /// The colour `values` gives, recomputed.
    pub achieved: Achieved,
    /// ‖target − achieved‖.
    pub residual: f64,
    /// The bound the residual was held to.
    pub threshold: f64,
    /// Correction steps taken.
    pub steps: usize,
    /// How the run ended.
    pub status: Status,
    /// Wall time of the run.
    pub elapsed: Duration,
    /// Where it was decided: the reachable colour nearest the target and the distance to it.
    pub reachability: Option<Reachability>,
    /// Where `values` came from: the solver's own iterate or a bounded least-squares fallback.
    pub finish: Finish,
}

/// How a run ended ([`Run::conclusion`](crate::core::solve::cycle::Run::conclusion)): the spectrum it returns, its recomputed colour and
/// residual, the status, where the spectrum came from and, under bounds, the reachability.
#[derive(Debug, Clone, PartialEq)]
pub struct Conclusion {
    /// The spectrum returned.
    pub values: Vec<f64>,
    /// Its colour, recomputed.
    pub achieved: Achieved,
    /// ‖target − achieved‖.
    pub residual: f64,
    /// How the run ended.
    pub status: Status,
    /// Where `values` came from.
    pub finish: Finish,
    /// The nearest reachable colour, where it was decided.
    pub reachability: Option<Reachability>,
}

#[cfg(test)]
mod tests {
    use super::Status;

    #[test]
    fn converged_stands_only_when_the_recomputed_residual_holds() {
        let tau = 1e-6;
        assert_eq!(
            Status::Converged.checked(tau, tau),
            Status::Converged,
            "≤ τ, not < τ"
        );
        assert_eq!(Status::Converged.checked(0.0, tau), Status::Converged);
        let above = f64::from_bits(tau.to_bits() + 1);
        assert_eq!(Status::Converged.checked(above, tau), Status::Stalled);
        assert_eq!(Status::Converged.checked(f64::NAN, tau), Status::Stalled);
        assert_eq!(
            Status::Converged.checked(f64::INFINITY, tau),
            Status::Stalled
        );
        // The other statuses are the run's own account and are not upgraded by a small residual.
        for s in [
            Status::StepCap,
            Status::Stalled,
            Status::Diverged,
            Status::Infeasible,
        ] {
            assert_eq!(s.checked(0.0, tau), s);
            assert_eq!(s.checked(f64::NAN, tau), s);
        }
    }
}
