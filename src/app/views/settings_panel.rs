//! The settings panel: every choice the core offers, each with a tooltip, and plots of the current
//! response curves and basis functions. Edits change [`Choices`] in place and emit
//! [`Command::SettingsChanged`], which re-solves what is shown.

use crate::app::state::choices::{BasisChoice, Choices, ConstraintChoice};
use crate::app::state::command::Command;
use crate::app::state::session::Session;
use crate::app::views::figure_plot::rgb;
use crate::app::views::spectrum::channel_colour;
use crate::core::figure::data::{Figure, Series};
use crate::core::names::Choice;
use crate::core::solve::cycle::ChannelOrder;
use crate::core::solve::reconstruct::SolverKind;
use crate::core::spectra::builtin::{ILLUMINANTS, RESPONSES};
use egui::{Color32, DragValue};
use egui_plot::{Legend, Plot};

/// The panel.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    egui::ScrollArea::vertical().show(ui, |ui| {
        let before = session.saved.choices.clone();
        // The response set's channel labels, from the prepared setup (no curves read per frame).
        let channels: Vec<String> = session
            .setup
            .as_ref()
            .map(|s| s.space.raw.labels.clone())
            .unwrap_or_default();
        choices_ui(ui, &mut session.saved.choices, &channels);
        if session.saved.choices != before {
            out.push(Command::SettingsChanged);
        }
        if let Err(e) = &session.setup {
            ui.colored_label(Color32::LIGHT_RED, format!("⚠ {e}"));
        }
        ui.separator();
        curves_ui(ui, session, out);
    });
}

/// Every choice, top to bottom: the preset, the problem (curves, mode, basis), the basis's own
/// parameters, the constraint chain, the solver and its tolerances, and the defaults button.
fn choices_ui(ui: &mut egui::Ui, c: &mut Choices, channels: &[String]) {
    header_ui(ui, c);
    problem_ui(ui, c, channels);
    basis_parameters_ui(ui, c);
    ui.separator();
    constraints_ui(ui, c);
    ui.separator();
    solver_ui(ui, c);
    if ui
        .button("Restore defaults")
        .on_hover_text("The paper's settings on linear sRGB under D65")
        .clicked()
    {
        *c = Choices::default();
    }
}

/// The heading and the plausible preset.
fn header_ui(ui: &mut egui::Ui, c: &mut Choices) {
    ui.horizontal(|ui| {
        ui.heading("Settings");
        if ui
            .button("Plausible preset")
            .on_hover_text(
                "The paper's method made to give plausible reflectances: reflectance under D65, \
                 Base = the response curves through the least-slope kernel (500 nm), 0 ≤ S ≤ 1. \
                 It still matches the colour; on the ColorChecker its spectra are as close to the \
                 measured ones as Smits 1999 (see `metamer report`).",
            )
            .clicked()
        {
            c.apply_plausible_preset();
        }
    });
}

