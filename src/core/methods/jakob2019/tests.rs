//! Unit tests of [`super`] (jakob2019).

use super::cache;
use super::fit::{lab_and_jacobian, Sigmoid};
use super::table::cell_target;
use super::*;
use crate::core::error::Error;
use crate::core::methods::{Accuracy, Frame, Preparation, Recover};
use crate::core::spectra::colorimetry::Xyz;
use crate::core::spectra::space::Target;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

fn frame() -> &'static Frame {
    static F: OnceLock<Frame> = OnceLock::new();
    F.get_or_init(|| Frame::new().unwrap())
}

fn default_accuracy() -> Accuracy {
    Accuracy::new(1e-6, 50).unwrap()
}

/// The tables at res 8 and 16, built once (no cache) and shared by the tests.
fn table(resolution: usize) -> &'static Jakob2019Table {
    static T8: OnceLock<Jakob2019Table> = OnceLock::new();
    static T16: OnceLock<Jakob2019Table> = OnceLock::new();
    let cell = if resolution == 8 { &T8 } else { &T16 };
    cell.get_or_init(|| {
        let started = std::time::Instant::now();
        let t = Jakob2019Table::prepare(frame(), resolution, &Preparation::default()).unwrap();
        eprintln!(
            "jakob2019 table res {resolution}: built in {:?}",
            started.elapsed()
        );
        t
    })
}

/// Linear-sRGB colours on an n×n×n grid over [lo, hi]³.
fn srgb_grid(n: usize, lo: f64, hi: f64) -> Vec<Target> {
    let v = |i: usize| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let mut out = Vec::new();
    for r in 0..n {
        for g in 0..n {
            for b in 0..n {
                out.push(Target(vec![v(r), v(g), v(b)]));
            }
        }
    }
    out
}

