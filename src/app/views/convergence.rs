//! The convergence view: play, pause, single step, reset and speed; the residual on a log scale
//! against step or time; the final status and residual, plainly. For a region: its summary.

use crate::app::jobs::live_run::LiveState;
use crate::app::jobs::live_run::MAX_SPEED;
use crate::app::state::command::Command;
use crate::app::state::session::{Selection, Session};
use crate::core::figure::data::{Figure, Series};
use crate::core::solve::cycle::{Finish, Status};
use egui::{Color32, RichText};
use egui_plot::{Legend, Plot};

/// How a status reads to a person.
pub fn status_text(status: Option<Status>) -> (&'static str, Color32) {
    match status {
        None => ("running", Color32::LIGHT_BLUE),
        Some(Status::Converged) => ("converged", Color32::from_rgb(90, 220, 120)),
        Some(Status::StepCap) => ("step cap reached", Color32::from_rgb(255, 170, 60)),
        Some(Status::Stalled) => ("stalled", Color32::from_rgb(255, 110, 110)),
        Some(Status::Diverged) => ("diverged", Color32::from_rgb(230, 60, 60)),
        Some(Status::Infeasible) => ("infeasible", Color32::from_rgb(255, 80, 200)),
    }
}

/// What produced the spectrum shown, when it is not the solver's own iterate: the fallback's
/// method, in words (`None` for the solver's own).
pub fn finished_by(finish: Finish) -> Option<&'static str> {
    match finish {
        Finish::Solver => None,
        Finish::LeastChange => Some("the least change to its spectrum"),
        Finish::ExactFallback => Some("bounded least squares"),
        Finish::NearestReachable => Some("bounded least squares (the nearest reachable spectrum)"),
    }
}

/// The line beside the status: the steps and residual, and, where a fallback produced the
/// spectrum, where the cycle itself stopped and which method finished it — one verdict, said once
/// ("the cycle stalled at 1.4e-1 after 21 steps; bounded least squares finished it: …").
pub fn headline(s: &LiveState) -> String {
    let norm = s.target.norm().max(f64::MIN_POSITIVE);
    let end = format!(
        "residual {:.3e} (relative {:.2e}) · tolerance {:.1e}",
        s.residual_norm(),
        s.residual_norm() / norm,
        s.threshold
    );
    match (finished_by(s.finish), s.trace.last()) {
        (Some(method), Some(last)) => {
            let how = if s.finish == Finish::NearestReachable {
                "stopped"
            } else {
                "stalled"
            };
            let gave = if s.finish == Finish::NearestReachable {
                "gives the spectrum"
            } else {
                "finished it"
            };
            format!(
                "the cycle {how} at relative {:.2e} after {} steps; {method} {gave}: {end}",
                last.residual / norm,
                s.steps()
            )
        }
        _ => format!("after {} steps · {end}", s.steps()),
    }
}

/// What a person should know about how the run ended, beyond its status.
pub fn ending_note(s: &LiveState) -> Option<String> {
    let start = s.trace.first().map_or(f64::NAN, |p| p.residual);
    match (s.status, s.finish) {
        (Some(Status::Converged), Finish::LeastChange) => Some(
            "The cycle stalled short of this reachable colour; the spectrum shown is its own \
             moved as little as reaching the colour within the bounds needs (least change; the \
             plot is the cycle's own history)."
                .into(),
        ),
        (Some(Status::Converged), Finish::ExactFallback) => Some(
            "The cycle stalled short of this reachable colour; the spectrum shown is the bounded \
             least-squares one, which reaches it (the plot is the cycle's own history)."
                .into(),
        ),
        (Some(Status::Infeasible), Finish::NearestReachable) => Some(
            "No spectrum within the constraint gives this colour; the spectrum shown is the \
             nearest reachable one (bounded least squares)."
                .into(),
        ),
        (Some(Status::Diverged), _) => Some(format!(
            "The residual grew {:.3e}-fold: for this basis the cycle is Gauss–Seidel on a matrix \
             that is not diagonally dominant. The dual basis cures it.",
            s.trace.last().map_or(f64::NAN, |p| p.residual) / start
        )),
        (Some(Status::Stalled), _) => Some(
            "The residual stopped falling: under this constraint the cycle settled off the target."
                .into(),
        ),
        _ => None,
    }
}

