//! The core's other tools, for Python: the reference methods in their common frame, the envelope
//! of a metamer set, the mismatch table of spectra under several viewings, and the catalogue of
//! built-in names and curves.

use crate::inputs::CurveTuple;
use crate::inputs::ProblemArgs;
use crate::interrupt::cancellable;
use crate::py_error;
use metamer::core::error::Error;
use metamer::core::metamers::envelope_record::infeasible_reason;
use metamer::core::metamers::mismatch::{mismatch as mismatch_table, Viewing};
use metamer::core::metamers::{envelope as envelope_of, Envelope, EnvelopeStatus};
use metamer::core::methods::record::MethodRecord;
use metamer::core::methods::{Accuracy, Frame, Method, Preparation, METHODS};
use metamer::core::names::Choice;
use metamer::core::solve::constraint::CONSTRAINT_FORMS;
use metamer::core::solve::{ChannelOrder, Setup, SolverKind};
use metamer::core::spectra::basis::BASES;
use metamer::core::spectra::builtin::{self, ILLUMINANTS, REFLECTANCES, RESPONSES};
use metamer::core::spectra::colour_input::ColourInput;
use metamer::core::spectra::{Mode, Target};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::sync::atomic::Ordering;

/// A reference method (`metamer curves` lists them) on every row of `rgb` (n × 3), in the
/// methods' common frame: reflectance under D65, linear sRGB, 380–780 nm at 5 nm.
///
/// Returns `values` (n × L), `target`, `achieved` (n × 3), `residual`, `de2000`, `elapsed_s`
/// (n), `iterations` (n, int64), `converged` (n, bool), `wavelengths` (L), `method` and
/// `settings` (str). A row that is no target is a `ValueError` naming the row: methods have no
/// status to give it.
#[pyfunction]
#[pyo3(signature = (name, rgb, *, rel_eps, rgb_space))]
pub(crate) fn method<'py>(
    py: Python<'py>,
    name: &str,
    rgb: PyReadonlyArray2<'py, f64>,
    rel_eps: Option<f64>,
    rgb_space: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let mut method = Method::parse(name).map_err(py_error)?;
    if let (Some(rel), Some(acc)) = (rel_eps, method.accuracy()) {
        method = method.with_accuracy(Accuracy::new(rel, acc.max_iterations).map_err(py_error)?);
    }
    let input = ColourInput::parse(rgb_space).map_err(py_error)?;
    let frame = Frame::new().map_err(py_error)?;
    let space = &frame.space;
    let rows = rgb.as_array();
    let (n, width) = rows.dim();
    let flat: Vec<f64> = rows.iter().copied().collect();
    // With the GIL released; Ctrl-C stops the batch between colours (not a Jakob table being
    // generated: that is the preparation's, once per machine).
    let records = cancellable(py, |cancel| -> Result<Vec<MethodRecord>, Error> {
        let targets = (0..n)
            .map(|i| {
                let row = flat[i * width..(i + 1) * width].to_vec();
                input.target(row, space, &format!("row {i}: "))
            })
            .collect::<Result<Vec<Target>, Error>>()?;
        let prepared = method.prepare(
            &frame,
            &Preparation {
                cache_dir: Preparation::default_cache_dir(),
                ..Preparation::default()
            },
        )?;
        targets
            .par_iter()
            .map(|t| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Error::Cancelled);
                }
                let started = std::time::Instant::now();
                let r = prepared.recover(t)?;
                let secs = started.elapsed().as_secs_f64();
                Ok(MethodRecord::of(&method, &frame, t, &r, secs))
            })
            .collect()
    })?;
    let records = records.map_err(py_error)?;
    let samples = frame.samples();
    let matrix = |f: &dyn Fn(&MethodRecord) -> &[f64], width: usize| {
        let data: Vec<f64> = records.iter().flat_map(|r| f(r).iter().copied()).collect();
        Array2::from_shape_vec((n, width), data).expect("one row per colour")
    };
    let column = |f: &dyn Fn(&MethodRecord) -> f64| records.iter().map(f).collect::<Vec<_>>();
    let out = PyDict::new(py);
    out.set_item("values", matrix(&|r| &r.values, samples).into_pyarray(py))?;
    out.set_item("target", matrix(&|r| &r.target, 3).into_pyarray(py))?;
    out.set_item("achieved", matrix(&|r| &r.achieved, 3).into_pyarray(py))?;
    out.set_item("residual", column(&|r| r.residual).into_pyarray(py))?;
    out.set_item("de2000", column(&|r| r.de2000).into_pyarray(py))?;
    out.set_item("elapsed_s", column(&|r| r.elapsed_s).into_pyarray(py))?;
    let iterations: Vec<i64> = records.iter().map(|r| r.iterations as i64).collect();
    out.set_item("iterations", iterations.into_pyarray(py))?;
    let converged: Vec<bool> = records.iter().map(|r| r.converged).collect();
    out.set_item("converged", converged.into_pyarray(py))?;
    out.set_item(
        "wavelengths",
        frame.grid().wavelengths_nm().into_pyarray(py),
    )?;
    out.set_item("method", method.name())?;
    out.set_item("settings", method.settings())?;
    Ok(out)
}

