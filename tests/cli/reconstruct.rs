//! The command-line contract of DESIGN.md, through the real binary.

use super::common::*;
use metamer::core::solve::Settings;
use serde_json::Value;

#[test]
fn reconstruct_prints_the_contract_json_with_recomputed_colour() {
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0.3,0.2,0.1",
        "--mode",
        "reflectance:d65",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in [
        "wavelengths_nm",
        "values",
        "target",
        "achieved",
        "residual",
        "steps",
        "status",
        "elapsed_s",
        "settings",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["status"], "converged");
    let values: Vec<f64> = serde_json::from_value(v["values"].clone()).unwrap();
    let wl: Vec<f64> = serde_json::from_value(v["wavelengths_nm"].clone()).unwrap();
    assert_eq!((values.len(), wl[0], wl[80]), (81, 380.0, 780.0));
    // Recompute the colour from the printed spectrum with the library's own curves.
    let setup = Settings {
        mode: "reflectance:d65".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let achieved = setup.space.achieved(&values).0;
    let printed: Vec<f64> = serde_json::from_value(v["achieved"].clone()).unwrap();
    let target = [0.3, 0.2, 0.1];
    let mut sq = 0.0;
    for c in 0..3 {
        assert!((achieved[c] - printed[c]).abs() < 1e-12);
        sq += (target[c] - achieved[c]).powi(2);
    }
    assert!((sq.sqrt() - v["residual"].as_f64().unwrap()).abs() < 1e-12);
    assert!(sq.sqrt() <= 1e-6 * 0.374);
}

#[test]
fn constraints_chain_in_the_order_given() {
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0.3,0.2,0.1",
        "--mode",
        "reflectance",
        "--constraint",
        "slope:0.05",
        "--constraint",
        "box:0,1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(
        v["settings"]["constraints"],
        serde_json::json!(["slope:0.05", "box:0,1"])
    );
    let values: Vec<f64> = serde_json::from_value(v["values"].clone()).unwrap();
    assert!(values.iter().all(|&x| (0.0..=1.0).contains(&x)));
    assert!(values
        .windows(2)
        .all(|w| (w[1] - w[0]).abs() <= 0.05 + 1e-9));
}

#[test]
fn rgb_file_gives_one_json_line_per_row_in_order() {
    let rows = ["0.1,0.2,0.3", "0.5,0.5,0.5", "0,0,0", "0.9,0.1,0.05"];
    let path = tmp("batch.csv", &format!("r,g,b\n{}\n", rows.join("\n")));
    let o = metamer(&["reconstruct", "--rgb-file", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), rows.len());
    for (line, row) in lines.iter().zip(rows) {
        let t: Vec<f64> = row.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(line["target"], serde_json::json!(t));
    }
}

#[test]
fn a_bad_row_in_an_rgb_file_names_the_line_and_prints_nothing() {
    // (A row of NaN is that row's `invalid`, not the file's fault: tests/cli/batch_rows.rs.)
    let path = tmp("bad.csv", "0.1,0.2,0.3\n0.1,x,0.3\n");
    assert_one_line_error(
        &metamer(&["reconstruct", "--rgb-file", path.to_str().unwrap()]),
        "line 2",
    );
    let path = tmp("short.csv", "0.1,0.2,0.3\n0.1,0.2\n");
    assert_one_line_error(
        &metamer(&["reconstruct", "--rgb-file", path.to_str().unwrap()]),
        "line 2",
    );
    assert_one_line_error(
        &metamer(&["reconstruct", "--rgb-file", "/no/such/file.csv"]),
        "cannot read",
    );
}

