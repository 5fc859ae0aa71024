//! The built-in scene: the shipped image is the rendering of the shipped spectra, and every patch's
//! pixel maps back to the colour of its true spectrum.

use metamer::core::image::scene::{generate_patches, render, truth_in_mode, PatchKind, Scene};
use metamer::core::image::PixelRect;
use metamer::core::solve::Status;
use metamer::core::solve::{reconstruct, Settings};
use metamer::core::spectra::Mode;

#[test]
fn the_shipped_image_is_the_rendering_of_the_shipped_spectra() {
    let scene = Scene::builtin();
    let rendered = render(&scene.patches).unwrap();
    assert_eq!(
        (scene.image.width, scene.image.height),
        (rendered.width, rendered.height)
    );
    for (a, b) in scene.image.linear_pixels().zip(rendered.linear_pixels()) {
        for c in 0..3 {
            assert!(
                (a[c] - b[c]).abs() <= 1e-6 * (1.0 + b[c].abs()),
                "{a:?} vs {b:?}"
            );
        }
    }
    // And the shipped spectra are what the generator makes (to the CSV's printed precision).
    let generated = generate_patches();
    assert_eq!(generated.len(), scene.patches.len());
    for (g, s) in generated.iter().zip(&scene.patches) {
        assert_eq!((&g.name, g.kind, g.rect), (&s.name, s.kind, s.rect));
        for (x, y) in g.spectrum.iter().zip(&s.spectrum) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + x.abs()));
        }
    }
}

#[test]
fn each_patch_pixel_is_the_colour_of_its_truth_and_is_reconstructed() {
    let scene = Scene::builtin();
    assert_eq!(scene.patches.len(), 31);
    for mode in ["reflectance:d65", "emission"] {
        let setup = Settings {
            mode: mode.into(),
            ..Settings::default()
        }
        .prepare()
        .unwrap();
        let m = Mode::parse(mode).unwrap();
        for patch in &scene.patches {
            let (x, y, w, h) = (
                patch.rect.x,
                patch.rect.y,
                patch.rect.width,
                patch.rect.height,
            );
            let (cx, cy) = (x + w / 2, y + h / 2);
            assert_eq!(scene.patch_at(cx, cy).unwrap().name, patch.name);
            let target = setup
                .space
                .target_from_linear_srgb(scene.image.pixel(cx, cy).unwrap());
            let truth = truth_in_mode(patch, &m, &setup.settings.grid).unwrap();
            let truth_colour = setup.space.target_of(&truth);
            let native = matches!(
                (patch.kind, &m),
                (PatchKind::Reflectance, Mode::Reflectance { .. })
                    | (PatchKind::Emission, Mode::Emission)
            );
            // Exact (to f32) in the patch's own mode; within the sRGB-vs-table white (1e-3) otherwise.
            let tol = if native { 1e-5 } else { 1e-3 };
            let diff: f64 = target
                .0
                .iter()
                .zip(&truth_colour.0)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(
                diff <= tol * truth_colour.norm().max(1e-3),
                "{mode} {}: {diff}",
                patch.name
            );
            // Every patch is a physical spectrum, so S ≥ 0 reaches it in emission mode.
            if mode == "emission" {
                let sol = reconstruct(&target, &setup).unwrap();
                assert_ne!(sol.status, Status::StepCap, "{}: {sol:?}", patch.name);
            }
        }
    }
}

#[test]
fn a_rectangle_has_a_patch_only_when_one_covers_it() {
    let scene = Scene::builtin();
    let orange = scene.patches.iter().find(|p| p.name == "orange").unwrap();
    let (x, y, w, h) = (
        orange.rect.x,
        orange.rect.y,
        orange.rect.width,
        orange.rect.height,
    );
    assert_eq!(
        scene
            .patch_covering(PixelRect::new(x + 5, y + 5, w - 10, h - 10))
            .unwrap()
            .name,
        "orange"
    );
    // Corners in the background, but patches inside: no single truth.
    assert!(scene
        .patch_covering(PixelRect::new(0, 0, 300, 300))
        .is_none());
    // Only background: the background.
    assert_eq!(
        scene
            .patch_covering(PixelRect::new(0, 0, 15, 15))
            .unwrap()
            .name,
        "background"
    );
    // Half on a patch, half on the gap.
    assert!(scene
        .patch_covering(PixelRect::new(x + w - 5, y, 10, 10))
        .is_none());
}
