//! Curves given as data (`Settings::prepare_with`, `CurveSet::from_samples`) and colours read
//! through `ColourInput`: the paths the Python package uses in place of names and CSV files.
//! Each given curve set must behave exactly as the same curves loaded by name, and every bad
//! array must be refused with a message that says what is wrong.

use metamer::core::error::Error;
use metamer::core::names::Choice;
use metamer::core::solve::{reconstruct, GivenCurves, Settings};
use metamer::core::spectra::builtin;
use metamer::core::spectra::colour_input::ColourInput;
use metamer::core::spectra::{CurveSet, LinearSrgb, Target};

fn message(e: Error) -> String {
    e.to_string()
}

/// A reflectance-mode problem, optionally with curves given as data.
fn settings() -> Settings {
    Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into()],
        ..Settings::default()
    }
}

#[test]
fn given_response_basis_and_illuminant_solve_as_the_same_curves_by_name() {
    // Under A the built-in illuminant is used as it is, so its data are the same problem.
    let under_a = || Settings {
        mode: "reflectance:a".into(),
        ..settings()
    };
    let by_name = under_a().prepare().unwrap();
    let srgb = builtin::response("srgb").unwrap();
    let given = GivenCurves {
        response: Some(CurveSet {
            name: "my srgb".into(),
            ..srgb.clone()
        }),
        basis: None,
        illuminant: Some(CurveSet {
            name: "my a".into(),
            ..builtin::illuminant("a").unwrap()
        }),
    };
    let by_data = under_a().prepare_with(&given).unwrap();
    for rgb in [[0.18, 0.18, 0.18], [0.6, 0.2, 0.1], [0.05, 0.3, 0.7]] {
        let t = by_name.space.target_from_linear_srgb(LinearSrgb(rgb));
        assert_eq!(t, by_data.space.target_from_linear_srgb(LinearSrgb(rgb)));
        let (a, b) = (
            reconstruct(&t, &by_name).unwrap(),
            reconstruct(&t, &by_data).unwrap(),
        );
        assert_eq!(a.values, b.values, "{rgb:?}");
        assert_eq!((a.status, a.steps), (b.status, b.steps));
    }
    // A basis given as data: the response curves themselves, i.e. `basis = response` in emission.
    let emission = Settings::default();
    let raw = emission.prepare().unwrap();
    let basis = GivenCurves {
        basis: Some(CurveSet {
            name: "the response, as data".into(),
            ..srgb
        }),
        ..GivenCurves::default()
    };
    let with_basis = emission.prepare_with(&basis).unwrap();
    let t = Target(vec![0.2, 0.4, 0.1]);
    assert_eq!(
        reconstruct(&t, &raw).unwrap().values,
        reconstruct(&t, &with_basis).unwrap().values
    );
}

#[test]
fn d65_given_as_data_keeps_its_own_white_and_the_built_in_d65_the_standard_s() {
    // The built-in `d65` is balanced to the sRGB standard's white, so that pixel white is exact;
    // the same samples given as data (colour-science's D65, say) integrate as they are, as
    // colour-science integrates them: ρ ≡ 1 then has the discrete white.
    let d65 = builtin::illuminant("d65").unwrap();
    let given = GivenCurves {
        illuminant: Some(CurveSet {
            name: "D65".into(),
            ..d65
        }),
        ..GivenCurves::default()
    };
    let by_name = settings().prepare().unwrap();
    let by_data = settings().prepare_with(&given).unwrap();
    let ones = vec![1.0; by_name.settings.grid.len()];
    let nominal = by_name.space.xyz.response(&ones);
    let discrete = by_data.space.xyz.response(&ones);
    let standard = [0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290];
    for k in 0..3 {
        assert!((nominal[k] - standard[k]).abs() < 1e-12, "{nominal:?}");
    }
    // The discrete white differs from the standard's in the fifth digit (METHOD.md).
    assert!((discrete[0] - standard[0]).abs() > 1e-6, "{discrete:?}");
    assert!(
        (discrete[1] - 1.0).abs() < 1e-12,
        "Y of the perfect reflector is 1"
    );
    assert_eq!(by_data.space.white.0.to_vec(), discrete);
}

