//! The error-against-time plot of `metamer report`, as SVG: x is the median time per colour, y an
//! error (ΔE00 mean or RMSE mean), both on log scales, one curve per method through its ladder.
//!
//! Written by hand rather than with a plotting crate: an SVG of lines, circles and `<text>` needs no
//! font files or system libraries (the plotting crates measure text with a font backend), and the
//! file stays readable. Each point carries its numbers as `data-*` attributes, the same values as
//! the CSV row it comes from, so the three outputs can be checked against each other.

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

/// Distinct colours for up to 12 methods (then they repeat).
const PALETTE: [&str; 12] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf", "#000000", "#aec7e8",
];

const W: f64 = 1000.0;
const H: f64 = 600.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 290.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 60.0;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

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

/// The plot of `axis` against time for the entries of `test_set`, one curve per method.
pub fn svg(entries: &[Entry], test_set: &str, axis: ErrorAxis, title: &str) -> String {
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
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let x_of = |v: f64| LEFT + (v.max(1e-300).log10() - xa as f64) / (xb - xa) as f64 * pw;
    let y_of = |v: f64| TOP + ph - (v.max(FLOOR).log10() - ya as f64) / (yb - ya) as f64 * ph;

    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
        LEFT + pw / 2.0,
        escape(title)
    );
    // Grid and decade labels.
    for d in xa..=xb {
        let x = x_of(10f64.powi(d));
        s.push_str(&format!(
            "<line x1=\"{x:.1}\" y1=\"{TOP}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/>\n\
             <text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">1e{d}</text>\n",
            TOP + ph,
            TOP + ph + 18.0
        ));
    }
    for d in ya..=yb {
        let y = y_of(10f64.powi(d));
        s.push_str(&format!(
            "<line x1=\"{LEFT}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/>\n\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">1e{d}</text>\n",
            LEFT + pw,
            LEFT - 6.0,
            y + 4.0
        ));
    }
    s.push_str(&format!(
        "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"#333\"/>\n\
         <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">median time per colour (s, log scale)</text>\n\
         <text transform=\"translate(20 {:.1}) rotate(-90)\" text-anchor=\"middle\">{} (log scale)</text>\n",
        LEFT + pw / 2.0,
        H - 15.0,
        TOP + ph / 2.0,
        axis.label()
    ));
    // One curve per method through its tolerance rungs, in ladder order; its step-budget rungs
    // (the error after a fixed number of steps) on a dashed line of squares of their own, since a
    // run stopped short also decides whether its target is reachable and so costs more.
    for (k, m) in methods.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let pts: Vec<&&Entry> = rows.iter().filter(|e| e.method == *m).collect();
        for budget in [false, true] {
            let path: Vec<String> = pts
                .iter()
                .filter(|e| e.budget == budget)
                .map(|e| {
                    format!(
                        "{:.1},{:.1}",
                        x_of(e.time_per_colour_median_s),
                        y_of(axis.of(e).unwrap_or(0.0))
                    )
                })
                .collect();
            if path.len() > 1 {
                let dash = if budget {
                    " stroke-dasharray=\"4 3\""
                } else {
                    ""
                };
                s.push_str(&format!(
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"{dash}/>\n",
                    path.join(" ")
                ));
            }
        }
        for e in &pts {
            let v = axis.of(e).unwrap_or(0.0);
            let fill = if v < FLOOR { "white" } else { colour };
            let (cx, cy) = (x_of(e.time_per_colour_median_s), y_of(v));
            let data = format!(
                "fill=\"{fill}\" stroke=\"{colour}\" data-method=\"{}\" data-settings=\"{}\" \
                 data-time=\"{:e}\" data-error=\"{v:e}\"",
                escape(&e.method),
                escape(&e.settings),
                e.time_per_colour_median_s
            );
            let title = format!(
                "<title>{} {}: {v:.3e} at {:.3e} s</title>",
                escape(&e.method),
                escape(&e.settings),
                e.time_per_colour_median_s
            );
            if e.budget {
                s.push_str(&format!(
                    "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"7\" height=\"7\" {data}>{title}</rect>\n",
                    cx - 3.5,
                    cy - 3.5
                ));
            } else {
                s.push_str(&format!(
                    "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"4\" {data}>{title}</circle>\n"
                ));
            }
        }
        // Legend.
        let ly = TOP + 10.0 + 20.0 * k as f64;
        let lx = LEFT + pw + 20.0;
        s.push_str(&format!(
            "<line x1=\"{lx}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{colour}\" stroke-width=\"2\"/>\
             <circle cx=\"{}\" cy=\"{ly}\" r=\"4\" fill=\"{colour}\"/>\
             <text x=\"{}\" y=\"{}\">{}</text>\n",
            lx + 24.0,
            lx + 12.0,
            lx + 32.0,
            ly + 4.0,
            escape(m)
        ));
    }
    let ly = TOP + 20.0 + 20.0 * methods.len() as f64;
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{ly}\" fill=\"#555\">hollow: below {FLOOR:e}</text>\n\
         <text x=\"{}\" y=\"{}\" fill=\"#555\">squares, dashed: fixed step budgets</text>\n\
         <text x=\"{}\" y=\"{}\" fill=\"#555\">circles: tolerances 1e-1 … 1e-8</text>\n</svg>\n",
        LEFT + pw + 20.0,
        LEFT + pw + 20.0,
        ly + 18.0,
        LEFT + pw + 20.0,
        ly + 36.0
    ));
    s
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
        let svg = svg(&e, "s", ErrorAxis::DeltaE, "test");
        assert_eq!(
            svg.matches("<polyline").count(),
            1,
            "only `a` has two points"
        );
        assert_eq!(svg.matches("data-method=").count(), 4);
        assert!(svg.contains("data-time=\"1e-5\" data-error=\"1e-3\""));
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
