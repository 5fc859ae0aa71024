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
//!   bytes) and `software` names metamer.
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
//! preview has no place in the cube and is not written. The data file is renamed into place
//! first, then the header, so a reader that finds the header finds its data; if the header's
//! rename alone failed, the new `X.raw` would stay beside the old `X.hdr` (the error says so).

use crate::core::error::{Error, Result};
use crate::core::partial_file::{write_error, PartialFile};
use std::io::{BufWriter, Seek, SeekFrom, Write};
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

/// How to read the spectra: emission (radiance-like, EXR channels `S0.<λ>nm`) or reflectance
/// (EXR channels `T.<λ>nm`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumKind {
    /// Light leaving the pixel, in the units of [`EXR_EMISSIVE_UNITS`].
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

    /// The word written in the ENVI header's `spectrum kind`.
    pub fn name(self) -> &'static str {
        match self {
            SpectrumKind::Emission => "emission",
            SpectrumKind::Reflectance => "reflectance",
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
/// `preview[(r * width + x) * 3 + c]` = linear sRGB of the pixel (for the EXR R,G,B channels).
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

// ---------------------------------------------------------------------------------------------
// Spectral OpenEXR
// ---------------------------------------------------------------------------------------------

/// Where an EXR channel's samples come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Band(usize),
    Preview(usize),
}

/// The EXR channels in file order (sorted by name), each with the band or preview component it
/// holds.
fn exr_channels(header: &CubeHeader) -> Vec<(String, Source)> {
    let mut channels: Vec<(String, Source)> = header
        .wavelengths_nm
        .iter()
        .enumerate()
        .map(|(b, &nm)| (exr_channel_name(header.kind, nm), Source::Band(b)))
        .chain(
            ["R", "G", "B"]
                .iter()
                .enumerate()
                .map(|(c, n)| (n.to_string(), Source::Preview(c))),
        )
        .collect();
    // exr::meta::attribute::Text orders by bytes; the names are ASCII, so this is that order.
    channels.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    channels
}

fn exr_header(header: &CubeHeader, channels: &[(String, Source)]) -> exr::meta::header::Header {
    use exr::meta::attribute::{
        AttributeValue, ChannelDescription, Chromaticities, LineOrder, SampleType, Text,
    };
    use exr::meta::BlockDescription;

    let list = channels
        .iter()
        .map(|(name, _)| ChannelDescription::named(Text::from(name.as_str()), SampleType::F32))
        .collect();
    let mut h =
        exr::meta::header::Header::new(Text::from("spectral"), (header.width, header.height), list)
            .with_encoding(
                exr::compression::Compression::ZIP16,
                BlockDescription::ScanLines,
                LineOrder::Increasing,
            );
    // A single-part file needs no part name.
    h.own_attributes.layer_name = None;
    if !header.description.is_empty() {
        // OpenEXR strings are bytes; the OpenEXR library and OpenImageIO take them as UTF-8.
        h.own_attributes.comments = Some(Text::from_slice_unchecked(header.description.as_bytes()));
    }
    h.own_attributes.software_name =
        Some(Text::from(concat!("metamer ", env!("CARGO_PKG_VERSION"))));
    h.own_attributes.other.insert(
        Text::from(EXR_LAYOUT_VERSION_ATTRIBUTE),
        AttributeValue::Text(Text::from("1.0")),
    );
    if header.kind == SpectrumKind::Emission {
        h.own_attributes.other.insert(
            Text::from(EXR_EMISSIVE_UNITS_ATTRIBUTE),
            AttributeValue::Text(Text::from(EXR_EMISSIVE_UNITS)),
        );
    }
    // Linear sRGB: Rec. 709 primaries, D65 white.
    h.shared_attributes.chromaticities = Some(Chromaticities {
        red: exr::math::Vec2(0.64, 0.33),
        green: exr::math::Vec2(0.30, 0.60),
        blue: exr::math::Vec2(0.15, 0.06),
        white: exr::math::Vec2(0.3127, 0.3290),
    });
    h
}

