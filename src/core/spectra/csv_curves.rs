//! Loading curve sets from CSV: a header row, a wavelength column in nm, one or more curve columns.
//!
//! Every problem in a file is reported once, as a [`CurveFileError`] naming the file, the 1-based
//! line (the header is line 1) and the reason. Nothing is returned from a file with any problem:
//! a half-read curve set would silently shift every result computed from it.

use crate::core::error::{CsvProblem, CurveFileError};
use crate::core::spectra::curve_set::CurveSet;
use std::path::Path;

/// Reads a curve set from the file at `path`; its name is the path.
pub fn load_csv_path(path: &Path) -> Result<CurveSet, CurveFileError> {
    let name = path.display().to_string();
    let text = std::fs::read(path).map_err(|e| CurveFileError {
        file: name.clone(),
        line: None,
        problem: CsvProblem::Io(e.to_string()),
    })?;
    let text = String::from_utf8(text).map_err(|_| CurveFileError {
        file: name.clone(),
        line: None,
        problem: CsvProblem::Malformed("the file is not UTF-8 text".into()),
    })?;
    parse_csv(&name, &text)
}

/// Parses CSV text into a curve set called `name`.
///
/// The first column holds strictly increasing, finite wavelengths in nm; every other column is a curve.
/// Cells may be padded with spaces. There must be at least two data rows.
pub fn parse_csv(name: &str, text: &str) -> Result<CurveSet, CurveFileError> {
    let fail = |line: Option<u64>, problem| CurveFileError {
        file: name.to_string(),
        line,
        problem,
    };
    // A spreadsheet's "CSV UTF-8" starts with a byte-order mark, which is no part of the header.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(fail(None, CsvProblem::Empty));
    }
    // A spreadsheet in a locale whose decimal mark is a comma saves "CSV" with semicolons: say so
    // rather than that the header has no curve column.
    let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    if first.contains(';') && !first.contains(',') {
        return Err(fail(
            Some(1),
            CsvProblem::Malformed(
                "the columns are separated by semicolons; Metamer reads comma-separated values \
                 with a point as the decimal mark (save the file as CSV with commas)"
                    .into(),
            ),
        ));
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| fail(Some(1), CsvProblem::Malformed(e.to_string())))?
        .clone();
    let labels: Vec<String> = header.iter().skip(1).map(str::to_string).collect();
    if labels.is_empty() {
        return Err(fail(Some(1), CsvProblem::NoCurveColumns));
    }
    let mut wavelengths: Vec<f64> = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); labels.len()];
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line());
            fail(line, CsvProblem::Malformed(e.to_string()))
        })?;
        let line = record.position().map(|p| p.line());
        if record.iter().all(|c| c.is_empty()) {
            continue; // a blank line (e.g. at the end of the file)
        }
        if record.len() != header.len() {
            return Err(fail(
                line,
                CsvProblem::Ragged {
                    expected: header.len(),
                    found: record.len(),
                },
            ));
        }
        let wl_cell = &record[0];
        if wl_cell.is_empty() {
            return Err(fail(line, CsvProblem::MissingWavelength));
        }
        let wl = number(&header[0], wl_cell).map_err(|p| fail(line, p))?;
        if let Some(&previous) = wavelengths.last() {
            if wl == previous {
                return Err(fail(line, CsvProblem::Duplicate { wavelength_nm: wl }));
            }
            if wl < previous {
                return Err(fail(
                    line,
                    CsvProblem::Unsorted {
                        previous_nm: previous,
                        this_nm: wl,
                    },
                ));
            }
        }
        wavelengths.push(wl);
        for (c, cell) in record.iter().skip(1).enumerate() {
            columns[c].push(number(&header[c + 1], cell).map_err(|p| fail(line, p))?);
        }
    }
    if wavelengths.len() < 2 {
        return Err(fail(
            None,
            CsvProblem::TooFewRows {
                rows: wavelengths.len(),
            },
        ));
    }
    Ok(CurveSet {
        name: name.to_string(),
        wavelengths_nm: wavelengths,
        labels,
        columns,
    })
}

/// A finite number from a cell, or the reason it is not one.
fn number(column: &str, cell: &str) -> Result<f64, CsvProblem> {
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(CsvProblem::NotFinite {
            column: column.to_string(),
            cell: cell.to_string(),
        }),
        Err(_) => Err(CsvProblem::NonNumeric {
            column: column.to_string(),
            cell: cell.to_string(),
        }),
    }
}
