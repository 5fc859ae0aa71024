//! The metamer envelope against an independent linear-programming solver.
//!
//! The core solves its programmes with clarabel's interior-point method. Here every bound is
//! recomputed from scratch with microlp, a simplex solver, on a programme written out again in
//! this file from the response curves and the constraint parameters (not from the core's
//! `LinearRegion`). The targets are the colours of random spectra drawn from seeds that were not
//! used while developing the module.

use metamer::core::metamers::{envelope, Envelope, EnvelopeStatus};
use metamer::core::solve::constraint::LinearRegion;
use metamer::core::solve::Status;
use metamer::core::solve::{reconstruct, Settings, Setup};
use metamer::core::spectra::Target;
use microlp::{ComparisonOp, LinearExpr, OptimizationDirection, Problem};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::Duration;

/// The problem's constraints, spelled out for the reference programme.
#[derive(Clone, Copy)]
struct Limits {
    lo: f64,
    hi: f64,
    slope: Option<f64>,
    /// Samples outside this band are 0.
    band_nm: Option<(f64, f64)>,
}

impl Limits {
    /// lo ≤ S ≤ hi and nothing else.
    fn boxed(lo: f64, hi: f64) -> Limits {
        Limits {
            lo,
            hi,
            slope: None,
            band_nm: None,
        }
    }
}

/// The case: linear sRGB, reflectance under D65, box:0,1 then slope:0.05, and the same
/// limits for the reference.
fn box_and_slope() -> (Setup, Limits) {
    box_and_slope_with(0.0, 1.0, 0.05)
}

/// Linear sRGB, reflectance under D65, `box:LO,HI` then `slope:D`; the setup and the reference's
/// limits from the same numbers.
fn box_and_slope_with(lo: f64, hi: f64, slope: f64) -> (Setup, Limits) {
    let constraints = [format!("box:{lo},{hi}"), format!("slope:{slope}")];
    let s = setup(
        "srgb",
        "reflectance:d65",
        &constraints.each_ref().map(String::as_str),
    );
    let limits = Limits {
        slope: Some(slope),
        ..Limits::boxed(lo, hi)
    };
    (s, limits)
}

/// The envelopes of `n` random targets inside `limits`, each checked against the reference to
/// 1e-6, with fewer than a tenth of its programmes at reduced accuracy.
fn checked_envelopes(s: &Setup, limits: Limits, seed: u64, n: usize) -> Vec<Envelope> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let target = s.space.target_of(&random_spectrum(&mut rng, s, limits));
            let e = envelope(&s.system, &target, None).unwrap();
            assert_matches_reference(s, &target, limits, &e, 1e-6);
            // The programmes short of the tight tolerance are a few of the 2L (module doc).
            let programmes = 2 * e.lower.len();
            assert!(
                e.reduced_accuracy * 10 < programmes,
                "{} of {programmes}",
                e.reduced_accuracy
            );
            e
        })
        .collect()
}

