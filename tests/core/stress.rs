//! The stress suite (`src/core/report/stress.rs`): stiff and extreme targets, every solver, and the
//! promises of issue 4 — no NaN, honest statuses, bounded work, and the exact path reaching every
//! monochromatic colour.

use metamer::core::report::stress::{cases, check, run, solvers_for};
use metamer::core::solve::{reconstruct, Settings, SolverKind};
use metamer::core::solve::{Finish, Status};
use metamer::core::spectra::Target;

#[test]
fn every_run_keeps_the_promises() {
    let cases = cases().unwrap();
    assert!(cases.len() > 400);
    for case in &cases {
        for solver in solvers_for(case) {
            let r = run(case, solver).unwrap();
            assert_eq!(check(&r), None, "{} {} {}", case.group, case.name, r.solver);
            // The residual is the one of the returned spectrum, recomputed here.
            let setup = case.settings.prepare().unwrap();
            let achieved = setup.space.achieved(&r.solution.values).0;
            // (The library's overflow-safe norm, so that 1e300 targets do not overflow.)
            let residual = metamer::core::spectra::space::euclidean(
                case.target.0.iter().zip(&achieved).map(|(t, a)| t - a),
            );
            assert!((residual - r.solution.residual).abs() <= 1e-12 * (1.0 + case.target.norm()));
            // The paper's cycle never spins to the cap: it stops as stalled first.
            if solver == SolverKind::Cycle {
                assert_ne!(
                    r.solution.status,
                    Status::StepCap,
                    "{} {}",
                    case.group,
                    case.name
                );
            }
        }
    }
}

#[test]
fn the_exact_path_reaches_every_monochromatic_colour() {
    let cases: Vec<_> = cases()
        .unwrap()
        .into_iter()
        .filter(|c| c.group == "monochromatic")
        .collect();
    assert!(cases.len() > 350);
    for case in &cases {
        let r = run(case, SolverKind::Newton).unwrap();
        assert_eq!(
            r.solution.status,
            Status::Converged,
            "{}: {:?}",
            case.name,
            r.solution.residual
        );
        assert!(r.solution.residual <= 1e-6 * case.target.norm());
        assert!(r.solution.values.iter().all(|&v| v >= 0.0));
    }
}

#[test]
fn where_the_cycle_stalls_it_says_so_early_with_its_true_residual() {
    let case = cases()
        .unwrap()
        .into_iter()
        .find(|c| c.name == "cie1931-xyz 520 nm")
        .unwrap();
    // The cycle's own answer (no fallback): a stall, said early.
    let own = metamer::core::report::stress::StressCase {
        settings: Settings {
            fallback: false,
            ..case.settings.clone()
        },
        ..case.clone()
    };
    let r = run(&own, SolverKind::Cycle).unwrap();
    assert_eq!(r.solution.status, Status::Stalled);
    assert_eq!(r.solution.finish, Finish::Solver);
    assert!(r.solution.residual > r.solution.threshold);
    assert!(
        r.solution.steps < case.settings.max_steps / 2,
        "{} steps",
        r.solution.steps
    );
    // And the target was reachable (a spike at 520 nm), which the reachability test confirms.
    let reach = r.solution.reachability.expect("decided for S ≥ 0");
    assert!(reach.distance_lower_bound <= r.solution.threshold);
    // By default the stall is finished: the least change to the cycle's spectrum reaches the
    // colour, and says so.
    let r = run(&case, SolverKind::Cycle).unwrap();
    assert_eq!(
        (r.solution.status, r.solution.finish),
        (Status::Converged, Finish::LeastChange)
    );
    assert!(r.solution.residual <= r.solution.threshold);
}

