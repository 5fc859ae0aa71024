//! One entry point for a reconstruction: [`Settings`] name every choice, [`Setup`] is what they
//! build, and [`reconstruct`] dispatches to the chosen solver. The CLI and the explorer both go
//! through here, so the same settings give the same spectrum in both.

use crate::core::error::{Error, Result};
use crate::core::names::{Choice, Named};
use crate::core::solve::bvls::{bvls, distance_lower_bound};
use crate::core::solve::constraint::Chain;
use crate::core::solve::cycle::{
    ChannelOrder, Finish, Solution, SolverSettings, Status, Tolerance,
};
use crate::core::solve::dual_newton::dual_newton;
use crate::core::solve::scale::{
    scale_of, scaled_settings, scaled_target, solve_beyond_reach, unscale,
};
use crate::core::solve::system::{Reachability, System};
use crate::core::spectra::basis::{dual_basis, BasisSpec};
use crate::core::spectra::curve_set::CurveSet;
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::luminance::Luminance;
use crate::core::spectra::space::{load_response, Achieved, Mode, ResponseSpace, Target};
use serde::{Deserialize, Serialize};

/// The solvers, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// The paper's per-channel cycle, exactly as published (the default).
    #[default]
    Cycle,
    /// The same cycle over-relaxed: each step adds ω·k·Base_c with ω = [`SOR_OMEGA`].
    CycleSor,
    /// The minimum-norm spectrum under bounds by semismooth Newton on the dual, with bounded
    /// least squares as the fallback (none, nonneg and box constraints only).
    Newton,
}

/// The relaxation factor of `cycle-sor`.
/// (1.1: on the monochromatic sweep it needs the fewest steps of 0.8–1.7; under the S ≥ 0 clamp
/// over-relaxation is no faster on the ColorChecker, which `metamer report` shows.)
pub const SOR_OMEGA: f64 = 1.1;

impl Choice for SolverKind {
    const KIND: &'static str = "solver";
    const TABLE: &'static [Named<Self>] = &[
        Named {
            value: Self::Cycle,
            name: "cycle",
            help: "the paper's cycle: S += k·Base_c per channel, then Constrain(S) (default)",
        },
        Named {
            value: Self::CycleSor,
            name: "cycle-sor",
            help: "the cycle over-relaxed: S += 1.1·k·Base_c (any constraint)",
        },
        Named {
            value: Self::Newton,
            name: "newton",
            help: "exact minimum-norm spectrum under bounds: dual semismooth Newton, then bounded least squares (none, nonneg, box)",
        },
    ];
}

/// Every choice of a reconstruction, by name: what is saved, printed and compared.
///
/// The names are the command line's (`metamer reconstruct --help` lists them); nothing is
/// loaded or checked until [`Settings::prepare`], which refuses every bad choice with a specific
/// error before anything is solved.
///
/// ```
/// use metamer::core::error::Error;
/// use metamer::core::solve::Settings;
///
/// // The plausible preset: the least-slope basis, reflectances within [0, 1].
/// let preset = Settings {
///     mode: "reflectance:d65".into(),
///     basis: "least-slope:500".into(),
///     constraints: vec!["box:0,1".into()],
///     ..Settings::default()
/// };
/// let setup = preset.prepare()?;
/// assert_eq!(setup.system.channels(), 3);
///
/// // A tolerance must be positive: refused when prepared, with the reason.
/// let bad = Settings { rel_eps: Some(0.0), ..Settings::default() };
/// assert!(matches!(bad.prepare(), Err(Error::BadTolerance { .. })));
/// # Ok::<(), metamer::core::error::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// A built-in response set or a CSV path.
    pub response: String,
    /// A basis spelling ([`BasisSpec::parse`]).
    pub basis: String,
    /// Constraint spellings, applied in order.
    pub constraints: Vec<String>,
    /// `emission` or `reflectance:ILLUMINANT`.
    pub mode: String,
    /// Absolute tolerance on ‖t − achieved‖, if any.
    pub eps: Option<f64>,
    /// Relative tolerance on ‖t − achieved‖ / ‖t‖, if any.
    pub rel_eps: Option<f64>,
    /// The step cap.
    pub max_steps: usize,
    /// `cyclic` or `largest-residual`.
    pub order: String,
    /// The solver's name.
    pub solver: String,
    /// The wavelength grid.
    pub grid: WavelengthGrid,
    /// Use the basis's biorthogonal dual ([`crate::core::spectra::basis::dual_basis`]): each step
    /// zeroes its channel without disturbing the others. Off by default (the paper's method).
    #[serde(default)]
    pub dual_basis: bool,
    /// Finish a stalled or unreachable cycle by bounded least squares
    /// ([`SolverSettings::fallback`]); on by default.
    #[serde(default = "yes")]
    pub fallback: bool,
    /// Which ȳ sets reflectance mode's scale k = 1/∫I·ȳ: `auto`, `cie1931` or `channel:NAME`
    /// ([`crate::core::spectra::luminance`]). A prepared [`Setup`] holds the rule resolved
    /// (`auto` becomes `channel:y_bar` for an observer, `cie1931` otherwise), which is what
    /// every output records.
    #[serde(default = "auto")]
    pub luminance: String,
}

