//! The stress suite: stiff and extreme targets for every solver, with what each run reported.
//!
//! Groups:
//! - `monochromatic`: the colour of a unit spike at every grid wavelength (a non-negative spectrum
//!   reaches it by construction), normalised to ‖t‖ = 1, for each built-in response set, emission, S ≥ 0;
//! - `gamut-emission` / `gamut-reflectance`: the corners (R, G, B, C, M, Y, W) of sRGB, Rec.2020 and
//!   ProPhoto RGB as linear-sRGB targets, emitted (S ≥ 0) and as reflectances under D65 (0 ≤ ρ ≤ 1);
//! - `scale`: black, a ColorChecker colour times 1e-12 and times 1e6, and negative components;
//! - `conditioning`: two Gaussian bases 1 nm apart, and the cone fundamentals (whose L and M overlap);
//! - `tolerance`: ε = 1e-15 relative;
//! - `extreme-scale`: a grey (0.3, 0.4, 0.5) times 1e-300, 1e-200, …, 1e300, emitted (S ≥ 0) and as
//!   a reflectance (0 ≤ ρ ≤ 1, unreachable above 1);
//! - `out-of-gamut-reflectance`: the measured reflectances (CIE 224:2017's 99 samples, the
//!   ColorChecker) whose linear-sRGB colour under D65 has a negative component, as targets of the
//!   plausible preset (least-slope:500, box:0,1): reachable by construction.
//!
//! Every run uses the product's defaults, the bounded least-squares fallback included
//! ([`crate::core::solve::Finish`]): a promise is that no colour reachable by construction ends
//! `stalled` under bounds.
//!
//! Errors (ε = 0, NaN, ∞) are not runs; the tests check them separately.

use crate::core::error::Result;
use crate::core::names::Choice;
use crate::core::solve::cycle::{Solution, Status};
use crate::core::solve::reconstruct::{reconstruct, Settings, SolverKind};
use crate::core::spectra::builtin::{self, RESPONSES};
use crate::core::spectra::space::Target;
use crate::core::spectra::srgb::{rgb_to_xyz_matrix, xyz_to_srgb_matrix};
use nalgebra::Vector3;

/// One stress target with its settings.
#[derive(Debug, Clone, PartialEq)]
pub struct StressCase {
    /// The group (module doc).
    pub group: &'static str,
    /// What the case is, e.g. `cie1931-xyz 555 nm`.
    pub name: String,
    /// The settings (the solver is set per run).
    pub settings: Settings,
    /// The target.
    pub target: Target,
    /// True when the target is reachable by construction (the colour of an allowed spectrum).
    pub reachable_by_construction: bool,
}

/// What one solver reported on one case.
#[derive(Debug, Clone, PartialEq)]
pub struct StressRun {
    /// The case.
    pub case: StressCase,
    /// The solver's name.
    pub solver: &'static str,
    /// The solution (recomputed colour and residual).
    pub solution: Solution,
}

/// An RGB space: its name, the xy of its primaries, the xy of its white.
type RgbSpaceDef = (&'static str, [[f64; 2]; 3], [f64; 2]);

/// The standard RGB spaces whose gamut corners are tried.
const SPACES: &[RgbSpaceDef] = &[
    (
        "sRGB",
        [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]],
        [0.3127, 0.3290],
    ),
    (
        "Rec.2020",
        [[0.708, 0.292], [0.170, 0.797], [0.131, 0.046]],
        [0.3127, 0.3290],
    ),
    (
        "ProPhoto",
        [[0.7347, 0.2653], [0.1596, 0.8404], [0.0366, 0.0001]],
        [0.3457, 0.3585],
    ),
];

fn settings(response: &str, mode: &str, constraint: &str) -> Settings {
    Settings {
        response: response.into(),
        mode: mode.into(),
        constraints: vec![constraint.into()],
        ..Settings::default()
    }
}

