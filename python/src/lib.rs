//! Python bindings of Metamer's core: the extension module `metamer._metamer`.
//!
//! The bindings are thin on purpose. Every function here turns numpy arrays and Python names into
//! the core's types, calls the same core function the CLI and the explorer call, and hands back
//! flat numpy arrays in a dict; the pure-Python package (`python/metamer/`) gives them their
//! shapes, names and colour-science conversions. Nothing numerical is re-implemented here.
//!
//! | file | what it holds |
//! |------|---------------|
//! | `interrupt` | work with the GIL released that Ctrl-C still stops |
//! | `inputs` | grids, curve sets given as data, the settings: Python values → core types |
//! | `columns` | the columns `reconstruct` returns, written in place by the workers, only those kept |
//! | `solve` | `reconstruct`: many colours through the cycle or `newton`, in parallel, GIL released; their ΔE₀₀ when asked |
//! | `images` | `slices`: monochromatic slices of a whole image through the image engine, Ctrl-C cancels |
//! | `evaluate` | `read_cube` and `evaluate`: spectral images as truth, scored per pixel and per method |
//! | `tools` | reference methods, the envelope, the mismatch table, the built-in catalogue |

mod columns;
mod evaluate;
mod images;
mod inputs;
mod interrupt;
mod solve;
mod tools;

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;

/// A core error as a Python exception with the core's one-line message: `ValueError` for every
/// problem with the input (a bad name, curve, tolerance, target), `KeyboardInterrupt` for a
/// cancelled job.
pub(crate) fn py_error(e: metamer::core::error::Error) -> PyErr {
    match e {
        metamer::core::error::Error::Cancelled => PyKeyboardInterrupt::new_err("cancelled"),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// The extension module.
#[pymodule]
fn _metamer(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve::reconstruct, m)?)?;
    m.add_function(wrap_pyfunction!(solve::delta_e, m)?)?;
    m.add_function(wrap_pyfunction!(images::slices, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::read_cube, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(tools::method, m)?)?;
    m.add_function(wrap_pyfunction!(tools::envelope, m)?)?;
    m.add_function(wrap_pyfunction!(tools::mismatch, m)?)?;
    m.add_function(wrap_pyfunction!(tools::catalogue, m)?)?;
    m.add_function(wrap_pyfunction!(tools::builtin_curves, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