#[test]
fn unreachable_targets_are_infeasible_with_the_nearest_colour() {
    let all = cases().unwrap();
    let case = all
        .iter()
        .find(|c| c.group == "gamut-reflectance" && c.name == "Rec.2020 G")
        .unwrap();
    for solver in [SolverKind::Cycle, SolverKind::CycleSor, SolverKind::Newton] {
        let r = run(case, solver).unwrap();
        assert_eq!(r.solution.status, Status::Infeasible, "{}", r.solver);
        let reach = r.solution.reachability.unwrap();
        assert!(reach.distance_lower_bound > r.solution.threshold);
        assert!(reach.distance >= reach.distance_lower_bound - 1e-12);
        // The nearest colour is the colour of a spectrum within [0, 1].
        assert!(reach
            .spectrum
            .iter()
            .all(|&v| (-1e-12..=1.0 + 1e-12).contains(&v)));
        let setup = case.settings.prepare().unwrap();
        let colour = setup.space.achieved(&reach.spectrum).0;
        for (a, b) in colour.iter().zip(&reach.nearest) {
            assert!((a - b).abs() < 1e-9);
        }
    }
}

#[test]
fn over_relaxation_converges_on_the_colorchecker_too() {
    let chart = metamer::core::spectra::builtin::reflectances("colorchecker").unwrap();
    let steps = |solver: &str| -> usize {
        let setup = Settings {
            mode: "reflectance:d65".into(),
            solver: solver.into(),
            ..Settings::default()
        }
        .prepare()
        .unwrap();
        let patches = chart.on_grid(&setup.settings.grid);
        patches
            .values
            .iter()
            .map(|rho| {
                let s = reconstruct(&setup.space.target_of(rho), &setup).unwrap();
                assert_eq!(s.status, Status::Converged, "{solver}");
                s.steps
            })
            .sum()
    };
    // Both converge on every patch (asserted above). Under the S ≥ 0 clamp over-relaxation saves
    // little or nothing; `metamer report` shows the step counts side by side. They are two
    // methods, not one run twice (ω itself: solver_contracts.rs).
    let (plain, sor) = (steps("cycle"), steps("cycle-sor"));
    assert_ne!(plain, sor);
}

#[test]
fn degenerate_tolerances_and_targets_are_errors() {
    for (eps, rel) in [(Some(0.0), None), (None, Some(0.0))] {
        assert!(Settings {
            eps,
            rel_eps: rel,
            ..Settings::default()
        }
        .prepare()
        .is_err());
    }
    for solver in ["cycle", "cycle-sor", "newton"] {
        let setup = Settings {
            solver: solver.into(),
            ..Settings::default()
        }
        .prepare()
        .unwrap();
        for bad in [f64::NAN, f64::INFINITY] {
            assert!(
                reconstruct(&Target(vec![bad, 0.1, 0.1]), &setup).is_err(),
                "{solver}"
            );
        }
    }
    // The exact path refuses constraints it cannot handle, by name.
    let e = Settings {
        solver: "newton".into(),
        constraints: vec!["smooth:10".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap_err()
    .to_string();
    assert!(e.contains("newton") && e.contains("smooth:10"), "{e}");
}

#[test]
fn a_box_around_zero_is_searched_not_assumed_optimal() {
    // With LO < 0 < HI every sample starts inside the box; the nearest-colour search must still move.
    let setup = Settings {
        constraints: vec!["box:-1,1".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let target = Target(vec![0.02, 0.03, 0.01]);
    let reach = setup.system.reachability(&target).unwrap();
    assert!(reach.distance < 1e-9, "{}", reach.distance);
    assert!(reach.spectrum.iter().all(|&v| (-1.0..=1.0).contains(&v)));
}

#[test]
fn a_box_without_zero_holds_from_the_first_step() {
    // S₀ = 0 is outside box:0.1,1, so it is constrained before anything else; black is then
    // unreachable (every allowed reflectance reflects at least 10 %), which is proven.
    let setup = Settings {
        constraints: vec!["box:0.1,1".into()],
        mode: "reflectance:d65".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let sol = reconstruct(&Target(vec![0.0; 3]), &setup).unwrap();
    assert!(
        sol.values.iter().all(|&v| (0.1..=1.0).contains(&v)),
        "{:?}",
        sol.values
    );
    assert_eq!(sol.status, Status::Infeasible);
}

#[test]
fn a_huge_smoothing_width_is_handled() {
    let setup = Settings {
        constraints: vec!["smooth:1e300".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let sol = reconstruct(&Target(vec![0.2, 0.2, 0.2]), &setup).unwrap();
    assert!(sol.values.iter().all(|v| v.is_finite()));
}
