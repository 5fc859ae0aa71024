//! The legend's swatches: the little picture of each series beside its name.

use super::{cross_data, hex, label, r, rule, sane};
use crate::core::figure::data::{Marker, Series, SeriesKind};
use svg::node::element::{Circle, Group, Path as SvgPath, Rectangle};

/// The little picture beside a legend name, in the 24 × 12 px box at `(x, y)`.
pub(super) fn swatch(series: &Series, x: f64, y: f64) -> Group {
    let colour = hex(series.colour);
    let (w, h) = (24.0, 12.0);
    let mid = y + h / 2.0;
    let g = Group::new();
    match &series.kind {
        SeriesKind::Line { width, dashed, .. } => {
            let line = rule([x, mid], [x + w, mid], &colour, *dashed)
                .set("stroke-width", sane(*width, 0.5, 6.0, 1.5));
            g.add(line)
        }
        SeriesKind::HLine { dashed, .. } | SeriesKind::VLine { dashed, .. } => {
            g.add(rule([x, mid], [x + w, mid], &colour, *dashed))
        }
        SeriesKind::Labels { .. } => {
            g.add(label(x + w / 2.0, mid + 4.0, 10.0, "middle", "abc").set("fill", colour))
        }
        SeriesKind::Points { marker, radius, .. } => {
            let radius = f64::from(sane(*radius, 1.0, 5.0, 3.0));
            let c = [x + w / 2.0, mid];
            match marker {
                Marker::Circle => g.add(
                    Circle::new()
                        .set("cx", r(c[0]))
                        .set("cy", r(c[1]))
                        .set("r", radius)
                        .set("fill", colour),
                ),
                Marker::Ring => g.add(
                    Circle::new()
                        .set("cx", r(c[0]))
                        .set("cy", r(c[1]))
                        .set("r", radius)
                        .set("fill", "white")
                        .set("stroke", colour)
                        .set("stroke-width", 1.5),
                ),
                Marker::Square => g.add(
                    Rectangle::new()
                        .set("x", r(c[0] - radius))
                        .set("y", r(c[1] - radius))
                        .set("width", 2.0 * radius)
                        .set("height", 2.0 * radius)
                        .set("fill", colour),
                ),
                Marker::Cross => g.add(
                    SvgPath::new()
                        .set("d", cross_data(c, radius))
                        .set("stroke", colour)
                        .set("stroke-width", 1.5),
                ),
            }
        }
        SeriesKind::Band { opacity, .. } => g.add(
            Rectangle::new()
                .set("x", r(x))
                .set("y", r(y))
                .set("width", w)
                .set("height", h)
                .set("fill", colour)
                .set("fill-opacity", sane(*opacity, 0.0, 1.0, 0.25).max(0.15)),
        ),
        SeriesKind::Polygon { fill_opacity, .. } => g.add(
            Rectangle::new()
                .set("x", r(x))
                .set("y", r(y))
                .set("width", w)
                .set("height", h)
                .set("fill", colour.clone())
                .set("fill-opacity", sane(*fill_opacity, 0.0, 1.0, 0.0))
                .set("stroke", colour)
                .set("stroke-width", 1.5),
        ),
    }
}
