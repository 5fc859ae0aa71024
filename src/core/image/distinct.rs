//! The distinct colours of an image, or of part of it, and which one each pixel is.
//!
//! An image has far fewer distinct colours than pixels, so an image-scale reconstruction solves each
//! colour once ([`crate::core::image::engine`]) and reads every pixel through its palette entry. Two
//! ways of grouping, chosen by the image's precision:
//!
//! - **8-bit sRGB** ([`Palette`] of codes): a colour is a 24-bit code r·2¹⁶ + g·2⁸ + b. The set of
//!   codes present is a bitmap of 2²⁴ bits (2 MiB) with a running count per 64-bit word; the entry
//!   of a code is its rank, the number of present codes below it:
//!   `entry(code) = rank[code / 64] + popcount(word[code / 64] & (2^(code mod 64) − 1))`.
//!   No per-pixel index and no colour list are stored: the image is the index, which keeps a
//!   4096×2048 photo with 2.5 M colours within a few MiB beyond its own 24 MiB.
//! - **16-bit and float** (a listed palette): the pixels' (key, position) pairs sorted by key, each
//!   run of equal keys one entry, and a per-pixel entry index.
//!
//! **Scale invariance.** Under a homogeneous constraint (none, or S ≥ 0) the cycle from S₀ = 0 is
//! equivariant under positive scaling, in exact arithmetic: for a target k·t every iterate is k
//! times the iterate for t, because each correction k_c is linear in the residual and
//! max(0, k·x) = k·max(0, x) for k > 0 (in floating point, up to rounding; and the stopping step
//! can differ, which is why the result is checked per pixel, below).
//! So colours on one ray through black are one problem: a listed palette then groups colours by
//! direction, c / max|cᵢ| (its f32 bit pattern), keeps the brightest colour of the ray as the
//! entry, and a pixel reads the entry's spectrum times k = max|cᵢ(pixel)| / max|cᵢ(entry)| ≤ 1.
//! That the scaled spectrum reaches the pixel's own colour is checked per pixel, from the entry's
//! achieved colour (the response is linear: achieved(k·S) = k·achieved(S)); a pixel that misses
//! is solved on its own. Scaling by k ≤ 1 divides the residual by at least as much as an absolute
//! ε allows, and leaves a relative residual unchanged, so the check mostly catches the rounding of
//! the direction key. 8-bit codes are not grouped this way: sRGB-encoded codes lie on one ray in
//! linear light only when they are neutral or all within the linear toe (codes ≤ 10), too few to
//! pay for a direction map over millions of colours. (16-bit codes are grouped; the same argument
//! says few of them merge, which costs only the check.)

use crate::core::image::linear::{srgb8_table, LinearImage, PixelData};
use rayon::prelude::*;

/// The pixels a palette covers: every `stride`-th pixel of a rectangle of the image, in each
/// direction (stride > 1 gives a view-resolution preview).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct View {
    /// Left column of the rectangle in the image.
    pub x0: usize,
    /// Top row.
    pub y0: usize,
    /// Columns in the view (after the stride).
    pub width: usize,
    /// Rows in the view.
    pub height: usize,
    /// Every `stride`-th pixel in each direction.
    pub stride: usize,
}

impl View {
    /// The whole image at full resolution.
    pub fn whole(image: &LinearImage) -> Self {
        Self::strided(image, 1)
    }

    /// The whole image, every `stride`-th pixel (stride 0 is taken as 1).
    pub fn strided(image: &LinearImage, stride: usize) -> Self {
        let stride = stride.max(1);
        Self {
            x0: 0,
            y0: 0,
            width: image.width.div_ceil(stride),
            height: image.height.div_ceil(stride),
            stride,
        }
    }

    /// Rows `y0 .. y0 + rows` of the image at full resolution (a block of an export).
    pub fn rows(image: &LinearImage, y0: usize, rows: usize) -> Self {
        Self {
            x0: 0,
            y0,
            width: image.width,
            height: rows.min(image.height.saturating_sub(y0)),
            stride: 1,
        }
    }

    /// A rectangle of the image at full resolution (assumed inside it).
    pub fn rect(x0: usize, y0: usize, width: usize, height: usize) -> Self {
        Self {
            x0,
            y0,
            width,
            height,
            stride: 1,
        }
    }

