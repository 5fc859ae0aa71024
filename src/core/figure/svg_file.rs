//! A [`Figure`] drawn as a self-contained SVG: white background, framed plot area with grid,
//! 1-2-5 ticks labelled on both axes, axis labels, title and a legend to the right of the plot.
//! The legend is one column of up to 40 characters a name, top-aligned with the plot; one with
//! more entries than the plot's height holds runs past its bottom.
//!
//! The document is composed with the `svg` crate, which escapes `&`, `<` and `>` in text and
//! attributes. It does not escape `"` in attributes, so no user text (names, labels, title) is
//! ever put in an attribute: it goes in `<text>` and `<title>` content only. Characters that XML
//! 1.0 forbids (control characters other than tab and newline) become U+FFFD.
//!
//! # Coordinates
//!
//! The image is `width_px` × `height_px`, with its origin at the top left and y pointing down. The
//! plot area is the rectangle `left, top, plot_w, plot_h` (px) left after the margins for the title,
//! tick labels, axis labels and legend. A data point (x, y) in the shown ranges
//! `[x_lo, x_hi] × [y_lo, y_hi]` is drawn at
//!
//! ```text
//! px = left + (x − x_lo) / (x_hi − x_lo) · plot_w
//! py = top + plot_h − (y − y_lo) / (y_hi − y_lo) · plot_h      (y up: a larger y is higher)
//! ```
//!
//! so `x_lo` is the left edge, `x_hi` the right, `y_lo` the bottom and `y_hi` the top.
//!
//! The shown ranges are `Figure::x_range`/`y_range` where those are two finite numbers (swapped
//! if given high to low), else the finite data's bounds widened by 5 % of their span on each side,
//! else 0..1. A range of zero width (or narrower than 1e-9 of its ends' magnitude) is widened
//! about its centre by 10 % of that magnitude each side (±0.5 around 0); values beyond
//! ±f64::MAX/4 are clamped so that the span stays finite. With `equal_aspect`, the axis with more
//! pixels per unit is then widened about its centre until
//! `plot_w / (x_hi − x_lo) = plot_h / (y_hi − y_lo)`.
//!
//! Geometry is clipped to the plot area twice: exactly, by a `clipPath` on the series group, and
//! beforehand in pixels to the plot area grown by a few pixels, so that the file carries only
//! what can be seen and every coordinate in it is of the image's own size. Before that clip, a
//! pixel coordinate farther than 1e9 px from the plot is clamped to 1e9 px.
//!
//! | file | what it holds |
//! |------|---------------|
//! | `svg_file.rs` | the document: grid, ticks, series (lines, points, bands, polygons, rules, text labels), legend |
//! | `svg_file/layout.rs` | margins, ranges and the data-to-pixel mapping |
//! | `svg_file/ticks.rs` | 1-2-5 and decade ticks, and their labels |
//! | `svg_file/clip.rs` | segments and rings clipped to the plot area |
//! | `svg_file/swatch.rs` | the legend's little picture of each series |
//! | `svg_file/tests.rs` | the writer's tests (the document parsed back with the `svg` crate) |

mod clip;
mod layout;
mod swatch;
mod ticks;

pub use ticks::{nice_ticks, Ticks};

use clip::{clip_ring, clip_segment};
use layout::{
    finite, layout, legend_entries, legend_name, Mapping, Rect, LABEL_SIZE, LEGEND_SIZE, TICK_SIZE,
    TITLE_SIZE,
};
use swatch::swatch;
use ticks::tick_label;

use crate::core::error::Result;
use crate::core::figure::data::{Figure, Marker, PointNote, Series, SeriesKind};
use crate::core::partial_file::write_bytes;
use std::path::Path;
use svg::node::element::path::Data;
use svg::node::element::{
    Circle, ClipPath, Definitions, Element, Group, Line as SvgLine, Path as SvgPath, Rectangle,
    Text, Title,
};
use svg::{Document, Node};

