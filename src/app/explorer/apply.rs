//! [`Explorer::apply`]: every command a panel can send, applied to the session between frames. The
//! short ones are applied in place; each longer one is a method of its own below.

use super::Explorer;
use crate::app::jobs::job::Job;
use crate::app::state::command::Command;
use crate::app::state::session::Selection;
use crate::app::state::session_file::{SavedSelection, SessionFile};
use crate::core::figure::data::Figure;
use crate::core::image::linear::LinearImage;
use std::path::PathBuf;
use std::sync::Arc;

impl Explorer {
    /// Applies one command to the session.
    pub fn apply(&mut self, c: Command) {
        let s = &mut self.session;
        match c {
            Command::OpenDialog => {
                let picked = rfd::FileDialog::new()
                    .add_filter(
                        "images",
                        &["png", "jpg", "jpeg", "tif", "tiff", "exr", "hdr"],
                    )
                    .pick_file();
                if let Some(path) = picked {
                    self.apply(Command::LoadImage(path));
                }
            }
            Command::LoadImage(path) => self.load_image(path),
            Command::LoadBuiltin => self.load_builtin(),
            Command::Pick { x, y } => {
                // A pick is the user's way to retry a declined preparation, or a cancelled comparison.
                s.compare.declined = false;
                s.compare.key = None;
                if x < s.image.width && y < s.image.height {
                    s.selection = Selection::Pixel { x, y };
                    s.region = None;
                    s.region_job = None;
                    self.start_live(true);
                }
            }
            Command::SelectRegion(rect) => {
                let Some(rect) = rect.clipped(s.image.width, s.image.height) else {
                    return;
                };
                s.selection = Selection::Region(rect);
                s.live = None;
                self.start_region();
            }
            Command::SettingsChanged => self.settings_changed(),
            Command::Play => {
                if let Some(l) = &mut s.live {
                    l.play();
                }
            }
            Command::Pause => {
                if let Some(l) = &mut s.live {
                    l.pause();
                }
            }
            Command::Step => {
                if let Some(l) = &mut s.live {
                    l.step();
                }
            }
            Command::Reset => self.start_live(false),
            Command::Speed(v) => {
                s.saved.view.speed = v;
                if let Some(l) = &mut s.live {
                    l.set_speed(v);
                }
            }
            Command::CancelRegion => {
                if let Some(j) = &s.region_job {
                    j.cancel();
                }
            }
            Command::CancelSlices => {
                for j in [&s.slices.job, &s.slice_single.job].into_iter().flatten() {
                    j.cancel();
                }
            }
            Command::CancelCompare => s.compare.cancel(),
            Command::Export(kind) => {
                if let Some(path) = crate::app::jobs::export::ask_path(kind) {
                    self.apply(Command::ExportTo(kind, path));
                }
            }
            Command::ExportTo(kind, path) => {
                crate::app::jobs::export::start(s, kind, path, self.exec, &self.ctx);
            }
            Command::CancelExport => {
                if let Some(job) = &s.export.job {
                    job.cancel();
                }
            }
            Command::ExportPlot(figure, format) => {
                let name = format!("{}.{format}", file_stem(&figure.title));
                let filter = format.to_uppercase();
                if let Some(path) = crate::app::jobs::export::save_dialog(&filter, format, &name) {
                    self.apply(Command::ExportPlotTo(figure, path));
                }
            }
            Command::ExportPlotTo(figure, path) => self.export_plot_to(figure, path),
            Command::PinA => match crate::app::state::features::Pinned::current(s) {
                Some(p) => {
                    s.info(format!("pinned A: {}", p.summary()));
                    s.pinned = Some(Arc::new(p));
                }
                None => s.error("nothing to pin: pick a pixel and let its run finish"),
            },
            Command::ClearA => s.pinned = None,
            Command::RestoreA => {
                if let Some(a) = s.pinned.clone() {
                    s.saved.choices = a.choices.clone();
                    self.apply(Command::SettingsChanged);
                    self.apply(Command::Pick {
                        x: a.pixel.0,
                        y: a.pixel.1,
                    });
                }
            }
            Command::UseReflectance => {
                s.saved.choices.reflectance = true;
                s.saved.choices.illuminant = "d65".into();
                self.apply(Command::SettingsChanged);
            }
            Command::SaveSession => {
                if let Some(path) =
                    crate::app::jobs::export::save_dialog("Metamer session", "json", "session.json")
                {
                    self.apply(Command::SaveSessionTo(path));
                }
            }
            Command::SaveSessionTo(path) => {
                let file = crate::app::state::session_file::SessionFile::of(s);
                match crate::app::state::session_file::save(&file, &path) {
                    Ok(()) => s.info(format!("session saved to {}", path.display())),
                    Err(e) => s.error(format!("session not saved: {e}")),
                }
            }
            Command::OpenSession => {
                if let Some(path) = rfd::FileDialog::new()
                    .add_filter("Metamer session", &["json"])
                    .pick_file()
                {
                    self.apply(Command::LoadSession(path));
                }
            }
            Command::LoadSession(path) => self.load_session(path),
            Command::RestoreSession(file) => self.restore_session(file),
        }
    }

