//! Mismatch bodies beyond one viewing under bounds, against the same independent solver: slope
//! limits, a colour fixed under two lights, flat bodies, and one status shared with
//! `reconstruct` for colours at the edge of what the constraint allows.

use super::body_checks::*;
use metamer::core::metamers::body::{mismatch_body, BodyOptions, BodyStatus};
use metamer::core::metamers::body_setup::{body_problem, rows_of};
use metamer::core::solve::control::Control;
use metamer::core::solve::{reconstruct, Settings, Status};
use metamer::core::spectra::Target;
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::sync::atomic::AtomicBool;

#[test]
fn slope_limited_bodies_match_an_independent_lp_solver() {
    // Box [0, 1] and |ΔS| ≤ 0.05 per 5 nm under D65, seen under F11; S ≥ 0 and |ΔS| ≤ 0.02
    // lights seen by the camera. Every vertex's spectrum keeps the slope limit too. (At
    // tolerance 1e-4, checked to 1e-4 of the size: 83-row programmes are slow in a debug build.)
    let mut rng = StdRng::seed_from_u64(1504);
    let mut s = setup("srgb", "reflectance:d65", "box:0,1");
    s = Settings {
        constraints: vec!["box:0,1".into(), "slope:0.05".into()],
        ..s.settings.clone()
    }
    .prepare()
    .unwrap();
    let target = s.space.target_of(&random_reflectance(&mut rng, 81));
    let f11 = second(&s, Some("f11"), None);
    check_sloped_body(&s, &target, &f11, (0.0, 1.0, 0.05), 60, (60, 500, 1e-4));
    let e = Settings {
        constraints: vec!["nonneg".into(), "slope:0.02".into()],
        ..setup("srgb", "emission", "nonneg").settings.clone()
    }
    .prepare()
    .unwrap();
    let camera = second(&e, None, Some("sigma-sd-merrill"));
    let target = e.space.target_of(&random_reflectance(&mut rng, 81));
    check_sloped_body(
        &e,
        &target,
        &camera,
        (0.0, f64::INFINITY, 0.02),
        61,
        (60, 500, 1e-4),
    );
}