/// The uncompressed bytes of one EXR scan-line block: for each row, for each channel in file
/// order, the row's `width` samples (native-endian, as the exr crate expects before it
/// compresses and converts to little-endian).
fn exr_block_bytes(block: &RowBlock, channels: &[(String, Source)]) -> Vec<u8> {
    let mut data = Vec::with_capacity(block.rows * block.width * channels.len() * 4);
    for r in 0..block.rows {
        for &(_, source) in channels {
            for x in 0..block.width {
                let p = r * block.width + x;
                let v = match source {
                    Source::Band(b) => block.spectra[p * block.bands + b],
                    Source::Preview(c) => block.preview[p * 3 + c],
                };
                data.extend_from_slice(&v.to_ne_bytes());
            }
        }
    }
    data
}

fn write_exr(
    path: &Path,
    header: &CubeHeader,
    fill: &mut dyn FnMut(&mut RowBlock) -> Result<()>,
) -> Result<()> {
    let (partial, file) = PartialFile::create(path)?;
    let channels = exr_channels(header);
    let headers: exr::meta::Headers = std::iter::once(exr_header(header, &channels)).collect();
    let mut out = BufWriter::new(file);
    let mut block = RowBlock::new(header.width, header.bands());
    // fill's own error, carried out of the exr closure (which can only return exr errors).
    let mut fill_error: Option<Error> = None;

    // Blocks are filled in order, then compressed a group at a time on the rayon pool (ZIP of
    // a float cube is otherwise the slowest part of an export, on one core), then written in
    // order. A group holds a few blocks, so memory stays a few blocks of spectra.
    // (At most 4 blocks, so memory does not grow with the machine's core count either.)
    let group = rayon::current_num_threads().clamp(1, 4);
    let written = exr::block::write(&mut out, headers, true, |meta, chunks| {
        use exr::block::writer::ChunksWriter;
        use rayon::prelude::*;
        let order: Vec<_> =
            exr::block::enumerate_ordered_header_block_indices(&meta.headers).collect();
        for batch in order.chunks(group) {
            let mut pending = Vec::with_capacity(batch.len());
            for (index, block_index) in batch {
                block.reset(block_index.pixel_position.y(), block_index.pixel_size.y());
                if let Err(e) = fill(&mut block).and_then(|()| block.check_sizes()) {
                    fill_error = Some(e);
                    return Err(exr::error::Error::Aborted);
                }
                pending.push((
                    *index,
                    exr::block::UncompressedBlock {
                        index: *block_index,
                        data: exr_block_bytes(&block, &channels),
                    },
                ));
            }
            let compressed: Vec<_> = pending
                .into_par_iter()
                .map(|(index, b)| b.compress_to_chunk(&meta.headers).map(|c| (index, c)))
                .collect();
            for c in compressed {
                let (index, chunk) = c?;
                chunks.write_chunk(index, chunk)?;
            }
        }
        Ok(())
    });
    if let Some(e) = fill_error {
        return Err(e);
    }
    written.map_err(|e| write_error(path, e))?;
    let file = out.into_inner().map_err(|e| write_error(path, e.error()))?;
    partial.place(file)
}

// ---------------------------------------------------------------------------------------------
// ENVI
// ---------------------------------------------------------------------------------------------

