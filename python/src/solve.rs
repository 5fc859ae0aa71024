//! `reconstruct`: many colours through the solver the settings name, in parallel with the GIL
//! released, each row with its own status.
//!
//! A row whose numbers are no target (NaN, infinite, an encoded sRGB value outside 0–1, a colour
//! that maps to a non-finite target) or that the solver refuses (a spectrum beyond f64) gets the
//! status `invalid`, NaN values and the core's message in `errors`, so one bad row does not
//! lose a batch; `raise_invalid` turns the first such row into a `ValueError` instead (checked
//! before solving where reading the rows tells). A wrong number of values per colour is refused
//! whole. Every other row is solved exactly as `metamer reconstruct` does it (`reconstruct_many`
//! on chunks of rows), with the same status rules.
//!
//! **At scale.** Rows that repeat another bit for bit are solved once
//! ([`metamer::core::solve::repeats`]: the answers are those of solving each), so an image costs
//! its distinct colours. Each column is written in place by the worker that solves its rows, and
//! only the columns asked for (`keep`) exist at all; the spectra may be float32. So a million
//! colours kept as float32 spectra and statuses hold 4 bytes per sample and 1 per status (with
//! repeats, the distinct colours' columns are held beside the batch's while they are copied out). **Small calls** (a loop over colours in a notebook) reuse the prepared setup
//! ([`crate::inputs`]) and are solved on the calling thread, without the worker thread or the pool.

use crate::columns::{Columns, ColumnsMut, Keep, Sample, FINISHES, STATUSES};
use crate::inputs::ProblemArgs;
use crate::interrupt::cancellable;
use crate::py_error;
use metamer::core::error::Error;
use metamer::core::names::Choice;
use metamer::core::solve::record::{setup_notes, solution_notes, BatchScale};
use metamer::core::solve::repeats::Repeats;
use metamer::core::solve::{reconstruct_many, Setup};
use metamer::core::spectra::colour_input::ColourInput;
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};

/// Rows per parallel chunk (between two cancel checks).
const CHUNK: usize = 256;

/// Calls of at most this many rows run on the calling thread: they end in milliseconds, well
/// within a Ctrl-C's patience, and a worker thread and the pool would cost more than their solve.
const INLINE_ROWS: usize = 8;

/// What a chunk says beyond its columns: the notes and errors of its rows (few), by row of the
/// chunk, and its part of the batch's scale check.
#[derive(Default)]
struct Said {
    notes: Vec<(usize, Vec<String>)>,
    errors: Vec<(usize, String)>,
    scale: BatchScale,
}

/// A call's columns, what its chunks said, and the repeats when some rows repeated others.
type Solved<T> = (Columns<T>, Vec<Said>, Option<Repeats>);

/// The problem a call solves, shared by its workers.
struct Batch<'a> {
    setup: &'a Setup,
    input: ColourInput,
    /// The rows as given, row-major.
    rows: &'a [f64],
    /// Values per given row.
    width: usize,
}

impl Batch<'_> {
    /// Solves the given rows `work` (indices into the batch) into `out` (one row each, in
    /// order), unless `cancel` is raised first.
    fn solve<T: Sample>(&self, work: &[usize], mut out: ColumnsMut<'_, T>) -> Result<Said, Error> {
        let (channels, samples) = (self.setup.space.channels(), self.setup.settings.grid.len());
        let row = |i: usize| self.rows[i * self.width..(i + 1) * self.width].to_vec();
        let goals: Vec<_> = work
            .iter()
            .map(|&i| self.input.target(row(i), &self.setup.space, ""))
            .collect();
        let valid: Vec<_> = goals
            .iter()
            .filter_map(|g| g.as_ref().ok())
            .cloned()
            .collect();
        let mut solved = reconstruct_many(&valid, self.setup).into_iter();
        let mut said = Said::default();
        for (k, goal) in goals.into_iter().enumerate() {
            let s = match goal {
                Err(e) => Err(e),
                Ok(_) => solved.next().expect("one solution per valid row"),
            };
            // A colour the core cannot solve at all (e.g. a spectrum that overflows f64 once
            // scaled back) is that row's invalid input too; only a cancel stops the batch.
            match s {
                Ok(s) => {
                    out.solved(k, &s, channels);
                    said.scale.add(&s);
                    let notes = solution_notes(&s);
                    if !notes.is_empty() {
                        said.notes.push((k, notes));
                    }
                }
                Err(Error::Cancelled) => return Err(Error::Cancelled),
                Err(e) => {
                    out.invalid(k, channels, samples);
                    said.errors.push((k, e.to_string()));
                }
            }
        }
        Ok(said)
    }

    /// Solves `work` into `out`, in chunks over the pool, each chunk first checking `cancel`.
    fn solve_all<T: Sample>(
        &self,
        work: &[usize],
        out: &mut Columns<T>,
        cancel: &AtomicBool,
    ) -> Result<Vec<Said>, Error> {
        let (channels, samples) = (self.setup.space.channels(), self.setup.settings.grid.len());
        let parts = out.split(CHUNK, work.len(), channels, samples);
        if work.len() <= INLINE_ROWS {
            // (One chunk: handing it to the pool would cost more than its solve.)
            return parts
                .into_iter()
                .map(|part| self.solve(work, part))
                .collect();
        }
        parts
            .into_par_iter()
            .enumerate()
            .map(|(c, part)| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Error::Cancelled);
                }
                let rows = &work[(c * CHUNK).min(work.len())..((c + 1) * CHUNK).min(work.len())];
                self.solve(rows, part)
            })
            .collect()
    }
}

