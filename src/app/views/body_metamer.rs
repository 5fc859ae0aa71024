//! The metamer at the point picked inside the body: its status, the pick's spectrum beside it, the
//! solve's convergence (‖t − achieved‖ of the 6-channel target against steps, on a log scale), and
//! the spectroscope strips that show both dispersed as a prism would.

use crate::app::state::body_state::PointMetamer;
use crate::app::state::command::Command;
use crate::app::state::session::Session;
use crate::app::views::body_draw::display;
use crate::core::figure::data::{Figure, Series};
use crate::core::image::slices::wavelength_colour;
use crate::core::solve::Status;
use crate::core::spectra::WavelengthGrid;
use egui::{Rect, Sense, Vec2};
use egui_plot::{Legend, Line, Plot, PlotPoints};

/// The panel under the body.
pub fn panel(ui: &mut egui::Ui, session: &Session, out: &mut Vec<Command>) {
    let b = &session.body;
    if b.metamer_job.is_some() {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(if b.metamer.is_some() {
                "solving for the metamer at the new point… (below: the last point's)"
            } else {
                "solving for the metamer at the point…"
            });
        });
    }
    let Some(result) = &b.metamer else {
        return;
    };
    let m: &PointMetamer = match result {
        Ok(m) => m,
        Err(e) => {
            ui.label(format!("no metamer at the point: {e}"));
            return;
        }
    };
    let solution = &m.solution;
    ui.label(match solution.status {
        Status::Converged => format!(
            "converged in {} steps: one spectrum has the pick's colour and the point's (residual {:.2e})",
            solution.steps, solution.residual
        ),
        Status::Infeasible => format!(
            "infeasible: no allowed spectrum has both colours — the point is outside the body (distance {:.3e})",
            solution.reachability.as_ref().map_or(f64::NAN, |r| r.distance)
        ),
        s => format!("{}: residual {:.2e} after {} steps", s.name(), solution.residual, solution.steps),
    });
    let (Some(live), Ok(setup)) = (&session.live, &session.setup) else {
        return;
    };
    let grid = setup.settings.grid;
    let line = |values: &[f64]| -> PlotPoints<'static> {
        values
            .iter()
            .enumerate()
            .map(|(i, v)| [grid.wavelength_nm(i), *v])
            .collect()
    };
    ui.columns(2, |cols| {
        Plot::new("body_metamer")
            .height(150.0)
            .legend(Legend::default().position(egui_plot::Corner::LeftTop))
            .x_axis_label("wavelength, nm")
            .show(&mut cols[0], |p| {
                p.line(Line::new("the pick's spectrum", line(&live.state.values)));
                p.line(Line::new(
                    "the metamer at the point",
                    line(&solution.values),
                ));
            });
        let fig = convergence(m);
        crate::app::views::figure_plot::export_menu(&mut cols[1], &fig, out);
        Plot::new("body_convergence")
            .height(130.0)
            .legend(Legend::default())
            .x_axis_label(fig.x_label.clone())
            .y_axis_label("|t − achieved|")
            .y_grid_spacer(egui_plot::log_grid_spacer(10))
            .y_axis_formatter(|mark, _| format!("1e{:.0}", mark.value))
            .label_formatter(|pos| {
                let p = match pos {
                    egui_plot::HoverPosition::NearDataPoint { position, .. } => position,
                    egui_plot::HoverPosition::Elsewhere { position } => position,
                };
                Some(format!("step {:.0}\nresidual {:.3e}", p.x, 10f64.powf(p.y)))
            })
            .show(&mut cols[1], |plot| {
                crate::app::views::figure_plot::draw(plot, &fig)
            });
    });
    ui.label("spectroscope: each spectrum dispersed as a prism shows it")
        .on_hover_text("each wavelength in its own colour, as bright as the spectrum is there: the same colour, different light");
    for values in [&live.state.values, &solution.values] {
        strip(ui, values, &grid);
    }
}

/// The point's solve as a figure: ‖t − achieved‖ of the stacked target against steps (log scale)
/// and the tolerance it had to reach.
pub fn convergence(m: &PointMetamer) -> Figure {
    let points: Vec<[f64; 2]> = m
        .trace
        .iter()
        .filter(|p| p[1] > 0.0)
        .map(|p| [p[0], p[1].log10()])
        .collect();
    let mut fig = Figure::new(
        "Convergence of the metamer at the point",
        "step",
        "|t − achieved| (both viewings)",
    )
    .y_log10()
    .with(Series::line("residual", [120, 190, 255], points).width(2.0));
    if m.solution.threshold > 0.0 {
        fig = fig.with(Series::hline(
            "tolerance",
            [90, 220, 120],
            m.solution.threshold.log10(),
        ));
    }
    fig
}

/// One spectrum dispersed: a band per sample in its wavelength's colour, scaled by its value.
fn strip(ui: &mut egui::Ui, values: &[f64], grid: &WavelengthGrid) {
    let (rect, _) = ui.allocate_exact_size(
        Vec2::new(ui.available_width().min(420.0), 18.0),
        Sense::hover(),
    );
    let peak = values.iter().copied().fold(0.0_f64, f64::max).max(1e-12);
    let w = rect.width() / values.len().max(1) as f32;
    let painter = ui.painter_at(rect);
    for (i, v) in values.iter().enumerate() {
        let c = wavelength_colour(grid.wavelength_nm(i)).map(f64::from);
        let band = Rect::from_min_size(
            rect.min + Vec2::new(i as f32 * w, 0.0),
            Vec2::new(w + 0.5, rect.height()),
        );
        painter.rect_filled(band, 0.0, display(c, (v / peak).max(0.0)));
    }
}
