//! Images as linear RGB, whatever the file held.
//!
//! Integer files (PNG, JPEG, TIFF at 8 or 16 bits) are taken as sRGB-encoded and decoded with the
//! sRGB transfer function; float files (OpenEXR, Radiance HDR) are taken as linear already, as
//! those formats are by convention. Pixels are kept as linear sRGB in f32 (the image's own
//! precision; the solver works in f64). Non-finite float pixels are kept, counted and reported:
//! the solver refuses them per pixel rather than letting a NaN spread.
//!
//! The samples are kept at the file's own precision ([`PixelData`]): an 8-bit photo stays three
//! bytes a pixel, not twelve, and is decoded through a 256-entry table when a pixel is read. That
//! is what keeps browsing a 4096×2048 photo within a few times its decoded size.

use crate::core::error::ImageError;
use crate::core::spectra::srgb::{srgb_encode, LinearSrgb};
use std::path::Path;

/// How the file stored its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// sRGB-encoded integers of this many bits (8 or 16).
    Srgb {
        /// 8 or 16 bits per sample.
        bits: u8,
    },
    /// Linear floating point (EXR, HDR).
    LinearFloat,
}

/// A decoded image: linear-sRGB pixels, row by row from the top left.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearImage {
    /// Where it came from (a path or a built-in name), for titles and messages.
    pub name: String,
    /// Width in pixels (≥ 1).
    pub width: usize,
    /// Height in pixels (≥ 1).
    pub height: usize,
    /// The samples, row by row, three per pixel; read them as linear sRGB with [`LinearImage::linear`].
    pub data: PixelData,
    /// How many pixels hold NaN or ±∞ (only possible in float files).
    pub non_finite: usize,
    /// Spectral channels the file holds beside its RGB (a spectral OpenEXR, Fichet et al. 2021:
    /// `S0.<λ>nm` or `T.<λ>nm`). Only the RGB is read; [`LinearImage::input_note`] says so.
    pub spectral_channels: usize,
}

/// The samples of an image at the precision the file had, r, g, b per pixel.
#[derive(Debug, Clone, PartialEq)]
pub enum PixelData {
    /// sRGB-encoded 8-bit codes.
    Srgb8(Vec<u8>),
    /// sRGB-encoded 16-bit codes.
    Srgb16(Vec<u16>),
    /// Linear values (float files, rendered scenes).
    Linear(Vec<f32>),
}

impl PixelData {
    /// How these samples were stored.
    pub fn encoding(&self) -> Encoding {
        match self {
            PixelData::Srgb8(_) => Encoding::Srgb { bits: 8 },
            PixelData::Srgb16(_) => Encoding::Srgb { bits: 16 },
            PixelData::Linear(_) => Encoding::LinearFloat,
        }
    }

    /// Bytes held: the decoded image's size, against which memory use is judged.
    pub fn bytes(&self) -> usize {
        match self {
            PixelData::Srgb8(v) => v.len(),
            PixelData::Srgb16(v) => v.len() * 2,
            PixelData::Linear(v) => v.len() * 4,
        }
    }
}

/// The linear value of each 8-bit sRGB code.
pub fn srgb8_table() -> &'static [f32; 256] {
    use std::sync::OnceLock;
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| {
        std::array::from_fn(|v| crate::core::spectra::srgb::srgb_decode(v as f64 / 255.0) as f32)
    })
}

/// The linear value of each 16-bit sRGB code.
fn srgb16_table() -> &'static [f32] {
    use std::sync::OnceLock;
    static TABLE: OnceLock<Vec<f32>> = OnceLock::new();
    TABLE.get_or_init(|| {
        (0..65536)
            .map(|v| crate::core::spectra::srgb::srgb_decode(v as f64 / 65535.0) as f32)
            .collect()
    })
}

/// How many channels of an OpenEXR file are spectral by the Fichet et al. 2021 layout (`S0.`,
/// `S1.`, `S2.`, `S3.` or `T.` followed by a wavelength); 0 if the header cannot be read.
fn spectral_channels(bytes: &[u8]) -> usize {
    let Ok(meta) = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
    else {
        return 0;
    };
    meta.headers
        .iter()
        .flat_map(|h| h.channels.list.iter())
        .filter(|c| {
            let name = c.name.to_string();
            ["S0.", "S1.", "S2.", "S3.", "T."]
                .iter()
                .any(|p| name.starts_with(p) && name.ends_with("nm"))
        })
        .count()
}