fn residual(f: &Frame, t: &Target, rho: &[f64]) -> f64 {
    let got = f.target_of(rho);
    (0..3)
        .map(|k| (t.0[k] - got.0[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn lab_and_its_jacobian_match_the_formula_and_finite_differences() {
    let f = frame();
    let m = Sigmoid::new(f);
    // The Lab here is colorimetry's, including the linear segment near black.
    for xyz in [[0.3, 0.2, 0.6], [1e-4, 2e-3, 5e-5], [0.9, 1.0, 1.05]] {
        let mine = lab_and_jacobian(xyz, m.white).0;
        let theirs = f.lab(Xyz(xyz)).0;
        for k in 0..3 {
            assert!((mine[k] - theirs[k]).abs() < 1e-12, "{mine:?} {theirs:?}");
        }
    }
    // ∂Lab/∂c against central differences, at a flat, a saturated and a dark point.
    for c in [[0.0, 0.0, 0.0], [-30.0, 25.0, -4.0], [2.0, -8.0, -9.0]] {
        let e = m.evaluate(c);
        for k in 0..3 {
            let h = 1e-6 * (1.0 + c[k].abs());
            let (mut up, mut down) = (c, c);
            up[k] += h;
            down[k] -= h;
            let (lu, ld) = (m.evaluate(up).lab, m.evaluate(down).lab);
            for r in 0..3 {
                let fd = (lu[r] - ld[r]) / (2.0 * h);
                let an = e.jacobian[r][k];
                assert!(
                    (fd - an).abs() <= 1e-6 * (1.0 + an.abs()),
                    "c={c:?} ∂Lab{r}/∂c{k}: analytic {an}, differences {fd}"
                );
            }
        }
        // And A·ρ is the frame's colour of the spectrum.
        let rho = m.spectrum(c);
        let want = f.target_of(&rho);
        for k in 0..3 {
            assert!((e.colour[k] - want.0[k]).abs() < 1e-12);
        }
    }
}

#[test]
fn spectra_stay_strictly_inside_the_unit_interval_for_any_target() {
    let f = frame();
    let fit = Jakob2019Fit::new(f, default_accuracy()).unwrap();
    let targets = [
        vec![0.0, 0.0, 0.0],
        vec![1.0, 1.0, 1.0],
        vec![3.0, 3.0, 3.0],
        vec![-0.5, 2.0, 0.1],
        vec![1e3, -1e3, 5.0],
        vec![1e-12, 0.0, 1e-12],
        vec![1.0, 0.0, 0.0],
    ];
    for t in targets.iter().map(|t| Target(t.clone())) {
        for r in [fit.recover(&t).unwrap(), table(8).recover(&t).unwrap()] {
            assert!(
                r.values
                    .iter()
                    .all(|v| v.is_finite() && *v > 0.0 && *v < 1.0),
                "{t:?}: {:?}",
                r.values
            );
        }
    }
    // The extremes of the coefficient box are still inside.
    let m = Sigmoid::new(f);
    for c in [[MAX_COEFFICIENT; 3], [-MAX_COEFFICIENT; 3]] {
        assert!(m.spectrum(c).iter().all(|v| *v > 0.0 && *v < 1.0));
    }
}

#[test]
fn the_fit_reproduces_in_gamut_srgb() {
    let f = frame();
    let fit = Jakob2019Fit::new(f, default_accuracy()).unwrap();
    let (mut worst, mut most) = (0.0f64, 0);
    for t in srgb_grid(5, 0.02, 0.98) {
        let r = fit.recover(&t).unwrap();
        assert!(r.converged, "{t:?} after {} steps", r.iterations);
        assert!(residual(f, &t, &r.values) <= default_accuracy().threshold(&t));
        worst = worst.max(f.delta_e(&t, &r.values));
        most = most.max(r.iterations);
    }
    eprintln!("jakob2019 fit over 5³ sRGB: max ΔE00 {worst:.2e}, max steps {most}");
    assert!(worst < 1e-4, "max ΔE00 {worst}");
}

#[test]
fn colorchecker_round_trips() {
    let f = frame();
    let fit = Jakob2019Fit::new(f, default_accuracy()).unwrap();
    let patches = f.colorchecker();
    let mut worst = 0.0f64;
    for rho in &patches {
        let t = f.target_of(rho);
        let r = fit.recover(&t).unwrap();
        assert!(r.converged, "{t:?}");
        worst = worst.max(f.delta_e(&t, &r.values));
    }
    eprintln!("jakob2019 fit over the ColorChecker: max ΔE00 {worst:.2e}");
    assert!(worst < 1e-4, "max ΔE00 {worst}");
}

#[test]
fn a_monochromatic_target_is_out_of_reach() {
    let f = frame();
    let acc = default_accuracy();
    let fit = Jakob2019Fit::new(f, acc).unwrap();
    let at = f.grid().nearest_index(520.0).unwrap();
    let mut line = vec![0.0; f.samples()];
    line[at] = 1.0;
    let t = f.target_of(&line);
    assert!(
        t.0.iter().any(|v| *v < 0.0),
        "520 nm lies outside the sRGB cube: {t:?}"
    );
    let r = fit.recover(&t).unwrap();
    assert!(!r.converged);
    assert!(r
        .values
        .iter()
        .all(|v| v.is_finite() && *v > 0.0 && *v < 1.0));
    assert!(residual(f, &t, &r.values) > acc.threshold(&t));
    // Black is out of reach too (ρ > 0 everywhere), but the answer is near it.
    let black = Target(vec![0.0; 3]);
    let r = fit.recover(&black).unwrap();
    assert!(!r.converged && r.values.iter().all(|v| *v > 0.0 && *v < 1e-3));
    // The sRGB white is ρ ≡ 1 exactly (the frame is white-balanced): a corner of the space, which
    // the sigmoid (ρ < 1 everywhere) only approaches.
    let ones = f.target_of(&vec![1.0; f.samples()]);
    assert!(ones.0.iter().all(|v| (v - 1.0).abs() < 1e-12), "{ones:?}");
    let white = Target(vec![1.0; 3]);
    let r = fit.recover(&white).unwrap();
    let e = f.delta_e(&white, &r.values);
    assert!(
        r.values.iter().all(|v| *v < 1.0) && e < 1e-3,
        "white: ΔE00 {e}"
    );
}

#[test]
fn the_table_reproduces_the_fit_at_its_nodes_and_improves_with_resolution() {
    let f = frame();
    let t8 = table(8);
    // At the nodes the lookup is the fit, up to f32 rounding. Black (z = 0) and the sRGB
    // white (1, 1, 1) are excluded: black lies outside the sigmoid's space and white on its
    // corner (see the failure-mode test).
    let axis = |i: usize| i as f64 / 7.0;
    let mut at_nodes = 0.0f64;
    for channel in 0..3 {
        for &z in &t8.z[1..] {
            for (xi, yi) in (0..8).flat_map(|x| (0..8).map(move |y| (x, y))) {
                let t = Target(cell_target(channel, z, axis(xi), axis(yi)).to_vec());
                let e = f.delta_e(&t, &t8.recover(&t).unwrap().values);
                if t.0 == [1.0; 3] {
                    assert!(e < 1e-3, "white: ΔE00 {e}");
                } else {
                    at_nodes = at_nodes.max(e);
                }
            }
        }
    }
    // Between the nodes: colours off the res-8 and res-16 grids.
    let between = |t: &Jakob2019Table| {
        let errors: Vec<f64> = srgb_grid(6, 0.03, 0.97)
            .iter()
            .map(|c| f.delta_e(c, &t.recover(c).unwrap().values))
            .collect();
        let max = errors.iter().cloned().fold(0.0, f64::max);
        (errors.iter().sum::<f64>() / errors.len() as f64, max)
    };
    let (mean8, max8) = between(t8);
    let (mean16, max16) = between(table(16));
    eprintln!(
        "jakob2019 table: nodes max ΔE00 {at_nodes:.2e}; between res 8 mean {mean8:.3} max {max8:.3}, \
         res 16 mean {mean16:.3} max {max16:.3}"
    );
    assert!(at_nodes < 1e-4, "ΔE00 at the nodes {at_nodes}");
    assert!(mean16 < mean8, "res 16 mean {mean16} vs res 8 mean {mean8}");
    assert!(
        mean8 < 1.5 && mean16 < 0.4,
        "res 8 mean {mean8}, res 16 mean {mean16}"
    );
    assert!(
        max8 < 8.0 && max16 < 4.0,
        "res 8 max {max8}, res 16 max {max16}"
    );
}

#[test]
fn the_table_is_cached_checked_and_regenerated_when_damaged() {
    let f = frame();
    let dir = std::env::temp_dir().join(format!("metamer-jakob2019-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let calls = AtomicUsize::new(0);
    let counting = |_: f64| {
        calls.fetch_add(1, Ordering::Relaxed);
    };
    let how = Preparation {
        cache_dir: Some(dir.clone()),
        progress: &counting,
        ..Preparation::default()
    };
    let first = Jakob2019Table::prepare(f, 8, &how).unwrap();
    let generated = calls.swap(0, Ordering::Relaxed);
    assert!(generated > 0, "generating reports progress");
    let file = cache::path(&dir, 8, f.samples());
    assert!(file.is_file());
    let again = Jakob2019Table::prepare(f, 8, &how).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 0, "loaded, not regenerated");
    assert_eq!(first.coefficients, again.coefficients);
    // The same bytes as a table generated without a cache.
    assert_eq!(first.coefficients, table(8).coefficients);
    // A truncated file is detected and replaced.
    let len = std::fs::metadata(&file).unwrap().len();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&file)
        .unwrap()
        .set_len(len / 2)
        .unwrap();
    let repaired = Jakob2019Table::prepare(f, 8, &how).unwrap();
    assert!(calls.swap(0, Ordering::Relaxed) > 0, "regenerated");
    assert_eq!(repaired.coefficients, first.coefficients);
    assert_eq!(std::fs::metadata(&file).unwrap().len(), len);
    // A flipped byte is detected by the checksum.
    let mut bytes = std::fs::read(&file).unwrap();
    bytes[100] ^= 1;
    let key = cache::fingerprint(f);
    assert!(cache::decode(&bytes, 8, f.samples(), &key).is_none());
    bytes[100] ^= 1;
    assert!(cache::decode(&bytes, 8, f.samples(), &key).is_some());
    assert!(cache::decode(&bytes, 9, f.samples(), &key).is_none());
    // No temporary files are left behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_resolution_is_refused() {
    for r in [0, 1, 257] {
        let e = Jakob2019Table::prepare(frame(), r, &Preparation::default());
        assert!(matches!(e, Err(Error::BadArgument(_))), "{r}");
    }
    let fit = Jakob2019Fit::new(frame(), default_accuracy()).unwrap();
    assert!(fit.recover(&Target(vec![f64::NAN, 0.0, 0.0])).is_err());
    assert!(table(8).recover(&Target(vec![0.1, 0.2])).is_err());
}
