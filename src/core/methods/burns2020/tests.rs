//! Unit tests of [`super`] (burns2020).

use super::*;
use crate::core::methods::rmse;

fn all_free(l: usize) -> Vec<bool> {
    vec![true; l]
}

fn accuracy() -> Accuracy {
    Accuracy::new(1e-6, 50).unwrap()
}

/// The colour residual ‖t − A·ρ‖.
fn miss(f: &Frame, t: &Target, rho: &[f64]) -> f64 {
    t.distance(&f.space.achieved(rho))
}

#[test]
fn illss_stays_within_its_range_even_when_it_stops_short() {
    // One-sample reflectances at 650 and 655 nm: the runs hit the cap of 50 steps while an
    // unfixed sample is still above 1 (found by running every sample of the sweep).
    let f = Frame::new().unwrap();
    let illss = Illss::new(&f, accuracy()).unwrap();
    let mut short = 0;
    for i in [54, 55] {
        let mut rho = vec![0.0; f.samples()];
        rho[i] = 1.0;
        let r = illss.recover(&f.target_of(&rho)).unwrap();
        short += usize::from(!r.converged);
        assert!(r.values.iter().all(|v| *v > 0.0 && *v <= 1.0), "sample {i}");
    }
    assert!(short > 0, "the case of a run stopped short was exercised");
}

#[test]
fn colorchecker_round_trips_positive_and_bounded() {
    let f = Frame::new().unwrap();
    let llss = Llss::new(&f, accuracy()).unwrap();
    let illss = Illss::new(&f, accuracy()).unwrap();
    let patches = f.colorchecker();
    let (mut err_l, mut err_i) = (0.0, 0.0);
    for truth in &patches {
        let t = f.target_of(truth);
        let (rl, ri) = (llss.recover(&t).unwrap(), illss.recover(&t).unwrap());
        for (name, r) in [("llss", &rl), ("illss", &ri)] {
            assert!(r.converged && r.iterations <= 50, "{name} {t:?} {r:?}");
            assert!(
                miss(&f, &t, &r.values) <= accuracy().threshold(&t),
                "{name} {t:?}"
            );
            assert!(f.delta_e(&t, &r.values) < 1e-3, "{name} {t:?}");
            assert!(r.values.iter().all(|v| *v > 0.0), "{name} {t:?}");
        }
        assert!(ri.values.iter().all(|v| *v <= 1.0 + 1e-9), "{t:?}");
        err_l += rmse(&rl.values, truth) / patches.len() as f64;
        err_i += rmse(&ri.values, truth) / patches.len() as f64;
    }
    // Regression guard on a figure measured on this data (reproduce: this test, printing err_l
    // and err_i): mean spectral RMSE 0.0656 for both, no patch's LLSS exceeds 1 (published
    // LLSS figure on the ColorChecker: ≈ 0.066).
    assert!(err_l < 0.07 && err_i < 0.07, "{err_l} {err_i}");
}

#[test]
fn a_neutral_gives_a_constant() {
    let f = Frame::new().unwrap();
    let t = f.target_of(&vec![0.4; f.samples()]);
    let r = Llss::new(&f, accuracy()).unwrap().recover(&t).unwrap();
    assert!(r.converged);
    for v in &r.values {
        assert!((v - 0.4).abs() < 1e-6, "{v}");
    }
}

