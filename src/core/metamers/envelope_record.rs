//! The record `metamer envelope` prints (DESIGN.md's command-line contract), as a type, and the
//! one-line reason an envelope is empty.

use crate::core::metamers::envelope::{Envelope, EnvelopeStatus};
use crate::core::solve::constraint::Chain;
use crate::core::solve::reconstruct::Setup;
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::space::Target;
use serde::Serialize;

/// The envelope of one colour as the contract's JSON object; no bounds at all when infeasible.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeRecord {
    /// The grid, nm.
    pub wavelengths_nm: Vec<f64>,
    /// The lowest value at each wavelength (`null` where unbounded); absent when infeasible.
    pub lower: Option<Vec<Option<f64>>>,
    /// The highest value at each wavelength (`null` where unbounded); absent when infeasible.
    pub upper: Option<Vec<Option<f64>>>,
    /// Solved, unbounded or infeasible.
    pub status: EnvelopeStatus,
    /// Why there are no bounds, when infeasible.
    pub reason: Option<String>,
    /// The width of the window each bound is a mean over, nm (`null`: single samples).
    pub window_nm: Option<f64>,
    /// How many samples' bounds are the constraint's own limits (the colour adds nothing there).
    pub samples_at_constraint_limits: Option<usize>,
    /// Programmes solved only at the retry's reduced accuracy.
    pub programmes_at_reduced_accuracy: usize,
    /// The colour.
    pub target: Vec<f64>,
    /// Time for all programmes, s.
    pub elapsed_s: f64,
    /// The settings that define the set.
    pub settings: EnvelopeSettings,
}

/// The settings that define a metamer set (the solver's own do not matter to it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeSettings {
    /// The response set.
    pub response: String,
    /// The constraint chain, as specs.
    pub constraints: Vec<String>,
    /// Emission or reflectance under an illuminant.
    pub mode: String,
    /// The grid.
    pub grid: WavelengthGrid,
}

impl EnvelopeRecord {
    /// The record of `e`, the envelope of `target` under `setup`.
    pub fn of(e: &Envelope, target: &Target, setup: &Setup) -> Self {
        let infeasible = e.status == EnvelopeStatus::Infeasible;
        EnvelopeRecord {
            wavelengths_nm: e.wavelengths_nm.clone(),
            lower: (!infeasible).then(|| e.lower.clone()),
            upper: (!infeasible).then(|| e.upper.clone()),
            status: e.status,
            reason: infeasible.then(|| infeasible_reason(e, &setup.system.constraint)),
            window_nm: e.window_nm,
            samples_at_constraint_limits: (!infeasible).then(|| e.at_region_limits()),
            programmes_at_reduced_accuracy: e.reduced_accuracy,
            target: target.0.clone(),
            elapsed_s: e.elapsed.as_secs_f64(),
            settings: EnvelopeSettings {
                response: setup.settings.response.clone(),
                constraints: setup.system.constraint.specs(),
                mode: setup.settings.mode.clone(),
                grid: setup.settings.grid,
            },
        }
    }
}

/// Why an infeasible envelope has no bounds, in one line: the constraints alone leave no value at
/// some wavelength, or no spectrum within them has the colour.
pub fn infeasible_reason(e: &Envelope, constraint: &Chain) -> String {
    let specs = constraint.specs().join(" ");
    match e.region.empty_at() {
        Some(i) => format!(
            "infeasible: the constraints {specs} leave no value at {} nm",
            e.wavelengths_nm[i]
        ),
        None => format!("infeasible: no spectrum under {specs} has this colour"),
    }
}
