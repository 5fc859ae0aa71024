//! `read_cube` and `evaluate`: spectral images as truth, through the same core functions as
//! `metamer evaluate` ([`metamer::core::report::evaluate`]).

use crate::inputs::ProblemArgs;
use crate::interrupt::cancellable;
use crate::py_error;
use metamer::core::image::cube_truth::CubeTruth;
use metamer::core::image::spectral_cube::{SpectralCube, SpectrumKind};
use metamer::core::methods::{Method, Preparation};
use metamer::core::report::evaluate::{
    check_kind, evaluate as score, reference, Recoverer, METRICS,
};
use metamer::core::solve::Control;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Reads a spectral image (`.exr`, `.hdr` or a folder of band images, the wavelengths of a
/// folder's bands given or read from the names): a dict of `values` (H, W, L) float32,
/// `wavelengths`, `kind` and `notes`.
#[pyfunction]
#[pyo3(signature = (path, *, band_wavelengths))]
pub(crate) fn read_cube<'py>(
    py: Python<'py>,
    path: PathBuf,
    band_wavelengths: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let cube = py
        .detach(|| match &band_wavelengths {
            Some(nm) => SpectralCube::read_band_folder(&path, Some(nm)),
            None => SpectralCube::open(&path),
        })
        .map_err(py_error)?;
    let out = PyDict::new(py);
    let (h, w, l) = (cube.height, cube.width, cube.bands());
    out.set_item("wavelengths", cube.wavelengths_nm)?;
    out.set_item("kind", cube.kind.name())?;
    out.set_item("notes", cube.notes)?;
    let values = Array3::from_shape_vec((h, w, l), cube.values).expect("H × W × L values");
    out.set_item("values", values.into_pyarray(py))?;
    Ok(out)
}

/// Scores the paper's method under `problem` and each reference method of `methods` on every
/// pixel of `values` (H, W, L) with band wavelengths `wavelengths` (module doc of the core):
/// a dict of `methods` (a list of dicts: `name`, `stats` {metric: {mean, median, p95, max,
/// undefined}}, `statuses`, `us_per_pixel`, `maps` {metric: (H, W) float32}), `wavelengths`
/// (the scored grid samples), `first_light`, `second_viewing`, `notes` and `settings` (JSON).
#[pyfunction]
#[pyo3(signature = (values, wavelengths, *, kind, methods, second_light, problem))]
pub(crate) fn evaluate<'py>(
    py: Python<'py>,
    values: PyReadonlyArray3<'py, f32>,
    wavelengths: Vec<f64>,
    kind: &str,
    methods: Vec<String>,
    second_light: String,
    problem: ProblemArgs,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = match kind {
        "reflectance" => SpectrumKind::Reflectance,
        "emission" => SpectrumKind::Emission,
        other => {
            return Err(PyValueError::new_err(format!(
                "kind={other:?}: 'reflectance' or 'emission'"
            )))
        }
    };
    let shape = values.as_array().shape().to_vec();
    let (h, w, l) = (shape[0], shape[1], shape[2]);
    if l != wavelengths.len() {
        return Err(PyValueError::new_err(format!(
            "the cube has {l} bands and {} wavelengths were given",
            wavelengths.len()
        )));
    }
    if h == 0 || w == 0 || l == 0 {
        return Err(PyValueError::new_err(format!(
            "an empty cube: shape ({h}, {w}, {l})"
        )));
    }
    if let Some(v) = wavelengths.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(PyValueError::new_err(format!(
            "wavelength {v} is not a positive number"
        )));
    }
    if let Some(p) = wavelengths.windows(2).find(|p| p[1] <= p[0]) {
        return Err(PyValueError::new_err(format!(
            "the wavelengths must increase: {} nm is followed by {} nm",
            p[0], p[1]
        )));
    }
    let methods = methods
        .iter()
        .map(|n| Method::parse(n))
        .collect::<Result<Vec<_>, _>>()
        .map_err(py_error)?;
    let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
    check_kind(kind, &names).map_err(py_error)?;
    let setup = problem.prepare_cached()?;
    let cube = SpectralCube {
        width: w,
        height: h,
        wavelengths_nm: wavelengths,
        values: values.as_array().iter().copied().collect(),
        kind,
        notes: Vec::new(),
    };
    let truth =
        CubeTruth::new(std::sync::Arc::new(cube), &setup.settings.grid).map_err(py_error)?;
    let how = Preparation {
        cache_dir: Preparation::default_cache_dir(),
        ..Preparation::default()
    };
    let mut recoverers = vec![Recoverer::Paper(&setup)];
    for m in methods.iter().filter(|m| m.name() != "paper") {
        recoverers.push(reference(m, &setup.settings.grid, &how).map_err(py_error)?);
    }
    let progress = |_: f32| {};
    let evaluation = cancellable(py, |cancel| {
        score(
            &truth,
            &recoverers,
            &second_light,
            &Control {
                cancel,
                progress: &progress,
            },
        )
    })?
    .map_err(py_error)?;
    let out = PyDict::new(py);
    out.set_item("wavelengths", truth.scored_wavelengths())?;
    out.set_item("first_light", &evaluation.first_light)?;
    out.set_item("second_viewing", &evaluation.second_viewing)?;
    out.set_item("notes", &truth.notes)?;
    let settings = serde_json::to_value(&setup.settings).expect("settings serialise");
    out.set_item("settings", settings.to_string())?;
    let mut rows = Vec::new();
    for m in evaluation.methods {
        let row = PyDict::new(py);
        row.set_item("name", &m.name)?;
        row.set_item("us_per_pixel", m.us_per_pixel)?;
        let statuses = PyDict::new(py);
        for (k, v) in &m.statuses {
            statuses.set_item(k, v)?;
        }
        row.set_item("statuses", statuses)?;
        let (stats, maps) = (PyDict::new(py), PyDict::new(py));
        for (k, ((metric, _, _), map)) in METRICS.iter().zip(m.maps).enumerate() {
            let s = &m.stats[k];
            let d = PyDict::new(py);
            d.set_item("mean", s.mean)?;
            d.set_item("median", s.median)?;
            d.set_item("p95", s.p95)?;
            d.set_item("max", s.max)?;
            d.set_item("undefined", s.undefined)?;
            stats.set_item(*metric, d)?;
            let a = Array2::from_shape_vec((h, w), map).expect("H × W values");
            maps.set_item(*metric, a.into_pyarray(py))?;
        }
        row.set_item("stats", stats)?;
        row.set_item("maps", maps)?;
        rows.push(row);
    }
    out.set_item("methods", rows)?;
    Ok(out)
}
