//! The A/B view: two picks, or two settings for one pick, side by side. A is pinned from the
//! spectrum view ("📌 Pin as A"): the pick, its settings and its result, frozen. B is whatever is
//! picked and set now, so changing a setting or clicking another pixel compares against A.

use super::choices::Choices;
use super::command::Command;
use super::figure_plot::rgb;
use super::session::{Selection, Session};
use crate::core::figure::data::{Figure, Series};
use crate::core::image::linear::LinearImage;
use crate::core::solve::cycle::Status;
use crate::core::solve::reconstruct::{reconstruct, Settings};
use crate::core::spectra::colorimetry::Xyz;
use crate::core::spectra::srgb::LinearSrgb;
use egui::{Color32, RichText};

/// Spectrum A: a finished reconstruction and everything it was made from.
#[derive(Debug, Clone, PartialEq)]
pub struct Pinned {
    /// The pixel.
    pub pixel: (usize, usize),
    /// The image it was picked on.
    pub image: String,
    /// The settings panel's choices.
    pub choices: Choices,
    /// The core settings they built.
    pub settings: Settings,
    /// The spectrum.
    pub values: Vec<f64>,
    /// Its colour.
    pub achieved: Vec<f64>,
    /// The target in XYZ, through A's own response space (for the xy diagram: the current
    /// settings may read colours in another space, even with another channel count).
    pub target_xyz: Xyz,
    /// The achieved colour as linear sRGB, through A's own space (its swatch).
    pub achieved_linear_srgb: LinearSrgb,
    /// How the run ended.
    pub status: Status,
    /// ‖t − achieved‖.
    pub residual: f64,
    /// Steps taken.
    pub steps: usize,
    /// Solver time, s.
    pub elapsed_s: f64,
    /// How that time was taken: a live run is driven a step at a time and records a trace point
    /// per step, so its time is not comparable with one uninterrupted solve.
    pub timed: Timing,
}

/// Where a [`Pinned`] solver time comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timing {
    /// The convergence view's step-by-step run, with its per-step trace.
    LiveRun,
    /// One uninterrupted solve by the core (an A restored from a session).
    OneSolve,
}

impl Timing {
    /// A short label for the table.
    fn label(self) -> &'static str {
        match self {
            Timing::LiveRun => "live run",
            Timing::OneSolve => "one solve",
        }
    }
}

impl Pinned {
    /// One line: the pixel and the settings that matter most.
    pub fn summary(&self) -> String {
        format!(
            "({}, {}) {} {}",
            self.pixel.0,
            self.pixel.1,
            self.settings.solver,
            self.settings.constraints.join(" ")
        )
    }

    /// A solved afresh from its inputs (a session file keeps only those): the pixel of `image`
    /// under `choices`, by the core's [`reconstruct`], as the CLI would.
    pub fn solve(
        image: &LinearImage,
        pixel: (usize, usize),
        choices: &Choices,
    ) -> Result<Pinned, String> {
        let setup = choices.to_settings().prepare().map_err(|e| e.to_string())?;
        let rgb = image.pixel(pixel.0, pixel.1).ok_or_else(|| {
            format!(
                "A's pixel ({}, {}) is outside the {}×{} image",
                pixel.0, pixel.1, image.width, image.height
            )
        })?;
        let target = setup.space.target_from_linear_srgb(rgb);
        let s = reconstruct(&target, &setup).map_err(|e| e.to_string())?;
        Ok(Pinned {
            pixel,
            image: image.name.clone(),
            choices: choices.clone(),
            settings: setup.settings.clone(),
            target_xyz: setup.space.xyz_of(&target.0),
            achieved_linear_srgb: setup.space.linear_srgb_of(&s.achieved.0),
            achieved: s.achieved.0.clone(),
            residual: s.residual,
            steps: s.steps,
            elapsed_s: s.elapsed.as_secs_f64(),
            timed: Timing::OneSolve,
            status: s.status,
            values: s.values,
        })
    }

    /// B: the current pick and settings, if its run has finished.
    pub fn current(session: &Session) -> Option<Pinned> {
        let Selection::Pixel { x, y } = session.selection else {
            return None;
        };
        let setup = session.setup.as_ref().ok()?;
        let s = &session.live.as_ref()?.state;
        let status = s.status?;
        let achieved = setup.space.achieved(&s.values).0;
        Some(Pinned {
            pixel: (x, y),
            image: session.image.name.clone(),
            choices: session.saved.choices.clone(),
            settings: setup.settings.clone(),
            target_xyz: setup.space.xyz_of(&s.target.0),
            values: s.values.clone(),
            achieved_linear_srgb: setup.space.linear_srgb_of(&achieved),
            achieved,
            status,
            residual: s.residual_norm(),
            steps: s.steps(),
            elapsed_s: s.trace.last().map_or(0.0, |p| p.elapsed_s),
            timed: Timing::LiveRun,
        })
    }
}

const A_COLOUR: Color32 = Color32::from_rgb(255, 200, 80);
const B_COLOUR: Color32 = Color32::from_rgb(110, 200, 255);

/// A and B as a figure, with B − A where they share a grid.
pub fn figure(a: &Pinned, b: Option<&Pinned>) -> Figure {
    let wl = a.settings.grid.wavelengths_nm();
    let pts = |wl: &[f64], v: &[f64]| wl.iter().zip(v).map(|(x, y)| [*x, *y]).collect::<Vec<_>>();
    let y = if a.settings.mode == "emission" {
        "spectral power"
    } else {
        "reflectance"
    };
    let mut fig = Figure::new("A/B", "wavelength (nm)", y).with(
        Series::line(
            format!("A: {}", a.summary()),
            rgb(A_COLOUR),
            pts(&wl, &a.values),
        )
        .width(2.5),
    );
    if let Some(b) = b {
        let wl_b = b.settings.grid.wavelengths_nm();
        fig = fig.with(
            Series::line(
                format!("B: {}", b.summary()),
                rgb(B_COLOUR),
                pts(&wl_b, &b.values),
            )
            .width(2.5),
        );
        if b.settings.grid == a.settings.grid {
            let d: Vec<f64> = b.values.iter().zip(&a.values).map(|(b, a)| b - a).collect();
            fig = fig.with(Series::line("B − A", [200, 200, 200], pts(&wl, &d)).dashed());
        }
    }
    fig
}