/// The view.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    if let Selection::Region(_) = session.selection {
        region_ui(ui, session, out);
        return;
    }
    ui.horizontal_wrapped(|ui| {
        ui.strong("Convergence");
        let playing = session.live.as_ref().is_some_and(|l| l.state.playing);
        let finished = session
            .live
            .as_ref()
            .is_none_or(|l| l.state.status.is_some());
        if playing {
            if ui
                .button("⏸ Pause")
                .on_hover_text("Pause the run")
                .clicked()
            {
                out.push(Command::Pause);
            }
        } else if ui
            .add_enabled(!finished, egui::Button::new("▶ Play"))
            .on_hover_text("Run the cycle step by step at the chosen speed")
            .clicked()
        {
            out.push(Command::Play);
        }
        if ui
            .add_enabled(!finished, egui::Button::new("⏭ Step"))
            .on_hover_text("One correction step (one channel)")
            .clicked()
        {
            out.push(Command::Step);
        }
        if ui
            .add_enabled(session.live.is_some(), egui::Button::new("⟲ Reset"))
            .on_hover_text("Start again from S = 0, paused")
            .clicked()
        {
            out.push(Command::Reset);
        }
        let mut speed = session.saved.view.speed;
        let mut max = speed.is_infinite();
        let mut finite = if max { 1000.0 } else { speed };
        let slider = ui.add_enabled(
            !max,
            egui::Slider::new(&mut finite, 1.0..=10_000.0)
                .logarithmic(true)
                .suffix(" steps/s")
                .text("speed"),
        );
        let toggle = ui.checkbox(&mut max, "max").on_hover_text(
            "As fast as the machine goes (the view updates about 60 times a second)",
        );
        if slider.changed() || toggle.changed() {
            speed = if max { MAX_SPEED } else { finite };
            out.push(Command::Speed(speed));
        }
        ui.separator();
        ui.selectable_value(&mut session.saved.view.time_axis, false, "vs step")
            .on_hover_text("Residual against step number");
        ui.selectable_value(&mut session.saved.view.time_axis, true, "vs time")
            .on_hover_text("Residual against solver time (pauses excluded)");
    });
    let Some(live) = &session.live else {
        ui.weak("No run: pick a pixel.");
        return;
    };
    let s = &live.state;
    if s.exact {
        ui.weak("This solver is not the per-channel cycle: it is solved in one go; the plot shows its start and end.");
    }
    let (text, colour) = match status_text(s.status) {
        // Not ended and not playing: after ⏭ Step or ⏸ it waits for the next step.
        (_, colour) if s.status.is_none() && !s.playing => ("paused", colour),
        shown => shown,
    };
    ui.horizontal_wrapped(|ui| {
        ui.label(RichText::new(text).color(colour).strong().size(16.0));
        ui.label(headline(s));
    });
    if let Some(note) = ending_note(s) {
        ui.colored_label(Color32::from_rgb(255, 170, 120), note);
    }
    if s.status == Some(Status::Diverged) && !session.saved.choices.dual_basis {
        let cure = ui
            .button("Use the dual basis")
            .on_hover_text("Base′_c = Σ_j Base_j (M⁻¹)_jc: each step zeroes its channel and leaves the others alone");
        if cure.clicked() {
            session.saved.choices.dual_basis = true;
            out.push(Command::SettingsChanged);
        }
    }
    let time_axis = session.saved.view.time_axis;
    let fig = figure(s, time_axis);
    crate::app::views::figure_plot::export_menu(ui, &fig, out);
    Plot::new("convergence")
        .legend(Legend::default())
        .x_axis_label(fig.x_label.clone())
        .y_axis_label(fig.y_label.clone())
        .y_grid_spacer(egui_plot::log_grid_spacer(10))
        .y_axis_formatter(|mark, _| format!("1e{:.0}", mark.value))
        .label_formatter(move |pos| {
            let p = match pos {
                egui_plot::HoverPosition::NearDataPoint { position, .. } => position,
                egui_plot::HoverPosition::Elsewhere { position } => position,
            };
            let x = if time_axis {
                format!("{:.1} µs", p.x)
            } else {
                format!("step {:.0}", p.x)
            };
            Some(format!("{x}\nresidual {:.3e}", 10f64.powf(p.y)))
        })
        .show(ui, |plot| crate::app::views::figure_plot::draw(plot, &fig));
}

