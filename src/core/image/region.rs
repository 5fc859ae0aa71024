//! A rectangular region of an image, solved pixel by pixel, summarised as statistics.
//!
//! Per wavelength it keeps the mean, the standard deviation σ and the min–max over the region's
//! pixels (through the image engine, [`crate::core::image::engine`]: each distinct colour solved
//! once), and per pixel the outcome, so that the ones that did not converge can be marked.

use crate::core::image::distinct::View;
use crate::core::image::engine::{solve_view, Reading};
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::{pixel_target, PixelOutcome, PixelRect, StatusCounts};
use crate::core::solve::control::{Cancelled, Control};
use crate::core::solve::reconstruct::Setup;

/// The solved region.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionResult {
    /// The rectangle, clipped to the image.
    pub rect: PixelRect,
    /// Distinct colours solved.
    pub unique: usize,
    /// Mean target colour over the solved pixels.
    pub mean_target: Vec<f64>,
    /// Mean spectrum over the solved pixels.
    pub mean: Vec<f64>,
    /// Standard deviation per wavelength.
    pub std: Vec<f64>,
    /// Minimum per wavelength.
    pub min: Vec<f64>,
    /// Maximum per wavelength.
    pub max: Vec<f64>,
    /// Per pixel of the rectangle, row by row.
    pub outcomes: Vec<PixelOutcome>,
    /// Pixels per status: converged, step cap, stalled, infeasible, invalid (non-finite).
    pub counts: StatusCounts,
    /// The median of the steps over solved pixels.
    pub steps_median: u32,
    /// The most steps any pixel took.
    pub steps_max: u32,
    /// The largest relative residual.
    pub residual_max: f32,
}

/// Solves every pixel of `rect` in `image` (errors only if cancelled).
pub fn solve_region(
    setup: &Setup,
    image: &LinearImage,
    rect: PixelRect,
    control: &Control,
) -> Result<RegionResult, Cancelled> {
    let rect = rect
        .clipped(image.width, image.height)
        .unwrap_or(PixelRect {
            x: 0,
            y: 0,
            width: 1,
            height: 1,
        });
    // The image engine: each distinct colour solved once (colours on one ray once, under a
    // homogeneous constraint), every band kept, full outcomes for the status map.
    let view = View::rect(rect.x, rect.y, rect.width, rect.height);
    let reading = Reading::all_bands(&setup.settings.grid);
    let solved = solve_view(setup, image, view, reading, true, control)?;
    let l = setup.settings.grid.len();
    // Moments over the solved pixels.
    let (mut sum, mut sq) = (vec![0.0; l], vec![0.0; l]);
    let (mut min, mut max) = (vec![f64::INFINITY; l], vec![f64::NEG_INFINITY; l]);
    let mut n = 0usize;
    let mut target_sum = vec![0.0; setup.space.channels()];
    let mut values = vec![0.0f32; l];
    let mut outcomes = Vec::with_capacity(view.len());
    for j in 0..view.len() {
        let o = solved.read_pixel(setup, image, j, &mut values);
        outcomes.push(o);
        if o.status.is_none() {
            continue;
        }
        n += 1;
        let target = pixel_target(&setup.space, image.linear(view.image_index(image.width, j)));
        for (s, t) in target_sum.iter_mut().zip(&target.0) {
            *s += t;
        }
        for i in 0..l {
            let v = values[i] as f64;
            sum[i] += v;
            sq[i] += v * v;
            min[i] = min[i].min(v);
            max[i] = max[i].max(v);
        }
    }
    let nf = n.max(1) as f64;
    let mean: Vec<f64> = sum.iter().map(|s| s / nf).collect();
    let std = sq
        .iter()
        .zip(&mean)
        .map(|(q, m)| (q / nf - m * m).max(0.0).sqrt())
        .collect();
    if n == 0 {
        min.fill(0.0);
        max.fill(0.0);
    }
    let mut counts = StatusCounts::default();
    let mut steps: Vec<u32> = Vec::with_capacity(outcomes.len());
    let mut residual_max = 0.0f32;
    for o in &outcomes {
        counts.add(o);
        if o.status.is_some() {
            steps.push(o.steps);
            residual_max = residual_max.max(o.relative_residual);
        }
    }
    steps.sort_unstable();
    Ok(RegionResult {
        rect,
        unique: solved.colours(),
        mean_target: target_sum.iter().map(|s| s / nf).collect(),
        mean,
        std,
        min,
        max,
        outcomes,
        counts,
        steps_median: steps.get(steps.len() / 2).copied().unwrap_or(0),
        steps_max: steps.last().copied().unwrap_or(0),
        residual_max,
    })
}