/// The text of the ENVI header (see the module documentation for the layout).
pub fn envi_header_text(header: &CubeHeader) -> String {
    let description: String = header
        .description
        .chars()
        .map(|c| match c {
            '{' => '(',
            '}' => ')',
            c => c,
        })
        .collect();
    let wavelengths: Vec<String> = header
        .wavelengths_nm
        .iter()
        .map(|nm| format!("{nm:.6}"))
        .collect();
    let names: Vec<String> = wavelengths.iter().map(|w| format!("{w} nm")).collect();
    format!(
        "ENVI\n\
         description = {{{description}}}\n\
         samples = {}\n\
         lines = {}\n\
         bands = {}\n\
         header offset = 0\n\
         file type = ENVI Standard\n\
         data type = 4\n\
         interleave = bsq\n\
         byte order = 0\n\
         wavelength units = Nanometers\n\
         wavelength = {{ {} }}\n\
         band names = {{ {} }}\n\
         spectrum kind = {}\n",
        header.width,
        header.height,
        header.bands(),
        wavelengths.join(", "),
        names.join(", "),
        header.kind.name(),
    )
}

fn write_envi(
    path: &Path,
    header: &CubeHeader,
    fill: &mut dyn FnMut(&mut RowBlock) -> Result<()>,
) -> Result<()> {
    let data_path = envi_data_path(path);
    let (data_partial, mut data) = PartialFile::create(&data_path)?;
    let (header_partial, mut text) = PartialFile::create(path)?;
    let (width, height, bands) = (header.width, header.height, header.bands());
    let total = (width as u64) * (height as u64) * (bands as u64) * 4;
    data.set_len(total)
        .map_err(|e| write_error(&data_path, e))?;

    let mut block = RowBlock::new(width, bands);
    let mut band_bytes: Vec<u8> = Vec::with_capacity(ROWS_PER_BLOCK * width * 4);
    for y0 in (0..height).step_by(ROWS_PER_BLOCK) {
        block.reset(y0, ROWS_PER_BLOCK.min(height - y0));
        fill(&mut block)?;
        block.check_sizes()?;
        for b in 0..bands {
            band_bytes.clear();
            for p in 0..block.rows * width {
                band_bytes.extend_from_slice(&block.spectra[p * bands + b].to_le_bytes());
            }
            let offset = ((b as u64) * (height as u64) + y0 as u64) * (width as u64) * 4;
            data.seek(SeekFrom::Start(offset))
                .and_then(|_| data.write_all(&band_bytes))
                .map_err(|e| write_error(&data_path, e))?;
        }
    }
    text.write_all(envi_header_text(header).as_bytes())
        .map_err(|e| write_error(path, e))?;

    data_partial.place(data)?;
    header_partial.place(text).map_err(|e| match e {
        Error::Write { file, why } => Error::Write {
            file,
            why: format!(
                "{why} (the data file {} is already in place)",
                data_path.display()
            ),
        },
        e => e,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;
    use std::fs;

    /// A fresh, empty folder for one test, removed when the test passes (kept to look at when
    /// it fails).
    struct TestDir(PathBuf);

    impl std::ops::Deref for TestDir {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for TestDir {
        fn drop(&mut self) {
            if !std::thread::panicking() {
                let _ = fs::remove_dir_all(&self.0);
            }
        }
    }

    fn test_dir(name: &str) -> TestDir {
        let dir =
            std::env::temp_dir().join(format!("metamer-cube-file-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        TestDir(dir)
    }

    /// The names in a folder, sorted.
    fn listing(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    /// A value that differs for every (x, y, b), so a misplaced sample fails.
    fn value(x: usize, y: usize, b: usize) -> f32 {
        x as f32 + 10.0 * y as f32 + 1000.0 * b as f32 + 0.25
    }

    fn preview_value(x: usize, y: usize, c: usize) -> f32 {
        -(x as f32 + 10.0 * y as f32) - 0.5 - 100_000.0 * c as f32
    }

    fn header(
        width: usize,
        height: usize,
        wavelengths_nm: &[f64],
        kind: SpectrumKind,
    ) -> CubeHeader {
        CubeHeader {
            width,
            height,
            wavelengths_nm: wavelengths_nm.to_vec(),
            kind,
            description: "test cube λ, method=x {a}\nsecond line".to_string(),
        }
    }

    /// Writes the cube of [`value`], recording each call's (y0, rows) and checking that the
    /// buffers are one zeroed block, no more.
    fn write_test_cube(path: &Path, h: &CubeHeader) -> Result<Vec<(usize, usize)>> {
        let mut calls = Vec::new();
        let (width, bands) = (h.width, h.bands());
        write_cube(path, h, &mut |block: &mut RowBlock| {
            calls.push((block.y0, block.rows));
            assert!(block.rows >= 1 && block.rows <= ROWS_PER_BLOCK);
            assert_eq!((block.width, block.bands), (width, bands));
            assert_eq!(block.spectra.len(), block.rows * width * bands);
            assert_eq!(block.preview.len(), block.rows * width * 3);
            assert!(block
                .spectra
                .iter()
                .chain(&block.preview)
                .all(|&v| v == 0.0));
            for r in 0..block.rows {
                for x in 0..width {
                    let y = block.y0 + r;
                    for (b, v) in block.spectrum_mut(r, x).iter_mut().enumerate() {
                        *v = value(x, y, b);
                    }
                    for (c, v) in block.preview_mut(r, x).iter_mut().enumerate() {
                        *v = preview_value(x, y, c);
                    }
                }
            }
            Ok(())
        })?;
        Ok(calls)
    }

    fn exr_text(value: &exr::meta::attribute::AttributeValue) -> String {
        match value {
            exr::meta::attribute::AttributeValue::Text(t) => t.to_string(),
            other => panic!("not a text attribute: {other:?}"),
        }
    }

    /// Reads the EXR back with the exr crate and checks every sample and the channel names.
    fn check_exr(path: &Path, h: &CubeHeader, expected_names: &[&str]) -> exr::image::FlatImage {
        use exr::prelude::*;
        let image = read_all_flat_layers_from_file(path).unwrap();
        assert_eq!(image.layer_data.len(), 1);
        let layer = &image.layer_data[0];
        assert_eq!(layer.size, Vec2(h.width, h.height));
        let names: Vec<String> = layer
            .channel_data
            .list
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        assert_eq!(names, expected_names);
        for channel in &layer.channel_data.list {
            let name = channel.name.to_string();
            let samples = match &channel.sample_data {
                FlatSamples::F32(v) => v,
                other => panic!("{name} is not FLOAT: {other:?}"),
            };
            assert_eq!(samples.len(), h.width * h.height);
            let expected = |x: usize, y: usize| match name.as_str() {
                "R" => preview_value(x, y, 0),
                "G" => preview_value(x, y, 1),
                "B" => preview_value(x, y, 2),
                _ => {
                    let b = h
                        .wavelengths_nm
                        .iter()
                        .position(|&nm| exr_channel_name(h.kind, nm) == name)
                        .unwrap_or_else(|| panic!("unexpected channel {name}"));
                    value(x, y, b)
                }
            };
            for y in 0..h.height {
                for x in 0..h.width {
                    assert_eq!(
                        samples[y * h.width + x],
                        expected(x, y),
                        "{name} at ({x}, {y})"
                    );
                }
            }
        }
        assert_eq!(
            layer.encoding.compression,
            exr::compression::Compression::ZIP16
        );
        assert_eq!(layer.encoding.blocks, exr::image::Blocks::ScanLines);
        assert_eq!(
            layer.encoding.line_order,
            exr::meta::attribute::LineOrder::Increasing
        );
        image
    }

    #[test]
    fn format_comes_from_the_extension() {
        assert_eq!(
            CubeFormat::from_path(Path::new("a/cube.exr")).unwrap(),
            CubeFormat::Exr
        );
        assert_eq!(
            CubeFormat::from_path(Path::new("cube.EXR")).unwrap(),
            CubeFormat::Exr
        );
        assert_eq!(
            CubeFormat::from_path(Path::new("a/cube.hdr")).unwrap(),
            CubeFormat::Envi
        );
        assert_eq!(
            CubeFormat::from_path(Path::new("cube.Hdr")).unwrap(),
            CubeFormat::Envi
        );
    }

    #[test]
    fn unknown_extension_is_refused() {
        for (path, shown) in [
            ("cube.tif", "`.tif`"),
            ("cube.raw", "`.raw`"),
            ("cube", "(none)"),
        ] {
            let Err(Error::BadArgument(message)) = CubeFormat::from_path(Path::new(path)) else {
                panic!("{path} accepted");
            };
            assert!(message.contains(shown), "{message}");
            assert!(
                message.contains(".exr") && message.contains(".hdr"),
                "{message}"
            );
        }
        let dir = test_dir("unknown-extension");
        let h = header(2, 2, &[500.0], SpectrumKind::Emission);
        let mut called = false;
        let e = write_cube(&dir.join("cube.tif"), &h, &mut |_| {
            called = true;
            Ok(())
        })
        .unwrap_err();
        assert!(matches!(e, Error::BadArgument(_)), "{e:?}");
        assert!(!called);
        assert!(listing(&dir).is_empty());
    }

    #[test]
    fn exr_channel_names_use_a_comma_and_six_decimals() {
        assert_eq!(
            exr_channel_name(SpectrumKind::Emission, 550.0),
            "S0.550,000000nm"
        );
        assert_eq!(
            exr_channel_name(SpectrumKind::Reflectance, 380.0),
            "T.380,000000nm"
        );
        assert_eq!(
            exr_channel_name(SpectrumKind::Reflectance, 550.5),
            "T.550,500000nm"
        );
        assert_eq!(
            exr_channel_name(SpectrumKind::Emission, 1000.125),
            "S0.1000,125000nm"
        );
    }

    #[test]
    fn exr_reflectance_round_trip() {
        let dir = test_dir("exr-reflectance");
        let path = dir.join("cube.exr");
        // 1000 nm sorts before 380 nm by name, so the channel order is not the band order.
        let h = header(
            7,
            5,
            &[380.0, 450.0, 550.5, 1000.0],
            SpectrumKind::Reflectance,
        );
        let calls = write_test_cube(&path, &h).unwrap();
        assert_eq!(calls, vec![(0, 5)]);
        let expected = [
            "B",
            "G",
            "R",
            "T.1000,000000nm",
            "T.380,000000nm",
            "T.450,000000nm",
            "T.550,500000nm",
        ];
        let image = check_exr(&path, &h, &expected);
        let attributes = &image.layer_data[0].attributes;
        assert_eq!(
            exr_text(
                &attributes.other[&exr::meta::attribute::Text::from(EXR_LAYOUT_VERSION_ATTRIBUTE)]
            ),
            "1.0"
        );
        assert!(!attributes
            .other
            .contains_key(&exr::meta::attribute::Text::from(
                EXR_EMISSIVE_UNITS_ATTRIBUTE
            )));
        assert_eq!(
            attributes.comments.as_ref().unwrap().bytes(),
            h.description.as_bytes()
        );
        assert!(image.attributes.chromaticities.is_some());
        assert_eq!(listing(&dir), vec!["cube.exr"]);
    }

    #[test]
    fn exr_emission_has_s0_channels_and_units() {
        let dir = test_dir("exr-emission");
        let path = dir.join("cube.exr");
        let h = header(7, 5, &[400.0, 500.0, 600.0, 700.0], SpectrumKind::Emission);
        write_test_cube(&path, &h).unwrap();
        let expected = [
            "B",
            "G",
            "R",
            "S0.400,000000nm",
            "S0.500,000000nm",
            "S0.600,000000nm",
            "S0.700,000000nm",
        ];
        let image = check_exr(&path, &h, &expected);
        let other = &image.layer_data[0].attributes.other;
        assert_eq!(
            exr_text(&other[&exr::meta::attribute::Text::from(EXR_EMISSIVE_UNITS_ATTRIBUTE)]),
            EXR_EMISSIVE_UNITS
        );
        assert_eq!(
            exr_text(&other[&exr::meta::attribute::Text::from(EXR_LAYOUT_VERSION_ATTRIBUTE)]),
            "1.0"
        );
    }

    #[test]
    fn exr_blocks_of_16_rows_with_a_shorter_last() {
        let dir = test_dir("exr-blocks");
        let path = dir.join("tall.exr");
        let h = header(3, 37, &[450.0, 650.0], SpectrumKind::Reflectance);
        let calls = write_test_cube(&path, &h).unwrap();
        assert_eq!(calls, vec![(0, 16), (16, 16), (32, 5)]);
        check_exr(
            &path,
            &h,
            &["B", "G", "R", "T.450,000000nm", "T.650,000000nm"],
        );
        let meta = exr::meta::MetaData::read_from_file(&path, true).unwrap();
        assert_eq!(meta.headers[0].chunk_count, 3);
    }

    /// The ENVI header as key → value, a braced value kept whole (it may span lines).
    fn parse_envi_header(text: &str) -> HashMap<String, String> {
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("ENVI"));
        let lines: Vec<&str> = lines.collect();
        let mut fields = HashMap::new();
        let mut i = 0;
        while i < lines.len() {
            let (key, value) = lines[i].split_once(" = ").expect("key = value");
            let mut value = value.to_string();
            if value.starts_with('{') {
                while !value.ends_with('}') {
                    i += 1;
                    value.push('\n');
                    value.push_str(lines[i]);
                }
            }
            assert!(
                fields.insert(key.to_string(), value).is_none(),
                "{key} twice"
            );
            i += 1;
        }
        fields
    }

    fn envi_list(value: &str) -> Vec<String> {
        let inner = value.strip_prefix('{').unwrap().strip_suffix('}').unwrap();
        inner.split(',').map(|s| s.trim().to_string()).collect()
    }

    /// Reads the raw file by offset and checks every sample.
    fn check_envi(path: &Path, h: &CubeHeader) {
        let fields = parse_envi_header(&fs::read_to_string(path).unwrap());
        for (key, value) in [
            ("samples", h.width.to_string()),
            ("lines", h.height.to_string()),
            ("bands", h.bands().to_string()),
            ("header offset", "0".into()),
            ("file type", "ENVI Standard".into()),
            ("data type", "4".into()),
            ("interleave", "bsq".into()),
            ("byte order", "0".into()),
            ("wavelength units", "Nanometers".into()),
            ("spectrum kind", h.kind.name().into()),
        ] {
            assert_eq!(fields.get(key), Some(&value), "{key}");
        }
        let wavelengths: Vec<f64> = envi_list(&fields["wavelength"])
            .iter()
            .map(|w| w.parse().unwrap())
            .collect();
        assert_eq!(wavelengths, h.wavelengths_nm);
        let names = envi_list(&fields["band names"]);
        let expected: Vec<String> = h
            .wavelengths_nm
            .iter()
            .map(|w| format!("{w:.6} nm"))
            .collect();
        assert_eq!(names, expected);
        assert_eq!(
            fields["description"],
            format!("{{{}}}", h.description.replace('{', "(").replace('}', ")"))
        );

        let raw = fs::read(envi_data_path(path)).unwrap();
        assert_eq!(raw.len(), h.width * h.height * h.bands() * 4);
        for b in 0..h.bands() {
            for y in 0..h.height {
                for x in 0..h.width {
                    let at = ((b * h.height + y) * h.width + x) * 4;
                    let v = f32::from_le_bytes(raw[at..at + 4].try_into().unwrap());
                    assert_eq!(v, value(x, y, b), "({x}, {y}, {b})");
                }
            }
        }
    }

    #[test]
    fn envi_round_trip() {
        let dir = test_dir("envi");
        let path = dir.join("cube.hdr");
        let h = header(7, 5, &[380.0, 450.0, 550.5, 1000.0], SpectrumKind::Emission);
        let calls = write_test_cube(&path, &h).unwrap();
        assert_eq!(calls, vec![(0, 5)]);
        check_envi(&path, &h);
        assert_eq!(listing(&dir), vec!["cube.hdr", "cube.raw"]);
    }

    #[test]
    fn envi_blocks_of_16_rows_with_a_shorter_last() {
        let dir = test_dir("envi-blocks");
        let path = dir.join("tall.hdr");
        let h = header(3, 37, &[450.0, 550.0, 650.0], SpectrumKind::Reflectance);
        let calls = write_test_cube(&path, &h).unwrap();
        assert_eq!(calls, vec![(0, 16), (16, 16), (32, 5)]);
        check_envi(&path, &h);
    }

    /// During `fill` only the temporaries exist; the targets appear at the end.
    #[test]
    fn temporaries_beside_the_target_until_the_end() {
        for (file, during, after) in [
            ("cube.exr", vec![".cube.exr.partial"], vec!["cube.exr"]),
            (
                "cube.hdr",
                vec![".cube.hdr.partial", ".cube.raw.partial"],
                vec!["cube.hdr", "cube.raw"],
            ),
        ] {
            let dir = test_dir(&format!("temporaries-{file}"));
            let h = header(2, 20, &[500.0, 600.0], SpectrumKind::Emission);
            let mut calls = 0;
            write_cube(&dir.join(file), &h, &mut |_| {
                calls += 1;
                assert_eq!(listing(&dir), during);
                Ok(())
            })
            .unwrap();
            assert_eq!(calls, 2);
            assert_eq!(listing(&dir), after);
        }
    }

    #[test]
    fn cancelled_halfway_leaves_nothing() {
        for file in ["cube.exr", "cube.hdr"] {
            let dir = test_dir(&format!("cancel-{file}"));
            let h = header(3, 37, &[500.0, 600.0], SpectrumKind::Reflectance);
            let mut calls = Vec::new();
            let e = write_cube(&dir.join(file), &h, &mut |block| {
                calls.push(block.y0);
                if block.y0 >= 16 {
                    return Err(Error::Cancelled);
                }
                block.spectra.fill(1.0);
                Ok(())
            })
            .unwrap_err();
            assert_eq!(e, Error::Cancelled, "{file}");
            assert_eq!(calls, vec![0, 16], "{file}");
            assert!(listing(&dir).is_empty(), "{file}: {:?}", listing(&dir));
        }
    }

    #[test]
    fn cancelled_keeps_the_old_files() {
        for (file, targets) in [
            ("cube.exr", vec!["cube.exr"]),
            ("cube.hdr", vec!["cube.hdr", "cube.raw"]),
        ] {
            let dir = test_dir(&format!("keep-{file}"));
            for t in &targets {
                fs::write(dir.join(t), "old").unwrap();
            }
            let h = header(3, 37, &[500.0], SpectrumKind::Emission);
            let e = write_cube(&dir.join(file), &h, &mut |block| {
                if block.y0 > 0 {
                    Err(Error::Cancelled)
                } else {
                    Ok(())
                }
            })
            .unwrap_err();
            assert_eq!(e, Error::Cancelled);
            assert_eq!(listing(&dir), targets);
            for t in &targets {
                assert_eq!(fs::read_to_string(dir.join(t)).unwrap(), "old", "{t}");
            }
        }
    }

    #[test]
    fn a_resized_buffer_is_refused() {
        for file in ["cube.exr", "cube.hdr"] {
            let dir = test_dir(&format!("resized-{file}"));
            let h = header(3, 4, &[500.0, 600.0], SpectrumKind::Emission);
            let e = write_cube(&dir.join(file), &h, &mut |block| {
                block.spectra.push(0.0);
                Ok(())
            })
            .unwrap_err();
            assert!(
                matches!(
                    e,
                    Error::Mismatch {
                        expected: 24,
                        found: 25,
                        ..
                    }
                ),
                "{file}: {e:?}"
            );
            assert!(listing(&dir).is_empty(), "{file}");
        }
    }

    #[test]
    fn a_missing_folder_is_a_write_error() {
        for file in ["cube.exr", "cube.hdr"] {
            let dir = test_dir(&format!("missing-{file}"));
            let path = dir.join("no such folder").join(file);
            let h = header(2, 2, &[500.0], SpectrumKind::Emission);
            let mut called = false;
            let e = write_cube(&path, &h, &mut |_| {
                called = true;
                Ok(())
            })
            .unwrap_err();
            let Error::Write { file: named, .. } = &e else {
                panic!("{file}: {e:?}");
            };
            // ENVI checks its data file first.
            let expected = if file == "cube.hdr" {
                envi_data_path(&path)
            } else {
                path.clone()
            };
            assert_eq!(named, &expected.display().to_string());
            let message = e.to_string();
            assert!(
                message.starts_with(&format!("{}: cannot write: ", expected.display())),
                "{message}"
            );
            assert!(message.contains("no such folder"), "{message}");
            assert!(!called);
            assert!(listing(&dir).is_empty());
        }
    }

    #[test]
    fn a_target_that_is_a_folder_is_a_write_error() {
        for (file, folder) in [
            ("cube.exr", "cube.exr"),
            ("cube.hdr", "cube.raw"),
            ("cube.hdr", "cube.hdr"),
        ] {
            let dir = test_dir(&format!("folder-{file}-{folder}"));
            fs::create_dir(dir.join(folder)).unwrap();
            let h = header(2, 2, &[500.0], SpectrumKind::Reflectance);
            let mut called = false;
            let e = write_cube(&dir.join(file), &h, &mut |_| {
                called = true;
                Ok(())
            })
            .unwrap_err();
            let message = e.to_string();
            assert!(matches!(e, Error::Write { .. }), "{e:?}");
            assert!(
                message.contains(folder) && message.contains("cannot write"),
                "{message}"
            );
            assert!(!called);
            assert_eq!(listing(&dir), vec![folder]);
        }
    }

    #[test]
    fn impossible_headers_are_refused_before_any_file() {
        let good = header(2, 2, &[500.0, 600.0], SpectrumKind::Emission);
        let mut cases = Vec::new();
        cases.push(CubeHeader {
            width: 0,
            ..good.clone()
        });
        cases.push(CubeHeader {
            height: 0,
            ..good.clone()
        });
        cases.push(CubeHeader {
            wavelengths_nm: vec![],
            ..good.clone()
        });
        cases.push(CubeHeader {
            wavelengths_nm: vec![500.0, f64::NAN],
            ..good.clone()
        });
        cases.push(CubeHeader {
            wavelengths_nm: vec![-1.0, 500.0],
            ..good.clone()
        });
        cases.push(CubeHeader {
            wavelengths_nm: vec![600.0, 500.0],
            ..good.clone()
        });
        cases.push(CubeHeader {
            wavelengths_nm: vec![500.0000001, 500.0000002],
            ..good.clone()
        });
        cases.push(CubeHeader {
            width: usize::MAX,
            height: usize::MAX,
            ..good.clone()
        });
        for file in ["cube.exr", "cube.hdr"] {
            let dir = test_dir(&format!("bad-header-{file}"));
            write_cube(&dir.join(file), &good, &mut |_| Ok(())).unwrap();
            fs::remove_file(dir.join(file)).unwrap();
            let _ = fs::remove_file(dir.join("cube.raw"));
            for h in &cases {
                let e = write_cube(&dir.join(file), h, &mut |_| Ok(())).unwrap_err();
                assert!(matches!(e, Error::BadArgument(_)), "{h:?}: {e:?}");
                assert!(listing(&dir).is_empty(), "{h:?}");
            }
        }
    }
}
