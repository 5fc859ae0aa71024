//! The metamer mismatch body against an independent linear-programming solver (microlp, a
//! simplex of its own, on programmes written out here from the curves and the limits).
//!
//! What must hold (issue 15): every vertex is the colour of an allowed spectrum with the target's
//! colour; the body's support in random directions equals the LP optimum to 1e-6 of its size; its
//! volume is at least that of the hull of many LP optima; degenerate and empty bodies say so.

use metamer::core::metamers::body::{mismatch_body, BodyOptions, BodyStatus, MismatchBody};
use metamer::core::metamers::body_setup::{body_problem, rows_of, solid_problem, OtherViewing};
use metamer::core::metamers::support::{Feasibility, Support, SupportLp};
use metamer::core::solve::control::Control;
use metamer::core::solve::{reconstruct, Settings, Setup, Status};
use metamer::core::spectra::space::ResponseSpace;
use metamer::core::spectra::Target;
use microlp::{ComparisonOp, LinearExpr, OptimizationDirection, Problem};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::atomic::AtomicBool;

fn setup(response: &str, mode: &str, constraint: &str) -> Setup {
    Settings {
        response: response.into(),
        mode: mode.into(),
        constraints: vec![constraint.into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

fn second(setup: &Setup, illuminant: Option<&str>, response: Option<&str>) -> ResponseSpace {
    OtherViewing {
        illuminant: illuminant.map(str::to_string),
        response: response.map(str::to_string),
    }
    .space(setup)
    .unwrap()
}

fn body(setup: &Setup, target: &Target, seen: &ResponseSpace) -> MismatchBody {
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    let problem = body_problem(setup, target, seen, &[]).unwrap();
    mismatch_body(&problem, BodyOptions::default(), &control).unwrap()
}

/// max of c·S over {A₁·S = t, lo ≤ S ≤ hi} by microlp; `None` when unbounded.
fn reference(a1: &[Vec<f64>], t: &[f64], lo: f64, hi: f64, c: &[f64]) -> Option<f64> {
    reference_sloped(a1, t, lo, hi, f64::INFINITY, c)
}

/// max of c·S over {A₁·S = t, lo ≤ S ≤ hi, |Sᵢ₊₁ − Sᵢ| ≤ d} by microlp, the slope limit written
/// as two inequalities per step; `None` when unbounded.
fn reference_sloped(
    a1: &[Vec<f64>],
    t: &[f64],
    lo: f64,
    hi: f64,
    d: f64,
    c: &[f64],
) -> Option<f64> {
    let mut p = Problem::new(OptimizationDirection::Maximize);
    let vars: Vec<_> = c.iter().map(|ci| p.add_var(*ci, (lo, hi))).collect();
    for (row, ti) in a1.iter().zip(t) {
        let mut e = LinearExpr::empty();
        for (v, a) in vars.iter().zip(row) {
            e.add(*v, *a);
        }
        p.add_constraint(e, ComparisonOp::Eq, *ti);
    }
    if d.is_finite() {
        for w in vars.windows(2) {
            p.add_constraint([(w[1], 1.0), (w[0], -1.0)], ComparisonOp::Le, d);
            p.add_constraint([(w[1], 1.0), (w[0], -1.0)], ComparisonOp::Ge, -d);
        }
    }
    match p.solve() {
        Ok(outcome) => {
            let s = outcome.solution().expect("microlp finished");
            Some(vars.iter().zip(c).map(|(v, ci)| ci * s.var_value(*v)).sum())
        }
        Err(microlp::Error::Unbounded) => None,
        Err(e) => panic!("microlp: {e:?}"),
    }
}

fn unit(rng: &mut StdRng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = [0, 1, 2].map(|_| rng.random_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 && n <= 1.0 {
            return v.map(|x| x / n);
        }
    }
}

fn reading(rows: &[Vec<f64>], d: &[f64; 3]) -> Vec<f64> {
    (0..rows[0].len())
        .map(|i| (0..3).map(|k| d[k] * rows[k][i]).sum())
        .collect()
}

fn colour(rows: &[Vec<f64>], s: &[f64]) -> Vec<f64> {
    rows.iter()
        .map(|r| r.iter().zip(s).map(|(a, b)| a * b).sum())
        .collect()
}

/// A random reflectance in [0.05, 0.95] (a smooth walk), so the target is inside the solid.
fn random_reflectance(rng: &mut StdRng, l: usize) -> Vec<f64> {
    let mut v = rng.random_range(0.2..0.8);
    (0..l)
        .map(|_| {
            v = (v + rng.random_range(-0.05..0.05_f64)).clamp(0.05, 0.95);
            v
        })
        .collect()
}

/// The checks of the module doc for one body (`lo`, `hi`: the limits, spelled out again).
fn check_body(s: &Setup, target: &Target, seen: &ResponseSpace, lo: f64, hi: f64, seed: u64) {
    check_sloped_body(
        s,
        target,
        seen,
        (lo, hi, f64::INFINITY),
        seed,
        (300, 20_000),
    );
}

/// [`check_body`] with a slope limit (`limits` = lo, hi, D), `checks` = (random directions
/// compared with microlp, LP optima for the volume's lower bound).
fn check_sloped_body(
    s: &Setup,
    target: &Target,
    seen: &ResponseSpace,
    limits: (f64, f64, f64),
    seed: u64,
    checks: (usize, usize),
) {
    let (lo, hi, slope) = limits;
    let (directions, samples) = checks;
    let b = body(s, target, seen);
    assert_eq!(b.status, BodyStatus::Ok);
    assert_eq!(b.dimension, 3);
    assert!(b.refined(), "{} facets unverified", b.unverified_facets);
    let a1 = rows_of(&s.space);
    let a2 = rows_of(seen);
    // Every vertex is the colour of its own spectrum, which is allowed and has the target.
    for (v, spectrum) in b.vertices.iter().zip(&b.spectra) {
        assert!(spectrum.iter().all(|x| *x >= lo && *x <= hi));
        for w in spectrum.windows(2) {
            assert!((w[1] - w[0]).abs() <= slope * (1.0 + 1e-9) + 1e-12, "{w:?}");
        }
        for (got, want) in colour(&a1, spectrum).iter().zip(&target.0) {
            assert!(
                (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "{got} vs {want}"
            );
        }
        for (got, want) in colour(&a2, spectrum).iter().zip(v) {
            assert!((got - want).abs() <= 1e-9, "{got} vs {want}");
        }
    }
    // The support in random directions: the body's (over its vertices) against microlp's.
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..directions {
        let d = unit(&mut rng);
        let lp =
            reference_sloped(&a1, &target.0, lo, hi, slope, &reading(&a2, &d)).expect("bounded");
        let mine = b
            .vertices
            .iter()
            .map(|v| d[0] * v[0] + d[1] * v[1] + d[2] * v[2])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            mine <= lp + 1e-9 * b.size,
            "a vertex beyond the optimum: {mine} > {lp}"
        );
        assert!(
            lp - mine <= 1e-6 * b.size,
            "support short by {} of {}",
            lp - mine,
            b.size
        );
    }
    // The volume is at least that of the hull of 20 000 optima in random directions.
    let region = s.system.constraint.linear_region(s.system.grid()).unwrap();
    let Feasibility::Feasible(mut lp) = SupportLp::start_with_slope(
        &a1,
        &target.0,
        &region.lower,
        &region.upper,
        region.max_step,
    )
    .unwrap() else {
        panic!("feasible");
    };
    let optima: Vec<[f64; 3]> = (0..samples)
        .map(|_| {
            let d = unit(&mut rng);
            let Support::At { spectrum, .. } = lp.maximise(&reading(&a2, &d)).unwrap() else {
                panic!("bounded")
            };
            let c = colour(&a2, &spectrum);
            [c[0], c[1], c[2]]
        })
        .collect();
    // Their hull by an independent, exact one (chull in integer arithmetic), on distinct points.
    let mut distinct: Vec<Vec<f64>> = optima.iter().map(|p| p.to_vec()).collect();
    distinct.sort_by(|a, b| a.partial_cmp(b).unwrap());
    distinct.dedup();
    let sampled_volume = chull::ConvexHullWrapper::try_new(&distinct, None)
        .unwrap()
        .volume()
        .abs();
    assert!(
        b.volume >= sampled_volume * (1.0 - 1e-9),
        "{} < {sampled_volume}",
        b.volume
    );
    // …and not much more: the sampled hull is inside the exact body (a hull of fewer samples
    // falls further short of it).
    let slack = if samples >= 20_000 { 1.01 } else { 1.25 };
    assert!(
        b.volume <= sampled_volume * slack,
        "{} vs {sampled_volume}",
        b.volume
    );
}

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
fn slope_limited_bodies_match_an_independent_lp_solver() {
    // Box [0, 1] and |ΔS| ≤ 0.05 per 5 nm under D65, seen under F11; S ≥ 0 and |ΔS| ≤ 0.02
    // lights seen by the camera. Every vertex's spectrum keeps the slope limit too.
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
    check_sloped_body(&s, &target, &f11, (0.0, 1.0, 0.05), 60, (60, 500));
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
        (60, 500),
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
