//! The explorer: composes the panels, applies their commands between frames, and drains the
//! background jobs. It draws nothing itself beyond the layout.
//!
//! | file | what it holds |
//! |------|---------------|
//! | `mod.rs` | the [`Explorer`]: start options, frame timing, the layout of the panels, polling jobs |
//! | [`apply`](Explorer::apply) (`apply.rs`) | every command applied to the session |

mod apply;

use crate::app::jobs::job::{Exec, Job};
use crate::app::jobs::live_run::LiveRun;
use crate::app::screenshot::Screenshot;
use crate::app::state::command::Command;
use crate::app::state::session::{Saved, Selection, Session, Tab};
use crate::app::views::image::ImageView;
use crate::app::views::{
    ab, body, chromaticity, compare, convergence, error_map, mismatch, settings_panel, slices,
    spectrum, status_bar,
};
use crate::core::image::linear::LinearImage;
use crate::core::image::region::solve_region;
use crate::core::solve::reconstruct::reconstruct;
use std::path::PathBuf;
use std::sync::Arc;

/// How the explorer starts.
#[derive(Debug, Clone, Default)]
pub struct StartOptions {
    /// An image to open instead of the built-in scene.
    pub image: Option<PathBuf>,
    /// A pixel to pick at start (default: a ColorChecker patch of the built-in scene).
    pub pick: Option<(usize, usize)>,
    /// A region to solve at start.
    pub region: Option<crate::core::image::pixel::PixelRect>,
    /// The view to start on.
    pub tab: Option<Tab>,
    /// Save a screenshot here once everything is computed, then quit.
    pub screenshot: Option<PathBuf>,
    /// Record how long the UI thread spends on each frame and print a summary on exit.
    pub frame_stats: bool,
    /// A session file to open at start (instead of the image, pick and region above).
    pub session: Option<PathBuf>,
    /// In the Body view, solve for the metamer at the centre of the first body shown.
    pub body_centre: bool,
}

/// Durations of the UI thread's work per frame (logic + ui), for `--frame-stats`.
#[derive(Default)]
struct FrameStats {
    started: Option<std::time::Instant>,
    /// Milliseconds per frame, and whether background work was running during it.
    frames: Vec<(f64, bool)>,
}

impl FrameStats {
    fn summary(&self) -> String {
        let line = |busy: bool| {
            let mut v: Vec<f64> = self
                .frames
                .iter()
                .filter(|f| f.1 == busy)
                .map(|f| f.0)
                .collect();
            if v.is_empty() {
                return "no frames".to_string();
            }
            v.sort_by(f64::total_cmp);
            let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
            format!(
                "{} frames, median {:.2} ms, p95 {:.2} ms, max {:.2} ms",
                v.len(),
                q(0.5),
                q(0.95),
                v[v.len() - 1]
            )
        };
        format!(
            "UI-thread time per frame while background work ran: {}; while idle: {}",
            line(true),
            line(false)
        )
    }
}

/// The app.
pub struct Explorer {
    /// All the data.
    pub session: Session,
    /// Where jobs run (inline in tests).
    pub exec: Exec,
    commands: Vec<Command>,
    /// Commands to apply once the image being loaded has arrived.
    after_load: Vec<Command>,
    image_view: ImageView,
    slice_textures: slices::SliceTextures,
    screenshot: Option<Screenshot>,
    frame_stats: Option<FrameStats>,
    ctx: egui::Context,
}

impl Explorer {
    /// An explorer on `ctx`, restoring `saved` settings.
    pub fn new(ctx: &egui::Context, saved: Saved, exec: Exec, start: StartOptions) -> Self {
        crate::app::state::dialogs::install_logger();
        let mut app = Self {
            session: Session::new(saved),
            exec,
            commands: Vec::new(),
            after_load: Vec::new(),
            image_view: ImageView::default(),
            slice_textures: Default::default(),
            screenshot: start.screenshot.map(Screenshot::new),
            frame_stats: start.frame_stats.then(FrameStats::default),
            ctx: ctx.clone(),
        };
        if let Some(tab) = start.tab {
            app.session.saved.view.tab = tab;
        }
        app.session.body.centre_on_show = start.body_centre;
        if let Some(path) = &start.session {
            app.commands.push(Command::LoadSession(path.clone()));
            app.apply_commands();
            return app;
        }
        match (&start.image, start.pick, start.region) {
            (Some(path), _, _) => app.commands.push(Command::LoadImage(path.clone())),
            (None, _, Some(rect)) => app.commands.push(Command::SelectRegion(rect)),
            (None, Some((x, y)), None) => app.commands.push(Command::Pick { x, y }),
            (None, None, None) => {
                // Start on a pick so the first view already shows a spectrum converging.
                if let Some(p) = app.session.scene.as_ref().and_then(|s| s.patches.get(7)) {
                    let (x, y, w, h) = (p.rect.x, p.rect.y, p.rect.width, p.rect.height);
                    app.commands.push(Command::Pick {
                        x: x + w / 2,
                        y: y + h / 2,
                    });
                }
            }
        }
        if start.image.is_some() {
            // A pick or region given with an image applies to that image, once it has loaded.
            if let Some(rect) = start.region {
                app.after_load.push(Command::SelectRegion(rect));
            } else if let Some((x, y)) = start.pick {
                app.after_load.push(Command::Pick { x, y });
            }
        }
        app.apply_commands();
        app
    }

