//! The CIE 1931 xy chromaticity diagram: the spectral locus and the purple line, the gamut of the
//! response set, the white, the pick (and A), and the cloud of a region, with the targets the
//! current constraint does not reach marked.
//!
//! Chromaticity: x = X/(X+Y+Z), y = Y/(X+Y+Z). The locus is that of each monochromatic light
//! (x̄, ȳ, z̄ at one wavelength, 380–780 nm at 5 nm), with the wavelengths of
//! [`LOCUS_MARKS_NM`] marked and written beside it. The response set's gamut is the polygon of
//! its channels' primaries: the xy of the colour whose target is the unit vector e_c, taken to XYZ
//! by the space's stated mapping M⁺; targets with every channel ≥ 0 lie inside it (for linear
//! sRGB, the sRGB triangle). A target is marked *unreachable* when the solver proved it
//! (status infeasible: no spectrum under the constraint has that colour) and *not reached* when
//! it stalled or hit the step cap without a proof either way.

use crate::app::state::command::Command;
use crate::app::state::session::{Selection, Session};
use crate::core::figure::data::{Figure, Marker, Series};
use crate::core::solve::cycle::Status;
use crate::core::spectra::builtin::cie1931_xyz;
use crate::core::spectra::colorimetry::Xyz;
use egui_plot::{Legend, Plot};

/// The most region pixels drawn (an even subsample of larger regions).
pub const CLOUD_POINTS: usize = 4000;

fn xy(xyz: Xyz) -> Option<[f64; 2]> {
    let s = xyz.0.iter().sum::<f64>();
    (s.is_finite() && s > 0.0).then(|| [xyz.0[0] / s, xyz.0[1] / s])
}

const REACHED: [u8; 3] = [200, 200, 200];
const UNREACHABLE: [u8; 3] = [255, 70, 70];
const NOT_REACHED: [u8; 3] = [255, 170, 60];

/// Which marker group a status belongs to.
fn group(status: Option<Status>) -> Option<usize> {
    match status? {
        Status::Converged => Some(0),
        Status::Infeasible => Some(1),
        Status::Stalled | Status::StepCap | Status::Diverged => Some(2),
    }
}

/// The xy of each monochromatic light on the CIE table's grid, with its wavelength, read once:
/// the figure is built every frame the view is shown.
fn spectral_locus() -> &'static [(f64, [f64; 2])] {
    static LOCUS: std::sync::OnceLock<Vec<(f64, [f64; 2])>> = std::sync::OnceLock::new();
    LOCUS.get_or_init(|| {
        let cmf = cie1931_xyz();
        (0..cmf.wavelengths_nm.len())
            .filter_map(|i| {
                let p = xy(Xyz([
                    cmf.columns[0][i],
                    cmf.columns[1][i],
                    cmf.columns[2][i],
                ]))?;
                Some((cmf.wavelengths_nm[i], p))
            })
            .collect()
    })
}

/// The wavelengths marked along the locus (nm): dense where the locus turns, sparse where it
/// crowds (below 460 nm and beyond 620 nm the wavelengths bunch at the corners).
pub const LOCUS_MARKS_NM: [f64; 13] = [
    460.0, 470.0, 480.0, 490.0, 500.0, 510.0, 520.0, 540.0, 560.0, 580.0, 600.0, 620.0, 700.0,
];

/// How far outside the locus a wavelength's text sits, in xy units, along the direction from the
/// equal-energy white (1/3, 1/3), which points away from the inside everywhere on the locus.
const MARK_OFFSET: f64 = 0.035;

/// The marked points of the locus, and where their texts go.
fn locus_marks() -> (Vec<[f64; 2]>, Vec<[f64; 2]>, Vec<String>) {
    let (mut ticks, mut at, mut texts) = (Vec::new(), Vec::new(), Vec::new());
    for nm in LOCUS_MARKS_NM {
        let Some(&(_, p)) = spectral_locus()
            .iter()
            .find(|(w, _)| (*w - nm).abs() < 1e-9)
        else {
            continue;
        };
        let d = [p[0] - 1.0 / 3.0, p[1] - 1.0 / 3.0];
        let len = d[0].hypot(d[1]).max(1e-12);
        ticks.push(p);
        at.push([
            p[0] + MARK_OFFSET * d[0] / len,
            p[1] + MARK_OFFSET * d[1] / len,
        ]);
        texts.push(format!("{nm:.0}"));
    }
    (ticks, at, texts)
}

