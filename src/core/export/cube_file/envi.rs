//! The ENVI writer of [`super::write_cube`]: a band-sequential `.raw` data file and its text
//! header. The layout is in the parent module's documentation.

use super::{envi_data_path, CubeHeader, RowBlock, ROWS_PER_BLOCK};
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

pub(super) fn write_envi(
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
