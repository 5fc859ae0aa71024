//! `core::report::evaluate`: the parts a command does not show by its output alone — a cancel
//! stops it, a pixel without a finite truth is `invalid` and left out of every statistic, and an
//! emission cube is scored in its own kind whatever the mode.

use metamer::core::error::Error;
use metamer::core::image::cube_truth::CubeTruth;
use metamer::core::image::spectral_cube::{SpectralCube, SpectrumKind};
use metamer::core::report::evaluate::{evaluate, Recoverer, INVALID};
use metamer::core::solve::reconstruct::Settings;
use metamer::core::solve::Control;
use metamer::core::spectra::grid::WavelengthGrid;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

fn grey_cube(kind: SpectrumKind) -> SpectralCube {
    let nm: Vec<f64> = (0..31).map(|i| 400.0 + 10.0 * i as f64).collect();
    let mut values = vec![0.4f32; 3 * 2 * 31];
    values[31 + 5] = f32::NAN; // pixel 1, band 5
    SpectralCube {
        width: 3,
        height: 2,
        wavelengths_nm: nm,
        values,
        kind,
        notes: vec![],
    }
}

fn settings(mode: &str, constraint: &str) -> Settings {
    Settings {
        mode: mode.into(),
        constraints: vec![constraint.into()],
        grid: WavelengthGrid::new(400.0, 10.0, 31).unwrap(),
        ..Settings::default()
    }
}

#[test]
fn a_cancel_stops_the_evaluation() {
    let setup = settings("reflectance:d65", "box:0,1").prepare().unwrap();
    let truth = CubeTruth::new(
        Arc::new(grey_cube(SpectrumKind::Reflectance)),
        &setup.settings.grid,
    )
    .unwrap();
    let cancel = AtomicBool::new(true);
    let control = Control {
        cancel: &cancel,
        progress: &|_| {},
    };
    let e = evaluate(&truth, &[Recoverer::Paper(&setup)], "f11", &control).unwrap_err();
    assert_eq!(e, Error::Cancelled);
}

#[test]
fn a_pixel_without_a_finite_truth_is_invalid_and_left_out() {
    let setup = settings("reflectance:d65", "box:0,1").prepare().unwrap();
    let truth = CubeTruth::new(
        Arc::new(grey_cube(SpectrumKind::Reflectance)),
        &setup.settings.grid,
    )
    .unwrap();
    let cancel = AtomicBool::new(false);
    let progress = std::sync::Mutex::new(Vec::new());
    let report = |f: f32| progress.lock().unwrap().push(f);
    let control = Control {
        cancel: &cancel,
        progress: &report,
    };
    let e = evaluate(&truth, &[Recoverer::Paper(&setup)], "f11", &control).unwrap();
    let m = &e.methods[0];
    assert_eq!(m.statuses[INVALID], 1);
    assert_eq!(m.statuses["converged"], 5);
    for (k, stats) in m.stats.iter().enumerate() {
        assert_eq!(stats.undefined, 1, "metric {k}");
        assert!(m.maps[k][1].is_nan() && m.maps[k][0].is_finite());
    }
    assert_eq!(e.first_light, "d65");
    assert!(progress
        .lock()
        .unwrap()
        .last()
        .is_some_and(|f| (*f - 1.0).abs() < 1e-6));
}

#[test]
fn an_emission_cube_seen_as_a_reflectance_is_scored_as_an_emission() {
    // The same grey light solved in reflectance mode: the result is taken back to a light, so
    // its error is small (the solve matches the colour) and the metrics compare lights.
    let cube = Arc::new(grey_cube(SpectrumKind::Emission));
    let emission = settings("emission", "nonneg").prepare().unwrap();
    let reflectance = settings("reflectance:d65", "nonneg").prepare().unwrap();
    let cancel = AtomicBool::new(false);
    let control = Control {
        cancel: &cancel,
        progress: &|_| {},
    };
    for setup in [&emission, &reflectance] {
        let truth = CubeTruth::new(cube.clone(), &setup.settings.grid).unwrap();
        let e = evaluate(&truth, &[Recoverer::Paper(setup)], "f11", &control).unwrap();
        let m = &e.methods[0];
        assert_eq!(m.statuses["converged"], 5, "{}", setup.settings.mode);
        assert!(
            m.stats[3].max < 1e-3,
            "{}: ΔE00 {}",
            setup.settings.mode,
            m.stats[3].max
        );
        assert!(e.second_viewing.contains("1964"));
    }
}
