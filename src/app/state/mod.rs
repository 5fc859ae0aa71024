//! What the explorer holds: one [`session::Session`] that owns every piece of data, the settings as
//! chosen, the commands the panels send, and sessions as files. Nothing here runs work or draws; the
//! state of each feature's background work (its job handle and last result) is a plain type here,
//! filled by [`crate::app::jobs`].
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`session`] | the one owner: image, truth, settings, selection, results, job handles |
//! | [`choices`] | the settings as the user chooses them, and their translation to core settings |
//! | [`command`] | what a panel asks for, applied between frames |
//! | [`session_file`] | sessions as JSON files |
//! | [`features`] | each feature's job state: compare, envelope, mismatch, exports, the pinned A |
//! | [`error_map_state`] | the Error map view's: method, metric, the last map and its job |
//! | [`body_state`] | the Body view's: the body, its solid, how it is drawn, the point's metamer |
//! | [`display`] | the display copy of an image (sRGB-encoded, at most a given size) |
//! | [`dialogs`] | file dialogs, and the typed path that stands in when none can open |

pub mod body_state;
pub mod choices;
pub mod command;
pub mod dialogs;
pub mod display;
pub mod error_map_state;
pub mod features;
pub mod session;
pub mod session_file;
