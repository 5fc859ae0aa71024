//! `reconstruct`: many colours through the solver the settings name, in parallel with the GIL
//! released, each row with its own status.
//!
//! A row whose numbers are no target (NaN, infinite, an encoded sRGB value outside 0–1) gets the
//! status `invalid_input`, NaN values and the core's message in `errors`, so one bad row does not
//! lose a batch; `raise_invalid` turns the first such row into a `ValueError` instead. Every other
//! row is [`reconstruct`]ed exactly as `metamer reconstruct` does it, with the same status rules.

use crate::inputs::{problem, CurveTuple};
use crate::py_error;
use metamer::core::error::Error;
use metamer::core::names::Choice;
use metamer::core::solve::record::{de2000, relative_residual, setup_notes, solution_notes};
use metamer::core::solve::{reconstruct as solve_one, Solution};
use metamer::core::spectra::colour_input::ColourInput;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// The status of a row whose numbers are no target.
const INVALID: &str = "invalid_input";

/// Reconstructs a spectrum for every row of `rgb` (n × channels, C-contiguous float64).
///
/// Returns a dict of flat arrays: `values` (n × L), `target`, `achieved` (n × N), `residual`,
/// `relative_residual`, `de2000` (three-channel spaces; NaN for invalid rows), `elapsed_s` (n),
/// `steps` (n, int64), `status`, `spectrum_from` (lists of n str), `notes` (row → that row's
/// notes, where it has any), `setup_notes` (the settings' own), `errors` (row → message), `wavelengths` (L) and `settings` (the JSON the CLI prints).
#[pyfunction]
#[pyo3(signature = (rgb, *, response, basis, constraints, mode, eps, rel_eps, max_steps, order,
    solver, wavelengths, grid_range, dual_basis, fallback, rgb_space, raise_invalid,
    response_curves=None, basis_curves=None, illuminant_curves=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn reconstruct<'py>(
    py: Python<'py>,
    rgb: PyReadonlyArray2<'py, f64>,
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
    rgb_space: String,
    raise_invalid: bool,
    response_curves: Option<CurveTuple>,
    basis_curves: Option<CurveTuple>,
    illuminant_curves: Option<CurveTuple>,
) -> PyResult<Bound<'py, PyDict>> {
    let problem = problem(
        response,
        basis,
        constraints,
        mode,
        eps,
        rel_eps,
        max_steps,
        order,
        solver,
        wavelengths,
        grid_range,
        dual_basis,
        fallback,
        (response_curves, basis_curves, illuminant_curves),
    )?;
    let setup = problem.prepare()?;
    let input = ColourInput::parse(&rgb_space).map_err(py_error)?;
    let rows = rgb.as_array();
    let (n, given_channels) = rows.dim();
    let flat: Vec<f64> = rows.iter().copied().collect();
    // The solve holds no Python object: other Python threads run meanwhile.
    let outcome: Result<Vec<Result<Solution, String>>, Error> = py.detach(|| {
        (0..n)
            .into_par_iter()
            .map(|i| {
                let row = flat[i * given_channels..(i + 1) * given_channels].to_vec();
                match input.target(row, &setup.space, &format!("row {i}: ")) {
                    Ok(target) => solve_one(&target, &setup).map(Ok),
                    Err(e) => Ok(Err(e.to_string())),
                }
            })
            .collect()
    });
    let solved = outcome.map_err(py_error)?;
    if raise_invalid {
        if let Some(Err(message)) = solved.iter().find(|r| r.is_err()) {
            return Err(PyValueError::new_err(message.clone()));
        }
    }
    let (channels, samples) = (setup.space.channels(), setup.settings.grid.len());
    let nan_row = |len: usize| vec![f64::NAN; len];
    let mut values = Vec::with_capacity(n * samples);
    let mut target = Vec::with_capacity(n * channels);
    let mut achieved = Vec::with_capacity(n * channels);
    let (mut residual, mut relative, mut de, mut elapsed, mut steps) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut status, mut from) = (vec![], vec![]);
    // Notes are few: the settings' once, and a row's own only where it has any.
    let (errors, notes) = (PyDict::new(py), PyDict::new(py));
    for (i, row) in solved.iter().enumerate() {
        match row {
            Ok(s) => {
                values.extend_from_slice(&s.values);
                target.extend_from_slice(&s.target.0);
                achieved.extend_from_slice(&s.achieved.0);
                residual.push(s.residual);
                relative.push(relative_residual(s));
                de.push(de2000(s, &setup).unwrap_or(f64::NAN));
                elapsed.push(s.elapsed.as_secs_f64());
                steps.push(s.steps as i64);
                status.push(s.status.name().to_string());
                from.push(s.finish.name().to_string());
                let own = solution_notes(s);
                if !own.is_empty() {
                    notes.set_item(i, own)?;
                }
            }
            Err(message) => {
                values.extend(nan_row(samples));
                target.extend(nan_row(channels));
                achieved.extend(nan_row(channels));
                for column in [&mut residual, &mut relative, &mut de, &mut elapsed] {
                    column.push(f64::NAN);
                }
                steps.push(0);
                status.push(INVALID.to_string());
                from.push("none".to_string());
                errors.set_item(i, message)?;
            }
        }
    }
    let matrix = |data: Vec<f64>, width: usize| {
        Array2::from_shape_vec((n, width), data).expect("one row of `width` per colour")
    };
    let out = PyDict::new(py);
    out.set_item("values", matrix(values, samples).into_pyarray(py))?;
    out.set_item("target", matrix(target, channels).into_pyarray(py))?;
    out.set_item("achieved", matrix(achieved, channels).into_pyarray(py))?;
    out.set_item("residual", residual.into_pyarray(py))?;
    out.set_item("relative_residual", relative.into_pyarray(py))?;
    out.set_item("de2000", de.into_pyarray(py))?;
    out.set_item("elapsed_s", elapsed.into_pyarray(py))?;
    out.set_item("steps", steps.into_pyarray(py))?;
    out.set_item("status", status)?;
    out.set_item("spectrum_from", from)?;
    out.set_item("notes", notes)?;
    out.set_item("setup_notes", setup_notes(&setup))?;
    out.set_item("errors", errors)?;
    out.set_item(
        "wavelengths",
        setup.settings.grid.wavelengths_nm().into_pyarray(py),
    )?;
    let mut settings = serde_json::to_value(&setup.settings).expect("settings serialise");
    settings["rgb_space"] = input.name().into();
    out.set_item("settings", settings.to_string())?;
    Ok(out)
}
