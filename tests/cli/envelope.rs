//! `metamer envelope`: the contract's JSON and CSV, infeasible colours and refusals.

use super::common::*;
use metamer::core::solve::Settings;
use serde_json::Value;

#[test]
fn envelope_prints_the_contract_and_matches_the_core() {
    use metamer::core::metamers::envelope;
    let o = metamer(&[
        "envelope",
        "--rgb",
        "0.31,0.42,0.22",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
        "--constraint",
        "slope:0.05",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "solved");
    let setup = Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into(), "slope:0.05".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let core = envelope(
        &setup.system,
        &metamer::core::spectra::space::Target(vec![0.31, 0.42, 0.22]),
        None,
    )
    .unwrap();
    let lower = v["lower"].as_array().unwrap();
    let upper = v["upper"].as_array().unwrap();
    assert_eq!(v["wavelengths_nm"].as_array().unwrap().len(), 81);
    // The counts the explorer and docs/metamer-set.md speak of, as the core computes them.
    assert_eq!(
        v["samples_at_constraint_limits"].as_u64(),
        Some(core.at_region_limits() as u64)
    );
    assert_eq!(
        v["programmes_at_reduced_accuracy"].as_u64(),
        Some(core.reduced_accuracy as u64)
    );
    assert!(v["reason"].is_null() && v["window_nm"].is_null());
    assert!(v["elapsed_s"].as_f64().unwrap() > 0.0);
    assert_eq!(lower.len(), 81);
    for i in 0..81 {
        // The same programmes in another process: equal to the last digits the JSON keeps.
        let close = |json: &Value, core: Option<f64>| {
            (json.as_f64().unwrap() - core.unwrap()).abs() <= 1e-12
        };
        assert!(close(&lower[i], core.lower[i]), "{i}");
        assert!(close(&upper[i], core.upper[i]), "{i}");
        assert!(core.lower[i].unwrap() <= core.upper[i].unwrap());
    }
    // Under a box alone, window means are bounded tighter than single samples.
    let box_only = |band: &[&str]| {
        let mut args = vec![
            "envelope",
            "--rgb",
            "0.31,0.42,0.22",
            "--mode",
            "reflectance",
            "--constraint",
            "box:0,1",
        ];
        args.extend_from_slice(band);
        let o = metamer(&args);
        serde_json::from_str::<Value>(&stdout(&o)).unwrap()
    };
    let width = |v: &Value| -> f64 {
        let (lo, hi) = (
            v["lower"].as_array().unwrap(),
            v["upper"].as_array().unwrap(),
        );
        assert_eq!(lo.len(), 81);
        lo.iter()
            .zip(hi)
            .map(|(l, h)| h.as_f64().unwrap() - l.as_f64().unwrap())
            .sum()
    };
    let (single, windows) = (box_only(&[]), box_only(&["--band", "40"]));
    assert!(single["window_nm"].is_null());
    assert_eq!(windows["window_nm"], 40.0);
    assert!(
        width(&windows) < 0.95 * width(&single),
        "{} {}",
        width(&windows),
        width(&single)
    );
}

#[test]
fn envelope_says_infeasible_and_gives_no_bounds() {
    let unreachable = [
        "envelope",
        "--rgb",
        "1.5,0.1,0.1",
        "--mode",
        "reflectance",
        "--constraint",
        "box:0,1",
    ];
    let o = metamer(&unreachable);
    assert!(o.status.success());
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v["lower"].is_null() && v["upper"].is_null());
    assert!(stderr(&o).starts_with("infeasible:"), "{}", stderr(&o));
    // As CSV: the header and no rows (an empty cell would read as unbounded).
    let o = metamer(&[&unreachable[..], &["--format", "csv"]].concat());
    assert!(o.status.success());
    assert_eq!(stdout(&o), "wavelength_nm,lower,upper\n");
    // Unbounded sides print as null, not as a number.
    let o = metamer(&["envelope", "--rgb", "0.1,0.1,0.1", "--constraint", "none"]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "unbounded");
    assert!(v["upper"][40].is_null());
}

#[test]
fn envelope_refusals_are_one_line() {
    for (args, needle) in [
        (vec!["--band", "0"], "window width"),
        (vec!["--band", "-3"], "window width"),
        (vec!["--constraint", "smooth:10"], "operator"),
        (vec!["--constraint", "box:1,0"], "box:1,0"),
        (
            vec!["--rgb-space", "srgb", "--mode", "reflectance:nowhere.csv"],
            "nowhere.csv",
        ),
    ] {
        let mut all = vec!["envelope", "--rgb", "0.2,0.2,0.2"];
        all.extend(args);
        assert_one_line_error(&metamer(&all), needle);
    }
    assert_one_line_error(&metamer(&["envelope", "--rgb", "0.2,nan,0.2"]), "finite");
    assert_one_line_error(&metamer(&["envelope", "--rgb", "0.2,0.2"]), "expected 3");
}
