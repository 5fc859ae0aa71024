//! The pick's metamer mismatch body as background jobs: a coarse body first (shown within a few
//! milliseconds of a pick), then the exact one; the second viewing's object-colour solid around
//! it (once per settings and viewing, at [`SOLID`]); and the two-viewing solve of a point picked
//! inside it, with its convergence. Started when the pick, its settings or the second viewing
//! change and the Body view is open; cancelled and forgotten when it is not.

use crate::app::jobs::job::{Exec, Job};
use crate::app::state::body_state::{BodyKey, PointMetamer, SolidKey};
use crate::app::state::session::{Selection, Session, Tab};
use crate::core::error::Error;
use crate::core::metamers::body::{mismatch_body, BodyOptions};
use crate::core::metamers::body_setup::{body_problem, solid_problem, OtherViewing};
use crate::core::metamers::two_viewings::solve_two_viewings_traced;
use crate::core::solve::Setup;
use crate::core::spectra::space::{Mode, Target};
use std::sync::Arc;

/// The coarse body's tolerance (relative to its size): tens of directions, a few milliseconds.
pub const COARSE: f64 = crate::core::metamers::body::COARSE_TOLERANCE;
/// The solid's tolerance: it is drawn as an outline for context, not measured.
pub const SOLID: f64 = 1e-3;

/// The second viewing the views share with the Mismatch view: its illuminant in reflectance mode,
/// its observer or camera in emission mode (where nothing lights a light).
pub fn second_viewing(session: &Session, setup: &Setup) -> OtherViewing {
    let view = &session.saved.view;
    match setup.space.mode {
        Mode::Reflectance { .. } => OtherViewing {
            illuminant: Some(view.mismatch_illuminant.clone()),
            response: None,
        },
        Mode::Emission => OtherViewing {
            illuminant: None,
            response: Some(view.mismatch_observer.clone()),
        },
    }
}

fn message(e: Error) -> String {
    match e {
        Error::Cancelled => "cancelled".to_string(),
        e => e.to_string(),
    }
}

/// Starts the body of the pick if the Body view is open and it is missing or stale.
pub fn ensure(session: &mut Session, exec: Exec, ctx: &egui::Context) {
    let wanted = session.saved.view.tab == Tab::Body;
    let (Selection::Pixel { .. }, true, Ok(setup), Some(live)) =
        (session.selection, wanted, &session.setup, &session.live)
    else {
        session.body.clear();
        return;
    };
    let target = live.state.target.clone();
    let viewing = second_viewing(session, setup);
    if session.body.show_solid {
        let key: SolidKey = (session.settings_generation, viewing.label(setup));
        if session.body.solid_key.as_ref() != Some(&key) {
            if let Some(job) = session.body.solid_job.take() {
                job.cancel();
            }
            session.body.solid = None;
            session.body.solid_key = Some(key);
            let (setup, viewing) = (setup.clone(), viewing.clone());
            session.body.solid_job = Some(Job::start("object-colour solid", exec, ctx, move |p| {
                let seen = viewing.space(&setup).map_err(message)?;
                let problem = solid_problem(&setup, &seen).map_err(message)?;
                let options = BodyOptions {
                    tolerance: SOLID,
                    ..BodyOptions::default()
                };
                p.with_control(|c| mismatch_body(&problem, options, c).map_err(message))
            }));
        }
    }
    let key: BodyKey = (
        session.settings_generation,
        target.0.iter().map(|v| v.to_bits()).collect(),
        viewing.label(setup),
    );
    if session.body.key.as_ref() == Some(&key) {
        return;
    }
    // (The turn, zoom, space and solid stay: `clear` forgets only the pick's body.)
    let solid_job = session.body.solid_job.take();
    session.body.clear();
    session.body.solid_job = solid_job;
    session.body.key = Some(key);
    // Loading the second viewing's curves (maybe a CSV file) and the problem happen on the worker.
    let setup = setup.clone();
    session.body.coarse_job = Some(Job::start("mismatch body", exec, ctx, move |p| {
        let seen = viewing.space(&setup).map_err(message)?;
        let problem = body_problem(&setup, &target, &seen, &[]).map_err(message)?;
        let options = BodyOptions {
            tolerance: COARSE,
            ..BodyOptions::default()
        };
        let body = p.with_control(|c| mismatch_body(&problem, options, c).map_err(message))?;
        Ok((body, Arc::new(problem), Arc::new(seen)))
    }));
    poll(session, exec, ctx);
}

