//! What a run of the cycle is held to: the tolerance, the channel order and the stopping rules.

use crate::core::error::{Error, Result};
use crate::core::names::{Choice, Named};
use serde::{Deserialize, Serialize};

/// When a colour counts as matched: ‖t − achieved‖ ≤ max(abs, rel·‖t‖), over the parts given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// An absolute bound on ‖t − achieved‖, in the units of the target.
    pub abs: Option<f64>,
    /// A bound relative to ‖t‖.
    pub rel: Option<f64>,
}

impl Default for Tolerance {
    /// Relative 1e-6: far below any visible difference (ΔE₀₀ ≈ 1e-4 for mid colours).
    fn default() -> Self {
        Self {
            abs: None,
            rel: Some(1e-6),
        }
    }
}

impl Tolerance {
    /// A tolerance from an absolute and/or a relative bound; each given one must be finite and > 0,
    /// and at least one must be given.
    pub fn new(abs: Option<f64>, rel: Option<f64>) -> Result<Self> {
        for (name, v) in [("eps", abs), ("rel-eps", rel)] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::BadTolerance { name, value: v });
                }
            }
        }
        if abs.is_none() && rel.is_none() {
            return Err(Error::BadArgument(
                "a tolerance needs an absolute or a relative bound".into(),
            ));
        }
        Ok(Self { abs, rel })
    }

    /// The bound on ‖t − achieved‖ for a target of norm `target_norm`.
    pub fn threshold(&self, target_norm: f64) -> f64 {
        let abs = self.abs.unwrap_or(0.0);
        let rel = self.rel.map_or(0.0, |r| r * target_norm);
        abs.max(rel)
    }
}

/// Which channel each step corrects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChannelOrder {
    /// 0, 1, …, N−1, 0, 1, … (the paper's R, G, B, R, G, B, …).
    #[default]
    Cyclic,
    /// The channel with the largest |t_c − C_c(S)| (greedy; ties go to the lowest channel).
    LargestResidual,
}

impl Choice for ChannelOrder {
    const KIND: &'static str = "channel order";
    const TABLE: &'static [Named<Self>] = &[
        Named {
            value: Self::Cyclic,
            name: "cyclic",
            help: "0, 1, …, N−1, 0, … (the paper's R, G, B, …)",
        },
        Named {
            value: Self::LargestResidual,
            name: "largest-residual",
            help: "the channel with the largest |error| first",
        },
    ];
}

/// How long a run may go and when it has stopped making progress.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolverSettings {
    /// When to stop as converged.
    pub tolerance: Tolerance,
    /// The most correction steps (one step corrects one channel).
    pub max_steps: usize,
    /// Which channel each step corrects.
    pub order: ChannelOrder,
    /// The stall window, in sweeps (a sweep is N steps).
    pub stall_window_sweeps: usize,
    /// The least relative decrease of the best residual over a window that counts as progress.
    pub stall_min_progress: f64,
    /// ω, the relaxation factor: each step adds ω·k·Base_c. 1 is the paper's method; 1 < ω < 2
    /// over-relaxes (successive over-relaxation), which often needs fewer steps.
    pub relaxation: f64,
    /// When the cycle stalls on a colour the bounds can reach, return the bounded least-squares
    /// spectrum that reaches it ([`Finish::ExactFallback`](crate::core::solve::outcome::Finish::ExactFallback)); when the colour is out of reach,
    /// return the nearest reachable spectrum ([`Finish::NearestReachable`](crate::core::solve::outcome::Finish::NearestReachable)). Off: the cycle's own
    /// last iterate, whatever it is (the paper's method alone, as the report measures it).
    pub fallback: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            tolerance: Tolerance::default(),
            max_steps: 100_000,
            order: ChannelOrder::Cyclic,
            stall_window_sweeps: 20,
            stall_min_progress: 1e-3,
            relaxation: 1.0,
            fallback: true,
        }
    }
}

impl SolverSettings {
    /// Errors unless the step cap is ≥ 1, the window ≥ 1 and the progress threshold in [0, 1).
    pub fn validate(&self) -> Result<()> {
        if self.max_steps == 0 {
            return Err(Error::BadArgument("max-steps must be at least 1".into()));
        }
        if self.stall_window_sweeps == 0 {
            return Err(Error::BadArgument(
                "the stall window must be at least 1 sweep".into(),
            ));
        }
        if !(self.relaxation > 0.0 && self.relaxation < 2.0) {
            return Err(Error::BadArgument(format!(
                "the relaxation factor ω = {} must be in (0, 2)",
                self.relaxation
            )));
        }
        if !(0.0..1.0).contains(&self.stall_min_progress) {
            return Err(Error::BadArgument(format!(
                "the stall progress threshold {} must be in [0, 1)",
                self.stall_min_progress
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::SolverSettings;

    #[test]
    fn the_relaxation_factor_must_lie_strictly_between_0_and_2() {
        let with = |relaxation: f64| SolverSettings {
            relaxation,
            ..SolverSettings::default()
        };
        for ok in [1.0, 1e-9, 1.999_999, 0.5] {
            assert!(with(ok).validate().is_ok(), "ω = {ok}");
        }
        for bad in [0.0, 2.0, -0.5, 2.5, f64::NAN, f64::INFINITY] {
            assert!(with(bad).validate().is_err(), "ω = {bad}");
        }
    }
}
