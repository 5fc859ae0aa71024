//! Spectral images read as truth: a value per pixel per band, with the bands' wavelengths.
//!
//! One loader per format, each refusing what does not add up with what it found:
//!
//! | file | format |
//! |------|--------|
//! | [`envi`] | ENVI `.hdr` + raw data (BSQ, BIL, BIP; data types 1, 2, 4, 5, 12; either byte order) |
//! | [`exr`] | spectral OpenEXR in the layout of Fichet et al. 2021 (`S0.<λ>nm` emission, `T.<λ>nm` reflectance) |
//! | [`bands`] | a folder of single-band images, one per wavelength (the CAVE layout) |
//!
//! Every value is kept as f32, pixel after pixel with each pixel's bands together (the layout of
//! [`crate::core::export::cube_file::RowBlock`]): `value(x, y, b) = values[(y·W + x)·B + b]`.
//! Each loader writes into that array as it reads (a block of the file, a chunk of the EXR, one
//! band image), so reading holds the cube once, not twice. [`SpectralCube::open`] picks the loader
//! from the path: a folder, `.exr` or `.hdr`.

pub mod bands;
pub mod envi;
pub mod exr;
#[cfg(test)]
mod tests;

use crate::core::error::{Error, Result};
use std::path::Path;

/// How to read the spectra: emission (radiance-like, EXR channels `S0.<λ>nm`) or reflectance
/// (EXR channels `T.<λ>nm`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumKind {
    /// Light leaving the pixel, in the units of
    /// [`crate::core::export::cube_file::EXR_EMISSIVE_UNITS`].
    Emission,
    /// A reflectance factor, unitless.
    Reflectance,
}

impl SpectrumKind {
    /// The EXR channel prefix of Fichet et al. 2021: `S0` (unpolarised emission) or `T`.
    pub fn exr_prefix(self) -> &'static str {
        match self {
            SpectrumKind::Emission => "S0",
            SpectrumKind::Reflectance => "T",
        }
    }

    /// The word written in the ENVI header's `spectrum kind`, and in every output.
    pub fn name(self) -> &'static str {
        match self {
            SpectrumKind::Emission => "emission",
            SpectrumKind::Reflectance => "reflectance",
        }
    }
}

/// A spectral image in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralCube {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The bands' wavelengths, nm, increasing.
    pub wavelengths_nm: Vec<f64>,
    /// `values[(y·width + x)·bands + b]`: band b of pixel (x, y).
    pub values: Vec<f32>,
    /// Emission or reflectance, as the file says (or as assumed, with a note).
    pub kind: SpectrumKind,
    /// What a user must know about how the file was read: channels left out, a kind assumed.
    pub notes: Vec<String>,
}

impl SpectralCube {
    /// The number of bands.
    pub fn bands(&self) -> usize {
        self.wavelengths_nm.len()
    }

    /// The number of pixels.
    pub fn pixels(&self) -> usize {
        self.width * self.height
    }

    /// Pixel (x, y)'s spectrum, one value per band.
    pub fn spectrum(&self, x: usize, y: usize) -> &[f32] {
        self.pixel(y * self.width + x)
    }

    /// The spectrum of pixel `i` in reading order (i = y·width + x).
    pub fn pixel(&self, i: usize) -> &[f32] {
        let b = self.bands();
        &self.values[i * b..(i + 1) * b]
    }

    /// Reads a spectral image, the loader chosen by the path: a folder of band images
    /// ([`bands`], wavelengths from the names), `.exr` ([`exr`]) or `.hdr` ([`envi`]).
    pub fn open(path: &Path) -> Result<Self> {
        if path.is_dir() {
            return Self::read_band_folder(path, None);
        }
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match extension.as_deref() {
            Some("exr") => Self::read_exr(path),
            Some("hdr") => Self::read_envi(path),
            _ if !path.exists() => Err(Error::read(
                path,
                std::io::Error::from(std::io::ErrorKind::NotFound),
            )),
            other => Err(Error::BadArgument(format!(
                "{}: not a spectral image ({}); read are .exr (spectral OpenEXR, Fichet et al. \
                 2021), .hdr (ENVI, with its data beside it) and a folder of single-band images",
                path.display(),
                match other {
                    Some(e) => format!("extension `.{e}`"),
                    None => "no extension".to_string(),
                }
            ))),
        }
    }
}

/// Whether `path` is read as a spectral image by the explorer and `metamer report --image`: a
/// folder always (its errors are then the cube's); an `.hdr` whose text starts with `ENVI` (a
/// Radiance HDR picture, `#?RADIANCE`, shares the extension and is an RGB image); an `.exr` when
/// its header has spectral channels of the layout (otherwise it is an RGB image).
pub fn is_spectral_path(path: &Path) -> bool {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        _ if path.is_dir() => true,
        Some("hdr") => envi::starts_like_envi(path),
        Some("exr") => exr::has_spectral_channels(path),
        _ => false,
    }
}

/// Checks a cube's declared size before its array is made: width, height and bands at least 1,
/// and no more than [`MAX_VALUES`] values (16 GiB of f32).
pub(crate) fn check_size(what: &str, width: usize, height: usize, bands: usize) -> Result<usize> {
    if width == 0 || height == 0 || bands == 0 {
        return Err(Error::BadArgument(format!(
            "{what}: an empty cube: {width} × {height} pixels, {bands} bands"
        )));
    }
    width
        .checked_mul(height)
        .and_then(|n| n.checked_mul(bands))
        .filter(|n| *n as u64 <= MAX_VALUES)
        .ok_or_else(|| {
            Error::BadArgument(format!(
                "{what}: {width} × {height} pixels × {bands} bands is beyond the {} values \
                 (16 GiB of f32) this program reads",
                MAX_VALUES
            ))
        })
}

/// The most values a cube may hold (4 Gi values, 16 GiB as f32; on a 32-bit target, such as the
/// web's, the address space refuses less).
pub const MAX_VALUES: u64 = 1 << 32;

/// The wavelengths must increase strictly: the first pair that does not, as an error.
pub(crate) fn check_increasing(what: &str, nm: &[f64]) -> Result<()> {
    match nm.windows(2).find(|w| w[1] <= w[0]) {
        Some(w) => Err(Error::BadArgument(format!(
            "{what}: the wavelengths must increase: {} nm is followed by {} nm",
            w[0], w[1]
        ))),
        None => Ok(()),
    }
}
