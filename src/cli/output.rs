//! What the commands write: standard output in one piece, spectra as CSV, report files whole.

use metamer::core::error::Error;
use metamer::core::spectra::WavelengthGrid;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// `--quiet`, given to any command: set once, before the command runs.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Records `--quiet` for the command about to run.
pub(super) fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// True when `--quiet` was given: no progress and no notes on stderr.
pub(super) fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

pub(super) fn write_stdout(text: &str) -> Result<(), Error> {
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(|e| Error::BadArgument(format!("cannot write the output: {e}")))
}

/// `wavelength_nm` then one column per solution (`value` for one, `row1`, `row2`, … for several).
pub(super) fn spectra_csv(spectra: &[&[f64]], grid: &WavelengthGrid) -> String {
    let names: Vec<String> = match spectra.len() {
        1 => vec!["value".into()],
        n => (1..=n).map(|i| format!("row{i}")).collect(),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    w.write_record(std::iter::once("wavelength_nm".to_string()).chain(names))
        .expect("in-memory CSV");
    for (i, nm) in grid.wavelengths_nm().into_iter().enumerate() {
        let row = std::iter::once(nm.to_string()).chain(spectra.iter().map(|s| s[i].to_string()));
        w.write_record(row).expect("in-memory CSV");
    }
    csv_text(w)
}

/// The text of an in-memory CSV writer.
pub(super) fn csv_text(w: csv::Writer<Vec<u8>>) -> String {
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("UTF-8 cells")
}

/// Writes `text` to `dir/name` whole or not at all (through [`metamer::core::partial_file`]).
pub(super) fn write_whole(dir: &std::path::Path, name: &str, text: &str) -> Result<(), Error> {
    metamer::core::partial_file::write_bytes(&dir.join(name), text.as_bytes())
}
