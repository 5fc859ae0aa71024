//! What solving many pixels shares: the one rectangle type for pixel regions ([`PixelRect`]), the
//! per-pixel outcome ([`PixelOutcome`]), the target of a pixel, and a plain list of distinct colours ([`UniqueColours`], for the report's test sets).
//! The image engine itself is [`crate::core::image::engine`]; progress and cancel are
//! [`crate::core::solve::control`].

use crate::core::solve::cycle::{Finish, Solution, Status};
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
    /// Where the spectrum came from (the cycle's own iterate, or a bounded least-squares fallback).
    pub finish: Finish,
}

impl PixelOutcome {
    /// The outcome of a finished solve.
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
            finish: s.finish,
        }
    }

    /// The outcome of a pixel that could not be solved.
    pub const INVALID: Self = Self {
        status: None,
        steps: 0,
        relative_residual: f32::NAN,
        finish: Finish::Solver,
    };

    /// True unless it converged.
    pub fn failed(&self) -> bool {
        self.status != Some(Status::Converged)
    }

    /// The pixel's code in a cube's status channel: its row of [`STATUS_CODES`].
    pub fn code(&self) -> u32 {
        match (self.status, self.finish) {
            (None, _) => 0,
            (Some(Status::Converged), f) if f.is_exact_fallback() => 2,
            (Some(Status::Converged), _) => 1,
            (Some(Status::StepCap), _) => 3,
            (Some(Status::Stalled), _) => 4,
            (Some(Status::Diverged), _) => 5,
            (Some(Status::Infeasible), Finish::NearestReachable) => 6,
            (Some(Status::Infeasible), _) => 7,
        }
    }
}

/// The per-pixel status codes written beside a cube's spectra (the EXR channel
/// `metamer.status`, band 0 of the ENVI side file), each with what it means. 0 is what a
/// zeroed buffer holds, so a pixel nobody solved never reads as converged.
pub const STATUS_CODES: [(u32, &str); 8] = [
    (0, "invalid: not a colour (NaN or infinite), written as 0"),
    (1, "converged"),
    (
        2,
        "converged by the exact fallback (bounded least squares) after the cycle stalled",
    ),
    (3, "step_cap"),
    (4, "stalled"),
    (5, "diverged"),
    (6, "infeasible: the nearest reachable spectrum is written"),
    (
        7,
        "infeasible: the solver's own last iterate is written (fallback off)",
    ),
];

