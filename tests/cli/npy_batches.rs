//! Batches as NumPy files: `reconstruct --rgb-file X.npy` and `--out Y.npz | Y.npy | Y.csv |
//! Y.jsonl`, checked against the JSON lines of the same colours read from CSV, and against numpy
//! itself where it is installed.

use super::common::{assert_one_line_error, metamer, stderr, stdout, tmp};
use serde_json::Value;
use std::io::Read;
use std::path::{Path, PathBuf};

/// A `.npy` file written by hand from the format's definition (numpy.lib.format, version 1.0):
/// the magic `\x93NUMPY`, version 1.0, the header's length as u16 little-endian, the header (a
/// Python dict literal) padded with spaces and ended by a newline so that the data starts at a
/// multiple of 64 bytes, then the data.
pub(super) fn npy(descr: &str, fortran: bool, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let fortran = if fortran { "True" } else { "False" };
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': {fortran}, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

pub(super) fn f64_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

pub(super) fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let path = tmp(name, "");
    std::fs::write(&path, bytes).unwrap();
    path
}

pub(super) fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Colours that take each path: ordinary, black, bright, and one below zero in a channel (out of
/// reach of S ≥ 0: infeasible, with the nearest reachable colour and its distance).
const COLOURS: [[f64; 3]; 5] = [
    [0.2, 0.4, 0.1],
    [0.0, 0.0, 0.0],
    [0.9, 0.8, 0.7],
    [0.3, -0.5, 0.2],
    [0.05, 0.1, 0.6],
];

fn colours_csv(name: &str) -> PathBuf {
    let rows: Vec<String> = COLOURS
        .iter()
        .map(|c| format!("{},{},{}", c[0], c[1], c[2]))
        .collect();
    tmp(name, &(rows.join("\n") + "\n"))
}

fn colours_npy(name: &str) -> PathBuf {
    write(
        name,
        &npy(
            "<f8",
            false,
            &[COLOURS.len(), 3],
            &f64_bytes(&COLOURS.concat()),
        ),
    )
}

/// The JSON lines `metamer` prints for `args`.
fn json_lines(args: &[&str]) -> Vec<Value> {
    let o = metamer(args);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// One array of an `.npz`: its shape and its `.npy` reader.
fn npz_entry(path: &Path, name: &str) -> npyz::NpyFile<std::io::Cursor<Vec<u8>>> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut entry = zip
        .by_name(&format!("{name}.npy"))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).unwrap();
    npyz::NpyFile::new(std::io::Cursor::new(bytes)).unwrap()
}

fn npz_f64(path: &Path, name: &str) -> (Vec<u64>, Vec<f64>) {
    let a = npz_entry(path, name);
    (a.shape().to_vec(), a.into_vec::<f64>().unwrap())
}

