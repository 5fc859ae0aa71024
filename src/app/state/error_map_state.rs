//! The Error map view's state: which method and metric it maps, the last map, and its job.

use crate::app::jobs::job::Job;
use crate::core::report::evaluate::MethodEvaluation;
use std::sync::Arc;

/// What a map was computed for: (settings generation, image generation, method, second light).
pub type ErrorMapKey = (u64, u64, String, String);

/// A method's map of the spectral image, as the view shows it.
pub struct ErrorMap {
    /// What it was computed for.
    pub key: ErrorMapKey,
    /// Per-pixel errors and their statistics.
    pub scores: Arc<MethodEvaluation>,
    /// How the second ΔE₀₀ was taken.
    pub second_viewing: String,
}

/// The view's state (not saved between runs).
pub struct ErrorMapState {
    /// `paper` (the current settings) or a reference method's name.
    pub method: String,
    /// The metric shown: an index into [`crate::core::report::evaluate::METRICS`].
    pub metric: usize,
    /// The last map computed.
    pub map: Option<ErrorMap>,
    /// The map being computed, with its key.
    pub job: Option<(ErrorMapKey, Job<Result<ErrorMap, String>>)>,
    /// The texture of the shown map: (key, metric, texture).
    pub texture: Option<(ErrorMapKey, usize, egui::TextureHandle)>,
}

impl Default for ErrorMapState {
    fn default() -> Self {
        Self {
            method: "paper".into(),
            metric: 0,
            map: None,
            job: None,
            texture: None,
        }
    }
}
