//! Plots as data, and their SVG: what the explorer draws on screen and what any plot exports.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`data`] | a figure described as data: axes, ranges, series |
//! | [`svg_file`] | a figure written as a self-contained SVG (ticks, layout and clipping in its folder) |

pub mod data;
pub mod svg_file;
