//! The Error map view's job: every pixel of the spectral image recovered by one method and scored
//! against its truth ([`crate::core::report::evaluate`]). Started when the view is open on a
//! spectral image and its method, the settings or the second light changed; cancelled when the
//! view is left or the map it computes is no longer the one asked for.

use crate::app::jobs::job::{Exec, Job};
use crate::app::state::error_map_state::{ErrorMap, ErrorMapKey};
use crate::app::state::session::{Session, Tab};
use crate::core::error::Error;
use crate::core::image::cube_truth::CubeTruth;
use crate::core::methods::{Method, Preparation};
use crate::core::report::evaluate::{evaluate, reference, Recoverer};
use std::sync::Arc;

/// Starts the map if the view is open on a spectral image and the map is missing or stale.
pub fn ensure(session: &mut Session, exec: Exec, ctx: &egui::Context) {
    let state = &mut session.error_map;
    let wanted = session.saved.view.tab == Tab::ErrorMap;
    let (true, Some(cube), Ok(setup)) = (wanted, &session.cube, &session.setup) else {
        if let Some((_, job)) = state.job.take() {
            job.cancel();
        }
        return;
    };
    let second_light = session.saved.view.mismatch_illuminant.clone();
    let key: ErrorMapKey = (
        session.settings_generation,
        session.image_generation,
        state.method.clone(),
        second_light.clone(),
    );
    if state.map.as_ref().is_some_and(|m| m.key == key)
        || state.job.as_ref().is_some_and(|(k, _)| *k == key)
    {
        return;
    }
    if let Some((_, job)) = state.job.take() {
        job.cancel();
    }
    let (cube, setup, method) = (cube.clone(), setup.clone(), state.method.clone());
    let k = key.clone();
    let job = Job::start("error map", exec, ctx, move |p| {
        let message = |e: Error| e.to_string();
        let truth = CubeTruth::new(cube, &setup.settings.grid).map_err(message)?;
        let recoverer = if method == "paper" {
            Recoverer::Paper(&setup)
        } else {
            let how = Preparation {
                cache_dir: Preparation::default_cache_dir(),
                ..Preparation::default()
            };
            let m = Method::parse(&method).map_err(message)?;
            reference(&m, &setup.settings.grid, &how).map_err(message)?
        };
        let evaluation = p
            .with_control(|c| evaluate(&truth, &[recoverer], &second_light, c))
            .map_err(message)?;
        let scores = evaluation
            .methods
            .into_iter()
            .next()
            .ok_or_else(|| "no method".to_string())?;
        Ok(ErrorMap {
            key: k,
            scores: Arc::new(scores),
            second_viewing: evaluation.second_viewing,
        })
    });
    state.job = Some((key, job));
}

/// Takes the map when its job is done.
pub fn poll(session: &mut Session) {
    let state = &mut session.error_map;
    let Some((_, job)) = &mut state.job else {
        return;
    };
    let Some(result) = job.poll() else {
        return;
    };
    state.job = None;
    match result {
        Ok(map) => {
            state.texture = None;
            state.map = Some(map);
        }
        Err(e) if e == "cancelled" => {}
        Err(e) => session.error(format!("error map: {e}")),
    }
}
