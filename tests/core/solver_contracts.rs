//! Contracts of the solver loop: how it stops, what each step reports, the channel count.

use metamer::core::solve::Chain;
use metamer::core::solve::System;
use metamer::core::solve::{reconstruct, Settings};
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
