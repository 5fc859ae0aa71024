//! The table's file: `jakob2019-d65-srgb-<res>-<L>.bin`, little-endian throughout:
//! magic `MTMRJH19`, version (u32), res (u32), L (u32), the fingerprint's length (u32) and values
//! (f64), 3·res³·3 coefficients (f32), and an FNV-1a 64-bit checksum (u64) of everything before.
//! The fingerprint (grid, table accuracy, XYZ and target of fixed spectra) detects a file made
//! for another frame or by another version; the length and checksum detect a damaged one.

use super::TABLE_ACCURACY;
use crate::core::error::Result;
use crate::core::methods::Frame;
use crate::core::partial_file::{write_error, PartialFile};
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"MTMRJH19";
const VERSION: u32 = 1;

/// The table's file in the cache folder `dir`, named by its resolution and the grid's length.
pub fn path(dir: &Path, resolution: usize, samples: usize) -> PathBuf {
    dir.join(format!("jakob2019-d65-srgb-{resolution}-{samples}.bin"))
}

/// What the table depends on: the grid, the fill accuracy, and the frame's XYZ and target of
/// ρ ≡ 1, ρ = x and ρ = x² (x the normalised wavelength).
pub fn fingerprint(frame: &Frame) -> Vec<f64> {
    let g = frame.grid();
    let mut key = vec![
        g.start_nm(),
        g.step_nm(),
        g.len() as f64,
        TABLE_ACCURACY.rel_tolerance,
        TABLE_ACCURACY.max_iterations as f64,
    ];
    let last = (g.len() - 1).max(1) as f64;
    for p in 0..3 {
        let rho: Vec<f64> = (0..g.len()).map(|i| (i as f64 / last).powi(p)).collect();
        key.extend(frame.xyz_of_spectrum(&rho).0);
        key.extend(frame.target_of(&rho).0);
    }
    key
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The file's bytes for `coefficients` (3·res³·3 of them) of a table made for (res, L, key).
pub fn encode(resolution: usize, samples: usize, key: &[f64], coefficients: &[f32]) -> Vec<u8> {
    let mut b = MAGIC.to_vec();
    for v in [VERSION, resolution as u32, samples as u32, key.len() as u32] {
        b.extend(v.to_le_bytes());
    }
    key.iter().for_each(|v| b.extend(v.to_le_bytes()));
    coefficients.iter().for_each(|v| b.extend(v.to_le_bytes()));
    let sum = fnv1a(&b);
    b.extend(sum.to_le_bytes());
    b
}

/// The coefficients in `bytes` if they are a valid table for (res, L, key), else `None`.
pub fn decode(bytes: &[u8], resolution: usize, samples: usize, key: &[f64]) -> Option<Vec<f32>> {
    let count = 3 * resolution.pow(3) * 3;
    let head = 8 + 16 + 8 * key.len();
    if bytes.len() != head + 4 * count + 8 || &bytes[..8] != MAGIC {
        return None;
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body).to_le_bytes() != sum {
        return None;
    }
    let u32_at = |i: usize| u32::from_le_bytes(bytes[8 + 4 * i..12 + 4 * i].try_into().unwrap());
    let expected = [VERSION, resolution as u32, samples as u32, key.len() as u32];
    if (0..4).any(|i| u32_at(i) != expected[i]) {
        return None;
    }
    let stored = bytes[24..head].chunks_exact(8);
    if stored
        .zip(key)
        .any(|(s, k)| f64::from_le_bytes(s.try_into().unwrap()) != *k)
    {
        return None;
    }
    let c: Vec<f32> = body[head..]
        .chunks_exact(4)
        .map(|s| f32::from_le_bytes(s.try_into().unwrap()))
        .collect();
    c.iter().all(|v| v.is_finite()).then_some(c)
}

/// The coefficients of the file at `path` if it can be read and is a valid table, else `None`.
pub fn load(path: &Path, resolution: usize, samples: usize, key: &[f64]) -> Option<Vec<f32>> {
    decode(&std::fs::read(path).ok()?, resolution, samples, key)
}

/// Writes the table file whole through a temporary of its own (several processes may fill the same
/// cache at once), creating the cache folder if needed.
pub fn save(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| write_error(path, e))?;
    let (partial, mut file) = PartialFile::create_unique(path)?;
    file.write_all(bytes).map_err(|e| write_error(path, e))?;
    partial.place(file)
}
