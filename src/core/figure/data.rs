//! A plot described as data: axes, ranges and series, with no drawing in it.
//!
//! Each view of the explorer builds a [`Figure`] from the same numbers it hands to egui_plot, so
//! what is exported ([`crate::core::figure::svg_file`]) is what is on screen. The core owns the type so
//! that the command line and the tests can build and export figures without a UI crate.
//!
//! Non-finite values are allowed everywhere and never reach the output: a NaN or infinite point
//! breaks a line, and is skipped by the other kinds (see [`SeriesKind`]).

/// One plot: its axes and the series drawn in it, first to last (later series on top).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The heading above the plot.
    pub title: String,
    /// The label under the x axis.
    pub x_label: String,
    /// The label beside the y axis.
    pub y_label: String,
    /// The x range shown; `None`: from the data, with a small margin.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown (in log10 units when `y_log10`); `None`: from the data, with a small margin.
    pub y_range: Option<(f64, f64)>,
    /// The y values are already log10: the axis is drawn linear in them and the tick labels read
    /// the powers of ten (1e-3, 1e0, …).
    pub y_log10: bool,
    /// The x values are already log10: the axis is drawn linear in them and the tick labels read
    /// the powers of ten (the report's time axis).
    pub x_log10: bool,
    /// The same scale on both axes (the xy chromaticity diagram): one unit of x is as many pixels
    /// as one unit of y, the range of one axis being widened to make it so.
    pub equal_aspect: bool,
    /// What is drawn, in order.
    pub series: Vec<Series>,
    /// Lines of text under the legend, saying what the marks mean.
    pub notes: Vec<String>,
}

/// One named, coloured thing drawn in a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend text.
    pub name: String,
    /// sRGB, 8 bits a channel.
    pub colour: [u8; 3],
    /// The geometry and how it is drawn.
    pub kind: SeriesKind,
    /// Whether the legend lists it.
    pub in_legend: bool,
    /// For a [`SeriesKind::Points`]: what each point is, in the points' order (none, or one per
    /// point). An exported SVG gives each marker its note's values as `data-*` attributes and its
    /// title as a tooltip, so the file can be checked against the numbers it was drawn from.
    pub notes: Vec<PointNote>,
}

/// What one point of a series is: a tooltip and named values.
#[derive(Debug, Clone, PartialEq)]
pub struct PointNote {
    /// The tooltip.
    pub title: String,
    /// Named values, e.g. `("method", "paper")`; names are lowercase ASCII words.
    pub data: Vec<(&'static str, String)>,
}

/// The geometry of a series, in data units (y in log10 units on a `y_log10` figure).
#[derive(Debug, Clone, PartialEq)]
pub enum SeriesKind {
    /// A polyline through the points in order; a non-finite point breaks it into pieces.
    Line {
        /// The vertices, in data units.
        points: Vec<[f64; 2]>,
        /// Stroke width, px.
        width: f32,
        /// Drawn dashed rather than solid.
        dashed: bool,
    },
    /// A marker at each point; non-finite points are skipped.
    Points {
        /// The marker positions, in data units.
        points: Vec<[f64; 2]>,
        /// Marker radius, px.
        radius: f32,
        /// The marker's shape.
        marker: Marker,
    },
    /// The area between two curves sampled at the same `x` (the shorter of the three vectors
    /// sets the length); a sample with any non-finite value breaks the band into pieces.
    Band {
        /// The abscissae.
        x: Vec<f64>,
        /// The lower curve at each `x`.
        lower: Vec<f64>,
        /// The upper curve at each `x`.
        upper: Vec<f64>,
        /// Fill opacity, 0 to 1.
        opacity: f32,
    },
    /// A closed outline through the points, filled at `fill_opacity` (0: outline only);
    /// non-finite points are skipped.
    Polygon {
        /// The vertices, in order.
        points: Vec<[f64; 2]>,
        /// Fill opacity, 0 to 1.
        fill_opacity: f32,
    },
    /// A horizontal line across the whole plot at `y`.
    HLine {
        /// Where, in data units.
        y: f64,
        /// Drawn dashed rather than solid.
        dashed: bool,
    },
    /// A vertical line across the whole plot at `x`.
    VLine {
        /// Where, in data units.
        x: f64,
        /// Drawn dashed rather than solid.
        dashed: bool,
    },
    /// A short text centred on each point (e.g. the wavelengths beside a spectral locus: the
    /// figure places the points where the texts go); pairs with a non-finite point are skipped.
    Labels {
        /// Where each text is anchored, in data units.
        points: Vec<[f64; 2]>,
        /// One text per point (the shorter of the two vectors sets the count).
        texts: Vec<String>,
    },
}

/// The shape drawn at each point of a [`SeriesKind::Points`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A filled disc.
    Circle,
    /// A diagonal cross (×).
    Cross,
    /// A filled square.
    Square,
    /// A hollow disc (white inside), for a point drawn where it would not otherwise show.
    Ring,
}

