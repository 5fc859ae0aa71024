//! Spectral cubes written to disk one block of rows at a time: spectral OpenEXR or ENVI.
//!
//! A reconstructed image with many bands is far larger than the RGB image it came from (a
//! 4000×3000 image at 81 bands is 3.9 GB of f32), so the cube is never held whole: the caller's
//! `fill` computes one block of [`ROWS_PER_BLOCK`] rows (the last block may be shorter), the block
//! goes to disk, and the same two buffers are reused for the next block. Memory is one block of
//! rows (`rows × width × bands` floats, plus the RGB preview and one encoded copy of the block),
//! whatever the height of the image; an EXR keeps up to 4 filled blocks (one per core, at most 4)
//! to compress them in parallel, uncompressed and compressed.
//!
//! Nothing is half-written: every output goes to a temporary file beside its target (same folder,
//! so the final rename stays on one file system), named `.<file name>.partial`, e.g.
//! `.cube.exr.partial`. The temporaries are renamed over the targets only after the last block
//! was written and synced, and removed on any error, including a `fill` that returns
//! [`Error::Cancelled`]. An existing target is therefore left as it was until the new file is
//! complete. Targets that cannot be written (a missing folder, a target that is a folder) are
//! refused before `fill` is first called, so no work is spent on a file that cannot be kept.
//!
//! # Spectral OpenEXR (`.exr`)
//!
//! The layout of Fichet, Pacanowski & Wilkie 2021, "An OpenEXR Layout for Spectral Images",
//! JCGT 10(3): a single-part scan-line image with
//!
//! - one FLOAT (f32) channel per wavelength, named `S0.<λ>nm` for an emission spectrum (the
//!   unpolarised Stokes component S0, radiance-like) or `T.<λ>nm` for a reflectance; λ is written
//!   with a comma as decimal mark (the dot separates layers in EXR names) and six decimals, so
//!   550 nm is `S0.550,000000nm` and 550.5 nm is `T.550,500000nm`;
//! - the FLOAT channels `R`, `G`, `B`: a linear-sRGB preview, so that ordinary EXR viewers show
//!   the picture (the `chromaticities` attribute says Rec. 709 primaries with a D65 white, which
//!   are those of linear sRGB);
//! - the text attribute `spectralLayoutVersion` = `1.0`, and for emission `emissiveUnits` =
//!   `W.m^-2.sr^-1`; the header's `description` is the standard `comments` attribute (its UTF-8
//!   bytes) and `software` names metamer;
//! - how each pixel's solve ended, so that stalled or infeasible pixels can be found after export:
//!   the UINT channel `metamer.status` (the codes of [`STATUS_CODES`], spelled out in the text
//!   attribute `metamerStatusCodes`) and the FLOAT channel `metamer.relative_residual`
//!   (‖t − achieved‖ / ‖t‖, recomputed for the pixel; NaN for an invalid pixel). Readers of the
//!   layout skip channels that are not spectral (colour-science's does).
//!
//! EXR stores channels sorted by name (byte order), which is not wavelength order (`T.1000,…`
//! sorts before `T.380,…`, and `B`, `G`, `R` come before both prefixes); each written channel
//! keeps the band (or preview component) it comes from. The compression is ZIP over blocks of 16
//! scan lines, one compressed chunk per block of rows, written in increasing line order as
//! `fill` produces them, through the exr crate's chunk writer (the offset table at the start of
//! the file is filled in at the end by seeking back).
//!
//! # ENVI (`.hdr` + `.raw`)
//!
//! The path given is the text header `X.hdr`; the samples are in `X.raw` beside it: f32
//! little-endian, band-sequential (BSQ): all of band 0 row by row from the top left, then band 1,
//! and so on, so the sample (x, y, b) is at byte `((b · height + y) · width + x) · 4`. Because
//! each block of rows touches every band, the data file is first sized to
//! `width · height · bands · 4` bytes and each block writes, for each band, its rows (contiguous
//! within the band) at their offset. The header reads:
//!
//! ```text
//! ENVI
//! description = {<the header's description>}
//! samples = <width>
//! lines = <height>
//! bands = <bands>
//! header offset = 0
//! file type = ENVI Standard
//! data type = 4
//! interleave = bsq
//! byte order = 0
//! wavelength units = Nanometers
//! wavelength = { 380.000000, 390.000000, ... }
//! band names = { 380.000000 nm, 390.000000 nm, ... }
//! spectrum kind = emission | reflectance
//! ```
//!
//! (`data type = 4` is 32-bit float, `byte order = 0` little-endian. `spectrum kind` is not an
//! ENVI key; ENVI readers keep unknown keys, and without it the file would not say whether the
//! cube is a radiance or a reflectance.) Braces in the description are written as parentheses,
//! since `}` would end the field; line breaks are kept, as ENVI allows inside braces. The RGB
//! preview has no place in the cube and is not written.
//!
//! How each pixel's solve ended is a side file of the same kind, `X.status.hdr` +
//! `X.status.raw` ([`envi_status_path`]): two f32 bands, BSQ, the same samples and lines, with
//! `band names = { status, relative residual }` (the codes of [`STATUS_CODES`], exact in f32, are
//! spelled out in its `status codes` key). A status is not a band of the cube itself, whose bands
//! are wavelengths.
//!
//! The data files are renamed into place first, then the status header, then the cube's header, so
//! a reader that finds the header finds its data; if a header's rename failed, the new data would
//! stay beside the old header (the error says so).
//!
//! | file | what it holds |
//! |------|---------------|
//! | `mod.rs` | the header, the block buffer and [`write_cube`], which picks the writer by extension |
//! | `exr.rs` | the spectral OpenEXR writer |
//! | `envi.rs` | the ENVI writer ([`envi_header_text`], [`envi_status_header_text`] and the band-sequential data) |
//! | `tests/` | the round trips through independent readers, temporaries, cancel and refusals |

