//! Generated test images for the benchmarks and tests: photo-like content without shipping a photo.
//!
//! A smooth field per channel (a sum of a few random soft blobs over a sky-to-ground gradient, as in
//! an outdoor photo) plus independent per-pixel noise of ±`noise` codes, as sensor noise gives. The
//! noise sets how many distinct colours there are: at 4096×2048 with noise 6 about 2.5 M of the
//! 8.4 M pixels have distinct 8-bit values (the count is printed by the bench and the example).

use crate::core::image::linear::{LinearImage, PixelData};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The smooth part of channel `c` at (u, v) in [0, 1]², 0–255.
fn field(blobs: &[[f64; 6]], c: usize, u: f64, v: f64) -> f64 {
    // Sky (blue, bright) at the top to ground (warm, darker) at the bottom.
    let sky = [110.0, 150.0, 215.0][c];
    let ground = [120.0, 95.0, 60.0][c];
    let mut x = sky + (ground - sky) * v;
    for b in blobs {
        let d2 = ((u - b[0]).powi(2) + (v - b[1]).powi(2)) / (b[2] * b[2]);
        x += b[3 + c] * (-d2).exp();
    }
    x.clamp(0.0, 255.0)
}

/// Random blobs: centre, radius, and an amplitude per channel.
fn blobs(rng: &mut StdRng) -> Vec<[f64; 6]> {
    (0..24)
        .map(|_| {
            [
                rng.random::<f64>(),
                rng.random::<f64>(),
                0.03 + 0.2 * rng.random::<f64>(),
                rng.random_range(-120.0..120.0),
                rng.random_range(-120.0..120.0),
                rng.random_range(-120.0..120.0),
            ]
        })
        .collect()
}

/// The 8-bit sRGB codes of a photo-like image.
pub fn photo_like_codes(width: usize, height: usize, noise: i32, seed: u64) -> Vec<u8> {
    let mut rng = StdRng::seed_from_u64(seed);
    let blobs = blobs(&mut rng);
    let mut out = Vec::with_capacity(width * height * 3);
    for y in 0..height {
        let v = y as f64 / height.max(2) as f64;
        for x in 0..width {
            let u = x as f64 / width.max(2) as f64;
            for c in 0..3 {
                let n = if noise > 0 {
                    rng.random_range(-noise..=noise)
                } else {
                    0
                };
                out.push((field(&blobs, c, u, v) as i32 + n).clamp(0, 255) as u8);
            }
        }
    }
    out
}

/// A photo-like 8-bit sRGB image.
pub fn photo_like(width: usize, height: usize, noise: i32, seed: u64) -> LinearImage {
    let codes = photo_like_codes(width, height, noise, seed);
    LinearImage::from_data("photo-like", width, height, PixelData::Srgb8(codes))
}

/// The same content as linear float, as an HDR render would hold it: the 8-bit field decoded,
/// times a smooth exposure that reaches 4 (highlights above display white), with the noise as a
/// relative float jitter, so practically every pixel is distinct.
pub fn photo_like_float(width: usize, height: usize, seed: u64) -> LinearImage {
    let mut rng = StdRng::seed_from_u64(seed);
    let blobs = blobs(&mut rng);
    let mut out = Vec::with_capacity(width * height * 3);
    for y in 0..height {
        let v = y as f64 / height.max(2) as f64;
        for x in 0..width {
            let u = x as f64 / width.max(2) as f64;
            let exposure = 1.0 + 3.0 * (-((u - 0.7).powi(2) + (v - 0.2).powi(2)) / 0.02).exp();
            for c in 0..3 {
                let lin = crate::core::spectra::srgb::srgb_decode(field(&blobs, c, u, v) / 255.0);
                let jitter = 1.0 + 0.02 * (rng.random::<f64>() - 0.5);
                out.push((lin * exposure * jitter) as f32);
            }
        }
    }
    LinearImage::from_data("photo-like float", width, height, PixelData::Linear(out))
}
