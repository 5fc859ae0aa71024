//! Targets of extreme magnitude (1e-300 … 1e300) end honestly: a finite residual, a status that
//! the recomputed residual bears out, and a ΔE that is a number.

use metamer::core::metamers::envelope::EnvelopeStatus;
use metamer::core::solve::{reconstruct, Finish, Settings, Status};
use metamer::core::spectra::Target;

fn settings(constraints: &[&str], mode: &str, solver: &str) -> Settings {
    Settings {
        constraints: constraints.iter().map(|s| s.to_string()).collect(),
        mode: mode.into(),
        solver: solver.into(),
        ..Settings::default()
    }
}

/// Every scale from 1e-300 to 1e300, in steps of 1e50 (both ends included).
fn scales() -> impl Iterator<Item = f64> {
    (-6..=6).map(|e| 10f64.powi(50 * e))
}

#[test]
fn huge_and_tiny_grey_targets_converge_with_finite_residuals_under_homogeneous_constraints() {
    for (constraints, solver) in [
        (&["none"][..], "cycle"),
        (&["nonneg"][..], "cycle"),
        (&["nonneg"][..], "newton"),
        (&["nonneg"][..], "cycle-sor"),
    ] {
        let setup = settings(constraints, "emission", solver).prepare().unwrap();
        for scale in scales() {
            let t = Target(vec![0.3 * scale, 0.4 * scale, 0.5 * scale]);
            let s = reconstruct(&t, &setup).unwrap();
            let what = format!("{constraints:?} {solver} at {scale:e}");
            assert!(s.residual.is_finite(), "{what}: residual {}", s.residual);
            assert!(s.values.iter().all(|v| v.is_finite()), "{what}");
            assert_eq!(s.status, Status::Converged, "{what}: {:?}", s.status);
            // The status rests on the recomputed residual, relative to the target.
            assert!(s.residual <= 1e-6 * t.norm(), "{what}: {}", s.residual);
            // (Newton counts its iterations after the first solve, which is already exact here.)
            assert!(s.steps > 0 || solver == "newton", "{what}: no step taken");
            let de = setup.space.delta_e(&t.0, &s.achieved.0);
            assert!(de.is_finite() && de < 0.01, "{what}: ΔE {de}");
        }
    }
}

#[test]
fn a_huge_target_under_a_box_is_infeasible_at_its_true_distance() {
    for solver in ["cycle", "newton"] {
        let setup = settings(&["box:0,1"], "reflectance:d65", solver)
            .prepare()
            .unwrap();
        for scale in [1e100, 1e200, 1e300] {
            let t = Target(vec![scale; 3]);
            let s = reconstruct(&t, &setup).unwrap();
            assert_eq!(s.status, Status::Infeasible, "{solver} {scale:e}");
            assert!(s.residual.is_finite() && s.residual > 0.9 * t.norm());
            let r = s.reachability.as_ref().expect("decided");
            assert!(r.distance_lower_bound.is_finite() && r.distance_lower_bound > s.threshold);
            // The spectrum stays a reflectance.
            assert!(s.values.iter().all(|v| (0.0..=1.0).contains(v)), "{solver}");
            // The same kind of answer as at 1e10 (issue 36, item 3): the nearest reachable
            // spectrum (here the brightest, ρ ≡ 1 where the light is seen), said so.
            assert_eq!(s.finish, Finish::NearestReachable, "{solver} {scale:e}");
            assert!(
                s.values[10..70].iter().all(|v| *v > 0.99),
                "{solver} {scale:e}"
            );
        }
    }
}

#[test]
fn a_target_far_beyond_the_box_gets_the_support_point_of_its_direction() {
    // From far enough the reachable colour nearest t is the one furthest along t's direction d:
    // ρᵢ = 1 where d·aᵢ > 0 and 0 where d·aᵢ < 0 (aᵢ the colour of sample i). Scaled, the box
    // would be [0, 1e-200] and bounded least squares returned a blue spectrum for this orange.
    for solver in ["cycle", "newton"] {
        let setup = settings(&["box:0,1"], "reflectance:d65", solver)
            .prepare()
            .unwrap();
        let d = [1.5, 0.2, 0.1];
        let t = Target(d.iter().map(|v| v * 1e200).collect());
        let s = reconstruct(&t, &setup).unwrap();
        assert_eq!(
            (s.status, s.finish),
            (Status::Infeasible, Finish::NearestReachable)
        );
        let eff = &setup.space.effective.values;
        let mut decided = 0;
        for (i, v) in s.values.iter().enumerate() {
            let along: f64 = (0..3).map(|c| d[c] * eff[c][i]).sum();
            let scale: f64 = (0..3).map(|c| (d[c] * eff[c][i]).abs()).sum();
            if along.abs() > 0.05 * scale && scale > 1e-6 {
                decided += 1;
                let want = if along > 0.0 { 1.0 } else { 0.0 };
                assert!(
                    (v - want).abs() < 1e-6,
                    "{solver}: sample {i} is {v}, not {want}"
                );
            }
        }
        assert!(decided > 60, "{decided} samples decided");
        let r = s.reachability.expect("decided");
        assert!(r.distance_lower_bound <= r.distance && r.distance <= s.residual * (1.0 + 1e-12));
    }
}

