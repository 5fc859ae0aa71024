//! The paper's iterative method, as a step-by-step iterator.
//!
//! ```text
//!     S₀ := 0
//!     repeat, with c cycling over the channels 0, 1, …, N−1, 0, 1, …:
//!         diff := t_c − ∫ S(λ) c(λ) dλ                 (the channel's error)
//!         k    := diff / ∫ Base_c(λ) c(λ) dλ            (makes that error zero)
//!         S    := Constrain(S + k · Base_c)
//!     until ‖t − RGB(S)‖ ≤ ε
//! ```
//!
//! Integrals are the piecewise-constant sums of [`crate::core::spectra::grid`]. The denominator
//! ∫ Base_c·c is checked to be non-zero when the [`System`] is built. With no constraint and
//! Base = the response curves this is Kaczmarz's method on T·S = t from S₀ = 0, which converges to
//! the minimum-norm solution Tᵀ(TTᵀ)⁻¹t (the paper's equivalence with its ref. \[1\]); with a
//! constraint, convergence is not guaranteed, which is why the run also stops on a step cap and on
//! a stall, and says which.
//!
//! A [`Run`] performs one step per [`Run::advance`]; as an [`Iterator`] it yields a [`StepReport`]
//! per step, so a caller (the explorer, a test) can watch it. [`Run::finish`] runs it out and
//! returns a [`Solution`] whose colour and residual are recomputed from the returned spectrum.

use crate::core::error::{Error, Result};
use crate::core::solve::norm_band::NormBand;
use crate::core::solve::scale::{
    max_abs, scale_of, scaled_settings, scaled_target, solve_beyond_reach, unscale, NORMAL_EXPONENT,
};
use crate::core::solve::stall::{sweeps_left, StallRule, SweepHistory, SweepVerdict};
use crate::core::solve::step::{recompute_residual, step, Kernel};
use crate::core::solve::system::System;
use crate::core::spectra::space::{euclidean, Target};
use std::borrow::Borrow;
use std::sync::Arc;
use std::time::Instant;

// The run's settings and outcomes live in their own files; they are re-exported here, where the
// run that uses them is.
pub use crate::core::solve::outcome::{
    Conclusion, Finish, Solution, Status, StepReport, DIVERGENCE_LIMIT,
};
pub use crate::core::solve::settings::{ChannelOrder, SolverSettings, Tolerance};

mod conclusion;

/// A run of the paper's cycle on one target (module doc).
///
/// `S` is how the run holds its [`System`]: borrowed (`&System`, from [`System::run`], for batch
/// work) or shared (`Arc<System>`, from [`Run::shared`], for a run that outlives a stack frame,
/// such as the explorer's live view).
#[derive(Debug, Clone)]
pub struct Run<S: Borrow<System>> {
    system: S,
    target: Target,
    settings: SolverSettings,
    threshold: f64,
    values: Vec<f64>,
    residual: Vec<f64>,
    norm: f64,
    /// `norm` was not taken after the last step: the band settled it (then ‖r‖ is taken from r
    /// when asked for).
    norm_stale: bool,
    /// What ‖r‖² settles without its square root ([`NormBand`]).
    band: NormBand,
    steps: usize,
    /// steps mod N, kept by counting (a division per step costs as much as a step's sums).
    in_sweep: usize,
    last: Option<(usize, f64)>,
    /// The residual norms at the ends of the sweeps (the stall rule's history).
    sweeps: SweepHistory,
    /// ‖t − C(S₀)‖, the residual before the first step (the divergence test's reference).
    initial_norm: f64,
    /// S at the end of the last sweep, under a constraint (the repeat test; empty when free).
    previous_sweep: Vec<f64>,
    /// The residual vector at the end of the last sweep: how far the colour moved over a sweep
    /// is the stall rule's test of a transient ([`crate::core::solve::stall`]).
    sweep_residual: Vec<f64>,
    status: Option<Status>,
    started: Instant,
    kernel: Kernel,
    /// Recompute the residual from S after every step (the paper's arithmetic, [`Run::recomputing`]).
    recompute: bool,
}

impl System {
    /// Starts a run toward `target` (errors: a non-finite target, a wrong channel count, bad settings).
    pub fn run(&self, target: &Target, settings: &SolverSettings) -> Result<Run<&System>> {
        Run::start(self, target, settings)
    }

    /// Runs the cycle toward `target` to its end; a target of extreme magnitude is solved scaled
    /// into the normal range ([`crate::core::solve::scale`]).
    pub fn solve(&self, target: &Target, settings: &SolverSettings) -> Result<Solution> {
        target.validate()?;
        match scale_of(target) {
            None => Ok(self.run(target, settings)?.finish()),
            Some(s) => {
                if let Some(far) = solve_beyond_reach(self, target, settings, |t| {
                    Ok(self.run(t, settings)?.finish())
                }) {
                    return far;
                }
                let threshold = settings.tolerance.threshold(target.norm());
                let scaled = self
                    .scaled(s)
                    .run(&scaled_target(target, s), &scaled_settings(settings, s))?
                    .finish();
                unscale(scaled, s, target, self, threshold)
            }
        }
    }
}