#[test]
fn bad_arguments_get_one_line_each() {
    for (args, needle) in [
        (vec!["reconstruct", "--rgb", "nan,0.1,0.1"], "finite"),
        (vec!["reconstruct", "--rgb", "inf,0.1,0.1"], "finite"),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1"],
            "expected 3, found 2",
        ),
        (vec!["reconstruct", "--rgb", "a,b,c"], "not a number"),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1,0.1", "--eps", "0"],
            "eps must be",
        ),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1,0.1", "--rel-eps", "-1"],
            "rel-eps must be",
        ),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1,0.1", "--response", "nope"],
            "valid: srgb",
        ),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1,0.1", "--basis", "nope"],
            "valid: response",
        ),
        (
            vec![
                "reconstruct",
                "--rgb",
                "0.1,0.1,0.1",
                "--constraint",
                "box:1",
            ],
            "box:1",
        ),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1,0.1", "--solver", "nope"],
            "valid: cycle",
        ),
        (
            vec![
                "reconstruct",
                "--rgb",
                "0.1,0.1,0.1",
                "--basis",
                "gaussian:600/30,550/30,550/30",
            ],
            "collinear",
        ),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1,0.1", "--grid", "380,781,5"],
            "grid",
        ),
        (
            vec![
                "reconstruct",
                "--rgb",
                "0.1,0.1,0.1",
                "--response",
                "/no/such.csv",
            ],
            "cannot read",
        ),
        (vec!["reconstruct"], "--rgb"),
        (
            vec!["reconstruct", "--rgb", "1,1,1", "--format", "xml"],
            "xml",
        ),
        (vec!["frobnicate"], "frobnicate"),
    ] {
        assert_one_line_error(&metamer(&args), needle);
    }
}

#[test]
fn csv_format_has_a_wavelength_column() {
    let o = metamer(&["reconstruct", "--rgb", "0.2,0.2,0.2", "--format", "csv"]);
    assert!(o.status.success());
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("wavelength_nm,value"));
    assert_eq!(lines.clone().count(), 81);
    assert!(lines.next().unwrap().starts_with("380,"));
}

#[test]
fn a_step_cap_is_reported_not_hidden() {
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0,0.1,0.9",
        "--max-steps",
        "10",
        "--rel-eps",
        "1e-14",
    ]);
    assert!(o.status.success());
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "step_cap");
    assert_eq!(v["steps"], 10);
}

#[test]
fn curves_lists_everything_nameable() {
    let o = metamer(&["curves"]);
    assert!(o.status.success());
    let text = stdout(&o);
    for name in [
        "srgb",
        "cie1931-rgb",
        "cie1931-xyz",
        "lms",
        "sigma-sd-merrill",
        "phosphors",
        "glassner",
        "gaussian:",
        "nonneg",
        "box:LO,HI",
        "slope:D",
        "smooth:SIGMA",
        "band:LO,HI",
        "d65",
        "cycle",
        "largest-residual",
        "colorchecker",
    ] {
        assert!(text.contains(name), "missing {name}");
    }
}