/// Takes a finished coarse body (and starts the exact one on its problem), a finished exact body
/// (which replaces it) and a finished point solve.
pub fn poll(session: &mut Session, exec: Exec, ctx: &egui::Context) {
    let b = &mut session.body;
    if let Some(result) = b.coarse_job.as_mut().and_then(|j| j.poll()) {
        b.coarse_job = None;
        match result {
            Ok((body, problem, seen)) => {
                b.shown = Some((Arc::new(body), true));
                b.seen = Some(seen);
                b.job = Some(Job::start("mismatch body", exec, ctx, move |p| {
                    p.with_control(|c| {
                        mismatch_body(&problem, BodyOptions::default(), c).map_err(message)
                    })
                }));
            }
            Err(e) => b.error = Some(e),
        }
    }
    if let Some(result) = b.job.as_mut().and_then(|j| j.poll()) {
        b.job = None;
        match result {
            Ok(body) => {
                b.shown = Some((Arc::new(body), false));
                b.error = None;
            }
            Err(e) => b.error = Some(e),
        }
    }
    if let Some(result) = b.metamer_job.as_mut().and_then(|j| j.poll()) {
        b.metamer_job = None;
        b.metamer = Some(result.map(Arc::new));
    }
    if let Some(result) = b.solid_job.as_mut().and_then(|j| j.poll()) {
        b.solid_job = None;
        // A solid that could not be computed is left out: the body is what was asked for.
        b.solid = result.ok().map(Arc::new);
    }
    // `--body-centre`: the metamer at the centre of the first body shown.
    let centre = match &b.shown {
        Some((body, _)) if b.centre_on_show && !body.vertices.is_empty() => {
            let n = body.vertices.len() as f64;
            Some([0, 1, 2].map(|k| body.vertices.iter().map(|v| v[k]).sum::<f64>() / n))
        }
        _ => None,
    };
    if let Some(point) = centre {
        b.centre_on_show = false;
        pick_point(session, point, exec, ctx);
    }
}

/// The colour of the pick's own reconstruction under the second viewing, once it has converged
/// (a metamer of the pick, so a point of the body; an unfinished iterate is not).
pub fn pick_colour(session: &Session) -> Option<[f64; 3]> {
    let live = session.live.as_ref()?;
    if live.state.status != Some(crate::core::solve::Status::Converged) {
        return None;
    }
    let c = session.body.seen.as_ref()?.achieved(&live.state.values).0;
    (c.len() == 3).then(|| [c[0], c[1], c[2]])
}

/// Solves for the spectrum with the pick's colour under the settings' viewing and `point` under
/// the second, by the paper's cycle with the 6-channel target, recording its convergence. A
/// solve still under way for an earlier point (a drag moves it every frame) is cancelled.
pub fn pick_point(session: &mut Session, point: [f64; 3], exec: Exec, ctx: &egui::Context) {
    let (Ok(setup), Some(live)) = (&session.setup, &session.live) else {
        return;
    };
    // The body's own second viewing: the point is a colour in that space.
    let Some(seen) = session.body.seen.clone() else {
        return;
    };
    let first = live.state.target.clone();
    let setup = setup.clone();
    if let Some(job) = session.body.metamer_job.take() {
        job.cancel();
    }
    session.body.point = Some(point);
    // (The last point's metamer stays on screen, marked as being replaced, until this one is
    // solved: a drag does not make the panel flicker.)
    session.body.metamer_job = Some(Job::start("body metamer", exec, ctx, move |_| {
        solve_two_viewings_traced(&setup, &first, &seen, &Target(point.to_vec()))
            .map(|(solution, trace)| PointMetamer { solution, trace })
            .map_err(message)
    }));
    poll(session, exec, ctx);
}
