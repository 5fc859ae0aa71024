//! The data of the mismatch view: which spectra of the pick are compared, and their swatches
//! under the three viewings, computed in the background whenever any of them changes.

use crate::app::jobs::job::{Exec, Job};
use crate::app::state::features::{Metamers, MismatchShown};
use crate::app::state::session::{Selection, Session};
use crate::core::metamers::mismatch::{mismatch, Viewing};
use crate::core::spectra::space::Mode;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// The pick's spectra: this reconstruction (its converged answer, without waiting for the live
/// animation), A when it is of the same pixel, the reference
/// methods when they ran in this frame, and the envelope's two extremes at one wavelength.
pub fn metamers(session: &Session) -> Option<Metamers> {
    let Selection::Pixel { x, y } = session.selection else {
        return None;
    };
    let setup = session.setup.as_ref().ok()?;
    let live = session.live.as_ref()?;
    // The converged spectrum: solved at once while the live run animates, or the run's end.
    let values = match (&session.answer, live.state.status) {
        (Some(answer), _) => answer.values.clone(),
        (None, Some(_)) => live.state.values.clone(),
        (None, None) => return None,
    };
    let grid = setup.settings.grid;
    let mut m = Metamers {
        names: vec![format!("this reconstruction ({})", setup.settings.solver)],
        spectra: vec![values],
        grid,
        extremes_at_nm: None,
        left_out: Vec::new(),
    };
    if let Some(a) = &session.pinned {
        // A is a metamer of this pick only if it is the same colour read the same way: the same
        // image and pixel, response, mode and grid.
        let s = &setup.settings;
        let same_colour = a.image == session.image.name
            && a.pixel == (x, y)
            && (&a.settings.response, &a.settings.mode, a.settings.grid)
                == (&s.response, &s.mode, s.grid);
        if same_colour {
            m.names.push(format!("A: {}", a.summary()));
            m.spectra.push(a.values.clone());
        }
    }
    if let Some(shown) = &session.compare.shown {
        if shown.pixel == (x, y) {
            let frame = crate::core::methods::frame::MODE;
            let same_grid = shown.comparison.wavelengths_nm == grid.wavelengths_nm();
            if Mode::parse(&setup.settings.mode).ok() == Mode::parse(frame).ok() && same_grid {
                for row in &shown.comparison.rows {
                    m.names.push(row.method.clone());
                    m.spectra.push(row.values.clone());
                }
            } else {
                m.left_out.push(format!(
                    "the reference methods (they work as {frame} on 380–780 nm)"
                ));
            }
        }
    }
    if let Some(e) = &session.envelope.shown {
        let wanted = session.saved.view.mismatch_wavelength;
        let i = match wanted {
            Some(nm) => grid.nearest_index(nm),
            None => e.widest(),
        };
        if let Some(i) = i.filter(|&i| i < e.lowest.len()) {
            let nm = e.wavelengths_nm[i];
            let what = match e.window_nm {
                Some(w) => format!("mean over {w} nm at {nm} nm"),
                None => format!("{nm} nm"),
            };
            if let (Some(lo), Some(hi)) = (&e.lowest[i], &e.highest[i]) {
                m.names.push(format!("envelope: lowest {what}"));
                m.spectra.push(lo.clone());
                m.names.push(format!("envelope: highest {what}"));
                m.spectra.push(hi.clone());
                m.extremes_at_nm = Some(nm);
            }
        }
    }
    Some(m)
}

/// The three viewings: the settings' own, relit under the chosen illuminant, and the chosen
/// observer; with why the relit one is missing.
pub fn viewings(session: &Session) -> Option<(Vec<Viewing>, Option<String>)> {
    let setup = session.setup.as_ref().ok()?;
    let mode = Mode::parse(&setup.settings.mode).ok()?;
    let response = &setup.settings.response;
    let view = &session.saved.view;
    let mut v = vec![Viewing::reference(response, &mode)];
    let mut note = None;
    match Viewing::relit(response, &mode, &view.mismatch_illuminant) {
        Ok(r) => v.push(r),
        Err(e) => note = Some(e.to_string()),
    }
    v.push(Viewing::observed_by(&view.mismatch_observer, &mode));
    Some((v, note))
}

fn key_of(m: &Metamers, v: &[Viewing]) -> u64 {
    let mut h = DefaultHasher::new();
    m.names.hash(&mut h);
    for s in &m.spectra {
        for x in s {
            x.to_bits().hash(&mut h);
        }
    }
    for w in v {
        w.label.hash(&mut h);
        w.response.hash(&mut h);
        w.mode.spec().hash(&mut h);
    }
    h.finish()
}

/// Starts the swatches if what they are of changed.
pub fn ensure(session: &mut Session, exec: Exec, ctx: &egui::Context) {
    let (Some(m), Some((viewings, note))) = (metamers(session), viewings(session)) else {
        let s = &mut session.mismatch;
        s.job = None;
        s.key = None;
        s.shown = None;
        s.error = None;
        return;
    };
    let key = key_of(&m, &viewings);
    let s = &mut session.mismatch;
    if s.key == Some(key) {
        return;
    }
    s.key = Some(key);
    s.error = None;
    s.job = Some(Job::start("mismatch", exec, ctx, move |_| {
        let rows = mismatch(&m.spectra, &m.grid, &viewings).map_err(|e| e.to_string())?;
        Ok(MismatchShown {
            metamers: m,
            rows,
            relit_note: note,
        })
    }));
    poll(session);
}

/// Takes a finished result.
pub fn poll(session: &mut Session) {
    let s = &mut session.mismatch;
    let Some(result) = s.job.as_mut().and_then(|j| j.poll()) else {
        return;
    };
    s.job = None;
    match result {
        Ok(shown) => {
            s.shown = Some(Arc::new(shown));
            s.error = None;
        }
        Err(e) => {
            s.shown = None;
            s.error = Some(e);
        }
    }
}
