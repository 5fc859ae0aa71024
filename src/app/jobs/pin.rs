//! A of the A/B view: pinned from the current pick once its answer is known (the live run's end,
//! or the same pick solved at once while the run animates), or solved afresh from a session
//! file's inputs.

use crate::app::state::choices::Choices;
use crate::app::state::features::{Pinned, Timing};
use crate::app::state::session::{Selection, Session};
use crate::core::image::linear::LinearImage;
use crate::core::solve::reconstruct::{reconstruct, Setup};
use crate::core::solve::Solution;

impl Pinned {
    /// A solved afresh from its inputs (a session file keeps only those): the pixel of `image`
    /// under `choices`, by the core's [`reconstruct`], as the CLI would.
    pub fn solve(
        image: &LinearImage,
        pixel: (usize, usize),
        choices: &Choices,
    ) -> Result<Pinned, String> {
        let setup = choices.to_settings().prepare().map_err(|e| e.to_string())?;
        let rgb = image.pixel(pixel.0, pixel.1).ok_or_else(|| {
            format!(
                "A's pixel ({}, {}) is outside the {}×{} image",
                pixel.0, pixel.1, image.width, image.height
            )
        })?;
        let target = setup.space.target_from_linear_srgb(rgb);
        let s = reconstruct(&target, &setup).map_err(|e| e.to_string())?;
        Ok(Pinned::of_solution(pixel, &image.name, choices, &setup, &s))
    }

    /// A pick's finished solve as a [`Pinned`], timed as one solve.
    fn of_solution(
        pixel: (usize, usize),
        image: &str,
        choices: &Choices,
        setup: &Setup,
        s: &Solution,
    ) -> Pinned {
        Pinned {
            pixel,
            image: image.to_string(),
            choices: choices.clone(),
            settings: setup.settings.clone(),
            target_xyz: setup.space.xyz_of(&s.target.0),
            achieved_linear_srgb: setup.space.linear_srgb_of(&s.achieved.0),
            achieved: s.achieved.0.clone(),
            residual: s.residual,
            steps: s.steps,
            elapsed_s: s.elapsed.as_secs_f64(),
            timed: Timing::OneSolve,
            status: s.status,
            values: s.values.clone(),
        }
    }

    /// B: the current pick and settings, once its answer is known: the live run's end, or, while
    /// it still animates, the same pick solved at once ([`Session::answer`]).
    pub fn current(session: &Session) -> Option<Pinned> {
        let Selection::Pixel { x, y } = session.selection else {
            return None;
        };
        let setup = session.setup.as_ref().ok()?;
        let s = &session.live.as_ref()?.state;
        let Some(status) = s.status else {
            let answer = session.answer.as_ref()?;
            return Some(Pinned::of_solution(
                (x, y),
                &session.image.name,
                &session.saved.choices,
                setup,
                answer,
            ));
        };
        let achieved = setup.space.achieved(&s.values).0;
        Some(Pinned {
            pixel: (x, y),
            image: session.image.name.clone(),
            choices: session.saved.choices.clone(),
            settings: setup.settings.clone(),
            target_xyz: setup.space.xyz_of(&s.target.0),
            values: s.values.clone(),
            achieved_linear_srgb: setup.space.linear_srgb_of(&achieved),
            achieved,
            status,
            residual: s.residual_norm(),
            steps: s.steps(),
            elapsed_s: s.trace.last().map_or(0.0, |p| p.elapsed_s),
            timed: Timing::LiveRun,
        })
    }
}
