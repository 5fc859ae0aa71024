//! How a run of the cycle ends ([`Run::conclusion`]): the status recomputed from the spectrum,
//! reachability where the constraint decides it, and the fallbacks.

use super::{Conclusion, Finish, Run, Status};
use crate::core::solve::system::System;
use crate::core::spectra::space::Achieved;
use std::borrow::Borrow;

impl<S: Borrow<System>> Run<S> {
    /// How the run ends, from where it is now (the explorer's live view asks this once its run
    /// has stopped; [`Run::finish`] returns it):
    ///
    /// 1. the status rests on the residual recomputed from the spectrum: `converged` only when
    ///    it holds;
    /// 2. a run that did not converge under bounds is checked for reachability (bounded least
    ///    squares): a target whose proven distance exceeds the tolerance is `infeasible`;
    /// 3. with [`SolverSettings::fallback`](crate::core::solve::settings::SolverSettings::fallback) (the default), an infeasible target gets the nearest
    ///    reachable spectrum, and a stalled run on a reachable colour gets its own spectrum moved
    ///    as little as reaching the colour within the bounds needs (`converged`,
    ///    [`Finish::LeastChange`]: [`System::least_change`]), or where that does not finish the
    ///    bounded least-squares spectrum that reaches it ([`Finish::ExactFallback`]).
    ///    A run that hit the step cap or diverged keeps its own iterate: those are lessons about
    ///    the method, not failures to hide.
    pub fn conclusion(&self) -> Conclusion {
        self.end(self.values.clone())
    }

    /// [`Run::conclusion`] for `values`, the run's current spectrum.
    pub(super) fn end(&self, values: Vec<f64>) -> Conclusion {
        let sys: &System = self.system.borrow();
        let colour_of = |v: &[f64]| Achieved(sys.colour(v));
        let achieved = colour_of(&values);
        let residual = self.target.distance(&achieved);
        let mut status = self
            .status
            .unwrap_or(Status::StepCap)
            .checked(residual, self.threshold);
        let reachability = if status != Status::Converged {
            sys.reachability(&self.target)
        } else {
            None
        };
        let mut end = Conclusion {
            values,
            achieved,
            residual,
            status,
            finish: Finish::Solver,
            reachability: None,
        };
        // A region that is not bounds alone (box + slope, a band): a linear programme decides,
        // so that a colour the envelope proves unreachable is `infeasible` here too.
        // The programme's point is a vertex of the region, no answer in the settings' spirit:
        // the spectrum stays the cycle's own, and only the verdict and distances change.
        if reachability.is_none() && matches!(status, Status::Stalled | Status::StepCap) {
            if let Some(r) = sys.region_reachability(&self.target) {
                if r.proves_unreachable(self.threshold) {
                    end.status = Status::Infeasible;
                }
                end.reachability = Some(r);
                return end;
            }
        }
        if let Some(r) = &reachability {
            if r.proves_unreachable(self.threshold) {
                status = Status::Infeasible;
                end.status = status;
            }
            if self.settings.fallback && status == Status::Stalled {
                // The least change to the cycle's spectrum first: it keeps the settings' intent
                // (a smooth preset stays smooth) where bounded least squares gives a vertex.
                if let Some(v) = sys.least_change(&end.values, &self.target, self.threshold) {
                    end.achieved = colour_of(&v);
                    end.residual = self.target.distance(&end.achieved);
                    end.values = v;
                    end.status = Status::Converged;
                    end.finish = Finish::LeastChange;
                    end.reachability = reachability;
                    return end;
                }
            }
            if self.settings.fallback {
                let nearest = colour_of(&r.spectrum);
                let nearest_residual = self.target.distance(&nearest);
                let better = match status {
                    Status::Infeasible => nearest_residual < residual,
                    Status::Stalled => nearest_residual <= self.threshold,
                    _ => false,
                };
                if better {
                    end.values = r.spectrum.clone();
                    end.achieved = nearest;
                    end.residual = nearest_residual;
                    end.finish = if status == Status::Infeasible {
                        Finish::NearestReachable
                    } else {
                        end.status = Status::Converged;
                        Finish::ExactFallback
                    };
                }
            }
        }
        end.reachability = reachability;
        end
    }
}