fn setup(response: &str, mode: &str, constraints: &[&str]) -> Setup {
    Settings {
        response: response.into(),
        mode: mode.into(),
        constraints: constraints.iter().map(|s| s.to_string()).collect(),
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

/// A = c(λᵢ)·Δλ from the effective curves (the response the colour is measured with).
fn response_rows(setup: &Setup) -> Vec<Vec<f64>> {
    let step = setup.settings.grid.step_nm();
    setup
        .space
        .effective
        .values
        .iter()
        .map(|row| row.iter().map(|v| v * step).collect())
        .collect()
}

/// The reference: extremise Σ wᵢ·Sᵢ over {A·S = t, limits} with microlp. `Ok(None)`: unbounded.
fn reference(
    setup: &Setup,
    target: &[f64],
    limits: Limits,
    weights: &[f64],
    direction: OptimizationDirection,
) -> Result<Option<f64>, microlp::Error> {
    let a = response_rows(setup);
    let grid = setup.settings.grid;
    let mut p = Problem::new(direction);
    let vars: Vec<_> = (0..grid.len())
        .map(|i| {
            let nm = grid.wavelength_nm(i);
            let outside = limits.band_nm.is_some_and(|(lo, hi)| nm < lo || nm > hi);
            let (lo, hi) = if outside {
                (limits.lo.max(0.0), limits.hi.min(0.0))
            } else {
                (limits.lo, limits.hi)
            };
            p.add_var(weights[i], (lo, hi))
        })
        .collect();
    for (row, t) in a.iter().zip(target) {
        let mut e = LinearExpr::empty();
        for (v, c) in vars.iter().zip(row) {
            e.add(*v, *c);
        }
        p.add_constraint(e, ComparisonOp::Eq, *t);
    }
    if let Some(d) = limits.slope {
        for w in vars.windows(2) {
            p.add_constraint([(w[1], 1.0), (w[0], -1.0)], ComparisonOp::Le, d);
            p.add_constraint([(w[1], 1.0), (w[0], -1.0)], ComparisonOp::Ge, -d);
        }
    }
    match p.solve() {
        Ok(outcome) => {
            let s = outcome.solution().expect("microlp finished").clone();
            Ok(Some(
                vars.iter()
                    .zip(weights)
                    .map(|(v, w)| w * s.var_value(*v))
                    .sum(),
            ))
        }
        Err(microlp::Error::Unbounded) => Ok(None),
        Err(e) => Err(e),
    }
}

/// A random spectrum inside the limits: a walk with steps of at most half the slope limit,
/// kept a margin inside the box, zero outside the band.
fn random_spectrum(rng: &mut StdRng, setup: &Setup, limits: Limits) -> Vec<f64> {
    let grid = setup.settings.grid;
    let span = limits.hi - limits.lo;
    let step = limits.slope.map_or(0.2 * span, |d| 0.5 * d);
    let mut v = rng.random_range(limits.lo + 0.2 * span..limits.hi - 0.2 * span);
    (0..grid.len())
        .map(|i| {
            v = (v + rng.random_range(-step..step))
                .clamp(limits.lo + 0.1 * span, limits.hi - 0.1 * span);
            let nm = grid.wavelength_nm(i);
            match limits.band_nm {
                Some((lo, hi)) if nm < lo || nm > hi => 0.0,
                _ => v,
            }
        })
        .collect()
}

fn unit(len: usize, i: usize) -> Vec<f64> {
    (0..len).map(|j| f64::from(u8::from(i == j))).collect()
}

/// Every bound of `e` equals the reference to `tol` times the box span, both ways.
fn assert_matches_reference(
    setup: &Setup,
    target: &Target,
    limits: Limits,
    e: &Envelope,
    tol: f64,
) {
    assert_eq!(e.status, EnvelopeStatus::Solved);
    let l = setup.settings.grid.len();
    for i in 0..l {
        let w = unit(l, i);
        let lo = reference(
            setup,
            &target.0,
            limits,
            &w,
            OptimizationDirection::Minimize,
        )
        .unwrap()
        .unwrap();
        let hi = reference(
            setup,
            &target.0,
            limits,
            &w,
            OptimizationDirection::Maximize,
        )
        .unwrap()
        .unwrap();
        let (got_lo, got_hi) = (e.lower[i].unwrap(), e.upper[i].unwrap());
        assert!(
            (got_lo - lo).abs() <= tol && (got_hi - hi).abs() <= tol,
            "{} nm: envelope [{got_lo}, {got_hi}], reference [{lo}, {hi}]",
            e.wavelengths_nm[i]
        );
    }
}

#[test]
fn box_and_slope_bounds_equal_an_independent_simplex() {
    let (s, limits) = box_and_slope_with(0.0, 1.0, 0.04);
    checked_envelopes(&s, limits, 0x5eed_7a11, 4);
}

#[test]
fn a_box_with_a_floor_above_zero_gives_the_simplex_bounds() {
    // Every other box here starts at 0, where a lower bound confused with 0 or with the upper
    // side's reflection cannot show: lo = 0.15, hi = 0.85, with a slope limit so that the bounds
    // are not all the box.
    let (s, limits) = box_and_slope_with(0.15, 0.85, 0.05);
    for e in checked_envelopes(&s, limits, 0xf1_0025, 2) {
        let floor = e
            .lower
            .iter()
            .filter(|v| (v.unwrap() - 0.15).abs() < 1e-9)
            .count();
        let inside = e.lower.iter().filter(|v| v.unwrap() > 0.15 + 1e-3).count();
        assert!(
            floor > 0 && inside > 0,
            "{floor} at the floor, {inside} above it"
        );
    }
}

#[test]
fn box_only_bounds_equal_the_simplex_and_are_mostly_the_box() {
    let mut rng = StdRng::seed_from_u64(0xb0c5_0001);
    let s = setup("srgb", "reflectance:a", &["box:0,1"]);
    let limits = Limits::boxed(0.0, 1.0);
    let target = s.space.target_of(&random_spectrum(&mut rng, &s, limits));
    let e = envelope(&s.system, &target, None).unwrap();
    assert_matches_reference(&s, &target, limits, &e, 1e-6);
    // The reason --band exists: under a box alone single samples say almost nothing.
    assert!(e.at_region_limits() > 60, "{} of 81", e.at_region_limits());
}

#[test]
fn window_means_equal_the_simplex() {
    let mut rng = StdRng::seed_from_u64(0x00ba_4d40);
    let s = setup("cie1931-xyz", "reflectance:d65", &["box:0,1"]);
    let limits = Limits::boxed(0.0, 1.0);
    let target = s.space.target_of(&random_spectrum(&mut rng, &s, limits));
    let e = envelope(&s.system, &target, Some(40.0)).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Solved);
    let grid = s.settings.grid;
    for i in (0..grid.len()).step_by(7) {
        // The window: samples within 20 nm of λᵢ, each weighted 1/n.
        let centre = grid.wavelength_nm(i);
        let inside: Vec<bool> = (0..grid.len())
            .map(|j| (grid.wavelength_nm(j) - centre).abs() <= 20.0 + 1e-9)
            .collect();
        let n = inside.iter().filter(|b| **b).count() as f64;
        // Nine samples (±4) inside the grid, fewer where the window is clipped at its ends.
        if (4..=76).contains(&i) {
            assert_eq!(n, 9.0);
        } else {
            assert!(n < 9.0);
        }
        let w: Vec<f64> = inside
            .iter()
            .map(|&b| if b { 1.0 / n } else { 0.0 })
            .collect();
        let lo = reference(&s, &target.0, limits, &w, OptimizationDirection::Minimize)
            .unwrap()
            .unwrap();
        let hi = reference(&s, &target.0, limits, &w, OptimizationDirection::Maximize)
            .unwrap()
            .unwrap();
        assert!((e.lower[i].unwrap() - lo).abs() < 1e-6, "{centre} nm lower");
        assert!((e.upper[i].unwrap() - hi).abs() < 1e-6, "{centre} nm upper");
    }
    // Window means say more than single samples, which are all at the box for this colour.
    let single = envelope(&s.system, &target, None).unwrap();
    assert!(
        e.at_region_limits() + 20 < single.at_region_limits(),
        "{} windows, {} samples at the box",
        e.at_region_limits(),
        single.at_region_limits()
    );
}

#[test]
fn band_constraint_bounds_equal_the_simplex() {
    let mut rng = StdRng::seed_from_u64(0x0bad_cafe);
    let s = setup("srgb", "reflectance:d65", &["box:0,1", "band:420,700"]);
    let limits = Limits {
        band_nm: Some((420.0, 700.0)),
        ..Limits::boxed(0.0, 1.0)
    };
    let target = s.space.target_of(&random_spectrum(&mut rng, &s, limits));
    let e = envelope(&s.system, &target, None).unwrap();
    assert_matches_reference(&s, &target, limits, &e, 1e-6);
    assert_eq!(e.upper[0], Some(0.0));
}

#[test]
fn emission_bounds_equal_the_simplex_relative_to_their_scale() {
    let mut rng = StdRng::seed_from_u64(0xe111_5510);
    let s = setup("lms", "emission", &["nonneg", "slope:0.002"]);
    let limits = Limits {
        slope: Some(0.002),
        ..Limits::boxed(0.0, f64::INFINITY)
    };
    let walk = Limits { hi: 0.02, ..limits };
    let target = s.space.target_of(&random_spectrum(&mut rng, &s, walk));
    let e = envelope(&s.system, &target, None).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Solved);
    let scale = e.upper.iter().flatten().fold(0.0_f64, |m, v| m.max(*v));
    let l = s.settings.grid.len();
    for i in (0..l).step_by(4) {
        let w = unit(l, i);
        let lo = reference(&s, &target.0, limits, &w, OptimizationDirection::Minimize)
            .unwrap()
            .unwrap();
        let hi = reference(&s, &target.0, limits, &w, OptimizationDirection::Maximize)
            .unwrap()
            .unwrap();
        assert!((e.lower[i].unwrap() - lo).abs() <= 1e-6 * scale);
        assert!((e.upper[i].unwrap() - hi).abs() <= 1e-6 * scale);
    }
}

