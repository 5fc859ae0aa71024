//! The top bar: open an image, switch views, and the one place errors and notices are shown.

use crate::app::state::command::Command;
use crate::app::state::session::{Session, Tab};
use egui::Color32;

/// The bar.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    if let Some(why) = crate::app::state::dialogs::take_unavailable(ui.ctx()) {
        out.push(Command::DialogUnavailable(why));
    }
    ui.horizontal(|ui| {
        ui.heading("Metamer");
        if ui
            .button("📂 Open image…")
            .on_hover_text(
                "PNG, JPEG, TIFF (8/16-bit), OpenEXR, Radiance HDR; or drop a file on the window",
            )
            .clicked()
        {
            out.push(Command::OpenDialog);
        }
        if session.scene.is_none()
            && ui
                .button("Built-in chart")
                .on_hover_text("Back to the built-in scene, with its true spectra")
                .clicked()
        {
            out.push(Command::LoadBuiltin);
        }
        ui.separator();
        ui.selectable_value(&mut session.saved.view.tab, Tab::Explore, "Explore")
            .on_hover_text("Pick a pixel or a region and watch the reconstruction converge");
        ui.selectable_value(&mut session.saved.view.tab, Tab::Slices, "Slices")
            .on_hover_text("The image decomposed into monochromatic slices (the paper's Fig. 2)");
        ui.selectable_value(&mut session.saved.view.tab, Tab::Compare, "Compare")
            .on_hover_text("The picked pixel's spectrum from every reference method, with ΔE00, RMSE against the truth and time");
        ui.selectable_value(&mut session.saved.view.tab, Tab::Mismatch, "Mismatch")
            .on_hover_text("The pick's metamers (methods, A, the envelope's extremes) under a second illuminant and a second observer, with ΔE00");
        ui.selectable_value(&mut session.saved.view.tab, Tab::Body, "Body")
            .on_hover_text("The pick's metamer mismatch body: every colour its metamers take under the second viewing, in 3-D; click inside it for the metamer that lands there")
        ;
        ui.selectable_value(&mut session.saved.view.tab, Tab::Chromaticity, "xy")
            .on_hover_text("The CIE 1931 chromaticity diagram: spectral locus, the response set's gamut, the picks and the region's cloud, unreachable targets marked");
        ui.selectable_value(&mut session.saved.view.tab, Tab::AB, "A/B")
            .on_hover_text("Pinned spectrum A against the current pick and settings (B)");
        ui.selectable_value(&mut session.saved.view.tab, Tab::ErrorMap, "Error map")
            .on_hover_text("For a spectral image (.exr, .hdr, a folder of band images): every pixel recovered from its colour and scored against its true spectrum (RMSE, MRAE, spectral angle, ΔE00), as a map with its histogram");
        ui.separator();
        ui.menu_button("📂 Session", |ui| {
            if ui
                .button("Save session…")
                .on_hover_text("The image path, settings, view, selection and A, as JSON")
                .clicked()
            {
                out.push(Command::SaveSession);
                ui.close();
            }
            if ui.button("Open session…").clicked() {
                out.push(Command::OpenSession);
                ui.close();
            }
        });
        crate::app::jobs::export::ui(ui, session, out);
        ui.separator();
        if let Some(job) = &session.load_job {
            ui.spinner();
            ui.label(job.label.clone());
        }
        if let Some(n) = &session.notice {
            let colour = if n.error {
                Color32::from_rgb(255, 120, 120)
            } else {
                ui.visuals().text_color()
            };
            ui.colored_label(colour, &n.text);
        }
    });
    prompt_ui(ui, session, out);
}

/// The typed path asked for when no file dialog could open: a field, OK (or Enter) and Cancel.
/// The path goes through the same command as a chosen one, after [`PathPurpose::check`].
///
/// [`PathPurpose::check`]: crate::app::state::dialogs::PathPurpose::check
fn prompt_ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    let Some(prompt) = &mut session.path_prompt else {
        return;
    };
    ui.horizontal(|ui| {
        ui.label(format!("{}:", prompt.purpose.title()));
        let field = ui
            .add(
                egui::TextEdit::singleline(&mut prompt.text)
                    .hint_text("type a path, e.g. /home/me/photo.png")
                    .desired_width(420.0),
            )
            .on_hover_text("No file dialog could open on this desktop (no XDG portal and no zenity): type the path instead");
        if field.changed() {
            prompt.problem = None;
        }
        let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("OK").clicked() || entered {
            out.push(Command::SubmitTypedPath);
        }
        if ui.button("Cancel").clicked() {
            out.push(Command::CloseTypedPath);
        }
        if let Some(problem) = &prompt.problem {
            ui.colored_label(Color32::from_rgb(255, 120, 120), problem);
        }
    });
}
