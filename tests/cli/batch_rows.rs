//! A batch's rows one by one, as the Python package treats them: a row that is no colour (NaN,
//! infinite) is `invalid` with its reason and the others are solved; an image's `.npy` (H, W, 3)
//! keeps its shape in the `.npz`. And the flags and messages every command shares: `--quiet`,
//! a semicolon-separated file, a folder where a CSV belongs.

use super::common::{assert_one_line_error, fresh_dir, metamer, stderr, stdout, tmp};
use super::npy_batches::{f64_bytes, npy, s, write};
use serde_json::Value;
use std::io::Read;

fn json_lines(text: &str) -> Vec<Value> {
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// An `.npz` entry's shape and its float64 values (or its strings, for text).
fn entry(path: &std::path::Path, name: &str) -> (Vec<u64>, Vec<u8>) {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut bytes = Vec::new();
    zip.by_name(&format!("{name}.npy"))
        .unwrap()
        .read_to_end(&mut bytes)
        .unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    (npy.shape().to_vec(), bytes)
}

fn floats(path: &std::path::Path, name: &str) -> (Vec<u64>, Vec<f64>) {
    let (shape, bytes) = entry(path, name);
    (
        shape,
        npyz::NpyFile::new(&bytes[..])
            .unwrap()
            .into_vec::<f64>()
            .unwrap(),
    )
}

fn texts(path: &std::path::Path, name: &str) -> Vec<String> {
    let (_, bytes) = entry(path, name);
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    npy.data::<String>().unwrap().map(Result::unwrap).collect()
}

#[test]
fn rows_that_are_no_colour_are_invalid_and_the_others_are_solved() {
    let input = tmp(
        "rows_nan.csv",
        "r,g,b\n0.2,0.3,0.1\nnan,0.1,0.1\n0.4,0.4,inf\n0.5,0.5,0.5\n",
    );
    let o = metamer(&["reconstruct", "--rgb-file", s(&input)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 of 4 rows are no colour"),
        "{}",
        stderr(&o)
    );
    let lines = json_lines(&stdout(&o));
    assert_eq!(lines.len(), 4);
    for (i, line) in [(1, 3), (2, 4)] {
        assert_eq!(lines[i]["status"], "invalid");
        let why = lines[i]["error"].as_str().unwrap();
        assert!(
            why.contains(&format!("line {line}:")) && why.contains("rows_nan.csv"),
            "{why}"
        );
        // No number is written for a row that has none.
        assert!(lines[i].get("values").is_none() && lines[i].get("residual").is_none());
        assert!(lines[i]["settings"].is_object());
    }
    // The solved rows are what each gives alone.
    for (i, rgb) in [(0, "0.2,0.3,0.1"), (3, "0.5,0.5,0.5")] {
        let alone = json_lines(&stdout(&metamer(&["reconstruct", "--rgb", rgb])));
        assert_eq!(lines[i]["values"], alone[0]["values"]);
        assert_eq!(lines[i]["status"], "converged");
    }
    // --quiet drops the summary; the rows say it all.
    let quiet = metamer(&["reconstruct", "--rgb-file", s(&input), "--quiet"]);
    assert!(
        quiet.status.success() && quiet.stderr.is_empty(),
        "{}",
        stderr(&quiet)
    );
    let timeless = |text: &str| -> Vec<Value> {
        json_lines(text)
            .into_iter()
            .map(|mut v| {
                v.as_object_mut().unwrap().remove("elapsed_s");
                v
            })
            .collect()
    };
    assert_eq!(timeless(&stdout(&quiet)), timeless(&stdout(&o)));
    // In the .npz: the status and its reason per row, NaN numbers, no time.
    let d = fresh_dir("rows-nan");
    let npz = d.join("r.npz");
    assert!(
        metamer(&["reconstruct", "--rgb-file", s(&input), "--out", s(&npz)])
            .status
            .success()
    );
    assert_eq!(
        texts(&npz, "status"),
        ["converged", "invalid", "invalid", "converged"]
    );
    assert_eq!(
        texts(&npz, "spectrum_from"),
        ["solver", "none", "none", "solver"]
    );
    let notes = texts(&npz, "notes");
    assert!(
        notes[1].contains("line 3:") && notes[2].contains("line 4:"),
        "{notes:?}"
    );
    let (shape, values) = floats(&npz, "values");
    assert_eq!(shape, [4, 81]);
    assert!(values[81..3 * 81].iter().all(|v| v.is_nan()));
    assert!(values[..81]
        .iter()
        .chain(&values[3 * 81..])
        .all(|v| v.is_finite()));
    let (_, elapsed) = floats(&npz, "elapsed_s");
    assert!(elapsed[1].is_nan() && elapsed[0] > 0.0);
    let (_, de) = floats(&npz, "de2000");
    assert!(de[1].is_nan() && de[0].is_finite());
    // What is wrong with the file itself still refuses it whole: a row of another length.
    let ragged = tmp("rows_ragged.csv", "0.2,0.3,0.1\n0.1,0.1\n");
    assert_one_line_error(
        &metamer(&["reconstruct", "--rgb-file", s(&ragged)]),
        "line 2",
    );
    // A reference method has no status to give: a row that is no colour fails the call.
    let o = metamer(&[
        "reconstruct",
        "--rgb-file",
        s(&input),
        "--method",
        "smits1999",
    ]);
    assert_one_line_error(&o, "line 3");
}

#[test]
fn an_image_npy_keeps_its_shape_in_the_npz_in_either_order() {
    // A 2 × 3 image: pixel (y, x) has colour (0.1 + 0.1·y, 0.05 + 0.1·x, 0.3).
    let pixel = |y: usize, x: usize| [0.1 + 0.1 * y as f64, 0.05 + 0.1 * x as f64, 0.3];
    let c_order: Vec<f64> = (0..2)
        .flat_map(|y| (0..3).flat_map(move |x| pixel(y, x)))
        .collect();
    let mut f_order = vec![0.0; 18];
    for y in 0..2 {
        for x in 0..3 {
            for c in 0..3 {
                f_order[y + 2 * (x + 3 * c)] = pixel(y, x)[c];
            }
        }
    }
    let table = write(
        "image_table.npy",
        &npy("<f8", false, &[6, 3], &f64_bytes(&c_order)),
    );
    let d = fresh_dir("image-npy");
    let rows = d.join("rows.npz");
    assert!(
        metamer(&["reconstruct", "--rgb-file", s(&table), "--out", s(&rows)])
            .status
            .success()
    );
    let (_, expected) = floats(&rows, "values");
    for (name, bytes) in [
        (
            "image_c.npy",
            npy("<f8", false, &[2, 3, 3], &f64_bytes(&c_order)),
        ),
        (
            "image_f.npy",
            npy("<f8", true, &[2, 3, 3], &f64_bytes(&f_order)),
        ),
    ] {
        let input = write(name, &bytes);
        let out = d.join(format!("{name}.npz"));
        let o = metamer(&["reconstruct", "--rgb-file", s(&input), "--out", s(&out)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let (shape, values) = floats(&out, "values");
        assert_eq!(shape, [2, 3, 81], "{name}");
        assert_eq!(values, expected, "{name}: pixel (y, x) is row 3·y + x");
        assert_eq!(floats(&out, "target").0, [2, 3, 3]);
        assert_eq!(floats(&out, "residual").0, [2, 3]);
        assert_eq!(floats(&out, "wavelengths_nm").0, [81]);
        assert_eq!(floats(&out, "target").1, c_order, "{name}");
    }
}

#[test]
fn quiet_is_one_flag_for_every_command() {
    let d = fresh_dir("quiet");
    for args in [
        vec!["reconstruct", "--rgb", "0.2,0.3,0.1", "--quiet"],
        vec!["envelope", "--rgb", "0.2,0.3,0.1", "--quiet"],
        vec!["curves", "--quiet"],
    ] {
        let o = metamer(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(o.stderr.is_empty(), "{args:?}: {}", stderr(&o));
    }
    let out = d.join("report");
    let o = metamer(&[
        "report",
        "--out",
        s(&out),
        "--methods",
        "paper",
        "--suite",
        "stress",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("stress suite:"),
        "no progress line: {}",
        stderr(&o)
    );
    assert!(out.join("stress.md").exists());
}

#[test]
fn a_semicolon_file_and_a_folder_where_a_csv_belongs_are_named_as_such() {
    let curves = tmp(
        "semicolons.csv",
        "wavelength;r;g;b\n400;0.1;0.2;0.3\n500;0.2;0.3;0.4\n",
    );
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0.1,0.2,0.3",
        "--response",
        s(&curves),
    ]);
    assert_one_line_error(&o, "separated by semicolons");
    let colours = tmp("semicolon_rows.csv", "r;g;b\n0.1;0.2;0.3\n");
    let o = metamer(&["reconstruct", "--rgb-file", s(&colours)]);
    assert_one_line_error(&o, "separated by semicolons");
    let d = fresh_dir("folder-response");
    for flag in ["--response", "--basis"] {
        let folder = d.join("curves.csv");
        std::fs::create_dir_all(&folder).unwrap();
        let o = metamer(&["reconstruct", "--rgb", "0.1,0.2,0.3", flag, s(&folder)]);
        assert_one_line_error(&o, "is a folder");
    }
    let o = metamer(&["reconstruct", "--rgb", "0.1,0.2,0.3", "--response", s(&d)]);
    assert_one_line_error(
        &o,
        "is a folder; response curves are read from one CSV file",
    );
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        "0.1,0.2,0.3",
        "--mode",
        &format!("reflectance:{}", s(&d)),
    ]);
    assert_one_line_error(&o, "is a folder; an illuminant");
}

#[test]
fn a_batch_on_the_0_to_100_scale_is_named_as_such() {
    // The ColorChecker's XYZ × 100 under box:0,1: every row infeasible, and the note says why.
    let patches = metamer::core::spectra::builtin::reflectances("colorchecker").unwrap();
    let setup = metamer::core::solve::Settings {
        response: "cie1931-xyz".into(),
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into()],
        ..Default::default()
    }
    .prepare()
    .unwrap();
    let on_grid = patches.on_grid(&setup.settings.grid);
    let rows: Vec<String> = on_grid
        .values
        .iter()
        .map(|patch| {
            let xyz = setup.space.target_of(patch).0;
            format!("{},{},{}", 100.0 * xyz[0], 100.0 * xyz[1], 100.0 * xyz[2])
        })
        .collect();
    let input = tmp("xyz100.csv", &(rows.join("\n") + "\n"));
    let args = [
        "reconstruct",
        "--rgb-file",
        s(&input),
        "--response",
        "cie1931-xyz",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
    ];
    let o = metamer(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("look like the 0–100 scale"),
        "{}",
        stderr(&o)
    );
    assert!(json_lines(&stdout(&o))
        .iter()
        .all(|l| l["status"] == "infeasible"));
    let fine: Vec<String> = rows
        .iter()
        .map(|r| {
            r.split(',')
                .map(|v| (v.parse::<f64>().unwrap() / 100.0).to_string())
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    let input = tmp("xyz1.csv", &(fine.join("\n") + "\n"));
    let mut args = args;
    args[2] = s(&input);
    let o = metamer(&args);
    assert!(
        o.status.success() && !stderr(&o).contains("0–100"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_folder_that_shares_a_built_in_name_changes_nothing() {
    // Folders called `srgb` and `d65` where the command runs: the built-ins are still read.
    let d = fresh_dir("builtin-folders");
    for name in ["srgb", "d65", "cie1931-xyz"] {
        std::fs::create_dir_all(d.join(name)).unwrap();
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_metamer"))
        .current_dir(&d)
        .args([
            "reconstruct",
            "--rgb",
            "0.2,0.3,0.1",
            "--mode",
            "reflectance:d65",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json_lines(&stdout(&o))[0]["status"], "converged");
    // A folder that names no built-in is still named as a folder.
    std::fs::create_dir_all(d.join("mine")).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_metamer"))
        .current_dir(&d)
        .args(["reconstruct", "--rgb", "0.2,0.3,0.1", "--response", "mine"])
        .output()
        .unwrap();
    assert_one_line_error(&o, "mine is a folder");
}
