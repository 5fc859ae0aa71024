//! Curve CSVs (`--response`, `--basis`, `--mode reflectance:FILE` and the explorer's CSV fields):
//! any bytes end in a curve set or an error, never a panic; what is accepted is sane.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::core::spectra::csv_curves::parse_csv;

fuzz_target!(|data: &[u8]| {
    // The loader reads the file as UTF-8 text and refuses anything else before parsing.
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(set) = parse_csv("fuzz.csv", text) {
        assert!(set.columns.iter().flatten().all(|v| v.is_finite()));
        assert!(set.wavelengths_nm.windows(2).all(|w| w[0] < w[1]));
        assert!(set
            .columns
            .iter()
            .all(|c| c.len() == set.wavelengths_nm.len()));
    }
});
