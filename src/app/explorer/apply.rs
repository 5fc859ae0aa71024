//! [`Explorer::apply`]: every command a panel can send, applied to the session between frames. The
//! short ones are applied in place; each longer one is a method of its own below.

use super::Explorer;
use crate::app::jobs::job::Job;
use crate::app::state::command::Command;
use crate::app::state::dialogs::{self, Answer, PathPrompt, PathPurpose};
use crate::app::state::session::Selection;
use crate::app::state::session_file::{SavedSelection, SessionFile};
use crate::core::error::ImageError;
use crate::core::figure::data::Figure;
use crate::core::image::cube_truth::CubeTruth;
use crate::core::image::linear::LinearImage;
use crate::core::image::spectral_cube::{is_spectral_path, SpectralCube};
use crate::core::spectra::grid::WavelengthGrid;
use std::path::PathBuf;
use std::sync::Arc;

impl Explorer {
    /// Applies one command to the session.
    pub fn apply(&mut self, c: Command) {
        let s = &mut self.session;
        match c {
            Command::OpenDialog => self.ask_path(PathPurpose::OpenImage),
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
            Command::BodyPoint(p) => crate::app::jobs::body::pick_point(s, p, self.exec, &self.ctx),
            Command::Export(kind) => self.ask_path(PathPurpose::Export(kind)),
            Command::ExportTo(kind, path) => {
                crate::app::jobs::export::start(s, kind, path, self.exec, &self.ctx);
            }
            Command::CancelExport => {
                if let Some(job) = &s.export.job {
                    job.cancel();
                }
            }
            Command::ExportPlot(figure, format) => {
                self.ask_path(PathPurpose::SavePlot(figure, format))
            }
            Command::ExportPlotTo(figure, path) => self.export_plot_to(figure, path),
            Command::PinA => match crate::app::state::features::Pinned::current(s) {
                Some(p) => {
                    s.info(format!("pinned A: {}", p.summary()));
                    s.pinned = Some(Arc::new(p));
                }
                None => s.error("nothing to pin: pick a pixel and wait for its answer"),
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
            Command::SaveSession => self.ask_path(PathPurpose::SaveSession),
            Command::SaveSessionTo(path) => {
                let file = crate::app::state::session_file::SessionFile::of(s);
                match crate::app::state::session_file::save(&file, &path) {
                    Ok(()) => s.info(format!("session saved to {}", path.display())),
                    Err(e) => s.error(format!("session not saved: {e}")),
                }
            }
            Command::OpenSession => self.ask_path(PathPurpose::OpenSession),
            Command::LoadSession(path) => self.load_session(path),
            Command::RestoreSession(file) => self.restore_session(file),
            Command::SubmitTypedPath => self.submit_typed_path(),
            Command::CloseTypedPath => s.path_prompt = None,
            Command::DialogUnavailable(why) => s.error(format!(
                "no file dialog could open ({why}): type the path in the field beside the button"
            )),
        }
    }

    /// Asks for a path with the native dialog and runs what it is for; when no dialog can open,
    /// says so and asks for the path in a text field under the top bar instead.
    fn ask_path(&mut self, purpose: PathPurpose) {
        match dialogs::ask(&purpose) {
            Answer::Chosen(path) => self.apply(use_path(purpose, path)),
            Answer::Cancelled => {}
            Answer::Unavailable(why) => {
                let s = &mut self.session;
                s.error(format!(
                    "no file dialog could open ({why}): type the path in the field below"
                ));
                s.path_prompt = Some(PathPrompt {
                    purpose,
                    text: String::new(),
                    problem: None,
                });
            }
        }
    }

    /// The prompt's path, checked as far as can be known now, then used as a chosen one.
    fn submit_typed_path(&mut self) {
        let Some(prompt) = self.session.path_prompt.as_mut() else {
            return;
        };
        let text = prompt.text.trim();
        if text.is_empty() {
            prompt.problem = Some("type a path first".into());
            return;
        }
        let path = PathBuf::from(text);
        if let Err(why) = prompt.purpose.check(&path) {
            prompt.problem = Some(why);
            return;
        }
        let prompt = self.session.path_prompt.take().expect("checked above");
        self.apply(use_path(prompt.purpose, path));
    }

    /// Loads an image in the background; the session switches to it when it is read.
    fn load_image(&mut self, path: PathBuf) {
        let s = &mut self.session;
        s.info(format!("loading {}…", path.display()));
        let ctx = self.ctx.clone();
        let setup = s.setup.clone().ok();
        s.cube_drawn_for = setup
            .as_deref()
            .map(crate::app::state::session::picture_key);
        s.load_job = Some(Job::start("load-image", self.exec, &self.ctx, move |_| {
            let (image, cube) = if is_spectral_path(&path) {
                // A spectral image: its truth kept, its picture drawn from the spectra.
                let unreadable = |e: crate::core::error::Error| ImageError::Unreadable {
                    file: path.display().to_string(),
                    why: e.to_string(),
                };
                let cube = Arc::new(SpectralCube::open(&path).map_err(unreadable)?);
                let name = path.file_name().map_or_else(
                    || path.display().to_string(),
                    |n| n.to_string_lossy().into(),
                );
                (
                    cube_picture(&cube, setup.as_deref(), &name).map_err(unreadable)?,
                    Some(cube),
                )
            } else {
                (LinearImage::load(&path)?, None)
            };
            let max_side = ctx.input(|i| i.max_texture_side);
            let display = crate::app::state::display::display_image(&image, max_side);
            Ok((image, display, path, cube))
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
        s.cube = None;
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
        self.redraw_cube();
    }

    /// A spectral image is drawn as the settings see it ([`cube_picture`]): after a change of
    /// settings its picture is drawn again in the background, and swapped in when ready.
    fn redraw_cube(&mut self) {
        let s = &mut self.session;
        let (Some(cube), Ok(setup)) = (s.cube.clone(), s.setup.clone()) else {
            return;
        };
        let key = crate::app::state::session::picture_key(&setup);
        if s.cube_drawn_for.as_ref() == Some(&key) {
            return; // (the picture does not depend on what changed)
        }
        s.cube_drawn_for = Some(key);
        let name = s.image.name.clone();
        let ctx = self.ctx.clone();
        let generation = s.settings_generation;
        s.cube_redraw = Some((
            generation,
            Job::start("draw the spectral image", self.exec, &self.ctx, move |_| {
                let image = cube_picture(&cube, Some(&setup), &name).map_err(|e| e.to_string())?;
                let max_side = ctx.input(|i| i.max_texture_side);
                let display = crate::app::state::display::display_image(&image, max_side);
                Ok((image, display))
            }),
        ));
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

/// The command that uses `path` for `purpose` (a file to save gets its format's extension).
fn use_path(purpose: PathPurpose, path: PathBuf) -> Command {
    let path = purpose.completed(path);
    match purpose {
        PathPurpose::OpenImage => Command::LoadImage(path),
        PathPurpose::OpenSession => Command::LoadSession(path),
        PathPurpose::SaveSession => Command::SaveSessionTo(path),
        PathPurpose::Export(kind) => Command::ExportTo(kind, path),
        PathPurpose::SavePlot(figure, _) => Command::ExportPlotTo(figure, path),
    }
}

/// The picture of a spectral image: as `setup` sees it ([`CubeTruth::picture_in`]: each pixel's
/// target is the truth's colour under the chosen response and illuminant), else, without
/// settings or for a set of other than three channels, in linear sRGB under D65
/// ([`CubeTruth::picture`]).
pub(super) fn cube_picture(
    cube: &Arc<SpectralCube>,
    setup: Option<&crate::core::solve::reconstruct::Setup>,
    name: &str,
) -> crate::core::error::Result<LinearImage> {
    if let Some(setup) = setup {
        if let Ok(truth) = CubeTruth::new(cube.clone(), &setup.settings.grid) {
            if let Some(image) = truth.picture_in(&setup.space, name)? {
                return Ok(image);
            }
        }
    }
    CubeTruth::new(cube.clone(), &WavelengthGrid::default())?.picture(name)
}