/// The defaults of the builders, which are egui_plot's look at the explorer's usual sizes.
pub const DEFAULT_LINE_WIDTH: f32 = 1.5;
/// Marker radius of [`Series::points`], px.
pub const DEFAULT_RADIUS: f32 = 3.0;
/// Fill opacity of [`Series::band`].
pub const DEFAULT_BAND_OPACITY: f32 = 0.25;

impl Figure {
    /// An empty figure with ranges from the data, linear axes and free aspect.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Figure {
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_range: None,
            y_range: None,
            y_log10: false,
            x_log10: false,
            equal_aspect: false,
            series: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Shows exactly `lo..hi` on the x axis.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Figure {
        self.x_range = Some((lo, hi));
        self
    }

    /// Shows exactly `lo..hi` on the y axis (log10 units when `y_log10`).
    pub fn y_range(mut self, lo: f64, hi: f64) -> Figure {
        self.y_range = Some((lo, hi));
        self
    }

    /// Marks the y values as already log10.
    pub fn y_log10(mut self) -> Figure {
        self.y_log10 = true;
        self
    }

    /// Marks the x values as already log10.
    pub fn x_log10(mut self) -> Figure {
        self.x_log10 = true;
        self
    }

    /// Adds a line of text under the legend.
    pub fn note(mut self, text: impl Into<String>) -> Figure {
        self.notes.push(text.into());
        self
    }

    /// Gives both axes the same scale.
    pub fn equal_aspect(mut self) -> Figure {
        self.equal_aspect = true;
        self
    }

    /// Adds a series on top of the others.
    pub fn with(mut self, series: Series) -> Figure {
        self.series.push(series);
        self
    }
}

impl Series {
    fn new(name: impl Into<String>, colour: [u8; 3], kind: SeriesKind) -> Series {
        Series {
            name: name.into(),
            colour,
            kind,
            in_legend: true,
            notes: Vec::new(),
        }
    }

    /// Gives each point its note (see [`Series::notes`]).
    pub fn with_notes(mut self, notes: Vec<PointNote>) -> Series {
        self.notes = notes;
        self
    }

    /// A solid line of [`DEFAULT_LINE_WIDTH`].
    pub fn line(name: impl Into<String>, colour: [u8; 3], points: Vec<[f64; 2]>) -> Series {
        let kind = SeriesKind::Line {
            points,
            width: DEFAULT_LINE_WIDTH,
            dashed: false,
        };
        Series::new(name, colour, kind)
    }

    /// Circles of [`DEFAULT_RADIUS`].
    pub fn points(name: impl Into<String>, colour: [u8; 3], points: Vec<[f64; 2]>) -> Series {
        let kind = SeriesKind::Points {
            points,
            radius: DEFAULT_RADIUS,
            marker: Marker::Circle,
        };
        Series::new(name, colour, kind)
    }

    /// The area between `lower` and `upper` at [`DEFAULT_BAND_OPACITY`].
    pub fn band(
        name: impl Into<String>,
        colour: [u8; 3],
        x: Vec<f64>,
        lower: Vec<f64>,
        upper: Vec<f64>,
    ) -> Series {
        let kind = SeriesKind::Band {
            x,
            lower,
            upper,
            opacity: DEFAULT_BAND_OPACITY,
        };
        Series::new(name, colour, kind)
    }