impl Run<Arc<System>> {
    /// A run that shares ownership of its system.
    pub fn shared(system: Arc<System>, target: &Target, settings: &SolverSettings) -> Result<Self> {
        Run::start(system, target, settings)
    }
}

impl<S: Borrow<System>> Run<S> {
    fn start(system: S, target: &Target, settings: &SolverSettings) -> Result<Self> {
        settings.validate()?;
        let kernel = Kernel::of(system.borrow());
        let mut run = Run {
            system,
            target: Target(Vec::new()),
            settings: *settings,
            threshold: 0.0,
            values: Vec::new(),
            residual: Vec::new(),
            norm: 0.0,
            norm_stale: false,
            band: NormBand::empty(),
            steps: 0,
            in_sweep: 0,
            last: None,
            sweeps: SweepHistory::new(0.0),
            initial_norm: 0.0,
            previous_sweep: Vec::new(),
            sweep_residual: Vec::new(),
            status: None,
            started: Instant::now(),
            kernel,
            recompute: false,
        };
        run.restart(target, run.started)?;
        Ok(run)
    }

    /// Starts this run afresh toward `target`, its clock started at `started`, keeping the room
    /// its buffers have (a batch moves from colour to colour this way, [`super::lockstep`]).
    /// Errors as [`System::run`]; the run is then unchanged.
    pub(crate) fn restart(&mut self, target: &Target, started: Instant) -> Result<()> {
        target.validate()?;
        if scale_of(target).is_some() {
            // (Its squares would overflow or underflow; `System::solve` scales it first.)
            return Err(Error::BadArgument(format!(
                "a target of magnitude {:e} is outside the range a step-by-step run takes \
                 (2^±{NORMAL_EXPONENT}); solve it whole, which scales it",
                max_abs(&target.0)
            )));
        }
        let sys: &System = self.system.borrow();
        let channels = sys.channels();
        if target.0.len() != channels {
            return Err(Error::Mismatch {
                what: "target components (one per response channel)".into(),
                expected: channels,
                found: target.0.len(),
            });
        }
        let norm_t = target.norm();
        self.threshold = self.settings.tolerance.threshold(norm_t);
        self.target.0.clone_from(&target.0);
        self.values.clear();
        self.values.resize(sys.samples(), 0.0);
        self.residual.clone_from(&target.0);
        self.norm = norm_t;
        self.steps = 0;
        self.in_sweep = 0;
        self.last = None;
        self.previous_sweep.clear();
        self.status = None;
        self.started = started;
        // S₀ = 0 passes through the constraint too (a box with LO > 0 does not contain 0), so
        // that even a run that is converged at the start returns an allowed spectrum.
        if !sys.constraint.is_empty() {
            // (S ≥ 0 and boxes around 0 leave S₀ = 0, whose colour is 0: the residual stays t,
            // and the constraint need not even be applied.)
            if !self.kernel.keeps_zero() {
                sys.constraint.apply(&mut self.values, sys.grid());
                if self.values.iter().any(|&v| v != 0.0) {
                    let achieved = sys.response.response(&self.values);
                    for (r, (t, a)) in self.residual.iter_mut().zip(target.0.iter().zip(&achieved))
                    {
                        *r = t - a;
                    }
                }
                self.norm = norm(&self.residual);
            }
            self.previous_sweep.extend_from_slice(&self.values);
        }
        self.sweeps.reset(self.norm);
        self.sweep_residual.clone_from(&self.residual);
        self.initial_norm = self.norm;
        self.norm_stale = false;
        self.band = NormBand::new(self.threshold, DIVERGENCE_LIMIT * self.initial_norm);
        if self.norm <= self.threshold {
            self.status = Some(Status::Converged);
        }
        Ok(())
    }

    /// The same run with the residual recomputed from S after every step, as the paper writes
    /// it, instead of carried from step to step (`step`). Slower; the
    /// reference that the carried residual is tested against.
    pub fn recomputing(mut self) -> Self {
        self.recompute = true;
        self
    }

    /// Performs one correction step; false (and nothing done) once the run has ended.
    pub fn advance(&mut self) -> bool {
        let Some((c, k)) = self.next_correction() else {
            return false;
        };
        // S := Constrain(S + k·Base_c), and the residual after it ([`crate::core::solve::step`]).
        let sys: &System = self.system.borrow();
        let carried = step(
            sys,
            self.kernel,
            self.recompute,
            c,
            k,
            &mut self.values,
            &self.target.0,
            &mut self.residual,
        );
        self.after_step(c, k, carried);
        true
    }

