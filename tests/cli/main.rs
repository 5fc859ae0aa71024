//! Tests of the command line: the `metamer` binary run as a user would, its output and exit codes.

mod batch_rows;
mod common;
mod entry;
mod envelope;
mod evaluate;
mod image_notes;
mod images;
mod mismatch_body;
mod npy_batches;
mod reconstruct;
mod report;
mod trust;
