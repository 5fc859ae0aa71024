//! An independent reference: the clarabel interior-point QP solver certifies which stress targets
//! a bound constraint can reach, by the distance min ‖A·x − t‖ over lo ≤ x ≤ hi. The project's
//! answers (bounded least squares, its certificate, and the solvers' statuses) must agree with it.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use metamer::core::report::stress::{cases, run, StressCase};
use metamer::core::solve::SolverKind;
use metamer::core::solve::Status;

/// clarabel's distance from `t` to {A·x : lo ≤ x ≤ hi}.
fn reference_distance(a: &[Vec<f64>], t: &[f64], lo: f64, hi: f64) -> f64 {
    let (n, l) = (a.len(), a[0].len());
    // ½‖Ax − t‖² = ½ xᵀ(AᵀA)x − (Aᵀt)ᵀx + ½‖t‖²; clarabel takes the upper triangle of P.
    let mut p = vec![vec![0.0; l]; l];
    for i in 0..l {
        for j in i..l {
            p[i][j] = (0..n).map(|c| a[c][i] * a[c][j]).sum();
        }
    }
    let q: Vec<f64> = (0..l)
        .map(|i| -(0..n).map(|c| a[c][i] * t[c]).sum::<f64>())
        .collect();
    // Bounds as Gx + s = h, s ≥ 0: −x ≤ −lo, and x ≤ hi where finite.
    let mut g = Vec::new();
    let mut h = Vec::new();
    for i in 0..l {
        let mut row = vec![0.0; l];
        row[i] = -1.0;
        g.push(row);
        h.push(-lo);
    }
    if hi.is_finite() {
        for i in 0..l {
            let mut row = vec![0.0; l];
            row[i] = 1.0;
            g.push(row);
            h.push(hi);
        }
    }
    let pm = CscMatrix::from(&p);
    let gm = CscMatrix::from(&g);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .max_iter(200)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(h.len())];
    let mut solver = DefaultSolver::new(&pm, &q, &gm, &h, &cones, settings).unwrap();
    solver.solve();
    assert!(
        matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "clarabel: {:?}",
        solver.solution.status
    );
    let x = &solver.solution.x;
    (0..n)
        .map(|c| ((0..l).map(|i| a[c][i] * x[i]).sum::<f64>() - t[c]).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn bounded(case: &StressCase) -> Option<(f64, f64)> {
    let setup = case.settings.prepare().ok()?;
    setup.system.constraint.bounds()
}

#[test]
fn reachability_agrees_with_clarabel() {
    let mut checked = 0;
    let mut unreachable = 0;
    for (k, case) in cases().unwrap().iter().enumerate() {
        // All gamut and scale cases; every third monochromatic one (they are many and alike).
        if case.group == "monochromatic" && k % 3 != 0 {
            continue;
        }
        let Some((lo, hi)) = bounded(case) else {
            continue;
        };
        // Black and the 1e-12 scale are below clarabel's absolute tolerances; the stress tests
        // check them exactly.
        if case.target.norm() < 1e-6 {
            continue;
        }
        // So are the extreme scales (1e±300), which overflow its squares; tests/core/
        // extreme_scales.rs checks them against the same problem scaled into range.
        if case.group == "extreme-scale" {
            continue;
        }
        let setup = case.settings.prepare().unwrap();
        let a = setup.system.response_matrix();
        let reference = reference_distance(&a, &case.target.0, lo, hi);
        let scale = case.target.norm().max(1e-300);
        let ours = setup.system.reachability(&case.target).unwrap();
        // The nearest colour found is as near as clarabel's, to its accuracy.
        assert!(
            ours.distance <= reference + 1e-6 * scale,
            "{} {}: ours {} vs clarabel {}",
            case.group,
            case.name,
            ours.distance,
            reference
        );
        // The certificate is a true lower bound.
        assert!(
            ours.distance_lower_bound <= reference + 1e-6 * scale,
            "{}: bound {} > {}",
            case.name,
            ours.distance_lower_bound,
            reference
        );
        for solver in [SolverKind::Cycle, SolverKind::Newton] {
            let r = run(case, solver).unwrap();
            let s = &r.solution;
            match s.status {
                Status::Infeasible => {
                    assert!(
                        reference > 0.5 * s.threshold,
                        "{} {} {}: infeasible but clarabel reaches it ({reference})",
                        case.group,
                        case.name,
                        r.solver
                    );
                    unreachable += 1;
                }
                Status::Converged => {
                    // The spectrum itself is the certificate: within the bounds, with the colour
                    // recomputed within the tolerance (clarabel's own accuracy is about 1e-6 here).
                    assert!(
                        s.values.iter().all(|&v| v >= lo - 1e-12 && v <= hi + 1e-12),
                        "{}: outside the bounds",
                        case.name
                    );
                    assert!(s.residual <= s.threshold);
                    assert!(
                        reference <= 1e-4 * scale,
                        "{} {}: converged where clarabel finds {reference}",
                        case.name,
                        r.solver
                    );
                }
                _ => {}
            }
            if reference > 1e-3 * scale {
                // Clearly unreachable: nobody may claim to have matched it.
                assert_ne!(s.status, Status::Converged, "{} {}", case.name, r.solver);
            }
            if solver == SolverKind::Newton && reference > 1e-3 * scale {
                assert_eq!(
                    s.status,
                    Status::Infeasible,
                    "{} {}: the exact path must prove it",
                    case.group,
                    case.name
                );
            }
            if solver == SolverKind::Newton && reference < 1e-9 * scale {
                assert_eq!(
                    s.status,
                    Status::Converged,
                    "{} {}: reachable, the exact path must reach it",
                    case.group,
                    case.name
                );
            }
        }
        checked += 1;
    }
    assert!(checked > 150, "{checked} cases");
    assert!(
        unreachable > 10,
        "the suite has unreachable targets: {unreachable}"
    );
}
