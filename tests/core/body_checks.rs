//! What the mismatch body tests share: the settings and viewings, the body at the default
//! tolerance, microlp's optimum of a support programme written out from the curves and limits,
//! and the checks every body must pass against it.
#![allow(dead_code)]

use metamer::core::metamers::body::{mismatch_body, BodyOptions, BodyStatus, MismatchBody};
use metamer::core::metamers::body_setup::{body_problem, rows_of, OtherViewing};
use metamer::core::metamers::support::{Feasibility, Support, SupportLp};
use metamer::core::solve::control::Control;
use metamer::core::solve::{Settings, Setup};
use metamer::core::spectra::space::ResponseSpace;
use metamer::core::spectra::Target;
use microlp::{ComparisonOp, LinearExpr, OptimizationDirection, Problem};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::atomic::AtomicBool;

pub fn setup(response: &str, mode: &str, constraint: &str) -> Setup {
    Settings {
        response: response.into(),
        mode: mode.into(),
        constraints: vec![constraint.into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

pub fn second(setup: &Setup, illuminant: Option<&str>, response: Option<&str>) -> ResponseSpace {
    OtherViewing {
        illuminant: illuminant.map(str::to_string),
        response: response.map(str::to_string),
    }
    .space(setup)
    .unwrap()
}

pub fn body(setup: &Setup, target: &Target, seen: &ResponseSpace) -> MismatchBody {
    body_to(setup, target, seen, BodyOptions::default().tolerance)
}

/// The body at `tolerance`.
pub fn body_to(
    setup: &Setup,
    target: &Target,
    seen: &ResponseSpace,
    tolerance: f64,
) -> MismatchBody {
    let options = BodyOptions {
        tolerance,
        ..BodyOptions::default()
    };
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    let problem = body_problem(setup, target, seen, &[]).unwrap();
    mismatch_body(&problem, options, &control).unwrap()
}

/// max of c·S over {A₁·S = t, lo ≤ S ≤ hi} by microlp; `None` when unbounded.
pub fn reference(a1: &[Vec<f64>], t: &[f64], lo: f64, hi: f64, c: &[f64]) -> Option<f64> {
    reference_sloped(a1, t, lo, hi, f64::INFINITY, c)
}

/// max of c·S over {A₁·S = t, lo ≤ S ≤ hi, |Sᵢ₊₁ − Sᵢ| ≤ d} by microlp, the slope limit written
/// as two inequalities per step; `None` when unbounded.
pub fn reference_sloped(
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

pub fn unit(rng: &mut StdRng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = [0, 1, 2].map(|_| rng.random_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 && n <= 1.0 {
            return v.map(|x| x / n);
        }
    }
}

pub fn reading(rows: &[Vec<f64>], d: &[f64; 3]) -> Vec<f64> {
    (0..rows[0].len())
        .map(|i| (0..3).map(|k| d[k] * rows[k][i]).sum())
        .collect()
}

pub fn colour(rows: &[Vec<f64>], s: &[f64]) -> Vec<f64> {
    rows.iter()
        .map(|r| r.iter().zip(s).map(|(a, b)| a * b).sum())
        .collect()
}

/// A random reflectance in [0.05, 0.95] (a smooth walk), so the target is inside the solid.
pub fn random_reflectance(rng: &mut StdRng, l: usize) -> Vec<f64> {
    let mut v = rng.random_range(0.2..0.8);
    (0..l)
        .map(|_| {
            v = (v + rng.random_range(-0.05..0.05_f64)).clamp(0.05, 0.95);
            v
        })
        .collect()
}

/// The checks of the module doc for one body (`lo`, `hi`: the limits, spelled out again).
pub fn check_body(s: &Setup, target: &Target, seen: &ResponseSpace, lo: f64, hi: f64, seed: u64) {
    check_sloped_body(
        s,
        target,
        seen,
        (lo, hi, f64::INFINITY),
        seed,
        (300, 20_000, 1e-6),
    );
}

/// [`check_body`] with a slope limit (`limits` = lo, hi, D), `checks` = (random directions
/// compared with microlp, LP optima for the volume's lower bound).
pub fn check_sloped_body(
    s: &Setup,
    target: &Target,
    seen: &ResponseSpace,
    limits: (f64, f64, f64),
    seed: u64,
    checks: (usize, usize, f64),
) {
    let (lo, hi, slope) = limits;
    let (directions, samples, tolerance) = checks;
    let b = body_to(s, target, seen, tolerance);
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
            lp - mine <= tolerance * b.size,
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
    // (A body refined to a coarser tolerance may fall short of the true one by about that much
    // per facet, so its floor is lower.)
    let floor = if tolerance <= 1e-6 {
        1.0 - 1e-9
    } else {
        1.0 - 100.0 * tolerance
    };
    let sampled_volume = chull::ConvexHullWrapper::try_new(&distinct, None)
        .unwrap()
        .volume()
        .abs();
    assert!(
        b.volume >= sampled_volume * floor,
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
