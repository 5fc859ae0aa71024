//! `metamer --screenshot FILE`: wait until the explorer has computed what it shows, save the
//! window as a PNG, and quit. This makes the screenshots in the README and docs/ reproducible.

use std::path::PathBuf;

/// The state of a pending screenshot.
pub struct Screenshot {
    path: PathBuf,
    frames: u32,
    idle_frames: u32,
    requested: bool,
    done: bool,
    started: std::time::Instant,
}

impl Screenshot {
    /// A screenshot to be saved at `path`.
    pub fn new(path: PathBuf) -> Self {
        Self {
            path,
            frames: 0,
            idle_frames: 0,
            requested: false,
            done: false,
            started: std::time::Instant::now(),
        }
    }

    /// True once the screenshot has been saved (or failed) and the window asked to close.
    pub fn done(&self) -> bool {
        self.done
    }

    /// Called every frame: requests the screenshot once work is done, saves it when it arrives.
    pub fn logic(&mut self, ctx: &egui::Context, busy: bool) {
        self.frames += 1;
        self.idle_frames = if busy { 0 } else { self.idle_frames + 1 };
        let timed_out = self.started.elapsed().as_secs() > 120;
        if !self.requested && self.frames > 10 && (self.idle_frames > 5 || timed_out) {
            ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(egui::UserData::default()));
            self.requested = true;
        }
        let shot = ctx.input(|i| {
            i.events.iter().find_map(|e| match e {
                egui::Event::Screenshot { image, .. } => Some(image.clone()),
                _ => None,
            })
        });
        if let Some(image) = shot {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            let saved = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
                .ok_or_else(|| "bad screenshot size".to_string())
                .and_then(|img| img.save(&self.path).map_err(|e| e.to_string()));
            match saved {
                Ok(()) => eprintln!(
                    "metamer: saved {}×{} screenshot to {}",
                    w,
                    h,
                    self.path.display()
                ),
                Err(e) => eprintln!(
                    "metamer: cannot save the screenshot {}: {e}",
                    self.path.display()
                ),
            }
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            self.done = true;
        }
        // Keep frames coming until the shot is taken (only in this mode).
        ctx.request_repaint();
    }
}
