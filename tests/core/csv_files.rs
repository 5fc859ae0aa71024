//! Every kind of bad curve file gets its own clear error naming the file, the line and the reason.

use metamer::core::error::CsvProblem;
use metamer::core::spectra::csv_curves::{load_csv_path, parse_csv};
use metamer::core::spectra::WavelengthGrid;

fn problem(text: &str) -> (Option<u64>, CsvProblem, String) {
    let e = parse_csv("bad.csv", text).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("bad.csv"), "{msg}");
    (e.line, e.problem, msg)
}

#[test]
fn a_good_file_loads_and_resamples() {
    let set = parse_csv("ok.csv", "wavelength_nm,a,b\n400,1,0\n410, 3 ,1\n420,5,2\n").unwrap();
    assert_eq!(set.labels, ["a", "b"]);
    assert_eq!(set.wavelengths_nm, [400.0, 410.0, 420.0]);
    let on = set.on_grid(&WavelengthGrid::new(395.0, 5.0, 7).unwrap());
    assert!(on.resampled);
    assert_eq!(on.values[0], [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 0.0]);
}

#[test]
fn empty_file() {
    assert_eq!(problem("").1, CsvProblem::Empty);
    assert_eq!(problem("\n  \n").1, CsvProblem::Empty);
}

#[test]
fn header_without_curves() {
    let (line, p, _) = problem("wavelength_nm\n400\n410\n");
    assert_eq!((line, p), (Some(1), CsvProblem::NoCurveColumns));
}

#[test]
fn too_few_rows() {
    let (_, p, msg) = problem("nm,a\n400,1\n");
    assert_eq!(p, CsvProblem::TooFewRows { rows: 1 });
    assert!(msg.contains("too few rows"));
    assert_eq!(problem("nm,a\n").1, CsvProblem::TooFewRows { rows: 0 });
}

#[test]
fn ragged_row() {
    let (line, p, msg) = problem("nm,a,b\n400,1,2\n410,1\n");
    assert_eq!(line, Some(3));
    assert_eq!(
        p,
        CsvProblem::Ragged {
            expected: 3,
            found: 2
        }
    );
    assert!(msg.contains("line 3"), "{msg}");
}

#[test]
fn non_numeric_cell() {
    let (line, p, msg) = problem("nm,a\n400,1\n410,abc\n");
    assert_eq!(line, Some(3));
    assert!(
        matches!(p, CsvProblem::NonNumeric { ref column, ref cell } if column == "a" && cell == "abc")
    );
    assert!(msg.contains("`abc` is not a number"), "{msg}");
    // An empty curve cell is not a number either.
    assert!(matches!(
        problem("nm,a\n400,\n410,1\n").1,
        CsvProblem::NonNumeric { .. }
    ));
}

#[test]
fn nan_and_inf_cells() {
    let (line, p, _) = problem("nm,a\n400,1\n410,NaN\n");
    assert_eq!(line, Some(3));
    assert!(matches!(p, CsvProblem::NotFinite { .. }));
    assert!(matches!(
        problem("nm,a\n400,inf\n410,1\n").1,
        CsvProblem::NotFinite { .. }
    ));
    assert!(matches!(
        problem("nm,a\nnan,1\n410,1\n").1,
        CsvProblem::NotFinite { .. }
    ));
}

#[test]
fn missing_wavelength() {
    let (line, p, _) = problem("nm,a\n400,1\n,2\n");
    assert_eq!((line, p), (Some(3), CsvProblem::MissingWavelength));
}

#[test]
fn unsorted_wavelengths() {
    let (line, p, msg) = problem("nm,a\n400,1\n420,2\n410,3\n");
    assert_eq!(line, Some(4));
    assert_eq!(
        p,
        CsvProblem::Unsorted {
            previous_nm: 420.0,
            this_nm: 410.0
        }
    );
    assert!(msg.contains("not increasing"), "{msg}");
}

#[test]
fn duplicate_wavelengths() {
    let (line, p, _) = problem("nm,a\n400,1\n400,2\n");
    assert_eq!(
        (line, p),
        (
            Some(3),
            CsvProblem::Duplicate {
                wavelength_nm: 400.0
            }
        )
    );
}

#[test]
fn unreadable_file() {
    let e = load_csv_path(std::path::Path::new("/nonexistent/curves.csv")).unwrap_err();
    assert!(matches!(e.problem, CsvProblem::Io(_)));
    assert!(e
        .to_string()
        .starts_with("/nonexistent/curves.csv: cannot read"));
}

#[test]
fn binary_file_is_malformed_not_a_panic() {
    let dir = std::env::temp_dir().join(format!("metamer-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("binary.csv");
    std::fs::write(&path, [0xff, 0xfe, 0x00, 0x41, 0x2c, 0x0a]).unwrap();
    let e = load_csv_path(&path).unwrap_err();
    assert!(matches!(e.problem, CsvProblem::Malformed(_)), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
