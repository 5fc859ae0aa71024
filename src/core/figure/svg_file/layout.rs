//! Where a figure's parts go in the image: the shown ranges, the plot area and the margins
//! around it, and the mapping from data to pixels (the rules are in the parent module's doc).

use super::ticks::{log_ticks, nice_ticks, tick_label, Ticks};
use crate::core::figure::data::{Figure, Series, SeriesKind};

/// Pixel coordinates are clamped to this distance from the origin before clipping.
const FAR_PX: f64 = 1e9;
/// Data values are clamped to ±this so that a span `hi − lo` stays finite.
const MAX_VALUE: f64 = f64::MAX / 4.0;
/// Fraction of the data's span added on each side of a range taken from the data.
const MARGIN_FRACTION: f64 = 0.05;

pub(super) const TITLE_SIZE: f64 = 16.0;
pub(super) const LABEL_SIZE: f64 = 13.0;
pub(super) const TICK_SIZE: f64 = 11.0;
pub(super) const LEGEND_SIZE: f64 = 12.0;
/// An average glyph of a sans-serif font is about this fraction of the font size wide; used to
/// make room for tick labels and legend names without measuring text.
const GLYPH_WIDTH: f64 = 0.6;
/// The legend truncates longer names with "…".
const LEGEND_MAX_CHARS: usize = 40;

/// A shown range, `lo < hi`, both finite with a finite span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Range {
    pub(super) lo: f64,
    pub(super) hi: f64,
}

impl Range {
    pub(super) fn span(self) -> f64 {
        self.hi - self.lo
    }

    /// The shown range of an axis (the rules of the `figure_svg` module doc).
    fn resolve(explicit: Option<(f64, f64)>, data: Option<(f64, f64)>) -> Range {
        let clamp = |v: f64| v.clamp(-MAX_VALUE, MAX_VALUE);
        let (lo, hi) = match (explicit, data) {
            (Some((a, b)), _) if a.is_finite() && b.is_finite() => {
                (clamp(a.min(b)), clamp(a.max(b)))
            }
            (_, Some((a, b))) => {
                let (a, b) = (clamp(a), clamp(b));
                let pad = (b - a) * MARGIN_FRACTION;
                (a - pad, b + pad)
            }
            _ => (0.0, 1.0),
        };
        // A span too small for ticks and pixels to tell its ends apart counts as zero width.
        let scale = lo.abs().max(hi.abs());
        if hi - lo <= scale * 1e-9 {
            let mid = lo / 2.0 + hi / 2.0;
            let half = if scale > 1e-290 { scale * 0.1 } else { 0.5 };
            return Range {
                lo: mid - half,
                hi: mid + half,
            };
        }
        Range { lo, hi }
    }

    /// This range widened about its centre to `span`, if that stays finite.
    fn widened_to(self, span: f64) -> Range {
        let mid = self.lo / 2.0 + self.hi / 2.0;
        let (lo, hi) = (mid - span / 2.0, mid + span / 2.0);
        if span > self.span() && (hi - lo).is_finite() {
            Range { lo, hi }
        } else {
            self
        }
    }
}

/// The bounds (min, max) of the finite values, if any.
#[derive(Debug, Clone, Copy, Default)]
struct Bounds(Option<(f64, f64)>);

impl Bounds {
    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.0 = Some(match self.0 {
                Some((lo, hi)) => (lo.min(v), hi.max(v)),
                None => (v, v),
            });
        }
    }
}

/// The bounds of the finite data in x and y: points count where both coordinates are finite, a
/// band sample where all three values are, a horizontal line in y only, a vertical one in x only.
fn data_bounds(series: &[Series]) -> (Bounds, Bounds) {
    let (mut bx, mut by) = (Bounds::default(), Bounds::default());
    for s in series {
        match &s.kind {
            SeriesKind::Line { points, .. }
            | SeriesKind::Points { points, .. }
            | SeriesKind::Polygon { points, .. }
            | SeriesKind::Labels { points, .. } => {
                for p in points.iter().filter(|p| finite(**p)) {
                    bx.add(p[0]);
                    by.add(p[1]);
                }
            }
            SeriesKind::Band {
                x, lower, upper, ..
            } => {
                for ((&x, &l), &u) in x.iter().zip(lower).zip(upper) {
                    if x.is_finite() && l.is_finite() && u.is_finite() {
                        bx.add(x);
                        by.add(l);
                        by.add(u);
                    }
                }
            }
            SeriesKind::HLine { y, .. } => by.add(*y),
            SeriesKind::VLine { x, .. } => bx.add(*x),
        }
    }
    (bx, by)
}

pub(super) fn finite(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

/// A rectangle in image pixels (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rect {
    pub(super) left: f64,
    pub(super) top: f64,
    pub(super) width: f64,
    pub(super) height: f64,
}