#[test]
fn help_works() {
    let o = metamer(&["--help"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("reconstruct"));
}

#[test]
fn an_srgb_pixel_is_mapped_into_the_response_space() {
    // sRGB-encoded white in reflectance mode is the perfect reflector: the spectrum is ≈ 1 on average.
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "1,1,1",
        "--rgb-space",
        "srgb",
        "--mode",
        "reflectance:d65",
        "--response",
        "cie1931-xyz",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let t: Vec<f64> = serde_json::from_value(v["target"].clone()).unwrap();
    assert!((t[1] - 1.0).abs() < 1e-6, "Y of white is 1: {t:?}");
    // Encoded 0.5 is linear 0.214: the same target as --rgb-space linear-srgb with that value.
    let enc = metamer(&["reconstruct", "--rgb", "0.5,0.5,0.5", "--rgb-space", "srgb"]);
    let lin = metamer(&[
        "reconstruct",
        "--rgb",
        "0.21404114048223255,0.21404114048223255,0.21404114048223255",
        "--rgb-space",
        "linear-srgb",
    ]);
    let te: Value = serde_json::from_str(&stdout(&enc)).unwrap();
    let tl: Value = serde_json::from_str(&stdout(&lin)).unwrap();
    for c in 0..3 {
        assert!(
            (te["target"][c].as_f64().unwrap() - tl["target"][c].as_f64().unwrap()).abs() < 1e-12
        );
        assert!((te["target"][c].as_f64().unwrap() - 0.21404114048223255).abs() < 1e-9);
    }
    assert_one_line_error(
        &metamer(&["reconstruct", "--rgb", "1,1", "--rgb-space", "srgb"]),
        "expected 3",
    );
}

#[test]
fn resampling_is_noted_and_the_exact_solver_reports_the_nearest_colour() {
    let o = metamer(&["reconstruct", "--rgb", "0.2,0.3,0.1", "--grid", "400,700,2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let notes = v["notes"].as_array().unwrap();
    assert!(
        notes.iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("resampled onto 400–700 nm at 2 nm")),
        "{notes:?}"
    );
    // Rec.2020 green is outside what a [0, 1] reflectance can reflect under D65.
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "-0.5,1.18,-0.1",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
        "--solver",
        "newton",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["nearest_reachable"].as_array().unwrap().len(), 3);
    assert!(v["distance_lower_bound"].as_f64().unwrap() > 0.0);
    assert!(
        v["distance_to_reachable"].as_f64().unwrap()
            >= v["distance_lower_bound"].as_f64().unwrap() - 1e-12
    );
}

#[test]
fn a_reference_method_prints_what_the_core_computes() {
    use metamer::core::methods::{Frame, Method, Preparation};
    use metamer::core::spectra::LinearSrgb;
    let o = metamer(&[
        "reconstruct",
        "--method",
        "smits1999",
        "--rgb",
        "0.2,0.4,0.6",
        "--rgb-space",
        "linear-srgb",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    assert_eq!(v["method"], "smits1999");
    assert_eq!(v["converged"], true);
    assert!(v["de2000"].as_f64().unwrap() < 1e-9);
    // The same numbers as the core's (and so the explorer's Compare view) for this pixel.
    let frame = Frame::new().unwrap();
    let p = Method::parse("smits1999")
        .unwrap()
        .prepare(&frame, &Preparation::default())
        .unwrap();
    let expected = p
        .recover(&frame.target_of_srgb(LinearSrgb([0.2, 0.4, 0.6])))
        .unwrap()
        .values;
    let got: Vec<f64> = v["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(got, expected);
    // --rel-eps reaches an iterative method.
    let o = metamer(&[
        "reconstruct",
        "--method",
        "jakob2019",
        "--rel-eps",
        "1e-2",
        "--rgb",
        "0.2,0.4,0.6",
    ]);
    let v: Value = serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    assert!(
        v["settings"].as_str().unwrap().contains("rel_eps=1e-2"),
        "{v}"
    );
}

#[test]
fn a_reference_method_refuses_flags_of_another_problem() {
    let o = metamer(&[
        "reconstruct",
        "--method",
        "smits1999",
        "--mode",
        "emission",
        "--rgb",
        "0.2,0.4,0.6",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--mode"), "{}", stderr(&o));
    let o = metamer(&[
        "reconstruct",
        "--method",
        "meng2015",
        "--rgb",
        "0.2,0.4,0.6",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert_eq!(e.trim().lines().count(), 1);
    assert!(e.contains("meng2015") && e.contains("otsu2018"), "{e}");
}

#[test]
fn malformed_pixels_regions_and_grids_name_their_flag_once() {
    for (args, flag) in [
        (
            vec!["cube", "--image", "x.png", "--out", "a.csv", "--pixel", "3"],
            "--pixel",
        ),
        (
            vec![
                "cube", "--image", "x.png", "--out", "a.csv", "--region", "0,0,x,2",
            ],
            "--region",
        ),
        (vec!["--pick", "1,2,3"], "--pick"),
        (vec!["--region", "1"], "--region"),
        (vec!["--view", "sideways"], "--view"),
        (
            vec!["reconstruct", "--rgb", "0.1,0.1,0.1", "--grid", "380,780"],
            "--grid",
        ),
        (
            vec![
                "reconstruct",
                "--rgb",
                "0.1,0.1,0.1",
                "--order",
                "backwards",
            ],
            "--order",
        ),
    ] {
        let o = metamer(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: a bad command line");
        let e = stderr(&o);
        assert_one_line_error(&o, flag);
        assert!(
            !e.contains("---"),
            "{args:?}: the flag's dashes doubled: {e}"
        );
    }
}

#[test]
fn every_subcommand_is_listed_where_subcommands_are_named() {
    // `curves` lists the commands, and a mistyped one is answered with the same list.
    let listed = stdout(&metamer(&["curves"]));
    let e = stderr(&metamer(&["envelop"]));
    for name in [
        "reconstruct",
        "curves",
        "report",
        "slices",
        "cube",
        "envelope",
        "scene",
    ] {
        assert!(
            listed.contains(&format!("\n  {name} ")),
            "curves lacks {name}"
        );
        assert!(e.contains(name), "the error lacks {name}: {e}");
    }
}

/// Issue 36, item 1: the 10° observer's white is white. With the 1931 ȳ as every observer's
/// scale it read `converged` with a spectrum from 3e-5 to 1; with the observer's own ȳ it is
/// ρ ≡ 1, and the settings say which ȳ set the scale. (The white is colour-science's
/// integration on the grid, `sd_to_XYZ(sd_ones, cmfs, D65, method="Integration") / 100` with
/// both aligned to 380–780 nm at 5 nm; its ASTM E308 default differs by 4e-6.)
#[test]
fn the_10_degree_observer_s_white_is_the_perfect_reflector_and_the_settings_say_why() {
    for response in ["cie1964-xyz", "../assets/curves/cie1964_xyz_10deg.csv"] {
        let response = if response.ends_with(".csv") {
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/assets/curves/cie1964_xyz_10deg.csv"
            )
        } else {
            response
        };
        let o = metamer(&[
            "reconstruct",
            "--rgb",
            "0.94811787,1,1.07324108",
            "--response",
            response,
            "--mode",
            "reflectance:d65",
            "--constraint",
            "box:0,1",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["status"], "converged", "{response}");
        assert_eq!(v["settings"]["luminance"], "channel:y_bar");
        let values: Vec<f64> = serde_json::from_value(v["values"].clone()).unwrap();
        // (At 775–780 nm the 10° observer sees 1e-5 of its peak: there ρ is free to ~0.4
        // within the tolerance.)
        let low = values[..79].iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(low > 0.999, "{response}: ρ down to {low} below 775 nm");
    }
    // A camera keeps the 1931 scale unless told, and a wrong channel is one line on stderr.
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0.3,0.3,0.3",
        "--response",
        "sigma-sd-merrill",
        "--mode",
        "reflectance:d65",
    ]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["settings"]["luminance"], "cie1931");
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0.3,0.3,0.3",
        "--response",
        "sigma-sd-merrill",
        "--luminance",
        "channel:y",
    ]);
    assert_one_line_error(&o, "red, green, blue");
}

/// Issue 36, item 4: the pixel mapping's fit is a note only where pixels were mapped; a target
/// given in the response space is not mapped at all.
#[test]
fn the_pixel_mapping_note_appears_only_where_pixels_are_mapped() {
    let notes = |space: &str| -> Vec<String> {
        let o = metamer(&[
            "reconstruct",
            "--rgb",
            "0.3,0.3,0.3",
            "--response",
            "lms",
            "--mode",
            "reflectance:d65",
            "--rgb-space",
            space,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        serde_json::from_value(v["notes"].clone()).unwrap()
    };
    assert!(
        notes("target").iter().all(|n| !n.contains("pixels map")),
        "{:?}",
        notes("target")
    );
    for space in ["linear-srgb", "srgb"] {
        assert!(
            notes(space)
                .iter()
                .any(|n| n.contains("pixels map into `lms` by least squares")),
            "{space}: {:?}",
            notes(space)
        );
    }
}

#[test]
fn the_jakob_table_is_read_from_the_users_cache_folder() {
    let dir = std::env::temp_dir().join(format!("metamer-cli-cache-{}", std::process::id()));
    let samples = plant_flat_jakob_table(&dir);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_metamer"))
        .args([
            "reconstruct",
            "--method",
            "jakob2019-table",
            "--rgb",
            "0.2,0.4,0.6",
        ])
        .env("METAMER_CACHE_DIR", &dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let values = v["values"].as_array().unwrap();
    assert_eq!(values.len(), samples);
    assert!(
        values
            .iter()
            .all(|x| (x.as_f64().unwrap() - 0.5).abs() < 1e-6),
        "{v}"
    );
}