/// Every case of the suite.
pub fn cases() -> Result<Vec<StressCase>> {
    let mut out = Vec::new();
    // Every built-in set but the later CIE observers (1964 10°, 2015 2° and 10°): smooth x̄ȳz̄
    // like the 1931 one, they add 239 monochromatic cases of the same kind and no new stiffness;
    // their frames are tested against colour-science in tests/core/observer_frames.rs.
    let later_observers = ["cie1964-xyz", "cie2015-2-xyz", "cie2015-10-xyz"];
    for (name, _) in RESPONSES
        .iter()
        .filter(|(n, _)| !later_observers.contains(n))
    {
        let s = settings(name, "emission", "nonneg");
        let setup = s.prepare()?;
        let a = setup.system.response_matrix();
        for (i, nm) in setup.settings.grid.wavelengths_nm().iter().enumerate() {
            let col: Vec<f64> = a.iter().map(|row| row[i]).collect();
            let norm = col.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm == 0.0 {
                continue; // the camera sees nothing there: no colour to reach
            }
            out.push(StressCase {
                group: "monochromatic",
                name: format!("{name} {nm} nm"),
                settings: s.clone(),
                target: Target(col.iter().map(|v| v / norm).collect()),
                reachable_by_construction: true,
            });
        }
    }
    let corners = [
        ("R", [1.0, 0.0, 0.0]),
        ("G", [0.0, 1.0, 0.0]),
        ("B", [0.0, 0.0, 1.0]),
        ("C", [0.0, 1.0, 1.0]),
        ("M", [1.0, 0.0, 1.0]),
        ("Y", [1.0, 1.0, 0.0]),
        ("W", [1.0, 1.0, 1.0]),
    ];
    for (space, primaries, white) in SPACES {
        let to_xyz = rgb_to_xyz_matrix(*primaries, *white);
        for (corner, rgb) in corners {
            let lin = xyz_to_srgb_matrix() * to_xyz * Vector3::from(rgb);
            let t = Target(lin.iter().copied().collect());
            for (group, mode, constraint) in [
                ("gamut-emission", "emission", "nonneg"),
                ("gamut-reflectance", "reflectance:d65", "box:0,1"),
            ] {
                out.push(StressCase {
                    group,
                    name: format!("{space} {corner}"),
                    settings: settings("srgb", mode, constraint),
                    target: t.clone(),
                    reachable_by_construction: false,
                });
            }
        }
    }
    let base = settings("srgb", "reflectance:d65", "nonneg");
    let setup = base.prepare()?;
    let chart = builtin::reflectances("colorchecker")?.on_grid(&setup.settings.grid);
    let orange = setup.space.target_of(&chart.values[6]);
    let scaled = |k: f64| Target(orange.0.iter().map(|v| v * k).collect());
    for (name, target, reachable) in [
        ("black", Target(vec![0.0; 3]), true),
        ("orange × 1e-12", scaled(1e-12), true),
        ("orange × 1e6", scaled(1e6), true),
        (
            "negative (−0.1, 0.2, 0.3)",
            Target(vec![-0.1, 0.2, 0.3]),
            false,
        ),
    ] {
        out.push(StressCase {
            group: "scale",
            name: name.into(),
            settings: base.clone(),
            target,
            reachable_by_construction: reachable,
        });
    }
    let near = Settings {
        basis: "gaussian:550/20,551/20,450/20".into(),
        ..base.clone()
    };
    let lms = settings("lms", "reflectance:d65", "nonneg");
    let lms_orange = lms.prepare()?.space.target_of(&chart.values[6]);
    out.push(StressCase {
        group: "conditioning",
        name: "Gaussian bases 550/551/450 nm".into(),
        settings: near,
        target: orange.clone(),
        reachable_by_construction: true,
    });
    out.push(StressCase {
        group: "conditioning",
        name: "cone fundamentals (L and M overlap)".into(),
        settings: lms,
        target: lms_orange,
        reachable_by_construction: true,
    });
    for e in (-6..=6).map(|k| 50 * k) {
        let k = 10f64.powi(e);
        for (mode, constraint, reachable) in [
            ("emission", "nonneg", true),
            ("reflectance:d65", "box:0,1", e <= 0),
        ] {
            out.push(StressCase {
                group: "extreme-scale",
                name: format!("grey × 1e{e} ({mode}, {constraint})"),
                settings: settings("srgb", mode, constraint),
                target: Target(vec![0.3 * k, 0.4 * k, 0.5 * k]),
                reachable_by_construction: reachable,
            });
        }
    }
    let preset = Settings {
        basis: "least-slope:500".into(),
        ..settings("srgb", "reflectance:d65", "box:0,1")
    };
    let preset_space = preset.prepare()?.space;
    for (set, _) in builtin::REFLECTANCES {
        let measured = builtin::reflectances(set)?.on_grid(preset_space.grid());
        for (label, rho) in measured.labels.iter().zip(&measured.values) {
            let t = preset_space.target_of(rho);
            if t.0.iter().any(|v| *v < 0.0) {
                out.push(StressCase {
                    group: "out-of-gamut-reflectance",
                    name: format!("{set} {label}"),
                    settings: preset.clone(),
                    target: t,
                    reachable_by_construction: true,
                });
            }
        }
    }
    out.push(StressCase {
        group: "tolerance",
        name: "relative ε = 1e-15".into(),
        settings: Settings {
            rel_eps: Some(1e-15),
            ..base
        },
        target: orange,
        reachable_by_construction: true,
    });
    Ok(out)
}

