//! ENVI spectral cubes (`metamer evaluate --image X.hdr`, the explorer): the input is a header's
//! text, a NUL byte, then the data file's bytes. Any input ends in a cube or an error, never a
//! panic, a hang or an allocation beyond the data given.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::core::image::spectral_cube::SpectralCube;

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let Ok(header) = std::str::from_utf8(&data[..split]) else {
        return;
    };
    let raw = data.get(split + 1..).unwrap_or(&[]);
    if let Ok(cube) = SpectralCube::envi_from_bytes(header, raw) {
        assert_eq!(cube.values.len(), cube.pixels() * cube.bands());
        assert!(cube.wavelengths_nm.windows(2).all(|w| w[0] < w[1]));
    }
});
