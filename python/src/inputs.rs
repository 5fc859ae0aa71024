//! Python values → the core's types: the wavelength grid, curve sets given as arrays, and the
//! [`Settings`] a call names. The checks are the core's ([`WavelengthGrid::new`],
//! [`CurveSet::from_samples`], [`Settings::prepare_with`]) but one: that explicit wavelengths
//! are uniformly spaced, which only an array of samples can get wrong.

use crate::py_error;
use metamer::core::solve::{GivenCurves, Settings, Setup};
use metamer::core::spectra::{CurveSet, WavelengthGrid};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A curve set as the Python package passes it: (name, wavelengths in nm, one label per curve,
/// one list of values per curve).
pub(crate) type CurveTuple = (String, Vec<f64>, Vec<String>, Vec<Vec<f64>>);

/// The grid of `range` (start, end, step nm, end included: [`WavelengthGrid::from_range`]) or of
/// `wavelengths` (uniformly spaced nm, as `numpy.arange` gives them), or the default grid
/// (380–780 nm at 5 nm) when neither is given. Uniform means each sample lies within 1e-9 of a
/// step of where start + i·step puts it: the solver's integration rule assumes one Δλ.
pub(crate) fn grid_of(
    wavelengths: Option<Vec<f64>>,
    range: Option<(f64, f64, f64)>,
) -> PyResult<WavelengthGrid> {
    if let Some((start, end, step)) = range {
        return WavelengthGrid::from_range(start, end, step).map_err(py_error);
    }
    let Some(w) = wavelengths else {
        return Ok(WavelengthGrid::default());
    };
    if w.len() < 2 {
        return Err(PyValueError::new_err(format!(
            "wavelengths: {} sample(s); a grid needs at least two",
            w.len()
        )));
    }
    let step = w[1] - w[0];
    if let Some(i) =
        (0..w.len()).find(|&i| (w[i] - (w[0] + i as f64 * step)).abs() > 1e-9 * step.abs())
    {
        return Err(PyValueError::new_err(format!(
            "wavelengths must be uniformly spaced (the solver integrates with one Δλ): sample {i} \
             is {} nm, expected {} nm",
            w[i],
            w[0] + i as f64 * step
        )));
    }
    WavelengthGrid::new(w[0], step, w.len()).map_err(py_error)
}

/// The curve set of a tuple, checked by the core.
pub(crate) fn curve_set(tuple: Option<CurveTuple>) -> PyResult<Option<CurveSet>> {
    tuple
        .map(|(name, wavelengths, labels, columns)| {
            CurveSet::from_samples(&name, wavelengths, labels, columns).map_err(py_error)
        })
        .transpose()
}

/// Everything a call names about the problem, as the CLI's flags name it: the dict the package
/// builds once (`metamer._problem`) and every binding takes as `problem`.
#[derive(Debug, Clone, FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct ProblemArgs {
    response: String,
    basis: String,
    constraints: Vec<String>,
    mode: String,
    eps: Option<f64>,
    rel_eps: Option<f64>,
    max_steps: usize,
    order: String,
    solver: String,
    wavelengths: Option<Vec<f64>>,
    grid_range: Option<(f64, f64, f64)>,
    dual_basis: bool,
    fallback: bool,
    luminance: String,
    response_curves: Option<CurveTuple>,
    basis_curves: Option<CurveTuple>,
    illuminant_curves: Option<CurveTuple>,
}

impl ProblemArgs {
    /// The core's setup for these arguments, or a `ValueError` with the core's message.
    pub fn prepare(self) -> PyResult<Setup> {
        let settings = Settings {
            response: self.response,
            basis: self.basis,
            constraints: self.constraints,
            mode: self.mode,
            eps: self.eps,
            rel_eps: self.rel_eps,
            max_steps: self.max_steps,
            order: self.order,
            solver: self.solver,
            grid: grid_of(self.wavelengths, self.grid_range)?,
            dual_basis: self.dual_basis,
            fallback: self.fallback,
            luminance: self.luminance,
        };
        let given = GivenCurves {
            response: curve_set(self.response_curves)?,
            basis: curve_set(self.basis_curves)?,
            illuminant: curve_set(self.illuminant_curves)?,
        };
        settings.prepare_with(&given).map_err(py_error)
    }
}