/// What is matched: the response curves, the mode (and illuminant), and the basis.
fn problem_ui(ui: &mut egui::Ui, c: &mut Choices, channels: &[String]) {
    let response_before = c.response.clone();
    egui::Grid::new("settings_grid").num_columns(2).show(ui, |ui| {
        ui.label("Response").on_hover_text("The curves that turn a spectrum into the colour to match (one per channel)");
        egui::ComboBox::from_id_salt("response")
            .selected_text(c.response.clone())
            .show_ui(ui, |ui| {
                for (name, what) in RESPONSES {
                    ui.selectable_value(&mut c.response, name.to_string(), *name).on_hover_text(*what);
                }
            });
        ui.end_row();
        ui.label("");
        path_ui(ui, "response_csv", &mut c.response, "or a CSV file of curves: wavelength_nm, then one column per channel");
        ui.end_row();

        ui.label("Mode").on_hover_text("Emission: the spectrum is light. Reflectance: it is a surface lit by the illuminant, and the curves are weighted by it so that ρ ≡ 1 is white.");
        ui.horizontal(|ui| {
            ui.radio_value(&mut c.reflectance, false, "emission");
            ui.radio_value(&mut c.reflectance, true, "reflectance");
        });
        ui.end_row();
        if c.reflectance {
            ui.label("Illuminant").on_hover_text("The light the reflectance is seen under");
            egui::ComboBox::from_id_salt("illuminant")
                .selected_text(c.illuminant.clone())
                .show_ui(ui, |ui| {
                    for (name, what) in ILLUMINANTS {
                        ui.selectable_value(&mut c.illuminant, name.to_string(), *name).on_hover_text(*what);
                    }
                });
            ui.end_row();
            ui.label("Scale by").on_hover_text(
                "Which ȳ sets reflectance mode's scale k = 1/∫I·ȳ dλ, so that white has Y = 1: auto takes an \
                 observer's own ȳ (curves labelled x_bar, y_bar, z_bar, as CIE 15 and colour-science do) \
                 and the CIE 1931 ȳ for any other set (a camera, cone fundamentals); a channel of the set \
                 makes white read 1 on it",
            );
            egui::ComboBox::from_id_salt("luminance")
                .selected_text(c.luminance.clone())
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut c.luminance, "auto".to_string(), "auto")
                        .on_hover_text("the observer's own ȳ, or CIE 1931's for a set that is not an observer");
                    ui.selectable_value(&mut c.luminance, "cie1931".to_string(), "cie1931")
                        .on_hover_text("the CIE 1931 2° ȳ, whatever the set");
                    for label in channels {
                        let spec = format!("channel:{label}");
                        ui.selectable_value(&mut c.luminance, spec.clone(), spec)
                            .on_hover_text("white reads 1 on this channel of the set");
                    }
                });
            ui.end_row();
        }

        ui.label("Basis").on_hover_text("Base_c: the direction each correction step moves along for channel c");
        let kind = match c.basis {
            BasisChoice::Response => "response curves",
            BasisChoice::Phosphors => "CRT phosphors",
            BasisChoice::Glassner => "Glassner (1, sin, cos)",
            BasisChoice::Gaussians(_) => "Gaussians",
            BasisChoice::LeastSlope(_) => "least-slope kernel",
            BasisChoice::Csv(_) => "CSV file",
        };
        egui::ComboBox::from_id_salt("basis").selected_text(kind).show_ui(ui, |ui| {
            ui.selectable_value(&mut c.basis, BasisChoice::Response, "response curves")
                .on_hover_text("Base_c = the response curve of channel c (the paper's default)");
            ui.selectable_value(&mut c.basis, BasisChoice::Phosphors, "CRT phosphors")
                .on_hover_text("Emission spectra of CRT phosphors, Brainard 1997 (the paper's ref. [1])");
            ui.selectable_value(&mut c.basis, BasisChoice::Glassner, "Glassner (1, sin, cos)")
                .on_hover_text("Constant, sine and cosine over the grid (Glassner 1989, the paper's ref. [2])");
            if ui
                .selectable_label(matches!(c.basis, BasisChoice::Gaussians(_)), "Gaussians")
                .on_hover_text("One Gaussian bump per channel, with editable centre and width")
                .clicked()
                && !matches!(c.basis, BasisChoice::Gaussians(_))
            {
                c.basis = BasisChoice::Gaussians(vec![(600.0, 40.0), (545.0, 40.0), (450.0, 30.0)]);
            }
            if ui
                .selectable_label(matches!(c.basis, BasisChoice::LeastSlope(_)), "least-slope kernel")
                .on_hover_text("Base_c = (DᵀD + (Δλ/L)²·I)⁻¹ · response curve: the cycle converges to the smoothest spectrum with the colour (least Σ slope²)")
                .clicked()
                && !matches!(c.basis, BasisChoice::LeastSlope(_))
            {
                c.basis = BasisChoice::LeastSlope(500.0);
            }
            if ui
                .selectable_label(matches!(c.basis, BasisChoice::Csv(_)), "CSV file")
                .on_hover_text("One column per channel from a CSV file")
                .clicked()
                && !matches!(c.basis, BasisChoice::Csv(_))
            {
                c.basis = BasisChoice::Csv(String::new());
            }
        });
        ui.end_row();
        ui.label("");
        ui.checkbox(&mut c.dual_basis, "dual basis").on_hover_text(
            "Use the basis's biorthogonal dual Base′ (∫Base′_j·c_i dλ = δ_ij): each step zeroes its \
             channel without disturbing the others. It cures a cycle that diverges (Glassner's \
             basis); off is the paper's method as written.",
        );
        ui.end_row();
        ui.label("");
        ui.checkbox(&mut c.fallback, "finish a stall").on_hover_text(
            "Under bounds, finish a cycle that stalls on a reachable colour by the least change to \
             its spectrum that reaches the colour (bounded least squares where that does not \
             finish), and give an unreachable colour the nearest reachable spectrum. Off shows \
             the cycle's own spectrum, as the CLI's --no-fallback. The headline and the legends \
             say which method produced the spectrum.",
        );
        ui.end_row();
    });
    // A channel names a channel of the set it was chosen for: another set starts from auto.
    if c.response != response_before && c.luminance.starts_with("channel:") {
        c.luminance = "auto".into();
    }
}

