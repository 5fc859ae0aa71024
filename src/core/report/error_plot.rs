//! The error-against-time plot of `metamer report`: x is the median time per colour, y an error
//! (ΔE00 mean or RMSE mean), both on log scales, one curve per method through its ladder. It is a
//! [`Figure`] like every other plot, written by [`crate::core::figure::svg_file`]. Each point
//! carries its numbers as a note (`data-method`, `data-settings`, `data-time`, `data-error` in the
//! SVG, with the same values as the CSV row it comes from), so the outputs can be checked against
//! each other.

use crate::core::figure::data::{Figure, Marker, PointNote, Series};
use crate::core::figure::svg_file::to_svg;
use crate::core::report::method_report::Entry;

/// Which error the y axis shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorAxis {
    /// Mean ΔE00 of the colour.
    DeltaE,
    /// Mean spectral RMSE against the truth.
    Rmse,
}

impl ErrorAxis {
    fn of(self, e: &Entry) -> Option<f64> {
        match self {
            Self::DeltaE => Some(e.de2000_mean),
            Self::Rmse => e.rmse_mean,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::DeltaE => "mean ΔE00 (colour error)",
            Self::Rmse => "mean spectral RMSE against the truth",
        }
    }
}

/// Errors below this are drawn on the floor of the plot (as hollow points): ΔE00 of 1e-10 is
/// rounding, not a difference anyone can see.
pub const FLOOR: f64 = 1e-10;

/// Distinct colours for up to 12 methods (then they repeat); `metamer evaluate`'s plot uses them too.
pub const PALETTE: [[u8; 3]; 12] = [
    [0x1f, 0x77, 0xb4],
    [0xd6, 0x27, 0x28],
    [0x2c, 0xa0, 0x2c],
    [0xff, 0x7f, 0x0e],
    [0x94, 0x67, 0xbd],
    [0x8c, 0x56, 0x4b],
    [0xe3, 0x77, 0xc2],
    [0x7f, 0x7f, 0x7f],
    [0xbc, 0xbd, 0x22],
    [0x17, 0xbe, 0xcf],
    [0x00, 0x00, 0x00],
    [0xae, 0xc7, 0xe8],
];

/// The size of the written SVG, px.
const WIDTH_PX: u32 = 1000;
const HEIGHT_PX: u32 = 600;

/// The decades [10^a, 10^b] that cover the positive values.
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1, 0);
    }
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (a, b.max(a + 1))
}

/// The plot of `axis` against time for the entries of `test_set`, one curve per method, as a
/// figure on log10 axes.
///
/// Per method: its tolerance rungs as circles on a solid line, in ladder order; its step-budget
/// rungs (the error after a fixed number of steps) as squares on a dashed line of their own, since
/// a run stopped short also decides whether its target is reachable and so costs more. A point
/// below [`FLOOR`] is a hollow ring on the floor.
pub fn figure(entries: &[Entry], test_set: &str, axis: ErrorAxis, title: &str) -> Figure {
    let rows: Vec<&Entry> = entries
        .iter()
        .filter(|e| e.test_set == test_set && axis.of(e).is_some())
        .collect();
    let mut methods: Vec<&str> = Vec::new();
    for e in &rows {
        if !methods.contains(&e.method.as_str()) {
            methods.push(&e.method);
        }
    }
    let (xa, xb) = decades(rows.iter().map(|e| e.time_per_colour_median_s));
    let (ya, yb) = decades(rows.iter().map(|e| axis.of(e).unwrap_or(0.0).max(FLOOR)));
    let mut fig = Figure::new(
        title,
        "median time per colour (s, log scale)",
        format!("{} (log scale)", axis.label()),
    )
    .x_log10()
    .y_log10()
    .x_range(f64::from(xa), f64::from(xb))
    .y_range(f64::from(ya), f64::from(yb));
    let at = |e: &Entry| {
        let v = axis.of(e).unwrap_or(0.0);
        [
            e.time_per_colour_median_s.max(1e-300).log10(),
            v.max(FLOOR).log10(),
        ]
    };
    let note = |e: &Entry| {
        let v = axis.of(e).unwrap_or(0.0);
        PointNote {
            title: format!(
                "{} {}: {v:.3e} at {:.3e} s",
                e.method, e.settings, e.time_per_colour_median_s
            ),
            data: vec![
                ("method", e.method.clone()),
                ("settings", e.settings.clone()),
                ("time", format!("{:e}", e.time_per_colour_median_s)),
                ("error", format!("{v:e}")),
            ],
        }
    };
    for (k, m) in methods.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let pts: Vec<&&Entry> = rows.iter().filter(|e| e.method == *m).collect();
        let mut in_legend = false;
        for budget in [false, true] {
            let rung: Vec<&&Entry> = pts.iter().copied().filter(|e| e.budget == budget).collect();
            if rung.len() > 1 {
                let line = Series::line(*m, colour, rung.iter().map(|e| at(e)).collect());
                let line = if budget { line.dashed() } else { line };
                fig = fig.with(if in_legend {
                    line.hidden_from_legend()
                } else {
                    line
                });
                in_legend = true;
            }
            let (marker, radius) = if budget {
                (Marker::Square, 3.5)
            } else {
                (Marker::Circle, 4.0)
            };
            for floor in [false, true] {
                let here: Vec<&&Entry> = rung
                    .iter()
                    .copied()
                    .filter(|e| (axis.of(e).unwrap_or(0.0) < FLOOR) == floor)
                    .collect();
                if here.is_empty() {
                    continue;
                }
                let series = Series::points(*m, colour, here.iter().map(|e| at(e)).collect())
                    .marker(if floor { Marker::Ring } else { marker }, radius)
                    .with_notes(here.iter().map(|e| note(e)).collect());
                // The method's first series names it in the legend.
                let listed = !in_legend;
                in_legend = true;
                fig = fig.with(if listed {
                    series
                } else {
                    series.hidden_from_legend()
                });
            }
        }
    }
    fig.note(format!("hollow: below {FLOOR:e}"))
        .note("squares, dashed: fixed step budgets")
        .note("circles: tolerances 1e-1 … 1e-8")
}

