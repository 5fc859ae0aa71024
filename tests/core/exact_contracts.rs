//! The exact solvers meet their optimality conditions, checked from outside.
//!
//! Bounded least squares, min ½‖A·x − b‖² over lo ≤ x ≤ hi, is a convex programme, so its
//! Karush–Kuhn–Tucker conditions are necessary and sufficient: with w = Aᵀ(b − A·x),
//! wᵢ ≤ 0 where xᵢ = lo, wᵢ ≥ 0 where xᵢ = hi, wᵢ = 0 where lo < xᵢ < hi. Any x that meets them
//! (to the rounding of w) is a minimiser, and a wrong one cannot. Likewise the dual Newton
//! solver's minimum-norm spectrum min ½‖S‖² subject to A·S = t, lo ≤ S ≤ hi is characterised by
//! S = clip(Aᵀy, lo, hi) for some y with A·S = t. The certificate of unreachability must be a
//! lower bound on the distance, equal to it at the nearest point.

use metamer::core::solve::bvls::{bvls, distance_lower_bound};
use metamer::core::solve::cycle::Finish;
use metamer::core::solve::dual_newton::dual_newton;
use metamer::core::solve::{reconstruct, Settings, Status};
use metamer::core::spectra::Target;

/// A small deterministic generator (Knuth's MMIX LCG), so that the cases are the same every run.
struct Lcg(u64);

