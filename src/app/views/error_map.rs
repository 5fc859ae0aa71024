//! The Error map view: for a spectral image, every pixel recovered from its colour by one method
//! and scored against its true spectrum; the chosen metric drawn per pixel on a viridis scale with
//! its colour bar, the statistics, a histogram, and the value under the pointer.

use crate::app::state::command::Command;
use crate::app::state::session::Session;
use crate::core::methods::Method;
use crate::core::report::evaluate::METRICS;
use crate::core::report::evaluate_files::map_colour;
use egui::{Color32, Sense, Vec2};
use egui_plot::{Bar, BarChart, Plot};

/// Bins of the histogram.
const BINS: usize = 40;

/// What each metric means, for its tooltip.
fn metric_help(key: &str) -> &'static str {
    match key {
        "rmse" => "√(Σ (r − t)² / L) over the scored wavelengths: how far the recovered spectrum is from the truth",
        "mrae" => "mean of |r − t| / t over the wavelengths where the truth is positive (NTIRE's relative error)",
        "sam_deg" => "the spectral angle arccos(t·r / ‖t‖‖r‖), degrees: the shape's error whatever the scale",
        "de2000" => "ΔE00 between truth and recovery under the mode's light (D65 by default): the colour asked for, so near 0 when the pixel converged",
        _ => "ΔE00 between truth and recovery under the second light (the Mismatch view's illuminant; for an emission image the CIE 1964 10° observer): how far the metamer parts from the truth elsewhere",
    }
}

/// The view.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    let _ = out;
    ui.heading("Error map");
    let Some(cube) = session.cube.clone() else {
        ui.label(
            "Open a spectral image to map how far each pixel's recovered spectrum is from its \
             truth: a spectral OpenEXR (Fichet et al. 2021 layout, as colour-science writes), an \
             ENVI .hdr, or a folder of band images (CAVE's layout). The project ships \
             assets/cubes/ces99.hdr, CIE 224:2017's 99 samples as an image.",
        );
        return;
    };
    ui.label(format!(
        "{} × {} pixels, {} bands, {} nm, {}",
        cube.width,
        cube.height,
        cube.bands(),
        format_args!(
            "{}–{}",
            cube.wavelengths_nm[0],
            cube.wavelengths_nm[cube.bands() - 1]
        ),
        cube.kind.name()
    ));
    let state = &mut session.error_map;
    ui.horizontal(|ui| {
        ui.label("method");
        egui::ComboBox::from_id_salt("error_map_method")
            .selected_text(state.method.clone())
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut state.method,
                    "paper".to_string(),
                    "paper (the settings on the left)",
                );
                for m in Method::all() {
                    if m.name() != "paper" {
                        ui.selectable_value(&mut state.method, m.name().to_string(), m.name());
                    }
                }
            })
            .response
            .on_hover_text(
                "Who recovers the pixels: the paper's method under the settings panel's \
                 settings, or a reference method in its frame (reflectance under D65, linear \
                 sRGB; reflectance images only)",
            );
        ui.label("metric");
        egui::ComboBox::from_id_salt("error_map_metric")
            .selected_text(METRICS[state.metric].1)
            .show_ui(ui, |ui| {
                for (i, (key, label, _)) in METRICS.iter().enumerate() {
                    ui.selectable_value(&mut state.metric, i, *label)
                        .on_hover_text(metric_help(key));
                }
            })
            .response
            .on_hover_text(metric_help(METRICS[state.metric].0));
    });
    if let Some((_, job)) = &state.job {
        ui.horizontal(|ui| {
            ui.add(
                egui::ProgressBar::new(job.progress())
                    .desired_width(220.0)
                    .text(format!(
                        "scoring every pixel {:.0} %",
                        100.0 * job.progress()
                    )),
            );
            if ui.button("Cancel").on_hover_text("Stop the map").clicked() {
                job.cancel();
            }
        });
    }
    let Some(map) = &state.map else {
        if state.job.is_none() {
            ui.weak("No map yet (the settings must be valid).");
        }
        return;
    };
    let k = state.metric;
    let (key, label, unit) = METRICS[k];
    let scores = map.scores.clone();
    let values = &scores.maps[k];
    let s = &scores.stats[k];
    if scores.name != state.method {
        ui.weak(format!(
            "(showing {} until the new map is ready)",
            scores.name
        ));
    }
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    ui.label(format!(
        "{}: {label}: mean {:.4}{unit}, median {:.4}, 95th percentile {:.4}, max {:.4}",
        scores.name, s.mean, s.median, s.p95, s.max
    ))
    .on_hover_text(metric_help(key));
    let statuses: Vec<String> = scores
        .statuses
        .iter()
        .map(|(k, v)| format!("{v} {k}"))
        .collect();
    ui.label(format!(
        "{}; {:.2} µs per pixel{}",
        statuses.join(", "),
        scores.us_per_pixel,
        if s.undefined > 0 {
            format!("; {} pixel(s) without a value (hatched)", s.undefined)
        } else {
            String::new()
        }
    ));
    if k == 4 {
        ui.weak(format!("second viewing: {}", map.second_viewing));
    }
    // The scale: 0 to the 95th percentile (values above saturate), so one outlier does not
    // darken the whole map.
    let scale = if s.p95.is_finite() && s.p95 > 0.0 {
        s.p95
    } else {
        s.max.max(0.0)
    };
    let (w, h) = (cube.width, cube.height);
    let texture_key = (map.key.clone(), k);
    let fresh = state
        .texture
        .as_ref()
        .is_some_and(|(mk, mm, _)| (mk, *mm) == (&texture_key.0, texture_key.1));
    if !fresh {
        let mut pixels = Vec::with_capacity(w * h);
        for (i, v) in values.iter().enumerate() {
            let [r, g, b] = map_colour(*v, scale, i % w, i / w);
            pixels.push(Color32::from_rgb(r, g, b));
        }
        let image = egui::ColorImage::new([w, h], pixels);
        let handle = ui
            .ctx()
            .load_texture("error map", image, egui::TextureOptions::NEAREST);
        state.texture = Some((texture_key.0.clone(), k, handle));
    }
    let (_, _, texture) = state.texture.as_ref().expect("made above");
    let avail = ui.available_width().max(100.0);
    let zoom = (avail / w as f32).min(360.0 / h as f32).max(0.05);
    let size = Vec2::new(w as f32 * zoom, h as f32 * zoom);
    let (rect, response) = ui.allocate_exact_size(size, Sense::hover());
    ui.painter().image(
        texture.id(),
        rect,
        egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
        Color32::WHITE,
    );
    if let Some(pos) = response.hover_pos() {
        let x = (((pos.x - rect.min.x) / zoom) as usize).min(w - 1);
        let y = (((pos.y - rect.min.y) / zoom) as usize).min(h - 1);
        let v = values[y * w + x];
        response.on_hover_text(if v.is_finite() {
            format!("pixel ({x}, {y}): {label} {v:.5}{unit}")
        } else {
            format!("pixel ({x}, {y}): no value (its truth is not finite, or the metric is undefined there)")
        });
    }
    colour_bar(ui, avail.min(size.x.max(240.0)), scale, label);
    histogram(ui, values, scale, label);
}

