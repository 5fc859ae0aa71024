//! The ENVI writer of [`super::write_cube`]: a band-sequential `.raw` data file and its text
//! header. The layout is in the parent module's documentation.

use super::{
    envi_data_path, envi_status_path, status_legend, CubeHeader, RowBlock, ROWS_PER_BLOCK,
};
use crate::core::error::{Error, Result};
use crate::core::partial_file::{write_error, PartialFile};
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;

/// The text of the ENVI header (the layout is in the parent module's documentation).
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

/// The text of the status side file's header: two f32 bands, status code and relative residual,
/// of the same samples and lines as the cube (layout in the parent module's documentation).
pub fn envi_status_header_text(header: &CubeHeader) -> String {
    format!(
        "ENVI\n\
         description = {{per-pixel status of the spectral cube beside this file}}\n\
         samples = {}\n\
         lines = {}\n\
         bands = 2\n\
         header offset = 0\n\
         file type = ENVI Standard\n\
         data type = 4\n\
         interleave = bsq\n\
         byte order = 0\n\
         band names = {{ status, relative residual }}\n\
         status codes = {{{}}}\n",
        header.width,
        header.height,
        status_legend(),
    )
}

/// Writes `values` (one row block's plane of one band) at band `band` of a BSQ file of
/// `height` × `width`, from the block's first row `y0`.
fn write_band_rows(
    file: &mut std::fs::File,
    path: &Path,
    (band, y0, height, width): (usize, usize, usize, usize),
    values: impl Iterator<Item = f32>,
    bytes: &mut Vec<u8>,
) -> Result<()> {
    bytes.clear();
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let offset = ((band as u64) * (height as u64) + y0 as u64) * (width as u64) * 4;
    file.seek(SeekFrom::Start(offset))
        .and_then(|_| file.write_all(bytes))
        .map_err(|e| write_error(path, e))
}

pub(super) fn write_envi(
    path: &Path,
    header: &CubeHeader,
    fill: &mut dyn FnMut(&mut RowBlock) -> Result<()>,
) -> Result<()> {
    let data_path = envi_data_path(path);
    let status_path = envi_status_path(path);
    let status_data_path = envi_data_path(&status_path);
    let (data_partial, mut data) = PartialFile::create(&data_path)?;
    let (status_data_partial, mut status_data) = PartialFile::create(&status_data_path)?;
    let (status_partial, mut status_text) = PartialFile::create(&status_path)?;
    let (header_partial, mut text) = PartialFile::create(path)?;
    let (width, height, bands) = (header.width, header.height, header.bands());
    let plane = (width as u64) * (height as u64) * 4;
    data.set_len(plane * bands as u64)
        .map_err(|e| write_error(&data_path, e))?;
    status_data
        .set_len(plane * 2)
        .map_err(|e| write_error(&status_data_path, e))?;

    let mut block = RowBlock::new(width, bands);
    let mut band_bytes: Vec<u8> = Vec::with_capacity(ROWS_PER_BLOCK * width * 4);
    for y0 in (0..height).step_by(ROWS_PER_BLOCK) {
        block.reset(y0, ROWS_PER_BLOCK.min(height - y0));
        fill(&mut block)?;
        block.check_sizes()?;
        let pixels = block.rows * width;
        for b in 0..bands {
            let values = (0..pixels).map(|p| block.spectra[p * bands + b]);
            let at = (b, y0, height, width);
            write_band_rows(&mut data, &data_path, at, values, &mut band_bytes)?;
        }
        // Codes are small integers, exact in f32.
        let codes = block.status.iter().map(|&c| c as f32);
        let at = (0, y0, height, width);
        write_band_rows(
            &mut status_data,
            &status_data_path,
            at,
            codes,
            &mut band_bytes,
        )?;
        let residuals = block.relative_residual.iter().copied();
        let at = (1, y0, height, width);
        write_band_rows(
            &mut status_data,
            &status_data_path,
            at,
            residuals,
            &mut band_bytes,
        )?;
    }
    text.write_all(envi_header_text(header).as_bytes())
        .map_err(|e| write_error(path, e))?;
    status_text
        .write_all(envi_status_header_text(header).as_bytes())
        .map_err(|e| write_error(&status_path, e))?;

    data_partial.place(data)?;
    status_data_partial.place(status_data)?;
    status_partial.place(status_text)?;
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
