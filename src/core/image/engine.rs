//! Image-scale reconstruction: every distinct colour of a view of an image solved once, in
//! parallel, cancellable, with progress; then any pixel read back through its palette entry.
//!
//! Only what the caller reads is kept ([`Reading`]): the values at the wavelengths a view shows or
//! a slice export writes (interpolated between grid samples), or every band for a cube block. So
//! browsing three slices of a 2.5 M-colour photo keeps 3 floats per colour, not 81, and never a
//! per-pixel plane unless the caller builds one. The per-colour outcome (status, steps, residual)
//! is kept in full when asked (the explorer's status map), else only the status.
//!
//! Pixels that cannot be targets (NaN or ±∞ in a float file) have no entry: they read as 0 with
//! the outcome [`PixelOutcome::INVALID`], and nothing of them reaches any other pixel.

use crate::core::image::distinct::{Palette, View, INVALID};
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::{pixel_target, PixelOutcome};
use crate::core::solve::control::{Cancelled, Control};
use crate::core::solve::cycle::{Finish, Status};
use crate::core::solve::reconstruct::{reconstruct, reconstruct_each, Setup};
use crate::core::spectra::grid::WavelengthGrid;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Which values of each spectrum to keep: linear interpolation between two grid samples,
/// v = (1 − t)·S\[i\] + t·S\[i + 1\], one pair (i, t) per value kept.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// The wavelengths read, nm.
    pub wavelengths_nm: Vec<f64>,
    at: Vec<(usize, f64)>,
}

impl Reading {
    /// The values at `wavelengths_nm` (one outside the grid reads the nearest end).
    pub fn at_wavelengths(grid: &WavelengthGrid, wavelengths_nm: &[f64]) -> Self {
        Self {
            wavelengths_nm: wavelengths_nm.to_vec(),
            at: wavelengths_nm
                .iter()
                .map(|&nm| position(grid, nm))
                .collect(),
        }
    }

    /// Every sample of the grid (a cube).
    pub fn all_bands(grid: &WavelengthGrid) -> Self {
        Self {
            wavelengths_nm: grid.wavelengths_nm(),
            at: (0..grid.len()).map(|i| (i, 0.0)).collect(),
        }
    }

    /// Values kept per spectrum.
    pub fn len(&self) -> usize {
        self.at.len()
    }

    /// True when nothing is read (only the outcomes are wanted).
    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    /// Reads `spectrum` into `out` (one value per wavelength).
    fn read(&self, spectrum: &[f64], out: &mut [f32]) {
        for (o, &(i, t)) in out.iter_mut().zip(&self.at) {
            let next = spectrum.get(i + 1).copied().unwrap_or(spectrum[i]);
            *o = ((1.0 - t) * spectrum[i] + t * next) as f32;
        }
    }
}

/// Where `nm` falls on `grid`: the lower sample and the weight of the upper one.
pub fn position(grid: &WavelengthGrid, nm: f64) -> (usize, f64) {
    let x = ((nm - grid.start_nm()) / grid.step_nm()).clamp(0.0, (grid.len() - 1) as f64);
    let i = (x.floor() as usize).min(grid.len() - 2);
    (i, x - i as f64)
}

/// True when the constraint chain is homogeneous (none or S ≥ 0 only), so that colours on one ray
/// through black share a solution up to scale ([`crate::core::image::distinct`]'s module doc).
pub fn scale_invariant(setup: &Setup) -> bool {
    setup
        .system
        .constraint
        .specs()
        .iter()
        .all(|s| s == "none" || s == "nonneg")
}

/// The outcome kept per palette entry.
#[derive(Debug, Clone)]
enum Outcomes {
    /// The status only (`None`: the colour could not be solved).
    Status(Vec<(Option<Status>, Finish)>),
    /// Status, steps and relative residual.
    Full(Vec<PixelOutcome>),
}

/// The solved palette of a view: what a pixel reads.
#[derive(Debug, Clone)]
pub struct Solved {
    /// The distinct colours and the pixels' entries.
    pub palette: Palette,
    /// What was kept of each spectrum.
    pub reading: Reading,
    /// `values[e * reading.len() + k]`: value k of entry e.
    values: Vec<f32>,
    outcomes: Outcomes,
    /// The achieved colour of each entry (channels per entry, f64 as solved), kept only when the
    /// palette groups colours by direction, for the per-pixel check of the scaled spectrum.
    achieved: Vec<f64>,
}

/// Distinct colours per parallel chunk (between two progress reports and cancel checks).
const CHUNK: usize = 256;

/// Solves every distinct colour of `view`, keeping `reading` of each spectrum, and the full outcome
/// when `full_outcomes` (else only the status).
pub fn solve_view(
    setup: &Setup,
    image: &LinearImage,
    view: View,
    reading: Reading,
    full_outcomes: bool,
    control: &Control,
) -> Result<Solved, Cancelled> {
    let palette = Palette::of(image, view, scale_invariant(setup));
    solve_palette(setup, palette, reading, full_outcomes, control)
}