    /// Pixels in the view.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True when the view holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The image index (y · image width + x) of view pixel `j` (row-major in the view).
    #[inline]
    pub fn image_index(&self, image_width: usize, j: usize) -> usize {
        let (u, v) = (j % self.width, j / self.width);
        (self.y0 + v * self.stride) * image_width + self.x0 + u * self.stride
    }
}

/// A pixel's palette entry and the factor its spectrum is the entry's times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lookup {
    /// The entry; [`INVALID`] for a pixel that cannot be a target (NaN or ±∞).
    pub entry: u32,
    /// k: the pixel's colour is k times the entry's (1 unless grouped by direction).
    pub scale: f64,
    /// True when the pixel's colour is the entry's own, bit for bit (always, unless grouped by
    /// direction): its spectrum needs no scaling and no check.
    pub same: bool,
}

/// The entry of a pixel that has no palette entry (a non-finite colour).
pub const INVALID: u32 = u32::MAX;

/// The distinct colours of a [`View`] of an image.
#[derive(Debug, Clone)]
pub struct Palette {
    /// The pixels covered.
    pub view: View,
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    /// 8-bit codes: presence bitmap over 2²⁴ codes, and the number of codes present below each word.
    Codes { words: Vec<u64>, rank: Vec<u32> },
    /// Every distinct key once (the ray's brightest colour when `by_direction`), and each view
    /// pixel's entry.
    Listed {
        colours: Vec<[f32; 3]>,
        index: Vec<u32>,
        by_direction: bool,
    },
}

/// Words in the 8-bit bitmap (2²⁴ codes / 64).
const CODE_WORDS: usize = 1 << 18;

/// The 24-bit code of pixel `i` of 8-bit samples.
#[inline]
fn code(samples: &[u8], i: usize) -> u32 {
    (samples[3 * i] as u32) << 16 | (samples[3 * i + 1] as u32) << 8 | samples[3 * i + 2] as u32
}

/// max |cᵢ|: the scale of a colour along its ray.
#[inline]
fn magnitude(c: [f32; 3]) -> f32 {
    c[0].abs().max(c[1].abs()).max(c[2].abs())
}

impl Palette {
    /// The palette of `view`. `by_direction` groups colours on one ray through black (only valid
    /// under a homogeneous constraint; see the module doc); it is ignored for 8-bit images.
    pub fn of(image: &LinearImage, view: View, by_direction: bool) -> Self {
        let kind = match &image.data {
            PixelData::Srgb8(samples) => {
                let mut words = vec![0u64; CODE_WORDS];
                for j in 0..view.len() {
                    let c = code(samples, view.image_index(image.width, j));
                    words[(c >> 6) as usize] |= 1u64 << (c & 63);
                }
                let mut rank = Vec::with_capacity(CODE_WORDS);
                let mut below = 0u32;
                for w in &words {
                    rank.push(below);
                    below += w.count_ones();
                }
                Kind::Codes { words, rank }
            }
            _ => {
                // Sort (key, pixel) pairs and number the runs of equal keys: 16 bytes a pixel for
                // the sort, freed before solving, where a hash map of as many colours would hold
                // about twice that for as long as the palette lives.
                let key_of = |c: [f32; 3]| {
                    let m = magnitude(c);
                    if by_direction && m > 0.0 {
                        c.map(|v| ((v as f64 / m as f64) as f32).to_bits())
                    } else {
                        c.map(f32::to_bits)
                    }
                };
                let mut keyed: Vec<([u32; 3], u32)> = (0..view.len())
                    .into_par_iter()
                    .filter_map(|j| {
                        let c = image.linear(view.image_index(image.width, j));
                        c.iter()
                            .all(|v| v.is_finite())
                            .then(|| (key_of(c), j as u32))
                    })
                    .collect();
                keyed.par_sort_unstable_by_key(|&(k, _)| k);
                let distinct = keyed.chunk_by(|a, b| a.0 == b.0).count();
                let mut colours = Vec::with_capacity(distinct);
                let mut index = vec![INVALID; view.len()];
                for run in keyed.chunk_by(|a, b| a.0 == b.0) {
                    let entry = colours.len() as u32;
                    // The ray's brightest colour is the one solved (module doc: k ≤ 1).
                    let mut best = image.linear(view.image_index(image.width, run[0].1 as usize));
                    for &(_, j) in run {
                        index[j as usize] = entry;
                        if by_direction {
                            let c = image.linear(view.image_index(image.width, j as usize));
                            if magnitude(c) > magnitude(best) {
                                best = c;
                            }
                        }
                    }
                    colours.push(best);
                }
                Kind::Listed {
                    colours,
                    index,
                    by_direction,
                }
            }
        };
        Self { view, kind }
    }

