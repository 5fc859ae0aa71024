//! The explorer's panels, one file each. A panel draws the session and emits
//! [`crate::app::state::command::Command`]s; it changes nothing itself.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`status_bar`] | open an image, switch views, errors and notices, export progress |
//! | [`settings_panel`] | every choice the core offers, with tooltips and plots of the curves |
//! | [`image`] | zoom, pan, readout, pick and region |
//! | [`spectrum`] | the pick's spectrum, its spread over a region, the envelope band |
//! | [`convergence`] | play, pause, step; the residual against steps or time |
//! | [`slices`] | the paper's Fig. 2: monochromatic slices beside the image |
//! | [`compare`] | every reference method on the pick |
//! | [`mismatch`] | the pick's metamers under another illuminant and observer |
//! | [`body`] | the metamer mismatch body in 3-D, a metamer picked inside it, the spectroscope |
//! | [`body_draw`] | the body's drawing: spaces, turn, frame, faces, the solid's outline, axes |
//! | [`body_metamer`] | the picked point's metamer: status, spectra, convergence, spectroscope |
//! | [`chromaticity`] | the xy diagram |
//! | [`ab`] | A and B side by side |
//! | [`figure_plot`] | a core figure drawn with egui_plot, with its save menu |
//! | [`error_map`] | a spectral image's error per pixel against its truth: map, colour bar, histogram |
//! | [`palette`] | one colour per source of a spectrum (each method by name), shared by every view |
//! | [`plot_png`] | a plot's SVG rasterised to PNG |

pub mod ab;
pub mod body;
pub mod body_draw;
pub mod body_metamer;
pub mod chromaticity;
pub mod compare;
pub mod convergence;
pub mod error_map;
pub mod figure_plot;
pub mod image;
pub mod mismatch;
pub mod palette;
pub mod plot_png;
pub mod settings_panel;
pub mod slices;
pub mod spectrum;
pub mod status_bar;