#[test]
fn a_colour_beyond_the_box_is_infeasible_with_the_same_answer_at_every_scale() {
    // 1e10 is solved as it is, 1e300 scaled: the verdict, the kind of spectrum and the note are
    // the same, and so is the envelope's verdict (it said "on the edge" at 1e300).
    let setup = settings(&["box:0,1"], "reflectance:d65", "cycle")
        .prepare()
        .unwrap();
    let mut spectra = Vec::new();
    for scale in [1e10, 1e100, 1e300] {
        let t = Target(vec![scale; 3]);
        let s = reconstruct(&t, &setup).unwrap();
        assert_eq!(
            (s.status, s.finish),
            (Status::Infeasible, Finish::NearestReachable),
            "{scale:e}"
        );
        let notes = metamer::core::solve::record::solution_notes(&s);
        assert!(
            notes.iter().any(|n| n.contains("nearest reachable")),
            "{scale:e}: {notes:?}"
        );
        let e = metamer::core::metamers::envelope::envelope(&setup.system, &t, None).unwrap();
        assert_eq!(e.status, EnvelopeStatus::Infeasible, "{scale:e}");
        spectra.push(s.values);
    }
    for s in &spectra[1..] {
        let d = s
            .iter()
            .zip(&spectra[0])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            d < 1e-6,
            "the nearest reachable spectrum differs by {d} between scales"
        );
    }
}

#[test]
fn a_tiny_target_under_a_box_is_reachable_and_converges() {
    let setup = settings(&["box:0,1"], "reflectance:d65", "cycle")
        .prepare()
        .unwrap();
    for scale in [1e-100, 1e-200, 1e-300] {
        let t = Target(vec![0.2 * scale, 0.3 * scale, 0.25 * scale]);
        let s = reconstruct(&t, &setup).unwrap();
        assert_eq!(s.status, Status::Converged, "{scale:e}");
        assert!(s.residual > 0.0 || s.values.iter().any(|v| *v > 0.0));
        assert!(s.residual <= 1e-6 * t.norm(), "{scale:e}: {}", s.residual);
    }
}

#[test]
fn a_step_by_step_run_refuses_an_extreme_target_instead_of_claiming_it() {
    let setup = Settings::default().prepare().unwrap();
    let err = setup
        .system
        .run(&Target(vec![1e200; 3]), &setup.solver)
        .unwrap_err()
        .to_string();
    assert!(err.contains("1e200"), "{err}");
}

#[test]
fn an_extreme_target_is_the_same_problem_as_its_scaled_copy_bit_for_bit() {
    // t and t/s with s a power of two are the same problem: the spectrum, the nearest reachable
    // colour and spectrum, the distance and its proven bound all scale by s exactly.
    use metamer::core::solve::scale::scale_of;
    for solver in ["cycle", "newton"] {
        let setup = settings(&["box:0,1"], "reflectance:d65", solver)
            .prepare()
            .unwrap();
        // (Deep inside the object-colour solid at 1e-200: converged. A target far beyond it is
        // not solved scaled, where the box would shrink to 1e-200 wide: see the next test.)
        for big in [1e-200] {
            let t = Target(vec![1.5 * big, 0.2 * big, 0.1 * big]);
            let s = scale_of(&t).expect("out of the normal range");
            let small = Target(t.0.iter().map(|v| v / s).collect());
            // The same problem divided by s: the box divided too, [0, 1/s] (1/s prints exactly).
            let scaled_box = format!("box:0,{}", 1.0 / s);
            let scaled_setup = settings(&[&scaled_box], "reflectance:d65", solver)
                .prepare()
                .unwrap();
            let a = reconstruct(&t, &setup).unwrap();
            let b = reconstruct(&small, &scaled_setup).unwrap();
            let what = format!("{solver} {big:e}");
            assert_eq!(a.status, b.status, "{what}");
            assert_eq!(a.status, Status::Converged, "{what}");
            let times_s = |v: &[f64]| v.iter().map(|x| x * s).collect::<Vec<f64>>();
            assert_eq!(a.values, times_s(&b.values), "{what}");
            assert_eq!(a.steps, b.steps, "{what}");
            assert_eq!(a.reachability.is_some(), b.reachability.is_some(), "{what}");
            let (Some(ra), Some(rb)) = (a.reachability, b.reachability) else {
                assert!(
                    big < 1.0,
                    "{what}: an infeasible target without its reachability"
                );
                continue;
            };
            assert_eq!(ra.nearest, times_s(&rb.nearest), "{what}");
            assert_eq!(ra.spectrum, times_s(&rb.spectrum), "{what}");
            assert_eq!(ra.distance, rb.distance * s, "{what}");
            assert_eq!(
                ra.distance_lower_bound,
                rb.distance_lower_bound * s,
                "{what}"
            );
        }
    }
}

#[test]
fn a_subnormal_target_is_solved_not_refused() {
    // 1e-320 is below the smallest normal f64 (2⁻¹⁰²² ≈ 2.2e-308): its own power of two would
    // underflow to 0 and the scaled target to ∞.
    for solver in ["cycle", "newton"] {
        let setup = settings(&["nonneg"], "emission", solver).prepare().unwrap();
        for t in [vec![1e-320, 0.0, 0.0], vec![3e-310, 4e-310, 5e-310]] {
            let target = Target(t.clone());
            let s = reconstruct(&target, &setup).unwrap();
            assert!(s.values.iter().all(|v| v.is_finite() && *v >= 0.0), "{t:?}");
            assert!(s.residual.is_finite(), "{t:?} {solver}: {}", s.residual);
            if s.status == Status::Converged {
                assert!(
                    s.residual <= 1e-6 * target.norm() + f64::MIN_POSITIVE,
                    "{t:?}"
                );
            }
        }
    }
}
