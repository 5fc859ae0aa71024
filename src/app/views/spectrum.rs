//! The spectrum view: the reconstruction of the pick (live Sᵢ and the last correction k·Base_c),
//! or the region's mean with its spread; the true spectrum where the scene has one; the response
//! curves on request; values on hover. Below: target and achieved colour as swatches and numbers.

use crate::app::state::command::Command;
use crate::app::state::session::{Selection, Session, Spread};
use crate::app::views::figure_plot::rgb;
use crate::core::figure::data::{Figure, Series};
use crate::core::image::scene::truth_in_mode;
use crate::core::metamers::envelope::EnvelopeStatus;
use crate::core::spectra::space::Mode;
use egui::Color32;

/// Colours of the plotted series.
pub use crate::app::views::palette::RECONSTRUCTION as SPECTRUM;
use crate::app::views::palette::TRUTH;
const CORRECTION: Color32 = Color32::from_rgb(255, 160, 40);
const CHANNELS: [Color32; 4] = [
    Color32::from_rgb(235, 80, 80),
    Color32::from_rgb(80, 200, 80),
    Color32::from_rgb(90, 140, 255),
    Color32::from_rgb(200, 120, 255),
];

/// The colour of channel `c` in plots.
pub fn channel_colour(c: usize) -> Color32 {
    CHANNELS[c % CHANNELS.len()]
}

/// A region's truth is averaged over at most this many of its pixels, taken evenly (the view
/// is drawn every frame; the label says when it is a sample).
pub const TRUTH_SAMPLE: usize = 16_384;

/// A truth to draw: its legend name, its values, and for a region the min and max per wavelength.
type TruthCurve = (String, Vec<f64>, Option<(Vec<f64>, Vec<f64>)>);

/// The truth of a spectral image at the selection, in the current mode: a pixel's spectrum, or a
/// region's mean with its min–max, each per wavelength.
fn cube_truth(session: &Session) -> Option<TruthCurve> {
    use crate::core::image::cube_truth::CubeTruth;
    let cube = session.cube.as_ref()?;
    let setup = session.setup.as_ref().ok()?;
    let mode = Mode::parse(&setup.settings.mode).ok()?;
    let truth = CubeTruth::new(cube.clone(), &setup.settings.grid).ok()?;
    match session.selection {
        Selection::Pixel { x, y } if x < cube.width && y < cube.height => {
            let i = y * cube.width + x;
            let values = truth.spectrum_in_mode(i, &mode).ok()?;
            Some((format!("truth: pixel ({x}, {y})"), values, None))
        }
        Selection::Region(r) => {
            let r = r.clipped(cube.width, cube.height)?;
            let step = (r.area() / TRUTH_SAMPLE).max(1);
            let l = setup.settings.grid.len();
            let (mut sum, mut lo, mut hi) = (
                vec![0.0; l],
                vec![f64::INFINITY; l],
                vec![f64::NEG_INFINITY; l],
            );
            let mut n = 0usize;
            for k in (0..r.area()).step_by(step) {
                let (x, y) = (r.x + k % r.width, r.y + k / r.width);
                let i = y * cube.width + x;
                if !truth.is_finite(i) {
                    continue;
                }
                let s = truth.spectrum_in_mode(i, &mode).ok()?;
                for j in 0..l {
                    sum[j] += s[j];
                    lo[j] = lo[j].min(s[j]);
                    hi[j] = hi[j].max(s[j]);
                }
                n += 1;
            }
            if n == 0 {
                return None;
            }
            let mean = sum.iter().map(|v| v / n as f64).collect();
            let name = if step > 1 {
                format!("truth: region mean (a sample of {n} pixels)")
            } else {
                format!("truth: region mean ({n} pixels)")
            };
            Some((name, mean, Some((lo, hi))))
        }
        _ => None,
    }
}

