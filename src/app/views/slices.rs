//! Monochromatic slices, as in the paper's Fig. 2: the original image beside a grid of slices at
//! the chosen wavelengths, and a large slice at the slider's wavelength. Each is drawn as grey
//! intensity or tinted with the wavelength's colour, on a scale shared by all slices.
//! The slices come from the session's caches; this view only draws them and shows progress.

use crate::app::state::command::Command;
use crate::app::state::session::{Session, SliceCache};
use crate::app::views::image::{CachedTexture, ImageView};
use crate::core::export::slice_png::{parse_wavelengths, wavelength_notes};
use crate::core::image::slices::{wavelength_colour, Slices};
use crate::core::spectra::srgb::srgb_encode;
use egui::{Color32, ColorImage, Pos2, Rect, Vec2};

/// Textures of the slices, remade only when the slices or the tint change.
#[derive(Default)]
pub struct SliceTextures {
    grid: Vec<CachedTexture>,
    single: CachedTexture,
}

/// The display image of plane `k`, scaled so that `peak` is full intensity.
fn plane_image(s: &Slices, k: usize, peak: f32, tint: bool) -> ColorImage {
    let colour = if tint {
        wavelength_colour(s.wavelengths_nm[k])
    } else {
        [1.0; 3]
    };
    let px = s.planes[k]
        .iter()
        .map(|&v| {
            if !v.is_finite() {
                return Color32::from_rgb(120, 0, 60);
            }
            let i = (v / peak.max(f32::MIN_POSITIVE)).clamp(0.0, 1.0) as f64;
            let e = colour.map(|c| (srgb_encode(i * c as f64) * 255.0).round() as u8);
            Color32::from_rgb(e[0], e[1], e[2])
        })
        .collect();
    ColorImage::new([s.width, s.height], px)
}

fn paint_plane(ui: &egui::Ui, rect: Rect, tex: &egui::TextureHandle, w: usize, h: usize) {
    let scale = (rect.width() / w as f32).min(rect.height() / h as f32);
    let r = Rect::from_center_size(rect.center(), Vec2::new(w as f32, h as f32) * scale);
    ui.painter().image(
        tex.id(),
        r,
        Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
        Color32::WHITE,
    );
}

fn progress_ui(ui: &mut egui::Ui, cache: &SliceCache, what: &str, out: &mut Vec<Command>) {
    if let Some(job) = &cache.job {
        ui.horizontal(|ui| {
            let stage = if cache.job_preview {
                "preview"
            } else {
                "view resolution"
            };
            ui.add(
                egui::ProgressBar::new(job.progress())
                    .desired_width(180.0)
                    .text(format!("{what}: {stage} {:.0} %", 100.0 * job.progress())),
            );
            if ui
                .button("Cancel")
                .on_hover_text("Stop computing the slices")
                .clicked()
            {
                out.push(Command::CancelSlices);
            }
        });
    }
}

