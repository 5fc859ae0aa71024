//! Folders of single-band images (the CAVE layout): the input is split into a file name and the
//! bytes of two band images, written into a fresh folder and read back, with the wavelengths
//! from the names and given. Any input ends in a cube or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::core::image::spectral_cube::{bands::band_number, SpectralCube};

fuzz_target!(|data: &[u8]| {
    let mut parts = data.splitn(3, |&b| b == 0);
    let (Some(name), Some(a), Some(b)) = (parts.next(), parts.next(), parts.next()) else {
        return;
    };
    let name = String::from_utf8_lossy(name);
    let _ = band_number(std::path::Path::new(&*name));
    let dir = std::env::temp_dir().join(format!("metamer-fuzz-bands-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let _ = std::fs::write(dir.join("x_500.png"), a);
    let _ = std::fs::write(dir.join("x_600.png"), b);
    for given in [None, Some(&[510.0, 610.0][..])] {
        if let Ok(cube) = SpectralCube::read_band_folder(&dir, given) {
            assert_eq!(cube.values.len(), cube.pixels() * 2);
        }
    }
});
