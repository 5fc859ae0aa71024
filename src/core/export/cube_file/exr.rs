//! The spectral OpenEXR writer of [`super::write_cube`]: one ZIP chunk of 16 rows at a time.
//! The channel layout and attributes are in the parent module's documentation.

use super::{
    exr_channel_name, status_legend, CubeHeader, RowBlock, SpectrumKind, EXR_EMISSIVE_UNITS,
    EXR_EMISSIVE_UNITS_ATTRIBUTE, EXR_LAYOUT_VERSION_ATTRIBUTE, EXR_RESIDUAL_CHANNEL,
    EXR_STATUS_CHANNEL, EXR_STATUS_CODES_ATTRIBUTE,
};
use crate::core::error::{Error, Result};
use crate::core::partial_file::{write_error, PartialFile};
use std::io::BufWriter;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Band(usize),
    Preview(usize),
    Status,
    Residual,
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
        .chain([
            (EXR_STATUS_CHANNEL.to_string(), Source::Status),
            (EXR_RESIDUAL_CHANNEL.to_string(), Source::Residual),
        ])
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
        .map(|(name, source)| {
            let kind = match source {
                Source::Status => SampleType::U32,
                _ => SampleType::F32,
            };
            ChannelDescription::named(Text::from(name.as_str()), kind)
        })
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
    h.own_attributes.other.insert(
        Text::from(EXR_STATUS_CODES_ATTRIBUTE),
        AttributeValue::Text(Text::from_slice_unchecked(status_legend().as_bytes())),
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
/// order, the row's `width` samples (all 4 bytes wide, f32 or the status's u32; native-endian, as the exr crate expects before it
/// compresses and converts to little-endian).
fn exr_block_bytes(block: &RowBlock, channels: &[(String, Source)]) -> Vec<u8> {
    let mut data = Vec::with_capacity(block.rows * block.width * channels.len() * 4);
    for r in 0..block.rows {
        for &(_, source) in channels {
            for x in 0..block.width {
                let p = r * block.width + x;
                let bytes = match source {
                    Source::Band(b) => block.spectra[p * block.bands + b].to_ne_bytes(),
                    Source::Preview(c) => block.preview[p * 3 + c].to_ne_bytes(),
                    Source::Status => block.status[p].to_ne_bytes(),
                    Source::Residual => block.relative_residual[p].to_ne_bytes(),
                };
                data.extend_from_slice(&bytes);
            }
        }
    }
    data
}

pub(super) fn write_exr(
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
