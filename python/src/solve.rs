//! `reconstruct`: many colours through the solver the settings name, in parallel with the GIL
//! released, each row with its own status.
//!
//! A row whose numbers are no target (NaN, infinite, an encoded sRGB value outside 0–1, a colour
//! that maps to a non-finite target) or that the solver refuses (a spectrum beyond f64) gets the
//! status `invalid`, NaN values and the core's message in `errors`, so one bad row does not
//! lose a batch; `raise_invalid` turns the first such row into a `ValueError` instead (checked
//! before solving where reading the rows tells). A wrong number of values per colour is refused
//! whole. Every other
//! row is solved exactly as `metamer reconstruct` does it (`reconstruct_many` on chunks of rows),
//! with the same status rules.

use crate::inputs::ProblemArgs;
use crate::interrupt::cancellable;
use crate::py_error;
use metamer::core::error::Error;
use metamer::core::names::Choice;
use metamer::core::solve::record::{relative_residual, setup_notes, solution_notes};
use metamer::core::solve::{reconstruct_many, Solution};
use metamer::core::spectra::colour_input::ColourInput;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::sync::atomic::Ordering;

/// Rows per parallel chunk (between two cancel checks).
const CHUNK: usize = 256;

/// The status of a row whose numbers are no target: the name the image engine gives such a pixel
/// (`StatusCounts::summary`, the exports), so the same colour reads the same everywhere.
const INVALID: &str = "invalid";

/// How one row came out: solved, or no target (with the core's message).
enum Row {
    Solved(Numbers),
    Invalid(String),
}

/// A solved row's numbers beside its spectrum, computed by the worker that solved it. (ΔE₀₀ is
/// not among them: it costs as much as a few steps, so `delta_e` computes it when asked.)
struct Numbers {
    residual: f64,
    relative_residual: f64,
    elapsed_s: f64,
    steps: i64,
    status: &'static str,
    spectrum_from: &'static str,
    notes: Vec<String>,
    /// Where reachability was decided (a run under bounds that did not converge): the nearest
    /// reachable colour, the distance to it and its proven lower bound.
    reach: Option<(Vec<f64>, f64, f64)>,
}

impl Numbers {
    /// The record's numbers of `s` (the same functions as `metamer reconstruct`'s record).
    fn of(s: &Solution) -> Self {
        Numbers {
            residual: s.residual,
            relative_residual: relative_residual(s),
            elapsed_s: s.elapsed.as_secs_f64(),
            steps: s.steps as i64,
            status: s.status.name(),
            spectrum_from: s.finish.name(),
            notes: solution_notes(s),
            reach: s
                .reachability
                .as_ref()
                .map(|r| (r.nearest.clone(), r.distance, r.distance_lower_bound)),
        }
    }
}