/// The default of [`Settings::fallback`] in files written before it existed.
fn yes() -> bool {
    true
}

/// The default of [`Settings::luminance`] in files written before it existed (the rule that
/// gives their 1931 and sRGB results unchanged).
fn auto() -> String {
    "auto".into()
}

impl Default for Settings {
    /// Linear-sRGB curves, Base = those curves, the paper's S ≥ 0, emission, relative ε = 1e-6.
    fn default() -> Self {
        let solver = SolverSettings::default();
        Self {
            response: "srgb".into(),
            basis: "response".into(),
            constraints: vec!["nonneg".into()],
            mode: "emission".into(),
            eps: solver.tolerance.abs,
            rel_eps: solver.tolerance.rel,
            max_steps: solver.max_steps,
            order: solver.order.name().into(),
            solver: SolverKind::default().name().into(),
            grid: WavelengthGrid::default(),
            dual_basis: false,
            fallback: solver.fallback,
            luminance: auto(),
        }
    }
}

/// What [`Settings`] build: the response space, the checked system and the solver's parameters.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The settings this was built from.
    pub settings: Settings,
    /// Curves, mode and the pixel mapping.
    pub space: ResponseSpace,
    /// Response, basis and constraint, validated.
    pub system: System,
    /// Tolerance, step cap, order, stall rule.
    pub solver: SolverSettings,
    /// The solver to use.
    pub kind: SolverKind,
}

/// Curves given as data instead of by name: what [`Settings::prepare_with`] uses in place of
/// loading [`Settings::response`], [`Settings::basis`] or the mode's illuminant, whose names then
/// only label them (the Python package passes numpy arrays and colour-science objects this way).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GivenCurves {
    /// The response curves, one per channel.
    pub response: Option<CurveSet>,
    /// The basis functions, one per channel.
    pub basis: Option<CurveSet>,
    /// Reflectance mode's illuminant (its first curve).
    pub illuminant: Option<CurveSet>,
}

impl Settings {
    /// Loads and checks everything the settings name; every problem is an error here, before solving.
    pub fn prepare(&self) -> Result<Setup> {
        self.prepare_with(&GivenCurves::default())
    }