#[test]
fn a_given_illuminant_changes_the_problem_and_is_refused_in_emission_mode() {
    let d65 = settings().prepare().unwrap();
    let a = GivenCurves {
        illuminant: Some(builtin::illuminant("a").unwrap()),
        ..GivenCurves::default()
    };
    let under_a = settings().prepare_with(&a).unwrap();
    // The illuminant weighs the effective curves: a different problem, not a relabelled one.
    assert_ne!(d65.space.effective.values, under_a.space.effective.values);
    let e = Settings::default().prepare_with(&a).unwrap_err();
    assert!(
        message(e).contains("emission mode"),
        "the message names the mode"
    );
}

#[test]
fn bad_sample_arrays_are_refused_with_what_is_wrong() {
    let ok = || (vec![400.0, 500.0, 600.0], vec![vec![0.1, 0.2, 0.3]]);
    let try_set = |w: Vec<f64>, labels: Vec<String>, c: Vec<Vec<f64>>| {
        CurveSet::from_samples("test", w, labels, c).map_err(message)
    };
    let one = || vec!["a".to_string()];
    let (w, c) = ok();
    assert!(try_set(w, one(), c).is_ok());
    let (w, _) = ok();
    assert!(try_set(w, vec![], vec![])
        .unwrap_err()
        .contains("no curves"));
    let (w, c) = ok();
    assert!(try_set(w, vec!["a".into(), "b".into()], c)
        .unwrap_err()
        .contains("2 labels for 1 curves"));
    assert!(try_set(vec![400.0], one(), vec![vec![1.0]])
        .unwrap_err()
        .contains("at least two"));
    let (_, c) = ok();
    assert!(try_set(vec![400.0, f64::NAN, 600.0], one(), c)
        .unwrap_err()
        .contains("wavelength 1 is NaN"));
    let (_, c) = ok();
    assert!(try_set(vec![400.0, 500.0, 500.0], one(), c)
        .unwrap_err()
        .contains("increase strictly"));
    let (_, c) = ok();
    assert!(try_set(vec![500.0, 400.0, 600.0], one(), c)
        .unwrap_err()
        .contains("increase strictly"));
    let (w, _) = ok();
    assert!(try_set(w, one(), vec![vec![0.1, 0.2]])
        .unwrap_err()
        .contains("expected 3"));
    let (w, _) = ok();
    assert!(try_set(w, one(), vec![vec![0.1, f64::INFINITY, 0.3]])
        .unwrap_err()
        .contains("is inf at 500 nm"));
}

#[test]
fn colour_inputs_name_the_targets_the_cli_reads() {
    let setup = settings().prepare().unwrap();
    let space = &setup.space;
    let rgb = [0.6, 0.2, 0.1];
    let linear = ColourInput::parse("linear-srgb").unwrap();
    assert_eq!(
        linear.target(rgb.to_vec(), space, "").unwrap(),
        space.target_from_linear_srgb(LinearSrgb(rgb))
    );
    let encoded = ColourInput::parse("srgb").unwrap();
    let decoded = metamer::core::spectra::EncodedSrgb(rgb).to_linear();
    assert_eq!(
        encoded.target(rgb.to_vec(), space, "").unwrap(),
        space.target_from_linear_srgb(decoded)
    );
    assert_eq!(
        ColourInput::Target
            .target(rgb.to_vec(), space, "")
            .unwrap()
            .0,
        rgb.to_vec()
    );
    let e = encoded.target(vec![128.0, 0.0, 0.0], space, "row 7: ");
    let text = message(e.unwrap_err());
    assert!(
        text.starts_with("row 7: encoded sRGB is 0–1, got 128"),
        "{text}"
    );
    let nan = ColourInput::Target.target(vec![f64::NAN, 0.0, 0.0], space, "row 2: ");
    assert!(message(nan.unwrap_err()).starts_with("row 2: target channel 0 is NaN"));
    let short = ColourInput::Target.target(vec![0.1, 0.2], space, "");
    assert!(message(short.unwrap_err()).contains("expected 3"));
    assert!(ColourInput::parse("xyz").is_err());
    // A finite pixel whose target overflows is refused, not handed to the solver as ∞.
    let huge = linear.target(vec![1e308; 3], space, "row 4: ");
    assert!(message(huge.unwrap_err())
        .starts_with("row 4: this pixel maps to the target component inf"));
}