impl Rect {
    pub(super) fn right(self) -> f64 {
        self.left + self.width
    }
    pub(super) fn bottom(self) -> f64 {
        self.top + self.height
    }
    pub(super) fn grown(self, by: f64) -> Rect {
        Rect {
            left: self.left - by,
            top: self.top - by,
            width: self.width + 2.0 * by,
            height: self.height + 2.0 * by,
        }
    }
    pub(super) fn contains(self, p: [f64; 2]) -> bool {
        (self.left..=self.right()).contains(&p[0]) && (self.top..=self.bottom()).contains(&p[1])
    }
}

/// Data → image pixels: the formula of the `figure_svg` module doc.
#[derive(Debug, Clone, Copy)]
pub(super) struct Mapping {
    pub(super) x: Range,
    pub(super) y: Range,
    pub(super) plot: Rect,
}

impl Mapping {
    pub(super) fn px(&self, p: [f64; 2]) -> [f64; 2] {
        let u = (p[0] - self.x.lo) / self.x.span();
        let v = (p[1] - self.y.lo) / self.y.span();
        [
            (self.plot.left + u * self.plot.width).clamp(-FAR_PX, FAR_PX),
            (self.plot.bottom() - v * self.plot.height).clamp(-FAR_PX, FAR_PX),
        ]
    }
}

/// Where everything goes: the mapping, the ticks, and the legend's column.
pub(super) struct Layout {
    pub(super) width: f64,
    pub(super) height: f64,
    pub(super) map: Mapping,
    pub(super) x_ticks: Ticks,
    pub(super) y_ticks: Ticks,
    pub(super) legend_left: f64,
}

fn text_width(chars: usize, size: f64) -> f64 {
    chars as f64 * size * GLYPH_WIDTH
}

pub(super) fn layout(figure: &Figure, width: f64, height: f64) -> Layout {
    let (bx, by) = data_bounds(&figure.series);
    let base_x = Range::resolve(figure.x_range, bx.0);
    let base_y = Range::resolve(figure.y_range, by.0);
    let legend_chars = legend_entries(figure)
        .map(|s| legend_name(&s.name).chars().count())
        .chain(figure.notes.iter().map(|n| legend_name(n).chars().count()))
        .max();
    let right = match legend_chars {
        Some(n) => (16.0 + 30.0 + text_width(n, LEGEND_SIZE) + 12.0).min(0.4 * width),
        None => 20.0,
    };
    let top = if figure.title.is_empty() { 16.0 } else { 44.0 };
    let bottom = 8.0 + 16.0 + if figure.x_label.is_empty() { 8.0 } else { 30.0 };
    let label_room = if figure.y_label.is_empty() {
        10.0
    } else {
        34.0
    };

    // The left margin depends on the y tick labels, which depend (through `equal_aspect`) on the
    // plot's width: two rounds settle it.
    let mut left = label_room + 40.0;
    let round = |left: f64| {
        let plot = Rect {
            left,
            top,
            width: (width - left - right).max(1.0),
            height: (height - top - bottom).max(1.0),
        };
        let (mut x, mut y) = (base_x, base_y);
        if figure.equal_aspect {
            let (sx, sy) = (plot.width / x.span(), plot.height / y.span());
            if sx > sy {
                x = x.widened_to(plot.width / sy);
            } else {
                y = y.widened_to(plot.height / sx);
            }
        }
        let y_count = ((plot.height / 45.0) as usize).max(2);
        let y_ticks = if figure.y_log10 {
            log_ticks(y.lo, y.hi, y_count)
        } else {
            nice_ticks(y.lo, y.hi, y_count)
        };
        let widest = y_ticks
            .values
            .iter()
            .map(|&v| tick_label(v, y_ticks.step, figure.y_log10).chars().count())
            .max()
            .unwrap_or(1);
        let needed = label_room + text_width(widest, TICK_SIZE) + 12.0;
        (Mapping { x, y, plot }, y_ticks, needed)
    };
    for _ in 0..2 {
        left = round(left).2;
    }
    let (map, y_ticks, _) = round(left);
    let x_count = ((map.plot.width / 90.0) as usize).max(2);
    let x_ticks = if figure.x_log10 {
        log_ticks(map.x.lo, map.x.hi, x_count)
    } else {
        nice_ticks(map.x.lo, map.x.hi, x_count)
    };
    Layout {
        width,
        height,
        map,
        x_ticks,
        y_ticks,
        legend_left: map.plot.right() + 16.0,
    }
}

pub(super) fn legend_entries(figure: &Figure) -> impl Iterator<Item = &Series> {
    figure.series.iter().filter(|s| s.in_legend)
}

pub(super) fn legend_name(name: &str) -> String {
    if name.chars().count() > LEGEND_MAX_CHARS {
        let mut short: String = name.chars().take(LEGEND_MAX_CHARS - 1).collect();
        short.push('…');
        short
    } else {
        name.to_string()
    }
}