/// The parameters of a basis that has them: Gaussian bumps, the kernel's length, a CSV path.
fn basis_parameters_ui(ui: &mut egui::Ui, c: &mut Choices) {
    match &mut c.basis {
        BasisChoice::Gaussians(bumps) => {
            egui::Grid::new("gaussians").show(ui, |ui| {
                ui.weak("channel");
                ui.weak("centre nm");
                ui.weak("σ nm");
                ui.end_row();
                for (i, (centre, width)) in bumps.iter_mut().enumerate() {
                    ui.label(format!("{i}"));
                    ui.add(DragValue::new(centre).range(300.0..=900.0).speed(1.0))
                        .on_hover_text("Centre of the bump, nm");
                    ui.add(DragValue::new(width).range(1.0..=300.0).speed(0.5))
                        .on_hover_text("Standard deviation of the bump, nm");
                    ui.end_row();
                }
            });
        }
        BasisChoice::LeastSlope(length) => {
            ui.horizontal(|ui| {
                ui.label("kernel length");
                ui.add(DragValue::new(length).range(5.0..=5000.0).speed(5.0).suffix(" nm"))
                    .on_hover_text("L: a constant offset over L nm costs as much as a slope; larger is smoother but converges more slowly");
            });
        }
        BasisChoice::Csv(path) => {
            path_ui(
                ui,
                "basis_csv",
                path,
                "CSV of basis functions: wavelength_nm, then one column per channel",
            );
        }
        _ => {}
    }
}

