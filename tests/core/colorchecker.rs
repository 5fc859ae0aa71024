//! The paper's setting on measured data: the 24 ColorChecker reflectances under D65, their
//! linear-sRGB colours as targets, Base = the response curves, S ≥ 0.

use metamer::core::solve::Status;
use metamer::core::solve::{reconstruct, Settings};
use metamer::core::spectra::builtin::reflectances;

fn settings() -> Settings {
    Settings {
        response: "srgb".into(),
        constraints: vec!["nonneg".into()],
        mode: "reflectance:d65".into(),
        rel_eps: Some(1e-6),
        ..Settings::default()
    }
}

#[test]
fn every_patch_converges_non_negative_with_an_honest_residual() {
    let setup = settings().prepare().unwrap();
    let patches = reflectances("colorchecker")
        .unwrap()
        .on_grid(&setup.settings.grid);
    let curves = &setup.space.effective;
    for (label, rho) in patches.labels.iter().zip(&patches.values) {
        let target = setup.space.target_of(rho);
        let sol = reconstruct(&target, &setup).unwrap();
        assert_eq!(sol.status, Status::Converged, "{label}: {sol:?}");
        assert!(
            sol.values.iter().all(|&v| v >= 0.0),
            "{label}: a negative value"
        );
        // The residual recomputed here from scratch, with a plain loop over the raw samples.
        let step = curves.grid.step_nm();
        let mut sq = 0.0;
        for c in 0..3 {
            let mut colour = 0.0;
            for i in 0..curves.grid.len() {
                colour += sol.values[i] * curves.values[c][i] * step;
            }
            sq += (target.0[c] - colour).powi(2);
        }
        let recomputed = sq.sqrt();
        assert!(
            (recomputed - sol.residual).abs() <= 1e-12 * target.norm(),
            "{label}: reported {} vs recomputed {recomputed}",
            sol.residual
        );
        assert!(recomputed <= 1e-6 * target.norm(), "{label}: {recomputed}");
        // And the colour difference is invisible.
        assert!(
            setup.space.delta_e(&target.0, &sol.achieved.0) < 1e-3,
            "{label}"
        );
    }
}

#[test]
fn tolerance_holds_across_a_sweep_of_accuracies() {
    let patches = reflectances("colorchecker").unwrap();
    for rel in [1e-2, 1e-4, 1e-6, 1e-8, 1e-10] {
        let setup = Settings {
            rel_eps: Some(rel),
            ..settings()
        }
        .prepare()
        .unwrap();
        let patches = patches.on_grid(&setup.settings.grid);
        let mut steps_total = 0;
        for rho in &patches.values {
            let target = setup.space.target_of(rho);
            let sol = reconstruct(&target, &setup).unwrap();
            assert_eq!(sol.status, Status::Converged, "rel {rel}");
            assert!(sol.residual <= rel * target.norm(), "rel {rel}");
            steps_total += sol.steps;
        }
        assert!(steps_total > 0);
    }
}
