//! The coefficient table of [`super`]: 3×res³ fits, trilinear look-up, kept in the cache.

use super::fit::Sigmoid;
use super::{cache, TABLE_ACCURACY};
use crate::core::error::{Error, Result};
use crate::core::methods::linear::check_target;
use crate::core::methods::{Frame, Preparation, Recover, Recovery};
use crate::core::spectra::space::Target;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Jakob & Hanika 2019 by a precomputed coefficient table, as in the paper.
///
/// Three tables, one for each channel i that is the largest component of the target, each
/// res×res×res: the axis z = tᵢ is sampled at smoothstep(smoothstep(k/(res − 1))) with
/// smoothstep(s) = s²(3 − 2s) (denser near black and white, where the coefficients change
/// fastest), and the axes x = t₍ᵢ₊₁₎/tᵢ, y = t₍ᵢ₊₂₎/tᵢ (indices mod 3) linearly on [0, 1]. Each
/// cell holds the fitted (c₀, c₁, c₂) as f32 (3·64³·3·4 B ≈ 9.4 MB at res 64). A lookup clamps
/// the target to [0, 1]³, finds the cell and interpolates the coefficients trilinearly; the result
/// is always a spectrum of the space, so inside (0, 1), but its colour is only as exact as the
/// interpolation. At the nodes it is the fit, to the f32 rounding; between them the error falls
/// with the resolution: the test `the_table_reproduces_the_fit_at_its_nodes_and_improves_with_resolution`
/// holds res 8 and 16 to it, and `metamer report` measures res 8, 16, 32 and 64 on its test sets
/// (the `jakob2019-table` rows). Generating res 64 is 3·64³ ≈ 786 000 warm-started fits, hence the
/// cache. Cells whose fit does not converge keep its best coefficients: black, the sRGB white
/// (unreachable by the space, see [`Jakob2019Fit`](super::fit::Jakob2019Fit)) and its nearest neighbours, and some cells of
/// the darkest slice with a zero component.
#[derive(Debug, Clone)]
pub struct Jakob2019Table {
    model: Sigmoid,
    resolution: usize,
    /// The z samples, increasing from 0 to 1.
    pub(super) z: Vec<f64>,
    /// (c₀, c₁, c₂) at [channel][z][y][x].
    pub(super) coefficients: Vec<f32>,
}

/// smoothstep(s) = s²(3 − 2s).
fn smoothstep(s: f64) -> f64 {
    s * s * (3.0 - 2.0 * s)
}

/// The target of a table cell: tᵢ = z, t₍ᵢ₊₁₎ = x·z, t₍ᵢ₊₂₎ = y·z.
pub(super) fn cell_target(channel: usize, z: f64, x: f64, y: f64) -> [f64; 3] {
    let mut t = [0.0; 3];
    t[channel] = z;
    t[(channel + 1) % 3] = x * z;
    t[(channel + 2) % 3] = y * z;
    t
}

impl Jakob2019Table {
    /// The table of `resolution` (2 to 256) per axis in `frame`: loaded from `how.cache_dir` when a
    /// valid file for this frame is there, otherwise generated (reporting progress) and saved there.
    pub fn prepare(frame: &Frame, resolution: usize, how: &Preparation) -> Result<Self> {
        if !(2..=256).contains(&resolution) {
            return Err(Error::BadArgument(format!(
                "the jakob2019 table resolution must be 2 to 256, got {resolution}"
            )));
        }
        let model = Sigmoid::new(frame);
        let z = (0..resolution)
            .map(|k| smoothstep(smoothstep(k as f64 / (resolution - 1) as f64)))
            .collect();
        let mut table = Self {
            model,
            resolution,
            z,
            coefficients: Vec::new(),
        };
        let key = cache::fingerprint(frame);
        let path = how
            .cache_dir
            .as_ref()
            .map(|d| cache::path(d, resolution, frame.samples()));
        if let Some(p) = &path {
            if let Some(c) = cache::load(p, resolution, frame.samples(), &key) {
                table.coefficients = c;
                return Ok(table);
            }
        }
        table.coefficients = table.generate(how.progress, how.cancelled)?;
        if let Some(p) = &path {
            let bytes = cache::encode(resolution, frame.samples(), &key, &table.coefficients);
            // A cache that cannot be written is not an error: the table is simply not kept.
            let _ = cache::save(p, &bytes);
        }
        Ok(table)
    }