    /// Where the centre of image pixel (x, y) was drawn last frame, in UI points (for tests that
    /// click on the image as a person would).
    pub fn ui_pos_of_pixel(&self, x: usize, y: usize) -> Option<egui::Pos2> {
        self.image_view
            .last_transform
            .map(|t| t.ui_from_image(egui::vec2(x as f32 + 0.5, y as f32 + 0.5)))
    }

    /// Queues a command, as a panel would (tests use this too).
    pub fn command(&mut self, c: Command) {
        self.commands.push(c);
        self.ctx.request_repaint();
    }

    fn apply_commands(&mut self) {
        let commands = std::mem::take(&mut self.commands);
        for c in commands {
            self.apply(c);
        }
    }

    fn replace_image(&mut self, image: LinearImage, display: egui::ColorImage) {
        let s = &mut self.session;
        if image.non_finite > 0 {
            s.info(format!(
                "{}: {} pixel(s) are NaN or infinite; they are not solved",
                image.name, image.non_finite
            ));
        } else if let Some(note) = image.input_note() {
            s.info(note);
        } else {
            s.info(format!("{} ({}×{})", image.name, image.width, image.height));
        }
        s.image = Arc::new(image);
        s.display = Arc::new(display);
        s.image_generation += 1;
        s.selection = Selection::None;
        s.live = None;
        s.region = None;
        s.region_job = None;
        s.slices = Default::default();
        s.slice_single = Default::default();
        crate::app::jobs::compare::forget(&mut s.compare);
        s.envelope = Default::default();
        s.mismatch = Default::default();
        // (The map is of the old image; the method and metric chosen stay.)
        if let Some((_, job)) = s.error_map.job.take() {
            job.cancel();
        }
        s.error_map.map = None;
        s.error_map.texture = None;
        self.image_view.reset();
    }

    /// Swaps in the spectral image's picture drawn for the current settings, keeping the
    /// selection (which is solved again on the new picture) and the message shown.
    fn poll_cube_redraw(&mut self) {
        let s = &mut self.session;
        let Some((generation, job)) = &mut s.cube_redraw else {
            return;
        };
        let Some(result) = job.poll() else {
            return;
        };
        let current = *generation == s.settings_generation;
        s.cube_redraw = None;
        match result {
            Ok((image, display)) if current => {
                let (selection, notice) = (s.selection, s.notice.take());
                self.replace_image(image, display);
                self.session.notice = notice;
                match selection {
                    Selection::Pixel { x, y } => self.apply(Command::Pick { x, y }),
                    Selection::Region(r) => self.apply(Command::SelectRegion(r)),
                    Selection::None => {}
                }
            }
            Ok(_) => {} // (drawn for settings changed since; a newer drawing is under way)
            Err(e) => self
                .session
                .error(format!("drawing the spectral image: {e}")),
        }
    }

    fn poll_load(&mut self) {
        let Some(job) = &mut self.session.load_job else {
            return;
        };
        let Some(result) = job.poll() else {
            return;
        };
        self.session.load_job = None;
        match result {
            Ok((image, display, path, cube)) => {
                self.session.scene = None;
                self.session.image_path = Some(path);
                self.replace_image(image, display);
                if let Some(c) = &cube {
                    self.session.info(format!(
                        "{}: a spectral image, {} × {} pixels, {} bands ({}–{} nm), {}: picks \
                         show its truth, and the Error map view scores every pixel",
                        self.session.image.name,
                        c.width,
                        c.height,
                        c.bands(),
                        c.wavelengths_nm[0],
                        c.wavelengths_nm[c.bands() - 1],
                        c.kind.name()
                    ));
                }
                self.session.cube = cube;
                for c in std::mem::take(&mut self.after_load) {
                    self.apply(c);
                }
            }
            // The current image stays, and so does everything waiting for the new one.
            Err(e) => {
                let waiting = std::mem::take(&mut self.after_load);
                let why = if waiting
                    .iter()
                    .any(|c| matches!(c, Command::RestoreSession(_)))
                {
                    format!("session not opened: {e}")
                } else {
                    e.to_string()
                };
                self.session.error(why);
            }
        }
    }