/// The view.
pub fn ui(
    ui: &mut egui::Ui,
    session: &mut Session,
    image_view: &mut ImageView,
    textures: &mut SliceTextures,
    out: &mut Vec<Command>,
) {
    let grid = session
        .setup
        .as_ref()
        .map(|s| s.settings.grid)
        .unwrap_or_default();
    let view = &mut session.saved.view;
    ui.horizontal_wrapped(|ui| {
        ui.strong("Monochromatic slices");
        ui.radio_value(&mut view.slice_tint, false, "grey")
            .on_hover_text("Each slice as grey intensity S(x, y, λ)");
        ui.radio_value(&mut view.slice_tint, true, "tinted")
            .on_hover_text("Each slice tinted with the colour of its wavelength");
        ui.separator();
        ui.label("wavelengths").on_hover_text(
            "Wavelengths within the grid, nm, separated by commas; one between two samples is \
             read by linear interpolation between them",
        );
        let id = ui.make_persistent_id("slice_wavelengths");
        let mut text = ui
            .data_mut(|d| d.get_temp::<String>(id))
            .unwrap_or_else(|| {
                view.slice_wavelengths
                    .iter()
                    .map(|w| format!("{w}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            });
        let edit = ui.add(egui::TextEdit::singleline(&mut text).desired_width(220.0));
        let refusal_id = id.with("refused");
        if edit.changed() {
            ui.data_mut(|d| d.remove::<String>(refusal_id));
        }
        if edit.lost_focus() {
            // A list the grid refuses (a word, 850 nm on 380–780) keeps the old one, and says
            // why beside the field until the next edit or a new list. (A frame may be laid out
            // twice: the second pass reads the restored list back, which changes nothing and
            // must not clear the reason.)
            match parse_wavelengths(&text, &grid) {
                Ok(v) => {
                    if v != view.slice_wavelengths {
                        view.slice_wavelengths = v;
                        ui.data_mut(|d| d.remove::<String>(refusal_id));
                    }
                }
                Err(e) => {
                    ui.data_mut(|d| d.insert_temp(refusal_id, format!("{e}: kept the last list")));
                    text = view
                        .slice_wavelengths
                        .iter()
                        .map(|w| format!("{w}"))
                        .collect::<Vec<_>>()
                        .join(", ");
                }
            }
        }
        ui.data_mut(|d| d.insert_temp(id, text));
        if let Some(why) = ui.data(|d| d.get_temp::<String>(refusal_id)) {
            ui.colored_label(Color32::LIGHT_RED, why);
        }
        for note in wavelength_notes(&grid, &view.slice_wavelengths) {
            ui.label(egui::RichText::new(note).small().weak());
        }
    });
    ui.horizontal(|ui| {
        ui.label("λ")
            .on_hover_text("The wavelength of the large slice");
        ui.add(
            egui::Slider::new(
                &mut session.saved.view.slice_wavelength,
                grid.start_nm()..=grid.end_nm(),
            )
            .step_by(grid.step_nm())
            .suffix(" nm"),
        );
        progress_ui(ui, &session.slices, "grid", out);
        progress_ui(ui, &session.slice_single, "λ", out);
    });
    if let Err(e) = &session.setup {
        ui.colored_label(Color32::LIGHT_RED, format!("No slices: {e}"));
        return;
    }
    let tint = session.saved.view.slice_tint;
    // The shared scale is the grid's: its wavelengths stay put while the λ slider moves, so
    // dragging the slider never rescales the tiles (the large slice is drawn on the same scale;
    // only before the grid exists does it use its own).
    let scale_from = session
        .slices
        .slices
        .as_ref()
        .or(session.slice_single.slices.as_ref());
    let scale = scale_from.map(|s| (s.white, s.peak));
    // Grid textures depend on the grid and the tint; the large slice's also on its own slice.
    let grid_key = (session.slices.generation << 1) ^ tint as u64;
    let key = grid_key ^ (session.slice_single.generation << 32);
    // (Only used to draw slices, which exist only once `scale` does.)
    let peak = scale.map_or(1.0, |(white, _)| white);
    match scale {
        None => {
            ui.weak("Shared scale: set by the slices, once they are computed…");
        }
        Some((white, top)) => {
            let on_grid = if session.slices.slices.is_some() {
                "the grid's 99th percentile"
            } else {
                "99th percentile"
            };
            ui.weak(format!(
                "Shared scale: white = {white:.4} ({on_grid}; the highest value, {top:.4}, clips){}",
                match session.slices.slices.as_ref().map(|s| s.stride) {
                    Some(s)
                        if s > crate::app::jobs::slices::view_stride(
                            session.image.width,
                            session.image.height,
                            crate::app::jobs::slices::SLICE_GRID_SIDE
                        ) =>
                    {
                        format!(" · preview at 1/{s} resolution, refining…")
                    }
                    Some(s) if s > 1 => {
                        format!(" · shown at 1/{s} resolution (exports write it whole)")
                    }
                    _ => String::new(),
                }
            ));
        }
    }

    let avail = ui.available_size();
    let left_w = (avail.x * 0.38).max(200.0);
    ui.horizontal_top(|ui| {
        ui.vertical(|ui| {
            ui.label("original");
            let (rect, _) =
                ui.allocate_exact_size(Vec2::new(left_w, avail.y * 0.45), egui::Sense::hover());
            image_view.paint_fitted(ui, session, rect);
            ui.label(format!("{:.0} nm", session.saved.view.slice_wavelength));
            let (rect, resp) =
                ui.allocate_exact_size(Vec2::new(left_w, avail.y * 0.45), egui::Sense::hover());
            resp.widget_info(|| {
                egui::WidgetInfo::labeled(egui::WidgetType::Image, true, "large slice")
            });
            if let Some(s) = &session.slice_single.slices {
                let tex = textures.single.get(ui.ctx(), "slice", key, || {
                    plane_image(s, 0, peak, tint).into()
                });
                paint_plane(ui, rect, tex, s.width, s.height);
            }
        });
        ui.vertical(|ui| {
            let Some(s) = session.slices.slices.clone() else {
                ui.spinner();
                return;
            };
            let n = s.planes.len();
            let cols = ((n as f32).sqrt().ceil() as usize).max(1);
            let rows = n.div_ceil(cols);
            let w = ui.available_width();
            let cell = Vec2::new(w / cols as f32 - 8.0, (avail.y - 40.0) / rows as f32 - 24.0);
            textures.grid.resize_with(n, Default::default);
            egui::Grid::new("slice_grid")
                .spacing([8.0, 4.0])
                .show(ui, |ui| {
                    for k in 0..n {
                        ui.vertical(|ui| {
                            ui.label(format!("{:.0} nm", s.wavelengths_nm[k]));
                            let (rect, resp) = ui.allocate_exact_size(cell, egui::Sense::hover());
                            let label = format!("slice {:.0} nm", s.wavelengths_nm[k]);
                            resp.widget_info(|| {
                                egui::WidgetInfo::labeled(egui::WidgetType::Image, true, &label)
                            });
                            let tex = textures.grid[k].get(ui.ctx(), "slice", grid_key, || {
                                plane_image(&s, k, peak, tint).into()
                            });
                            paint_plane(ui, rect, tex, s.width, s.height);
                        });
                        if (k + 1) % cols == 0 {
                            ui.end_row();
                        }
                    }
                });
        });
    });
}