/// [`figure`] as an SVG document.
pub fn svg(entries: &[Entry], test_set: &str, axis: ErrorAxis, title: &str) -> String {
    to_svg(&figure(entries, test_set, axis, title), WIDTH_PX, HEIGHT_PX)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(method: &str, t: f64, de: f64) -> Entry {
        Entry {
            method: method.into(),
            settings: format!("t={t}"),
            test_set: "s".into(),
            n: 1,
            de2000_mean: de,
            de2000_max: de,
            rmse_mean: None,
            rmse_max: None,
            time_per_colour_median_s: t,
            time_per_colour_p95_s: t,
            n_negative: 0,
            n_above_one: 0,
            n_not_converged: 0,
            prepare_s: 0.0,
            budget: false,
        }
    }

    #[test]
    fn one_curve_per_method_and_every_point_carries_its_numbers() {
        let e = vec![
            entry("a", 1e-6, 1.0),
            entry("a", 1e-5, 1e-3),
            entry("b", 3e-7, 0.0),
            entry("c&d", 2e-4, 0.5),
        ];
        let fig = figure(&e, "s", ErrorAxis::DeltaE, "test");
        let lines = fig
            .series
            .iter()
            .filter(|s| matches!(s.kind, crate::core::figure::data::SeriesKind::Line { .. }))
            .count();
        assert_eq!(lines, 1, "only `a` has two points");
        let svg = svg(&e, "s", ErrorAxis::DeltaE, "test");
        assert_eq!(svg.matches("stroke-linejoin").count(), 1, "one line drawn");
        assert_eq!(svg.matches("data-method=").count(), 4);
        // (The writer orders a marker's attributes by name.)
        assert!(svg.contains(
            "data-error=\"1e-3\" data-method=\"a\" data-settings=\"t=0.00001\" data-time=\"1e-5\""
        ));
        assert!(svg.contains("c&amp;d") && !svg.contains("c&d"));
        // A zero error is drawn hollow on the floor, not lost.
        assert!(svg.contains("fill=\"white\" stroke=\"#d62728\""));
        // RMSE without truth: nothing to draw.
        assert_eq!(
            super::svg(&e, "s", ErrorAxis::Rmse, "t")
                .matches("<circle cx")
                .count(),
            0
        );
    }

    #[test]
    fn decades_cover_the_values() {
        assert_eq!(decades([3e-7, 2e-4].into_iter()), (-7, -3));
        assert_eq!(decades([1.0].into_iter()), (0, 1));
        assert_eq!(decades([0.0, f64::NAN].into_iter()), (-1, 0));
    }
}
