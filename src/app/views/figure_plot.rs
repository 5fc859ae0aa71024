//! A [`Figure`] drawn with egui_plot, and the menu that exports it.
//!
//! Every plot of the explorer is first described as a core [`Figure`] and then drawn from it
//! here, so what is exported (SVG by `core::figure::svg_file`, PNG by [`crate::app::views::plot_png`]) is exactly the
//! data on screen: there is no second copy of any plot's logic.

use crate::app::state::command::Command;
use crate::core::figure::data::{Figure, Marker, SeriesKind};
use egui::Color32;
use egui_plot::{
    FilledArea, HLine, Legend, Line, LineStyle, MarkerShape, Plot, PlotPoints, PlotUi, Points,
    Polygon, Text, VLine,
};

/// A plot of spectra against wavelength, set up from its figure: the legend in the order the
/// series were added, the figure's axis titles, y = 0 in view, and the wavelength and value on
/// hover (`digits` decimals).
///
/// The legend (top right) gets room of its own so that it lies over empty plot, not over the
/// curves ([`legend_room`]): a short legend, headroom above the data; a long one, space after it.
pub fn spectra_plot(id: &str, fig: &Figure, digits: usize) -> Plot<'static> {
    let mut plot = Plot::new(id)
        .legend(Legend::default().follow_insertion_order(true))
        .x_axis_label(fig.x_label.clone())
        .y_axis_label(fig.y_label.clone())
        .include_y(0.0)
        .label_formatter(move |pos| spectrum_hover(pos, digits));
    match legend_room(fig) {
        Some(Room::Above(y)) => plot = plot.include_y(y),
        Some(Room::After(x)) => plot = plot.include_x(x),
        None => {}
    }
    plot
}

/// Legends up to this many entries get headroom above the data; longer ones, room on the right.
pub const LEGEND_ROOM_AFTER: usize = 4;
/// The fraction of the data's x span added on the right for a long legend.
pub const LEGEND_ROOM: f64 = 0.45;
/// The fraction of the data's y span added on top per entry of a short legend.
pub const LEGEND_ROW: f64 = 0.09;

/// Where a plot's range must reach for its legend to lie over empty plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Room {
    /// Up to this y (a short legend, above the curves).
    Above(f64),
    /// Up to this x (a long legend, beside the curves' end).
    After(f64),
}

/// The room a figure's legend needs, if it has one.
pub fn legend_room(fig: &Figure) -> Option<Room> {
    use crate::core::figure::data::SeriesKind;
    let entries = fig.series.iter().filter(|s| s.in_legend).count();
    if entries == 0 {
        return None;
    }
    let points: Vec<[f64; 2]> = fig
        .series
        .iter()
        .flat_map(|s| match &s.kind {
            SeriesKind::Line { points, .. } | SeriesKind::Points { points, .. } => points.clone(),
            SeriesKind::Band { x, upper, .. } => {
                x.iter().zip(upper).map(|(x, y)| [*x, *y]).collect()
            }
            _ => Vec::new(),
        })
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    let span = |k: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        (hi > lo).then_some((lo, hi))
    };
    if entries <= LEGEND_ROOM_AFTER {
        let (lo, hi) = span(1)?;
        let lo = lo.min(0.0);
        Some(Room::Above(hi + LEGEND_ROW * entries as f64 * (hi - lo)))
    } else {
        let (lo, hi) = span(0)?;
        Some(Room::After(hi + LEGEND_ROOM * (hi - lo)))
    }
}

/// The points that can be drawn: both coordinates finite (a gap in a series is a NaN).
fn finite(points: &[[f64; 2]]) -> PlotPoints<'static> {
    points
        .iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .copied()
        .collect()
}

/// The egui colour of a series.
pub fn colour(rgb: [u8; 3]) -> Color32 {
    Color32::from_rgb(rgb[0], rgb[1], rgb[2])
}

/// The [u8; 3] of an egui colour (for building figures from the views' palettes).
pub fn rgb(c: Color32) -> [u8; 3] {
    [c.r(), c.g(), c.b()]
}