/// Why an OpenEXR file is too large to decode, if it is. Its header declares the size; a damaged
/// or hostile header can declare a 117 440 513 × 6 image in a 3 KB file, and the decoder would then
/// ask for 34 GB and abort the process (the fuzz target `image` found this). So, before decoding,
/// each part must fit [`image::Limits`]' default allocation limit (512 MiB) twice over: the RGBA
/// f32 image the decoder returns (width × height × 16 bytes), and one decompressed block of every
/// channel (scan lines per block, or the tile, × width × bytes per pixel).
pub fn exr_size_problem(bytes: &[u8]) -> Option<String> {
    let limit = image::Limits::default().max_alloc.unwrap_or(u64::MAX) as u128;
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false).ok()?;
    for h in meta.headers.iter() {
        let (w, ht) = (h.layer_size.width() as u128, h.layer_size.height() as u128);
        let decoded = w * ht * 16;
        let block_pixels = match h.blocks {
            exr::meta::BlockDescription::Tiles(t) => t.tile_size.area() as u128,
            exr::meta::BlockDescription::ScanLines => {
                h.compression.scan_lines_per_block() as u128 * w
            }
        };
        let block = block_pixels * h.channels.bytes_per_pixel as u128;
        if decoded > limit || block > limit {
            return Some(format!(
                "its header declares a {w}×{ht} image of {} channels, {:.1} GB once decoded, \
                 beyond the {} MiB this program decodes (a damaged file?)",
                h.channels.list.len(),
                decoded.max(block) as f64 / 1e9,
                limit >> 20
            ));
        }
    }
    None
}

/// Why a JPEG file is incomplete, if it is: its last scan (after the last start-of-scan marker
/// FF DA) must be followed by the end-of-image marker FF D9. A file cut short (a failed download,
/// `head -c`) lacks it; the decoder itself does not say so, but fills the rest with grey.
pub fn truncated_jpeg(bytes: &[u8]) -> Option<String> {
    let marker = |m: u8| bytes.windows(2).rposition(|w| w[0] == 0xFF && w[1] == m);
    let Some(scan) = marker(0xDA) else {
        return Some("the JPEG has no image data (no start-of-scan marker)".into());
    };
    let ends = bytes[scan..].windows(2).any(|w| w == [0xFF, 0xD9]);
    (!ends).then(|| {
        format!(
            "the JPEG is truncated: its last scan has no end-of-image marker ({} bytes read); \
             the missing rows would be invented",
            bytes.len()
        )
    })
}