/// The width of [`write_svg`]'s image, px.
pub const DEFAULT_WIDTH_PX: u32 = 900;
/// The height of [`write_svg`]'s image, px.
pub const DEFAULT_HEIGHT_PX: u32 = 560;

/// The id of the plot area's `clipPath`.
const CLIP_ID: &str = "plot-area";

/// `s` with the characters XML 1.0 forbids replaced by U+FFFD.
fn xml_text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '\t' | '\n' | '\r' => c,
            '\u{0}'..='\u{1f}' | '\u{fffe}' | '\u{ffff}' => '\u{fffd}',
            _ => c,
        })
        .collect()
}

/// A pixel coordinate to 0.01 px (what the file shows).
fn r(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

fn rf(v: f64) -> f32 {
    r(v) as f32
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// `v` if it is finite and in `lo..=hi`, else `default`.
fn sane(v: f32, lo: f32, hi: f32, default: f32) -> f32 {
    if v.is_finite() {
        v.clamp(lo, hi)
    } else {
        default
    }
}

fn label(x: f64, y: f64, size: f64, anchor: &str, content: &str) -> Text {
    Text::new(xml_text(content))
        .set("x", r(x))
        .set("y", r(y))
        .set("font-size", size)
        .set("text-anchor", anchor)
}

/// Path data of the polyline through `pixels` clipped to `rect`: one subpath for each piece
/// that is inside (`None` breaks the line).
fn polyline_data(pixels: impl Iterator<Item = Option<[f64; 2]>>, rect: Rect) -> Data {
    let mut data = Data::new();
    let mut prev: Option<[f64; 2]> = None;
    // The last point drawn, while the next segment can continue from it.
    let mut pen: Option<[f64; 2]> = None;
    for p in pixels {
        let (Some(a), Some(b)) = (prev, p) else {
            prev = p;
            pen = None;
            continue;
        };
        prev = p;
        match clip_segment(a, b, rect) {
            Some((a2, b2)) => {
                if pen != Some(a2) {
                    data = data.move_to((rf(a2[0]), rf(a2[1])));
                }
                data = data.line_to((rf(b2[0]), rf(b2[1])));
                pen = (b2 == b).then_some(b);
            }
            None => pen = None,
        }
    }
    data
}

/// Path data of closed rings clipped to `rect`, one subpath each.
fn rings_data(rings: Vec<Vec<[f64; 2]>>, rect: Rect) -> Data {
    let mut data = Data::new();
    for ring in rings {
        let ring = clip_ring(ring, rect);
        if ring.len() < 3 {
            continue;
        }
        data = data.move_to((rf(ring[0][0]), rf(ring[0][1])));
        for p in &ring[1..] {
            data = data.line_to((rf(p[0]), rf(p[1])));
        }
        data = data.close();
    }
    data
}

const DASH: &str = "6 4";

fn series_svg(series: &Series, map: &Mapping) -> Option<Group> {
    let colour = hex(series.colour);
    let group = Group::new().set("class", "series");
    let plot = map.plot;
    let node = match &series.kind {
        SeriesKind::Line {
            points,
            width,
            dashed,
        } => {
            let width = sane(*width, 0.0, 50.0, 1.5);
            let pixels = points.iter().map(|&p| finite(p).then(|| map.px(p)));
            let data = polyline_data(pixels, plot.grown(4.0 + f64::from(width)));
            if data.is_empty() {
                return None;
            }
            let mut path = SvgPath::new()
                .set("d", data)
                .set("fill", "none")
                .set("stroke", colour)
                .set("stroke-width", width)
                .set("stroke-linejoin", "round")
                .set("stroke-linecap", "round");
            if *dashed {
                path = path.set("stroke-dasharray", DASH);
            }
            group.add(path)
        }
        SeriesKind::Points {
            points,
            radius,
            marker,
        } => {
            let radius = sane(*radius, 0.0, 50.0, 3.0);
            let f = f64::from(radius);
            let visible = plot.grown(f + 2.0);
            let mut group = match marker {
                Marker::Cross => group
                    .set("fill", "none")
                    .set("stroke", colour)
                    .set("stroke-width", 1.5),
                Marker::Circle | Marker::Square => group.set("fill", colour),
                Marker::Ring => group
                    .set("fill", "white")
                    .set("stroke", colour)
                    .set("stroke-width", 1.5),
            };
            let mut any = false;
            for (i, p) in points.iter().enumerate() {
                if !finite(*p) {
                    continue;
                }
                let c = map.px(*p);
                if !visible.contains(c) {
                    continue;
                }
                any = true;
                let mark: Element = match marker {
                    Marker::Circle | Marker::Ring => Circle::new()
                        .set("cx", r(c[0]))
                        .set("cy", r(c[1]))
                        .set("r", radius)
                        .into(),
                    Marker::Square => Rectangle::new()
                        .set("x", r(c[0] - f))
                        .set("y", r(c[1] - f))
                        .set("width", 2.0 * radius)
                        .set("height", 2.0 * radius)
                        .into(),
                    Marker::Cross => SvgPath::new().set("d", cross_data(c, f)).into(),
                };
                group = group.add(match series.notes.get(i) {
                    Some(note) => annotated(mark, note),
                    None => mark,
                });
            }
            if !any {
                return None;
            }
            group
        }
        SeriesKind::Band {
            x,
            lower,
            upper,
            opacity,
        } => {
            // Each run of finite samples is one ring: along the lower curve, back along the upper.
            let mut rings = Vec::new();
            let mut run: Vec<(f64, f64, f64)> = Vec::new();
            let samples = x
                .iter()
                .zip(lower)
                .zip(upper)
                .map(|((&x, &l), &u)| (x, l, u));
            for s in samples.map(Some).chain([None]) {
                match s {
                    Some((x, l, u)) if x.is_finite() && l.is_finite() && u.is_finite() => {
                        run.push((x, l, u))
                    }
                    _ => {
                        if run.len() >= 2 {
                            let ring = run
                                .iter()
                                .map(|&(x, l, _)| map.px([x, l]))
                                .chain(run.iter().rev().map(|&(x, _, u)| map.px([x, u])))
                                .collect();
                            rings.push(ring);
                        }
                        run.clear();
                    }
                }
            }
            let data = rings_data(rings, plot.grown(4.0));
            if data.is_empty() {
                return None;
            }
            group.add(
                SvgPath::new()
                    .set("d", data)
                    .set("fill", colour)
                    .set("fill-opacity", sane(*opacity, 0.0, 1.0, 0.25))
                    .set("stroke", "none"),
            )
        }
        SeriesKind::Polygon {
            points,
            fill_opacity,
        } => {
            let ring = points
                .iter()
                .filter(|p| finite(**p))
                .map(|&p| map.px(p))
                .collect();
            let data = rings_data(vec![ring], plot.grown(4.0));
            if data.is_empty() {
                return None;
            }
            let fill_opacity = sane(*fill_opacity, 0.0, 1.0, 0.0);
            let path = SvgPath::new()
                .set("d", data)
                .set("stroke", colour.clone())
                .set("stroke-width", 1.5)
                .set("stroke-linejoin", "round");
            let path = if fill_opacity > 0.0 {
                path.set("fill", colour).set("fill-opacity", fill_opacity)
            } else {
                path.set("fill", "none")
            };
            group.add(path)
        }
        SeriesKind::HLine { y, dashed } => {
            if !(map.y.lo..=map.y.hi).contains(y) {
                return None;
            }
            let py = r(map.px([map.x.lo, *y])[1]);
            group.add(rule([plot.left, py], [plot.right(), py], &colour, *dashed))
        }
        SeriesKind::VLine { x, dashed } => {
            if !(map.x.lo..=map.x.hi).contains(x) {
                return None;
            }
            let px = r(map.px([*x, map.y.lo])[0]);
            group.add(rule([px, plot.top], [px, plot.bottom()], &colour, *dashed))
        }
        SeriesKind::Labels { points, texts } => {
            let mut g = group;
            let mut any = false;
            for (p, text) in points.iter().zip(texts) {
                let q = map.px(*p);
                if !finite(*p) || !plot.grown(0.0).contains(q) {
                    continue;
                }
                any = true;
                // Centred on the point (the baseline a third of the size below it).
                g = g
                    .add(label(q[0], q[1] + 3.5, 10.0, "middle", text).set("fill", colour.clone()));
            }
            if !any {
                return None;
            }
            g
        }
    };
    Some(node)
}

fn cross_data(c: [f64; 2], f: f64) -> Data {
    Data::new()
        .move_to((rf(c[0] - f), rf(c[1] - f)))
        .line_to((rf(c[0] + f), rf(c[1] + f)))
        .move_to((rf(c[0] - f), rf(c[1] + f)))
        .line_to((rf(c[0] + f), rf(c[1] - f)))
}

fn rule(a: [f64; 2], b: [f64; 2], colour: &str, dashed: bool) -> SvgLine {
    let line = SvgLine::new()
        .set("x1", r(a[0]))
        .set("y1", r(a[1]))
        .set("x2", r(b[0]))
        .set("y2", r(b[1]))
        .set("stroke", colour)
        .set("stroke-width", 1.5);
    if dashed {
        line.set("stroke-dasharray", DASH)
    } else {
        line
    }
}

/// The figure as an SVG document of `width_px` × `height_px` (each at least 1); see the module
/// doc for the layout and the coordinate mapping.
pub fn to_svg(figure: &Figure, width_px: u32, height_px: u32) -> String {
    let (width, height) = (f64::from(width_px.max(1)), f64::from(height_px.max(1)));
    let lay = layout(figure, width, height);
    let map = lay.map;
    let plot = map.plot;
    let frame = || {
        Rectangle::new()
            .set("x", r(plot.left))
            .set("y", r(plot.top))
            .set("width", r(plot.width))
            .set("height", r(plot.height))
    };

    let mut doc = Document::new()
        .set("width", lay.width)
        .set("height", lay.height)
        .set("viewBox", (0, 0, lay.width, lay.height))
        .set("font-family", "sans-serif")
        .add(Title::new(xml_text(&figure.title)))
        .add(
            Rectangle::new()
                .set("class", "background")
                .set("width", lay.width)
                .set("height", lay.height)
                .set("fill", "white"),
        )
        .add(Definitions::new().add(ClipPath::new().set("id", CLIP_ID).add(frame())));

    // Grid lines, tick marks and tick labels.
    let mut grid = Group::new()
        .set("class", "grid")
        .set("stroke", "#e4e4e4")
        .set("stroke-width", 1);
    let mut ticks = Group::new()
        .set("class", "ticks")
        .set("stroke", "black")
        .set("stroke-width", 1);
    let mut tick_labels = Group::new().set("class", "tick-labels").set("fill", "#333");
    for &v in &lay.x_ticks.values {
        let px = r(map.px([v, map.y.lo])[0]);
        grid = grid.add(rule_plain([px, plot.top], [px, plot.bottom()]));
        ticks = ticks.add(rule_plain([px, plot.bottom()], [px, plot.bottom() + 5.0]));
        let text = tick_label(v, lay.x_ticks.step, figure.x_log10);
        tick_labels = tick_labels.add(label(px, plot.bottom() + 18.0, TICK_SIZE, "middle", &text));
    }
    for &v in &lay.y_ticks.values {
        let py = r(map.px([map.x.lo, v])[1]);
        grid = grid.add(rule_plain([plot.left, py], [plot.right(), py]));
        ticks = ticks.add(rule_plain([plot.left - 5.0, py], [plot.left, py]));
        let text = tick_label(v, lay.y_ticks.step, figure.y_log10);
        tick_labels = tick_labels.add(label(plot.left - 8.0, py + 4.0, TICK_SIZE, "end", &text));
    }
    doc = doc.add(grid);

    let mut drawn = Group::new()
        .set("class", "data")
        .set("clip-path", format!("url(#{CLIP_ID})"));
    for s in &figure.series {
        if let Some(g) = series_svg(s, &map) {
            drawn = drawn.add(g);
        }
    }
    doc = doc
        .add(drawn)
        .add(
            frame()
                .set("class", "frame")
                .set("fill", "none")
                .set("stroke", "black")
                .set("stroke-width", 1),
        )
        .add(ticks)
        .add(tick_labels);

    if !figure.title.is_empty() {
        doc = doc.add(
            label(width / 2.0, 28.0, TITLE_SIZE, "middle", &figure.title).set("class", "title"),
        );
    }
    if !figure.x_label.is_empty() {
        let y = plot.bottom() + 44.0;
        doc = doc.add(
            label(
                plot.left + plot.width / 2.0,
                y,
                LABEL_SIZE,
                "middle",
                &figure.x_label,
            )
            .set("class", "x-label"),
        );
    }
    if !figure.y_label.is_empty() {
        let (x, y) = (18.0, r(plot.top + plot.height / 2.0));
        doc = doc.add(
            label(x, y, LABEL_SIZE, "middle", &figure.y_label)
                .set("class", "y-label")
                .set("transform", format!("rotate(-90 {x} {y})")),
        );
    }

    let mut legend = Group::new().set("class", "legend");
    for (i, s) in legend_entries(figure).enumerate() {
        let y = plot.top + 4.0 + 20.0 * i as f64;
        let x = lay.legend_left;
        legend = legend.add(
            Group::new()
                .set("class", "legend-entry")
                .add(swatch(s, x, y))
                .add(label(
                    x + 30.0,
                    y + 10.5,
                    LEGEND_SIZE,
                    "start",
                    &legend_name(&s.name),
                )),
        );
    }
    let entries = legend_entries(figure).count();
    for (i, note) in figure.notes.iter().enumerate() {
        let y = plot.top + 4.0 + 20.0 * (entries + i) as f64 + 16.0;
        legend = legend.add(
            label(lay.legend_left, y, LEGEND_SIZE, "start", &legend_name(note))
                .set("class", "legend-note")
                .set("fill", "#555"),
        );
    }
    doc.add(legend).to_string()
}

/// A marker with its note: each named value as a `data-NAME` attribute (a `"` in a value is
/// written as `'`, since the `svg` crate escapes only `&`, `<` and `>` in attributes), and the
/// title as a `<title>` child, which viewers show as a tooltip.
fn annotated(mut mark: Element, note: &PointNote) -> Element {
    for (name, value) in &note.data {
        mark.assign(format!("data-{name}"), xml_text(value).replace('"', "'"));
    }
    mark.append(Title::new(xml_text(&note.title)));
    mark
}

fn rule_plain(a: [f64; 2], b: [f64; 2]) -> SvgLine {
    SvgLine::new()
        .set("x1", r(a[0]))
        .set("y1", r(a[1]))
        .set("x2", r(b[0]))
        .set("y2", r(b[1]))
}

/// Writes the figure as a [`DEFAULT_WIDTH_PX`] × [`DEFAULT_HEIGHT_PX`] SVG to `path`, through a
/// [`PartialFile`](crate::core::partial_file::PartialFile): on any error there is no file at `path` (nor a temporary beside it).
pub fn write_svg(figure: &Figure, path: &Path) -> Result<()> {
    let text = to_svg(figure, DEFAULT_WIDTH_PX, DEFAULT_HEIGHT_PX);
    write_bytes(path, text.as_bytes())
}

#[cfg(test)]
mod tests;
