//! The A/B view: two picks, or two settings for one pick, side by side. A is pinned from the
//! spectrum view ("📌 Pin as A"): the pick, its settings and its result, frozen. B is whatever is
//! picked and set now, so changing a setting or clicking another pixel compares against A.

use crate::app::state::command::Command;
use crate::app::state::features::Pinned;
use crate::app::state::session::Session;
use crate::app::views::figure_plot::rgb;
use crate::core::figure::data::{Figure, Series};
use egui::{Color32, RichText};

use crate::app::views::palette::{A as A_COLOUR, B as B_COLOUR};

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
            ui.weak("B: pick a pixel (its answer appears once solved).");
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
                    let c = crate::app::views::spectrum::display_swatch(p.achieved_linear_srgb.0);
                    crate::app::views::spectrum::swatch_marked(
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
        crate::app::views::figure_plot::export_menu(ui, &fig, out);
    });
    crate::app::views::figure_plot::spectra_plot("ab_spectra", &fig, 4)
        .show(ui, |plot| crate::app::views::figure_plot::draw(plot, &fig));
}
