//! Tests of the explorer (feature `gui`), driven through egui_kittest as a person would; the
//! rendered snapshots need the `snapshots` feature.

#![cfg(feature = "gui")]

mod body;
mod common;
mod explore;
mod exports;
mod metamers;
mod snapshots;
mod spectral;
mod trust;
mod trust_views;