/// [`solve_view`] on a palette already built (a caller that first looks at its size).
pub fn solve_palette(
    setup: &Setup,
    palette: Palette,
    reading: Reading,
    full_outcomes: bool,
    control: &Control,
) -> Result<Solved, Cancelled> {
    let by_direction = palette.by_direction();
    let n = palette.len();
    // (A chunk needs a non-zero length: with nothing to read, one dummy value per entry.)
    let k = reading.len().max(1);
    let channels = setup.space.channels();
    let mut values = vec![0.0f32; n * k];
    let done = AtomicUsize::new(0);
    // Each chunk gives its outcomes (full, or the status alone: 1 byte instead of 12 per colour,
    // which matters at millions of colours) and, when grouping by direction, achieved colours.
    type Chunk = (Vec<PixelOutcome>, Vec<(Option<Status>, Finish)>, Vec<f64>);
    let chunks: Vec<Option<Chunk>> = values
        .par_chunks_mut(CHUNK * k)
        .enumerate()
        .map(|(c, vals)| {
            if control.cancelled() {
                return None;
            }
            let count = vals.len() / k;
            let mut colours = Vec::with_capacity(count);
            palette.colours_from(c * CHUNK, count, &mut colours);
            // (Written by index: the solver answers the colours as their runs end.)
            let mut full = vec![PixelOutcome::INVALID; if full_outcomes { count } else { 0 }];
            let invalid = (PixelOutcome::INVALID.status, PixelOutcome::INVALID.finish);
            let mut status = vec![invalid; if full_outcomes { 0 } else { count }];
            let mut achieved = vec![f64::NAN; if by_direction { count * channels } else { 0 }];
            // (The chunk's colours go to the solver together: the cycle takes them several
            // at a time, [`crate::core::solve::lockstep`].)
            let targets: Vec<_> = colours
                .iter()
                .map(|&colour| pixel_target(&setup.space, colour))
                .collect();
            reconstruct_each(&targets, setup, |i, solved| {
                let outcome = match &solved {
                    Ok(s) => {
                        if !reading.is_empty() {
                            reading.read(&s.values, &mut vals[i * k..(i + 1) * k]);
                        }
                        if by_direction {
                            achieved[i * channels..(i + 1) * channels]
                                .copy_from_slice(&s.achieved.0);
                        }
                        PixelOutcome::of(s)
                    }
                    // (Its achieved colour stays NaN.)
                    Err(_) => PixelOutcome::INVALID,
                };
                if full_outcomes {
                    full[i] = outcome;
                } else {
                    status[i] = (outcome.status, outcome.finish);
                }
                // Only `reading`'s values were needed: the buffers serve the next colour.
                solved.ok()
            });
            let d = done.fetch_add(count, Ordering::Relaxed) + count;
            (control.progress)(d as f32 / n.max(1) as f32);
            Some((full, status, achieved))
        })
        .collect();
    if control.cancelled() || chunks.iter().any(Option::is_none) {
        return Err(Cancelled);
    }
    let mut achieved = Vec::new();
    let mut full = Vec::with_capacity(if full_outcomes { n } else { 0 });
    let mut status = Vec::with_capacity(if full_outcomes { 0 } else { n });
    for (f, s, a) in chunks.into_iter().flatten() {
        full.extend(f);
        status.extend(s);
        achieved.extend(a);
    }
    let outcomes = if full_outcomes {
        Outcomes::Full(full)
    } else {
        Outcomes::Status(status)
    };
    Ok(Solved {
        palette,
        reading,
        values,
        outcomes,
        achieved,
    })
}

impl Solved {
    /// Distinct colours solved.
    pub fn colours(&self) -> usize {
        self.palette.len()
    }

    /// Reads view pixel `j` into `out` (one value per wavelength of the reading) and returns its
    /// outcome. Steps and residual are those of its entry when full outcomes were kept, else 0 and
    /// NaN; a pixel grouped by direction is checked against its own colour (module doc of
    /// [`crate::core::image::distinct`]) and solved on its own if the scaled spectrum misses it.
    pub fn read_pixel(
        &self,
        setup: &Setup,
        image: &LinearImage,
        j: usize,
        out: &mut [f32],
    ) -> PixelOutcome {
        let k = self.reading.len();
        let lookup = self.palette.lookup(image, j);
        let e = lookup.entry as usize;
        let outcome = if lookup.entry == INVALID {
            PixelOutcome::INVALID
        } else {
            match &self.outcomes {
                Outcomes::Full(v) => v[e],
                Outcomes::Status(v) => PixelOutcome {
                    status: v[e].0,
                    finish: v[e].1,
                    steps: 0,
                    relative_residual: f32::NAN,
                },
            }
        };
        if outcome.status.is_none() {
            out.fill(0.0);
            return PixelOutcome::INVALID;
        }
        let kk = k.max(1);
        let values = &self.values[e * kk..e * kk + k];
        if lookup.same {
            out.copy_from_slice(values);
            return outcome;
        }
        // Scaled spectrum: check k·achieved(entry) against the pixel's own target.
        let scale = lookup.scale;
        let colour = image.linear(self.palette.view.image_index(image.width, j));
        let target = pixel_target(&setup.space, colour);
        let channels = target.0.len();
        let achieved = &self.achieved[e * channels..(e + 1) * channels];
        let residual = target
            .0
            .iter()
            .zip(achieved)
            .map(|(t, a)| (t - scale * a).powi(2))
            .sum::<f64>()
            .sqrt();
        let norm = target.norm();
        let relative_residual = if norm > 0.0 {
            residual / norm
        } else {
            residual
        } as f32;
        if residual <= setup.solver.tolerance.threshold(norm) {
            for (o, v) in out.iter_mut().zip(values) {
                *o = (scale * *v as f64) as f32;
            }
            // Matched: converged for this pixel, whatever the ray's brightest colour did.
            return PixelOutcome {
                status: Some(Status::Converged),
                relative_residual,
                ..outcome
            };
        }
        // Missed (the key's rounding, or a ray whose brightest colour did not converge): solve
        // this pixel on its own.
        match reconstruct(&target, setup) {
            Ok(s) => {
                self.reading.read(&s.values, out);
                PixelOutcome::of(&s)
            }
            Err(_) => {
                out.fill(0.0);
                PixelOutcome::INVALID
            }
        }
    }
}
