//! Python values → the core's types: the wavelength grid, curve sets given as arrays, and the
//! [`Settings`] a call names. Every check is the core's own ([`WavelengthGrid::new`],
//! [`CurveSet::from_samples`], [`Settings::prepare_with`]); this file only moves the values.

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

/// Everything one call of `reconstruct` or `envelope` names, as the CLI's flags name it.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    /// The core's settings (names of curves, constraints, tolerances, solver).
    pub settings: Settings,
    /// Curves given as data in place of the names.
    pub given: GivenCurves,
}

impl Problem {
    /// The setup, or a `ValueError` with the core's message.
    pub fn prepare(&self) -> PyResult<Setup> {
        self.settings.prepare_with(&self.given).map_err(py_error)
    }
}

/// The problem of the keyword arguments shared by `reconstruct` and `envelope`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn problem(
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
    curves: (Option<CurveTuple>, Option<CurveTuple>, Option<CurveTuple>),
) -> PyResult<Problem> {
    let (response_curves, basis_curves, illuminant_curves) = curves;
    Ok(Problem {
        settings: Settings {
            response,
            basis,
            constraints,
            mode,
            eps,
            rel_eps,
            max_steps,
            order,
            solver,
            grid: grid_of(wavelengths, grid_range)?,
            dual_basis,
            fallback,
        },
        given: GivenCurves {
            response: curve_set(response_curves)?,
            basis: curve_set(basis_curves)?,
            illuminant: curve_set(illuminant_curves)?,
        },
    })
}
