//! The metamer set: not one spectrum for a colour, but all of them.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`envelope`](mod@envelope) | per wavelength, the lowest and highest value any metamer can take |
//! | [`envelope_record`] | the record `metamer envelope` prints, and why an envelope is empty |
//! | [`mismatch`] | how metamers under one viewing look under another (ΔE2000 tables) |
//! | [`support`] | the most of a linear reading over the metamer set: a warm-started simplex |
//! | [`hull`] | exact convex hulls of support points (2-D and 3-D) and volumes |
//! | [`body`] | the metamer mismatch body: every colour the metamers take under another viewing |
//! | [`body_flat`] | the body's flat cases: a polygon refined edge by edge, a point or a segment |
//! | [`body_geometry`] | the refinement's directions, spans and coordinates; a spectrum's transitions |
//! | [`body_setup`] | a body's problem from the settings and a second viewing |
//! | [`two_viewings`] | one spectrum with a colour under each of two viewings (a 6-channel target) |
//! | [`body_record`] | what `metamer mismatch-body` prints (JSON, PLY, OBJ) |

pub mod body;
pub mod body_flat;
pub mod body_geometry;
pub mod body_record;
pub mod body_setup;
pub mod envelope;
pub mod envelope_record;
pub mod hull;
pub mod mismatch;
pub mod support;
pub mod two_viewings;

// The group's entry points, so callers (the CLI, the tests) need not know which file holds them.
pub use envelope::{envelope, envelope_with, Envelope, EnvelopeStatus};
pub use envelope_record::EnvelopeRecord;