    /// Distinct entries (the colours to solve).
    pub fn len(&self) -> usize {
        match &self.kind {
            Kind::Codes { words, rank } => {
                (rank[CODE_WORDS - 1] + words[CODE_WORDS - 1].count_ones()) as usize
            }
            Kind::Listed { colours, .. } => colours.len(),
        }
    }

    /// True when there is nothing to solve.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when entries stand for rays (pixels read a scaled spectrum that must be checked).
    pub fn by_direction(&self) -> bool {
        matches!(
            self.kind,
            Kind::Listed {
                by_direction: true,
                ..
            }
        )
    }

    /// The entry of view pixel `j` and its scale.
    #[inline]
    pub fn lookup(&self, image: &LinearImage, j: usize) -> Lookup {
        match (&self.kind, &image.data) {
            (Kind::Codes { words, rank }, PixelData::Srgb8(samples)) => {
                let c = code(samples, self.view.image_index(image.width, j));
                let (w, bit) = ((c >> 6) as usize, c & 63);
                let below = (words[w] & ((1u64 << bit) - 1)).count_ones();
                Lookup {
                    entry: rank[w] + below,
                    scale: 1.0,
                    same: true,
                }
            }
            (
                Kind::Listed {
                    colours,
                    index,
                    by_direction,
                },
                _,
            ) => {
                let entry = index[j];
                if !*by_direction || entry == INVALID {
                    return Lookup {
                        entry,
                        scale: 1.0,
                        same: true,
                    };
                }
                let rep = colours[entry as usize];
                let own = image.linear(self.view.image_index(image.width, j));
                let same = own.map(f32::to_bits) == rep.map(f32::to_bits);
                let m = magnitude(rep) as f64;
                let scale = if same || m == 0.0 {
                    1.0
                } else {
                    magnitude(own) as f64 / m
                };
                Lookup { entry, scale, same }
            }
            (Kind::Codes { .. }, _) => unreachable!("a code palette is built from 8-bit samples"),
        }
    }

