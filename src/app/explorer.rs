//! The explorer: composes the panels, applies their commands between frames, and drains the
//! background jobs. It draws nothing itself beyond the layout.

use super::command::Command;
use super::image_view::ImageView;
use super::job::{Exec, Job};
use super::live_run::LiveRun;
use super::screenshot::Screenshot;
use super::session::{Saved, Selection, Session, Tab};
use super::{
    ab_view, chromaticity_view, compare_view, convergence_view, mismatch_view, settings_panel,
    slices_view, spectrum_view, status_bar,
};
use crate::core::image::linear::LinearImage;
use crate::core::image::region::solve_region;
use crate::core::image::slices::compute_slices;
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
    pub region: Option<crate::core::image::region::PixelRect>,
    /// The view to start on.
    pub tab: Option<Tab>,
    /// Save a screenshot here once everything is computed, then quit.
    pub screenshot: Option<PathBuf>,
    /// Record how long the UI thread spends on each frame and print a summary on exit.
    pub frame_stats: bool,
    /// A session file to open at start (instead of the image, pick and region above).
    pub session: Option<PathBuf>,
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
    slice_textures: slices_view::SliceTextures,
    screenshot: Option<Screenshot>,
    frame_stats: Option<FrameStats>,
    ctx: egui::Context,
}

