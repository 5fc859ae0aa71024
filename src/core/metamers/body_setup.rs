//! A mismatch body's problem from the program's settings: viewing 1 is the settings' own response
//! and mode, viewing 2 another illuminant and/or response set, further fixed viewings optional.
//! With one fixed viewing the problem carries `reconstruct`'s reachability verdict for the target
//! ([`Verdict`]), so that the body and the solver give the colour the same status.
//!
//! Each viewing's rows are its effective curves times Δλ (the A of A·S = colour,
//! [`crate::core::solve::system::System::response_matrix`]), so a colour under viewing 2 is
//! normalised like viewing 1's: in reflectance mode the perfect reflector ρ ≡ 1 under viewing 2's
//! illuminant has that viewing's white (Y = 1 for the CIE observer).

use crate::core::error::{Error, Result};
use crate::core::metamers::body::{BodyProblem, Verdict};
use crate::core::solve::reconstruct::Setup;
use crate::core::spectra::space::{load_response, Mode, ResponseSpace, Target};

/// A viewing other than the settings' own: another illuminant (reflectance mode only), another
/// response set, or both. `None` keeps the settings' choice.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct OtherViewing {
    /// A built-in illuminant or a CSV path.
    pub illuminant: Option<String>,
    /// A built-in response set or a CSV path.
    pub response: Option<String>,
}

impl OtherViewing {
    /// Its response space on the settings' grid.
    pub fn space(&self, setup: &Setup) -> Result<ResponseSpace> {
        let response = self.response.as_deref().unwrap_or(&setup.settings.response);
        let mode = match (&self.illuminant, &setup.space.mode) {
            (None, mode) => mode.clone(),
            (Some(ill), Mode::Reflectance { .. }) => Mode::Reflectance {
                illuminant: ill.clone(),
            },
            (Some(ill), Mode::Emission) => {
                return Err(Error::BadArgument(format!(
                    "cannot light the spectra by `{ill}` in emission mode: they are lights, not \
                     reflectances (use --mode reflectance:ILLUMINANT, or give only a second response)"
                )))
            }
        };
        ResponseSpace::new(&load_response(response)?, &setup.settings.grid, mode)
    }

    /// What to call it: "srgb under f11", "reflectance under a, seen by cie1931".
    pub fn label(&self, setup: &Setup) -> String {
        let response = self.response.as_deref().unwrap_or(&setup.settings.response);
        match &self.illuminant {
            Some(ill) => format!("{response} under {ill}"),
            None => format!("{response}, {}", setup.settings.mode),
        }
    }
}

/// The rows A·Δλ of a response space.
pub fn rows_of(space: &ResponseSpace) -> Vec<Vec<f64>> {
    space.effective.matrix()
}

/// The body of `target` under the settings' viewing, seen in `seen`, with each of `also`
/// (a viewing and the colour fixed under it) as a further condition.
pub fn body_problem(
    setup: &Setup,
    target: &Target,
    seen: &ResponseSpace,
    also: &[(ResponseSpace, Target)],
) -> Result<BodyProblem> {
    target.validate()?;
    if target.0.len() != setup.system.channels() {
        return Err(Error::Mismatch {
            what: "target components (one per response channel)".into(),
            expected: setup.system.channels(),
            found: target.0.len(),
        });
    }
    let region = setup
        .system
        .constraint
        .linear_region(setup.system.grid())
        .map_err(|spec| {
            Error::BadArgument(format!(
                "the mismatch body needs constraints that are bounds (nonneg, box, band); `{spec}` is an operator"
            ))
        })?;
    let mut fixed_rows = setup.system.response_matrix();
    let mut fixed_target = target.0.clone();
    for (space, t) in also {
        t.validate()?;
        if t.0.len() != space.channels() {
            return Err(Error::Mismatch {
                what: "components of a further viewing's colour".into(),
                expected: space.channels(),
                found: t.0.len(),
            });
        }
        fixed_rows.extend(rows_of(space));
        fixed_target.extend(&t.0);
    }
    // One viewing: the verdict `reconstruct` would give (with further viewings the stacked colour
    // has no such proof here, and the first phase alone decides).
    let verdict = if also.is_empty() {
        setup.system.reachability(target).map(|r| Verdict {
            nearest: r.nearest,
            distance: r.distance,
            lower_bound: r.distance_lower_bound,
            threshold: setup.solver.tolerance.threshold(target.norm()),
        })
    } else {
        None
    };
    Ok(BodyProblem {
        fixed_rows,
        fixed_target,
        seen_rows: rows_of(seen),
        region,
        verdict,
    })
}

/// The object-colour solid of `seen` under the settings' constraints: every colour any allowed
/// spectrum has there, with no colour fixed (the body of no condition).
pub fn solid_problem(setup: &Setup, seen: &ResponseSpace) -> Result<BodyProblem> {
    let mut p = body_problem(
        setup,
        &Target(vec![0.0; setup.system.channels()]),
        seen,
        &[],
    )?;
    p.fixed_rows.clear();
    p.fixed_target.clear();
    p.verdict = None;
    Ok(p)
}
