//! Multi-viewing targets: a colour under the settings' viewing *and* a chosen colour under a second
//! viewing, solved as one 2N-channel problem by the paper's own cycle.
//!
//! The paper notes that three channels are no principal limit: the cycle runs over any number of
//! response curves. Stacking viewing 1's effective curves C₁ (N of them) over viewing 2's C₂ gives
//! the 2N-channel system
//!
//! ```text
//!     [C₁; C₂]·S = [t₁; t₂],     Base = [C₁; C₂]  (the response basis),  then Constrain(S),
//! ```
//!
//! whose solution is a metamer of t₁ under viewing 1 that shows t₂ under viewing 2: a point
//! dragged inside the mismatch body ([`super::body`]) gives the spectrum that lands there. Outside
//! the body no allowed spectrum has both colours; under bounds the solver's reachability test then
//! ends the run `infeasible` with the distance to the nearest pair it can reach, never a silent
//! nearest point. `newton` solves the same stacked system exactly (dual Newton on its 2N
//! multipliers, then bounded least squares), as it solves N channels. (The unconstrained cycle needs the six curves linearly independent: the same
//! viewing twice is refused as a singular basis.)

use crate::core::error::{Error, Result};
use crate::core::solve::outcome::Solution;
use crate::core::solve::reconstruct::{Setup, SolverKind};
use crate::core::solve::system::System;
use crate::core::spectra::curve_set::Curves;
use crate::core::spectra::space::{ResponseSpace, Target};

/// The stacked system [C₁; C₂] with Base = the same curves and the settings' constraints.
pub fn two_viewing_system(setup: &Setup, second: &ResponseSpace) -> Result<System> {
    if setup.settings.basis != "response" {
        return Err(Error::BadArgument(format!(
            "a target under two viewings is solved with Base = the response curves of both; got --basis {}",
            setup.settings.basis
        )));
    }
    let first = &setup.space.effective;
    let other = &second.effective;
    if other.grid != first.grid {
        return Err(Error::BadArgument(
            "the second viewing is on another wavelength grid".into(),
        ));
    }
    let stacked = Curves {
        name: format!("{} + {}", first.name, other.name),
        grid: first.grid,
        labels: first
            .labels
            .iter()
            .map(|l| format!("{l} (1)"))
            .chain(other.labels.iter().map(|l| format!("{l} (2)")))
            .collect(),
        values: first.values.iter().chain(&other.values).cloned().collect(),
        resampled: first.resampled || other.resampled,
    };
    System::new(&stacked, &stacked, setup.system.constraint.clone())
}

/// Solves for a spectrum with colour `first` under the settings' viewing and `second_colour`
/// under `second`, by the settings' solver and tolerance (the tolerance applies to the stacked
/// 2N-vector): the cycle, or `newton`'s minimum-norm spectrum under bounds on the 2N channels.
pub fn solve_two_viewings(
    setup: &Setup,
    first: &Target,
    second: &ResponseSpace,
    second_colour: &Target,
) -> Result<Solution> {
    let (system, target) = stacked(setup, first, second, second_colour)?;
    match setup.kind {
        SolverKind::Cycle | SolverKind::CycleSor => system.solve(&target, &setup.solver),
        SolverKind::Newton => system.solve_exact(&target, &setup.solver),
    }
}

/// The most points a [`solve_two_viewings_traced`] trace keeps.
pub const MAX_TRACE: usize = 2048;

/// [`solve_two_viewings`] with its convergence: (step, ‖t − achieved‖ of the stacked 2N-vector)
/// before the first step and after every step of the cycle, then the solution's own recomputed
/// residual at its final step. Past [`MAX_TRACE`] points every other one is dropped and from then
/// on only every second step is kept (the stride doubles each time), so a run of 10⁵ steps keeps
/// its shape in a few thousand points. `newton`, and a target of extreme magnitude (solved scaled
/// by [`System::solve`]), give the start and the end only. The solution is the very one
/// [`solve_two_viewings`] gives: the same run, stepped here one correction at a time.
pub fn solve_two_viewings_traced(
    setup: &Setup,
    first: &Target,
    second: &ResponseSpace,
    second_colour: &Target,
) -> Result<(Solution, Vec<[f64; 2]>)> {
    let (system, target) = stacked(setup, first, second, second_colour)?;
    let start = [0.0, target.norm()];
    let stepped = matches!(setup.kind, SolverKind::Cycle | SolverKind::CycleSor)
        && crate::core::solve::scale::scale_of(&target).is_none();
    if !stepped {
        let solution = solve_two_viewings(setup, first, second, second_colour)?;
        let end = [solution.steps as f64, solution.residual];
        return Ok((solution, vec![start, end]));
    }
    let mut run = system.run(&target, &setup.solver)?;
    let mut trace = vec![[0.0, run.report().residual_norm]];
    let mut stride = 1;
    while run.advance() {
        if run.steps() % stride == 0 {
            trace.push([run.steps() as f64, run.report().residual_norm]);
            if trace.len() > MAX_TRACE {
                trace = trace.into_iter().step_by(2).collect();
                stride *= 2;
            }
        }
    }
    let solution = run.finish();
    trace.push([solution.steps as f64, solution.residual]);
    Ok((solution, trace))
}

/// The stacked system and target of a two-viewing solve, after checking both colours.
fn stacked(
    setup: &Setup,
    first: &Target,
    second: &ResponseSpace,
    second_colour: &Target,
) -> Result<(System, Target)> {
    for (t, n, what) in [
        (first, setup.system.channels(), "the first viewing's colour"),
        (
            second_colour,
            second.channels(),
            "the second viewing's colour",
        ),
    ] {
        t.validate()?;
        if t.0.len() != n {
            return Err(Error::Mismatch {
                what: format!("components of {what}"),
                expected: n,
                found: t.0.len(),
            });
        }
    }
    let system = two_viewing_system(setup, second)?;
    let target = Target(first.0.iter().chain(&second_colour.0).copied().collect());
    Ok((system, target))
}