    /// The colours (linear sRGB) of entries `first .. first + count`, appended to `out`.
    ///
    /// For 8-bit codes the word holding entry `first` is found by binary search over the running
    /// counts, then the present codes are read off the bitmap in order.
    pub fn colours_from(&self, first: usize, count: usize, out: &mut Vec<[f32; 3]>) {
        if count == 0 {
            return;
        }
        match &self.kind {
            Kind::Listed { colours, .. } => out.extend_from_slice(&colours[first..first + count]),
            Kind::Codes { words, rank } => {
                let table = srgb8_table();
                let mut w = rank.partition_point(|&r| r as usize <= first) - 1;
                let mut bits = words[w];
                for _ in 0..first - rank[w] as usize {
                    bits &= bits - 1;
                }
                let mut left = count;
                while left > 0 {
                    while bits == 0 {
                        w += 1;
                        bits = words[w];
                    }
                    let c = (w as u32) << 6 | bits.trailing_zeros();
                    bits &= bits - 1;
                    out.push([
                        table[(c >> 16) as usize],
                        table[(c >> 8 & 255) as usize],
                        table[(c & 255) as usize],
                    ]);
                    left -= 1;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image8(w: usize, h: usize, f: impl Fn(usize, usize) -> [u8; 3]) -> LinearImage {
        let mut data = Vec::with_capacity(w * h * 3);
        for y in 0..h {
            for x in 0..w {
                data.extend(f(x, y));
            }
        }
        LinearImage::from_data("t", w, h, PixelData::Srgb8(data))
    }

    /// Every pixel must read back its own colour from the palette (scale 1), whatever the kind.
    fn assert_round_trip(image: &LinearImage, palette: &Palette) {
        // Read the entries in uneven pieces, as the solver's chunks do.
        let mut by_entry = Vec::new();
        let mut first = 0;
        for count in [1, 7, 3].iter().cycle() {
            let count = (*count).min(palette.len() - first);
            palette.colours_from(first, count, &mut by_entry);
            first += count;
            if first == palette.len() {
                break;
            }
        }
        assert_eq!(by_entry.len(), palette.len());
        for j in 0..palette.view.len() {
            let l = palette.lookup(image, j);
            let own = image.linear(palette.view.image_index(image.width, j));
            let entry = by_entry[l.entry as usize];
            for c in 0..3 {
                let err = (entry[c] as f64 * l.scale - own[c] as f64).abs() as f32;
                assert!(
                    err <= 1e-6 * magnitude(own).max(1e-30),
                    "pixel {j}: {entry:?}·{} vs {own:?}",
                    l.scale
                );
            }
        }
    }

    #[test]
    fn eight_bit_codes_rank_to_their_own_colour() {
        let img = image8(37, 11, |x, y| {
            [(x * 7 % 256) as u8, (y * 40) as u8, ((x * y) % 5) as u8]
        });
        let p = Palette::of(&img, View::whole(&img), false);
        let distinct: std::collections::HashSet<_> = (0..img.len())
            .map(|i| img.linear(i).map(f32::to_bits))
            .collect();
        assert_eq!(p.len(), distinct.len());
        assert_round_trip(&img, &p);
        // A strided view covers only the pixels it reads.
        let strided = Palette::of(&img, View::strided(&img, 4), false);
        assert_eq!(strided.view.len(), 10 * 3);
        assert!(strided.len() < p.len());
        assert_round_trip(&img, &strided);
        // The extreme codes (bit 63 of the last word) are kept.
        let corners = image8(
            2,
            1,
            |x, _| if x == 0 { [0, 0, 0] } else { [255, 255, 255] },
        );
        let p = Palette::of(&corners, View::whole(&corners), false);
        assert_eq!(p.len(), 2);
        assert_round_trip(&corners, &p);
    }

    #[test]
    fn float_colours_on_one_ray_share_an_entry_only_when_asked() {
        let base = [0.2f32, 0.05, 0.7];
        let pixels: Vec<[f32; 3]> = (1..=8)
            .map(|k| base.map(|v| v * k as f32 * 0.5))
            .chain([[f32::NAN, 0.0, 0.0], [0.0; 3], [0.3, -0.1, 0.2]])
            .collect();
        let img = LinearImage::from_linear("f", pixels.len(), 1, &pixels);
        let exact = Palette::of(&img, View::whole(&img), false);
        assert_eq!(exact.len(), 8 + 2);
        assert_eq!(exact.lookup(&img, 8).entry, INVALID);
        let rays = Palette::of(&img, View::whole(&img), true);
        assert!(rays.by_direction());
        // The eight multiples of `base` are at most a few rays (the key is rounded); black and the
        // out-of-gamut colour stand alone.
        assert!(rays.len() <= 2 + 3, "{}", rays.len());
        assert!(rays.len() < exact.len());
        for j in (0..8).chain(9..11) {
            assert!(rays.lookup(&img, j).scale <= 1.0);
        }
        let img_finite = LinearImage::from_linear("g", 8, 1, &pixels[..8]);
        assert_round_trip(
            &img_finite,
            &Palette::of(&img_finite, View::whole(&img_finite), true),
        );
        assert_round_trip(
            &img_finite,
            &Palette::of(&img_finite, View::whole(&img_finite), false),
        );
    }

    #[test]
    fn views_address_the_right_pixels() {
        let img = image8(10, 6, |x, y| [x as u8, y as u8, 0]);
        let v = View::rows(&img, 4, 5);
        assert_eq!((v.width, v.height), (10, 2));
        assert_eq!(v.image_index(10, 13), 5 * 10 + 3);
        let r = View::rect(2, 1, 3, 2);
        assert_eq!(r.image_index(10, 4), 2 * 10 + 3);
        let s = View::strided(&img, 3);
        assert_eq!((s.width, s.height), (4, 2));
        assert_eq!(s.image_index(10, 5), 3 * 10 + 3);
    }
}