impl LinearImage {
    /// Reads and decodes an image file (PNG, JPEG, TIFF, OpenEXR, Radiance HDR). A JPEG that ends
    /// before its end-of-image marker is refused ([`truncated_jpeg`]): the decoder would fill the
    /// missing rows with a flat colour and call it an image.
    pub fn load(path: &Path) -> Result<Self, ImageError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| ImageError::Unreadable {
            file: file.clone(),
            why: e.to_string(),
        })?;
        Self::from_bytes(&file, &bytes)
    }

    /// Decodes an in-memory file named `name` (a file's contents, or the built-in scene).
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Self, ImageError> {
        let unreadable = |why: String| ImageError::Unreadable {
            file: name.into(),
            why,
        };
        let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| unreadable(e.to_string()))?;
        if reader.format() == Some(image::ImageFormat::Jpeg) {
            if let Some(why) = truncated_jpeg(bytes) {
                return Err(unreadable(why));
            }
        }
        let exr = reader.format() == Some(image::ImageFormat::OpenExr);
        if exr {
            if let Some(why) = exr_size_problem(bytes) {
                return Err(unreadable(why));
            }
        }
        let decoded = reader.decode().map_err(|e| unreadable(e.to_string()))?;
        let mut image = Self::from_owned(name, decoded)?;
        if exr {
            image.spectral_channels = spectral_channels(bytes);
        }
        Ok(image)
    }

    /// What a user must know about how the file was read, if anything: a spectral EXR is
    /// reconstructed from its RGB preview, not read as the spectra it holds.
    pub fn input_note(&self) -> Option<String> {
        (self.spectral_channels > 0).then(|| {
            format!(
                "{}: a spectral EXR ({} spectral channels); only its RGB is used, the spectra are \
                 reconstructed from it",
                self.name, self.spectral_channels
            )
        })
    }

    /// Converts a decoded image, choosing the transfer function from its sample type.
    pub fn from_dynamic(name: &str, img: &image::DynamicImage) -> Result<Self, ImageError> {
        Self::from_owned(name, img.clone())
    }

    /// [`LinearImage::from_dynamic`] without a copy when the samples are already RGB at their
    /// precision (an 8-bit RGB PNG is moved, not duplicated: at 4096×2048 that is 24 MiB saved).
    pub fn from_owned(name: &str, img: image::DynamicImage) -> Result<Self, ImageError> {
        use image::DynamicImage as D;
        let (w, h) = (img.width(), img.height());
        if w == 0 || h == 0 {
            return Err(ImageError::Empty {
                file: name.into(),
                width: w,
                height: h,
            });
        }
        let data = match img {
            D::ImageRgb32F(_) | D::ImageRgba32F(_) => PixelData::Linear(img.to_rgb32f().into_raw()),
            D::ImageLuma8(_) | D::ImageLumaA8(_) | D::ImageRgb8(_) | D::ImageRgba8(_) => {
                PixelData::Srgb8(img.to_rgb8().into_raw())
            }
            _ => PixelData::Srgb16(img.to_rgb16().into_raw()),
        };
        Ok(Self::from_data(name, w as usize, h as usize, data))
    }

    /// An image from its samples (`data` holds 3 × width × height of them).
    pub fn from_data(name: &str, width: usize, height: usize, data: PixelData) -> Self {
        let mut image = Self {
            name: name.into(),
            width,
            height,
            data,
            non_finite: 0,
            spectral_channels: 0,
        };
        if let PixelData::Linear(v) = &image.data {
            image.non_finite = v
                .chunks_exact(3)
                .filter(|p| p.iter().any(|x| !x.is_finite()))
                .count();
        }
        image
    }

    /// An image of linear-sRGB pixels (a rendered scene, a test).
    pub fn from_linear(name: &str, width: usize, height: usize, pixels: &[[f32; 3]]) -> Self {
        let flat = pixels.iter().flatten().copied().collect();
        Self::from_data(name, width, height, PixelData::Linear(flat))
    }

    /// How the file stored the samples.
    pub fn encoding(&self) -> Encoding {
        self.data.encoding()
    }

    /// The number of pixels.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True for an image without pixels (never, for one that loaded).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Pixel `i` (= y · width + x) as linear sRGB.
    #[inline]
    pub fn linear(&self, i: usize) -> [f32; 3] {
        match &self.data {
            PixelData::Srgb8(v) => {
                let t = srgb8_table();
                [
                    t[v[3 * i] as usize],
                    t[v[3 * i + 1] as usize],
                    t[v[3 * i + 2] as usize],
                ]
            }
            PixelData::Srgb16(v) => {
                let t = srgb16_table();
                [
                    t[v[3 * i] as usize],
                    t[v[3 * i + 1] as usize],
                    t[v[3 * i + 2] as usize],
                ]
            }
            PixelData::Linear(v) => [v[3 * i], v[3 * i + 1], v[3 * i + 2]],
        }
    }

    /// Every pixel as linear sRGB, row by row.
    pub fn linear_pixels(&self) -> impl Iterator<Item = [f32; 3]> + '_ {
        (0..self.len()).map(|i| self.linear(i))
    }

    /// The linear-sRGB pixel at (x, y), if inside the image.
    pub fn pixel(&self, x: usize, y: usize) -> Option<LinearSrgb> {
        (x < self.width && y < self.height)
            .then(|| LinearSrgb(self.linear(y * self.width + x).map(f64::from)))
    }

    /// The pixel's value as the file stored it: 0–255 or 0–65535 for sRGB files, the float for linear ones.
    pub fn file_value(&self, x: usize, y: usize) -> Option<[f64; 3]> {
        let lin = self.pixel(x, y)?;
        Some(match self.encoding() {
            Encoding::Srgb { bits } => {
                let max = ((1u32 << bits) - 1) as f64;
                lin.0.map(|v| (srgb_encode(v) * max).round())
            }
            Encoding::LinearFloat => lin.0,
        })
    }
}

