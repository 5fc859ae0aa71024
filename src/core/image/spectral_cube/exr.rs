//! The spectral OpenEXR reader of [`SpectralCube`]: the layout of Fichet, Pacanowski & Wilkie
//! 2021, "An OpenEXR Layout for Spectral Images" (what colour-science's
//! `write_spectral_image_Fichet2021` and `metamer cube --out X.exr` write).
//!
//! A spectral channel's name is a prefix, a dot, the wavelength with a comma as decimal mark and
//! its unit: `T.550,000000nm` (a reflectance, "transmission" in the paper), `S0.550nm` (the
//! unpolarised emission). Units of length are read (`nm`, `um`/`µm`, `mm`, `pm`, `m`); bands
//! given as frequencies (`Hz`, `THz`, …) are refused. What else such a file may hold is reported
//! in the cube's notes and left out: the RGB preview and other channels, the polarised components
//! `S1`–`S3`, the re-radiation channels of a bispectral reflectance (`T.<λi>nm.<λo>nm`), and the
//! emission of a file that also holds a reflectance (the reflectance is read).
//!
//! The file is read chunk by chunk (`exr::block`), each decompressed chunk's lines placed in the
//! cube's array, so the cube is held once. Before the array is made, its declared size must fit
//! [`super::MAX_VALUES`] and be plausible for the file's size (no chunk expands more than ZIP's
//! ~1032:1), so a damaged header cannot ask for gigabytes.

use super::{check_increasing, check_size, SpectralCube, SpectrumKind};
use crate::core::error::{Error, Result};
use std::path::Path;

/// The most a chunk of an EXR can expand when decompressed (deflate's limit is 1032:1), with room.
const MAX_EXPANSION: u64 = 1100;

/// One spectral channel of the file: where it is in the header's list and its wavelength.
struct Band {
    channel: usize,
    nm: f64,
}

/// What a channel's name says it holds.
enum ChannelName {
    /// A spectral channel: its prefix (`T`, `S0`…`S3`) and wavelength in nm.
    Spectral(String, f64),
    /// A bispectral re-radiation channel `T.<λi>nm.<λo>nm`.
    Reradiation,
    /// A band given as a frequency.
    Frequency(String),
    /// Anything else (`R`, `G`, `B`, `A`, `metamer.status`, …).
    Other,
}

/// Reads a channel name of the layout (module doc).
fn channel_name(name: &str) -> ChannelName {
    let Some((prefix, rest)) = name.split_once('.') else {
        return ChannelName::Other;
    };
    if !["T", "S0", "S1", "S2", "S3"].contains(&prefix) {
        return ChannelName::Other;
    }
    let number_end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == ','))
        .unwrap_or(rest.len());
    let (number, unit) = rest.split_at(number_end);
    let Ok(value) = number.replace(',', ".").parse::<f64>() else {
        return ChannelName::Other;
    };
    if prefix == "T" && unit.contains('.') {
        return ChannelName::Reradiation;
    }
    let scale = match unit {
        "nm" => 1.0,
        "um" | "µm" | "μm" => 1e3,
        "mm" => 1e6,
        "pm" => 1e-3,
        "m" => 1e9,
        u if u.ends_with("Hz") => return ChannelName::Frequency(name.to_string()),
        _ => return ChannelName::Other,
    };
    let nm = value * scale;
    if nm.is_finite() && nm > 0.0 {
        ChannelName::Spectral(prefix.to_string(), nm)
    } else {
        ChannelName::Other
    }
}

/// Whether the EXR at `path` has a spectral channel (`T.<λ>` or `S0.<λ>`) in its first part; false
/// when its header cannot be read.
pub fn has_spectral_channels(path: &Path) -> bool {
    let Ok(meta) = ::exr::meta::MetaData::read_from_file(path, false) else {
        return false;
    };
    meta.headers.first().is_some_and(|h| {
        h.channels.list.iter().any(|c| {
            matches!(channel_name(&c.name.to_string()), ChannelName::Spectral(p, _) if p == "T" || p == "S0")
        })
    })
}

impl SpectralCube {
    /// Reads a spectral OpenEXR (module doc).
    pub fn read_exr(path: &Path) -> Result<Self> {
        let file_len = std::fs::metadata(path)
            .map_err(|e| Error::read(path, e))?
            .len();
        let file = std::fs::File::open(path).map_err(|e| Error::read(path, e))?;
        Self::exr_from(
            std::io::BufReader::new(file),
            file_len,
            &path.display().to_string(),
        )
    }

    /// A spectral OpenEXR from its bytes (the fuzz target's entry point), named `name` in errors.
    pub fn exr_from_bytes(name: &str, bytes: &[u8]) -> Result<Self> {
        Self::exr_from(std::io::Cursor::new(bytes), bytes.len() as u64, name)
    }

