//! Tests of the command line: the `metamer` binary run as a user would, its output and exit codes.

mod images;
mod reconstruct;
