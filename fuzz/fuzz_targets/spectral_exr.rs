//! Spectral OpenEXR files in the layout of Fichet et al. 2021 (`metamer evaluate --image X.exr`,
//! the explorer): any bytes end in a cube or an error, never a panic, a hang or an allocation
//! that the file's size cannot explain.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::core::image::spectral_cube::SpectralCube;

fuzz_target!(|data: &[u8]| {
    if let Ok(cube) = SpectralCube::exr_from_bytes("fuzz.exr", data) {
        assert_eq!(cube.values.len(), cube.pixels() * cube.bands());
        assert!(cube.bands() > 0 && cube.wavelengths_nm.windows(2).all(|w| w[0] < w[1]));
    }
});