/// The solvers that apply to a case: every one, except `newton` where a constraint is not a bound.
pub fn solvers_for(case: &StressCase) -> Vec<SolverKind> {
    let mut v = vec![SolverKind::Cycle, SolverKind::CycleSor];
    let bounds_only = case
        .settings
        .constraints
        .iter()
        .all(|c| c == "none" || c == "nonneg" || c.starts_with("box:"));
    if bounds_only && case.settings.basis == "response" {
        v.push(SolverKind::Newton);
    }
    v
}

/// Runs one case with one solver.
pub fn run(case: &StressCase, solver: SolverKind) -> Result<StressRun> {
    let settings = Settings {
        solver: solver.name().into(),
        ..case.settings.clone()
    };
    let setup = settings.prepare()?;
    Ok(StressRun {
        case: case.clone(),
        solver: solver.name(),
        solution: reconstruct(&case.target, &setup)?,
    })
}

/// Whether a run kept the suite's promises: no NaN or ∞ anywhere (spectrum, colour, residual,
/// reachability), no step beyond the cap, a spectrum within its constraint, `converged` exactly
/// when the recomputed residual is within the tolerance, `infeasible` whenever the target is proven
/// unreachable and never for one reachable by construction, and never `stalled` on a target
/// reachable by construction under bounds (the fallback finishes those). Returns what is wrong,
/// if anything.
pub fn check(run: &StressRun) -> Option<String> {
    let s = &run.solution;
    if s.values.iter().chain(&s.achieved.0).any(|v| !v.is_finite()) || !s.residual.is_finite() {
        return Some("a non-finite value in the output".into());
    }
    if s.steps > run.case.settings.max_steps {
        return Some(format!("{} steps beyond the cap", s.steps));
    }
    let holds = s.residual <= s.threshold;
    if let Some(r) = &s.reachability {
        if r.nearest.iter().chain(&r.spectrum).any(|v| !v.is_finite())
            || !r.distance.is_finite()
            || !r.distance_lower_bound.is_finite()
        {
            return Some("a non-finite value in the reachability".into());
        }
        if r.proves_unreachable(s.threshold) && s.status != Status::Infeasible {
            return Some(format!(
                "proven unreachable but reported {}",
                s.status.name()
            ));
        }
    }
    if holds && s.status != Status::Converged {
        return Some(format!(
            "within the tolerance but reported {}",
            s.status.name()
        ));
    }
    // The spectrum is within the constraint (checked through the settings' own chain).
    if let Ok(setup) = run.case.settings.prepare() {
        let violation = setup
            .system
            .constraint
            .violation(&s.values, setup.system.grid());
        let scale = 1.0 + s.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if violation > 1e-9 * scale {
            return Some(format!(
                "the spectrum breaks its constraint by {violation:e}"
            ));
        }
    }
    match s.status {
        Status::Converged if !holds => Some("converged claimed above the tolerance".into()),
        Status::Infeasible if run.case.reachable_by_construction => {
            Some("infeasible claimed for a reachable target".into())
        }
        Status::Stalled
            if run.case.reachable_by_construction
                && run.case.settings.fallback
                && s.reachability.is_some() =>
        {
            Some(
                "stalled on a reachable target under bounds (the fallback should finish it)".into(),
            )
        }
        _ => None,
    }
}