/// The envelopes of the metamer sets of the colours of `rgb` (n × N), one after another over
/// the pool (each envelope's programmes run in parallel too), with the GIL released and Ctrl-C
/// stopping the batch between colours: at each wavelength the lowest and highest value any
/// spectrum with that colour under the constraints takes (linear programmes, exact). A row that
/// is no target fails the call, naming the row, before any is solved.
///
/// Returns one dict per colour: `lower`, `upper` (L; −inf / +inf where unbounded; `None` when
/// infeasible), `lowest`, `highest` (one spectrum per bound attaining it, × L; NaN rows where
/// unbounded), `status` (`solved`, `unbounded`, `infeasible`), `reason` (why infeasible, else
/// `None`), `samples_at_constraint_limits`, `programmes_at_reduced_accuracy`, `target`,
/// `wavelengths`, `window_nm`, `elapsed_s` and `settings` (JSON).
#[pyfunction]
#[pyo3(signature = (rgb, *, problem, rgb_space, window_nm))]
pub(crate) fn envelope<'py>(
    py: Python<'py>,
    rgb: PyReadonlyArray2<'py, f64>,
    problem: ProblemArgs,
    rgb_space: &str,
    window_nm: Option<f64>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let setup = problem.prepare_cached()?;
    let input = ColourInput::parse(rgb_space).map_err(py_error)?;
    let rows = rgb.as_array();
    let targets: Vec<Target> = rows
        .rows()
        .into_iter()
        .enumerate()
        .map(|(i, row)| {
            let at = if rows.nrows() > 1 {
                format!("row {i}: ")
            } else {
                String::new()
            };
            input
                .target(row.to_vec(), &setup.space, "")
                .map_err(|e| PyValueError::new_err(format!("{at}{e}")))
        })
        .collect::<PyResult<_>>()?;
    let envelopes: Result<Vec<Envelope>, Error> = cancellable(py, |cancel| {
        targets
            .par_iter()
            .map(|target| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Error::Cancelled);
                }
                envelope_of(&setup.system, target, window_nm)
            })
            .collect()
    })?;
    let envelopes = envelopes.map_err(py_error)?;
    let settings = serde_json::json!({
        "response": setup.settings.response,
        "constraints": setup.system.constraint.specs(),
        "mode": setup.settings.mode,
        "grid": setup.settings.grid,
    })
    .to_string();
    envelopes
        .into_iter()
        .zip(&targets)
        .map(|(e, target)| envelope_dict(py, e, target, &setup, &settings))
        .collect()
}

/// One envelope as the dict [`envelope`] returns.
fn envelope_dict<'py>(
    py: Python<'py>,
    e: Envelope,
    target: &Target,
    setup: &Setup,
    settings: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let infeasible = e.status == EnvelopeStatus::Infeasible;
    let bound = |b: &[Option<f64>], unbounded: f64| -> Vec<f64> {
        b.iter().map(|v| v.unwrap_or(unbounded)).collect()
    };
    if infeasible {
        out.set_item("lower", py.None())?;
        out.set_item("upper", py.None())?;
        out.set_item("lowest", py.None())?;
        out.set_item("highest", py.None())?;
        let reason = infeasible_reason(&e, &setup.system.constraint);
        out.set_item("reason", reason)?;
        out.set_item("samples_at_constraint_limits", py.None())?;
    } else {
        let lower = bound(&e.lower, f64::NEG_INFINITY);
        let upper = bound(&e.upper, f64::INFINITY);
        out.set_item("lower", lower.into_pyarray(py))?;
        out.set_item("upper", upper.into_pyarray(py))?;
        let samples = setup.settings.grid.len();
        let spectra = |which: &[Option<Vec<f64>>]| {
            let data: Vec<f64> = which
                .iter()
                .flat_map(|s| match s {
                    Some(v) if v.len() == samples => v.clone(),
                    _ => vec![f64::NAN; samples],
                })
                .collect();
            Array2::from_shape_vec((which.len(), samples), data).expect("one spectrum per bound")
        };
        out.set_item("lowest", spectra(&e.lowest).into_pyarray(py))?;
        out.set_item("highest", spectra(&e.highest).into_pyarray(py))?;
        out.set_item("reason", py.None())?;
        out.set_item("samples_at_constraint_limits", e.at_region_limits())?;
    }
    out.set_item("status", envelope_status_name(e.status))?;
    out.set_item("programmes_at_reduced_accuracy", e.reduced_accuracy)?;
    out.set_item("target", target.0.clone().into_pyarray(py))?;
    out.set_item("wavelengths", e.wavelengths_nm.clone().into_pyarray(py))?;
    out.set_item("window_nm", e.window_nm)?;
    out.set_item("elapsed_s", e.elapsed.as_secs_f64())?;
    out.set_item("settings", settings)?;
    Ok(out)
}

