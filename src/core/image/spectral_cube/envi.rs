//! The ENVI reader of [`SpectralCube`]: what `metamer cube --out X.hdr` writes, and what most
//! hyperspectral cameras export: a text header `X.hdr` and the raw data beside it (`X.raw`,
//! `X.img`, `X.dat`, or `X` itself; `data file = NAME` in the header names another). The header's
//! keys read here:
//!
//! | key | meaning |
//! |-----|---------|
//! | `samples`, `lines`, `bands` | width, height, band count |
//! | `interleave` | `bsq` (band after band), `bil` (per row, band after band), `bip` (per pixel, band after band) |
//! | `data type` | 1 (u8), 2 (i16), 4 (f32), 5 (f64), 12 (u16) |
//! | `byte order` | 0 little-endian, 1 big-endian |
//! | `header offset` | bytes to skip at the data file's start |
//! | `wavelength`, `wavelength units` | one per band; nanometers (default), micrometers or millimeters |
//! | `reflectance scale factor` | what the stored numbers are divided by (integer cubes, e.g. 10000) |
//! | `spectrum kind` | `emission` or `reflectance` (metamer's own key; without it, reflectance, and a note says so) |
//!
//! The data is read a block at a time into the cube's array, so reading holds the cube once, not
//! twice. A header or a data file that does not add up (a missing key, a size that does not
//! match, a wavelength list of another length, wavelengths out of order) is refused with what was
//! found.

use super::{SpectralCube, SpectrumKind};
use crate::core::error::{Error, Result};
use std::collections::HashMap;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Whether the file at `path` starts like an ENVI header (its first line `ENVI`), as opposed to a
/// Radiance HDR picture of the same extension; false when it cannot be read.
pub fn starts_like_envi(path: &Path) -> bool {
    let mut start = [0u8; 4];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut start))
        .is_ok()
        && &start == b"ENVI"
}

/// A data file being read: any reader that can also seek (a file, bytes in memory).
trait ReadSeek: Read + Seek {}
impl<T: Read + Seek> ReadSeek for T {}

/// How an ENVI data file orders its numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Interleave {
    /// Band sequential: band 0's whole image, then band 1's, …
    Bsq,
    /// Band interleaved by line: row 0's band 0, row 0's band 1, …, then row 1.
    Bil,
    /// Band interleaved by pixel: pixel 0's bands, pixel 1's bands, …
    Bip,
}

/// An ENVI number type: its size in bytes and how to read one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DataType {
    U8,
    I16,
    F32,
    F64,
    U16,
}

impl DataType {
    fn of(code: u32) -> Option<Self> {
        Some(match code {
            1 => Self::U8,
            2 => Self::I16,
            4 => Self::F32,
            5 => Self::F64,
            12 => Self::U16,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    /// The number in `b` (`size()` bytes), big-endian when `big`.
    fn read(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                f64::from(if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                })
            }};
        }
        match self {
            Self::U8 => f64::from(b[0]),
            Self::I16 => num!(i16, 2),
            Self::U16 => num!(u16, 2),
            Self::F32 => num!(f32, 4),
            Self::F64 => num!(f64, 8),
        }
    }
}

/// The `key = value` pairs of an ENVI header's text (keys lower-cased; a `{…}` value may span
/// lines), after its first line `ENVI`.
fn header_fields(text: &str) -> Result<HashMap<String, String>> {
    let bad = |why: String| Error::BadArgument(format!("not an ENVI header: {why}"));
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some("ENVI") {
        return Err(bad("its first line is not `ENVI`".into()));
    }
    let mut fields = HashMap::new();
    let mut pending: Option<(String, String)> = None;
    for line in lines {
        if let Some((key, mut value)) = pending.take() {
            value.push(' ');
            value.push_str(line.trim());
            if value.contains('}') {
                fields.insert(key, value);
            } else {
                pending = Some((key, value));
            }
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            continue; // (blank lines and comments)
        };
        let (key, value) = (key.trim().to_ascii_lowercase(), value.trim().to_string());
        if value.starts_with('{') && !value.contains('}') {
            pending = Some((key, value));
        } else {
            fields.insert(key, value);
        }
    }
    if let Some((key, _)) = pending {
        return Err(bad(format!(
            "the value of `{key}` opens a `{{` that is never closed"
        )));
    }
    Ok(fields)
}

