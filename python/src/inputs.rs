//! Python values → the core's types: the wavelength grid, curve sets given as arrays, and the
//! [`Settings`] a call names. The checks are the core's ([`WavelengthGrid::new`],
//! [`CurveSet::from_samples`], [`Settings::prepare_with`]) but one: that explicit wavelengths
//! are uniformly spaced, which only an array of samples can get wrong.

use crate::py_error;
use metamer::core::solve::{GivenCurves, Settings, Setup};
use metamer::core::spectra::{CurveSet, WavelengthGrid};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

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

/// Setups already prepared, by [`ProblemArgs::key`]: a loop over colours in a notebook calls with
/// the same problem each time, and preparing it (reading and resampling curves, the basis's Gram
/// matrix, the pixel mapping) costs far more than solving one colour. Preparing is a pure
/// function of the arguments, so a cached setup is the one a fresh call would build.
static SETUPS: OnceLock<Mutex<HashMap<Vec<u8>, Arc<Setup>>>> = OnceLock::new();

/// Problems the cache keeps at most; past it, it starts again empty (a notebook uses a few).
const CACHED_SETUPS: usize = 32;

impl ProblemArgs {
    /// The arguments as bytes that are equal exactly when the arguments are: every string with
    /// its length, every number by its bits, each option marked. Curves given as data are part
    /// of it, so two different data sets under one name are two problems; a name that is a file
    /// (a CSV of curves) brings the file's size and modification time, so an edited file is
    /// read again (a file edited twice within the file system's time resolution, to the same
    /// size, would not be: the same limit as `make`'s).
    fn key(&self) -> Vec<u8> {
        fn text(out: &mut Vec<u8>, s: &str) {
            out.extend((s.len() as u64).to_le_bytes());
            out.extend(s.as_bytes());
            // (The core reads a name as a file when, trimmed, it ends in `.csv`; a mode names
            // one after its colon: `reflectance:light.csv`. The file is keyed by where it is —
            // a relative name means another file after a change of directory — and by its size
            // and modification time.)
            let file = |p: &&str| p.to_ascii_lowercase().ends_with(".csv");
            for path in std::iter::once(s)
                .chain(s.split_once(':').map(|(_, p)| p))
                .map(str::trim)
                .filter(file)
            {
                if let Ok(real) = std::fs::canonicalize(path) {
                    out.extend(real.to_string_lossy().as_bytes());
                }
                if let Ok(meta) = std::fs::metadata(path) {
                    out.extend(meta.len().to_le_bytes());
                    let modified = meta
                        .modified()
                        .ok()
                        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                        .unwrap_or_default();
                    out.extend(modified.as_nanos().to_le_bytes());
                }
            }
        }
        fn numbers(out: &mut Vec<u8>, v: &[f64]) {
            out.extend((v.len() as u64).to_le_bytes());
            for x in v {
                out.extend(x.to_bits().to_le_bytes());
            }
        }
        fn option(out: &mut Vec<u8>, v: Option<f64>) {
            out.push(v.is_some() as u8);
            out.extend(v.unwrap_or(0.0).to_bits().to_le_bytes());
        }
        let mut out = Vec::with_capacity(256);
        for s in [
            &self.response,
            &self.basis,
            &self.mode,
            &self.order,
            &self.solver,
        ] {
            text(&mut out, s);
        }
        text(&mut out, &self.luminance);
        out.extend((self.constraints.len() as u64).to_le_bytes());
        for c in &self.constraints {
            text(&mut out, c);
        }
        option(&mut out, self.eps);
        option(&mut out, self.rel_eps);
        out.extend((self.max_steps as u64).to_le_bytes());
        out.push(self.dual_basis as u8);
        out.push(self.fallback as u8);
        out.push(self.wavelengths.is_some() as u8);
        numbers(&mut out, self.wavelengths.as_deref().unwrap_or(&[]));
        out.push(self.grid_range.is_some() as u8);
        let (a, b, c) = self.grid_range.unwrap_or_default();
        numbers(&mut out, &[a, b, c]);
        for curves in [
            &self.response_curves,
            &self.basis_curves,
            &self.illuminant_curves,
        ] {
            out.push(curves.is_some() as u8);
            if let Some((name, wavelengths, labels, columns)) = curves {
                text(&mut out, name);
                numbers(&mut out, wavelengths);
                out.extend((labels.len() as u64).to_le_bytes());
                for l in labels {
                    text(&mut out, l);
                }
                out.extend((columns.len() as u64).to_le_bytes());
                for c in columns {
                    numbers(&mut out, c);
                }
            }
        }
        out
    }

    /// [`ProblemArgs::prepare`], from the cache of setups when this problem was prepared before.
    pub fn prepare_cached(self) -> PyResult<Arc<Setup>> {
        let key = self.key();
        let cache = SETUPS.get_or_init(Default::default);
        if let Some(setup) = cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
            return Ok(setup);
        }
        let setup = Arc::new(self.prepare()?);
        if let Ok(mut c) = cache.lock() {
            if c.len() >= CACHED_SETUPS {
                c.clear();
            }
            c.insert(key, Arc::clone(&setup));
        }
        Ok(setup)
    }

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