/// The diagram as a figure (drawn, and saved by "💾 plot").
pub fn figure(session: &Session) -> Figure {
    let mut fig = Figure::new("CIE 1931 xy chromaticity", "x", "y")
        .x_range(0.0, 0.8)
        .y_range(0.0, 0.9)
        .equal_aspect();
    let locus: Vec<[f64; 2]> = spectral_locus().iter().map(|(_, p)| *p).collect();
    if let (Some(first), Some(last)) = (locus.first(), locus.last()) {
        fig = fig.with(Series::line("purple line", [170, 120, 200], vec![*last, *first]).dashed());
    }
    fig = fig.with(Series::line("spectral locus (380–780 nm)", [235, 235, 235], locus).width(2.0));
    let (ticks, at, texts) = locus_marks();
    fig = fig
        .with(
            Series::points("wavelengths (nm)", [235, 235, 235], ticks)
                .marker(Marker::Circle, 2.5)
                .hidden_from_legend(),
        )
        .with(Series::labels("wavelength marks", [200, 200, 200], at, texts).hidden_from_legend());
    let Ok(setup) = &session.setup else {
        return fig;
    };
    let space = &setup.space;
    let n = space.channels();
    let primaries: Vec<[f64; 2]> = (0..n)
        .filter_map(|c| {
            let mut e = vec![0.0; n];
            e[c] = 1.0;
            xy(space.xyz_of(&e))
        })
        .collect();
    if primaries.len() >= 3 {
        fig = fig.with(
            Series::polygon(
                format!("gamut of {} (every channel ≥ 0)", setup.settings.response),
                [110, 170, 255],
                primaries,
            )
            .fill(0.12),
        );
    }
    if let Some(w) = xy(space.white) {
        fig =
            fig.with(Series::points("white", [255, 255, 255], vec![w]).marker(Marker::Square, 4.0));
    }
    // The region's cloud, by outcome.
    if let (Selection::Region(_), Some(r)) = (session.selection, &session.region) {
        let rect = r.rect;
        let area = rect.area();
        let every = area.div_ceil(CLOUD_POINTS).max(1);
        let mut groups: [Vec<[f64; 2]>; 3] = Default::default();
        for k in (0..area).step_by(every) {
            let (x, y) = (rect.x + k % rect.width, rect.y + k / rect.width);
            let (Some(pixel), Some(g)) = (session.image.pixel(x, y), group(r.outcomes[k].status))
            else {
                continue;
            };
            if let Some(p) = xy(space.xyz_of(&space.target_from_linear_srgb(pixel).0)) {
                groups[g].push(p);
            }
        }
        let [reached, unreachable, not_reached] = groups;
        let label = |what: &str, n: usize| format!("region: {what} ({n})");
        if !reached.is_empty() {
            fig = fig.with(
                Series::points(label("reached", reached.len()), REACHED, reached)
                    .marker(Marker::Circle, 1.5),
            );
        }
        if !not_reached.is_empty() {
            fig = fig.with(
                Series::points(
                    label("not reached", not_reached.len()),
                    NOT_REACHED,
                    not_reached,
                )
                .marker(Marker::Square, 2.5),
            );
        }
        if !unreachable.is_empty() {
            fig = fig.with(
                Series::points(
                    label("unreachable under the constraint", unreachable.len()),
                    UNREACHABLE,
                    unreachable,
                )
                .marker(Marker::Cross, 4.0),
            );
        }
    }
    if let Some(a) = &session.pinned {
        if let Some(p) = xy(a.target_xyz) {
            fig =
                fig.with(Series::points("A", [255, 220, 90], vec![p]).marker(Marker::Square, 5.0));
        }
    }
    if let (Selection::Pixel { x, y }, Some(live)) = (session.selection, &session.live) {
        let s = &live.state;
        if let Some(p) = xy(space.xyz_of(&s.target.0)) {
            let (name, colour, marker) = match group(s.status) {
                Some(1) => (
                    format!("pick ({x}, {y}): unreachable"),
                    UNREACHABLE,
                    Marker::Cross,
                ),
                Some(2) => (
                    format!("pick ({x}, {y}): not reached"),
                    NOT_REACHED,
                    Marker::Square,
                ),
                _ => (format!("pick ({x}, {y})"), [120, 230, 140], Marker::Circle),
            };
            if let Some(q) = s.nearest.as_ref().and_then(|n| xy(space.xyz_of(&n.colour))) {
                fig = fig.with(
                    Series::line("nearest reachable colour", NOT_REACHED, vec![p, q]).dashed(),
                );
                fig = fig.with(
                    Series::points("nearest reachable", NOT_REACHED, vec![q])
                        .marker(Marker::Circle, 4.0)
                        .hidden_from_legend(),
                );
            }
            fig = fig.with(Series::points(name, colour, vec![p]).marker(marker, 6.0));
        }
    }
    fig
}

/// The view.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    let fig = figure(session);
    ui.horizontal(|ui| {
        ui.strong("Chromaticity (CIE 1931 xy)");
        crate::app::views::figure_plot::export_menu(ui, &fig, out);
    });
    ui.weak("Pick a pixel or drag a region on the image; red crosses are targets no spectrum under the current constraint reaches.");
    Plot::new("chromaticity")
        .legend(Legend::default().follow_insertion_order(true))
        .data_aspect(1.0)
        .include_x(0.0)
        .include_x(0.8)
        .include_y(0.0)
        .include_y(0.9)
        // egui_plot's x tick labels need 60 px between them by default, more than a step of 0.1
        // gets in a side panel, so the axis would show only its 0: these are short ("0.3").
        .custom_x_axes(vec![egui_plot::AxisHints::new_x()
            .label("x")
            .label_spacing(24.0..=40.0)])
        .y_axis_label("y")
        .label_formatter(|pos| {
            let (name, p) = match pos {
                egui_plot::HoverPosition::NearDataPoint {
                    plot_name,
                    position,
                    ..
                } => (format!("{plot_name}\n"), position),
                egui_plot::HoverPosition::Elsewhere { position } => (String::new(), position),
            };
            Some(format!("{name}x {:.4}, y {:.4}", p.x, p.y))
        })
        .show(ui, |plot| crate::app::views::figure_plot::draw(plot, &fig));
}
