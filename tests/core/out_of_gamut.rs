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
