//! Tests of the command line: the `metamer` binary run as a user would, its output and exit codes.

mod common;
mod envelope;
mod images;
mod mismatch_body;
mod npy_batches;
mod reconstruct;
mod report;
mod trust;