/// [`STATUS_CODES`] as one line of text: `0 = invalid: …; 1 = converged; …`.
pub fn status_legend() -> String {
    STATUS_CODES
        .iter()
        .map(|(code, meaning)| format!("{code} = {meaning}"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// How many pixels ended each way: the six outcomes of a whole-image solve, and how many of them
/// were finished by a bounded least-squares fallback.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StatusCounts {
    /// Matched to the tolerance (the recomputed residual holds).
    pub converged: usize,
    /// Stopped at the step limit.
    pub step_cap: usize,
    /// Stopped making progress short of the tolerance.
    pub stalled: usize,
    /// The residual grew.
    pub diverged: usize,
    /// Proven out of the constraint's reach.
    pub infeasible: usize,
    /// Not a colour at all (NaN or ±∞): never solved.
    pub invalid: usize,
    /// Of the converged: the cycle stalled and bounded least squares reached the colour.
    pub exact_fallback: usize,
    /// Of the infeasible: the nearest reachable spectrum was written.
    pub nearest_reachable: usize,
}

impl StatusCounts {
    /// Counts one pixel's outcome.
    pub fn add(&mut self, o: &PixelOutcome) {
        match o.status {
            Some(Status::Converged) => self.converged += 1,
            Some(Status::StepCap) => self.step_cap += 1,
            Some(Status::Stalled) => self.stalled += 1,
            Some(Status::Diverged) => self.diverged += 1,
            Some(Status::Infeasible) => self.infeasible += 1,
            None => self.invalid += 1,
        }
        match o.finish {
            Finish::ExactFallback | Finish::LeastChange => self.exact_fallback += 1,
            Finish::NearestReachable => self.nearest_reachable += 1,
            Finish::Solver => {}
        }
    }

    /// Every pixel counted.
    pub fn total(&self) -> usize {
        self.converged
            + self.step_cap
            + self.stalled
            + self.diverged
            + self.infeasible
            + self.invalid
    }

    /// The pixels that did not converge (step cap, stalled, diverged, infeasible or invalid).
    pub fn not_converged(&self) -> usize {
        self.total() - self.converged
    }

    /// Each outcome with its count, in the order the summaries print them.
    pub fn rows(&self) -> [(Option<Status>, usize); 6] {
        [
            (Some(Status::Converged), self.converged),
            (Some(Status::StepCap), self.step_cap),
            (Some(Status::Stalled), self.stalled),
            (Some(Status::Diverged), self.diverged),
            (Some(Status::Infeasible), self.infeasible),
            (None, self.invalid),
        ]
    }

    /// The one-line summary every whole-image command and view prints, e.g. `262144 converged
    /// (287 by exact fallback), 0 step cap, 0 stalled, 0 diverged, 3 infeasible (nearest reachable
    /// written), 0 invalid`.
    pub fn summary(&self) -> String {
        let mut parts = Vec::new();
        for (status, n) in self.rows() {
            let name = status.map_or("invalid", |s| s.name());
            let extra = match status {
                Some(Status::Converged) if self.exact_fallback > 0 => {
                    format!(" ({} by exact fallback)", self.exact_fallback)
                }
                Some(Status::Infeasible) if self.nearest_reachable > 0 => {
                    format!(" ({} nearest reachable written)", self.nearest_reachable)
                }
                _ => String::new(),
            };
            parts.push(format!("{n} {}{extra}", name.replace('_', " ")));
        }
        parts.join(", ")
    }
}

impl std::ops::AddAssign for StatusCounts {
    fn add_assign(&mut self, other: Self) {
        self.converged += other.converged;
        self.step_cap += other.step_cap;
        self.stalled += other.stalled;
        self.diverged += other.diverged;
        self.infeasible += other.infeasible;
        self.invalid += other.invalid;
        self.exact_fallback += other.exact_fallback;
        self.nearest_reachable += other.nearest_reachable;
    }
}

/// The target of a linear-sRGB pixel in `space`.
pub fn pixel_target(space: &ResponseSpace, p: [f32; 3]) -> crate::core::spectra::space::Target {
    space.target_from_linear_srgb(LinearSrgb(p.map(f64::from)))
}

/// A pixel rectangle: left, top, width, height (clipped to the image when used).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PixelRect {
    /// Left column.
    pub x: usize,
    /// Top row.
    pub y: usize,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
}

impl PixelRect {
    /// The rectangle with left column `x`, top row `y`, `width` columns and `height` rows.
    pub const fn new(x: usize, y: usize, width: usize, height: usize) -> Self {
        Self {
            x,
            y,
            width,
            height,
        }
    }

    /// Whether pixel (x, y) is inside.
    pub fn contains(&self, x: usize, y: usize) -> bool {
        x >= self.x && x < self.x + self.width && y >= self.y && y < self.y + self.height
    }

    /// Whether `other` lies wholly inside this rectangle.
    pub fn contains_rect(&self, other: &PixelRect) -> bool {
        other.x >= self.x
            && other.y >= self.y
            && other.x + other.width <= self.x + self.width
            && other.y + other.height <= self.y + self.height
    }

    /// Whether the two rectangles share a pixel (an empty rectangle shares none).
    pub fn overlaps(&self, other: &PixelRect) -> bool {
        self.width > 0
            && self.height > 0
            && other.width > 0
            && other.height > 0
            && other.x < self.x + self.width
            && self.x < other.x + other.width
            && other.y < self.y + self.height
            && self.y < other.y + other.height
    }

    /// This rectangle clipped to an image of `width` × `height`; `None` if nothing is left.
    pub fn clipped(&self, width: usize, height: usize) -> Option<Self> {
        let x1 = self.x.saturating_add(self.width).min(width);
        let y1 = self.y.saturating_add(self.height).min(height);
        // (`then`, not `then_some`: the widths must not be computed when the rectangle is outside.)
        (self.x < x1 && self.y < y1).then(|| Self {
            x: self.x,
            y: self.y,
            width: x1 - self.x,
            height: y1 - self.y,
        })
    }

    /// The number of pixels.
    pub fn area(&self) -> usize {
        self.width * self.height
    }
}