#[test]
fn extreme_spectra_have_the_colour_and_attain_the_bounds() {
    let mut rng = StdRng::seed_from_u64(0x0e77_e4e5);
    let (s, limits) = box_and_slope();
    let target = s.space.target_of(&random_spectrum(&mut rng, &s, limits));
    let e = envelope(&s.system, &target, None).unwrap();
    let grid = s.settings.grid;
    for i in 0..grid.len() {
        for (x, bound) in [
            (e.lowest[i].as_ref().unwrap(), e.lower[i].unwrap()),
            (e.highest[i].as_ref().unwrap(), e.upper[i].unwrap()),
        ] {
            assert!((x[i] - bound).abs() < 1e-9);
            assert!(target.distance(&s.space.achieved(x)) < 1e-7 * target.norm());
            assert!(x.iter().all(|v| (-1e-7..=1.0 + 1e-7).contains(v)));
            assert!(x.windows(2).all(|w| (w[1] - w[0]).abs() <= 0.05 + 1e-7));
        }
    }
}

#[test]
fn a_reconstruction_lies_inside_its_envelope() {
    let mut rng = StdRng::seed_from_u64(0x1a51_de00);
    let (s, limits) = box_and_slope();
    let target = s.space.target_of(&random_spectrum(&mut rng, &s, limits));
    let solution = reconstruct(&target, &s).unwrap();
    assert_eq!(solution.status, Status::Converged);
    let e = envelope(&s.system, &target, None).unwrap();
    for (i, v) in solution.values.iter().enumerate() {
        // The reconstruction meets the colour to ε only, so allow a little slack.
        assert!(e.lower[i].unwrap() - 1e-4 <= *v && *v <= e.upper[i].unwrap() + 1e-4);
    }
}