    /// (Re)starts the live run of the picked pixel; it plays at once if `play`.
    fn start_live(&mut self, play: bool) {
        let s = &mut self.session;
        s.live = None;
        s.answer = None;
        s.answer_job = None;
        let Selection::Pixel { x, y } = s.selection else {
            return;
        };
        let Ok(setup) = &s.setup else {
            return;
        };
        let Some(pixel) = s.image.pixel(x, y) else {
            return;
        };
        let target = setup.space.target_from_linear_srgb(pixel);
        if setup.kind == crate::core::solve::reconstruct::SolverKind::Newton {
            match LiveRun::exact(setup.clone(), &target, self.exec, &self.ctx) {
                Ok(live) => s.live = Some(live),
                Err(e) => s.error(format!("pixel ({x}, {y}): {e}")),
            }
            return;
        }
        // The converged answer at once, for the views that need it (the animation takes seconds).
        let (answer_setup, answer_target) = (setup.clone(), target.clone());
        s.answer_job = Some(Job::start("pick-answer", self.exec, &self.ctx, move |_| {
            reconstruct(&answer_target, &answer_setup).ok()
        }));
        let system = Arc::new(setup.system.clone());
        match LiveRun::start(
            system,
            &target,
            &setup.solver,
            self.exec,
            play,
            s.saved.view.speed,
            &self.ctx,
        ) {
            Ok(live) => s.live = Some(live),
            Err(e) => s.error(format!("pixel ({x}, {y}): {e}")),
        }
    }

    fn start_region(&mut self) {
        let s = &mut self.session;
        s.region = None;
        let (Selection::Region(rect), Ok(setup)) = (s.selection, &s.setup) else {
            return;
        };
        let (setup, image) = (setup.clone(), s.image.clone());
        s.region_job = Some(Job::start("region", self.exec, &self.ctx, move |p| {
            p.with_control(|c| solve_region(&setup, &image, rect, c))
        }));
        self.poll_jobs();
    }

    /// Starts the slices that the view shows if they are missing or stale.
    fn ensure_slices(&mut self) {
        crate::app::jobs::slices::ensure(&mut self.session, self.exec, &self.ctx);
    }

    fn poll_jobs(&mut self) {
        self.poll_load();
        self.poll_cube_redraw();
        let s = &mut self.session;
        if let Some(live) = &mut s.live {
            live.poll();
        }
        if let Some(result) = s.answer_job.as_mut().and_then(|j| j.poll()) {
            s.answer_job = None;
            s.answer = result.map(Arc::new);
        }
        if let Some(job) = &mut s.region_job {
            if let Some(result) = job.poll() {
                s.region_job = None;
                match result {
                    Ok(r) => {
                        s.region = Some(Arc::new(r));
                        s.region_generation += 1;
                    }
                    Err(_) => s.info("region cancelled"),
                }
            }
        }
        crate::app::jobs::compare::poll(s, &self.ctx);
        crate::app::jobs::export::poll(s);
        crate::app::jobs::envelope::poll(s);
        crate::app::jobs::mismatch::poll(s);
        crate::app::jobs::error_map::poll(s);
        crate::app::jobs::body::poll(s, self.exec, &self.ctx);
        if let Some(result) = s.pin_job.as_mut().and_then(|j| j.poll()) {
            s.pin_job = None;
            match result {
                Ok(a) => s.pinned = Some(Arc::new(a)),
                Err(e) => s.error(format!("the session's A: {e}")),
            }
        }
        if let Some(result) = s.plot_export.as_mut().and_then(|j| j.poll()) {
            s.plot_export = None;
            match result {
                Ok(path) => s.info(format!("plot saved to {}", path.display())),
                Err(e) => s.error(format!("plot not saved: {e}")),
            }
        }
        crate::app::jobs::slices::poll(s, self.exec, &self.ctx);
    }
}