/// The true spectrum of the selection in the current mode, if the scene knows it.
fn truth(session: &Session) -> Option<(String, Vec<f64>)> {
    let scene = session.scene.as_ref()?;
    let setup = session.setup.as_ref().ok()?;
    let patch = match session.selection {
        Selection::Pixel { x, y } => scene.patch_at(x, y)?,
        // Only when one patch covers the whole region.
        Selection::Region(r) => scene.patch_covering(r)?,
        Selection::None => return None,
    };
    let mode = Mode::parse(&setup.settings.mode).ok()?;
    let values = truth_in_mode(patch, &mode, &setup.settings.grid).ok()?;
    Some((format!("truth: {}", patch.name), values))
}

/// The envelope's shading.
const ENVELOPE: Color32 = Color32::from_rgb(120, 170, 255);

/// How high an envelope is drawn when it would dwarf the spectrum: unbounded sides, and bounds
/// beyond [`ENVELOPE_CLIP`] × the curves' peak, are drawn to that height (the caption says so).
pub const ENVELOPE_CLIP: f64 = 3.0;

/// Envelope bounds within this fraction of the spectrum's scale (its peak, or 1 for a black
/// pick, whose spectrum is 0) are 0 to the linear programmes' accuracy: drawn as 0, so a black
/// pick shows no band of round-off as if it were an envelope. (Under box:0,1 a black pick's
/// programmes end up to 1.2e-8 from 0, `metamer envelope --rgb 0,0,0 --mode reflectance:d65
/// --constraint box:0,1`, where any true metamer of black would reach the box's 1; a millionth
/// of the scale is also below what a plot can show.)
pub const ENVELOPE_ZERO: f64 = 1e-6;

/// The size below which an envelope bound of the pick is drawn as 0 ([`ENVELOPE_ZERO`]).
fn envelope_zero(session: &Session) -> f64 {
    let peak = session.live.as_ref().map_or(0.0, |l| {
        l.state.values.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
    });
    ENVELOPE_ZERO * if peak > 0.0 { peak } else { 1.0 }
}

/// Whether every bound of the envelope is 0 to rounding: S = 0 is the only spectrum.
fn envelope_is_zero(session: &Session, e: &crate::core::metamers::envelope::Envelope) -> bool {
    let zero = envelope_zero(session);
    !e.lower.is_empty()
        && e.lower
            .iter()
            .chain(&e.upper)
            .all(|v| v.is_some_and(|v| v.abs() <= zero))
}