#[test]
fn the_jacobian_matches_finite_differences_and_holds_at_the_solution() {
    let f = Frame::new().unwrap();
    let n = Newton::new(&f, accuracy()).unwrap();
    let l = n.samples();
    let t = DVector::from_column_slice(&[0.3, 0.2, 0.1]);
    let z = DVector::from_fn(l, |i, _| (i as f64 * 0.13).sin() * 0.7 - 0.5);
    let mu = DVector::from_column_slice(&[0.4, -0.3, 0.2]);
    // Some samples fixed: only the free columns and μ are compared (a fixed column is zero).
    let free: Vec<bool> = (0..l).map(|i| i % 7 != 3).collect();
    let j = n.jacobian(&z, &mu, &free);
    // F at (z, μ) with coordinate `col` of (z, μ) moved by `h`.
    let at = |col: usize, h: f64| {
        let (mut z, mut mu) = (z.clone(), mu.clone());
        match col.checked_sub(l) {
            None => z[col] += h,
            Some(c) => mu[c] += h,
        }
        n.residual(&t, &z, &mu, &free).f
    };
    let live = |k: &usize| *k >= l || free[*k];
    for col in (0..l + 3).filter(live) {
        let fd = (at(col, 1e-6) - at(col, -1e-6)) / 2e-6;
        for row in (0..l + 3).filter(live) {
            let (fd, an) = (fd[row], j[(row, col)]);
            assert!((fd - an).abs() < 1e-6, "({row}, {col}): {fd} vs {an}");
        }
    }
    // The structured step solves the same system as the dense LU.
    let res = n.residual(&t, &z, &mu, &free);
    let fast = n
        .structured_step(&z, &mu, &free, &res.f)
        .expect("a regular point");
    let dense = j.clone().lu().solve(&(-&res.f)).unwrap();
    assert!(
        (&fast - &dense).norm() < 1e-8 * dense.norm(),
        "{} vs {}",
        fast.norm(),
        dense.norm()
    );
    // The precomputed first step is the dense solve at the start.
    let (zero_z, zero_mu) = (DVector::zeros(l), DVector::zeros(3));
    let res0 = n.residual(&t, &zero_z, &zero_mu, &all_free(l));
    let first = n
        .first_step(&zero_z, &zero_mu, &all_free(l), &res0.f)
        .unwrap();
    let dense0 = n
        .jacobian(&zero_z, &zero_mu, &all_free(l))
        .lu()
        .solve(&(-&res0.f))
        .unwrap();
    assert!((&first - &dense0).norm() < 1e-9 * dense0.norm());
    assert!(
        n.first_step(&z, &mu, &free, &res.f).is_none(),
        "only at the start"
    );
    // At μ = 0 the block is 2D, singular: the structured route declines.
    let flat = DVector::zeros(l);
    let zero = DVector::zeros(3);
    let res0 = n.residual(&t, &flat, &zero, &all_free(l));
    assert!(n
        .structured_step(&flat, &zero, &all_free(l), &res0.f)
        .is_none());
    // At a converged LLSS solution, 2Dz + e^z ∘ Aᵀμ = 0 and A·e^z = t.
    let (mut z, mut mu) = (DVector::zeros(l), DVector::zeros(3));
    let all = vec![true; l];
    let strict = Newton::new(&f, Accuracy::new(1e-12, 50).unwrap()).unwrap();
    assert!(
        strict
            .solve(&Target(t.as_slice().to_vec()), &mut z, &mut mu, &all, 50)
            .1
    );
    let res = n.residual(&t, &z, &mu, &all);
    assert!(res.f.norm() < 1e-9 * res.scale.max(1.0), "{}", res.f.norm());
}

#[test]
fn a_bright_yellow_exceeds_one_in_llss_but_not_in_illss() {
    let f = Frame::new().unwrap();
    let t = Target(vec![0.9, 0.85, 0.05]);
    let rl = Llss::new(&f, accuracy()).unwrap().recover(&t).unwrap();
    assert!(rl.converged && rl.values.iter().any(|v| *v > 1.0), "{rl:?}");
    let ri = Illss::new(&f, accuracy()).unwrap().recover(&t).unwrap();
    assert!(ri.converged, "{ri:?}");
    assert!(ri.iterations > rl.iterations);
    assert!(
        ri.values.iter().all(|v| *v > 0.0 && *v <= 1.0 + 1e-9),
        "{ri:?}"
    );
    assert!(miss(&f, &t, &ri.values) <= accuracy().threshold(&t));
}

#[test]
fn unreachable_targets_and_short_caps_do_not_converge() {
    let f = Frame::new().unwrap();
    let llss = Llss::new(&f, accuracy()).unwrap();
    let illss = Illss::new(&f, accuracy()).unwrap();
    // Black is the apex of the cone {A·ρ : ρ > 0} and (0.2, −0.3, 0.2) has negative
    // luminance: no ρ > 0 makes either. Brighter than white is out of reach of ρ ≤ 1.
    let black_and_negative = [vec![0.0; 3], vec![0.2, -0.3, 0.2]];
    for t in black_and_negative {
        for m in [&llss as &dyn Recover, &illss] {
            let r = m.recover(&Target(t.clone())).unwrap();
            assert!(!r.converged, "{t:?} {r:?}");
            assert!(r.values.iter().all(|v| v.is_finite() && *v >= 0.0), "{r:?}");
        }
    }
    let r = illss.recover(&Target(vec![1.3; 3])).unwrap();
    assert!(
        !r.converged && r.values.iter().all(|v| v.is_finite() && *v <= 1.0),
        "{r:?}"
    );
    // A negative component alone is no failure: this cyan is outside the sRGB gamut but
    // inside the cone, and LLSS reaches it.
    let cyan = Target(vec![-0.1, 0.5, 0.5]);
    let r = llss.recover(&cyan).unwrap();
    assert!(r.converged && miss(&f, &cyan, &r.values) <= accuracy().threshold(&cyan));
    let one = Accuracy::new(1e-6, 1).unwrap();
    let t = Target(vec![0.3, 0.2, 0.1]);
    for m in [
        Box::new(Llss::new(&f, one).unwrap()) as Box<dyn Recover>,
        Box::new(Illss::new(&f, one).unwrap()),
    ] {
        let r = m.recover(&t).unwrap();
        assert!(!r.converged && r.iterations == 1, "{r:?}");
        assert!(r.values.iter().all(|v| v.is_finite()));
    }
    assert!(llss.recover(&Target(vec![f64::NAN, 0.0, 0.0])).is_err());
}