impl Explorer {
    /// An explorer on `ctx`, restoring `saved` settings.
    pub fn new(ctx: &egui::Context, saved: Saved, exec: Exec, start: StartOptions) -> Self {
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
                    let [x, y, w, h] = p.rect;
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
            Command::LoadImage(path) => {
                s.info(format!("loading {}…", path.display()));
                let ctx = self.ctx.clone();
                s.load_job = Some(Job::start("load-image", self.exec, &self.ctx, move |_| {
                    let image = LinearImage::load(&path)?;
                    let max_side = ctx.input(|i| i.max_texture_side);
                    let display = super::image_view::display_image(&image, max_side);
                    Ok((image, display, path))
                }));
                self.poll_load();
            }
            Command::LoadBuiltin => {
                let scene = Arc::new(crate::core::image::scene::Scene::builtin());
                let image = scene.image.clone();
                let display = super::image_view::display_image(&image, 2048);
                s.scene = Some(scene);
                s.image_path = None;
                self.replace_image(image, display);
            }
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
            Command::SettingsChanged => {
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
                if let Some(path) = super::export_jobs::ask_path(kind) {
                    self.apply(Command::ExportTo(kind, path));
                }
            }
            Command::ExportTo(kind, path) => {
                super::export_jobs::start(s, kind, path, self.exec, &self.ctx);
            }
            Command::CancelExport => {
                if let Some(job) = &s.export.job {
                    job.cancel();
                }
            }
            Command::ExportPlot(figure, format) => {
                let name = format!("{}.{format}", file_stem(&figure.title));
                let filter = format.to_uppercase();
                if let Some(path) = super::export_jobs::save_dialog(&filter, format, &name) {
                    self.apply(Command::ExportPlotTo(figure, path));
                }
            }
            Command::ExportPlotTo(figure, path) => {
                let figure = super::figure_plot::for_print(&figure);
                s.info(format!("saving {}…", path.display()));
                s.plot_export = Some(Job::start("save-plot", self.exec, &self.ctx, move |_| {
                    let ext = path
                        .extension()
                        .and_then(|e| e.to_str())
                        .map(str::to_ascii_lowercase);
                    let written = match ext.as_deref() {
                        Some("svg") => crate::core::figure::svg_file::write_svg(&figure, &path),
                        Some("png") => super::plot_png::write_png(&figure, &path),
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
            Command::PinA => match super::ab_view::Pinned::current(s) {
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
                    super::export_jobs::save_dialog("Metamer session", "json", "session.json")
                {
                    self.apply(Command::SaveSessionTo(path));
                }
            }
            Command::SaveSessionTo(path) => {
                let file = super::session_file::SessionFile::of(s);
                match super::session_file::save(&file, &path) {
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
            Command::LoadSession(path) => match super::session_file::load(&path) {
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
            },
            Command::RestoreSession(file) => {
                s.saved.choices = file.choices.clone();
                s.saved.view = file.view.clone();
                s.pinned = None;
                s.pin_job = file.pinned.clone().map(|a| {
                    let image = s.image.clone();
                    Job::start("solve-a", self.exec, &self.ctx, move |_| {
                        super::ab_view::Pinned::solve(&image, (a.x, a.y), &a.choices)
                    })
                });
                self.apply(Command::SettingsChanged);
                match (file.selection, file.region()) {
                    (super::session_file::SavedSelection::Pixel { x, y }, _) => {
                        let s = &self.session;
                        if x < s.image.width && y < s.image.height {
                            self.apply(Command::Pick { x, y });
                        } else {
                            self.session.error(format!(
                                "the session's pixel ({x}, {y}) is outside the image"
                            ));
                        }
                    }
                    (_, Some(rect)) => self.apply(Command::SelectRegion(rect)),
                    _ => {}
                }
                if !self.session.notice.as_ref().is_some_and(|n| n.error) {
                    self.session.info("session opened");
                }
            }
        }
    }

    fn replace_image(&mut self, image: LinearImage, display: egui::ColorImage) {
        let s = &mut self.session;
        if image.non_finite > 0 {
            s.info(format!(
                "{}: {} pixel(s) are NaN or infinite; they are not solved",
                image.name, image.non_finite
            ));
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
        super::compare_jobs::forget(&mut s.compare);
        s.envelope = Default::default();
        s.mismatch = Default::default();
        self.image_view.reset();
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
            Ok((image, display, path)) => {
                self.session.scene = None;
                self.session.image_path = Some(path);
                self.replace_image(image, display);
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
        let s = &mut self.session;
        let Ok(setup) = &s.setup else {
            return;
        };
        let setup = setup.clone();
        let (settings, image) = (s.settings_generation, s.image.clone());
        let grid_wl = s.saved.view.slice_wavelengths.clone();
        let single_wl = vec![s.saved.view.slice_wavelength];
        for (cache, wl) in [(&mut s.slices, grid_wl), (&mut s.slice_single, single_wl)] {
            let key = (settings, s.image_generation, wl.clone());
            if cache.key.as_ref() != Some(&key) {
                cache.key = Some(key);
                cache.slices = None;
                cache.generation += 1;
                cache.job = None;
                // The preview reads about 256 pixels along the longer side.
                let stride = (image.width.max(image.height) / 256).max(1);
                start_slices(
                    cache,
                    setup.clone(),
                    image.clone(),
                    wl,
                    stride,
                    self.exec,
                    &self.ctx,
                );
                cache.job_preview = true;
            }
        }
    }

    fn poll_jobs(&mut self) {
        self.poll_load();
        let s = &mut self.session;
        if let Some(live) = &mut s.live {
            live.poll();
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
        super::compare_jobs::poll(s, &self.ctx);
        super::export_jobs::poll(s);
        super::envelope_jobs::poll(s);
        super::mismatch_jobs::poll(s);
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
        let image = s.image.clone();
        let setup = s.setup.clone();
        for (cache, side) in [
            (&mut s.slices, SLICE_GRID_SIDE),
            (&mut s.slice_single, SLICE_VIEW_SIDE),
        ] {
            poll_slices(
                cache,
                side,
                &setup,
                &image,
                self.exec,
                &self.ctx,
                &mut s.notice,
            );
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

/// The slices view's resolution: every n-th pixel so that the longer side is at most `side`
/// pixels. The view shows the large slice in part of the window and the others as small tiles, so
/// more would be computed and never seen; exports write full resolution.
pub fn view_stride(width: usize, height: usize, side: usize) -> usize {
    width.max(height).div_ceil(side.max(1)).max(1)
}

/// The longest side of the large slice as the view computes it.
pub const SLICE_VIEW_SIDE: usize = 1024;

/// The longest side of each tile of the slice grid (tiles are a few hundred points wide).
pub const SLICE_GRID_SIDE: usize = 512;

/// Takes a finished slice job; after a preview, starts the view resolution.
fn poll_slices(
    cache: &mut super::session::SliceCache,
    side: usize,
    setup: &Result<Arc<crate::core::solve::reconstruct::Setup>, String>,
    image: &Arc<LinearImage>,
    exec: Exec,
    ctx: &egui::Context,
    notice: &mut Option<super::session::Notice>,
) {
    let Some(result) = cache.job.as_mut().and_then(|j| j.poll()) else {
        return;
    };
    let stride = cache.job_stride;
    cache.job = None;
    match result {
        Ok(slices) => {
            cache.slices = Some(Arc::new(slices));
            cache.generation += 1;
            let view = view_stride(image.width, image.height, side);
            if let (true, Ok(setup), Some(key)) = (stride > view, setup, &cache.key) {
                let wl = key.2.clone();
                cache.job_preview = false;
                start_slices(cache, setup.clone(), image.clone(), wl, view, exec, ctx);
                // Inline jobs have finished already: take the full-size result now.
                poll_slices(cache, side, &Ok(setup.clone()), image, exec, ctx, notice);
            }
        }
        Err(_) => {
            *notice = Some(super::session::Notice {
                text: "slices cancelled".into(),
                error: false,
            });
        }
    }
}

fn start_slices(
    cache: &mut super::session::SliceCache,
    setup: Arc<crate::core::solve::reconstruct::Setup>,
    image: Arc<LinearImage>,
    wavelengths: Vec<f64>,
    stride: usize,
    exec: Exec,
    ctx: &egui::Context,
) {
    cache.job_stride = stride;
    let label = if stride > 1 {
        "slices-preview"
    } else {
        "slices"
    };
    cache.job = Some(Job::start(label, exec, ctx, move |p| {
        p.with_control(|c| compute_slices(&setup, &image, &wavelengths, stride, c))
    }));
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
                super::compare_jobs::ensure(&mut self.session, self.exec, &self.ctx)
            }
            Tab::Explore | Tab::Chromaticity | Tab::AB => {}
        }
        self.poll_jobs();
        // The envelope is drawn in Explore and used by Mismatch; the swatches only in Mismatch.
        if matches!(self.session.saved.view.tab, Tab::Explore | Tab::Mismatch) {
            super::envelope_jobs::ensure(&mut self.session, self.exec, &self.ctx);
        }
        if self.session.saved.view.tab == Tab::Mismatch {
            super::mismatch_jobs::ensure(&mut self.session, self.exec, &self.ctx);
        }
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
                        spectrum_view::ui(ui, &mut self.session, &mut out);
                    });
                    convergence_view::ui(&mut cols[1], &mut self.session, &mut out);
                });
            }
            Tab::Slices => {
                slices_view::ui(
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
                    compare_view::ui(&mut cols[1], &mut self.session, &mut cancel, &mut out);
                    if cancel {
                        out.push(Command::CancelCompare);
                    }
                });
            }
            Tab::Mismatch | Tab::Chromaticity | Tab::AB => {
                let tab = self.session.saved.view.tab;
                ui.columns(2, |cols| {
                    self.image_view.ui(&mut cols[0], &self.session, &mut out);
                    egui::ScrollArea::vertical()
                        .id_salt("right_view")
                        .show(&mut cols[1], |ui| match tab {
                            Tab::Mismatch => mismatch_view::ui(ui, &mut self.session, &mut out),
                            Tab::Chromaticity => {
                                chromaticity_view::ui(ui, &mut self.session, &mut out)
                            }
                            _ => ab_view::ui(ui, &mut self.session, &mut out),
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