#[test]
fn unreachable_colours_are_infeasible_with_no_bounds() {
    let (s, limits) = box_and_slope();
    // A red no reflectance reaches, and a grey brighter than the perfect reflector.
    for rgb in [[1.4, 0.2, 0.1], [1.3, 1.3, 1.3]] {
        let target = Target(rgb.to_vec());
        let w = unit(81, 40);
        assert_eq!(
            reference(&s, &target.0, limits, &w, OptimizationDirection::Minimize),
            Err(microlp::Error::Infeasible),
            "{rgb:?} is reachable after all"
        );
        let e = envelope(&s.system, &target, None).unwrap();
        assert_eq!(e.status, EnvelopeStatus::Infeasible, "{rgb:?}");
        assert!(e.lower.is_empty() && e.upper.is_empty() && e.lowest.is_empty());
    }
    // Constraints that contradict each other leave nothing for any colour.
    let s = setup("srgb", "reflectance:d65", &["box:0.1,1", "band:450,650"]);
    let e = envelope(&s.system, &Target(vec![0.2, 0.2, 0.2]), None).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Infeasible);
}

#[test]
fn unbounded_sides_are_reported_not_invented() {
    // The camera sees nothing below 400 nm or above 680 nm: light there is free in emission.
    let s = setup("sigma-sd-merrill", "emission", &["nonneg"]);
    let target = s.space.target_of(&vec![0.01; 81]);
    let e = envelope(&s.system, &target, None).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Unbounded);
    let grid = s.settings.grid;
    for i in 0..grid.len() {
        let w = unit(grid.len(), i);
        let limits = Limits::boxed(0.0, f64::INFINITY);
        let hi = reference(&s, &target.0, limits, &w, OptimizationDirection::Maximize).unwrap();
        assert_eq!(
            e.upper[i].is_none(),
            hi.is_none(),
            "{} nm",
            grid.wavelength_nm(i)
        );
        assert_eq!(e.lower[i].map(|v| v.abs() < 1e-9), Some(true));
    }
    // No constraint at all: every sample is free in both directions.
    let s = setup("srgb", "emission", &["none"]);
    let e = envelope(&s.system, &Target(vec![0.1, 0.1, 0.1]), None).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Unbounded);
    assert!(e.lower.iter().chain(&e.upper).all(Option::is_none));
}

#[test]
fn bad_requests_are_errors() {
    let s = setup("srgb", "reflectance:d65", &["box:0,1"]);
    let t = Target(vec![0.2, 0.2, 0.2]);
    for w in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let err = envelope(&s.system, &t, Some(w)).unwrap_err().to_string();
        assert!(err.contains("window width"), "{err}");
    }
    let err = envelope(&s.system, &Target(vec![0.2, f64::NAN, 0.2]), None).unwrap_err();
    assert!(err.to_string().contains("finite"), "{err}");
    let err = envelope(&s.system, &Target(vec![0.2, 0.2]), None).unwrap_err();
    assert!(err.to_string().contains("expected 3"), "{err}");
    let s = setup("srgb", "reflectance:d65", &["box:0,1", "smooth:10"]);
    let err = envelope(&s.system, &t, None).unwrap_err().to_string();
    assert!(
        err.contains("smooth:10") && err.contains("operator"),
        "{err}"
    );
}

