//! What the commands write: standard output in one piece, spectra as CSV, report files whole.

use metamer::core::error::Error;
use metamer::core::spectra::grid::WavelengthGrid;
use std::io::Write;

pub(super) fn write_stdout(text: &str) -> Result<(), Error> {
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(|e| Error::BadArgument(format!("cannot write the output: {e}")))
}

/// `wavelength_nm` then one column per solution.
pub(super) fn spectra_csv(spectra: &[&[f64]], grid: &WavelengthGrid) -> String {
    let mut out = String::from("wavelength_nm");
    for i in 0..spectra.len() {
        if spectra.len() == 1 {
            out.push_str(",value");
        } else {
            out.push_str(&format!(",row{}", i + 1));
        }
    }
    out.push('\n');
    for (i, nm) in grid.wavelengths_nm().into_iter().enumerate() {
        out.push_str(&nm.to_string());
        for s in spectra {
            out.push(',');
            out.push_str(&s[i].to_string());
        }
        out.push('\n');
    }
    out
}

/// Writes `text` to `dir/name` whole or not at all (through [`metamer::core::partial_file`]).
pub(super) fn write_whole(dir: &std::path::Path, name: &str, text: &str) -> Result<(), Error> {
    metamer::core::partial_file::write_bytes(&dir.join(name), text.as_bytes())
}