use crate::core::error::{Error, Result};
pub use crate::core::image::pixel::{status_legend, STATUS_CODES};
pub use crate::core::image::spectral_cube::SpectrumKind;
use std::path::{Path, PathBuf};

/// Rows per block handed to `fill`: the 16 scan lines of one ZIP chunk of the EXR, and the same
/// for ENVI so both formats see the same calls. The last block of an image may be shorter.
pub const ROWS_PER_BLOCK: usize = 16;

/// The EXR text attribute naming the layout version of Fichet et al. 2021.
pub const EXR_LAYOUT_VERSION_ATTRIBUTE: &str = "spectralLayoutVersion";
/// The EXR text attribute giving the units of emission channels.
pub const EXR_EMISSIVE_UNITS_ATTRIBUTE: &str = "emissiveUnits";
/// The units written for emission spectra (radiance).
pub const EXR_EMISSIVE_UNITS: &str = "W.m^-2.sr^-1";
/// The EXR UINT channel of per-pixel status codes ([`STATUS_CODES`]).
pub const EXR_STATUS_CHANNEL: &str = "metamer.status";
/// The EXR FLOAT channel of per-pixel relative residuals.
pub const EXR_RESIDUAL_CHANNEL: &str = "metamer.relative_residual";
/// The EXR text attribute that spells out the status codes ([`status_legend`]).
pub const EXR_STATUS_CODES_ATTRIBUTE: &str = "metamerStatusCodes";

/// Which file format, chosen from the output extension (.exr → Exr, .hdr → Envi); anything else
/// is an [`Error::BadArgument`] naming the extension and the valid ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CubeFormat {
    /// Spectral OpenEXR in the layout of Fichet et al. 2021 (one file).
    Exr,
    /// ENVI: the `.hdr` text header given, plus the raw BSQ data in `.raw` beside it.
    Envi,
}

impl CubeFormat {
    /// The format the extension of `path` asks for (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match extension.as_deref() {
            Some("exr") => Ok(CubeFormat::Exr),
            Some("hdr") => Ok(CubeFormat::Envi),
            other => Err(Error::BadArgument(format!(
                "{}: unknown spectral cube extension {}; valid: .exr (spectral OpenEXR), \
                 .hdr (ENVI header, with the data in .raw beside it)",
                path.display(),
                match other {
                    Some(e) => format!("`.{e}`"),
                    None => "(none)".to_string(),
                }
            ))),
        }
    }
}