    /// Reads a spectral OpenEXR of `file_len` bytes from `source`, named `shown` in errors.
    fn exr_from(
        source: impl std::io::Read + std::io::Seek + Send,
        file_len: u64,
        shown: &str,
    ) -> Result<Self> {
        use ::exr::block::reader::ChunksReader;
        let shown = shown.to_string();
        let bad = |why: String| Error::BadArgument(format!("{shown}: {why}"));
        let reader = ::exr::block::read(source, false)
            .map_err(|e| bad(format!("not a readable OpenEXR file ({e})")))?;
        let meta = reader.meta_data().clone();
        let header = meta
            .headers
            .first()
            .ok_or_else(|| bad("the file has no image part".into()))?;
        let mut notes = Vec::new();
        if meta.headers.len() > 1 {
            notes.push(format!(
                "{shown}: {} parts; the first is read",
                meta.headers.len()
            ));
        }
        // Sort the channels into the layout's kinds.
        let (mut reflective, mut emissive, mut others) = (Vec::new(), Vec::new(), Vec::new());
        let (mut polarised, mut reradiation) = (0usize, 0usize);
        for (i, c) in header.channels.list.iter().enumerate() {
            let name = c.name.to_string();
            match channel_name(&name) {
                ChannelName::Spectral(p, nm) if p == "T" => {
                    reflective.push(Band { channel: i, nm })
                }
                ChannelName::Spectral(p, nm) if p == "S0" => emissive.push(Band { channel: i, nm }),
                ChannelName::Spectral(..) => polarised += 1,
                ChannelName::Reradiation => reradiation += 1,
                ChannelName::Frequency(name) => {
                    return Err(bad(format!(
                        "channel `{name}` gives its band as a frequency; only wavelengths \
                         (nm, um, mm, pm, m) are read"
                    )))
                }
                ChannelName::Other => others.push(name),
            }
        }
        let (kind, mut bands) = if !reflective.is_empty() {
            if !emissive.is_empty() {
                notes.push(format!(
                    "{shown}: holds a reflectance (T.*) and an emission (S0.*); the reflectance \
                     is read"
                ));
            }
            (SpectrumKind::Reflectance, reflective)
        } else if !emissive.is_empty() {
            (SpectrumKind::Emission, emissive)
        } else {
            return Err(bad(format!(
                "no spectral channels (T.<λ>nm or S0.<λ>nm, Fichet et al. 2021); its channels: {}",
                if others.is_empty() {
                    "none".to_string()
                } else {
                    others.join(", ")
                }
            )));
        };
        if polarised > 0 {
            notes.push(format!(
                "{shown}: the {polarised} polarised channel(s) S1–S3 are left out; S0 is the \
                 unpolarised emission"
            ));
        }
        if reradiation > 0 {
            notes.push(format!(
                "{shown}: a bispectral reflectance; its {reradiation} re-radiation channel(s) \
                 T.<λi>nm.<λo>nm are left out, the diagonal T.<λ>nm is read"
            ));
        }
        if !others.is_empty() {
            notes.push(format!(
                "{shown}: {} other channel(s) left out ({})",
                others.len(),
                others.join(", ")
            ));
        }
        bands.sort_by(|a, b| a.nm.total_cmp(&b.nm));
        let wavelengths_nm: Vec<f64> = bands.iter().map(|b| b.nm).collect();
        check_increasing(&shown, &wavelengths_nm)?;
        let (width, height) = (header.layer_size.width(), header.layer_size.height());
        let count = check_size(&shown, width, height, bands.len())?;
        let declared = count as u64 * 4;
        if declared > file_len.saturating_mul(MAX_EXPANSION).max(64 << 20) {
            return Err(bad(format!(
                "its header declares {width} × {height} pixels × {} bands ({declared} bytes) \
                 in a file of {file_len} bytes (a damaged file?)",
                bands.len()
            )));
        }
        // band_of[channel] = the cube band that channel fills, if any.
        let mut band_of = vec![None; header.channels.list.len()];
        for (b, band) in bands.iter().enumerate() {
            band_of[band.channel] = Some(b);
        }
        let channels = header.channels.clone();
        let n_bands = bands.len();
        let mut values = vec![0.0f32; count];
        let chunks = reader
            .all_chunks(false)
            .map_err(|e| bad(format!("unreadable chunk table ({e})")))?;
        chunks
            .decompress_parallel(false, |_, block| {
                if block.index.layer != 0 || block.index.level != ::exr::math::Vec2(0, 0) {
                    return Ok(()); // (other parts, smaller mip levels)
                }
                for line in block.lines(&channels) {
                    let at = line.location;
                    let Some(b) = band_of.get(at.channel).copied().flatten() else {
                        continue;
                    };
                    let (x0, y) = (at.position.x(), at.position.y());
                    if y >= height || x0 + at.sample_count > width {
                        return Err(::exr::error::Error::Invalid(
                            "a line outside the image".into(),
                        ));
                    }
                    let first = (y * width + x0) * n_bands + b;
                    let mut put = |i: usize, v: f32| values[first + i * n_bands] = v;
                    match channels.list[at.channel].sample_type {
                        ::exr::meta::attribute::SampleType::F32 => {
                            for (i, v) in line.read_samples::<f32>().enumerate() {
                                put(i, v?);
                            }
                        }
                        ::exr::meta::attribute::SampleType::F16 => {
                            for (i, v) in line.read_samples::<::exr::prelude::f16>().enumerate() {
                                put(i, v?.to_f32());
                            }
                        }
                        ::exr::meta::attribute::SampleType::U32 => {
                            for (i, v) in line.read_samples::<u32>().enumerate() {
                                put(i, v? as f32);
                            }
                        }
                    }
                }
                Ok(())
            })
            .map_err(|e| bad(format!("its pixel data cannot be read ({e})")))?;
        Ok(SpectralCube {
            width,
            height,
            wavelengths_nm,
            values,
            kind,
            notes,
        })
    }
}