/// The display form of one linear-sRGB pixel, 8-bit sRGB-encoded.
///
/// A pixel brighter than the display (a component above 1, as in HDR files or saturated lights)
/// is scaled down as a whole, which keeps its hue; negative components (colours outside the sRGB
/// gamut) are then clipped to 0. Non-finite pixels are shown black.
pub fn display_srgb8(p: [f32; 3]) -> [u8; 3] {
    if p.iter().any(|v| !v.is_finite()) {
        return [0; 3];
    }
    let peak = p.iter().fold(1.0f32, |m, &v| m.max(v));
    p.map(|v| encode8((v / peak).max(0.0)))
}

/// The one display rule for a colour's swatch, as for the image ([`display_srgb8`]: brighter than
/// the display scaled down whole, keeping its hue, then negatives clipped), and whether the
/// screen cannot show it as it is (a component below 0 or above 1 by more than 1e-9): the 450 nm
/// light is blue-violet on the image, and its swatch must be too, with a mark that it is not
/// exact (clipping each component on its own made it magenta).
pub fn display_srgb8_marked(rgb: [f64; 3]) -> ([u8; 3], bool) {
    const TOLERANCE: f64 = 1e-9;
    let outside = rgb
        .iter()
        .any(|&c| !(-TOLERANCE..=1.0 + TOLERANCE).contains(&c));
    (display_srgb8(rgb.map(|v| v as f32)), outside)
}

/// Linear [0, 1] → 8-bit sRGB through a 4096-entry table of the encoding function (the display
/// of a large image would otherwise spend most of its time in `powf`). Linear interpolation between
/// entries is within 0.5 of a code value of the exact encoding.
fn encode8(v: f32) -> u8 {
    use std::sync::OnceLock;
    const N: usize = 4096;
    static TABLE: OnceLock<Vec<f32>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..=N)
            .map(|i| (srgb_encode(i as f64 / N as f64) * 255.0) as f32)
            .collect()
    });
    let x = v.clamp(0.0, 1.0) * N as f32;
    let i = (x as usize).min(N - 1);
    let t = x - i as f32;
    (table[i] + t * (table[i + 1] - table[i])).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eight_bit_is_decoded_and_float_is_kept() {
        let rgb8 = image::RgbImage::from_pixel(2, 1, image::Rgb([255, 128, 0]));
        let img = LinearImage::from_dynamic("t", &image::DynamicImage::ImageRgb8(rgb8)).unwrap();
        assert_eq!(img.encoding(), Encoding::Srgb { bits: 8 });
        let p = img.pixel(1, 0).unwrap().0;
        assert!((p[0] - 1.0).abs() < 1e-6 && (p[1] - 0.2158605).abs() < 1e-6 && p[2] == 0.0);
        assert_eq!(img.file_value(0, 0).unwrap(), [255.0, 128.0, 0.0]);

        let mut f = image::Rgb32FImage::from_pixel(1, 1, image::Rgb([0.5, 2.0, -0.1]));
        f.put_pixel(0, 0, image::Rgb([f32::NAN, 0.0, 0.0]));
        let img = LinearImage::from_dynamic("f", &image::DynamicImage::ImageRgb32F(f)).unwrap();
        assert_eq!(img.encoding(), Encoding::LinearFloat);
        assert_eq!(img.non_finite, 1);
    }

    #[test]
    fn the_display_table_matches_the_encoding() {
        for i in 0..=10_000 {
            let v = i as f32 / 10_000.0;
            let exact = (srgb_encode(v as f64) * 255.0).round() as i32;
            assert!((encode8(v) as i32 - exact).abs() <= 1, "{v}");
        }
    }

    #[test]
    fn display_keeps_the_hue_of_bright_pixels() {
        assert_eq!(display_srgb8([0.5, 0.5, 0.5]), [188, 188, 188]);
        assert_eq!(display_srgb8([4.0, 2.0, -1.0]), [255, 188, 0]);
        assert_eq!(display_srgb8([f32::NAN, 0.0, 0.0]), [0, 0, 0]);
    }

    #[test]
    fn empty_and_unreadable_images_are_errors() {
        let empty = image::DynamicImage::ImageRgb8(image::RgbImage::new(0, 0));
        assert!(matches!(
            LinearImage::from_dynamic("e", &empty),
            Err(ImageError::Empty { .. })
        ));
        let e = LinearImage::from_bytes("junk.png", b"not an image").unwrap_err();
        assert!(e.to_string().starts_with("junk.png: cannot read the image"));
        let e = LinearImage::load(Path::new("/no/such/image.png")).unwrap_err();
        assert!(matches!(e, ImageError::Unreadable { .. }));
    }
}