    /// Fills every cell, one rayon task per (channel, y) row. Along z each cell starts from its
    /// neighbour's solution: from k = res/5 upward, then from res/5 downward (as the authors do);
    /// the cell at k = res/5 starts from the previous x's. `cancelled()` is asked before each row;
    /// once it says yes the remaining rows are skipped and the result is [`Error::Cancelled`].
    fn generate(
        &self,
        progress: &(dyn Fn(f64) + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<Vec<f32>> {
        let n = self.resolution;
        let start = n / 5;
        let axis = |i: usize| i as f64 / (n - 1) as f64;
        let done = AtomicUsize::new(0);
        let rows: Vec<Vec<[f32; 3]>> = (0..3 * n)
            .into_par_iter()
            .map(|row| {
                if cancelled() {
                    return Vec::new();
                }
                let (channel, yi) = (row / n, row % n);
                let mut cells = vec![[0.0f32; 3]; n * n]; // [z][x]
                let mut seed = [0.0; 3];
                for xi in 0..n {
                    let mut c = seed;
                    let order = (start..n).chain((0..start).rev());
                    for zi in order {
                        if zi + 1 == start {
                            c = seed; // going down: restart from the cell at k = res/5
                        }
                        let t = cell_target(channel, self.z[zi], axis(xi), axis(yi));
                        c = self.model.fit(t, c, &TABLE_ACCURACY).0;
                        if zi == start {
                            seed = c;
                        }
                        cells[zi * n + xi] = c.map(|v| v as f32);
                    }
                }
                let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(finished as f64 / (3 * n) as f64);
                cells
            })
            .collect();
        if rows.iter().any(|r| r.is_empty()) {
            return Err(Error::Cancelled);
        }
        let mut out = vec![0.0f32; 3 * n * n * n * 3];
        for (row, cells) in rows.iter().enumerate() {
            let (channel, yi) = (row / n, row % n);
            for zi in 0..n {
                for xi in 0..n {
                    let at = self.index(channel, zi, yi, xi);
                    out[at..at + 3].copy_from_slice(&cells[zi * n + xi]);
                }
            }
        }
        Ok(out)
    }

    /// The offset of cell (channel, z, y, x) in `coefficients`.
    fn index(&self, channel: usize, zi: usize, yi: usize, xi: usize) -> usize {
        let n = self.resolution;
        (((channel * n + zi) * n + yi) * n + xi) * 3
    }

    /// The interpolated coefficients for a target (clamped to [0, 1]³ for the lookup).
    fn lookup(&self, target: [f64; 3]) -> [f64; 3] {
        let t = target.map(|v| v.clamp(0.0, 1.0));
        let channel = (1..3).fold(0, |m, k| if t[k] > t[m] { k } else { m });
        let z = t[channel];
        let (x, y) = if z > 0.0 {
            (t[(channel + 1) % 3] / z, t[(channel + 2) % 3] / z)
        } else {
            (0.0, 0.0) // black: the z = 0 cell
        };
        let n = self.resolution;
        // Cell and fraction along a linear axis, and along z by binary search.
        let linear = |v: f64| {
            let s = v.clamp(0.0, 1.0) * (n - 1) as f64;
            let i = (s.floor() as usize).min(n - 2);
            (i, s - i as f64)
        };
        let (xi, fx) = linear(x);
        let (yi, fy) = linear(y);
        let zi = self
            .z
            .partition_point(|&s| s <= z)
            .saturating_sub(1)
            .min(n - 2);
        let fz = ((z - self.z[zi]) / (self.z[zi + 1] - self.z[zi])).clamp(0.0, 1.0);
        let mut c = [0.0; 3];
        for corner in 0..8 {
            let (dz, dy, dx) = (corner >> 2, (corner >> 1) & 1, corner & 1);
            let w = [1.0 - fz, fz][dz] * [1.0 - fy, fy][dy] * [1.0 - fx, fx][dx];
            let at = self.index(channel, zi + dz, yi + dy, xi + dx);
            for (ck, stored) in c.iter_mut().zip(&self.coefficients[at..at + 3]) {
                *ck += w * *stored as f64;
            }
        }
        c
    }
}

impl Recover for Jakob2019Table {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        let c = self.lookup([target.0[0], target.0[1], target.0[2]]);
        Ok(Recovery::direct(self.model.spectrum(c)))
    }
}