/// The EXR channel name of one wavelength: `S0.550,000000nm` (emission) or `T.550,000000nm`.
pub fn exr_channel_name(kind: SpectrumKind, wavelength_nm: f64) -> String {
    format!(
        "{}.{}nm",
        kind.exr_prefix(),
        format!("{wavelength_nm:.6}").replace('.', ",")
    )
}

/// What the cube is: its size, its wavelengths and how to read its values.
#[derive(Debug, Clone, PartialEq)]
pub struct CubeHeader {
    /// Pixels per row (≥ 1).
    pub width: usize,
    /// Rows (≥ 1).
    pub height: usize,
    /// One per band, in nm: finite, > 0, increasing, and distinct at six decimals (the channel
    /// names and the ENVI header carry six).
    pub wavelengths_nm: Vec<f64>,
    /// Emission or reflectance.
    pub kind: SpectrumKind,
    /// Free text stored in the files (settings, source image): the EXR `comments` attribute, the
    /// ENVI `description`.
    pub description: String,
}

impl CubeHeader {
    /// The number of bands.
    pub fn bands(&self) -> usize {
        self.wavelengths_nm.len()
    }

    /// Refuses a header no file could hold: an empty image, no band, a wavelength that is not a
    /// finite positive number, wavelengths out of order or equal once written with six decimals,
    /// or a data size past `u64`.
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::BadArgument(format!(
                "a spectral cube needs at least one pixel, got {}×{}",
                self.width, self.height
            )));
        }
        if self.wavelengths_nm.is_empty() {
            return Err(Error::BadArgument(
                "a spectral cube needs at least one wavelength".into(),
            ));
        }
        for (i, &nm) in self.wavelengths_nm.iter().enumerate() {
            if !(nm.is_finite() && nm > 0.0) {
                return Err(Error::BadArgument(format!(
                    "wavelength {i} is {nm} nm: each must be a finite number > 0"
                )));
            }
        }
        for (i, pair) in self.wavelengths_nm.windows(2).enumerate() {
            if format!("{:.6}", pair[0]) == format!("{:.6}", pair[1]) || pair[1] < pair[0] {
                return Err(Error::BadArgument(format!(
                    "wavelengths {i} and {} ({} nm, {} nm) must increase and differ at six decimals",
                    i + 1,
                    pair[0],
                    pair[1]
                )));
            }
        }
        let bytes = (self.width as u64)
            .checked_mul(self.height as u64)
            .and_then(|n| n.checked_mul(self.bands() as u64))
            .and_then(|n| n.checked_mul(4));
        if bytes.is_none() {
            return Err(Error::BadArgument(format!(
                "a {}×{}×{} cube is too large for a file",
                self.width,
                self.height,
                self.bands()
            )));
        }
        Ok(())
    }
}

/// One block of rows, filled by the producer. `spectra[(r * width + x) * bands + b]`,
/// `preview[(r * width + x) * 3 + c]` = linear sRGB of the pixel (for the EXR R,G,B channels),
/// `status[r * width + x]` and `relative_residual[r * width + x]` = how the pixel's solve ended.
/// Row `r` of the block is row `y0 + r` of the image.
#[derive(Debug, Clone, PartialEq)]
pub struct RowBlock {
    /// The image row of the block's first row.
    pub y0: usize,
    /// Rows in this block (≤ [`ROWS_PER_BLOCK`]; fewer for the last block).
    pub rows: usize,
    /// Pixels per row, the cube's width.
    pub width: usize,
    /// Values per pixel, the cube's band count.
    pub bands: usize,
    /// `rows × width × bands` values, pixel after pixel, each pixel's bands together.
    pub spectra: Vec<f32>,
    /// `rows × width × 3` linear-sRGB values.
    pub preview: Vec<f32>,
    /// `rows × width` status codes ([`STATUS_CODES`]; zeroed to 0, "invalid", so a pixel the
    /// producer left alone never reads as converged).
    pub status: Vec<u32>,
    /// `rows × width` relative residuals ‖t − achieved‖ / ‖t‖ (‖t − achieved‖ for black);
    /// NaN until filled, and for invalid pixels.
    pub relative_residual: Vec<f32>,
}

