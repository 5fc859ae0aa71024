//! Files of colours, one per row: the text of `reconstruct --rgb-file`.
//!
//! The format is the plain one a spreadsheet or numpy writes: one colour per line, its numbers
//! separated by commas (`0.2,0.3,0.4`), spaces around a number ignored; an optional header line
//! of names (every cell starts with a letter, e.g. `r,g,b`); blank lines and lines starting with
//! `#` skipped; a UTF-8 byte-order mark at the start ignored. Rows may differ in length here: how
//! many numbers a colour needs depends on the response set, and the caller checks that. Every
//! problem names its line (1-based, counting every line of the file).

use crate::core::error::{Error, Result};

/// One colour row of a file: where it was and its numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourRow {
    /// The row's line in the file (1-based).
    pub line: usize,
    /// The row's numbers, in order (any finite or non-finite `f64` spelling Rust reads; the
    /// caller decides what a target may hold).
    pub values: Vec<f64>,
}

/// The numbers of one row's cells; `at` (e.g. `line 4: `) starts any error.
pub fn numbers<'a>(cells: impl IntoIterator<Item = &'a str>, at: &str) -> Result<Vec<f64>> {
    cells
        .into_iter()
        .map(|cell| {
            let cell = cell.trim();
            cell.parse::<f64>().map_err(|_| {
                // (A semicolon inside a cell: the file's columns are separated by semicolons.)
                let why = if cell.contains(';') {
                    ": the columns look separated by semicolons; Metamer reads comma-separated \
                     values with a point as the decimal mark"
                } else {
                    ""
                };
                Error::BadArgument(format!("{at}`{cell}` is not a number{why}"))
            })
        })
        .collect()
}

/// Every colour row of `text` (format in the module doc). A file with no colour row is refused.
pub fn colour_rows(text: &str) -> Result<Vec<ColourRow>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rows = Vec::new();
    // Line by line, so that every line counts (the csv reader's own count skips blank and
    // comment lines); each line's cells are split by the csv reader (quotes, spaces).
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let record = csv::ReaderBuilder::new()
            .has_headers(false)
            .trim(csv::Trim::All)
            .from_reader(raw.as_bytes())
            .records()
            .next()
            .transpose()
            .map_err(|e| Error::BadArgument(format!("line {line}: {e}")))?;
        let Some(record) = record else { continue };
        let cells: Vec<&str> = record.iter().collect();
        if cells.iter().all(|c| c.is_empty()) {
            continue;
        }
        let is_header = line == 1
            && cells
                .iter()
                .all(|c| c.chars().next().is_some_and(char::is_alphabetic));
        if is_header {
            continue;
        }
        let values = numbers(cells, &format!("line {line}: "))?;
        rows.push(ColourRow { line, values });
    }
    if rows.is_empty() {
        return Err(Error::BadArgument("no target rows".into()));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_keep_their_lines_and_skip_headers_comments_and_blanks() {
        let text = "\u{feff}r,g,b\n0.1, 0.2 ,0.3\n\n# a comment\n1,2\n";
        let rows = colour_rows(text).unwrap();
        assert_eq!(
            rows,
            vec![
                ColourRow {
                    line: 2,
                    values: vec![0.1, 0.2, 0.3]
                },
                ColourRow {
                    line: 5,
                    values: vec![1.0, 2.0]
                },
            ]
        );
    }

    #[test]
    fn a_bad_cell_names_its_line_and_an_empty_file_is_refused() {
        let e = colour_rows("0.1,0.2,0.3\n0.1,x,0.3\n").unwrap_err();
        assert_eq!(e.to_string(), "line 2: `x` is not a number");
        // A header is only a header on line 1.
        let e = colour_rows("0.1,0.2,0.3\nr,g,b\n").unwrap_err();
        assert_eq!(e.to_string(), "line 2: `r` is not a number");
        for empty in ["", "r,g,b\n", "# nothing\n\n"] {
            let e = colour_rows(empty).unwrap_err();
            assert_eq!(e.to_string(), "no target rows", "{empty:?}");
        }
    }
}
