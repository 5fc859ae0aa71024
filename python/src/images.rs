//! `slices`: monochromatic slices of a whole image, as in the paper's Fig. 2, through the core's
//! image engine (each distinct colour solved once, only the asked wavelengths kept).
//!
//! The work runs with the GIL released and Ctrl-C (KeyboardInterrupt) cancels it through the
//! engine's cancel flag ([`crate::interrupt`]) instead of waiting for the whole image.

use crate::inputs::ProblemArgs;
use crate::interrupt::cancellable;
use crate::py_error;
use metamer::core::image::linear::PixelData;
use metamer::core::image::slices::Slices;
use metamer::core::image::{compute_slices, LinearImage, StatusCounts};
use metamer::core::solve::control::Control;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// An image as Python gives it: a file, or pixels (H × W × 3) with how to read them.
#[derive(FromPyObject)]
pub(crate) enum Pixels<'py> {
    /// Linear-sRGB or encoded-sRGB floats.
    Float(PyReadonlyArray3<'py, f64>),
    /// 8-bit sRGB codes.
    Byte(PyReadonlyArray3<'py, u8>),
    /// 16-bit sRGB codes.
    Word(PyReadonlyArray3<'py, u16>),
}

/// The image of a file or of pixels; `encoded` says that float pixels are sRGB-encoded 0–1
/// (integer pixels always are: 8- and 16-bit codes).
fn image_of(
    file: Option<PathBuf>,
    pixels: Option<Pixels<'_>>,
    encoded: bool,
) -> PyResult<LinearImage> {
    if let Some(path) = file {
        return LinearImage::load(&path).map_err(|e| PyValueError::new_err(e.to_string()));
    }
    let Some(pixels) = pixels else {
        return Err(PyValueError::new_err(
            "give an image file or an array of pixels",
        ));
    };
    let shape = |dim: (usize, usize, usize)| -> PyResult<(usize, usize)> {
        if dim.2 != 3 {
            return Err(PyValueError::new_err(format!(
                "image pixels: expected shape (height, width, 3), got {dim:?}"
            )));
        }
        Ok((dim.0, dim.1))
    };
    let (name, (h, w), data) = match pixels {
        Pixels::Float(a) => {
            let a = a.as_array();
            let hw = shape(a.dim())?;
            let values: Vec<f32> = a.iter().map(|&v| v as f32).collect();
            let data = if encoded {
                // (A NaN is no colour, not a range error: it stays NaN and reads invalid.)
                if let Some(v) = values
                    .iter()
                    .find(|v| v.is_finite() && !(0.0..=1.0).contains(*v))
                {
                    return Err(PyValueError::new_err(format!(
                        "encoded sRGB is 0–1, got {v}: divide 8-bit values by 255 (or give \
                         rgb_space=\"linear-srgb\" for linear values)"
                    )));
                }
                let decoded = values
                    .iter()
                    .map(|&v| metamer::core::spectra::srgb::srgb_decode(f64::from(v)) as f32)
                    .collect();
                PixelData::Linear(decoded)
            } else {
                PixelData::Linear(values)
            };
            ("array", hw, data)
        }
        Pixels::Byte(a) => {
            let a = a.as_array();
            let hw = shape(a.dim())?;
            ("array", hw, PixelData::Srgb8(a.iter().copied().collect()))
        }
        Pixels::Word(a) => {
            let a = a.as_array();
            let hw = shape(a.dim())?;
            ("array", hw, PixelData::Srgb16(a.iter().copied().collect()))
        }
    };
    Ok(LinearImage::from_data(name, w, h, data))
}

/// The slices of an image at `at_nm` (a file path, or `pixels`: H × W × 3 floats — linear sRGB,
/// or encoded when `encoded` — or 8/16-bit codes), every `stride`-th pixel in each direction.
///
/// Returns `planes` (k × H′ × W′ float32; NaN where a pixel is no colour), `wavelengths`, `peak`,
/// `white` (the 99th percentile), `colours` (distinct colours solved), `stride` and `counts`
/// (pixels by status) and `settings` (JSON).
#[pyfunction]
#[pyo3(signature = (at_nm, *, file, pixels, encoded, stride, problem))]
pub(crate) fn slices<'py>(
    py: Python<'py>,
    at_nm: Vec<f64>,
    file: Option<PathBuf>,
    pixels: Option<Pixels<'py>>,
    encoded: bool,
    stride: usize,
    problem: ProblemArgs,
) -> PyResult<Bound<'py, PyDict>> {
    let setup = problem.prepare_cached()?;
    if stride == 0 {
        return Err(PyValueError::new_err("stride must be at least 1"));
    }
    if at_nm.is_empty() || at_nm.iter().any(|w| !w.is_finite()) {
        return Err(PyValueError::new_err(
            "slices: give one or more finite wavelengths, nm",
        ));
    }
    // The engine reads a wavelength off the grid at the nearest end; here that would label the
    // 380 nm slice "300 nm", so it is refused instead.
    let grid = setup.settings.grid;
    let tolerance = 1e-9 * grid.step_nm();
    if let Some(w) = at_nm
        .iter()
        .find(|&&w| w < grid.start_nm() - tolerance || w > grid.end_nm() + tolerance)
    {
        return Err(PyValueError::new_err(format!(
            "slices: {w} nm is outside the grid {}–{} nm (grid= sets another)",
            grid.start_nm(),
            grid.end_nm()
        )));
    }
    let image = image_of(file, pixels, encoded)?;
    let progress = |_: f32| {};
    let slices: Slices = cancellable(py, |cancel| {
        let control = Control {
            cancel,
            progress: &progress,
        };
        compute_slices(&setup, &image, &at_nm, stride, &control)
    })?
    .map_err(|_| py_error(metamer::core::error::Error::Cancelled))?;
    let k = slices.planes.len();
    let flat: Vec<f32> = slices.planes.into_iter().flatten().collect();
    let planes = Array3::from_shape_vec((k, slices.height, slices.width), flat)
        .expect("k planes of height × width");
    let out = PyDict::new(py);
    out.set_item("planes", planes.into_pyarray(py))?;
    out.set_item("wavelengths", slices.wavelengths_nm)?;
    out.set_item("peak", slices.peak)?;
    out.set_item("white", slices.white)?;
    out.set_item("colours", slices.colours)?;
    out.set_item("stride", slices.stride)?;
    out.set_item("counts", counts_dict(py, &slices.counts)?)?;
    let settings = serde_json::to_value(&setup.settings).expect("settings serialise");
    out.set_item("settings", settings.to_string())?;
    Ok(out)
}

/// Pixels by status, spelled as the statuses are.
fn counts_dict<'py>(py: Python<'py>, c: &StatusCounts) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, n) in [
        ("converged", c.converged),
        ("step_cap", c.step_cap),
        ("stalled", c.stalled),
        ("diverged", c.diverged),
        ("infeasible", c.infeasible),
        ("invalid", c.invalid),
        ("exact_fallback", c.exact_fallback),
        ("nearest_reachable", c.nearest_reachable),
    ] {
        d.set_item(name, n)?;
    }
    Ok(d)
}
