//! Contracts of the solver loop: how it stops, what each step reports, the channel count.

use metamer::core::solve::cycle::DIVERGENCE_LIMIT;
use metamer::core::solve::reconstruct::SOR_OMEGA;
use metamer::core::solve::Chain;
use metamer::core::solve::System;
use metamer::core::solve::{reconstruct, Settings, Setup};
use metamer::core::solve::{ChannelOrder, SolverSettings, Status, Tolerance};
use metamer::core::spectra::basis::gaussian;
use metamer::core::spectra::Curves;
use metamer::core::spectra::Target;
use metamer::core::spectra::WavelengthGrid;

fn gaussians(grid: &WavelengthGrid, bumps: &[(f64, f64)]) -> Curves {
    Curves {
        name: "g".into(),
        grid: *grid,
        labels: (0..bumps.len()).map(|i| format!("g{i}")).collect(),
        values: bumps.iter().map(|&(c, w)| gaussian(grid, c, w)).collect(),
        resampled: false,
    }
}

#[test]
fn a_step_cap_of_ten_reports_step_cap() {
    let setup = Settings {
        max_steps: 10,
        rel_eps: Some(1e-14),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    // A saturated colour that needs far more than 10 steps under S ≥ 0.
    let sol = reconstruct(&Target(vec![0.0, 0.1, 0.9]), &setup).unwrap();
    assert_eq!(sol.status, Status::StepCap);
    assert_eq!(sol.steps, 10);
    assert!(sol.residual > sol.threshold);
}

#[test]
fn smoothing_settles_off_target_and_is_reported_as_a_stall() {
    let setup = Settings {
        constraints: vec!["smooth:20".into(), "box:0,1".into()],
        mode: "reflectance:d65".into(),
        max_steps: 1_000_000,
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let sol = reconstruct(&Target(vec![0.5, 0.1, 0.05]), &setup).unwrap();
    assert_eq!(sol.status, Status::Stalled, "{sol:?}");
    assert!(sol.residual > sol.threshold);
    assert!(sol.steps < 10_000, "spun for {} steps", sol.steps);
}

#[test]
fn black_converges_at_once_and_zero_steps() {
    let setup = Settings::default().prepare().unwrap();
    let sol = reconstruct(&Target(vec![0.0; 3]), &setup).unwrap();
    assert_eq!(sol.status, Status::Converged);
    assert_eq!(sol.steps, 0);
    assert!(sol.values.iter().all(|&v| v == 0.0));
}

#[test]
fn the_iterator_reports_every_step_in_order() {
    let setup = Settings::default().prepare().unwrap();
    let target = Target(vec![0.3, 0.2, 0.1]);
    let run = setup.system.run(&target, &setup.solver).unwrap();
    let reports: Vec<_> = run.collect();
    assert!(!reports.is_empty());
    for (i, r) in reports.iter().enumerate() {
        assert_eq!(r.step, i + 1);
        assert_eq!(r.channel, i % 3, "cyclic R, G, B, R, …");
        let norm = r.residual.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert_eq!(norm, r.residual_norm);
        assert!(r.k.is_finite());
    }
    assert!(reports.windows(2).all(|w| w[0].elapsed <= w[1].elapsed));
    // x̄ȳz̄ are non-negative, so the clamp leaves the first correction alone and it zeroes the
    // first channel's error, which is what k is chosen for.
    let xyz = Settings {
        response: "cie1931-xyz".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let first = xyz
        .system
        .run(&target, &xyz.solver)
        .unwrap()
        .next()
        .unwrap();
    assert!(first.residual[0].abs() < 1e-15, "{first:?}");
    assert!(first.residual[1].abs() > 1e-3);
    let last = reports.last().unwrap();
    let sol = setup.system.solve(&target, &setup.solver).unwrap();
    assert_eq!(sol.steps, last.step);
    assert!(last.residual_norm <= sol.threshold);
}

#[test]
fn largest_residual_order_corrects_the_worst_channel() {
    let setup = Settings {
        order: "largest-residual".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    assert_eq!(setup.solver.order, ChannelOrder::LargestResidual);
    let target = Target(vec![0.1, 0.2, 0.9]);
    let mut run = setup.system.run(&target, &setup.solver).unwrap();
    let first = run.next().unwrap();
    assert_eq!(first.channel, 2, "blue has the largest error at S = 0");
    let sol = run.finish();
    assert_eq!(sol.status, Status::Converged);
}

#[test]
fn four_channels_work_like_three() {
    // A four-channel "camera" of Gaussian sensitivities, with Gaussian bases offset from them.
    let grid = WavelengthGrid::default();
    let response = gaussians(
        &grid,
        &[(450.0, 25.0), (520.0, 25.0), (590.0, 25.0), (650.0, 25.0)],
    );
    let basis = gaussians(
        &grid,
        &[(455.0, 30.0), (515.0, 30.0), (595.0, 30.0), (645.0, 30.0)],
    );
    let system = System::new(&response, &basis, Chain::parse(&["nonneg"]).unwrap()).unwrap();
    let settings = SolverSettings {
        tolerance: Tolerance::new(None, Some(1e-9)).unwrap(),
        ..SolverSettings::default()
    };
    // The colour of a known non-negative spectrum, so the target is reachable.
    let truth: Vec<f64> = grid
        .wavelengths_nm()
        .iter()
        .map(|l| 1.0 + (l / 60.0).sin())
        .collect();
    let target = Target(response.response(&truth));
    let sol = system.solve(&target, &settings).unwrap();
    assert_eq!(sol.status, Status::Converged, "{sol:?}");
    assert_eq!(sol.achieved.0.len(), 4);
    assert!(sol.residual <= 1e-9 * target.norm());
}

fn prepared(solver: &str, mode: &str, constraints: &[&str]) -> Setup {
    Settings {
        solver: solver.into(),
        mode: mode.into(),
        constraints: constraints.iter().map(|c| c.to_string()).collect(),
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

/// |a − b| ≤ `rel` · max(|a|, |b|).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

#[test]
fn the_first_step_adds_k_base_with_k_from_the_channel_error() {
    // From S₀ = 0 with no constraint: k = t₀ / ∫Base₀·c₀ dλ and S₁ = k·Base₀, written out
    // here from the curves (the grid's piecewise-constant sum), not taken from the system.
    let setup = prepared("cycle", "emission", &[]);
    let target = Target(vec![0.3, 0.2, 0.1]);
    let grid = setup.system.grid();
    let (base, curve) = (
        &setup.system.basis.values[0],
        &setup.system.response.values[0],
    );
    let den: f64 = base.iter().zip(curve).map(|(b, c)| b * c).sum::<f64>() * grid.step_nm();
    let k = target.0[0] / den;
    let mut run = setup.system.run(&target, &setup.solver).unwrap();
    let first = run.next().unwrap();
    assert_eq!(first.channel, 0);
    assert!(close(first.k, k, 1e-14), "k {} vs {k}", first.k);
    for (s, b) in run.values().iter().zip(base) {
        assert!(close(*s, k * b, 1e-14) || (s - k * b).abs() < 1e-300);
    }
    // The step zeroes channel 0's error (that is what k is chosen for) and leaves the others at
    // t − C(S₁).
    let achieved = setup.system.response.response(run.values());
    for (c, (r, (t, a))) in first
        .residual
        .iter()
        .zip(target.0.iter().zip(&achieved))
        .enumerate()
    {
        assert!(
            (r - (t - a)).abs() <= 1e-15,
            "channel {c}: {r} vs {}",
            t - a
        );
    }
    assert!(first.residual[0].abs() <= 1e-15);
}

#[test]
fn over_relaxation_multiplies_every_step_by_omega() {
    // Without a constraint the first step of cycle-sor is ω times the plain cycle's, sample by
    // sample (S₀ = 0 and the same channel error): ω = 1 would pass no part of this.
    let target = Target(vec![0.3, 0.2, 0.1]);
    let first = |solver: &str| {
        let setup = prepared(solver, "emission", &[]);
        let mut run = setup.system.run(&target, &setup.solver).unwrap();
        let report = run.next().unwrap();
        (report.k, run.values().to_vec())
    };
    let ((k, plain), (k_sor, sor)) = (first("cycle"), first("cycle-sor"));
    const { assert!(SOR_OMEGA != 1.0) };
    assert!(close(k_sor, SOR_OMEGA * k, 1e-15), "k {k_sor} vs ω·{k}");
    for (s, p) in sor.iter().zip(&plain) {
        assert!(close(*s, SOR_OMEGA * p, 1e-14) || (s - SOR_OMEGA * p).abs() < 1e-300);
    }
    // Over-relaxed, the step overshoots: channel 0's error is −(ω − 1)·t₀ instead of 0.
    let setup = prepared("cycle-sor", "emission", &[]);
    let mut run = setup.system.run(&target, &setup.solver).unwrap();
    let report = run.next().unwrap();
    assert!(
        close(report.residual[0], -(SOR_OMEGA - 1.0) * 0.3, 1e-12),
        "{report:?}"
    );
}

#[test]
fn the_start_spectrum_passes_through_the_constraint() {
    // box:0.2,0.8 does not hold S = 0: the run starts from S₀ = clamp(0) = 0.2 everywhere, and
    // its residual before the first step is t − C(S₀).
    let setup = prepared("cycle", "reflectance:d65", &["box:0.2,0.8"]);
    let l = setup.system.samples();
    let start = vec![0.2; l];
    let target = setup.space.target_of(&vec![0.5; l]);
    let run = setup.system.run(&target, &setup.solver).unwrap();
    assert_eq!(run.values(), &start[..]);
    let at_start = setup.system.response.response(&start);
    let report = run.report();
    assert_eq!(report.step, 0);
    for (r, (t, a)) in report.residual.iter().zip(target.0.iter().zip(&at_start)) {
        assert!((r - (t - a)).abs() <= 1e-15 * t.abs().max(1.0));
    }
    let norm = report.residual.iter().map(|r| r * r).sum::<f64>().sqrt();
    assert_eq!(report.residual_norm, norm);
    // A colour S₀ already has is converged before any step, and the answer is S₀, not 0.
    let sol = setup
        .system
        .solve(&setup.space.target_of(&start), &setup.solver)
        .unwrap();
    assert_eq!((sol.status, sol.steps), (Status::Converged, 0));
    assert_eq!(sol.values, start);
}

#[test]
fn every_step_under_a_plain_bound_stays_inside_it() {
    // The bounds applied inside the step (S ≥ 0 as max(0, ·), a box as a clamp) hold after every
    // step, and each is really applied: the runs reach the bound itself (exactly: max and clamp
    // return it), which no unclamped sum of curves would. A saturated blue pushes both ways.
    let free = prepared("cycle", "reflectance:d65", &[]);
    let spectrum: Vec<f64> = (0..free.system.samples())
        .map(|i| if (12..=20).contains(&i) { 0.95 } else { 0.02 })
        .collect();
    let target = free.space.target_of(&spectrum);
    for (constraints, lo, hi) in [
        (&["nonneg"][..], 0.0, f64::INFINITY),
        (&["box:0,0.5"][..], 0.0, 0.5),
        (&["box:0.01,0.6"][..], 0.01, 0.6),
    ] {
        let setup = prepared("cycle", "reflectance:d65", constraints);
        let mut run = setup.system.run(&target, &setup.solver).unwrap();
        let mut touched = (false, false);
        for _ in 0..300 {
            if !run.advance() {
                break;
            }
            // (Within the bound exactly: max and clamp return the bound itself.)
            assert!(
                run.values().iter().all(|&v| v >= lo && v <= hi),
                "{constraints:?}"
            );
            touched.0 |= run.values().contains(&lo);
            touched.1 |= run.values().contains(&hi);
        }
        assert!(touched.0, "{constraints:?}: the lower bound is reached");
        assert_eq!(
            touched.1,
            hi.is_finite(),
            "{constraints:?}: the upper bound"
        );
    }
}

#[test]
fn a_run_stops_as_diverged_at_the_first_step_past_the_divergence_limit() {
    // The Glassner basis makes the cycle's Gauss–Seidel matrix far from diagonally dominant: the
    // residual grows geometrically. The run ends at the first step whose residual passes
    // DIVERGENCE_LIMIT times the starting one, and not before. (The stall window is made longer
    // than the run, so that the limit alone can end it.)
    let mut setup = Settings {
        basis: "glassner".into(),
        constraints: vec![],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    setup.solver.stall_window_sweeps = 10_000;
    // (A dim colour, ‖t‖ ≈ 7e-4, so that a limit of 1e6 + ‖t‖ or 1e6 alone would show.)
    let target = Target(vec![2e-4, 3e-4, 6e-4]);
    let run = setup.system.run(&target, &setup.solver).unwrap();
    let limit = DIVERGENCE_LIMIT * target.norm();
    let norms: Vec<f64> = run.map(|r| r.residual_norm).collect();
    let (last, before) = norms.split_last().unwrap();
    assert!(*last > limit, "ended at {last:e}, limit {limit:e}");
    assert!(before.iter().all(|&n| n <= limit), "{norms:?}");
    let sol = setup.system.solve(&target, &setup.solver).unwrap();
    assert_eq!((sol.status, sol.steps), (Status::Diverged, norms.len()));
}

#[test]
fn a_run_too_slow_for_its_step_cap_stops_where_the_projection_says() {
    // At the window's rate ρ per sweep, reaching τ from `recent` takes log(τ/recent)/log ρ more
    // sweeps; the run stops as stalled at the first sweep end where that exceeds the sweeps the
    // cap leaves, (max_steps − steps)/N. Recomputed here from the reported residuals (window w = 2,
    // least progress 1e-3) — the sweep it stops at, and that it did not stop one sweep earlier.
    let mut setup = Settings {
        response: "lms".into(),
        constraints: vec![],
        rel_eps: Some(1e-13),
        max_steps: 300,
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    setup.solver.stall_window_sweeps = 2;
    setup.solver.fallback = false;
    // The cones overlap: the free cycle (Kaczmarz) converges geometrically but slowly, in 514
    // steps to this tolerance, more than the cap allows.
    let target = Target(vec![0.3, 0.5, 0.2]);
    let run = setup.system.run(&target, &setup.solver).unwrap();
    let tau = run.threshold();
    let reports: Vec<_> = run.collect();
    let steps = reports.len();
    let sol = setup.system.solve(&target, &setup.solver).unwrap();
    assert_eq!((sol.status, sol.steps), (Status::Stalled, steps));
    assert!(steps < 300 && steps % 3 == 0, "{steps} steps");
    // r_m: the residual norm at the end of sweep m (r₀ before the first step).
    let mut r = vec![target.norm()];
    r.extend(
        reports
            .iter()
            .filter(|x| x.step % 3 == 0)
            .map(|x| x.residual_norm),
    );
    let judge = |m: usize| {
        let best = r[..m - 1].iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let recent = r[m - 1].min(r[m]);
        let rate = (recent / best).sqrt();
        let needed = (tau / recent).ln() / rate.ln();
        let left = (300 - 3 * m) as f64 / 3.0;
        (recent <= best * (1.0 - 1e-3), needed > left)
    };
    let m = steps / 3;
    assert_eq!(judge(m), (true, true), "sweep {m}: progress, but too slow");
    for earlier in 2..m {
        assert_eq!(judge(earlier), (true, false), "sweep {earlier}");
    }
}

#[test]
fn a_run_that_stops_progressing_above_its_start_is_diverged_and_below_it_stalled() {
    // The stall rule's verdict "no progress" names the direction: ending above ‖t − C(S₀)‖ the
    // run went the wrong way (diverged), below it, it stalled. Glassner's basis grows the
    // residual (here it stops on the stall rule, long before the divergence limit); a smoothing
    // chain settles below the start.
    let glassner = Settings {
        basis: "glassner".into(),
        constraints: vec![],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let target = Target(vec![0.2, 0.3, 0.6]);
    let sol = glassner.system.solve(&target, &glassner.solver).unwrap();
    assert_eq!(sol.status, Status::Diverged);
    let last = glassner
        .system
        .run(&target, &glassner.solver)
        .unwrap()
        .last()
        .unwrap();
    assert!(last.residual_norm > target.norm(), "{last:?}");
    assert!(
        last.residual_norm < DIVERGENCE_LIMIT * target.norm(),
        "the stall rule ended it"
    );
    assert_eq!(last.step % 3, 0, "at a sweep's end");
    let smooth = Settings {
        constraints: vec!["smooth:20".into(), "box:0,1".into()],
        mode: "reflectance:d65".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let target = Target(vec![0.5, 0.1, 0.05]);
    let sol = smooth.system.solve(&target, &smooth.solver).unwrap();
    let last = smooth
        .system
        .run(&target, &smooth.solver)
        .unwrap()
        .last()
        .unwrap();
    assert_eq!(sol.status, Status::Stalled, "{last:?}");
    assert!(last.residual_norm < target.norm());
}

#[test]
fn reachability_is_decided_under_every_plain_bound_and_only_there() {
    // Under S ≥ 0 alone (lo = 0, hi = ∞) and under a box the reachable colours are a cone or a
    // zonotope, and a colour outside them is proven infeasible; without any bound every colour is
    // reachable and nothing is decided. A target with a strongly negative red is outside the cone
    // of non-negative spectra (seen through linear sRGB's curves).
    let target = Target(vec![-1.0, 0.1, 0.1]);
    for constraints in [&["nonneg"][..], &["box:0,1"][..]] {
        let setup = prepared("cycle", "emission", constraints);
        let reach = setup.system.reachability(&target).expect("decided");
        assert!(reach.proves_unreachable(1e-3), "{constraints:?}: {reach:?}");
        let sol = setup.system.solve(&target, &setup.solver).unwrap();
        assert_eq!(sol.status, Status::Infeasible, "{constraints:?}");
    }
    let free = prepared("cycle", "emission", &[]);
    assert_eq!(free.system.reachability(&target), None);
    let sol = free.system.solve(&target, &free.solver).unwrap();
    assert_eq!(sol.status, Status::Converged);
}

#[test]
fn a_system_on_another_grid_reports_that_grid() {
    let grid = WavelengthGrid::new(400.0, 10.0, 31).unwrap();
    let setup = Settings {
        grid,
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    assert_eq!(*setup.system.grid(), grid);
    assert_eq!((setup.system.samples(), setup.system.channels()), (31, 3));
    let s = reconstruct(&Target(vec![0.3, 0.2, 0.1]), &setup).unwrap();
    assert_eq!(s.values.len(), 31);
    assert_eq!(s.status, Status::Converged);
}