/// The spectrum plot as a figure: what is drawn and what "💾 plot" saves. Also returns whether the
/// envelope had to be clipped to keep the curves readable.
pub fn figure(session: &Session) -> Option<(Figure, bool)> {
    let view = &session.saved.view;
    let setup = session.setup.as_ref().ok()?;
    let wl = setup.settings.grid.wavelengths_nm();
    let pts = |v: &[f64]| -> Vec<[f64; 2]> { wl.iter().zip(v).map(|(x, y)| [*x, *y]).collect() };
    let mut fig = Figure::new(
        "Spectrum",
        "wavelength (nm)",
        if setup.settings.mode == "emission" {
            "spectral power"
        } else {
            "reflectance"
        },
    );
    let mut curves: Vec<Series> = Vec::new();
    let mut peak: f64 = 0.0;
    let peak_of = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
    if let Some((name, v)) = truth(session).filter(|_| view.show_truth) {
        peak = peak.max(peak_of(&v));
        curves.push(Series::line(name, rgb(TRUTH), pts(&v)).width(2.0).dashed());
    }
    if let Some((name, v, spread)) = cube_truth(session).filter(|_| view.show_truth) {
        peak = peak.max(peak_of(&v));
        if let Some((lo, hi)) = spread {
            peak = peak.max(peak_of(&hi));
            curves.push(
                Series::band("truth: region min–max", rgb(TRUTH), wl.clone(), lo, hi).fill(0.12),
            );
        }
        curves.push(Series::line(name, rgb(TRUTH), pts(&v)).width(2.0).dashed());
    }
    let live = session.live.as_ref().map(|l| &l.state);
    if let (Selection::Region(_), Some(r)) = (session.selection, session.region.as_ref()) {
        let (lo, hi): (Vec<f64>, Vec<f64>) = match view.spread {
            Spread::MinMax => (r.min.clone(), r.max.clone()),
            Spread::Sigma => (
                r.mean.iter().zip(&r.std).map(|(m, s)| m - s).collect(),
                r.mean.iter().zip(&r.std).map(|(m, s)| m + s).collect(),
            ),
        };
        peak = peak.max(peak_of(&hi));
        let name = match view.spread {
            Spread::MinMax => "region min–max",
            Spread::Sigma => "region ±σ",
        };
        curves.push(Series::band(name, [200, 200, 255], wl.clone(), lo, hi).fill(0.2));
        curves.push(Series::line("region mean", rgb(SPECTRUM), pts(&r.mean)).width(2.5));
    }
    if let Some(l) = live {
        peak = peak.max(peak_of(&l.values));
        curves.push(
            Series::line(
                match crate::app::views::convergence::finished_by(l.finish) {
                    None => format!("S after step {}", l.steps()),
                    Some(method) => {
                        format!("S by {method} (the cycle stopped at step {})", l.steps())
                    }
                },
                rgb(SPECTRUM),
                pts(&l.values),
            )
            .width(2.5),
        );
        if let (true, Some((c, k))) = (view.show_correction, l.correction) {
            let b = &setup.system.basis.values[c];
            let corr: Vec<f64> = b.iter().map(|v| k * v).collect();
            curves.push(
                Series::line(
                    format!("last correction k·Base_{}", setup.system.basis.labels[c]),
                    rgb(CORRECTION),
                    pts(&corr),
                )
                .dashed(),
            );
        }
    }
    if view.show_response {
        let eff = &setup.space.effective;
        let most = eff.values.iter().flatten().cloned().fold(0.0, f64::max);
        let scale = if most > 0.0 {
            peak.max(1e-12) / most
        } else {
            1.0
        };
        for (c, v) in eff.values.iter().enumerate() {
            let scaled: Vec<f64> = v.iter().map(|x| x * scale).collect();
            curves.push(
                Series::line(
                    format!("response {} (scaled)", eff.labels[c]),
                    rgb(channel_colour(c).gamma_multiply(0.6)),
                    pts(&scaled),
                )
                .width(1.0),
            );
        }
    }
    // The envelope goes first, behind everything.
    let mut clipped = false;
    if let (true, Selection::Pixel { .. }, Some(e)) = (
        view.show_envelope,
        session.selection,
        session.envelope.shown.as_ref(),
    ) {
        if !e.lower.is_empty() {
            let widest = e
                .lower
                .iter()
                .zip(&e.upper)
                .filter_map(|(l, u)| Some(u.as_ref()?.abs().max(l.as_ref()?.abs())))
                .fold(0.0, f64::max);
            let unbounded = e.lower.iter().chain(&e.upper).any(Option::is_none);
            let limit = if unbounded || widest > 10.0 * ENVELOPE_CLIP * peak.max(1e-300) {
                ENVELOPE_CLIP * peak.max(1e-12)
            } else {
                f64::INFINITY
            };
            // Round-off around 0 is 0; an unbounded side is drawn to the limit; finite bounds
            // beyond it are held there.
            let zero = envelope_zero(session);
            let snapped = |v: &Option<f64>| v.map(|v| if v.abs() <= zero { 0.0 } else { v });
            let held = |v: &Option<f64>, side: f64| {
                snapped(v)
                    .unwrap_or(side * f64::INFINITY)
                    .clamp(-limit, limit)
            };
            clipped = limit.is_finite()
                && e.lower
                    .iter()
                    .chain(&e.upper)
                    .any(|v| snapped(v).is_none_or(|v| v.abs() > limit));
            let lower: Vec<f64> = e.lower.iter().map(|v| held(v, -1.0)).collect();
            let upper: Vec<f64> = e.upper.iter().map(|v| held(v, 1.0)).collect();
            let name = match e.window_nm {
                Some(w) => format!("metamer envelope ({w} nm means)"),
                None => "metamer envelope".to_string(),
            };
            fig = fig.with(
                Series::band(name, rgb(ENVELOPE), e.wavelengths_nm.clone(), lower, upper).fill(0.3),
            );
        }
    }
    for c in curves {
        fig = fig.with(c);
    }
    Some((fig, clipped))
}

