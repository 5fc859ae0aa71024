//! The Compare view's background work, in two kinds of job: the methods are prepared once (long:
//! the Jakob table is generated, or loaded from the cache), then each pick is compared (short).
//! A new pick never restarts the preparation, and a cancelled preparation waits for the next pick.

use crate::app::jobs::job::{Exec, Job};
use crate::app::state::features::{CompareKey, CompareState, Shown};
use crate::app::state::session::{Selection, Session};
use crate::core::image::scene::PatchKind;
use crate::core::methods::compare::{compare_with, PreparedMethods};
use crate::core::methods::paper::PaperMethod;
use crate::core::methods::{Method, Recover};
use crate::core::spectra::srgb::LinearSrgb;
use std::sync::Arc;

/// The pick's key, pixel and colour, if a pixel is picked.
fn pick(session: &Session) -> Option<(CompareKey, (usize, usize), LinearSrgb)> {
    let Selection::Pixel { x, y } = session.selection else {
        return None;
    };
    let rgb = session.image.pixel(x, y)?;
    let key = (session.image_generation, x, y, session.settings_generation);
    Some((key, (x, y), rgb))
}

/// Starts what the view needs: the preparation if nothing is prepared, else the pick's comparison
/// if it is missing or stale.
pub fn ensure(session: &mut Session, exec: Exec, ctx: &egui::Context) {
    let Some((key, pixel, rgb)) = pick(session) else {
        return;
    };
    let state = &mut session.compare;
    let Some(prepared) = state.prepared.clone() else {
        if state.prepare_job.is_none() && !state.declined {
            let (methods, cache_dir) = (state.methods.clone(), state.cache_dir.clone());
            state.prepare_job = Some(Job::start("preparing methods", exec, ctx, move |p| {
                let report = |f: f64| p.report(f as f32);
                PreparedMethods::prepare(&methods, cache_dir, &|| p.cancelled(), &report)
                    .map_err(|e| e.to_string())
            }));
        }
        return;
    };
    if state.key == Some(key) {
        return;
    }
    state.key = Some(key);
    // The truth of a reflectance patch of the built-in scene (the frame is reflectance under D65).
    let patch = session
        .scene
        .as_ref()
        .and_then(|scene| scene.patch_at(pixel.0, pixel.1))
        .filter(|p| p.kind == PatchKind::Reflectance);
    let (mut truth_name, mut truth) = (
        patch.map(|p| p.name.clone()),
        patch.map(|p| p.spectrum.clone()),
    );
    // The truth of a reflectance spectral image's pixel, on the frame's grid (the default).
    if let Some(cube) = session
        .cube
        .as_ref()
        .filter(|c| c.kind == crate::core::image::spectral_cube::SpectrumKind::Reflectance)
        .filter(|c| pixel.0 < c.width && pixel.1 < c.height)
    {
        use crate::core::image::cube_truth::CubeTruth;
        use crate::core::spectra::grid::WavelengthGrid;
        if let Ok(t) = CubeTruth::new(cube.clone(), &WavelengthGrid::default()) {
            truth = Some(t.spectrum(pixel.1 * cube.width + pixel.0));
            truth_name = Some(format!(
                "pixel ({}, {}) of the spectral image",
                pixel.0, pixel.1
            ));
        }
    }
    let settings = session.setup.as_ref().ok().map(|s| s.settings.clone());
    session.compare.job = Some(Job::start("comparing", exec, ctx, move |p| {
        compare_pick(&prepared, settings, pixel, rgb, truth, truth_name, &|| {
            p.cancelled()
        })
    }));
}

/// The paper's method at the panel's settings, when they are in the frame and not a preset.
fn own_method(
    settings: Option<&crate::core::solve::reconstruct::Settings>,
    prepared: &PreparedMethods,
) -> (Option<PaperMethod>, Option<String>) {
    let Some(settings) = settings else {
        return (
            None,
            Some("the settings have an error: only the reference methods are compared".into()),
        );
    };
    let Some(own) = PaperMethod::from_settings(settings, &prepared.frame) else {
        return (
            None,
            Some("your settings join the comparison in reflectance mode under d65 with the srgb response".into()),
        );
    };
    let is_preset = prepared.methods.iter().any(|(m, _)| match m {
        Method::Paper(p) => {
            PaperMethod {
                name: p.name,
                ..own.clone()
            } == *p
        }
        _ => false,
    });
    if is_preset {
        (None, None)
    } else {
        (Some(own), None)
    }
}

/// One comparison: the paper's method at the panel's settings first (when it joins), then the
/// rest; `None` when cancelled.
fn compare_pick(
    prepared: &PreparedMethods,
    settings: Option<crate::core::solve::reconstruct::Settings>,
    pixel: (usize, usize),
    rgb: LinearSrgb,
    truth: Option<Vec<f64>>,
    truth_name: Option<String>,
    cancelled: &dyn Fn() -> bool,
) -> Result<Option<Shown>, String> {
    let (own, mut settings_note) = own_method(settings.as_ref(), prepared);
    let own = match own.map(|m| m.prepare(&prepared.frame).map(|p| (Method::Paper(m), p))) {
        Some(Ok(ready)) => Some(ready),
        Some(Err(e)) => {
            settings_note = Some(format!("your settings cannot be compared: {e}"));
            None
        }
        None => None,
    };
    let methods = own
        .iter()
        .map(|(m, p)| (m, p as &dyn Recover))
        .chain(prepared.methods.iter().map(|(m, p)| (m, p.as_ref())));
    let comparison = match compare_with(&prepared.frame, methods, rgb, truth, cancelled) {
        Ok(c) => c,
        Err(crate::core::error::Error::Cancelled) => return Ok(None),
        Err(e) => return Err(e.to_string()),
    };
    Ok(Some(Shown {
        pixel,
        truth_name,
        settings_note,
        comparison,
    }))
}

/// Takes what the jobs have finished; asks for a frame when the methods become ready, so the pick
/// is compared at once.
pub fn poll(session: &mut Session, ctx: &egui::Context) {
    let state = &mut session.compare;
    if let Some(result) = state.prepare_job.as_mut().and_then(|j| j.poll()) {
        state.prepare_job = None;
        match result {
            Ok(Some(prepared)) => {
                state.failures = prepared.failures.clone();
                state.prepared = Some(Arc::new(prepared));
                ctx.request_repaint();
            }
            Ok(None) => {
                state.declined = true;
                session.info("preparing the methods was cancelled; pick a pixel to try again");
            }
            Err(e) => {
                state.declined = true;
                session.error(format!("compare: {e}"));
            }
        }
        return;
    }
    if let Some(result) = state.job.as_mut().and_then(|j| j.poll()) {
        state.job = None;
        match result {
            Ok(Some(shown)) => state.shown = Some(Arc::new(shown)),
            Ok(None) => session.info("comparison cancelled"),
            Err(e) => session.error(format!("compare: {e}")),
        }
    }
}

/// Forgets the comparison of the old image (the prepared methods stay: they do not depend on it).
pub fn forget(state: &mut CompareState) {
    state.shown = None;
    state.key = None;
    state.job = None;
}
