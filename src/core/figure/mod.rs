//! Plots as data, and their SVG: what the explorer draws on screen and what any plot exports,
//! including the report's error-against-time plots.
//!
//! Why a layer of our own rather than a plotting crate's SVG backend (plotters and others write SVG
//! without any font backend, so that is not the reason): the exported file must be the picture on
//! screen, exact to the data — geometry clipped exactly to the plot area (a `clipPath` plus our
//! own segment and ring clipping, so the file holds only what is visible), sub-pixel coordinates
//! rather than whole pixels, filled bands between two curves (the envelope) with breaks at
//! missing samples, log axes whose ticks read powers of ten, and per-point notes as `data-*`
//! attributes that tests compare with the CSV the plot was drawn from.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`data`] | a figure described as data: axes, ranges, series |
//! | [`svg_file`] | a figure written as a self-contained SVG (ticks, layout and clipping in its folder) |

pub mod data;
pub mod svg_file;

// The group's entry points, so callers (the CLI, the tests) need not know which file holds them.
pub use data::{Figure, Marker, PointNote, Series, SeriesKind};
pub use svg_file::{to_svg, write_svg};