/// The envelope's line under the plot: how long it took and what it says, or why there is none.
pub fn envelope_caption(session: &Session, clipped: bool) -> Option<(String, Color32)> {
    let view = &session.saved.view;
    if !view.show_envelope || !matches!(session.selection, Selection::Pixel { .. }) {
        return None;
    }
    let state = &session.envelope;
    let warn = Color32::from_rgb(255, 170, 120);
    if let Some(job) = &state.job {
        return Some((
            format!(
                "metamer envelope: computing… {:.0} %",
                100.0 * job.progress()
            ),
            Color32::GRAY,
        ));
    }
    if let Some(why) = &state.error {
        return Some((format!("metamer envelope: {why}"), warn));
    }
    let e = state.shown.as_ref()?;
    let specs = session
        .setup
        .as_ref()
        .map(|s| s.system.constraint.specs().join(" "))
        .unwrap_or_default();
    let time = format!("{:.1} ms", e.elapsed.as_secs_f64() * 1e3);
    if e.status == EnvelopeStatus::Infeasible {
        return Some((
            format!("metamer envelope: infeasible: no spectrum under {specs} has this colour (no bounds; {time})"),
            Color32::from_rgb(255, 120, 120),
        ));
    }
    let n = e.wavelengths_nm.len();
    let mut text = format!(
        "metamer envelope under {specs}: {} linear programmes in {time}",
        2 * n
    );
    if e.status == EnvelopeStatus::Unbounded {
        // Each side said as it is: with no constraint the band is open below zero too.
        let above = e.upper.iter().filter(|v| v.is_none()).count();
        let below = e.lower.iter().filter(|v| v.is_none()).count();
        text += &match (above, below) {
            (a, 0) => format!(" · unbounded above at {a} of {n} wavelengths"),
            (0, b) => format!(" · unbounded below at {b} of {n} wavelengths"),
            (a, b) => format!(" · unbounded above at {a} and below at {b} of {n} wavelengths"),
        };
    }
    if clipped {
        text += &format!(" · drawn up to {ENVELOPE_CLIP}× the spectrum's peak");
    }
    if envelope_is_zero(session, e) {
        text += &format!(
            " · every bound is 0 to rounding (within {ENVELOPE_ZERO:.0e} of the scale): S = 0 is the only spectrum with this colour"
        );
        return Some((text, Color32::GRAY));
    }

    let at_limits = e.at_region_limits();
    if e.window_nm.is_none() && at_limits * 10 >= n * 7 {
        text += &format!(
            "\nUnder these constraints {at_limits} of {n} single samples can take any value the constraint allows: \
             a narrow spike carries one sample anywhere at little cost in colour. Widen the window to bound means over bands."
        );
        return Some((text, warn));
    }
    Some((text, Color32::GRAY))
}