#[test]
fn progress_reaches_one_and_cancel_stops_with_no_result() {
    use metamer::core::error::Error;
    use metamer::core::metamers::envelope_with;
    use metamer::core::solve::Control;
    use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
    use std::sync::Mutex;
    let s = setup("srgb", "reflectance:d65", &["box:0,1", "slope:0.05"]);
    let target = s.space.target_of(&vec![0.4; 81]);
    let calls = AtomicU32::new(0);
    let last = Mutex::new(0.0_f32);
    let report = |f: f32| {
        calls.fetch_add(1, Ordering::Relaxed);
        let mut l = last.lock().unwrap();
        *l = l.max(f);
    };
    let go = AtomicBool::new(false);
    let control = Control {
        cancel: &go,
        progress: &report,
    };
    envelope_with(&s.system, &target, None, &control).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 162);
    assert_eq!(*last.lock().unwrap(), 1.0);
    let stop = AtomicBool::new(true);
    let control = Control {
        cancel: &stop,
        progress: &|_| {},
    };
    assert_eq!(
        envelope_with(&s.system, &target, None, &control).unwrap_err(),
        Error::Cancelled
    );
}

/// S ≥ 0 alone in reflectance: where the illuminant and the curves are weak a single sample can
/// be huge (bounds of 1e5 and more), an ill-scaled programme on which clarabel without
/// iterative refinement reported `Solved` 1e-4 short of the optimum.
#[test]
fn large_bounds_under_nonneg_alone_equal_the_simplex_relatively() {
    let mut rng = StdRng::seed_from_u64(0x0ee9_1a7e);
    let s = setup("srgb", "reflectance:d65", &["nonneg"]);
    let limits = Limits::boxed(0.0, f64::INFINITY);
    let target = s
        .space
        .target_of(&random_spectrum(&mut rng, &s, Limits::boxed(0.0, 1.0)));
    let e = envelope(&s.system, &target, None).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Solved);
    let l = s.settings.grid.len();
    let mut largest: f64 = 0.0;
    for i in 0..l {
        let w = unit(l, i);
        for (got, direction) in [
            (e.lower[i].unwrap(), OptimizationDirection::Minimize),
            (e.upper[i].unwrap(), OptimizationDirection::Maximize),
        ] {
            let want = reference(&s, &target.0, limits, &w, direction)
                .unwrap()
                .unwrap();
            largest = largest.max(want.abs());
            assert!(
                (got - want).abs() <= 1e-6 * want.abs().max(1.0),
                "{} nm: {got} against {want}",
                e.wavelengths_nm[i]
            );
        }
    }
    assert!(largest > 1e3, "the case has large bounds: {largest}");
}

/// A target next to black: the set is a sliver around S = 0, where a feasibility tolerance of
/// 1e-10 let the colour slip enough to move the bounds by 3e-5; they must be the simplex's.
#[test]
fn near_black_bounds_equal_the_simplex() {
    let mut rng = StdRng::seed_from_u64(0xb1ac_0001);
    let (s, limits) = box_and_slope();
    let colour = s.space.target_of(&random_spectrum(&mut rng, &s, limits));
    let target = Target(colour.0.iter().map(|v| v * 1e-6).collect());
    let e = envelope(&s.system, &target, None).unwrap();
    // Near black the set is 1e-3 wide inside a unit box, and the programmes clarabel finishes
    // only at reduced accuracy (6 of 162 here) land within 2e-6 of the simplex, not 1e-6.
    assert_matches_reference(&s, &target, limits, &e, 3e-6);
}

/// One sample of a hand-written envelope: its (lower, upper) bounds and the region's (lo, hi).
type Sample = ((Option<f64>, Option<f64>), (f64, f64));