impl eframe::App for Explorer {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        if let Some(stats) = &mut self.frame_stats {
            stats.started = Some(std::time::Instant::now());
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(path) = dropped.into_iter().next() {
            self.commands.push(Command::LoadImage(path));
        }
        self.apply_commands();
        match self.session.saved.view.tab {
            Tab::Slices => self.ensure_slices(),
            // The mismatch view shows the reference methods' spectra of the pick too.
            Tab::Compare | Tab::Mismatch => {
                crate::app::jobs::compare::ensure(&mut self.session, self.exec, &self.ctx)
            }
            Tab::Explore | Tab::Chromaticity | Tab::AB | Tab::Body | Tab::ErrorMap => {}
        }
        crate::app::jobs::error_map::ensure(&mut self.session, self.exec, &self.ctx);
        self.poll_jobs();
        // The envelope is drawn in Explore and used by Mismatch; the swatches only in Mismatch.
        if matches!(self.session.saved.view.tab, Tab::Explore | Tab::Mismatch) {
            crate::app::jobs::envelope::ensure(&mut self.session, self.exec, &self.ctx);
        }
        if self.session.saved.view.tab == Tab::Mismatch {
            crate::app::jobs::mismatch::ensure(&mut self.session, self.exec, &self.ctx);
        }
        // The body is computed only while its view is open (and forgotten when it is left).
        crate::app::jobs::body::ensure(&mut self.session, self.exec, &self.ctx);
        if let Some(shot) = &mut self.screenshot {
            let before = shot.done();
            shot.logic(ctx, self.session.busy());
            if shot.done() && !before {
                if let Some(stats) = &self.frame_stats {
                    eprintln!("metamer: {}", stats.summary());
                    if std::env::var_os("METAMER_FRAMES").is_some() {
                        eprintln!("{:?}", stats.frames);
                    }
                }
            }
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let mut out = Vec::new();
        egui::Panel::top("top_bar").show(ui, |ui| {
            status_bar::ui(ui, &mut self.session, &mut out);
        });
        egui::Panel::left("settings")
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| {
                settings_panel::ui(ui, &mut self.session, &mut out);
            });
        egui::CentralPanel::default_margins().show(ui, |ui| match self.session.saved.view.tab {
            Tab::Explore => {
                let h = ui.available_height();
                ui.columns(2, |cols| {
                    self.image_view.ui(&mut cols[0], &self.session, &mut out);
                    let spectrum_h = (h * 0.55).max(200.0);
                    cols[1].allocate_ui(egui::vec2(cols[1].available_width(), spectrum_h), |ui| {
                        spectrum::ui(ui, &mut self.session, &mut out);
                    });
                    convergence::ui(&mut cols[1], &mut self.session, &mut out);
                });
            }
            Tab::Slices => {
                slices::ui(
                    ui,
                    &mut self.session,
                    &mut self.image_view,
                    &mut self.slice_textures,
                    &mut out,
                );
            }
            Tab::Compare => {
                ui.columns(2, |cols| {
                    self.image_view.ui(&mut cols[0], &self.session, &mut out);
                    let mut cancel = false;
                    compare::ui(&mut cols[1], &mut self.session, &mut cancel, &mut out);
                    if cancel {
                        out.push(Command::CancelCompare);
                    }
                });
            }
            Tab::ErrorMap => {
                ui.columns(2, |cols| {
                    self.image_view.ui(&mut cols[0], &self.session, &mut out);
                    egui::ScrollArea::vertical()
                        .id_salt("error_map_view")
                        .show(&mut cols[1], |ui| {
                            error_map::ui(ui, &mut self.session, &mut out)
                        });
                });
            }
            Tab::Mismatch | Tab::Chromaticity | Tab::AB | Tab::Body => {
                let tab = self.session.saved.view.tab;
                ui.columns(2, |cols| {
                    self.image_view.ui(&mut cols[0], &self.session, &mut out);
                    egui::ScrollArea::vertical()
                        .id_salt("right_view")
                        .show(&mut cols[1], |ui| match tab {
                            Tab::Mismatch => mismatch::ui(ui, &mut self.session, &mut out),
                            Tab::Chromaticity => chromaticity::ui(ui, &mut self.session, &mut out),
                            Tab::Body => body::ui(ui, &mut self.session, &mut out),
                            _ => ab::ui(ui, &mut self.session, &mut out),
                        });
                });
            }
        });
        if !out.is_empty() {
            self.commands.extend(out);
            ui.ctx().request_repaint();
        }
        let busy = self.session.busy();
        if let Some(stats) = &mut self.frame_stats {
            if let Some(t0) = stats.started.take() {
                stats.frames.push((t0.elapsed().as_secs_f64() * 1e3, busy));
            }
        }
    }

    fn on_exit(&mut self) {
        if let (Some(stats), None) = (&self.frame_stats, &self.screenshot) {
            eprintln!("metamer: {}", stats.summary());
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        // A screenshot run starts from defaults and must not overwrite the user's settings.
        if self.screenshot.is_none() {
            eframe::set_value(storage, eframe::APP_KEY, &self.session.saved);
        }
    }
}
