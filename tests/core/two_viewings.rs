//! A target under two viewings (the paper's "more than three channels"): the stacked 6-channel
//! cycle, and `newton` on the same system, hit both colours to ε inside the mismatch body and
//! read `infeasible` outside it.

use metamer::core::metamers::body::{mismatch_body, BodyOptions};
use metamer::core::metamers::body_setup::{body_problem, OtherViewing};
use metamer::core::metamers::two_viewings::{
    solve_two_viewings, solve_two_viewings_traced, MAX_TRACE,
};
use metamer::core::solve::control::Control;
use metamer::core::solve::{Settings, Setup, Status};
use metamer::core::spectra::space::ResponseSpace;
use metamer::core::spectra::Target;
use std::sync::atomic::AtomicBool;

fn setup(solver: &str) -> Setup {
    Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into()],
        solver: solver.into(),
        max_steps: 2_000_000,
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

fn under(setup: &Setup, light: &str) -> ResponseSpace {
    OtherViewing {
        illuminant: Some(light.into()),
        response: None,
    }
    .space(setup)
    .unwrap()
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn a_point_inside_the_body_is_hit_under_both_viewings() {
    for solver in ["cycle", "newton"] {
        inside_is_hit(solver);
    }
}

fn inside_is_hit(solver: &str) {
    let s = setup(solver);
    let f11 = under(&s, "f11");
    let t1 = Target(vec![0.3, 0.2, 0.1]);
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    let problem = body_problem(&s, &t1, &f11, &[]).unwrap();
    let body = mismatch_body(&problem, BodyOptions::default(), &control).unwrap();
    // Points inside: the centroid of the vertices, and halfway from it to a few vertices.
    let n = body.vertices.len() as f64;
    let centre: Vec<f64> = (0..3)
        .map(|k| body.vertices.iter().map(|v| v[k]).sum::<f64>() / n)
        .collect();
    let step = body.vertices.len() / 5;
    let mut inside = vec![centre.clone()];
    for v in body.vertices.iter().step_by(step.max(1)).take(5) {
        inside.push((0..3).map(|k| 0.5 * (centre[k] + v[k])).collect());
    }
    for t2 in inside {
        let sol = solve_two_viewings(&s, &t1, &f11, &Target(t2.clone())).unwrap();
        assert_eq!(
            sol.status,
            Status::Converged,
            "{solver} {t2:?}: {:?}",
            sol.status
        );
        // Recomputed under each viewing, not taken from the solver's own numbers.
        let got1 = s.space.achieved(&sol.values).0;
        let got2 = f11.achieved(&sol.values).0;
        let whole = distance(
            &[got1.clone(), got2.clone()].concat(),
            &[t1.0.clone(), t2.clone()].concat(),
        );
        assert!(
            whole <= sol.threshold * (1.0 + 1e-9),
            "{whole} > {}",
            sol.threshold
        );
        assert!(sol.values.iter().all(|v| (0.0..=1.0).contains(v)));
        assert!(distance(&got1, &t1.0) <= sol.threshold);
        assert!(distance(&got2, &t2) <= sol.threshold);
    }
}

#[test]
fn a_point_outside_the_body_is_infeasible_with_its_distance() {
    for solver in ["cycle", "newton"] {
        let s = setup(solver);
        let f11 = under(&s, "f11");
        let t1 = Target(vec![0.3, 0.2, 0.1]);
        // Under F11 no reflectance with this D65 colour is three times as bright.
        let sol = solve_two_viewings(&s, &t1, &f11, &Target(vec![0.9, 0.6, 0.3])).unwrap();
        assert_eq!(sol.status, Status::Infeasible, "{solver}");
        let reach = sol.reachability.expect("a distance");
        assert!(
            reach.distance_lower_bound > 0.1,
            "{solver}: {:?}",
            reach.distance_lower_bound
        );
        assert!(
            sol.values.iter().all(|v| (0.0..=1.0).contains(v)),
            "{solver}"
        );
    }
}

#[test]
fn the_traced_solve_is_the_same_solve_with_its_convergence() {
    // Inside (converges), outside (infeasible) and a run long enough to be thinned.
    for (solver, t2, rel_eps) in [
        ("cycle", vec![0.29, 0.21, 0.09], 1e-6),
        ("cycle", vec![0.9, 0.6, 0.3], 1e-6),
        ("cycle", vec![0.29, 0.21, 0.09], 1e-13),
        ("newton", vec![0.29, 0.21, 0.09], 1e-6),
    ] {
        let s = Settings {
            rel_eps: Some(rel_eps),
            ..setup(solver).settings.clone()
        }
        .prepare()
        .unwrap();
        let f11 = under(&s, "f11");
        let (t1, t2) = (Target(vec![0.3, 0.2, 0.1]), Target(t2));
        let plain = solve_two_viewings(&s, &t1, &f11, &t2).unwrap();
        let (traced, trace) = solve_two_viewings_traced(&s, &t1, &f11, &t2).unwrap();
        assert_eq!(traced.values, plain.values, "{solver} {t2:?}");
        assert_eq!(
            (traced.steps, traced.status, traced.residual),
            (plain.steps, plain.status, plain.residual)
        );
        // From step 0 at ‖t‖ to the final step at the recomputed residual, steps rising.
        let norm = distance(&[t1.0.clone(), t2.0.clone()].concat(), &[0.0; 6]);
        assert_eq!(trace[0], [0.0, norm]);
        assert_eq!(*trace.last().unwrap(), [plain.steps as f64, plain.residual]);
        assert!(trace
            .windows(2)
            .all(|w| w[0][0] < w[1][0] || w[1][0] == plain.steps as f64));
        assert!(trace.len() <= MAX_TRACE + 2, "{}", trace.len());
        if solver == "cycle" && plain.steps > 4 * MAX_TRACE {
            assert!(
                trace.len() > MAX_TRACE / 2,
                "thinned too far: {}",
                trace.len()
            );
        }
    }
}

#[test]
fn two_viewings_refuse_what_they_cannot_solve() {
    let s = setup("cycle");
    let f11 = under(&s, "f11");
    let d65 = under(&s, "d65");
    // The same viewing twice: the stacked curves are collinear in pairs.
    assert!(solve_two_viewings(
        &s,
        &Target(vec![0.3, 0.2, 0.1]),
        &d65,
        &Target(vec![0.3, 0.2, 0.1])
    )
    .is_err());
    let wrong = solve_two_viewings(
        &s,
        &Target(vec![0.3, 0.2, 0.1]),
        &f11,
        &Target(vec![0.3, 0.2]),
    )
    .unwrap_err();
    assert!(wrong.to_string().contains("second viewing"), "{wrong}");
}
