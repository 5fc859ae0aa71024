//! NumPy arrays of colours (`reconstruct --rgb-file X.npy`): any bytes end in rows or an error,
//! never a panic (nor an allocation the header's shape asks for but the file cannot fill); each
//! accepted array is rows of one common, non-zero length.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::core::spectra::colour_npy::colour_array;

fuzz_target!(|data: &[u8]| {
    if let Ok(rows) = colour_array(data) {
        assert!(!rows.is_empty() && !rows[0].is_empty());
        assert!(rows.iter().all(|r| r.len() == rows[0].len()));
    }
});
