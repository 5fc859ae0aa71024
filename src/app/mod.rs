//! The egui explorer (feature `gui`). It draws state and sends work to background jobs; it never
//! runs a long computation on the UI thread. Three layers, imported in one direction
//! (views → jobs → state; the explorer above them all):
//!
//! | folder / file | what it holds |
//! |---------------|---------------|
//! | [`state`] | the one [`state::session::Session`], the settings as chosen, commands, session files |
//! | [`jobs`] | the background work of each feature: started when a view needs it, polled between frames |
//! | [`views`] | one file per panel: draws the session and emits commands |
//! | [`explorer`] | composes the panels and applies their commands between frames |
//! | [`screenshot`] | `--screenshot FILE`: a frame saved once everything is computed |

pub mod explorer;
pub mod jobs;
pub mod screenshot;
pub mod state;
pub mod views;

pub use explorer::{Explorer, StartOptions};

/// Opens the explorer window and runs until it is closed.
pub fn run(start: StartOptions) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Metamer")
            .with_inner_size([1440.0, 900.0])
            .with_min_inner_size([960.0, 640.0])
            .with_drag_and_drop(true),
        // A screenshot run must not read or overwrite the user's saved settings.
        persist_window: start.screenshot.is_none(),
        ..Default::default()
    };
    let screenshot = start.screenshot.is_some();
    eframe::run_native(
        "metamer",
        options,
        Box::new(move |cc| {
            let saved = if screenshot {
                Default::default()
            } else {
                cc.storage
                    .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
                    .unwrap_or_default()
            };
            Ok(Box::new(Explorer::new(
                &cc.egui_ctx,
                saved,
                jobs::job::Exec::Threads,
                start,
            )))
        }),
    )
}
