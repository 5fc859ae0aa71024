//! The pick's metamer envelope as a background job: started when the pick, its settings or the
//! window change and the view wants it, dropped when it is no longer wanted.

use crate::app::jobs::job::{Exec, Job};
use crate::app::state::features::EnvelopeKey;
use crate::app::state::session::{Selection, Session};
use crate::core::error::Error;
use crate::core::metamers::envelope::envelope_with;
use std::sync::Arc;

/// The window the view asks for: `None` for single samples.
pub fn window(session: &Session) -> Option<f64> {
    let w = session.saved.view.envelope_window_nm;
    (w > 0.0).then_some(w)
}

/// Starts the envelope of the pick if it is wanted and missing or stale; forgets it otherwise.
pub fn ensure(session: &mut Session, exec: Exec, ctx: &egui::Context) {
    let wanted = session.saved.view.show_envelope
        || session.saved.view.tab == crate::app::state::session::Tab::Mismatch;
    let (Selection::Pixel { .. }, true, Ok(setup), Some(live)) =
        (session.selection, wanted, &session.setup, &session.live)
    else {
        let e = &mut session.envelope;
        if let Some(job) = e.job.take() {
            job.cancel();
        }
        e.key = None;
        if e.shown.take().is_some() {
            e.generation += 1;
        }
        e.error = None;
        return;
    };
    let target = live.state.target.clone();
    let window = window(session);
    let key: EnvelopeKey = (
        session.settings_generation,
        target.0.iter().map(|v| v.to_bits()).collect(),
        window.unwrap_or(0.0).to_bits(),
    );
    let e = &mut session.envelope;
    if e.key.as_ref() == Some(&key) {
        return;
    }
    if let Some(job) = e.job.take() {
        job.cancel();
    }
    e.key = Some(key);
    e.error = None;
    // The last envelope belongs to another pick or settings: neither the band nor the mismatch
    // rows may use it while the new one is computed.
    if e.shown.take().is_some() {
        e.generation += 1;
    }
    let setup = setup.clone();
    e.job = Some(Job::start("envelope", exec, ctx, move |p| {
        p.with_control(|c| {
            envelope_with(&setup.system, &target, window, c).map_err(|e| match e {
                Error::Cancelled => "cancelled".to_string(),
                e => e.to_string(),
            })
        })
    }));
    poll(session);
}

/// Takes a finished envelope.
pub fn poll(session: &mut Session) {
    let e = &mut session.envelope;
    let Some(result) = e.job.as_mut().and_then(|j| j.poll()) else {
        if e.job.as_ref().is_some_and(|j| j.lost()) {
            e.job = None;
            e.error = Some("the envelope's worker stopped unexpectedly".into());
        }
        return;
    };
    e.job = None;
    match result {
        Ok(envelope) => {
            e.shown = Some(Arc::new(envelope));
            e.error = None;
        }
        Err(why) => {
            e.shown = None;
            e.error = Some(why);
        }
    }
    e.generation += 1;
}