/// The spectrum plot and the colour swatches.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    let built = figure(session);
    let view = &mut session.saved.view;
    ui.horizontal_wrapped(|ui| {
        ui.strong("Spectrum");
        ui.checkbox(&mut view.show_truth, "truth")
            .on_hover_text("The true spectrum of the picked patch (built-in scene only)");
        ui.checkbox(&mut view.show_correction, "last correction")
            .on_hover_text("k·Base_c: what the last step added before the constraint");
        ui.checkbox(&mut view.show_response, "response curves")
            .on_hover_text("The response curves, scaled to the plot's height");
        if matches!(session.selection, Selection::Region(_)) {
            ui.separator();
            ui.radio_value(&mut view.spread, Spread::MinMax, "min–max")
                .on_hover_text("Shade from the lowest to the highest value per wavelength");
            ui.radio_value(&mut view.spread, Spread::Sigma, "±σ")
                .on_hover_text("Shade one standard deviation either side of the mean");
        } else {
            ui.separator();
            ui.checkbox(&mut view.show_envelope, "envelope")
                .on_hover_text(
                "The metamer envelope: the lowest and highest value each wavelength takes over \
                 every spectrum with the pick's colour under the constraints (exact: two linear \
                 programmes per wavelength)",
            );
            ui.add_enabled(
                view.show_envelope,
                egui::DragValue::new(&mut view.envelope_window_nm)
                    .range(0.0..=400.0)
                    .speed(1.0)
                    .suffix(" nm"),
            )
            .on_hover_text(
                "Window: bound the mean over this many nm around each wavelength instead of \
                 single samples (0: single samples). Under a box alone single samples say \
                 little; means over 20–60 nm say what the colour pins down.",
            );
        }
        // The answer is known once the run ends, or earlier, solved at once in the background.
        let finished = session.answer.is_some()
            || session
                .live
                .as_ref()
                .is_some_and(|l| l.state.status.is_some());
        if ui
            .add_enabled(finished, egui::Button::new("📌 Pin as A"))
            .on_hover_text(
                "Keep this pick's spectrum and settings as A; the A/B view compares it with \
                 whatever you pick or set next (B)",
            )
            .clicked()
        {
            out.push(Command::PinA);
        }
        if let Some((fig, _)) = &built {
            crate::app::views::figure_plot::export_menu(ui, fig, out);
        }
    });
    let Some((fig, clipped)) = built else {
        ui.colored_label(
            Color32::LIGHT_RED,
            "No spectrum: the settings have an error (see the status bar).",
        );
        return;
    };
    let caption = envelope_caption(session, clipped);
    let lines = caption
        .as_ref()
        .map_or(0.0, |(t, _)| t.lines().count() as f32 + 0.3);
    let row = ui.text_style_height(&egui::TextStyle::Body);
    let swatch_h = 3.2 * row + lines * row;
    let plot_h = (ui.available_height() - swatch_h).max(120.0);
    crate::app::views::figure_plot::spectra_plot("spectrum", &fig, 5)
        .height(plot_h)
        .show(ui, |plot| crate::app::views::figure_plot::draw(plot, &fig));
    if let Some((text, colour)) = caption {
        ui.colored_label(colour, text);
    }
    swatches_ui(ui, session);
}

/// An sRGB display colour of a linear-sRGB value, clipped.
pub fn display_colour(rgb: [f64; 3]) -> Color32 {
    display_swatch(rgb).0
}

/// The one display rule of every swatch, the image's
/// ([`crate::core::image::linear::display_srgb8_marked`]), and whether the screen cannot show
/// the colour as it is.
pub fn display_swatch(rgb: [f64; 3]) -> (Color32, bool) {
    let (e, outside) = crate::core::image::linear::display_srgb8_marked(rgb);
    (Color32::from_rgb(e[0], e[1], e[2]), outside)
}

/// What a marked swatch's hover says.
pub const OUT_OF_GAMUT: &str = "⚠ outside what the screen shows (sRGB): drawn as the image draws it, \
                                scaled down whole if too bright, negatives clipped; the numbers are exact";

/// A colour swatch of `size` points with a grey outline and its explanation on hover.
pub fn swatch_sized(ui: &mut egui::Ui, colour: Color32, size: egui::Vec2, tip: &str) {
    swatch_marked(ui, (colour, false), size, tip);
}