    /// A closed outline, unfilled.
    pub fn polygon(name: impl Into<String>, colour: [u8; 3], points: Vec<[f64; 2]>) -> Series {
        let kind = SeriesKind::Polygon {
            points,
            fill_opacity: 0.0,
        };
        Series::new(name, colour, kind)
    }

    /// A text at each point ([`SeriesKind::Labels`]).
    pub fn labels(
        name: impl Into<String>,
        colour: [u8; 3],
        points: Vec<[f64; 2]>,
        texts: Vec<String>,
    ) -> Series {
        Series::new(name, colour, SeriesKind::Labels { points, texts })
    }

    /// A solid horizontal line at `y`.
    pub fn hline(name: impl Into<String>, colour: [u8; 3], y: f64) -> Series {
        Series::new(name, colour, SeriesKind::HLine { y, dashed: false })
    }

    /// A solid vertical line at `x`.
    pub fn vline(name: impl Into<String>, colour: [u8; 3], x: f64) -> Series {
        Series::new(name, colour, SeriesKind::VLine { x, dashed: false })
    }

    /// Dashes a line, horizontal line or vertical line; no effect on the other kinds.
    pub fn dashed(mut self) -> Series {
        match &mut self.kind {
            SeriesKind::Line { dashed, .. }
            | SeriesKind::HLine { dashed, .. }
            | SeriesKind::VLine { dashed, .. } => *dashed = true,
            _ => {}
        }
        self
    }

    /// Sets a line's stroke width (px); no effect on the other kinds.
    pub fn width(mut self, px: f32) -> Series {
        if let SeriesKind::Line { width, .. } = &mut self.kind {
            *width = px;
        }
        self
    }

    /// Sets the markers of a points series; no effect on the other kinds.
    pub fn marker(mut self, shape: Marker, radius_px: f32) -> Series {
        if let SeriesKind::Points { radius, marker, .. } = &mut self.kind {
            *marker = shape;
            *radius = radius_px;
        }
        self
    }

    /// Sets the fill opacity of a band or polygon; no effect on the other kinds.
    pub fn fill(mut self, alpha: f32) -> Series {
        match &mut self.kind {
            SeriesKind::Band { opacity, .. } => *opacity = alpha,
            SeriesKind::Polygon { fill_opacity, .. } => *fill_opacity = alpha,
            _ => {}
        }
        self
    }

    /// Leaves the series out of the legend.
    pub fn hidden_from_legend(mut self) -> Series {
        self.in_legend = false;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_builders_set_what_they_name_and_only_that() {
        let f = Figure::new("t", "x", "y")
            .x_range(1.0, 2.0)
            .y_log10()
            .with(
                Series::line("a", [1, 2, 3], vec![[0.0, 1.0]])
                    .dashed()
                    .width(3.0),
            )
            .with(
                Series::points("b", [0; 3], vec![])
                    .marker(Marker::Cross, 5.0)
                    .dashed(),
            )
            .with(
                Series::band("c", [0; 3], vec![], vec![], vec![])
                    .fill(0.5)
                    .width(9.0),
            )
            .with(Series::hline("d", [0; 3], 1.0).hidden_from_legend());
        assert_eq!(f.x_range, Some((1.0, 2.0)));
        assert_eq!(f.y_range, None);
        assert!(f.y_log10 && !f.equal_aspect);
        assert_eq!(
            f.series[0].kind,
            SeriesKind::Line {
                points: vec![[0.0, 1.0]],
                width: 3.0,
                dashed: true
            }
        );
        assert_eq!(
            f.series[1].kind,
            SeriesKind::Points {
                points: vec![],
                radius: 5.0,
                marker: Marker::Cross
            }
        );
        assert_eq!(
            f.series[2].kind,
            SeriesKind::Band {
                x: vec![],
                lower: vec![],
                upper: vec![],
                opacity: 0.5
            }
        );
        assert!(f.series[..3].iter().all(|s| s.in_legend));
        assert!(!f.series[3].in_legend);
    }
}