#[test]
fn a_colour_fixed_under_two_lights_gives_the_body_of_both() {
    // A reflectance's colour under D65 and under A, seen under F11: every vertex keeps both
    // colours, the support is the 6-row programme's (microlp), and the body lies inside the
    // body of the D65 colour alone.
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let mut rng = StdRng::seed_from_u64(1505);
    let reflectance = random_reflectance(&mut rng, 81);
    let target = s.space.target_of(&reflectance);
    let under_a = second(&s, Some("a"), None);
    let colour_a = under_a.target_of(&reflectance);
    let f11 = second(&s, Some("f11"), None);
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    let problem = body_problem(&s, &target, &f11, &[(under_a.clone(), colour_a.clone())]).unwrap();
    let b = mismatch_body(&problem, BodyOptions::default(), &control).unwrap();
    assert_eq!(b.status, BodyStatus::Ok);
    assert_eq!(b.dimension, 3);
    assert!(b.refined());
    let rows: Vec<Vec<f64>> = rows_of(&s.space)
        .into_iter()
        .chain(rows_of(&under_a))
        .collect();
    let fixed: Vec<f64> = target.0.iter().chain(&colour_a.0).copied().collect();
    for spectrum in &b.spectra {
        for (got, want) in colour(&rows, spectrum).iter().zip(&fixed) {
            assert!(
                (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "{got} vs {want}"
            );
        }
    }
    let a2 = rows_of(&f11);
    for _ in 0..200 {
        let d = unit(&mut rng);
        let lp = reference(&rows, &fixed, 0.0, 1.0, &reading(&a2, &d)).expect("bounded");
        let mine = b
            .vertices
            .iter()
            .map(|v| d[0] * v[0] + d[1] * v[1] + d[2] * v[2])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((lp - mine).abs() <= 1e-6 * b.size, "{mine} vs {lp}");
    }
    let alone = body(&s, &target, &f11);
    assert!(b.volume < alone.volume, "{} vs {}", b.volume, alone.volume);
}

#[test]
fn a_colour_gets_the_same_status_from_the_body_as_from_reconstruct() {
    // The perfect white ρ ≡ 1 is a vertex of the box's solid; scaled up by 1 + δ it leaves it.
    // Wherever `reconstruct` converges (δ up to about the tolerance) the body exists, moved to the
    // nearest reachable colour by no more than the tolerance; wherever `reconstruct` proves the
    // colour out of reach the body is infeasible, with the same distance.
    for solver in ["cycle", "newton"] {
        let s = Settings {
            solver: solver.into(),
            ..setup("srgb", "reflectance:d65", "box:0,1").settings.clone()
        }
        .prepare()
        .unwrap();
        let f11 = second(&s, Some("f11"), None);
        let white = s.space.target_of(&[1.0; 81]);
        let mut seen = Vec::new();
        for delta in [-1e-3, 1e-12, 1e-9, 3e-7, 9e-7, 1.5e-6, 1e-5, 1e-3] {
            let t = Target(white.0.iter().map(|v| v * (1.0 + delta)).collect());
            let sol = reconstruct(&t, &s).unwrap();
            let b = body(&s, &t, &f11);
            seen.push((delta, sol.status));
            match sol.status {
                Status::Converged => {
                    assert_eq!(b.status, BodyStatus::Ok, "{solver} δ = {delta}");
                    assert!(b.target_moved_by <= sol.threshold, "{solver} δ = {delta}");
                }
                Status::Infeasible => {
                    assert_eq!(b.status, BodyStatus::Infeasible, "{solver} δ = {delta}");
                    let reach = sol.reachability.unwrap();
                    assert_eq!(
                        b.infeasible_distance,
                        Some((reach.distance_lower_bound, reach.distance))
                    );
                }
                other => panic!("{solver} δ = {delta}: {other:?}"),
            }
        }
        // Both sides of the line were crossed, and a colour a hair outside the solid was among
        // the converged ones.
        assert!(
            seen.iter().any(|(_, st)| *st == Status::Infeasible),
            "{seen:?}"
        );
        assert!(
            seen.iter()
                .any(|(d, st)| *d > 1e-9 && *st == Status::Converged),
            "{seen:?}"
        );
    }
}

#[test]
fn a_body_seen_partly_through_the_first_viewing_is_a_refined_polygon() {
    // Seen through viewing 1's own first curve and F11's other two, the first coordinate of every
    // metamer's colour is the target's: the body is a flat polygon in the other two, refined
    // edge by edge (the 2-D path), and its support in any in-plane direction is microlp's.
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let f11 = second(&s, Some("f11"), None);
    let mut rng = StdRng::seed_from_u64(1506);
    let target = s.space.target_of(&random_reflectance(&mut rng, 81));
    let a1 = rows_of(&s.space);
    let mut problem = body_problem(&s, &target, &f11, &[]).unwrap();
    problem.seen_rows[0] = a1[0].clone();
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    let b = mismatch_body(&problem, BodyOptions::default(), &control).unwrap();
    assert_eq!(b.status, BodyStatus::Ok);
    assert_eq!(b.dimension, 2);
    assert!(b.refined(), "{} edges unverified", b.unverified_facets);
    assert_eq!(b.volume, 0.0);
    assert!(b.vertices.len() >= 8, "{} vertices", b.vertices.len());
    // A fan over the polygon, once: V − 2 triangles.
    assert_eq!(b.faces.len(), b.vertices.len() - 2);
    let seen = problem.seen_rows.clone();
    for (v, spectrum) in b.vertices.iter().zip(&b.spectra) {
        assert!(
            (v[0] - target.0[0]).abs() <= 1e-9,
            "{} vs {}",
            v[0],
            target.0[0]
        );
        assert!(spectrum.iter().all(|x| (0.0..=1.0).contains(x)));
        for (got, want) in colour(&a1, spectrum).iter().zip(&target.0) {
            assert!((got - want).abs() <= 1e-9 * (1.0 + want.abs()));
        }
        for (got, want) in colour(&seen, spectrum).iter().zip(v) {
            assert!((got - want).abs() <= 1e-9);
        }
    }
    for _ in 0..100 {
        let u = unit(&mut rng);
        let n = (u[1] * u[1] + u[2] * u[2]).sqrt();
        let d = [0.0, u[1] / n, u[2] / n];
        let lp = reference(&a1, &target.0, 0.0, 1.0, &reading(&seen, &d)).unwrap();
        let mine = b
            .vertices
            .iter()
            .map(|v| d[1] * v[1] + d[2] * v[2])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(mine <= lp + 1e-9 * b.size, "{mine} > {lp}");
        assert!(
            lp - mine <= 1e-6 * b.size,
            "short by {} of {}",
            lp - mine,
            b.size
        );
    }
}