    /// The next step's channel c and k = ω·diff_c / ∫Base_c·c dλ (ω = 1 in the paper), or
    /// `None` once the run has ended.
    pub(crate) fn next_correction(&self) -> Option<(usize, f64)> {
        if self.status.is_some() {
            return None;
        }
        let sys: &System = self.system.borrow();
        let n = sys.channels();
        let c = match self.settings.order {
            ChannelOrder::Cyclic => self.in_sweep,
            ChannelOrder::LargestResidual => (0..n)
                .max_by(|&a, &b| {
                    self.residual[a]
                        .abs()
                        .total_cmp(&self.residual[b].abs())
                        .then(b.cmp(&a))
                })
                .unwrap_or(0),
        };
        Some((
            c,
            self.settings.relaxation * self.residual[c] / sys.denominators[c],
        ))
    }

    /// What a step works on: S, the target t and the residual r (which the step updates).
    pub(crate) fn step_state(&mut self) -> (&mut [f64], &[f64], &mut [f64]) {
        (&mut self.values, &self.target.0, &mut self.residual)
    }

    /// The bookkeeping after the step (c, k) has updated S and r: the norm, the residual
    /// recomputed where a decision rests on it (`carried`: the step carried it), the counts
    /// and the stop rules.
    pub(crate) fn after_step(&mut self, c: usize, k: f64, carried: bool) {
        let sys: &System = self.system.borrow();
        let n = sys.channels();
        self.in_sweep = if self.in_sweep + 1 == n {
            0
        } else {
            self.in_sweep + 1
        };
        let sweep_ends = self.in_sweep == 0;
        self.steps += 1;
        self.last = Some((c, k));
        let squares = squares(&self.residual);
        if !sweep_ends && self.band.settles(squares) {
            // ‖r‖ is surely above the tolerance and below the divergence limit
            // ([`crate::core::solve::norm_band`]): of the stop rules only the step cap can end
            // the run here, and no decision rests on the residual, so a carried one stands. The
            // norm is taken when asked for ([`Run::report`]).
            self.norm_stale = true;
            self.status = (self.steps >= self.settings.max_steps).then_some(Status::StepCap);
            return;
        }
        self.norm = squares.sqrt();
        self.norm_stale = false;
        // A residual carried from step to step is recomputed from S wherever a decision rests
        // on it: the end of a sweep (the stall rule), a claim of convergence or divergence, a
        // non-finite value. Between those, only the next k depends on it.
        let decides =
            !(self.norm > self.threshold && self.norm <= DIVERGENCE_LIMIT * self.initial_norm);
        if carried && (sweep_ends || decides) {
            recompute_residual(sys, &self.values, &self.target.0, &mut self.residual);
            self.norm = norm(&self.residual);
        }
        self.status = self.stop_reason();
    }

    /// Why the run should stop after the current step, if it should.
    fn stop_reason(&mut self) -> Option<Status> {
        if !self.norm.is_finite() {
            // Only reachable through a constraint that produced non-finite values; the spectrum is
            // then no answer, and progress has certainly stopped.
            return Some(Status::Stalled);
        }
        if self.norm <= self.threshold {
            return Some(Status::Converged);
        }
        if self.norm > DIVERGENCE_LIMIT * self.initial_norm {
            return Some(Status::Diverged);
        }
        if self.steps >= self.settings.max_steps {
            return Some(Status::StepCap);
        }
        let n = self.system.borrow().channels();
        if self.in_sweep == 0 {
            // A sweep that ends exactly where the last one ended will repeat forever: the
            // constraint undoes the corrections (e.g. one step's k·Base_c is negative wherever S
            // lives, the clamp wipes S to 0, and every sweep restarts from there). Stop now.
            if !self.previous_sweep.is_empty()
                && !replace_if_changed(&mut self.previous_sweep, &self.values)
            {
                return Some(Status::Stalled);
            }
            // The stall test at the end of each sweep ([`crate::core::solve::stall`]).
            let rule = StallRule {
                window_sweeps: self.settings.stall_window_sweeps,
                min_progress: self.settings.stall_min_progress,
                threshold: self.threshold,
            };
            let sweeps_left = sweeps_left(self.settings.max_steps, self.steps, n);
            // d = ‖r⃗ − r⃗_previous sweep‖: how far the colour moved over this sweep.
            let moved = euclidean(
                self.residual
                    .iter()
                    .zip(&self.sweep_residual)
                    .map(|(r, p)| r - p),
            );
            self.sweep_residual.copy_from_slice(&self.residual);
            match self.sweeps.end_sweep(self.norm, moved, &rule, sweeps_left) {
                SweepVerdict::GoOn => {}
                // No progress; ending above where it started, it went the wrong way.
                SweepVerdict::NoProgress if self.norm > self.initial_norm => {
                    return Some(Status::Diverged)
                }
                SweepVerdict::NoProgress | SweepVerdict::TooSlow => return Some(Status::Stalled),
            }
        }
        None
    }