    /// Loads an image in the background; the session switches to it when it is read.
    fn load_image(&mut self, path: PathBuf) {
        let s = &mut self.session;
        s.info(format!("loading {}…", path.display()));
        let ctx = self.ctx.clone();
        s.load_job = Some(Job::start("load-image", self.exec, &self.ctx, move |_| {
            let image = LinearImage::load(&path)?;
            let max_side = ctx.input(|i| i.max_texture_side);
            let display = crate::app::state::display::display_image(&image, max_side);
            Ok((image, display, path))
        }));
        self.poll_load();
    }

    /// Switches to the built-in scene.
    fn load_builtin(&mut self) {
        let s = &mut self.session;
        let scene = Arc::new(crate::core::image::scene::Scene::builtin());
        let image = scene.image.clone();
        let display = crate::app::state::display::display_image(&image, 2048);
        s.scene = Some(scene);
        s.image_path = None;
        self.replace_image(image, display);
    }

    /// Prepares the chosen settings and restarts the selection's work with them.
    fn settings_changed(&mut self) {
        let s = &mut self.session;
        s.setup = s
            .saved
            .choices
            .to_settings()
            .prepare()
            .map(Arc::new)
            .map_err(|e| e.to_string());
        s.settings_generation += 1;
        match &s.setup {
            Ok(_) => s.notice = None,
            Err(e) => {
                let e = e.clone();
                s.error(format!("settings: {e}"));
            }
        }
        match s.selection {
            Selection::Pixel { .. } => self.start_live(true),
            Selection::Region(_) => self.start_region(),
            Selection::None => {}
        }
    }

    /// Saves a plot as SVG or PNG, in the background.
    fn export_plot_to(&mut self, figure: Box<Figure>, path: PathBuf) {
        let s = &mut self.session;
        let figure = crate::app::views::figure_plot::for_print(&figure);
        s.info(format!("saving {}…", path.display()));
        s.plot_export = Some(Job::start("save-plot", self.exec, &self.ctx, move |_| {
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            let written = match ext.as_deref() {
                Some("svg") => crate::core::figure::svg_file::write_svg(&figure, &path),
                Some("png") => crate::app::views::plot_png::write_png(&figure, &path),
                _ => {
                    return Err(format!(
                        "{}: a plot is saved as .svg or .png",
                        path.display()
                    ))
                }
            };
            written.map(|()| path).map_err(|e| e.to_string())
        }));
        self.poll_jobs();
    }

    /// Opens a session file: its image first (if it names one), then its state.
    fn load_session(&mut self, path: PathBuf) {
        let s = &mut self.session;
        match crate::app::state::session_file::load(&path) {
            Err(e) => s.error(format!("session not opened: {e}")),
            Ok(file) => {
                let file = Box::new(file);
                match file.image.clone() {
                    Some(image) => {
                        self.after_load = vec![Command::RestoreSession(file)];
                        self.apply(Command::LoadImage(image));
                    }
                    None => {
                        if s.scene.is_none() {
                            self.apply(Command::LoadBuiltin);
                        }
                        self.apply(Command::RestoreSession(file));
                    }
                }
            }
        }
    }

    /// Restores a session's settings, view, selection and A into the loaded image.
    fn restore_session(&mut self, file: Box<SessionFile>) {
        let s = &mut self.session;
        s.saved.choices = file.choices.clone();
        s.saved.view = file.view.clone();
        s.pinned = None;
        s.pin_job = file.pinned.clone().map(|a| {
            let image = s.image.clone();
            Job::start("solve-a", self.exec, &self.ctx, move |_| {
                crate::app::state::features::Pinned::solve(&image, (a.x, a.y), &a.choices)
            })
        });
        self.apply(Command::SettingsChanged);
        match file.selection {
            SavedSelection::Pixel { x, y } => {
                let s = &self.session;
                if x < s.image.width && y < s.image.height {
                    self.apply(Command::Pick { x, y });
                } else {
                    self.session.error(format!(
                        "the session's pixel ({x}, {y}) is outside the image"
                    ));
                }
            }
            SavedSelection::Region(rect) => self.apply(Command::SelectRegion(rect)),
            SavedSelection::None => {}
        }
        if !self.session.notice.as_ref().is_some_and(|n| n.error) {
            self.session.info("session opened");
        }
    }
}

/// A file name from a plot's title: letters and digits, the rest as `_`.
fn file_stem(title: &str) -> String {
    let s: String = title
        .chars()
        .map(|c| {
            if c.is_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    s.trim_matches('_').to_string()
}