/// An envelope written by hand: each sample's bounds and the region's own limits there.
fn by_hand(samples: &[Sample]) -> Envelope {
    let n = samples.len();
    Envelope {
        wavelengths_nm: (0..n).map(|i| 380.0 + 5.0 * i as f64).collect(),
        window_nm: None,
        status: EnvelopeStatus::Solved,
        lower: samples.iter().map(|s| s.0 .0).collect(),
        upper: samples.iter().map(|s| s.0 .1).collect(),
        lowest: vec![None; n],
        highest: vec![None; n],
        region: LinearRegion {
            lower: samples.iter().map(|s| s.1 .0).collect(),
            upper: samples.iter().map(|s| s.1 .1).collect(),
            max_step: f64::INFINITY,
        },
        reduced_accuracy: 0,
        elapsed: Duration::ZERO,
    }
}

#[test]
fn a_sample_is_at_the_region_limits_when_both_bounds_are_within_a_millionth_of_the_span() {
    // Tolerance 1e-6 · max(hi − lo, 1): 1e-5 for the region [10, 20], 1e-6 for [0.2, 0.7]. An
    // infinite bound matches only an unbounded side.
    let (inf, wide, narrow) = (f64::INFINITY, (10.0, 20.0), (0.2, 0.7));
    let e = by_hand(&[
        ((Some(10.0), Some(20.0)), wide),                   // yes
        ((Some(10.0 + 0.9e-5), Some(20.0 - 0.9e-5)), wide), // yes
        ((Some(10.0 + 2e-5), Some(20.0)), wide),            // no: the floor is 2e-5 inside
        ((Some(10.0), Some(19.0)), wide),                   // no: the ceiling is inside
        ((None, Some(20.0)), wide),                         // no: −∞ against a finite floor
        ((Some(0.2 + 0.9e-6), Some(0.7)), narrow),          // yes
        ((Some(0.2 + 2e-6), Some(0.7)), narrow),            // no
        ((None, None), (-inf, inf)),                        // yes: unbounded both ways
        ((None, Some(0.7)), (-inf, 0.7)),                   // yes: unbounded below
    ]);
    assert_eq!(e.at_region_limits(), 5);
}

#[test]
fn the_widest_band_is_the_largest_finite_upper_minus_lower() {
    // Widths 1, 0.5, (unbounded), 2.5, 1.9: the widest is sample 3. (Largest sum: sample 1;
    // largest ratio: sample 4.)
    let any = (0.0, 100.0);
    let e = by_hand(&[
        ((Some(1.0), Some(2.0)), any),
        ((Some(10.0), Some(10.5)), any),
        ((None, Some(100.0)), any),
        ((Some(2.0), Some(4.5)), any),
        ((Some(0.5), Some(2.4)), any),
    ]);
    assert_eq!(e.widest(), Some(3));
    assert_eq!(by_hand(&[((None, Some(1.0)), any)]).widest(), None);
}

#[test]
fn without_inequalities_the_set_is_affine_and_only_the_fixed_samples_are_bounded() {
    // band:500,600 alone fixes S = 0 outside the band and leaves it free inside: the metamer
    // set is an affine space. Outside the band both bounds are 0; inside, nothing is bounded (a
    // free sample can trade against others in the band). A bright colour, ‖t‖ > 1, so that the
    // consistency test's tolerance 1e-9·(1 + ‖b‖) is tried where ‖b‖ matters.
    let s = setup("srgb", "emission", &["band:500,600"]);
    let grid = s.settings.grid;
    let inside = |i: usize| (500.0..=600.0).contains(&grid.wavelength_nm(i));
    let spectrum: Vec<f64> = (0..grid.len())
        .map(|i| if inside(i) { 0.5 } else { 0.0 })
        .collect();
    let target = s.space.target_of(&spectrum);
    assert!(target.norm() > 1.0, "{target:?}");
    let e = envelope(&s.system, &target, None).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Unbounded);
    for i in 0..grid.len() {
        let nm = grid.wavelength_nm(i);
        if inside(i) {
            assert_eq!((e.lower[i], e.upper[i]), (None, None), "{nm} nm");
        } else {
            for b in [e.lower[i], e.upper[i]] {
                assert!(b.is_some_and(|v| v.abs() < 1e-12), "{nm} nm: {b:?}");
            }
        }
    }
    // Two samples free (380–385 nm) cannot give three independent channels: no spectrum, and
    // the least-squares residual (far above the tolerance) says so.
    let s = setup("srgb", "emission", &["band:380,385"]);
    let e = envelope(&s.system, &Target(vec![0.3, 0.2, 0.1]), None).unwrap();
    assert_eq!(e.status, EnvelopeStatus::Infeasible);
    assert!(e.lower.is_empty() && e.upper.is_empty());
}