/// [`swatch_sized`] for a colour from [`display_swatch`]: one the screen cannot show carries a
/// visible mark (a white-on-black corner triangle with "!") and says so on hover.
pub fn swatch_marked(
    ui: &mut egui::Ui,
    (colour, outside): (Color32, bool),
    size: egui::Vec2,
    tip: &str,
) {
    let (rect, resp) = ui.allocate_exact_size(size, egui::Sense::hover());
    ui.painter().rect_filled(rect, 3.0, colour);
    ui.painter().rect_stroke(
        rect,
        3.0,
        egui::Stroke::new(1.0, Color32::GRAY),
        egui::StrokeKind::Inside,
    );
    if outside {
        let c = rect.right_top();
        let s = rect.height().min(rect.width()) * 0.55;
        ui.painter().add(egui::Shape::convex_polygon(
            vec![c, c + egui::vec2(0.0, s), c + egui::vec2(-s, 0.0)],
            Color32::BLACK,
            egui::Stroke::new(1.0, Color32::WHITE),
        ));
        ui.painter().text(
            c + egui::vec2(-s * 0.32, s * 0.3),
            egui::Align2::CENTER_CENTER,
            "!",
            egui::FontId::proportional(s * 0.6),
            Color32::WHITE,
        );
        resp.on_hover_text(format!("{tip}\n{OUT_OF_GAMUT}"));
    } else {
        resp.on_hover_text(tip);
    }
}

fn numbers(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.5}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn swatch(ui: &mut egui::Ui, colour: (Color32, bool), tip: &str) {
    swatch_marked(ui, colour, egui::vec2(36.0, 24.0), tip);
}

fn swatches_ui(ui: &mut egui::Ui, session: &Session) {
    let Ok(setup) = &session.setup else { return };
    let space = &setup.space;
    let (target, achieved) = match (session.selection, &session.live, &session.region) {
        (Selection::Pixel { .. }, Some(l), _) => {
            (l.state.target.0.clone(), space.achieved(&l.state.values).0)
        }
        // The region's mean colour and the colour of its mean spectrum.
        (Selection::Region(_), _, Some(r)) => (r.mean_target.clone(), space.achieved(&r.mean).0),
        _ => {
            ui.weak("Pick a pixel (click) or a region (drag) on the image.");
            return;
        }
    };
    let de = (space.channels() == 3).then(|| space.delta_e(&target, &achieved));
    // A region's swatches are means, and say so (its ΔE is between the two means).
    let region = matches!(session.selection, Selection::Region(_));
    let (t_name, a_name, de_name) = if region {
        (
            "mean target  ",
            "mean spectrum's colour",
            "ΔE₀₀ of the means",
        )
    } else {
        ("target  ", "achieved", "ΔE₀₀")
    };
    ui.horizontal(|ui| {
        let show = |c: &[f64]| {
            if space.channels() == 3 {
                display_swatch(space.linear_srgb_of(c).0)
            } else {
                (Color32::GRAY, false)
            }
        };
        swatch(
            ui,
            show(&target),
            if region {
                "The region's mean target colour, as sRGB"
            } else {
                "The target colour, as sRGB"
            },
        );
        ui.vertical(|ui| {
            ui.label(format!("{t_name} {}", numbers(&target)));
            ui.label(format!("{a_name} {}", numbers(&achieved)));
        });
        swatch(
            ui,
            show(&achieved),
            if region {
                "The colour of the region's mean spectrum, as sRGB"
            } else {
                "The colour of the reconstructed spectrum, as sRGB"
            },
        );
        if let Some(de) = de {
            ui.label(format!("{de_name} {de:.4}")).on_hover_text(
                "CIEDE2000 between target and achieved (CIELAB relative to the mode's white); \
                 for a region, between its mean target and the colour of its mean spectrum",
            );
        }
    });
    if let (Selection::Pixel { .. }, Some(n)) = (
        session.selection,
        session.live.as_ref().and_then(|l| l.state.nearest.as_ref()),
    ) {
        ui.horizontal(|ui| {
            let colour = if space.channels() == 3 {
                display_swatch(space.linear_srgb_of(&n.colour).0)
            } else {
                (Color32::GRAY, false)
            };
            swatch(ui, colour, "The reachable colour nearest the target");
            ui.label(format!(
                "unreachable under this constraint: nearest reachable {} (distance ≥ {:.3e})",
                numbers(&n.colour),
                n.distance_lower_bound
            ));
        });
    }
}