/// Reconstructs a spectrum for every row of `rgb` (n × channels, C-contiguous float64).
///
/// Returns a dict of arrays shaped `lead` (the colours' leading shape, whose product is n) and
/// their own axis, those `keep` names: `values` (n × L; float32 when `single`),
/// `target`, `achieved` (n × N), `residual`, `relative_residual`, `elapsed_s` (n), `steps` (n,
/// int64), `spectrum_from`, and for `reachability` the columns `reachability_decided` (n, bool),
/// `nearest_reachable` (n × N), `distance_to_reachable` and `distance_lower_bound` (n; NaN where
/// not decided). Always: `status` (and `spectrum_from`) as (n uint8 codes, the names they index),
/// which numpy turns into an array of str at once where n Python strings would not; `notes` (row
/// → that row's notes, where it has any), `setup_notes` (the settings' own, and the batch's scale
/// hint), `errors` (row → message), `distinct` (colours solved), `wavelengths` (L) and `settings`
/// (the JSON the CLI prints).
#[pyfunction]
#[pyo3(signature = (rgb, *, problem, rgb_space, raise_invalid, keep, single, lead))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn reconstruct<'py>(
    py: Python<'py>,
    rgb: PyReadonlyArray2<'py, f64>,
    problem: ProblemArgs,
    rgb_space: String,
    raise_invalid: bool,
    keep: Vec<String>,
    single: bool,
    lead: Vec<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let keep = Keep::of(&keep);
    if lead.iter().product::<usize>() != rgb.as_array().nrows() {
        return Err(PyValueError::new_err(format!(
            "lead {lead:?} does not hold the {} rows of rgb",
            rgb.as_array().nrows()
        )));
    }
    if single {
        run::<f32>(py, rgb, problem, &rgb_space, raise_invalid, keep, &lead)
    } else {
        run::<f64>(py, rgb, problem, &rgb_space, raise_invalid, keep, &lead)
    }
}

