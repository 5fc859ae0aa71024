//! Regions and slices over the built-in scene: what they report agrees with single solves.

use metamer::core::image::compute_slices;
use metamer::core::image::pixel_target;
use metamer::core::image::solve_region;
use metamer::core::image::PixelRect;
use metamer::core::image::Scene;
use metamer::core::solve::{reconstruct, Settings};
use metamer::core::solve::{Cancelled, Control};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

#[test]
fn a_region_over_two_patches_has_their_statistics() {
    let scene = Scene::builtin();
    let setup = Settings {
        mode: "reflectance:d65".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let cancel = AtomicBool::new(false);
    let calls = AtomicUsize::new(0);
    let progress = |f: f32| {
        assert!((0.0..=1.0).contains(&f));
        calls.fetch_add(1, Ordering::Relaxed);
    };
    let control = Control {
        cancel: &cancel,
        progress: &progress,
    };
    // Half of "dark skin" and half of the gap (background) to its right: 40 + 20 columns.
    let rect = PixelRect {
        x: 60,
        y: 30,
        width: 60,
        height: 10,
    };
    let r = solve_region(&setup, &scene.image, rect, &control).unwrap();
    assert!(calls.load(Ordering::Relaxed) >= 1);
    assert_eq!(r.unique, 2);
    assert_eq!(r.outcomes.len(), 600);
    assert_eq!(r.counts.total(), 600);
    let a = reconstruct(
        &pixel_target(
            &setup.space,
            scene.image.linear(30 * scene.image.width + 60),
        ),
        &setup,
    )
    .unwrap();
    let b = reconstruct(
        &pixel_target(
            &setup.space,
            scene.image.linear(30 * scene.image.width + 110),
        ),
        &setup,
    )
    .unwrap();
    // The engine keeps the spectra as f32 (DESIGN.md: stored results may be f32).
    let f32_of = |v: f64| v as f32 as f64;
    for i in 0..81 {
        let mean = (40.0 * f32_of(a.values[i]) + 20.0 * f32_of(b.values[i])) / 60.0;
        assert!(
            (r.mean[i] - mean).abs() < 1e-12 * (1.0 + mean.abs()),
            "{i}: {} vs {mean}",
            r.mean[i]
        );
        assert_eq!(r.min[i], f32_of(a.values[i].min(b.values[i])));
        assert_eq!(r.max[i], f32_of(a.values[i].max(b.values[i])));
        assert!(r.std[i] <= (r.max[i] - r.min[i]) / 2.0 + 1e-12);
    }
    assert_eq!(r.steps_max as usize, a.steps.max(b.steps));
}

#[test]
fn cancelling_stops_the_work() {
    let scene = Scene::builtin();
    let setup = Settings::default().prepare().unwrap();
    let cancel = AtomicBool::new(true);
    let control = Control {
        cancel: &cancel,
        progress: &|_| {},
    };
    let rect = PixelRect {
        x: 0,
        y: 0,
        width: 620,
        height: 520,
    };
    assert_eq!(
        solve_region(&setup, &scene.image, rect, &control),
        Err(Cancelled)
    );
    assert_eq!(
        compute_slices(&setup, &scene.image, &[500.0], 1, &control),
        Err(Cancelled)
    );
}

#[test]
fn slices_read_the_solved_spectra_at_their_wavelengths() {
    let scene = Scene::builtin();
    let setup = Settings {
        mode: "reflectance:d65".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let cancel = AtomicBool::new(false);
    let control = Control {
        cancel: &cancel,
        progress: &|_| {},
    };
    let wl = [450.0, 552.5, 650.0];
    let full = compute_slices(&setup, &scene.image, &wl, 1, &control).unwrap();
    assert_eq!((full.width, full.height, full.planes.len()), (620, 520, 3));
    let (x, y) = (60, 60);
    let sol = reconstruct(
        &pixel_target(&setup.space, scene.image.linear(y * 620 + x)),
        &setup,
    )
    .unwrap();
    let p = y * 620 + x;
    assert!((full.planes[0][p] as f64 - sol.values[14]).abs() < 1e-6);
    assert!((full.planes[1][p] as f64 - 0.5 * (sol.values[34] + sol.values[35])).abs() < 1e-6);
    assert!((full.planes[2][p] as f64 - sol.values[54]).abs() < 1e-6);
    // A preview at stride 4 reads the same pixels' values.
    let preview = compute_slices(&setup, &scene.image, &wl, 4, &control).unwrap();
    assert_eq!((preview.width, preview.height), (155, 130));
    assert_eq!(preview.planes[0][(y / 4) * 155 + x / 4], full.planes[0][p]);
    assert!(full.peak >= full.planes[2][p]);
}
