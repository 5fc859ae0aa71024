//! Many colours under one system, solved in lockstep: the same runs as one colour at a time,
//! with their steps taken together.
//!
//! A step of the cycle under S ≥ 0 or a box (`step::fused`) reads the
//! response rows once per block of samples; M colours stepping together share those reads and
//! interleave M independent running sums, where one colour alone waits on its own. So a batch
//! keeps up to [`SLOTS`] runs going, each with its own target, channel, k, spectrum and stop rules
//! (the very [`Run`] that [`System::solve`] uses), takes one step of all of them per pass, and
//! puts the next colour into a slot as soon as its run ends.
//!
//! A colour's arithmetic does not depend on its neighbours: its spectrum, steps, status and
//! residual are those that [`System::solve`] gives it alone, to the last bit (only `elapsed`
//! differs, and is the colour's own time from start to end, overlapping its neighbours').
//! Systems the fused step does not take (another constraint, more than four channels), targets
//! of extreme magnitude (which are scaled first) and invalid targets are solved one by one.

use crate::core::error::Result;
use crate::core::solve::cycle::{Run, Solution, SolverSettings};
use crate::core::solve::scale::scale_of;
use crate::core::solve::step::{fused, ColourStep, Kernel};
use crate::core::solve::system::System;
use crate::core::spectra::grid::MAX_FUSED_CHANNELS;
use crate::core::spectra::space::Target;
use std::time::Instant;

/// How many colours step together. Two: their sums, rows and constants fit the sixteen AVX2
/// registers with three channels (four colours were measured slower: their sums spill).
pub const SLOTS: usize = 2;

impl System {
    /// [`System::solve`] for each target, in order; the colours the fused step takes are solved
    /// [`SLOTS`] at a time (module doc), with the same results.
    pub fn solve_many(
        &self,
        targets: &[Target],
        settings: &SolverSettings,
    ) -> Vec<Result<Solution>> {
        let mut out: Vec<Option<Result<Solution>>> = (0..targets.len()).map(|_| None).collect();
        self.solve_each(targets, settings, |i, solved| {
            out[i] = Some(solved);
            None
        });
        out.into_iter()
            .map(|o| o.expect("every target is answered"))
            .collect()
    }

    /// [`System::solve_many`] without the list: each target's result goes to `each` with the
    /// target's index as soon as it is known (not in order: the slots end when their colours do).
    ///
    /// `each` may hand the solution back when it is done with it: its spectrum's and target's
    /// buffers then serve a later colour, so a caller that only reads a few values of each
    /// spectrum (the image engine) allocates nothing per colour for them.
    pub fn solve_each(
        &self,
        targets: &[Target],
        settings: &SolverSettings,
        mut each: impl FnMut(usize, Result<Solution>) -> Option<Solution>,
    ) {
        let kernel = Kernel::of(self);
        let bounds = match kernel {
            Kernel::NonNegative => Some((0.0, f64::INFINITY)),
            Kernel::Box(lo, hi) => Some((lo, hi)),
            Kernel::Free | Kernel::Chain => None,
        };
        let Some((lo, hi)) = bounds.filter(|_| self.channels() <= MAX_FUSED_CHANNELS) else {
            for (i, t) in targets.iter().enumerate() {
                each(i, self.solve(t, settings));
            }
            return;
        };
        // The slots' runs are made once and restarted in place for each colour (no run is
        // moved or rebuilt); `owner[s]` is the colour slot s is solving, if any.
        let mut runs: Vec<Run<&System>> = Vec::with_capacity(SLOTS);
        let mut owner: [Option<usize>; SLOTS] = [None; SLOTS];
        // When the last colour ended: the next one's clock starts there (one clock read serves both).
        let mut clock = Instant::now();
        let mut next = 0;
        loop {
            // Fill the free slots; a colour that needs no step, or is solved another way, is
            // answered at once.
            for (s, slot) in owner.iter_mut().enumerate() {
                while slot.is_none() && next < targets.len() {
                    let (i, target) = (next, &targets[next]);
                    next += 1;
                    if target.validate().is_err() || scale_of(target).is_some() {
                        each(i, self.solve(target, settings));
                        continue;
                    }
                    let started = if s < runs.len() {
                        runs[s].restart(target, clock)
                    } else {
                        self.run(target, settings).map(|run| runs.push(run))
                    };
                    match started {
                        Err(e) => {
                            each(i, Err(e));
                        }
                        Ok(()) if runs[s].status().is_some() => {
                            let (solution, done) = runs[s].take_solution();
                            clock = done;
                            if let Some(back) = each(i, Ok(solution)) {
                                runs[s].reuse(back);
                            }
                        }
                        Ok(()) => *slot = Some(i),
                    }
                }
            }
            match owner {
                [Some(_), Some(_)] => lockstep::<SLOTS>(&mut runs[..SLOTS], self, lo, hi),
                [Some(_), None] => lockstep::<1>(&mut runs[..1], self, lo, hi),
                [None, Some(_)] => lockstep::<1>(&mut runs[1..2], self, lo, hi),
                [None, None] => break,
            }
            // Runs that ended give their solutions, and their slots are free.
            for (run, slot) in runs.iter_mut().zip(owner.iter_mut()) {
                if let Some(i) = slot.filter(|_| run.status().is_some()) {
                    let (solution, done) = run.take_solution();
                    (clock, *slot) = (done, None);
                    if let Some(back) = each(i, Ok(solution)) {
                        run.reuse(back);
                    }
                }
            }
        }
    }
}

/// One step of each of the M runs in `runs` (all going on), together.
fn lockstep<const M: usize>(runs: &mut [Run<&System>], system: &System, lo: f64, hi: f64) {
    let l = system.samples();
    let corrections: [(usize, f64); M] = std::array::from_fn(|m| {
        runs[m]
            .next_correction()
            .expect("a run in a slot is going on")
    });
    let mut pairs = runs.iter_mut().zip(corrections);
    let colours: [ColourStep; M] = std::array::from_fn(|_| {
        let (run, (c, k)) = pairs.next().expect("M runs");
        let (values, target, residual) = run.step_state();
        ColourStep {
            values,
            basis: &system.basis_flat[c * l..(c + 1) * l],
            k,
            target,
            residual,
        }
    });
    fused(colours, system, lo, hi);
    for (run, (c, k)) in runs.iter_mut().zip(corrections) {
        run.after_step(c, k, false);
    }
}
