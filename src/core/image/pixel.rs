//! What solving many pixels shares: the per-pixel outcome ([`PixelOutcome`]), the target of a
//! pixel, and a plain list of distinct colours ([`UniqueColours`], for the report's test sets).
//! The image engine itself is [`crate::core::image::engine`]; progress and cancel are
//! [`crate::core::solve::control`].

use crate::core::solve::cycle::{Solution, Status};
use crate::core::spectra::space::ResponseSpace;
use crate::core::spectra::srgb::LinearSrgb;
use std::collections::HashMap;

/// The distinct colours of a set of pixels and, for each pixel, which one it is.
#[derive(Debug, Clone, PartialEq)]
pub struct UniqueColours {
    /// Each distinct linear-sRGB value once, in order of first appearance.
    pub colours: Vec<[f32; 3]>,
    /// For pixel i, the index of its colour in `colours`.
    pub index: Vec<u32>,
}

impl UniqueColours {
    /// Groups `pixels` by exact value (bit pattern, so −0 and 0 differ, harmlessly).
    pub fn of(pixels: impl Iterator<Item = [f32; 3]>) -> Self {
        let mut seen: HashMap<[u32; 3], u32> = HashMap::new();
        let mut colours = Vec::new();
        let index = pixels
            .map(|p| {
                *seen.entry(p.map(f32::to_bits)).or_insert_with(|| {
                    colours.push(p);
                    (colours.len() - 1) as u32
                })
            })
            .collect();
        Self { colours, index }
    }
}

/// The per-pixel outcome kept for maps and summaries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelOutcome {
    /// How the solve ended; `None` when the pixel could not be a target (NaN or ±∞).
    pub status: Option<Status>,
    /// Steps taken.
    pub steps: u32,
    /// ‖t − achieved‖ / ‖t‖ (or ‖t − achieved‖ for black).
    pub relative_residual: f32,
}

impl PixelOutcome {
    pub fn of(s: &Solution) -> Self {
        let norm = s.target.norm();
        Self {
            status: Some(s.status),
            steps: s.steps as u32,
            relative_residual: if norm > 0.0 {
                (s.residual / norm) as f32
            } else {
                s.residual as f32
            },
        }
    }

    /// The outcome of a pixel that could not be solved.
    pub const INVALID: Self = Self {
        status: None,
        steps: 0,
        relative_residual: f32::NAN,
    };

    /// True unless it converged.
    pub fn failed(&self) -> bool {
        self.status != Some(Status::Converged)
    }
}

/// The target of a linear-sRGB pixel in `space`.
pub fn pixel_target(space: &ResponseSpace, p: [f32; 3]) -> crate::core::spectra::space::Target {
    space.target_from_linear_srgb(LinearSrgb(p.map(f64::from)))
}
