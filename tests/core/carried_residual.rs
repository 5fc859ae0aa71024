//! The cycle's carried residual (`src/core/solve/step.rs`) against the paper's arithmetic, the
//! residual recomputed from S after every step (`Run::recomputing`): on the stress suite's
//! targets and the ColorChecker, under every constraint kernel, the same steps, the same status
//! and the same spectrum to 1e-12 relative.

use crate::shared::colorchecker;
use metamer::core::report::stress::cases;
use metamer::core::solve::scale::{scale_of, scaled_settings, scaled_target};
use metamer::core::solve::{Settings, Setup, Status};
use metamer::core::spectra::Target;

/// Both runs of `target` under `setup` (scaled into the normal range, as `System::solve` does, when
/// its magnitude needs it): (steps, status, spectrum) carried and recomputed.
fn both(setup: &Setup, target: &Target) -> [(usize, Option<Status>, Vec<f64>); 2] {
    let (system, target, settings) = match scale_of(target) {
        None => (setup.system.clone(), target.clone(), setup.solver),
        Some(s) => (
            setup.system.scaled(s),
            scaled_target(target, s),
            scaled_settings(&setup.solver, s),
        ),
    };
    let mut carried = system.run(&target, &settings).unwrap();
    let mut recomputed = system.run(&target, &settings).unwrap().recomputing();
    while carried.advance() {}
    while recomputed.advance() {}
    [carried, recomputed].map(|r| (r.steps(), r.status(), r.values().to_vec()))
}

/// Asserts the two runs agree (module doc); returns the steps, so a caller can check the runs did work.
fn agree(setup: &Setup, target: &Target, what: &str) -> usize {
    let [(steps, status, carried), (steps_ref, status_ref, reference)] = both(setup, target);
    let size = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, (a, b)) in carried.iter().zip(&reference).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * size,
            "{what}: sample {i}: {a} carried, {b} recomputed"
        );
    }
    // The same status, and the same steps; except that where the tolerance lies at rounding
    // level (the stress suite asks for 1e-15), the last bits of a sum decide on which step the
    // residual first passes it, and both runs are then converged at the same spectrum.
    assert_eq!(status, status_ref, "{what}");
    let at_rounding = status == Some(Status::Converged) && steps.abs_diff(steps_ref) <= 4;
    assert!(
        steps == steps_ref || at_rounding,
        "{what}: {steps} steps, {steps_ref} recomputing"
    );
    steps
}

#[test]
fn the_stress_suite_takes_the_same_steps_to_the_same_spectra() {
    let mut steps = 0;
    let mut kernels = std::collections::BTreeSet::new();
    for case in cases().unwrap() {
        for solver in ["cycle", "cycle-sor"] {
            let settings = Settings {
                solver: solver.into(),
                ..case.settings.clone()
            };
            let setup = settings.prepare().unwrap();
            kernels.insert(settings.constraints.join(" "));
            steps += agree(
                &setup,
                &case.target,
                &format!("{} {} {solver}", case.group, case.name),
            );
        }
    }
    assert!(steps > 10_000, "{steps} steps in all");
    // S ≥ 0 and a box both took part (the ColorChecker test adds no constraint and a chain).
    assert!(kernels.len() >= 2, "{kernels:?}");
}

#[test]
fn the_colorchecker_takes_the_same_steps_to_the_same_spectra() {
    for (mode, constraints) in [
        ("reflectance:d65", vec!["nonneg"]),
        ("reflectance:d65", vec!["box:0,1"]),
        ("reflectance:a", vec!["none"]),
        ("emission", vec!["nonneg"]),
        ("reflectance:d65", vec!["box:0,1", "smooth:10"]),
    ] {
        let setup = Settings {
            mode: mode.into(),
            constraints: constraints.iter().map(|c| c.to_string()).collect(),
            ..Settings::default()
        }
        .prepare()
        .unwrap();
        for (i, target) in colorchecker(&setup).iter().enumerate() {
            let steps = agree(&setup, target, &format!("{mode} {constraints:?} patch {i}"));
            assert!(steps > 0);
        }
    }
}

/// What the carried residual promises step by step, on an unconstrained run (the kernel that
/// carries it): within a sweep it is the residual recomputed from the spectrum to a few units of
/// rounding of ‖t‖, and at every sweep's end it is that residual exactly (the stall rule reads it).
#[test]
fn the_carried_residual_is_the_recomputed_one_to_rounding_and_exact_at_each_sweep_end() {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["none".into()],
        // Far below reach, so that runs go on for many sweeps and rounding could gather.
        rel_eps: Some(1e-300),
        max_steps: 600,
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let n = setup.system.channels();
    let mut checked = 0;
    for (i, target) in colorchecker(&setup).into_iter().enumerate() {
        let size = target.norm();
        let mut run = setup.system.run(&target, &setup.solver).unwrap();
        while let Some(report) = run.next() {
            let achieved = setup.system.response.response(run.values());
            let recomputed: Vec<f64> = target.0.iter().zip(&achieved).map(|(t, a)| t - a).collect();
            if report.step % n == 0 {
                assert_eq!(
                    report.residual, recomputed,
                    "patch {i}, step {}",
                    report.step
                );
            } else {
                for (c, r) in report.residual.iter().zip(&recomputed) {
                    assert!(
                        (c - r).abs() <= 1e-13 * size,
                        "patch {i}, step {}: carried {c}, recomputed {r}",
                        report.step
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked > 24 * 30, "{checked} steps checked");
}