/// Reconstructs a spectrum for every row of `rgb` (n × channels, C-contiguous float64).
///
/// Returns a dict of flat arrays: `values` (n × L), `target`, `achieved` (n × N), `residual`,
/// `relative_residual`, `elapsed_s` (n), `steps` (n, int64), `reachability_decided` (n, bool)
/// with `nearest_reachable` (n × N), `distance_to_reachable` and `distance_lower_bound` (n; NaN
/// where not decided); `status` and `spectrum_from`, each as (n uint8 codes, the names they
/// index), which numpy turns into an array of str at once where n Python strings would not;
/// `notes` (row → that row's notes, where it has any), `setup_notes` (the settings' own),
/// `errors` (row → message), `wavelengths` (L) and `settings` (the JSON the CLI prints).
#[pyfunction]
#[pyo3(signature = (rgb, *, problem, rgb_space, raise_invalid))]
pub(crate) fn reconstruct<'py>(
    py: Python<'py>,
    rgb: PyReadonlyArray2<'py, f64>,
    problem: ProblemArgs,
    rgb_space: String,
    raise_invalid: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let setup = problem.prepare()?;
    let input = ColourInput::parse(&rgb_space).map_err(py_error)?;
    let rows = rgb.as_array();
    let (n, given_channels) = rows.dim();
    let flat: Vec<f64> = rows.iter().copied().collect();
    let (channels, samples) = (setup.space.channels(), setup.settings.grid.len());
    // A wrong number of values per colour is the array's shape, not a row's fault (RGBA pixels,
    // a 4-channel set's targets): refused whole.
    let expected = input.values_per_colour(&setup.space);
    if given_channels != expected {
        return Err(PyValueError::new_err(format!(
            "rgb has {given_channels} values per colour; expected {expected} ({})",
            match input {
                ColourInput::Target => format!("one per channel of `{}`", setup.settings.response),
                _ => "an sRGB pixel".to_string(),
            }
        )));
    }
    let row = |i: usize| flat[i * given_channels..(i + 1) * given_channels].to_vec();
    if raise_invalid {
        // Every row is read before any is solved, so a bad one fails the call at once.
        for i in 0..n {
            if let Err(e) = input.target(row(i), &setup.space, "") {
                return Err(PyValueError::new_err(format!("row {i}: {e}")));
            }
        }
    }
    // Each row's spectrum and colours are written in place by the worker that solves it; the
    // rows that are no target keep these NaNs.
    let mut values = vec![f64::NAN; n * samples];
    let mut target = vec![f64::NAN; n * channels];
    let mut achieved = vec![f64::NAN; n * channels];
    // The solve holds no Python object: other Python threads run meanwhile, and Ctrl-C stops
    // it between rows.
    let outcome: Result<Vec<Row>, Error> = cancellable(py, |cancel| {
        // In chunks of rows, each solved several colours at a time (`reconstruct_many`, the same
        // results as one by one); Ctrl-C stops the batch between chunks.
        let chunks: Result<Vec<Vec<Row>>, Error> = values
            .par_chunks_mut((samples * CHUNK).max(1))
            .zip(target.par_chunks_mut((channels * CHUNK).max(1)))
            .zip(achieved.par_chunks_mut((channels * CHUNK).max(1)))
            .enumerate()
            .map(|(c, ((v, t), a))| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Error::Cancelled);
                }
                let first = c * CHUNK;
                let count = (n - first).min(CHUNK);
                // (The row is named only in an error: "row i: " + the core's message is what
                // the core writes with `at` = "row i: ", without formatting it for every row.)
                let goals: Vec<_> = (first..first + count)
                    .map(|i| input.target(row(i), &setup.space, ""))
                    .collect();
                let valid: Vec<_> = goals
                    .iter()
                    .filter_map(|g| g.as_ref().ok())
                    .cloned()
                    .collect();
                let mut solved = reconstruct_many(&valid, &setup).into_iter();
                let mut rows = Vec::with_capacity(count);
                for (k, goal) in goals.into_iter().enumerate() {
                    let i = first + k;
                    let s = match goal {
                        Err(e) => {
                            rows.push(Row::Invalid(format!("row {i}: {e}")));
                            continue;
                        }
                        Ok(_) => solved.next().expect("one solution per valid row"),
                    };
                    // A colour the core cannot solve at all (e.g. a spectrum that overflows f64
                    // once scaled back) is that row's invalid input too; only a cancel stops the
                    // batch.
                    let s = match s {
                        Ok(s) => s,
                        Err(Error::Cancelled) => return Err(Error::Cancelled),
                        Err(e) => {
                            rows.push(Row::Invalid(format!("row {i}: {e}")));
                            continue;
                        }
                    };
                    v[k * samples..(k + 1) * samples].copy_from_slice(&s.values);
                    t[k * channels..(k + 1) * channels].copy_from_slice(&s.target.0);
                    a[k * channels..(k + 1) * channels].copy_from_slice(&s.achieved.0);
                    rows.push(Row::Solved(Numbers::of(&s)));
                }
                Ok(rows)
            })
            .collect();
        chunks.map(|c| c.into_iter().flatten().collect())
    })?;
    let solved = outcome.map_err(py_error)?;
    if raise_invalid {
        // (A row the solver refused, which reading could not tell.)
        if let Some(Row::Invalid(message)) = solved.iter().find(|r| matches!(r, Row::Invalid(_))) {
            return Err(PyValueError::new_err(message.clone()));
        }
    }
    let (mut residual, mut relative, mut elapsed, mut steps) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut status, mut from) = (Vec::with_capacity(n), Vec::with_capacity(n));
    // Reachability, where it was decided; NaN elsewhere beside `reachability_decided`, as in the
    // CLI's `.npz`.
    let mut decided = vec![false; n];
    let mut nearest = vec![f64::NAN; n * channels];
    let (mut distance, mut bound) = (vec![f64::NAN; n], vec![f64::NAN; n]);
    // Notes are few: the settings' once, and a row's own only where it has any.
    let (errors, notes) = (PyDict::new(py), PyDict::new(py));
    for (i, row) in solved.into_iter().enumerate() {
        match row {
            Row::Solved(s) => {
                residual.push(s.residual);
                relative.push(s.relative_residual);
                elapsed.push(s.elapsed_s);
                steps.push(s.steps);
                status.push(s.status);
                from.push(s.spectrum_from);
                if !s.notes.is_empty() {
                    notes.set_item(i, s.notes)?;
                }
                if let Some((colour, d, lower)) = s.reach {
                    decided[i] = true;
                    if colour.len() == channels {
                        nearest[i * channels..(i + 1) * channels].copy_from_slice(&colour);
                    }
                    (distance[i], bound[i]) = (d, lower);
                }
            }
            Row::Invalid(message) => {
                for column in [&mut residual, &mut relative, &mut elapsed] {
                    column.push(f64::NAN);
                }
                steps.push(0);
                status.push(INVALID);
                from.push("none");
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
    out.set_item("elapsed_s", elapsed.into_pyarray(py))?;
    out.set_item("steps", steps.into_pyarray(py))?;
    out.set_item("reachability_decided", decided.into_pyarray(py))?;
    out.set_item(
        "nearest_reachable",
        matrix(nearest, channels).into_pyarray(py),
    )?;
    out.set_item("distance_to_reachable", distance.into_pyarray(py))?;
    out.set_item("distance_lower_bound", bound.into_pyarray(py))?;
    for (key, names) in [("status", status), ("spectrum_from", from)] {
        let (codes, table) = coded(&names);
        out.set_item(key, (codes.into_pyarray(py), table))?;
    }
    out.set_item("notes", notes)?;
    out.set_item("setup_notes", setup_notes(&setup, input))?;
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

/// CIEDE2000 between each row of `target` and of `achieved` (n × 3, in the response space
/// `problem` names), as `metamer reconstruct`'s `de2000`: the colours taken to XYZ and CIELAB by
/// the space's own mapping and white. NaN for a row with a NaN; an error unless the space has
/// three channels.
#[pyfunction]
#[pyo3(signature = (target, achieved, *, problem))]
pub(crate) fn delta_e<'py>(
    py: Python<'py>,
    target: PyReadonlyArray2<'py, f64>,
    achieved: PyReadonlyArray2<'py, f64>,
    problem: ProblemArgs,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let space = problem.prepare()?.space;
    if space.channels() != 3 {
        return Err(PyValueError::new_err(format!(
            "ΔE2000 is for three-channel spaces; this one has {}",
            space.channels()
        )));
    }
    let (t, a) = (target.as_array(), achieved.as_array());
    if t.dim() != a.dim() || t.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "target {:?} and achieved {:?}: expected two arrays of shape (n, 3)",
            t.dim(),
            a.dim()
        )));
    }
    let pairs: Vec<([f64; 3], [f64; 3])> = t
        .rows()
        .into_iter()
        .zip(a.rows())
        .map(|(t, a)| ([t[0], t[1], t[2]], [a[0], a[1], a[2]]))
        .collect();
    let de: Vec<f64> = py.detach(|| {
        pairs
            .par_iter()
            .map(|(t, a)| {
                if t.iter().chain(a).all(|v| v.is_finite()) {
                    space.delta_e(t, a)
                } else {
                    f64::NAN
                }
            })
            .collect()
    });
    Ok(de.into_pyarray(py))
}

/// `names` as indices into the list of the distinct names, in order of first appearance (a batch
/// has at most the six statuses).
fn coded(names: &[&'static str]) -> (Vec<u8>, Vec<&'static str>) {
    let mut table: Vec<&'static str> = Vec::new();
    let codes = names
        .iter()
        .map(|name| match table.iter().position(|t| t == name) {
            Some(i) => i as u8,
            None => {
                table.push(name);
                (table.len() - 1) as u8
            }
        })
        .collect();
    (codes, table)
}
