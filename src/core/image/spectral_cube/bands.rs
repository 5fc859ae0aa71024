//! The band-folder reader of [`SpectralCube`]: a folder of single-band images, one per
//! wavelength, the layout of the CAVE multispectral database (`balloons_ms_01.png` …
//! `balloons_ms_31.png`, 16-bit greyscale PNGs, 400–700 nm every 10 nm) and of many lab captures
//! (`scene_400.png` … `scene_700.png`).
//!
//! A band image is a PNG, TIFF or EXR whose name ends in a number, optionally followed by `nm`
//! (`x_550.png`, `x_550nm.tif`, `x_01.png`); the bands are ordered by that number. Their
//! wavelengths are either given (one per band file, increasing) or read from the numbers, which
//! must then all be at least [`MIN_NAMED_NM`] nm; numbers below that are band indices (CAVE's 1–31)
//! and the error says to give the wavelengths. Files of other names in the folder are left out and
//! counted in a note.
//!
//! Values: 8-bit codes / 255, 16-bit codes / 65535 (CAVE's reflectances), float samples as they
//! are; a colour band image is read by its luma (and a note says so). Every band must have the
//! first band's size. The images are decoded one at a time into the cube's array.

use super::{check_increasing, check_size, SpectralCube, SpectrumKind};
use crate::core::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Numbers in band file names below this are band indices, not wavelengths in nm.
pub const MIN_NAMED_NM: f64 = 100.0;

/// The number a band file's name ends in (`x_550.png` → 550, `x_550nm.tif` → 550), if it is a
/// band image (PNG, TIFF or EXR).
pub fn band_number(path: &Path) -> Option<f64> {
    let extension = path.extension()?.to_string_lossy().to_ascii_lowercase();
    if !["png", "tif", "tiff", "exr"].contains(&extension.as_str()) {
        return None;
    }
    let stem = path.file_stem()?.to_string_lossy().to_string();
    let stem = stem.strip_suffix("nm").unwrap_or(&stem);
    // (After the last character that is not a digit or a dot, whatever its width in UTF-8: the
    // fuzz target `band_folder` found a name ending in a 3-byte character.)
    let start = stem
        .char_indices()
        .rfind(|(_, c)| !(c.is_ascii_digit() || *c == '.'))
        .map_or(0, |(i, c)| i + c.len_utf8());
    stem[start..]
        .trim_matches('.')
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
}

impl SpectralCube {
    /// Reads a folder of band images (module doc), with the bands' wavelengths `given` or read
    /// from the file names.
    pub fn read_band_folder(dir: &Path, given: Option<&[f64]>) -> Result<Self> {
        let shown = dir.display().to_string();
        let bad = |why: String| Error::BadArgument(format!("{shown}: {why}"));
        let entries = std::fs::read_dir(dir).map_err(|e| Error::read(dir, e))?;
        let mut files: Vec<(f64, PathBuf)> = Vec::new();
        let mut skipped = 0usize;
        for entry in entries {
            let path = entry.map_err(|e| Error::read(dir, e))?.path();
            match band_number(&path).filter(|_| path.is_file()) {
                Some(n) => files.push((n, path)),
                None => skipped += 1,
            }
        }
        if files.is_empty() {
            return Err(bad(
                "no band images (PNG, TIFF or EXR files whose names end in a number, e.g. \
                 scene_400.png)"
                    .into(),
            ));
        }
        files.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = files.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(bad(format!(
                "two band images carry the number {}: {} and {}",
                w[0].0,
                w[0].1.display(),
                w[1].1.display()
            )));
        }
        let wavelengths_nm: Vec<f64> = match given {
            Some(nm) if nm.len() != files.len() => {
                return Err(bad(format!(
                    "{} wavelengths given for {} band images",
                    nm.len(),
                    files.len()
                )))
            }
            Some(nm) => nm.to_vec(),
            None if files.iter().any(|f| f.0 < MIN_NAMED_NM) => {
                return Err(bad(format!(
                    "the names number the bands ({}–{}) rather than give their wavelengths; \
                     give the wavelengths (for CAVE's 31 bands: 400 to 700 nm every 10 nm)",
                    files[0].0,
                    files[files.len() - 1].0
                )))
            }
            None => files.iter().map(|f| f.0).collect(),
        };
        if let Some(v) = wavelengths_nm
            .iter()
            .find(|v| !(v.is_finite() && **v > 0.0))
        {
            return Err(bad(format!("wavelength {v} is not a positive number")));
        }
        check_increasing(&shown, &wavelengths_nm)?;
        let n_bands = files.len();
        let mut notes = Vec::new();
        if skipped > 0 {
            notes.push(format!(
                "{shown}: {skipped} other file(s) left out (not band images named …_<number>)"
            ));
        }
        let mut values: Vec<f32> = Vec::new();
        let (mut width, mut height) = (0, 0);
        let mut colour_bands = 0usize;
        for (b, (_, path)) in files.iter().enumerate() {
            let image = image::ImageReader::open(path)
                .map_err(|e| Error::read(path, e))?
                .with_guessed_format()
                .map_err(|e| Error::read(path, e))?
                .decode()
                .map_err(|e| Error::BadArgument(format!("{}: {e}", path.display())))?;
            if b == 0 {
                (width, height) = (image.width() as usize, image.height() as usize);
                values = vec![0.0; check_size(&shown, width, height, n_bands)?];
            } else if (image.width() as usize, image.height() as usize) != (width, height) {
                return Err(Error::BadArgument(format!(
                    "{}: {} × {} pixels, but the first band ({}) is {width} × {height}",
                    path.display(),
                    image.width(),
                    image.height(),
                    files[0].1.display()
                )));
            }
            if image.color().has_color() {
                colour_bands += 1;
            }
            // to_luma32f: codes / (2^bits − 1), floats as they are, colour by its luma.
            let band = image.to_luma32f();
            for (i, v) in band.as_raw().iter().enumerate() {
                values[i * n_bands + b] = *v;
            }
        }
        if colour_bands > 0 {
            notes.push(format!(
                "{shown}: {colour_bands} band image(s) are in colour; read by their luma"
            ));
        }
        Ok(SpectralCube {
            width,
            height,
            wavelengths_nm,
            values,
            kind: SpectrumKind::Reflectance,
            notes,
        })
    }
}
