//! `metamer report`: how every method trades error against run time, and how every solver holds up
//! on stiff and extreme targets.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`method_report`] | every reference method on the same test sets, timed |
//! | [`error_plot`] | the error-against-time plot |
//! | [`stress`] | the stress suite: its cases and what each solver reported |
//! | [`stress_report`] | the stress suite as CSV and Markdown tables |
//! | [`evaluate`] | a spectral image as truth: every pixel recovered by each method and scored |
//! | [`evaluate_files`] | an evaluation written out: evaluate.json, evaluate.csv, error-map PNGs, the SVG plot |
//! | [`recovery_metrics`] | a recovered spectrum against the true one: RMSE, MRAE, spectral angle, and their statistics |

pub mod error_plot;
pub mod evaluate;
pub mod evaluate_files;
pub mod method_report;
pub mod recovery_metrics;
pub mod stress;
pub mod stress_report;
