//! The record `metamer reconstruct --method NAME` prints for each colour, as a type (see
//! [`crate::core::solve::record`] for the solver's).

use crate::core::methods::frame::{MODE, RESPONSE};
use crate::core::methods::{Frame, Method, Recovery};
use crate::core::spectra::space::Target;
use serde::{Deserialize, Serialize};

/// One reference method's result on one colour, in its frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodRecord {
    /// The method's name.
    pub method: String,
    /// Its parameters, as one line.
    pub settings: String,
    /// The frame it works in (mode and response set).
    pub frame: String,
    /// The frame's grid, nm.
    pub wavelengths_nm: Vec<f64>,
    /// The reflectance.
    pub values: Vec<f64>,
    /// The colour asked for.
    pub target: Vec<f64>,
    /// The colour the reflectance gives, recomputed from it.
    pub achieved: Vec<f64>,
    /// ‖target − achieved‖.
    pub residual: f64,
    /// ΔE2000 between target and achieved.
    pub de2000: f64,
    /// Iterations taken (0 for a closed form).
    pub iterations: usize,
    /// Whether the method met its own accuracy.
    pub converged: bool,
    /// Time for this colour, s.
    pub elapsed_s: f64,
}

impl MethodRecord {
    /// The record of `method`'s recovery `r` of `target` in `frame`, which took `elapsed_s`.
    pub fn of(
        method: &Method,
        frame: &Frame,
        target: &Target,
        r: &Recovery,
        elapsed_s: f64,
    ) -> Self {
        let achieved = frame.achieved_by(&r.values);
        MethodRecord {
            method: method.name().to_string(),
            settings: method.settings(),
            frame: format!("{MODE}, {RESPONSE}"),
            wavelengths_nm: frame.grid().wavelengths_nm(),
            values: r.values.clone(),
            target: target.0.clone(),
            residual: target.distance(&achieved),
            achieved: achieved.0,
            de2000: frame.delta_e(target, &r.values),
            iterations: r.iterations,
            converged: r.converged,
            elapsed_s,
        }
    }
}