/// Draws every series of `figure` into the plot, in order (later on top).
pub fn draw(plot: &mut PlotUi, figure: &Figure) {
    for s in &figure.series {
        let name = if s.in_legend {
            s.name.clone()
        } else {
            String::new()
        };
        let c = colour(s.colour);
        match &s.kind {
            SeriesKind::Line {
                points,
                width,
                dashed,
            } => {
                // A non-finite point breaks the line: draw each finite run as its own piece.
                for run in points.split(|p| !(p[0].is_finite() && p[1].is_finite())) {
                    if run.is_empty() {
                        continue;
                    }
                    let pts: PlotPoints<'static> = run.iter().copied().collect();
                    let mut line = Line::new(name.clone(), pts).color(c).width(*width);
                    if *dashed {
                        line = line.style(LineStyle::Dashed { length: 6.0 });
                    }
                    plot.line(line);
                }
            }
            SeriesKind::Points {
                points,
                radius,
                marker,
            } => {
                let pts = finite(points);
                let shape = match marker {
                    Marker::Circle | Marker::Ring => MarkerShape::Circle,
                    Marker::Cross => MarkerShape::Cross,
                    Marker::Square => MarkerShape::Square,
                };
                plot.points(
                    Points::new(name, pts)
                        .color(c)
                        .radius(*radius)
                        .shape(shape)
                        .filled(*marker != Marker::Ring),
                );
            }
            SeriesKind::Band {
                x,
                lower,
                upper,
                opacity,
            } => {
                let n = x.len().min(lower.len()).min(upper.len());
                let fill = Color32::from_rgba_unmultiplied(
                    s.colour[0],
                    s.colour[1],
                    s.colour[2],
                    (opacity.clamp(0.0, 1.0) * 255.0) as u8,
                );
                // Pieces between non-finite samples, as in the SVG.
                let finite =
                    |i: usize| x[i].is_finite() && lower[i].is_finite() && upper[i].is_finite();
                let mut i = 0;
                while i < n {
                    if !finite(i) {
                        i += 1;
                        continue;
                    }
                    let start = i;
                    while i < n && finite(i) {
                        i += 1;
                    }
                    plot.add(
                        FilledArea::new(
                            name.clone(),
                            &x[start..i],
                            &lower[start..i],
                            &upper[start..i],
                        )
                        .fill_color(fill),
                    );
                }
            }
            SeriesKind::Polygon {
                points,
                fill_opacity,
            } => {
                let pts = finite(points);
                let fill = Color32::from_rgba_unmultiplied(
                    s.colour[0],
                    s.colour[1],
                    s.colour[2],
                    (fill_opacity.clamp(0.0, 1.0) * 255.0) as u8,
                );
                plot.polygon(
                    Polygon::new(name, pts)
                        .stroke(egui::Stroke::new(1.5, c))
                        .fill_color(fill),
                );
            }
            SeriesKind::HLine { y, dashed } => {
                let mut l = HLine::new(name, *y).color(c);
                if *dashed {
                    l = l.style(LineStyle::Dashed { length: 6.0 });
                }
                plot.hline(l);
            }
            SeriesKind::VLine { x, dashed } => {
                let mut l = VLine::new(name, *x).color(c);
                if *dashed {
                    l = l.style(LineStyle::Dashed { length: 6.0 });
                }
                plot.vline(l);
            }
            SeriesKind::Labels { points, texts } => {
                for (p, text) in points.iter().zip(texts) {
                    if p[0].is_finite() && p[1].is_finite() {
                        let at = egui_plot::PlotPoint::new(p[0], p[1]);
                        let t = egui::RichText::new(text).size(11.0).color(c);
                        plot.text(Text::new(name.clone(), at, t).color(c));
                    }
                }
            }
        }
    }
}

/// A small "💾 plot" menu next to a plot: SVG or PNG of `figure`, through a file dialog.
pub fn export_menu(ui: &mut egui::Ui, figure: &Figure, out: &mut Vec<Command>) {
    ui.menu_button("💾 plot", |ui| {
        if ui
            .button("Save as SVG…")
            .on_hover_text("A vector file of this plot, as shown (white background)")
            .clicked()
        {
            out.push(Command::ExportPlot(Box::new(figure.clone()), "svg"));
            ui.close();
        }
        if ui
            .button("Save as PNG…")
            .on_hover_text("A 1800×1120 picture of this plot (the SVG rasterised)")
            .clicked()
        {
            out.push(Command::ExportPlot(Box::new(figure.clone()), "png"));
            ui.close();
        }
    })
    .response
    .on_hover_text(format!("Save “{}” as SVG or PNG", figure.title));
}

/// The figure as printed on white: series drawn for the dark theme in near-white are darkened so
/// they stay visible (relative luminance above 0.7 maps to grey 60).
pub fn for_print(figure: &Figure) -> Figure {
    let mut f = figure.clone();
    for s in &mut f.series {
        let [r, g, b] = s.colour.map(|v| f64::from(v) / 255.0);
        if 0.2126 * r + 0.7152 * g + 0.0722 * b > 0.7 {
            s.colour = [60, 60, 60];
        }
    }
    f
}

/// The hover text of a plot over wavelength: the series' name near one, then `λ nm: value` with
/// `decimals` places (the spectrum and the Compare plots share it).
pub fn spectrum_hover(pos: &egui_plot::HoverPosition, decimals: usize) -> Option<String> {
    match pos {
        egui_plot::HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => Some(format!(
            "{plot_name}\n{:.0} nm: {:.decimals$}",
            position.x, position.y
        )),
        egui_plot::HoverPosition::Elsewhere { position } => {
            Some(format!("{:.0} nm: {:.decimals$}", position.x, position.y))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::figure::data::Series;

    fn figure_with(entries: usize) -> Figure {
        let mut fig = Figure::new("t", "wavelength (nm)", "value");
        for k in 0..entries {
            let pts = vec![[400.0, 0.0], [700.0, 1.0 + k as f64]];
            fig = fig.with(Series::line(format!("s{k}"), [200, 200, 200], pts));
        }
        fig
    }

    /// A short legend gets headroom above the data, a long one room after it; neither overlaps
    /// the data's own range.
    #[test]
    fn legends_get_room_off_the_data() {
        assert_eq!(legend_room(&figure_with(0)), None);
        match legend_room(&figure_with(3)) {
            Some(Room::Above(y)) => {
                assert!((y - (3.0 + LEGEND_ROW * 3.0 * 3.0)).abs() < 1e-12, "{y}")
            }
            other => panic!("{other:?}"),
        }
        match legend_room(&figure_with(12)) {
            Some(Room::After(x)) => {
                assert!((x - (700.0 + LEGEND_ROOM * 300.0)).abs() < 1e-9, "{x}")
            }
            other => panic!("{other:?}"),
        }
    }
}