/// The colour scale under the map: viridis from 0 to `scale`, with labelled ends and middle.
fn colour_bar(ui: &mut egui::Ui, width: f32, scale: f64, label: &str) {
    let (rect, _) = ui.allocate_exact_size(Vec2::new(width, 14.0), Sense::hover());
    let steps = 64;
    for i in 0..steps {
        let t = (i as f64 + 0.5) / steps as f64;
        let [r, g, b] = map_colour((t * scale) as f32, scale, 0, 0);
        let x0 = rect.min.x + rect.width() * i as f32 / steps as f32;
        let x1 = rect.min.x + rect.width() * (i + 1) as f32 / steps as f32;
        ui.painter().rect_filled(
            egui::Rect::from_min_max(egui::pos2(x0, rect.min.y), egui::pos2(x1, rect.max.y)),
            0.0,
            Color32::from_rgb(r, g, b),
        );
    }
    ui.horizontal(|ui| {
        ui.set_width(width);
        ui.label("0");
        ui.add_space((width / 2.0 - 40.0).max(0.0));
        ui.label(format!("{:.3}", scale / 2.0));
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            ui.label(format!("≥ {scale:.3}"));
        });
    });
    ui.weak(format!(
        "{label}: 0 to the 95th percentile; brighter is worse; hatched: no value"
    ));
}

/// A histogram of the finite values, from 0 to the largest.
fn histogram(ui: &mut egui::Ui, values: &[f32], scale: f64, label: &str) {
    let max = values
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(f64::from(*v)));
    let top = if max > 0.0 { max } else { scale.max(1e-12) };
    let width = top / BINS as f64;
    let mut counts = [0usize; BINS];
    for v in values.iter().filter(|v| v.is_finite()) {
        let b = ((f64::from(*v) / width) as usize).min(BINS - 1);
        counts[b] += 1;
    }
    let bars: Vec<Bar> = counts
        .iter()
        .enumerate()
        .map(|(i, n)| Bar::new((i as f64 + 0.5) * width, *n as f64).width(width * 0.95))
        .collect();
    let chart = BarChart::new("pixels", bars).color(Color32::from_rgb(90, 140, 200));
    Plot::new("error_map_histogram")
        .height(150.0)
        .x_axis_label(label.to_string())
        .y_axis_label("pixels")
        .allow_scroll(false)
        .allow_drag(false)
        .allow_zoom(false)
        .show(ui, |p| p.bar_chart(chart));
}