/// The constraint chain: each with its parameters, moved up or down, removed, or added.
fn constraints_ui(ui: &mut egui::Ui, c: &mut Choices) {
    ui.label("Constraints, applied in order after every step")
        .on_hover_text(
        "Constrain(S): moves the spectrum toward what is allowed. Several are chained in order.",
    );
    let mut remove = None;
    let mut swap = None;
    let n = c.constraints.len();
    for (i, k) in c.constraints.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            ui.label(format!("{}.", i + 1));
            ui.label(k.kind_name()).on_hover_text(k.help());
            match k {
                ConstraintChoice::NonNegative => {}
                ConstraintChoice::Box { lo, hi } => {
                    ui.add(DragValue::new(lo).speed(0.01).prefix("lo "))
                        .on_hover_text("Lower bound");
                    ui.add(DragValue::new(hi).speed(0.01).prefix("hi "))
                        .on_hover_text("Upper bound (must exceed lo)");
                }
                ConstraintChoice::Slope { d } => {
                    ui.add(
                        DragValue::new(d)
                            .speed(0.001)
                            .range(1e-6..=1e6)
                            .prefix("D "),
                    )
                    .on_hover_text("Largest change between neighbouring samples");
                }
                ConstraintChoice::Smooth { sigma_nm } => {
                    ui.add(
                        DragValue::new(sigma_nm)
                            .speed(0.5)
                            .range(0.5..=200.0)
                            .prefix("σ ")
                            .suffix(" nm"),
                    )
                    .on_hover_text("Standard deviation of the blur");
                }
                ConstraintChoice::Band { lo_nm, hi_nm } => {
                    ui.add(DragValue::new(lo_nm).speed(1.0).suffix(" nm"))
                        .on_hover_text("Lower edge of the band");
                    ui.add(DragValue::new(hi_nm).speed(1.0).suffix(" nm"))
                        .on_hover_text("Upper edge of the band");
                }
            }
            if i > 0
                && ui
                    .small_button("⬆")
                    .on_hover_text("Apply earlier")
                    .clicked()
            {
                swap = Some(i - 1);
            }
            if i + 1 < n && ui.small_button("⬇").on_hover_text("Apply later").clicked() {
                swap = Some(i);
            }
            if ui
                .small_button("✖")
                .on_hover_text("Remove this constraint")
                .clicked()
            {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = swap {
        c.constraints.swap(i, i + 1);
    }
    if let Some(i) = remove {
        c.constraints.remove(i);
    }
    if c.constraints.is_empty() {
        ui.weak("none: the unconstrained cycle (minimum-norm solution)");
    }
    ui.menu_button("➕ add constraint", |ui| {
        for k in ConstraintChoice::KINDS {
            if ui.button(k.kind_name()).on_hover_text(k.help()).clicked() {
                c.constraints.push(k);
                ui.close();
            }
        }
    });
}

/// The tolerances, the step cap, the solver and the channel order.
fn solver_ui(ui: &mut egui::Ui, c: &mut Choices) {
    egui::Grid::new("solver_grid")
        .num_columns(2)
        .show(ui, |ui| {
            ui.label("ε (relative)")
                .on_hover_text("Converged when |target − achieved| ≤ ε·|target|");
            ui.add(
                DragValue::new(&mut c.rel_eps)
                    .range(1e-15..=0.5)
                    .speed(0.0)
                    .custom_formatter(|v, _| format!("{v:.0e}"))
                    .custom_parser(|s| s.parse().ok()),
            )
            .on_hover_text("Type a value such as 1e-6");
            ui.end_row();
            ui.label("ε (absolute)")
                .on_hover_text("Also converged when |target − achieved| ≤ this, in target units");
            ui.horizontal(|ui| {
                let mut on = c.abs_eps.is_some();
                ui.checkbox(&mut on, "");
                if on {
                    let mut v = c.abs_eps.unwrap_or(1e-6);
                    ui.add(
                        DragValue::new(&mut v)
                            .range(1e-15..=1.0)
                            .speed(0.0)
                            .custom_formatter(|v, _| format!("{v:.0e}"))
                            .custom_parser(|s| s.parse().ok()),
                    );
                    c.abs_eps = Some(v);
                } else {
                    c.abs_eps = None;
                }
            });
            ui.end_row();
            ui.label("Step cap")
                .on_hover_text("The most correction steps (one step corrects one channel)");
            ui.add(
                DragValue::new(&mut c.max_steps)
                    .range(1..=10_000_000)
                    .speed(100.0),
            );
            ui.end_row();
            ui.label("Solver").on_hover_text(
                "The paper's cycle, the cycle over-relaxed, or the exact minimum-norm solution under bounds",
            );
            egui::ComboBox::from_id_salt("solver")
                .selected_text(c.solver.clone())
                .show_ui(ui, |ui| {
                    for (name, what) in SolverKind::rows() {
                        ui.selectable_value(&mut c.solver, name.to_string(), name)
                            .on_hover_text(what);
                    }
                });
            ui.end_row();
            ui.label("Channel order")
                .on_hover_text("Which channel each step corrects");
            egui::ComboBox::from_id_salt("order")
                .selected_text(c.order.clone())
                .show_ui(ui, |ui| {
                    for (name, what) in ChannelOrder::rows() {
                        ui.selectable_value(&mut c.order, name.to_string(), name)
                            .on_hover_text(what);
                    }
                });
            ui.end_row();
        });
}

/// A path field with a browse button. What is typed is kept as the field's own state and becomes
/// `value` on Enter or when the field loses focus, so a half-typed path is never solved with.
pub(super) fn path_ui(ui: &mut egui::Ui, id: &str, value: &mut String, tip: &str) {
    use crate::app::state::dialogs::Answer;
    let id = ui.make_persistent_id(id);
    let is_path = value.to_ascii_lowercase().ends_with(".csv");
    let mut text = ui
        .data_mut(|d| d.get_temp::<String>(id))
        .unwrap_or_else(|| {
            if is_path {
                value.clone()
            } else {
                String::new()
            }
        });
    ui.horizontal(|ui| {
        let edit = ui
            .add(
                egui::TextEdit::singleline(&mut text)
                    .hint_text("path/to/curves.csv")
                    .desired_width(170.0),
            )
            .on_hover_text(tip);
        if edit.lost_focus() && !text.trim().is_empty() && text != *value {
            *value = text.trim().to_string();
        }
        if ui.button("…").on_hover_text("Choose a CSV file").clicked() {
            match crate::app::state::dialogs::ask_csv() {
                Answer::Chosen(p) => {
                    *value = p.display().to_string();
                    text = value.clone();
                }
                Answer::Cancelled => {}
                Answer::Unavailable(why) => {
                    // The status bar says it (next frame); the field takes the typing.
                    crate::app::state::dialogs::report_unavailable(ui.ctx(), why);
                    edit.request_focus();
                }
            }
        }
    });
    ui.data_mut(|d| d.insert_temp(id, text));
}

fn curves_ui(ui: &mut egui::Ui, session: &Session, out: &mut Vec<Command>) {
    let Ok(setup) = &session.setup else { return };
    let wl = setup.settings.grid.wavelengths_nm();
    for (title, curves, id) in [
        (
            "Response curves (as the solver sees them)",
            &setup.space.effective,
            "response_plot",
        ),
        ("Basis functions", &setup.system.basis, "basis_plot"),
    ] {
        let mut fig = Figure::new(title, "wavelength (nm)", "");
        for (c, v) in curves.values.iter().enumerate() {
            let pts = wl.iter().zip(v).map(|(x, y)| [*x, *y]).collect();
            fig = fig.with(Series::line(
                curves.labels[c].clone(),
                rgb(channel_colour(c)),
                pts,
            ));
        }
        ui.horizontal(|ui| {
            ui.label(title);
            crate::app::views::figure_plot::export_menu(ui, &fig, out);
        });
        Plot::new(id)
            .height(140.0)
            .legend(Legend::default())
            .x_axis_label("nm")
            .allow_scroll(false)
            .show(ui, |plot| crate::app::views::figure_plot::draw(plot, &fig));
    }
    if setup.space.raw.resampled {
        ui.weak("The response curves were resampled onto the 5 nm grid.");
    }
    let m = &setup.space.mapping;
    ui.weak(format!(
        "Pixels to targets: linear sRGB, XYZ, then M ({}, fit residual {:.1e})",
        if m.is_exact() { "exact" } else { "least squares" },
        m.fit_residual
    ))
    .on_hover_text("M is the least-squares fit of the response curves by x̄ȳz̄; exact when they are a linear transform of XYZ");
}