/// The residual against step or solver time, on a log scale, as a figure (drawn, and saved by
/// "💾 plot"). Very long traces are thinned to about 4000 points; the last point is always kept.
pub fn figure(s: &crate::app::jobs::live_run::LiveState, time_axis: bool) -> Figure {
    let every = (s.trace.len() / 4000).max(1);
    let pts: Vec<[f64; 2]> = s
        .trace
        .iter()
        .enumerate()
        .filter(|(i, _)| i % every == 0 || *i + 1 == s.trace.len())
        .filter(|(_, p)| p.residual > 0.0)
        .map(|(_, p)| {
            let x = if time_axis {
                p.elapsed_s * 1e6
            } else {
                p.step as f64
            };
            [x, p.residual.log10()]
        })
        .collect();
    let mut fig = Figure::new(
        "Convergence",
        if time_axis {
            "solver time (µs)"
        } else {
            "step"
        },
        "|t − achieved|",
    )
    .y_log10()
    .with(Series::line("the cycle's residual", [120, 190, 255], pts).width(2.0));
    // Where a fallback produced the spectrum, its residual is a point of its own at the last
    // step, named by its method: the line is the cycle's history, not the answer's.
    if let (Some(method), Some(last)) = (finished_by(s.finish), s.trace.last()) {
        let r = s.residual_norm();
        if r > 0.0 && r.is_finite() {
            let x = if time_axis {
                last.elapsed_s * 1e6
            } else {
                last.step as f64
            };
            fig = fig.with(
                Series::points(
                    format!("{method}: residual"),
                    [255, 170, 120],
                    vec![[x, r.log10()]],
                )
                .marker(crate::core::figure::data::Marker::Square, 5.0),
            );
        }
    }
    if s.threshold > 0.0 {
        fig = fig.with(Series::hline(
            "tolerance",
            [90, 220, 120],
            s.threshold.log10(),
        ));
    }
    fig
}

fn region_ui(ui: &mut egui::Ui, session: &Session, out: &mut Vec<Command>) {
    ui.strong("Region");
    if let Some(job) = &session.region_job {
        ui.horizontal(|ui| {
            ui.add(
                egui::ProgressBar::new(job.progress())
                    .show_percentage()
                    .desired_width(260.0),
            );
            if ui
                .button("Cancel")
                .on_hover_text("Stop solving the region")
                .clicked()
            {
                out.push(Command::CancelRegion);
            }
        });
        return;
    }
    let Some(r) = &session.region else {
        ui.weak("No result (cancelled, or the settings have an error).");
        return;
    };
    let n = r.rect.area();
    egui::Grid::new("region_summary")
        .striped(true)
        .show(ui, |ui| {
            ui.label("pixels");
            ui.label(format!(
                "{n} ({}×{} at {}, {}), {} distinct colours",
                r.rect.width, r.rect.height, r.rect.x, r.rect.y, r.unique
            ));
            ui.end_row();
            for (status, count) in r.counts.rows() {
                let name = match status {
                    Some(Status::Converged) => "converged",
                    Some(Status::StepCap) => "step cap",
                    Some(Status::Stalled) => "stalled",
                    Some(Status::Diverged) => "diverged",
                    Some(Status::Infeasible) => "infeasible",
                    None => "not a colour (NaN/∞)",
                };
                let (_, colour) = status_text(status);
                ui.colored_label(colour, name);
                // The same counts as the CLI's summary: how many a fallback produced.
                let by = match status {
                    Some(Status::Converged) if r.counts.exact_fallback > 0 => {
                        format!(", {} by exact fallback", r.counts.exact_fallback)
                    }
                    Some(Status::Infeasible) if r.counts.nearest_reachable > 0 => {
                        format!(", {} nearest reachable", r.counts.nearest_reachable)
                    }
                    _ => String::new(),
                };
                ui.label(format!(
                    "{} ({:.1} %{by})",
                    count,
                    100.0 * count as f64 / n as f64
                ));
                ui.end_row();
            }
            ui.label("steps");
            ui.label(format!("median {}, max {}", r.steps_median, r.steps_max));
            ui.end_row();
            ui.label("relative residual");
            ui.label(format!("max {:.2e}", r.residual_max));
            ui.end_row();
        });
    if r.counts.not_converged() > 0 {
        ui.colored_label(
            Color32::from_rgb(255, 0, 255),
            "Pixels that did not converge are marked in magenta on the image.",
        );
    }
}