/// The spelling of an envelope's status in the CLI's JSON.
fn envelope_status_name(status: EnvelopeStatus) -> String {
    serde_json::to_value(status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{status:?}").to_lowercase())
}

/// Every spectrum (rows of `spectra`, n × L, on the grid of `wavelengths`) under every viewing
/// (label, response name, mode spelling): XYZ, CIELAB, the 8-bit sRGB swatch, whether it
/// clipped, and ΔE₀₀ from spectrum 0 under the same viewing.
///
/// Returns one dict per viewing: `label`, `response`, `mode`, `xyz`, `lab`, `srgb8` (n × 3),
/// `clipped` (n, bool), `delta_e` (n).
#[pyfunction]
#[pyo3(signature = (spectra, *, viewings, wavelengths, grid_range))]
pub(crate) fn mismatch<'py>(
    py: Python<'py>,
    spectra: PyReadonlyArray2<'py, f64>,
    viewings: Vec<(String, String, String)>,
    wavelengths: Option<Vec<f64>>,
    grid_range: Option<(f64, f64, f64)>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let grid = crate::inputs::grid_of(wavelengths, grid_range)?;
    let rows: Vec<Vec<f64>> = spectra
        .as_array()
        .rows()
        .into_iter()
        .map(|r| r.to_vec())
        .collect();
    let viewings = viewings
        .into_iter()
        .map(|(label, response, mode)| {
            Ok(Viewing {
                label,
                response,
                mode: Mode::parse(&mode)?,
            })
        })
        .collect::<Result<Vec<_>, Error>>()
        .map_err(py_error)?;
    let table = py
        .detach(|| mismatch_table(&rows, &grid, &viewings))
        .map_err(py_error)?;
    let n = rows.len();
    table
        .into_iter()
        .map(|row| {
            let out = PyDict::new(py);
            let triple = |f: &dyn Fn(usize) -> [f64; 3]| {
                let data: Vec<f64> = (0..n).flat_map(f).collect();
                Array2::from_shape_vec((n, 3), data).expect("three per spectrum")
            };
            let s = &row.swatches;
            out.set_item("label", &row.viewing.label)?;
            out.set_item("response", &row.viewing.response)?;
            out.set_item("mode", row.viewing.mode.spec())?;
            out.set_item("xyz", triple(&|i| s[i].xyz.0).into_pyarray(py))?;
            out.set_item("lab", triple(&|i| s[i].lab.0).into_pyarray(py))?;
            let srgb8 = triple(&|i| s[i].srgb8.map(f64::from)).mapv(|v| v as u8);
            out.set_item("srgb8", srgb8.into_pyarray(py))?;
            let clipped: Vec<bool> = s.iter().map(|w| w.clipped).collect();
            out.set_item("clipped", clipped.into_pyarray(py))?;
            let de: Vec<f64> = s.iter().map(|w| w.delta_e).collect();
            out.set_item("delta_e", de.into_pyarray(py))?;
            Ok(out)
        })
        .collect()
}

/// Every built-in name a keyword accepts, with its one-line description, by kind — the list
/// `metamer curves` prints: `responses`, `bases`, `constraints`, `illuminants`, `reflectances`,
/// `solvers`, `methods`, `orders`, `rgb_spaces`.
#[pyfunction]
pub(crate) fn catalogue(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let owned = |rows: &[(&str, &str)]| -> Vec<(String, String)> {
        rows.iter()
            .map(|(n, h)| (n.to_string(), h.to_string()))
            .collect()
    };
    let out = PyDict::new(py);
    out.set_item("responses", owned(RESPONSES))?;
    out.set_item("bases", owned(BASES))?;
    let forms: Vec<(&str, &str)> = CONSTRAINT_FORMS.iter().map(|f| (f.form, f.help)).collect();
    out.set_item("constraints", owned(&forms))?;
    out.set_item("illuminants", owned(ILLUMINANTS))?;
    out.set_item("reflectances", owned(REFLECTANCES))?;
    out.set_item("solvers", owned(&SolverKind::rows()))?;
    out.set_item("methods", owned(METHODS))?;
    out.set_item("orders", owned(&ChannelOrder::rows()))?;
    out.set_item("rgb_spaces", owned(&ColourInput::rows()))?;
    Ok(out)
}

/// A built-in curve set as loaded, before any resampling: (name, wavelengths nm, labels,
/// columns). `kind` is `response`, `illuminant` or `reflectances`.
#[pyfunction]
pub(crate) fn builtin_curves(kind: &str, name: &str) -> PyResult<CurveTuple> {
    let set = match kind {
        "response" => builtin::response(name),
        "illuminant" => builtin::illuminant(name),
        "reflectances" => builtin::reflectances(name),
        other => Err(Error::BadArgument(format!(
            "unknown curve kind `{other}`; valid: response, illuminant, reflectances"
        ))),
    }
    .map_err(py_error)?;
    Ok((set.name, set.wavelengths_nm, set.labels, set.columns))
}
