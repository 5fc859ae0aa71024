//! Measured reflectances outside the sRGB gamut (CIE 224:2017's samples and the ColorChecker's
//! cyan) are reachable reflectances: the plausible preset must reach them, not stall.

use metamer::core::solve::{reconstruct, Finish, Settings, Status};
use metamer::core::spectra::builtin;
use metamer::core::spectra::Target;

/// The measured reflectances whose linear-sRGB colour under D65 has a negative component, with
/// their targets (the colour of the reflectance itself: reachable by construction).
fn out_of_gamut(settings: &Settings) -> Vec<(String, Target)> {
    let setup = settings.prepare().unwrap();
    let mut out = Vec::new();
    for (set, _) in builtin::REFLECTANCES {
        let curves = builtin::reflectances(set)
            .unwrap()
            .on_grid(&setup.settings.grid);
        for (label, rho) in curves.labels.iter().zip(&curves.values) {
            let t = setup.space.target_of(rho);
            if t.0.iter().any(|v| *v < 0.0) {
                out.push((format!("{set} {label}"), t));
            }
        }
    }
    out
}

/// The explorer's "plausible reflectance" preset.
fn preset(fallback: bool) -> Settings {
    Settings {
        basis: "least-slope:500".into(),
        constraints: vec!["box:0,1".into()],
        mode: "reflectance:d65".into(),
        fallback,
        ..Settings::default()
    }
}

#[test]
fn the_plausible_preset_reaches_every_out_of_gamut_measured_reflectance() {
    let settings = preset(true);
    let setup = settings.prepare().unwrap();
    let cases = out_of_gamut(&settings);
    // The ColorChecker's cyan and six of CIE 224:2017's samples.
    assert!(cases.len() >= 7, "{}", cases.len());
    for (name, t) in &cases {
        let s = reconstruct(t, &setup).unwrap();
        assert_eq!(s.status, Status::Converged, "{name}: {:?}", s.finish);
        assert!(s.residual <= 1e-6 * t.norm(), "{name}");
        assert!(s.values.iter().all(|v| (0.0..=1.0).contains(v)), "{name}");
    }
}

#[test]
fn a_cycle_that_repeats_its_sweep_stops_at_once_and_is_finished_by_the_least_change() {
    // CES53: the red correction's k·Base_R is negative wherever S lives, the clamp wipes S to 0,
    // and every sweep restarts from there. The cycle alone says so after two sweeps.
    let own = preset(false);
    let (_, t) = out_of_gamut(&own)
        .into_iter()
        .find(|(n, _)| n.ends_with("CES53"))
        .expect("CES53 is out of the sRGB gamut");
    let s = reconstruct(&t, &own.prepare().unwrap()).unwrap();
    assert_eq!((s.status, s.finish), (Status::Stalled, Finish::Solver));
    assert!(s.steps <= 6, "{} steps", s.steps);
    // Reachable (it is the colour of a reflectance), so the default finishes it, and says so.
    assert!(s.reachability.unwrap().distance_lower_bound <= s.threshold);
    let s = reconstruct(&t, &preset(true).prepare().unwrap()).unwrap();
    assert_eq!(
        (s.status, s.finish),
        (Status::Converged, Finish::LeastChange)
    );
    assert!(s.residual <= s.threshold);
}

/// Issue 36, item 11: one display rule for every swatch, the image's. A narrow 450 nm light is
/// outside the sRGB gamut (negative red and green, blue above 1 when bright): the image scales it
/// down whole and clips the negatives, which keeps it blue-violet; clipping each component on its
/// own made the mismatch swatch magenta. The swatch is also marked as not exact.
#[test]
fn a_swatch_is_drawn_by_the_image_s_rule_and_marked_when_the_screen_cannot_show_it() {
    use metamer::core::image::linear::{display_srgb8, display_srgb8_marked};
    use metamer::core::metamers::mismatch::{mismatch, Viewing};
    use metamer::core::spectra::{Mode, WavelengthGrid};
    let grid = WavelengthGrid::default();
    // A narrow light at 450 nm, bright enough to leave [0, 1].
    let light: Vec<f64> = grid
        .wavelengths_nm()
        .iter()
        .map(|nm| 40.0 * (-((nm - 450.0) / 6.0f64).powi(2)).exp())
        .collect();
    let mode = Mode::Emission;
    let rows = mismatch(
        std::slice::from_ref(&light),
        &grid,
        &[Viewing::reference("srgb", &mode)],
    )
    .unwrap();
    let sw = &rows[0].swatches[0];
    let space = metamer::core::spectra::ResponseSpace::new(
        &metamer::core::spectra::builtin::response("srgb").unwrap(),
        &grid,
        mode,
    )
    .unwrap();
    let linear = space.achieved(&light).0;
    let linear = [linear[0], linear[1], linear[2]];
    assert!(linear[2] > 1.0 && linear[0] < linear[2], "{linear:?}");
    assert_eq!(
        sw.srgb8,
        display_srgb8(linear.map(|v| v as f32)),
        "the image's rule"
    );
    assert!(sw.clipped, "marked: the screen cannot show it");
    let [r, _, b] = sw.srgb8;
    assert!(
        b == 255 && r < 200,
        "blue-violet, not magenta: {:?}",
        sw.srgb8
    );
    // Inside the gamut nothing is marked, and the rule is the plain encoding.
    let (code, marked) = display_srgb8_marked([0.2, 0.4, 0.6]);
    assert!(!marked);
    assert_eq!(code, display_srgb8([0.2, 0.4, 0.6]));
}
