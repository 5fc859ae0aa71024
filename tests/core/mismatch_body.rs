//! The metamer mismatch body against an independent linear-programming solver (microlp, a
//! simplex of its own, on programmes written out here from the curves and the limits).
//!
//! What must hold (issue 15): every vertex is the colour of an allowed spectrum with the target's
//! colour; the body's support in random directions equals the LP optimum to 1e-6 of its size; its
//! volume is at least that of the hull of many LP optima; degenerate and empty bodies say so.

use super::body_checks::*;
use metamer::core::metamers::body::{mismatch_body, BodyOptions, BodyStatus};
use metamer::core::metamers::body_setup::{body_problem, rows_of, solid_problem};
use metamer::core::metamers::support::{Feasibility, Support, SupportLp};
use metamer::core::solve::control::Control;
use metamer::core::solve::Settings;
use metamer::core::spectra::Target;
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::sync::atomic::AtomicBool;

#[test]
fn reflectance_bodies_match_an_independent_lp_solver() {
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let mut rng = StdRng::seed_from_u64(1501);
    for (k, light) in ["f11", "a", "f2"].iter().enumerate() {
        let target = s.space.target_of(&random_reflectance(&mut rng, 81));
        check_body(
            &s,
            &target,
            &second(&s, Some(light), None),
            0.0,
            1.0,
            40 + k as u64,
        );
    }
}

#[test]
fn emission_bodies_seen_by_a_camera_match_an_independent_lp_solver() {
    // S ≥ 0 light, matched by the sRGB observer, seen by a camera that sees 400–680 nm only.
    let s = setup("srgb", "emission", "nonneg");
    let camera = second(&s, None, Some("sigma-sd-merrill"));
    let mut rng = StdRng::seed_from_u64(1502);
    for k in 0..2 {
        let target = s.space.target_of(&random_reflectance(&mut rng, 81));
        check_body(&s, &target, &camera, 0.0, f64::INFINITY, 50 + k);
    }
}

#[test]
fn the_support_programme_agrees_with_microlp_in_any_direction() {
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let seen = second(&s, Some("f11"), None);
    let (a1, a2) = (rows_of(&s.space), rows_of(&seen));
    let mut rng = StdRng::seed_from_u64(1503);
    let target = s.space.target_of(&random_reflectance(&mut rng, 81));
    let Feasibility::Feasible(mut lp) =
        SupportLp::start(&a1, &target.0, &vec![0.0; 81], &vec![1.0; 81]).unwrap()
    else {
        panic!("feasible")
    };
    for _ in 0..200 {
        let c = reading(&a2, &unit(&mut rng));
        let Support::At { value, spectrum } = lp.maximise(&c).unwrap() else {
            panic!("bounded")
        };
        let want = reference(&a1, &target.0, 0.0, 1.0, &c).unwrap();
        assert!(
            (value - want).abs() <= 1e-10 * (1.0 + want.abs()),
            "{value} vs {want}"
        );
        // A vertex: at most 3 samples strictly inside (0, 1).
        let inside = spectrum
            .iter()
            .filter(|x| **x > 1e-12 && **x < 1.0 - 1e-12)
            .count();
        assert!(inside <= 3, "{inside} samples between the bounds");
    }
}

#[test]
fn the_same_viewing_twice_gives_the_target_as_a_single_point() {
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let target = Target(vec![0.3, 0.2, 0.1]);
    let b = body(&s, &target, &second(&s, Some("d65"), None));
    assert_eq!(
        (b.status, b.dimension, b.vertices.len()),
        (BodyStatus::Ok, 0, 1)
    );
    for (v, t) in b.vertices[0].iter().zip(&target.0) {
        assert!((v - t).abs() <= 1e-9, "{v} vs {t}");
    }
    assert_eq!(b.volume, 0.0);
    // XYZ is a linear combination of linear sRGB: the body under the same light is a point too.
    let xyz = body(&s, &target, &second(&s, None, Some("cie1931-xyz")));
    assert_eq!(xyz.dimension, 0);
}

