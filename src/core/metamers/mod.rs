//! The metamer set: not one spectrum for a colour, but all of them.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`envelope`] | per wavelength, the lowest and highest value any metamer can take |
//! | [`envelope_record`] | the record `metamer envelope` prints, and why an envelope is empty |
//! | [`mismatch`] | how metamers under one viewing look under another (ΔE2000 tables) |

pub mod envelope;
pub mod envelope_record;
pub mod mismatch;

// The group's entry points, so callers (the CLI, the tests) need not know which file holds them.
pub use envelope::{envelope, envelope_with, Envelope, EnvelopeStatus};
pub use envelope_record::EnvelopeRecord;