fn npz_text(path: &Path, name: &str) -> Vec<String> {
    npz_entry(path, name).into_vec::<String>().unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Equal as numbers, NaN equal to NaN (the npz's "not decided" beside `reachability_decided`).
fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// Every field of the JSON record is in the `.npz`, row by row and bit for bit, from the same
/// colours given as `.npy` instead of CSV.
#[test]
fn an_npz_holds_every_field_of_the_json_records() {
    let lines = json_lines(&["reconstruct", "--rgb-file", s(&colours_csv("b.csv"))]);
    let out = tmp("b.npz", "");
    let o = metamer(&[
        "reconstruct",
        "--rgb-file",
        s(&colours_npy("b.npy")),
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "the results go to the file");
    let n = COLOURS.len() as u64;
    let (shape, wavelengths) = npz_f64(&out, "wavelengths_nm");
    assert_eq!(shape, [81]);
    assert_eq!(wavelengths, numbers(&lines[0]["wavelengths_nm"]));
    for (field, width) in [("values", 81), ("target", 3), ("achieved", 3)] {
        let (shape, data) = npz_f64(&out, field);
        assert_eq!(shape, [n, width], "{field}");
        for (i, line) in lines.iter().enumerate() {
            let row = &data[i * width as usize..(i + 1) * width as usize];
            assert_eq!(row, numbers(&line[field]), "{field} of row {i}");
        }
    }
    for field in ["residual", "relative_residual", "de2000"] {
        let (shape, data) = npz_f64(&out, field);
        assert_eq!(shape, [n], "{field}");
        let want: Vec<f64> = lines.iter().map(|l| l[field].as_f64().unwrap()).collect();
        assert_eq!(data, want, "{field}");
    }
    let steps = npz_entry(&out, "steps").into_vec::<i64>().unwrap();
    let want: Vec<i64> = lines.iter().map(|l| l["steps"].as_i64().unwrap()).collect();
    assert_eq!(steps, want);
    for field in ["status", "spectrum_from"] {
        let want: Vec<String> = lines
            .iter()
            .map(|l| l[field].as_str().unwrap().to_string())
            .collect();
        assert_eq!(npz_text(&out, field), want, "{field}");
    }
    assert_eq!(npz_text(&out, "status")[3], "infeasible");
    // Reachability: decided where the record has it, its numbers there and NaN elsewhere.
    let decided = npz_entry(&out, "reachability_decided")
        .into_vec::<bool>()
        .unwrap();
    let (shape, nearest) = npz_f64(&out, "nearest_reachable");
    assert_eq!(shape, [n, 3]);
    let (_, distance) = npz_f64(&out, "distance_to_reachable");
    let (_, bound) = npz_f64(&out, "distance_lower_bound");
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(
            decided[i],
            !line["distance_to_reachable"].is_null(),
            "row {i}"
        );
        let or_nan = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
        assert!(
            same(distance[i], or_nan(&line["distance_to_reachable"])),
            "row {i}"
        );
        assert!(
            same(bound[i], or_nan(&line["distance_lower_bound"])),
            "row {i}"
        );
        let want = match &line["nearest_reachable"] {
            Value::Null => vec![f64::NAN; 3],
            v => numbers(v),
        };
        for (a, b) in nearest[i * 3..i * 3 + 3].iter().zip(&want) {
            assert!(same(*a, *b), "row {i}: {a} vs {b}");
        }
    }
    assert!(decided[3], "the infeasible row's reachability was decided");
    assert!(distance[3] > 0.0);
    let (_, elapsed) = npz_f64(&out, "elapsed_s");
    assert!(elapsed.iter().all(|t| t.is_finite() && *t >= 0.0));
    let notes = npz_text(&out, "notes");
    for (i, line) in lines.iter().enumerate() {
        let want: Vec<&str> = line["notes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(notes[i], want.join("\n"), "row {i}");
    }
    let settings = npz_entry(&out, "settings");
    assert!(settings.shape().is_empty(), "settings is a scalar");
    let settings: Value = serde_json::from_str(&settings.into_vec::<String>().unwrap()[0]).unwrap();
    assert_eq!(settings, lines[0]["settings"]);
}

/// float32 (widened exactly), Fortran order and a single colour of shape (3,) are the same
/// colours as float64 in C order.
#[test]
fn float32_fortran_order_and_one_colour_read_the_same_targets() {
    // Binary fractions, exact in float32.
    let rows = [[0.25f32, 0.5, 0.125], [0.75, 0.0625, 0.5]];
    let targets = |path: &Path| -> Vec<Value> {
        json_lines(&["reconstruct", "--rgb-file", s(path)])
            .into_iter()
            .map(|l| l["target"].clone())
            .collect()
    };
    let c64: Vec<f64> = rows.concat().iter().map(|&v| v as f64).collect();
    let base = targets(&write(
        "c64.npy",
        &npy("<f8", false, &[2, 3], &f64_bytes(&c64)),
    ));
    assert_eq!(base[1], serde_json::json!([0.75, 0.0625, 0.5]));
    let f32_le: Vec<u8> = rows.concat().iter().flat_map(|v| v.to_le_bytes()).collect();
    assert_eq!(
        targets(&write("c32.npy", &npy("<f4", false, &[2, 3], &f32_le))),
        base
    );
    let f32_be: Vec<u8> = rows.concat().iter().flat_map(|v| v.to_be_bytes()).collect();
    assert_eq!(
        targets(&write("c32be.npy", &npy(">f4", false, &[2, 3], &f32_be))),
        base
    );
    // Column after column: r of both rows, then g, then b.
    let columns: Vec<f64> = (0..3).flat_map(|j| [c64[j], c64[3 + j]]).collect();
    let fortran = npy("<f8", true, &[2, 3], &f64_bytes(&columns));
    assert_eq!(targets(&write("cf.npy", &fortran)), base);
    let one = npy("<f8", false, &[3], &f64_bytes(&c64[3..]));
    assert_eq!(targets(&write("one.npy", &one)), base[1..]);
}

/// A `.npy` that holds no usable colours gets one line naming what is wrong, and no output file.
#[test]
fn bad_npy_files_get_one_line_and_write_nothing() {
    let rows = f64_bytes(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    let ints: Vec<u8> = [1i64, 2, 3].iter().flat_map(|v| v.to_le_bytes()).collect();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("ints.npy", npy("<i8", false, &[1, 3], &ints), "dtype '<i8'"),
        (
            "scalar.npy",
            npy("<f8", false, &[], &rows[..8]),
            "a scalar array",
        ),
        (
            "empty.npy",
            npy("<f8", false, &[0, 3], &[]),
            "holds no colour",
        ),
        ("short.npy", npy("<f8", false, &[4, 3], &rows), "cut short"),
        (
            "four.npy",
            npy("<f8", false, &[1, 4], &rows[..32]),
            "target components",
        ),
        (
            "text.npy",
            b"r,g,b\n0.1,0.2,0.3\n".to_vec(),
            "not a NumPy .npy array",
        ),
    ];
    for (name, bytes, needle) in cases {
        let input = write(name, &bytes);
        let out = input.with_extension("out.npz");
        let _ = std::fs::remove_file(&out);
        let o = metamer(&["reconstruct", "--rgb-file", s(&input), "--out", s(&out)]);
        assert_one_line_error(&o, needle);
        assert!(
            stderr(&o).contains(name),
            "the file is named: {}",
            stderr(&o)
        );
        assert!(!out.exists(), "{name}: nothing written");
    }
}

/// `--out` writes the format its extension names, the same results as standard output; a name
/// with no format, or `--format` beside it, is refused before any work; a failed batch leaves an
/// earlier file as it was.
#[test]
fn out_writes_the_format_its_extension_names() {
    let input = colours_csv("o.csv");
    let lines = json_lines(&["reconstruct", "--rgb-file", s(&input)]);
    let npy_out = tmp("o.npy", "");
    let o = metamer(&["reconstruct", "--rgb-file", s(&input), "--out", s(&npy_out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&npy_out).unwrap();
    let spectra = npyz::NpyFile::new(&bytes[..]).unwrap();
    assert_eq!(spectra.shape(), [COLOURS.len() as u64, 81]);
    let spectra = spectra.into_vec::<f64>().unwrap();
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(
            spectra[i * 81..(i + 1) * 81],
            numbers(&line["values"])[..],
            "row {i}"
        );
    }
    for (extension, format) in [("csv", "csv"), ("jsonl", "json"), ("json", "json")] {
        let out = tmp(&format!("out.{extension}"), "");
        let o = metamer(&["reconstruct", "--rgb-file", s(&input), "--out", s(&out)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let printed = metamer(&["reconstruct", "--rgb-file", s(&input), "--format", format]);
        let drop_elapsed = |text: &str| -> String {
            text.lines()
                .map(|l| match serde_json::from_str::<Value>(l) {
                    Ok(mut v) if v.is_object() => {
                        v["elapsed_s"] = Value::Null;
                        v.to_string()
                    }
                    _ => l.to_string(),
                })
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(
            drop_elapsed(&std::fs::read_to_string(&out).unwrap()),
            drop_elapsed(&stdout(&printed)),
            ".{extension}"
        );
    }
    assert_one_line_error(
        &metamer(&[
            "reconstruct",
            "--rgb-file",
            s(&input),
            "--out",
            "/tmp/x.txt",
        ]),
        ".npz",
    );
    let o = metamer(&[
        "reconstruct",
        "--rgb-file",
        s(&input),
        "--out",
        s(&npy_out),
        "--format",
        "csv",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--format"), "{}", stderr(&o));
    // A batch that fails (a bad row) leaves the earlier file untouched.
    let before = std::fs::read(&npy_out).unwrap();
    let bad = tmp("bad-row.csv", "0.1,0.2,0.3\n0.1,x,0.3\n");
    let o = metamer(&["reconstruct", "--rgb-file", s(&bad), "--out", s(&npy_out)]);
    assert_one_line_error(&o, "line 2");
    assert_eq!(std::fs::read(&npy_out).unwrap(), before);
    let o = metamer(&[
        "reconstruct",
        "--rgb-file",
        s(&input),
        "--out",
        "/no/such/dir/o.npz",
    ]);
    assert_one_line_error(&o, "/no/such/dir/o.npz");
}

/// A reference method's batch as an `.npz`: its spectra and iterations as in its JSON lines.
#[test]
fn a_method_batch_as_npz() {
    let input = tmp("m.csv", "0.2,0.4,0.1\n0.5,0.5,0.5\n");
    let lines = json_lines(&[
        "reconstruct",
        "--method",
        "smits1999",
        "--rgb-file",
        s(&input),
    ]);
    let out = tmp("m.npz", "");
    let o = metamer(&[
        "reconstruct",
        "--method",
        "smits1999",
        "--rgb-file",
        s(&input),
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (shape, values) = npz_f64(&out, "values");
    assert_eq!(shape[0], 2);
    let l = shape[1] as usize;
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(values[i * l..(i + 1) * l], numbers(&line["values"])[..]);
    }
    let iterations = npz_entry(&out, "iterations").into_vec::<i64>().unwrap();
    let want: Vec<i64> = lines
        .iter()
        .map(|l| l["iterations"].as_i64().unwrap())
        .collect();
    assert_eq!(iterations, want);
    let converged = npz_entry(&out, "converged").into_vec::<bool>().unwrap();
    let want: Vec<bool> = lines
        .iter()
        .map(|l| l["converged"].as_bool().unwrap())
        .collect();
    assert_eq!(converged, want);
    assert_eq!(
        npz_text(&out, "method"),
        [lines[0]["method"].as_str().unwrap()]
    );
}

/// numpy itself loads the `.npz` and the `.npy` and finds the same numbers. `.ci/run` installs
/// numpy (with colour-science) and sets METAMER_REQUIRE_COLOUR=1, which makes a missing numpy a
/// failure rather than a skip.
#[test]
fn numpy_loads_what_we_write() {
    let have = std::process::Command::new("python3")
        .args(["-c", "import numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var("METAMER_REQUIRE_COLOUR").is_err(),
            "numpy is required here but missing"
        );
        eprintln!("skipped: python3 with numpy is not installed");
        return;
    }
    let lines = json_lines(&["reconstruct", "--rgb-file", s(&colours_csv("np.csv"))]);
    let out = tmp("np.npz", "");
    let o = metamer(&[
        "reconstruct",
        "--rgb-file",
        s(&colours_npy("np.npy")),
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let script = "import json, sys, numpy as np\n\
        z = np.load(sys.argv[1])\n\
        print(json.dumps({'values': z['values'].tolist(), 'status': z['status'].tolist(),\n\
            'steps': z['steps'].tolist(), 'dtypes': [str(z[k].dtype) for k in ('values', 'steps', 'status', 'reachability_decided')],\n\
            'settings': json.loads(z['settings'].item())}))";
    let o = std::process::Command::new("python3")
        .args(["-c", script, s(&out)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let seen: Value = serde_json::from_slice(&o.stdout).unwrap();
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(
            numbers(&seen["values"][i]),
            numbers(&line["values"]),
            "row {i}"
        );
        assert_eq!(seen["status"][i], line["status"]);
        assert_eq!(seen["steps"][i], line["steps"]);
    }
    assert_eq!(
        seen["dtypes"],
        serde_json::json!(["float64", "int64", "<U10", "bool"])
    );
    assert_eq!(seen["settings"], lines[0]["settings"]);
}