    /// As [`Settings::prepare`], with the curves in `given` used instead of the ones the settings
    /// name (each one given replaces its name's loading; the rest is the same path).
    pub fn prepare_with(&self, given: &GivenCurves) -> Result<Setup> {
        let kind = SolverKind::parse(&self.solver)?;
        let mode = Mode::parse(&self.mode)?;
        let response = match &given.response {
            Some(set) => set.clone(),
            None => load_response(&self.response)?,
        };
        let space = ResponseSpace::with_luminance(
            &response,
            &self.grid,
            mode,
            given.illuminant.as_ref(),
            &Luminance::parse(&self.luminance)?,
        )?;
        let basis_spec = match &given.basis {
            Some(set) => BasisSpec::Given(set.clone()),
            None => BasisSpec::parse(&self.basis)?,
        };
        // Base = response means the curves the solver integrates against: in reflectance mode the
        // illuminant-weighted ones, so that the unconstrained cycle is still the minimum-norm solution.
        let mut basis = basis_spec.build(&space.effective)?;
        if self.dual_basis {
            basis = dual_basis(&space.effective, &basis)?;
        }
        let system = System::new(&space.effective, &basis, Chain::parse(&self.constraints)?)?;
        let solver = SolverSettings {
            tolerance: Tolerance::new(self.eps, self.rel_eps)?,
            max_steps: self.max_steps,
            order: ChannelOrder::parse(&self.order)?,
            relaxation: if kind == SolverKind::CycleSor {
                SOR_OMEGA
            } else {
                1.0
            },
            fallback: self.fallback,
            ..SolverSettings::default()
        };
        solver.validate()?;
        if kind == SolverKind::Newton && system.constraint.bounds().is_none() {
            return Err(Error::BadArgument(format!(
                "solver `newton` handles the constraints none, nonneg and box:LO,HI; got {}",
                system.constraint.specs().join(" ")
            )));
        }
        Ok(Setup {
            settings: Settings {
                luminance: space.luminance.clone(),
                ..self.clone()
            },
            space,
            system,
            solver,
            kind,
        })
    }
}

/// Reconstructs a spectrum for `target` with the solver `setup` names.
/// A target of extreme magnitude is solved scaled into the normal range, by either solver
/// ([`crate::core::solve::scale`]).
///
/// The status is checked against the recomputed residual: `Converged` means
/// ‖t − RGB(S)‖ ≤ ε for the spectrum returned, in the space the target was given in.
///
/// ```
/// use metamer::core::solve::{reconstruct, Settings, Status};
/// use metamer::core::spectra::Target;
///
/// // An orange surface in linear sRGB: a reflectance under D65, kept within [0, 1].
/// let setup = Settings {
///     mode: "reflectance:d65".into(),
///     constraints: vec!["box:0,1".into()],
///     ..Settings::default()
/// }
/// .prepare()?;
/// let solution = reconstruct(&Target(vec![0.4, 0.2, 0.05]), &setup)?;
///
/// assert_eq!(solution.status, Status::Converged);
/// assert!(solution.residual <= solution.threshold);
/// assert_eq!(solution.values.len(), setup.settings.grid.len()); // 380–780 nm every 5 nm: 81
/// assert!(solution.values.iter().all(|r| (0.0..=1.0).contains(r)));
/// # Ok::<(), metamer::core::error::Error>(())
/// ```
pub fn reconstruct(target: &Target, setup: &Setup) -> Result<Solution> {
    match setup.kind {
        SolverKind::Cycle | SolverKind::CycleSor => setup.system.solve(target, &setup.solver),
        SolverKind::Newton => setup.system.solve_exact(target, &setup.solver),
    }
}

impl System {
    /// The exact path (`newton`) on this system, whatever its number of channels: dual Newton
    /// for the minimum-norm spectrum; where it does not finish, bounded least squares, which
    /// either reaches the target exactly (a sparser spectrum) or shows it is unreachable and
    /// gives the nearest reachable colour. A target of extreme magnitude is solved scaled into
    /// the normal range ([`crate::core::solve::scale`]).
    pub fn solve_exact(&self, target: &Target, settings: &SolverSettings) -> Result<Solution> {
        target.validate()?;
        match scale_of(target) {
            None => solve_newton(self, target, settings),
            Some(s) => {
                if let Some(far) =
                    solve_beyond_reach(self, target, settings, |t| solve_newton(self, t, settings))
                {
                    return far;
                }
                let threshold = settings.tolerance.threshold(target.norm());
                let solution = solve_newton(
                    &self.scaled(s),
                    &scaled_target(target, s),
                    &scaled_settings(settings, s),
                )?;
                unscale(solution, s, target, self, threshold)
            }
        }
    }
}