/// The rows of the table: name, A's value, B's value.
fn rows(a: &Pinned, b: &Pinned) -> Vec<(&'static str, String, String)> {
    let f = |p: &Pinned| {
        vec![
            format!("({}, {}) of {}", p.pixel.0, p.pixel.1, p.image),
            p.settings.response.clone(),
            p.settings.basis.clone(),
            p.settings.constraints.join(" "),
            p.settings.mode.clone(),
            p.settings.solver.clone(),
            match (p.settings.eps, p.settings.rel_eps) {
                (Some(e), _) => format!("absolute {e:e}"),
                (None, Some(r)) => format!("relative {r:e}"),
                _ => "—".into(),
            },
            format!(
                "{}–{} nm, {} nm",
                p.settings.grid.start_nm(),
                p.settings.grid.end_nm(),
                p.settings.grid.step_nm()
            ),
            p.status.name().to_string(),
            p.steps.to_string(),
            format!("{:.3e}", p.residual),
            format!("{:.1} µs ({})", p.elapsed_s * 1e6, p.timed.label()),
        ]
    };
    let names = [
        "pixel",
        "response",
        "basis",
        "constraints",
        "mode",
        "solver",
        "tolerance",
        "grid",
        "status",
        "steps",
        "residual",
        "solver time",
    ];
    names
        .iter()
        .zip(f(a).into_iter().zip(f(b)))
        .map(|(n, (x, y))| (*n, x, y))
        .collect()
}

/// ΔE₀₀ between A's and B's colours, when both are in the same response space.
pub fn delta_e(session: &Session, a: &Pinned, b: &Pinned) -> Option<f64> {
    let setup = session.setup.as_ref().ok()?;
    let same = a.settings.response == b.settings.response && a.settings.mode == b.settings.mode;
    (same && setup.space.channels() == 3).then(|| setup.space.delta_e(&a.achieved, &b.achieved))
}

/// The view.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    ui.horizontal(|ui| {
        ui.strong("A/B");
        if ui
            .add_enabled(session.pinned.is_some(), egui::Button::new("Back to A"))
            .on_hover_text("Restore A's settings and pick A's pixel")
            .clicked()
        {
            out.push(Command::RestoreA);
        }
        if ui
            .add_enabled(session.pinned.is_some(), egui::Button::new("Clear A"))
            .clicked()
        {
            out.push(Command::ClearA);
        }
    });
    let Some(a) = session.pinned.clone() else {
        ui.weak("Nothing pinned: pick a pixel, let it converge, and press “📌 Pin as A” above the spectrum (Explore view). Then change a setting or pick another pixel: that is B.");
        return;
    };
    let b = Pinned::current(session);
    let fig = figure(&a, b.as_ref());
    match &b {
        None => {
            ui.weak("B: pick a pixel and let its run finish.");
        }
        Some(b) => {
            egui::Grid::new("ab_table")
                .striped(true)
                .num_columns(3)
                .show(ui, |ui| {
                    ui.label("");
                    ui.label(RichText::new("A").color(A_COLOUR).strong());
                    ui.label(RichText::new("B").color(B_COLOUR).strong());
                    ui.end_row();
                    for (name, x, y) in rows(&a, b) {
                        let label = ui.label(name);
                        if name == "solver time" {
                            label.on_hover_text(
                                "A live run takes one step at a time and records each for the convergence plot; \
                                 an A restored from a session is solved in one go. Compare times of the same kind.",
                            );
                        }
                        let differs = x != y;
                        let cell = |t: String| {
                            if differs {
                                RichText::new(t).color(Color32::from_rgb(255, 220, 120))
                            } else {
                                RichText::new(t)
                            }
                        };
                        ui.label(cell(x));
                        ui.label(cell(y));
                        ui.end_row();
                    }
                });
            ui.horizontal(|ui| {
                // Each in its own space, so A and B show as they are whatever their settings.
                for (label, p) in [("A", &*a), ("B", b)] {
                    let c = super::spectrum_view::display_colour(p.achieved_linear_srgb.0);
                    super::spectrum_view::swatch_sized(
                        ui,
                        c,
                        egui::vec2(56.0, 32.0),
                        &format!("{label}'s colour, as sRGB"),
                    );
                }
                match delta_e(session, &a, b) {
                    Some(de) => ui.label(format!("ΔE₀₀(A, B) = {de:.4}")),
                    None => ui.weak("A and B are in different response spaces: compare their numbers above"),
                };
                let diff = if a.settings.grid == b.settings.grid {
                    let n = a.values.len() as f64;
                    Some((a.values.iter().zip(&b.values).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / n).sqrt())
                } else {
                    None
                };
                if let Some(d) = diff {
                    ui.label(format!("spectral RMS difference {d:.4}"))
                        .on_hover_text("√(mean over wavelengths of (B − A)²): how different two spectra of (nearly) one colour are");
                }
            });
        }
    }
    ui.horizontal(|ui| {
        ui.strong("Spectra");
        super::figure_plot::export_menu(ui, &fig, out);
    });
    super::figure_plot::spectra_plot("ab_spectra", &fig, 4)
        .show(ui, |plot| super::figure_plot::draw(plot, &fig));
}
