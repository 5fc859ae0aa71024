//! The slices view's work: a coarse preview of the chosen wavelengths first, then the view's own
//! resolution, each a background job that a newer setting replaces.

use crate::app::jobs::job::{Exec, Job};
use crate::app::state::session::Session;
use crate::core::image::linear::LinearImage;
use crate::core::image::slices::compute_slices;
use std::sync::Arc;

/// Starts the slices that the view shows if they are missing or stale.
pub fn ensure(s: &mut Session, exec: Exec, ctx: &egui::Context) {
    let Ok(setup) = &s.setup else {
        return;
    };
    let setup = setup.clone();
    let (settings, image) = (s.settings_generation, s.image.clone());
    let grid_wl = s.saved.view.slice_wavelengths.clone();
    let single_wl = vec![s.saved.view.slice_wavelength];
    for (cache, wl) in [(&mut s.slices, grid_wl), (&mut s.slice_single, single_wl)] {
        let key = (settings, s.image_generation, wl.clone());
        if cache.key.as_ref() != Some(&key) {
            cache.key = Some(key);
            cache.slices = None;
            cache.generation += 1;
            cache.job = None;
            // The preview reads about 256 pixels along the longer side.
            let stride = (image.width.max(image.height) / 256).max(1);
            start_slices(cache, setup.clone(), image.clone(), wl, stride, exec, ctx);
            cache.job_preview = true;
        }
    }
}

/// Takes the finished slice jobs of both caches (the grid and the large slice).
pub fn poll(s: &mut Session, exec: Exec, ctx: &egui::Context) {
    let image = s.image.clone();
    let setup = s.setup.clone();
    for (cache, side) in [
        (&mut s.slices, SLICE_GRID_SIDE),
        (&mut s.slice_single, SLICE_VIEW_SIDE),
    ] {
        poll_slices(cache, side, &setup, &image, exec, ctx, &mut s.notice);
    }
}

/// The slices view's resolution: every n-th pixel so that the longer side is at most `side`
/// pixels. The view shows the large slice in part of the window and the others as small tiles, so
/// more would be computed and never seen; exports write full resolution.
pub fn view_stride(width: usize, height: usize, side: usize) -> usize {
    width.max(height).div_ceil(side.max(1)).max(1)
}

/// The longest side of the large slice as the view computes it.
pub const SLICE_VIEW_SIDE: usize = 1024;

/// The longest side of each tile of the slice grid (tiles are a few hundred points wide).
pub const SLICE_GRID_SIDE: usize = 512;

/// Takes a finished slice job; after a preview, starts the view resolution.
fn poll_slices(
    cache: &mut crate::app::state::session::SliceCache,
    side: usize,
    setup: &Result<Arc<crate::core::solve::reconstruct::Setup>, String>,
    image: &Arc<LinearImage>,
    exec: Exec,
    ctx: &egui::Context,
    notice: &mut Option<crate::app::state::session::Notice>,
) {
    let Some(result) = cache.job.as_mut().and_then(|j| j.poll()) else {
        return;
    };
    let stride = cache.job_stride;
    cache.job = None;
    match result {
        Ok(slices) => {
            cache.slices = Some(Arc::new(slices));
            cache.generation += 1;
            let view = view_stride(image.width, image.height, side);
            if let (true, Ok(setup), Some(key)) = (stride > view, setup, &cache.key) {
                let wl = key.2.clone();
                cache.job_preview = false;
                start_slices(cache, setup.clone(), image.clone(), wl, view, exec, ctx);
                // Inline jobs have finished already: take the full-size result now.
                poll_slices(cache, side, &Ok(setup.clone()), image, exec, ctx, notice);
            }
        }
        Err(_) => {
            *notice = Some(crate::app::state::session::Notice {
                text: "slices cancelled".into(),
                error: false,
            });
        }
    }
}

fn start_slices(
    cache: &mut crate::app::state::session::SliceCache,
    setup: Arc<crate::core::solve::reconstruct::Setup>,
    image: Arc<LinearImage>,
    wavelengths: Vec<f64>,
    stride: usize,
    exec: Exec,
    ctx: &egui::Context,
) {
    cache.job_stride = stride;
    let label = if stride > 1 {
        "slices-preview"
    } else {
        "slices"
    };
    cache.job = Some(Job::start(label, exec, ctx, move |p| {
        p.with_control(|c| compute_slices(&setup, &image, &wavelengths, stride, c))
    }));
}
