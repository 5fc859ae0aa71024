//! Rendered snapshots of the explorer (feature `snapshots`: needs a GL/Vulkan driver; Mesa's
//! software rasteriser works headless). `UPDATE_SNAPSHOTS=1 cargo test --features snapshots`
//! rewrites the reference images in `tests/snapshots/`.
#![cfg(feature = "snapshots")]

use egui_kittest::Harness;
use metamer::app::jobs::job::Exec;
use metamer::app::state::session::{Saved, Tab};
use metamer::app::{Explorer, StartOptions};

fn render(start: StartOptions, name: &str) {
    // The envelope's caption prints its computation time, which differs from run to run; the
    // envelope has its own UI tests (tests/ui/metamers.rs).
    let mut saved = Saved::default();
    saved.view.show_envelope = false;
    let mut h = Harness::builder()
        .with_size([1440.0, 900.0])
        .wgpu()
        .build_eframe(move |cc| Explorer::new(&cc.egui_ctx, saved, Exec::Inline, start));
    h.run();
    h.snapshot(name);
}

#[test]
fn main_view_with_a_pick() {
    render(StartOptions::default(), "main_view");
}

#[test]
fn slices_view() {
    render(
        StartOptions {
            tab: Some(Tab::Slices),
            ..Default::default()
        },
        "slices_view",
    );
}