    /// The report of the last step (step 0 with no channel before the first step).
    pub fn report(&self) -> StepReport {
        let (channel, k) = self.last.unwrap_or((0, 0.0));
        StepReport {
            step: self.steps,
            channel,
            k,
            residual: self.residual.clone(),
            residual_norm: if self.norm_stale {
                norm(&self.residual)
            } else {
                self.norm
            },
            elapsed: self.started.elapsed(),
        }
    }

    /// The current spectrum Sᵢ.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The last correction: the channel and k (k·Base_channel was added), if a step was made.
    pub fn last_correction(&self) -> Option<(usize, f64)> {
        self.last
    }

    /// How the run ended, or `None` while it goes on.
    pub fn status(&self) -> Option<Status> {
        self.status
    }

    /// The target of the run.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// The bound on ‖t − achieved‖ that counts as converged.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// Steps taken so far.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The system being solved.
    pub fn system(&self) -> &System {
        self.system.borrow()
    }

    /// Runs to the end and returns the solution, its colour and residual recomputed from the spectrum.
    pub fn finish(mut self) -> Solution {
        self.take_solution().0
    }

    /// Runs to the end and returns the solution (as [`Run::finish`]) and the moment it was done
    /// (its `elapsed` ends there; a batch starts the next colour's clock there too), leaving the
    /// run to be [restarted](Run::restart): its spectrum and target move into the solution.
    pub(crate) fn take_solution(&mut self) -> (Solution, Instant) {
        while self.advance() {}
        let values = std::mem::take(&mut self.values);
        let end = self.end(values);
        let done = Instant::now();
        let solution = Solution {
            values: end.values,
            target: std::mem::replace(&mut self.target, Target(Vec::new())),
            achieved: end.achieved,
            residual: end.residual,
            threshold: self.threshold,
            steps: self.steps,
            status: end.status,
            elapsed: done.duration_since(self.started),
            reachability: end.reachability,
            finish: end.finish,
        };
        (solution, done)
    }

    /// Takes back the buffers of a solution this run gave ([`Run::take_solution`]) that its
    /// caller is done with: the next [restart](Run::restart) fills them instead of allocating.
    pub(crate) fn reuse(&mut self, solution: Solution) {
        self.values = solution.values;
        self.target = solution.target;
    }
}

/// ‖r‖₂, the square root of [`squares`].
#[inline]
fn norm(r: &[f64]) -> f64 {
    squares(r).sqrt()
}

/// Σ rⱼ², summed in order.
#[inline]
fn squares(r: &[f64]) -> f64 {
    r.iter().map(|r| r * r).sum::<f64>()
}

impl<S: Borrow<System>> Iterator for Run<S> {
    type Item = StepReport;

    /// One step and its report; `None` once the run has ended.
    fn next(&mut self) -> Option<StepReport> {
        self.advance().then(|| self.report())
    }
}

/// Copies `now` into `previous` and says whether anything changed (`previous == now`, then
/// the copy). The compare stops at the first sample that differs, which in a run that moves is
/// almost always one of the first, and the copy is a `memcpy`.
fn replace_if_changed(previous: &mut [f64], now: &[f64]) -> bool {
    // (`!=` on the slices compares as f64: a NaN differs from itself, so it counts as a change.)
    let changed = previous != now;
    if changed {
        previous.copy_from_slice(now);
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::replace_if_changed;

    #[test]
    fn the_repeat_test_sees_a_change_at_any_sample_and_copies_it() {
        let now: Vec<f64> = (0..81).map(|i| i as f64 * 0.25).collect();
        let mut same = now.clone();
        assert!(!replace_if_changed(&mut same, &now));
        for i in 0..now.len() {
            // (The next float up, a sign flip, a NaN.)
            let next_up = f64::from_bits(now[i].to_bits() + 1);
            for changed in [next_up, -now[i] - 1.0, f64::NAN] {
                let mut before = now.clone();
                before[i] = changed;
                assert!(
                    replace_if_changed(&mut before, &now),
                    "sample {i}: {changed}"
                );
                assert_eq!(before, now, "sample {i} copied");
            }
        }
        // A NaN differs from itself: a spectrum that holds one never counts as repeated.
        let nan = vec![f64::NAN; 3];
        assert!(replace_if_changed(&mut nan.clone(), &nan));
    }
}