impl Lcg {
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A·x for row-major A.
fn times(a: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    a.iter()
        .map(|row| row.iter().zip(x).map(|(a, x)| a * x).sum())
        .collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Checks the KKT conditions of bounded least squares for `x`, with the rounding allowance `tol`
/// on w; returns a description of the first violation.
fn kkt_violation(
    a: &[Vec<f64>],
    b: &[f64],
    x: &[f64],
    lo: f64,
    hi: f64,
    tol: f64,
) -> Option<String> {
    let r: Vec<f64> = b.iter().zip(times(a, x)).map(|(b, ax)| b - ax).collect();
    for (i, &xi) in x.iter().enumerate() {
        if !(lo..=hi).contains(&xi) {
            return Some(format!("x[{i}] = {xi} outside [{lo}, {hi}]"));
        }
        let w: f64 = (0..a.len()).map(|c| a[c][i] * r[c]).sum();
        // Unscaling the columns may leave a bound value an ulp off.
        let at_lo = lo.is_finite() && xi - lo <= 1e-12 * (1.0 + lo.abs());
        let at_hi = hi.is_finite() && hi - xi <= 1e-12 * (1.0 + hi.abs());
        let ok = match (at_lo, at_hi) {
            (true, _) => w <= tol,
            (_, true) => w >= -tol,
            _ => w.abs() <= tol,
        };
        if !ok {
            return Some(format!(
                "x[{i}] = {xi} (lo {at_lo}, hi {at_hi}) has w = {w}"
            ));
        }
    }
    None
}

/// The effective sRGB curves (times Δλ) on the default grid, as the solvers see them.
fn srgb_matrix(mode: &str) -> Vec<Vec<f64>> {
    let setup = Settings {
        mode: mode.into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    setup.system.response_matrix()
}

/// A bounded least-squares problem: its name, A (row-major), b, lo and hi.
type Problem = (String, Vec<Vec<f64>>, Vec<f64>, f64, f64);

/// Problems with known character: the sRGB curves with targets inside, on the edge of and outside
/// each bound's reachable set, and random matrices of mixed sign.
fn problems() -> Vec<Problem> {
    let inf = f64::INFINITY;
    let mut out = Vec::new();
    let emission = srgb_matrix("emission");
    let reflectance = srgb_matrix("reflectance:d65");
    for (t, lo, hi) in [
        ([0.3, 0.2, 0.1], 0.0, inf),
        ([1.0, -0.2, 0.3], 0.0, inf),
        ([0.0, 1.0, 0.0], 0.0, inf),
        ([-0.1, -0.1, -0.1], 0.0, inf),
        ([0.5, 0.5, 0.5], 0.0, 1.0),
        ([1.2, 0.1, 0.1], 0.0, 1.0),
        ([0.9, 0.95, 0.9], 0.0, 1.0),
        ([0.2, 0.7, 0.1], 0.1, 0.9),
        ([0.3, 0.3, 0.3], -0.5, 0.5),
    ] {
        let a = if hi.is_finite() {
            &reflectance
        } else {
            &emission
        };
        out.push((
            format!("srgb {t:?} in [{lo}, {hi}]"),
            a.clone(),
            t.to_vec(),
            lo,
            hi,
        ));
    }
    let mut rng = Lcg(18);
    for k in 0..36 {
        let (n, l) = (2 + k % 3, 5 + 3 * (k % 5));
        let a: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..l).map(|_| rng.uniform(-1.0, 1.0)).collect())
            .collect();
        let b: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
        // Every kind of bound pair, including the ones no constraint spells (bvls is general).
        let (lo, hi) = match k % 6 {
            0 => (0.0, inf),
            1 => (0.0, 1.0),
            2 => (-0.3, 0.4),
            3 => (0.2, 0.25),
            4 => (-inf, 0.1),
            _ => (-inf, inf),
        };
        out.push((
            format!("random {k} ({n}×{l}) in [{lo}, {hi}]"),
            a,
            b,
            lo,
            hi,
        ));
    }
    out
}

#[test]
fn bounded_least_squares_meets_the_kkt_conditions() {
    for (name, a, b, lo, hi) in problems() {
        let r = bvls(&a, &b, lo, hi);
        assert!(r.optimal, "{name}: not optimal ({r:?})");
        let scale = a.iter().map(|row| norm(row)).fold(0.0, f64::max) * (norm(&b) + 1.0);
        if let Some(why) = kkt_violation(&a, &b, &r.x, lo, hi, 1e-9 * scale) {
            panic!("{name}: {why}");
        }
        // The reported colour and distance are those of the minimiser.
        let ax = times(&a, &r.x);
        for (n, want) in r.nearest.iter().zip(&ax) {
            assert!((n - want).abs() <= 1e-12 * (1.0 + want.abs()), "{name}");
        }
        let d = norm(&b.iter().zip(&ax).map(|(b, p)| b - p).collect::<Vec<_>>());
        assert!(
            (r.distance - d).abs() <= 1e-12 * (1.0 + d),
            "{name}: {} vs {d}",
            r.distance
        );
        // At the nearest point the certificate equals the distance (the normal b − p supports the
        // set there); it never exceeds it.
        let bound = distance_lower_bound(&a, &b, &r.nearest, lo, hi);
        assert!(
            bound <= d * (1.0 + 1e-9) + 1e-12,
            "{name}: bound {bound} > {d}"
        );
        assert!(bound >= d - 1e-8 * (1.0 + d), "{name}: bound {bound} ≪ {d}");
    }
}

/// On a 1 nm grid (401 samples, so a column-scaled A of norm √401) the optimality test still
/// certifies the optimum: its tolerance must grow with ‖A‖, not shrink, since the rounding of
/// w = Aᵀ(b − A·x) does.
#[test]
fn bounded_least_squares_certifies_on_a_fine_grid() {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        grid: metamer::core::spectra::WavelengthGrid::new(380.0, 1.0, 401).unwrap(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let a = setup.system.response_matrix();
    for t in [
        [0.5, 0.5, 0.5],
        [0.9, 0.95, 0.9],
        [1.2, 0.1, 0.1],
        [0.05, 0.3, 0.9],
        [0.97, 0.99, 0.98],
    ] {
        for (lo, hi) in [(0.0, 1.0), (0.0, f64::INFINITY)] {
            let r = bvls(&a, &t, lo, hi);
            assert!(
                r.optimal,
                "{t:?} in [{lo}, {hi}]: {} iterations",
                r.iterations
            );
        }
    }
}

/// The problem is homogeneous: scaling b and both bounds by s scales x and the distance by s.
/// With s a power of two the arithmetic scales exactly, so only the method's own tolerances (which
/// must scale with ‖b‖, not against it) could tell s = 2⁻⁴⁰ or 2⁴⁰ from 1.
#[test]
fn bounded_least_squares_scales_with_its_target() {
    for (name, a, b, lo, hi) in problems() {
        let base = bvls(&a, &b, lo, hi);
        for s in [2f64.powi(-40), 2f64.powi(40)] {
            let sb: Vec<f64> = b.iter().map(|v| v * s).collect();
            let r = bvls(&a, &sb, lo * s, hi * s);
            assert!(r.optimal, "{name} × {s:e}: not optimal ({r:?})");
            assert!(
                (r.distance - s * base.distance).abs() <= 1e-9 * s * (1.0 + base.distance),
                "{name} × {s:e}: {} vs {}",
                r.distance,
                s * base.distance
            );
            for (n, m) in r.nearest.iter().zip(&base.nearest) {
                assert!(
                    (n - s * m).abs() <= 1e-9 * s * (1.0 + norm(&b)),
                    "{name} × {s:e}"
                );
            }
        }
    }
}

/// A sample no channel sees (a zero column of A) adds no colour: its value is the bound nearest
/// 0 (0 itself when the bounds allow it), and the others solve the problem without it.
#[test]
fn a_sample_no_channel_sees_sits_at_the_bound_nearest_zero() {
    let inf = f64::INFINITY;
    let a = vec![vec![1.0, 0.0, 0.5, 0.2], vec![0.3, 0.0, 1.0, 0.1]];
    let without = vec![vec![1.0, 0.5, 0.2], vec![0.3, 1.0, 0.1]];
    for (lo, hi) in [
        (-inf, inf),
        (0.0, inf),
        (0.2, 1.0),
        (-inf, -0.1),
        (-1.0, 1.0),
    ] {
        for b in [[0.4, 0.6], [3.0, -1.0]] {
            let r = bvls(&a, &b, lo, hi);
            let other = bvls(&without, &b, lo, hi);
            assert!(r.optimal, "[{lo}, {hi}], b = {b:?}: {r:?}");
            assert_eq!(r.x[1], 0.0f64.clamp(lo, hi), "[{lo}, {hi}], b = {b:?}");
            assert!(
                (r.distance - other.distance).abs() <= 1e-12 * (1.0 + other.distance),
                "[{lo}, {hi}], b = {b:?}: {} vs {}",
                r.distance,
                other.distance
            );
            if let Some(why) = kkt_violation(&a, &b, &r.x, lo, hi, 1e-12) {
                panic!("[{lo}, {hi}], b = {b:?}: {why}");
            }
        }
    }
}

#[test]
fn the_certificate_is_the_supporting_half_space_bound() {
    // Two samples in [0, 1] seen by one channel each: R is the unit square. From p = (1, 1) toward
    // b = (2, 3) the normal is y = (1, 2), h_R(y) = 1 + 2 = 3, yᵀb = 8: the bound is 5/√5 = √5,
    // the true distance.
    let a = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
    let bound = distance_lower_bound(&a, &[2.0, 3.0], &[1.0, 1.0], 0.0, 1.0);
    assert!((bound - 5f64.sqrt()).abs() <= 1e-15, "{bound}");
    // From a point that is not the nearest, a weaker bound: p = (0, 1) gives y = (2, 2),
    // h = 4, yᵀb = 10, (10 − 4)/√8.
    let weaker = distance_lower_bound(&a, &[2.0, 3.0], &[0.0, 1.0], 0.0, 1.0);
    assert!((weaker - 6.0 / 8f64.sqrt()).abs() <= 1e-15, "{weaker}");
    // The box [−1, 2] reaches b = (2, 2): y from p = (1, 1) is (1, 1), h = 4, yᵀb = 4, bound 0.
    assert_eq!(
        distance_lower_bound(&a, &[2.0, 2.0], &[1.0, 1.0], -1.0, 2.0),
        0.0
    );
    // A negative lower bound counts where the normal points down: b = (−3, 0.5), p = (−1, 0.5),
    // y = (−2, 0), h = (−1)·(−2) = 2, yᵀb = 6, bound (6 − 2)/2 = 2.
    let below = distance_lower_bound(&a, &[-3.0, 0.5], &[-1.0, 0.5], -1.0, 2.0);
    assert!((below - 2.0).abs() <= 1e-15, "{below}");
    // Unbounded above: a normal with a positive component proves nothing.
    assert_eq!(
        distance_lower_bound(&a, &[2.0, 3.0], &[1.0, 1.0], 0.0, f64::INFINITY),
        0.0
    );
    // b = p: no normal, no certificate.
    assert_eq!(
        distance_lower_bound(&a, &[1.0, 1.0], &[1.0, 1.0], 0.0, 1.0),
        0.0
    );
    // Unbounded below, a normal orthogonal to a column: that column adds nothing (not −∞·0).
    // R = {x ≤ 1}: from p = (1, 0.5) to b = (2, 0.5), y = (1, 0), h = 1, yᵀb = 2: bound 1.
    let open = distance_lower_bound(&a, &[2.0, 0.5], &[1.0, 0.5], f64::NEG_INFINITY, 1.0);
    assert!((open - 1.0).abs() <= 1e-15, "{open}");
    // A component sᵢ = yᵀAᵢ within 1e-12·‖y‖·‖Aᵢ‖ of 0 is rounding, taken as 0, even on an
    // unbounded side, relative to that column's own length: columns (0, 10⁶) and (−1, 0), S ≥ 0,
    // so R = {(−u, v) : u, v ≥ 0}. From p = 0 to b = (1, 10⁻¹⁴): s₀ = 10⁻⁸ ≤ 10⁻⁶, s₁ = −1, h = 0,
    // and the bound is yᵀb/‖y‖ = ‖b‖ (the true distance is 1).
    let tall = vec![vec![0.0, -1.0], vec![1e6, 0.0]];
    let b = [1.0, 1e-14];
    let tiny = distance_lower_bound(&tall, &b, &[0.0, 0.0], 0.0, f64::INFINITY);
    assert!((tiny - 1.0).abs() <= 1e-15, "{tiny}");
    // The same s₀ against a column of length 1 is not rounding: no certificate.
    let short = vec![vec![0.0, -1.0], vec![1.0, 0.0]];
    let b = [1.0, 1e-8];
    assert_eq!(
        distance_lower_bound(&short, &b, &[0.0, 0.0], 0.0, f64::INFINITY),
        0.0
    );
}

#[test]
fn dual_newton_finds_the_minimum_norm_spectrum_in_the_bounds() {
    let inf = f64::INFINITY;
    // Near the object-colour solid's boundary: 99–99.9 % of the colour of a block reflectance
    // (1 inside a band, 0 outside), where few samples are free and Newton needs more steps.
    let reflectance = srgb_matrix("reflectance:d65");
    let near_boundary = |lo_nm: f64, hi_nm: f64, f: f64| -> Vec<f64> {
        let block: Vec<f64> = (0..81)
            .map(|i| f64::from((lo_nm..=hi_nm).contains(&(380.0 + 5.0 * i as f64))))
            .collect();
        times(&reflectance, &block).iter().map(|v| v * f).collect()
    };
    let mut cases = vec![
        ("emission", vec![0.3, 0.2, 0.1], 0.0, inf, 6),
        ("emission", vec![0.05, 0.4, 0.02], 0.0, inf, 6),
        ("reflectance:d65", vec![0.5, 0.5, 0.5], 0.0, 1.0, 6),
        ("reflectance:d65", vec![0.8, 0.3, 0.1], 0.0, 1.0, 6),
        ("reflectance:d65", vec![0.3, 0.35, 0.3], 0.2, 0.9, 6),
        ("reflectance:d65", vec![0.7, 0.1, 0.05], 0.0, 1.0, 6),
        ("reflectance:d65", vec![0.05, 0.05, 0.6], 0.0, 1.0, 6),
        ("reflectance:d65", vec![0.9, 0.8, 0.05], 0.0, 1.0, 6),
        ("reflectance:d65", vec![0.2, 0.6, 0.1], 0.0, 1.0, 6),
        ("reflectance:d65", vec![0.4, 0.45, 0.4], 0.3, 0.6, 6),
        ("emission", vec![0.01, 0.5, 0.0], 0.0, inf, 6),
        ("emission", vec![0.3, 0.0, 0.0], 0.0, inf, 6),
        ("emission", vec![0.0, 0.02, 0.5], 0.0, inf, 6),
    ];
    for (lo_nm, hi_nm, f) in [
        (500.0, 600.0, 0.99),
        (500.0, 600.0, 0.999),
        (450.0, 620.0, 0.995),
        (600.0, 780.0, 0.99),
    ] {
        cases.push((
            "reflectance:d65",
            near_boundary(lo_nm, hi_nm, f),
            0.0,
            1.0,
            20,
        ));
    }
    for (mode, t, lo, hi, most) in cases {
        let a = srgb_matrix(mode);
        let threshold = 1e-10;
        let r = dual_newton(&a, &t, lo, hi, threshold, 200);
        let name = format!("{mode} {t:?} [{lo}, {hi}]");
        assert!(r.converged, "{name}: {r:?}");
        let err: Vec<f64> = times(&a, &r.values)
            .iter()
            .zip(&t)
            .map(|(c, t)| c - t)
            .collect();
        assert!(norm(&err) <= threshold, "{name}: residual {}", norm(&err));
        assert!((r.residual - norm(&err)).abs() <= 1e-15, "{name}");
        // F(y) = A·clip(Aᵀy) − t is piecewise linear: once the active set is right, one Newton
        // step lands on the zero. These take 0–4 iterations, 6–14 near the boundary (the cycle
        // needs hundreds of sweeps); a wrong Jacobian or line search loses that.
        assert!(r.iterations <= most, "{name}: {} iterations", r.iterations);
        assert!(r.values.iter().all(|&v| (lo..=hi).contains(&v)), "{name}");
        // Optimality: S = clip(Aᵀy, lo, hi) for the multipliers y that the free samples
        // determine. Solve for y by least squares over the free samples (Aᵀy = S there) and check
        // that the clipped ones are clipped on the right side.
        let free: Vec<usize> = (0..r.values.len())
            .filter(|&i| r.values[i] > lo + 1e-9 && r.values[i] < hi - 1e-9)
            .collect();
        assert!(free.len() >= 3, "{name}: {} free samples", free.len());
        let y = least_squares_multipliers(&a, &r.values, &free);
        for i in 0..r.values.len() {
            let z: f64 = (0..a.len()).map(|c| a[c][i] * y[c]).sum();
            let want = z.clamp(lo, hi);
            assert!(
                (r.values[i] - want).abs() <= 1e-6 * (1.0 + want.abs()),
                "{name}: S[{i}] = {} but clip(Aᵀy) = {want}",
                r.values[i]
            );
        }
        // The bounds only add conditions: the unconstrained minimum norm is no longer.
        // Without bounds the start y₀ = (AAᵀ)⁻¹t is the answer, S = Aᵀy₀: no iteration.
        let unconstrained = dual_newton(&a, &t, -inf, inf, threshold, 200);
        assert_eq!(unconstrained.iterations, 0, "{name}");
        assert!(unconstrained.residual <= threshold, "{name}");
        assert!(
            norm(&unconstrained.values) <= norm(&r.values) * (1.0 + 1e-12),
            "{name}"
        );
    }
}

/// y minimising Σ over `free` of ((Aᵀy)ᵢ − Sᵢ)², by the normal equations (N×N, N = 3).
fn least_squares_multipliers(a: &[Vec<f64>], s: &[f64], free: &[usize]) -> Vec<f64> {
    let n = a.len();
    let mut m = vec![vec![0.0; n + 1]; n];
    for (r, row) in m.iter_mut().enumerate() {
        for c in 0..n {
            row[c] = free.iter().map(|&i| a[r][i] * a[c][i]).sum();
        }
        row[n] = free.iter().map(|&i| a[r][i] * s[i]).sum();
    }
    // Gaussian elimination with partial pivoting.
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| m[i][k].abs().total_cmp(&m[j][k].abs()))
            .unwrap();
        m.swap(k, p);
        let pivot = m[k].clone();
        for row in m.iter_mut().skip(k + 1) {
            let f = row[k] / pivot[k];
            for (v, p) in row.iter_mut().zip(&pivot).skip(k) {
                *v -= f * p;
            }
        }
    }
    let mut y = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| m[k][j] * y[j]).sum();
        y[k] = (m[k][n] - s) / m[k][k];
    }
    y
}