/// The items of a `{a, b, c}` value.
fn list(value: &str) -> Vec<String> {
    value
        .trim()
        .trim_start_matches('{')
        .trim_end_matches('}')
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// The data file of header `hdr`: `data file` if the header names one, else `X.raw`, `X.img`,
/// `X.dat` or `X` beside `X.hdr`, the first that exists.
fn data_path(hdr: &Path, fields: &HashMap<String, String>) -> Result<PathBuf> {
    if let Some(name) = fields.get("data file") {
        return Ok(hdr.with_file_name(name.trim()));
    }
    let candidates = [
        hdr.with_extension("raw"),
        hdr.with_extension("img"),
        hdr.with_extension("dat"),
        hdr.with_extension(""),
    ];
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            Error::BadArgument(format!(
                "{}: no data file beside the header (looked for {})",
                hdr.display(),
                candidates
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
}

impl SpectralCube {
    /// Reads the ENVI cube whose header is `hdr` (module doc).
    pub fn read_envi(hdr: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(hdr).map_err(|e| Error::read(hdr, e))?;
        Self::envi_with(hdr, &text, |fields| {
            let data = data_path(hdr, fields)?;
            let len = std::fs::metadata(&data)
                .map_err(|e| Error::read(&data, e))?
                .len();
            let file = std::fs::File::open(&data).map_err(|e| Error::read(&data, e))?;
            Ok((Box::new(std::io::BufReader::new(file)), len, data))
        })
    }

    /// An ENVI cube from its header's text and its data's bytes (the fuzz target's entry point;
    /// the same checks as [`SpectralCube::read_envi`], with the header named `cube.hdr`).
    pub fn envi_from_bytes(header: &str, data: &[u8]) -> Result<Self> {
        Self::envi_with(Path::new("cube.hdr"), header, |_| {
            let cursor: Box<dyn ReadSeek + '_> = Box::new(std::io::Cursor::new(data));
            Ok((cursor, data.len() as u64, PathBuf::from("cube.raw")))
        })
    }

    /// Reads the cube of header `text` (named `hdr` in errors), its data opened by `open` from
    /// the header's fields: a reader, its length in bytes and its name.
    fn envi_with<'a>(
        hdr: &Path,
        text: &str,
        open: impl FnOnce(&HashMap<String, String>) -> Result<(Box<dyn ReadSeek + 'a>, u64, PathBuf)>,
    ) -> Result<Self> {
        let in_file = |e: Error| Error::BadArgument(format!("{}: {e}", hdr.display()));
        let fields = header_fields(text).map_err(in_file)?;
        let number = |key: &str| -> Result<usize> {
            let value = fields
                .get(key)
                .ok_or_else(|| in_file(Error::BadArgument(format!("the header has no `{key}`"))))?;
            value.trim().parse::<usize>().map_err(|_| {
                in_file(Error::BadArgument(format!(
                    "`{key} = {value}` is not a whole number"
                )))
            })
        };
        let (width, height, bands) = (number("samples")?, number("lines")?, number("bands")?);
        if width == 0 || height == 0 || bands == 0 {
            return Err(in_file(Error::BadArgument(format!(
                "an empty cube: {width} samples, {height} lines, {bands} bands"
            ))));
        }
        let code = number("data type")?;
        let dtype = DataType::of(code as u32).ok_or_else(|| {
            in_file(Error::BadArgument(format!(
                "data type {code}: read are 1 (8-bit), 2 (16-bit signed), 4 (32-bit float), \
                 5 (64-bit float) and 12 (16-bit unsigned)"
            )))
        })?;
        let interleave = match fields
            .get("interleave")
            .map(|s| s.trim().to_ascii_lowercase())
        {
            None => Interleave::Bsq,
            Some(s) if s == "bsq" => Interleave::Bsq,
            Some(s) if s == "bil" => Interleave::Bil,
            Some(s) if s == "bip" => Interleave::Bip,
            Some(s) => {
                return Err(in_file(Error::BadArgument(format!(
                    "interleave `{s}`: read are bsq, bil and bip"
                ))))
            }
        };
        let big = match fields.get("byte order").map(|s| s.trim()) {
            None | Some("0") => false,
            Some("1") => true,
            Some(s) => {
                return Err(in_file(Error::BadArgument(format!(
                    "byte order `{s}`: 0 (little-endian) or 1 (big-endian)"
                ))))
            }
        };
        let offset = if fields.contains_key("header offset") {
            number("header offset")?
        } else {
            0
        };
        let wavelengths_nm = wavelengths(&fields, bands).map_err(in_file)?;
        let scale = match fields.get("reflectance scale factor") {
            None => 1.0,
            Some(s) => match s.trim().parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => v,
                _ => {
                    return Err(in_file(Error::BadArgument(format!(
                        "`reflectance scale factor = {s}` is not a positive number"
                    ))))
                }
            },
        };
        let size = dtype.size();
        let count = width
            .checked_mul(height)
            .and_then(|n| n.checked_mul(bands))
            .ok_or_else(|| in_file(Error::BadArgument("the cube's size overflows".into())))?;
        let needed = (count as u64)
            .checked_mul(size as u64)
            .and_then(|n| n.checked_add(offset as u64))
            .ok_or_else(|| in_file(Error::BadArgument("the cube's size overflows".into())))?;
        let (mut file, found, data) = open(&fields)?;
        if found != needed {
            return Err(Error::BadArgument(format!(
                "{}: holds {found} bytes; the header's {width} × {height} × {bands} values of \
                 {size} byte(s) after an offset of {offset} need {needed}",
                data.display()
            )));
        }
        file.seek(SeekFrom::Start(offset as u64))
            .map_err(|e| Error::read(&data, e))?;
        let mut values = vec![0.0f32; count];
        // The file's k-th number, as (pixel, band): bsq k = b·H·W + y·W + x, bil k = y·B·W + b·W
        // + x, bip k = (y·W + x)·B + b.
        let place = |k: usize| -> usize {
            let (pixel, band) = match interleave {
                Interleave::Bsq => (k % (width * height), k / (width * height)),
                Interleave::Bil => {
                    let (y, rest) = (k / (bands * width), k % (bands * width));
                    (y * width + rest % width, rest / width)
                }
                Interleave::Bip => (k / bands, k % bands),
            };
            pixel * bands + band
        };
        let mut buffer = vec![0u8; size * (1 << 16)];
        let mut k = 0;
        while k < count {
            let n = (count - k).min(1 << 16);
            file.read_exact(&mut buffer[..n * size])
                .map_err(|e| Error::read(&data, e))?;
            for (i, bytes) in buffer[..n * size].chunks_exact(size).enumerate() {
                values[place(k + i)] = (dtype.read(bytes, big) / scale) as f32;
            }
            k += n;
        }
        let mut notes = Vec::new();
        let kind = match fields
            .get("spectrum kind")
            .map(|s| s.trim().to_ascii_lowercase())
            .as_deref()
        {
            Some("emission") => SpectrumKind::Emission,
            Some("reflectance") => SpectrumKind::Reflectance,
            None => {
                notes.push(format!(
                    "{}: the header has no `spectrum kind`; read as reflectance (what camera \
                     cubes calibrated to a white reference hold)",
                    hdr.display()
                ));
                SpectrumKind::Reflectance
            }
            Some(other) => {
                return Err(in_file(Error::BadArgument(format!(
                    "`spectrum kind = {other}`: emission or reflectance"
                ))))
            }
        };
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

/// The header's wavelengths in nm, one per band, increasing.
fn wavelengths(fields: &HashMap<String, String>, bands: usize) -> Result<Vec<f64>> {
    let bad = Error::BadArgument;
    let given = fields.get("wavelength").ok_or_else(|| {
        bad("the header has no `wavelength` list: a spectral cube needs one".into())
    })?;
    let unit = match fields
        .get("wavelength units")
        .map(|u| u.trim().to_ascii_lowercase())
        .as_deref()
    {
        None | Some("nanometers" | "nanometer" | "nm") => 1.0,
        Some("micrometers" | "micrometer" | "microns" | "micron" | "um" | "µm") => 1e3,
        Some("millimeters" | "millimeter" | "mm") => 1e6,
        Some(u) => {
            return Err(bad(format!(
                "wavelength units `{u}`: read are nanometers, micrometers and millimeters"
            )))
        }
    };
    let items = list(given);
    if items.len() != bands {
        return Err(bad(format!(
            "{} wavelengths for {bands} bands",
            items.len()
        )));
    }
    let nm: Vec<f64> = items
        .iter()
        .map(|s| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .map(|v| v * unit)
                .ok_or_else(|| bad(format!("wavelength `{s}` is not a positive number")))
        })
        .collect::<Result<_>>()?;
    if let Some(w) = nm.windows(2).find(|w| w[1] <= w[0]) {
        return Err(bad(format!(
            "the wavelengths must increase: {} nm is followed by {} nm",
            w[0], w[1]
        )));
    }
    Ok(nm)
}