/// [`reconstruct`] for each of `targets`, in order, with the same results; the paper's cycle
/// solves them several at a time ([`crate::core::solve::lockstep`]).
pub fn reconstruct_many(targets: &[Target], setup: &Setup) -> Vec<Result<Solution>> {
    match setup.kind {
        SolverKind::Cycle | SolverKind::CycleSor => setup.system.solve_many(targets, &setup.solver),
        SolverKind::Newton => targets.iter().map(|t| reconstruct(t, setup)).collect(),
    }
}

/// [`reconstruct_many`] without the list: each result goes to `each` with its target's index as
/// soon as it is known, and `each` may hand the solution back for its buffers to be reused
/// ([`System::solve_each`]).
pub fn reconstruct_each(
    targets: &[Target],
    setup: &Setup,
    mut each: impl FnMut(usize, Result<Solution>) -> Option<Solution>,
) {
    match setup.kind {
        SolverKind::Cycle | SolverKind::CycleSor => {
            setup.system.solve_each(targets, &setup.solver, each)
        }
        SolverKind::Newton => {
            for (i, t) in targets.iter().enumerate() {
                each(i, reconstruct(t, setup));
            }
        }
    }
}

/// [`System::solve_exact`] for a target in the normal range.
fn solve_newton(system: &System, target: &Target, solver: &SolverSettings) -> Result<Solution> {
    target.validate()?;
    if target.0.len() != system.channels() {
        return Err(Error::Mismatch {
            what: "target components (one per response channel)".into(),
            expected: system.channels(),
            found: target.0.len(),
        });
    }
    let started = std::time::Instant::now();
    // (`prepare` refuses other constraints; this guards a `Setup` assembled by hand.)
    let (lo, hi) = system.constraint.bounds().ok_or_else(|| {
        Error::BadArgument(format!(
            "solver `newton` handles the constraints none, nonneg and box:LO,HI; got {}",
            system.constraint.specs().join(" ")
        ))
    })?;
    let threshold = solver.tolerance.threshold(target.norm());
    let a = system.response_matrix();
    let residual_of = |v: &[f64]| target.distance(&Achieved(system.colour(v)));
    // Aim a little below the threshold; accept whatever the recomputed residual says holds.
    let iterations = solver.max_steps.min(100);
    let newton = dual_newton(&a, &target.0, lo, hi, 0.5 * threshold, iterations);
    let (values, steps, reachability, from_bvls) = if residual_of(&newton.values) <= threshold {
        (newton.values, newton.iterations, None, false)
    } else {
        let r = bvls(&a, &target.0, lo, hi);
        let reach = Reachability {
            distance_lower_bound: distance_lower_bound(&a, &target.0, &r.nearest, lo, hi),
            nearest: r.nearest.clone(),
            distance: r.distance,
            spectrum: r.x.clone(),
        };
        // Keep whichever is nearer the target.
        let (values, from_bvls) = if residual_of(&r.x) <= residual_of(&newton.values) {
            (r.x, true)
        } else {
            (newton.values, false)
        };
        (
            values,
            newton.iterations + r.iterations,
            Some(reach),
            from_bvls,
        )
    };
    let achieved = Achieved(system.colour(&values));
    let residual = target.distance(&achieved);
    let status = if residual <= threshold {
        Status::Converged
    } else if reachability
        .as_ref()
        .is_some_and(|r| r.proves_unreachable(threshold))
    {
        Status::Infeasible
    } else {
        Status::Stalled
    };
    Ok(Solution {
        values,
        target: target.clone(),
        achieved,
        residual,
        threshold,
        steps,
        status,
        elapsed: started.elapsed(),
        reachability,
        // (Bounded least squares is part of this solver's method when it reaches the colour; for
        // an unreachable one, say that the spectrum is the nearest reachable.)
        finish: if from_bvls && status == Status::Infeasible {
            Finish::NearestReachable
        } else {
            Finish::Solver
        },
    })
}