/// `newton` with S ≥ 0 in emission, with the given tolerances.
fn newton_setup(eps: Option<f64>, rel_eps: Option<f64>) -> metamer::core::solve::Setup {
    Settings {
        solver: "newton".into(),
        eps,
        rel_eps,
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

#[test]
fn newton_finishes_a_reachable_colour_itself_with_the_minimum_norm_spectrum() {
    // The fallback to bounded least squares is for targets that dual Newton cannot finish; a
    // reachable colour is finished by Newton, aiming below the threshold, and its spectrum is
    // the minimum-norm one, not the sparse one that bounded least squares finds.
    let setup = newton_setup(None, Some(1e-6));
    let a = srgb_matrix("emission");
    for t in [[0.3, 0.0, 0.0], [0.05, 0.4, 0.02], [0.3, 0.2, 0.1]] {
        let s = reconstruct(&Target(t.to_vec()), &setup).unwrap();
        assert_eq!(s.status, Status::Converged, "{t:?}");
        assert!(
            s.reachability.is_none(),
            "{t:?}: fell back to bounded least squares"
        );
        assert_eq!(s.finish, Finish::Solver);
        let direct = dual_newton(&a, &t, 0.0, f64::INFINITY, 0.5 * s.threshold, 100);
        assert_eq!(s.values, direct.values, "{t:?}");
        assert_eq!(s.steps, direct.iterations, "{t:?}");
    }
}

#[test]
fn an_absolute_tolerance_scales_with_an_extreme_target() {
    // A target of 1e200 is solved divided by a power of two, and an absolute ε with it. The
    // colour needs Newton steps (pure red under S ≥ 0), so an ε left unscaled (10¹⁹¹ against a
    // target of order 1) would stop at the start and leave the colour off.
    for scale in [1e200, 1e-200] {
        let t = Target(vec![0.3 * scale, 0.0, 0.0]);
        let eps = 1e-9 * t.norm();
        let s = reconstruct(&t, &newton_setup(Some(eps), None)).unwrap();
        assert_eq!(s.threshold, eps);
        assert_eq!(s.status, Status::Converged, "{scale:e}: {:?}", s.status);
        assert!(s.residual <= eps, "{scale:e}: {} > {eps}", s.residual);
    }
}

#[test]
fn settings_saved_before_the_fallback_existed_keep_it_on() {
    // Sessions written before `fallback` and `dual_basis` were fields read them as their defaults.
    let mut json = serde_json::to_value(Settings::default()).unwrap();
    let map = json.as_object_mut().unwrap();
    assert!(map.remove("fallback").is_some() && map.remove("dual_basis").is_some());
    let read: Settings = serde_json::from_value(json).unwrap();
    assert!(read.fallback);
    assert!(!read.dual_basis);
    assert_eq!(read, Settings::default());
}

#[test]
fn an_unreachable_colour_falls_back_and_counts_both_methods_steps() {
    // Negative green is outside the cone of S ≥ 0: Newton cannot finish, bounded least squares
    // gives the nearest reachable colour and proves the distance.
    let setup = newton_setup(None, Some(1e-6));
    let a = srgb_matrix("emission");
    let t = [0.4, -0.1, 0.2];
    let s = reconstruct(&Target(t.to_vec()), &setup).unwrap();
    assert_eq!(s.status, Status::Infeasible);
    assert_eq!(s.finish, Finish::NearestReachable);
    let direct_newton = dual_newton(&a, &t, 0.0, f64::INFINITY, 0.5 * s.threshold, 100);
    let direct_bvls = bvls(&a, &t, 0.0, f64::INFINITY);
    assert!(!direct_newton.converged);
    assert_eq!(s.values, direct_bvls.x);
    assert_eq!(s.steps, direct_newton.iterations + direct_bvls.iterations);
    assert!(direct_newton.iterations > 0 && direct_bvls.iterations > 0);
    let r = s.reachability.as_ref().unwrap();
    assert_eq!(r.distance, direct_bvls.distance);
    assert!(r.proves_unreachable(s.threshold));
}

#[test]
fn a_reachable_colour_newton_cannot_finish_is_reached_by_the_fallback() {
    // The colour of a 380 nm line: on the spectral locus, where the curves are tiny and nearly
    // parallel and dual Newton stalls. Bounded least squares reaches it; it is not "nearest
    // reachable", it is the colour.
    let setup = newton_setup(None, Some(1e-6));
    let a = srgb_matrix("emission");
    let mut line = vec![0.0; 81];
    line[0] = 1.0;
    let t = times(&a, &line);
    let s = reconstruct(&Target(t.clone()), &setup).unwrap();
    let direct = dual_newton(&a, &t, 0.0, f64::INFINITY, 0.5 * s.threshold, 100);
    assert!(
        !direct.converged,
        "Newton finished; the fallback is not exercised"
    );
    assert_eq!(s.status, Status::Converged);
    assert_eq!(s.finish, Finish::Solver);
    let r = s
        .reachability
        .as_ref()
        .expect("the fallback decides reachability");
    assert!(!r.proves_unreachable(s.threshold));
    assert!(s.residual <= s.threshold);
}

#[test]
fn dual_newton_makes_at_most_its_cap_of_iterations() {
    // An unreachable colour never converges, so the cap ends the run exactly there.
    let a = srgb_matrix("emission");
    let t = [0.4, -0.1, 0.2];
    for cap in [0, 1, 5] {
        let r = dual_newton(&a, &t, 0.0, f64::INFINITY, 1e-10, cap);
        assert_eq!(r.iterations, cap);
        assert!(!r.converged);
    }
}