impl RowBlock {
    fn new(width: usize, bands: usize) -> Self {
        RowBlock {
            y0: 0,
            rows: 0,
            width,
            bands,
            spectra: Vec::new(),
            preview: Vec::new(),
            status: Vec::new(),
            relative_residual: Vec::new(),
        }
    }

    /// Makes this the zeroed block of `rows` rows from `y0`, reusing the buffers' memory.
    fn reset(&mut self, y0: usize, rows: usize) {
        self.y0 = y0;
        self.rows = rows;
        self.spectra.clear();
        self.spectra.resize(rows * self.width * self.bands, 0.0);
        self.preview.clear();
        self.preview.resize(rows * self.width * 3, 0.0);
        self.status.clear();
        self.status.resize(rows * self.width, 0);
        self.relative_residual.clear();
        self.relative_residual.resize(rows * self.width, f32::NAN);
    }

    /// The bands of pixel `x` on the block's row `r`.
    pub fn spectrum_mut(&mut self, r: usize, x: usize) -> &mut [f32] {
        let start = (r * self.width + x) * self.bands;
        &mut self.spectra[start..start + self.bands]
    }

    /// The linear-sRGB preview of pixel `x` on the block's row `r`.
    pub fn preview_mut(&mut self, r: usize, x: usize) -> &mut [f32] {
        let start = (r * self.width + x) * 3;
        &mut self.preview[start..start + 3]
    }

    /// The buffers are public: a producer that resized them gets an error, not a garbled file.
    fn check_sizes(&self) -> Result<()> {
        let spectra = self.rows * self.width * self.bands;
        if self.spectra.len() != spectra {
            return Err(Error::Mismatch {
                what: format!("spectra of the row block at y = {}", self.y0),
                expected: spectra,
                found: self.spectra.len(),
            });
        }
        let preview = self.rows * self.width * 3;
        if self.preview.len() != preview {
            return Err(Error::Mismatch {
                what: format!("preview of the row block at y = {}", self.y0),
                expected: preview,
                found: self.preview.len(),
            });
        }
        let pixels = self.rows * self.width;
        for (what, found) in [
            ("status", self.status.len()),
            ("relative residual", self.relative_residual.len()),
        ] {
            if found != pixels {
                return Err(Error::Mismatch {
                    what: format!("{what} of the row block at y = {}", self.y0),
                    expected: pixels,
                    found,
                });
            }
        }
        Ok(())
    }
}

/// Writes the cube at `path`, in the format its extension names ([`CubeFormat::from_path`]).
/// `fill` is called once per block of rows, in increasing y, with y0/rows set and both buffers
/// sized (zeroed); it fills them, or returns an error (e.g. [`Error::Cancelled`]) to abort, and
/// that error is returned.
///
/// Nothing is half-written: everything is written to temporary files beside the target (same
/// directory, named `.<name>.partial`), renamed over the target(s) only after the last block
/// succeeds, and removed on any error. A path that cannot be written gives [`Error::Write`]
/// naming the file, before `fill` is first called where it can be known then.
pub fn write_cube(
    path: &Path,
    header: &CubeHeader,
    fill: &mut dyn FnMut(&mut RowBlock) -> Result<()>,
) -> Result<()> {
    let format = CubeFormat::from_path(path)?;
    header.validate()?;
    match format {
        CubeFormat::Exr => write_exr(path, header, fill),
        CubeFormat::Envi => write_envi(path, header, fill),
    }
}

/// The ENVI data file of a header path: same folder and stem, extension `.raw`.
pub fn envi_data_path(header_path: &Path) -> PathBuf {
    header_path.with_extension("raw")
}

/// The ENVI status side file of a cube's header path: `X.hdr` → `X.status.hdr` (its data is
/// `X.status.raw`, by [`envi_data_path`]).
pub fn envi_status_path(header_path: &Path) -> PathBuf {
    let stem = header_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    header_path.with_file_name(format!("{stem}.status.hdr"))
}

// ---------------------------------------------------------------------------------------------

mod envi;
mod exr;
#[cfg(test)]
mod tests;

use envi::write_envi;
pub use envi::{envi_header_text, envi_status_header_text};
use exr::write_exr;