#[test]
fn a_colour_no_reflectance_has_gives_an_empty_body() {
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let b = body(
        &s,
        &Target(vec![1.5, 1.5, 1.5]),
        &second(&s, Some("f11"), None),
    );
    assert_eq!(b.status, BodyStatus::Infeasible);
    // Proved as `reconstruct` proves it: ‖(1.5, 1.5, 1.5) − (1, 1, 1)‖ = √3/2 at the least.
    let (bound, distance) = b.infeasible_distance.expect("the verdict decided");
    assert!(b.vertices.is_empty() && bound > 0.8 && distance >= bound);
    // Under a slope limit there is no such proof, and the first phase decides.
    let sloped = Settings {
        constraints: vec!["box:0,1".into(), "slope:0.1".into()],
        ..s.settings.clone()
    }
    .prepare()
    .unwrap();
    let b = body(
        &sloped,
        &Target(vec![1.5, 1.5, 1.5]),
        &second(&sloped, Some("f11"), None),
    );
    assert_eq!(b.status, BodyStatus::Infeasible);
    assert!(b.infeasible_residual.unwrap() > 0.1 && b.infeasible_distance.is_none());
}

#[test]
fn lights_the_camera_sees_but_the_observer_does_not_are_unbounded() {
    // Matched by the camera (blind outside 400–680 nm), seen by sRGB: the light at 700 nm is free.
    let s = setup("sigma-sd-merrill", "emission", "nonneg");
    let target = s.space.target_of(&vec![0.5; 81]);
    let b = body(&s, &target, &second(&s, None, Some("srgb")));
    assert_eq!(b.status, BodyStatus::Unbounded);
}

#[test]
fn the_object_colour_solid_holds_every_body() {
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let seen = second(&s, Some("f11"), None);
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    let solid = mismatch_body(
        &solid_problem(&s, &seen).unwrap(),
        BodyOptions::default(),
        &control,
    )
    .unwrap();
    let mut rng = StdRng::seed_from_u64(1504);
    let target = s.space.target_of(&random_reflectance(&mut rng, 81));
    let b = body(&s, &target, &seen);
    assert!(solid.volume > b.volume, "{} vs {}", solid.volume, b.volume);
    // Every vertex of the body is inside the solid: no direction's support of the body exceeds
    // the solid's.
    for _ in 0..500 {
        let d = unit(&mut rng);
        let h = |vs: &[[f64; 3]]| {
            vs.iter()
                .map(|v| d[0] * v[0] + d[1] * v[1] + d[2] * v[2])
                .fold(f64::NEG_INFINITY, f64::max)
        };
        assert!(h(&b.vertices) <= h(&solid.vertices) + 1e-6 * solid.size);
    }
    // The perfect reflector's colour (the white) is a vertex of the solid; black (0) too.
    let white = seen.target_of(&vec![1.0; 81]);
    let near = |p: &[f64]| {
        solid
            .vertices
            .iter()
            .any(|v| v.iter().zip(p).all(|(a, b)| (a - b).abs() < 1e-9))
    };
    assert!(near(&white.0) && near(&[0.0; 3]));
}

#[test]
fn a_cancelled_body_stops() {
    let s = setup("srgb", "reflectance:d65", "box:0,1");
    let cancelled = AtomicBool::new(true);
    let control = Control {
        cancel: &cancelled,
        progress: &|_| {},
    };
    let problem = body_problem(
        &s,
        &Target(vec![0.3, 0.2, 0.1]),
        &second(&s, Some("f11"), None),
        &[],
    )
    .unwrap();
    let e = mismatch_body(&problem, BodyOptions::default(), &control).unwrap_err();
    assert!(matches!(e, metamer::core::error::Error::Cancelled));
}
