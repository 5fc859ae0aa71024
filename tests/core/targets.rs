//! Targets: emission and reflectance modes, and the stated map from sRGB pixels into a response space.

use metamer::core::solve::Settings;
use metamer::core::spectra::builtin::RESPONSES;
use metamer::core::spectra::srgb::{srgb_to_xyz_matrix, EncodedSrgb, LinearSrgb};
use nalgebra::Vector3;

fn space(response: &str, mode: &str) -> metamer::core::spectra::space::ResponseSpace {
    Settings {
        response: response.into(),
        mode: mode.into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap()
    .space
}

#[test]
fn pixels_map_exactly_into_sets_linear_in_xyz() {
    let rgb = LinearSrgb([0.2, 0.5, 0.7]);
    let s = space("srgb", "emission");
    assert!(s.mapping.is_exact(), "fit {}", s.mapping.fit_residual);
    let t = s.target_from_linear_srgb(rgb);
    for c in 0..3 {
        assert!((t.0[c] - rgb.0[c]).abs() < 1e-12, "{t:?}");
    }
    let x = space("cie1931-xyz", "emission");
    assert!(x.mapping.is_exact());
    let expected = srgb_to_xyz_matrix() * Vector3::from(rgb.0);
    let t = x.target_from_linear_srgb(rgb);
    for c in 0..3 {
        assert!((t.0[c] - expected[c]).abs() < 1e-12);
    }
}

#[test]
fn other_sets_use_least_squares_and_say_how_good() {
    for (name, _) in RESPONSES {
        let s = space(name, "emission");
        assert!(s.mapping.fit_residual.is_finite() && s.mapping.fit_residual >= 0.0);
        if *name == "sigma-sd-merrill" || *name == "lms" {
            assert!(
                !s.mapping.is_exact(),
                "{name} is not a linear transform of x̄ȳz̄"
            );
        }
    }
    // The least-squares fit is the best linear one: the camera's residual is clearly non-zero.
    assert!(space("sigma-sd-merrill", "emission").mapping.fit_residual > 1e-3);
}

#[test]
fn reflectance_mode_white_pixel_is_the_perfect_reflector() {
    for ill in ["d65", "a", "e"] {
        let s = space("srgb", &format!("reflectance:{ill}"));
        let ones = vec![1.0; s.grid().len()];
        let perfect = s.target_of(&ones);
        let pixel = s.target_from_linear_srgb(EncodedSrgb([1.0, 1.0, 1.0]).to_linear());
        for c in 0..3 {
            assert!(
                (perfect.0[c] - pixel.0[c]).abs() < 1e-9,
                "{ill}: {perfect:?} vs {pixel:?}"
            );
        }
        // Y of the perfect reflector is 1 by the normalisation.
        assert!((s.xyz.response(&ones)[1] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn reflectance_curves_are_weighted_by_the_illuminant() {
    let e = space("cie1931-xyz", "reflectance:e");
    let a = space("cie1931-xyz", "reflectance:a");
    // Under A (reddish) a flat reflector's x̄ response rises relative to z̄.
    let ones = vec![1.0; 81];
    let (we, wa) = (e.target_of(&ones).0, a.target_of(&ones).0);
    assert!(wa[0] / wa[2] > 2.0 * we[0] / we[2]);
}

#[test]
fn pixels_round_trip_through_targets() {
    for (resp, mode) in [
        ("srgb", "emission"),
        ("cie1931-xyz", "reflectance:a"),
        ("srgb", "reflectance:d65"),
    ] {
        let s = space(resp, mode);
        let rgb = LinearSrgb([0.3, 0.6, 0.1]);
        let back = s.linear_srgb_of(&s.target_from_linear_srgb(rgb).0);
        for c in 0..3 {
            assert!(
                (back.0[c] - rgb.0[c]).abs() < 1e-9,
                "{resp} {mode}: {back:?}"
            );
        }
    }
}