/// [`reconstruct`] with spectra of type `T`.
fn run<'py, T: Sample>(
    py: Python<'py>,
    rgb: PyReadonlyArray2<'py, f64>,
    problem: ProblemArgs,
    rgb_space: &str,
    raise_invalid: bool,
    keep: Keep,
    lead: &[usize],
) -> PyResult<Bound<'py, PyDict>> {
    let setup = problem.prepare_cached()?;
    let input = ColourInput::parse(rgb_space).map_err(py_error)?;
    let (n, given_channels) = rgb.as_array().dim();
    // A copy, made while the GIL is held: during the solve another Python thread may write into
    // the caller's array, and the rows must be the numbers as they were at the call.
    let owned: Vec<f64> = match rgb.as_slice() {
        Ok(rows) => rows.to_vec(),
        Err(_) => rgb.as_array().iter().copied().collect(),
    };
    let rows: &[f64] = &owned;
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
    let batch = Batch {
        setup: &setup,
        input,
        rows,
        width: given_channels,
    };
    if raise_invalid {
        // Every row is read before any is solved, so a bad one fails the call at once.
        for i in 0..n {
            let row = rows[i * given_channels..(i + 1) * given_channels].to_vec();
            if let Err(e) = input.target(row, &setup.space, "") {
                return Err(PyValueError::new_err(format!("row {i}: {e}")));
            }
        }
    }
    // The solve holds no Python object: other Python threads run meanwhile.
    let work = |cancel: &AtomicBool| -> Result<Solved<T>, Error> {
        let repeats =
            Repeats::of_cancellable(rows, given_channels, cancel).ok_or(Error::Cancelled)?;
        if repeats.all_distinct() {
            let mut out = Columns::new(keep, n, channels, samples);
            let order: Vec<usize> = (0..n).collect();
            let said = batch.solve_all(&order, &mut out, cancel)?;
            return Ok((out, said, None));
        }
        let mut distinct = Columns::new(keep, repeats.distinct(), channels, samples);
        let said = batch.solve_all(&repeats.first, &mut distinct, cancel)?;
        if cancel.load(Ordering::Relaxed) {
            return Err(Error::Cancelled);
        }
        let out = distinct.gather(&repeats.entry, channels, samples);
        Ok((out, said, Some(repeats)))
    };
    let outcome = if n <= INLINE_ROWS {
        // A few colours: on this thread, with the GIL released; a Ctrl-C meanwhile is raised by
        // the next Python instruction after the call.
        let never = AtomicBool::new(false);
        py.detach(|| work(&never))
    } else {
        // Ctrl-C stops the batch between chunks.
        cancellable(py, work)?
    };
    let (columns, said, repeats) = outcome.map_err(py_error)?;
    // Each chunk's notes and errors, by the batch's rows: chunk c's row k is work row
    // w = c·CHUNK + k; without repeats that is batch row w, with them it is entry w, whose
    // notes or error every row of that entry shares.
    let mut scale = BatchScale::default();
    let mut entry_notes: HashMap<usize, &Vec<String>> = HashMap::new();
    let mut entry_errors: HashMap<usize, &String> = HashMap::new();
    for (c, part) in said.iter().enumerate() {
        scale = scale.merge(part.scale);
        for (k, text) in &part.notes {
            entry_notes.insert(c * CHUNK + k, text);
        }
        for (k, message) in &part.errors {
            entry_errors.insert(c * CHUNK + k, message);
        }
    }
    let (notes, errors) = (PyDict::new(py), PyDict::new(py));
    let mut first_error: Option<(usize, &String)> = None;
    // Each entry's notes as Python strings once: the rows that share an entry share them.
    let mut said_in_python: HashMap<usize, Vec<Bound<'py, PyString>>> = HashMap::new();
    let mut row_says = |i: usize, w: usize| -> PyResult<()> {
        if let Some(text) = entry_notes.get(&w) {
            let strings = said_in_python
                .entry(w)
                .or_insert_with(|| text.iter().map(|t| PyString::new(py, t)).collect());
            notes.set_item(i, PyList::new(py, strings.iter())?)?;
        }
        if let Some(message) = entry_errors.get(&w) {
            errors.set_item(i, format!("row {i}: {message}"))?;
            if first_error.is_none_or(|(j, _)| i < j) {
                first_error = Some((i, message));
            }
        }
        Ok(())
    };
    match &repeats {
        None => {
            let mut ws: Vec<usize> = entry_notes
                .keys()
                .chain(entry_errors.keys())
                .copied()
                .collect();
            ws.sort_unstable();
            ws.dedup();
            for w in ws {
                row_says(w, w)?;
            }
        }
        Some(r) if !entry_notes.is_empty() || !entry_errors.is_empty() => {
            for (i, &e) in r.entry.iter().enumerate() {
                // (Many rows may share an entry's notes: Ctrl-C still stops the call here.)
                if i.is_multiple_of(CHUNK) {
                    py.check_signals()?;
                }
                row_says(i, e as usize)?;
            }
        }
        Some(_) => {}
    }
    if raise_invalid {
        // (A row the solver refused, which reading could not tell: the first in the batch.)
        if let Some((i, message)) = first_error {
            return Err(PyValueError::new_err(format!("row {i}: {message}")));
        }
    }
    // Each column in the colours' own leading shape (`lead`: `[]` for one colour, `[n]` for a
    // table, `[h, w]` for an image), so the package hands them on as they are.
    fn shaped<'py, X: numpy::Element>(
        py: Python<'py>,
        data: Vec<X>,
        lead: &[usize],
        width: Option<usize>,
    ) -> Bound<'py, numpy::PyArrayDyn<X>> {
        let shape: Vec<usize> = lead.iter().copied().chain(width).collect();
        numpy::ndarray::ArrayD::from_shape_vec(numpy::ndarray::IxDyn(&shape), data)
            .expect("one row per colour")
            .into_pyarray(py)
    }
    let out = PyDict::new(py);
    if keep.values {
        out.set_item("values", shaped(py, columns.values, lead, Some(samples)))?;
    }
    for (kept, key, column, width) in [
        (keep.target, "target", columns.target, Some(channels)),
        (keep.achieved, "achieved", columns.achieved, Some(channels)),
        (keep.residual, "residual", columns.residual, None),
        (
            keep.relative_residual,
            "relative_residual",
            columns.relative,
            None,
        ),
        (keep.elapsed_s, "elapsed_s", columns.elapsed, None),
        (
            keep.reachability,
            "nearest_reachable",
            columns.nearest,
            Some(channels),
        ),
        (
            keep.reachability,
            "distance_to_reachable",
            columns.distance,
            None,
        ),
        (
            keep.reachability,
            "distance_lower_bound",
            columns.bound,
            None,
        ),
    ] {
        if kept {
            out.set_item(key, shaped(py, column, lead, width))?;
        }
    }
    if keep.steps {
        out.set_item("steps", shaped(py, columns.steps, lead, None))?;
    }
    if keep.reachability {
        out.set_item(
            "reachability_decided",
            shaped(py, columns.decided, lead, None),
        )?;
    }
    out.set_item(
        "status",
        (shaped(py, columns.status, lead, None), STATUSES.to_vec()),
    )?;
    if keep.spectrum_from {
        out.set_item(
            "spectrum_from",
            (shaped(py, columns.from, lead, None), FINISHES.to_vec()),
        )?;
    }
    out.set_item("notes", notes)?;
    let mut said_once = setup_notes(&setup, input);
    said_once.extend(scale.note());
    out.set_item("setup_notes", said_once)?;
    out.set_item("errors", errors)?;
    out.set_item("distinct", repeats.as_ref().map_or(n, Repeats::distinct))?;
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
    let setup = problem.prepare_cached()?;
    let space = &setup.space;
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
