//! Unit tests of [`super`] (svg_file).

use super::*;
use std::collections::HashMap;
use svg::node::element::path::Command;
use svg::node::element::tag::Type;
use svg::parser::Event;

/// An element of the parsed output.
#[derive(Debug, Default)]
struct El {
    name: String,
    attrs: HashMap<String, String>,
    /// The raw (still escaped) text directly inside.
    text: String,
    children: Vec<El>,
}

impl El {
    fn attr(&self, name: &str) -> &str {
        self.attrs.get(name).map(String::as_str).unwrap_or("")
    }
    fn num(&self, name: &str) -> f64 {
        self.attr(name)
            .parse()
            .unwrap_or_else(|_| panic!("{name} of {self:?}"))
    }
    fn all<'a>(&'a self, pred: &dyn Fn(&El) -> bool, out: &mut Vec<&'a El>) {
        if pred(self) {
            out.push(self);
        }
        for c in &self.children {
            c.all(pred, out);
        }
    }
    fn find(&self, pred: &dyn Fn(&El) -> bool) -> Vec<&El> {
        let mut out = Vec::new();
        self.all(pred, &mut out);
        out
    }
    fn class(&self, class: &str) -> Vec<&El> {
        self.find(&|e| e.attr("class") == class)
    }
    fn one(&self, class: &str) -> &El {
        let found = self.class(class);
        assert_eq!(found.len(), 1, "one element of class {class}");
        found[0]
    }
}

/// The output parsed back with the `svg` crate: a tree rooted at `<svg>`, tags balanced.
fn parse(text: &str) -> El {
    let mut stack = vec![El::default()];
    for event in svg::read(text).expect("readable") {
        match event {
            Event::Error(e) => panic!("parse error {e:?}"),
            Event::Tag(name, kind, attrs) => {
                let el = || El {
                    name: name.to_string(),
                    attrs: attrs
                        .iter()
                        .map(|(k, v)| (k.clone(), v.to_string()))
                        .collect(),
                    ..El::default()
                };
                match kind {
                    Type::Start => stack.push(el()),
                    Type::Empty => stack.last_mut().unwrap().children.push(el()),
                    Type::End => {
                        let done = stack.pop().unwrap();
                        assert_eq!(done.name, name, "balanced tags");
                        stack.last_mut().unwrap().children.push(done);
                    }
                }
            }
            Event::Text(t) => stack.last_mut().unwrap().text.push_str(t.trim()),
            _ => {}
        }
    }
    assert_eq!(stack.len(), 1, "every tag closed");
    let mut root = stack.pop().unwrap();
    assert_eq!(root.children.len(), 1, "one root element");
    let svg = root.children.pop().unwrap();
    assert_eq!(svg.name, "svg");
    svg
}

/// The subpaths of a path's `d`, as lists of vertices, and whether each is closed.
fn subpaths(d: &str) -> Vec<(Vec<[f64; 2]>, bool)> {
    let data = Data::parse(d).expect("path data");
    let mut out: Vec<(Vec<[f64; 2]>, bool)> = Vec::new();
    for command in data.iter() {
        match command {
            Command::Move(_, p) => {
                out.push((vec![], false));
                let v = out.last_mut().unwrap();
                v.0.extend(p.chunks(2).map(|c| [f64::from(c[0]), f64::from(c[1])]));
            }
            Command::Line(_, p) => {
                let v = out.last_mut().expect("a line after a move");
                v.0.extend(p.chunks(2).map(|c| [f64::from(c[0]), f64::from(c[1])]));
            }
            Command::Close => out.last_mut().unwrap().1 = true,
            other => panic!("unexpected command {other:?}"),
        }
    }
    out
}

fn frame(svg: &El) -> Rect {
    let f = svg.one("frame");
    Rect {
        left: f.num("x"),
        top: f.num("y"),
        width: f.num("width"),
        height: f.num("height"),
    }
}

/// The `d` of every path drawn for the data.
fn data_paths(svg: &El) -> Vec<String> {
    svg.one("data")
        .find(&|e| e.name == "path")
        .iter()
        .map(|e| e.attr("d").to_string())
        .collect()
}

const RED: [u8; 3] = [200, 0, 0];

fn close(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 0.011 && (a[1] - b[1]).abs() < 0.011
}

#[test]
fn a_line_is_drawn_at_the_pixels_of_the_stated_ranges_with_y_up() {
    let data = vec![
        [0.0, -1.0],
        [2.5, 0.0],
        [10.0, 1.0],
        [5.0, 0.5],
        [7.5, -0.25],
    ];
    let fig = Figure::new("t", "x", "y")
        .x_range(0.0, 10.0)
        .y_range(-1.0, 1.0)
        .with(Series::line("l", RED, data.clone()));
    let svg = parse(&to_svg(&fig, 900, 560));
    assert_eq!((svg.num("width"), svg.num("height")), (900.0, 560.0));
    let f = frame(&svg);
    assert!(f.left > 0.0 && f.top > 0.0 && f.right() < 900.0 && f.bottom() < 560.0);
    assert!(
        f.width > 450.0 && f.height > 280.0,
        "the plot fills most of the image: {f:?}"
    );
    let expected: Vec<[f64; 2]> = data
        .iter()
        .map(|p| {
            [
                f.left + (p[0] - 0.0) / 10.0 * f.width,
                f.top + f.height - (p[1] - -1.0) / 2.0 * f.height,
            ]
        })
        .collect();
    let paths = data_paths(&svg);
    assert_eq!(paths.len(), 1);
    let pieces = subpaths(&paths[0]);
    assert_eq!(pieces.len(), 1);
    let got = &pieces[0].0;
    assert_eq!(got.len(), expected.len());
    for (g, e) in got.iter().zip(&expected) {
        assert!(close(*g, *e), "{g:?} vs {e:?}");
    }
    // y up: the highest value is at the top edge, the lowest at the bottom.
    assert!(close(got[2], [f.right(), f.top]) && close(got[0], [f.left, f.bottom()]));
}

#[test]
fn the_clip_path_is_the_frame_and_holds_the_data() {
    let fig = Figure::new("", "", "").with(Series::line("l", RED, vec![[0.0, 0.0], [1.0, 1.0]]));
    let svg = parse(&to_svg(&fig, 900, 560));
    let clip = svg.find(&|e| e.name == "clipPath");
    assert_eq!(clip.len(), 1);
    let rect = &clip[0].children[0];
    let f = frame(&svg);
    let r = [
        rect.num("x"),
        rect.num("y"),
        rect.num("width"),
        rect.num("height"),
    ];
    assert_eq!(r, [f.left, f.top, f.width, f.height]);
    let id = clip[0].attr("id");
    assert_eq!(svg.one("data").attr("clip-path"), format!("url(#{id})"));
    // A range from the data has a margin: the ends are inside the frame, not on it.
    let piece = &subpaths(&data_paths(&svg)[0])[0].0;
    assert!(piece
        .iter()
        .all(|p| p[0] > f.left + 1.0 && p[0] < f.right() - 1.0));
    assert!(piece
        .iter()
        .all(|p| p[1] > f.top + 1.0 && p[1] < f.bottom() - 1.0));
}

#[test]
fn non_finite_points_break_a_line() {
    let nan = f64::NAN;
    let fig = Figure::new("", "", "").with(Series::line(
        "l",
        RED,
        vec![
            [0.0, 0.0],
            [1.0, 1.0],
            [nan, 2.0],
            [2.0, 0.0],
            [3.0, f64::INFINITY],
            [3.0, 1.0],
            [4.0, 0.0],
        ],
    ));
    let svg = parse(&to_svg(&fig, 900, 560));
    let paths = data_paths(&svg);
    assert_eq!(paths.len(), 1);
    let pieces = subpaths(&paths[0]);
    let lens: Vec<usize> = pieces.iter().map(|p| p.0.len()).collect();
    // [0,1] and [3,4] are pieces; the lone [2] between two breaks has no segment to draw.
    assert_eq!(lens, [2, 2]);
}

#[test]
fn a_line_leaving_the_range_is_cut_at_the_frame() {
    let fig = Figure::new("", "", "")
        .x_range(0.0, 1.0)
        .y_range(0.0, 1.0)
        .with(Series::line(
            "l",
            RED,
            vec![[0.5, 0.5], [0.5, 1e300], [0.6, 0.5]],
        ));
    let svg = parse(&to_svg(&fig, 900, 560));
    let f = frame(&svg);
    let pieces = subpaths(&data_paths(&svg)[0]);
    assert_eq!(pieces.len(), 2, "out and back in: two pieces");
    for p in pieces.iter().flat_map(|p| &p.0) {
        assert!(f.grown(60.0).contains(*p), "{p:?} near the frame");
    }
}

#[test]
fn a_band_is_one_closed_path_along_lower_and_back_along_upper() {
    let x: Vec<f64> = (0..7).map(|i| 400.0 + 50.0 * f64::from(i)).collect();
    let lower: Vec<f64> = x.iter().map(|x| (x / 100.0).sin()).collect();
    let upper: Vec<f64> = lower.iter().map(|l| l + 0.5).collect();
    let fig = Figure::new("", "", "").with(Series::band("b", RED, x, lower, upper));
    let svg = parse(&to_svg(&fig, 900, 560));
    let paths = data_paths(&svg);
    assert_eq!(paths.len(), 1);
    let pieces = subpaths(&paths[0]);
    assert_eq!(pieces.len(), 1);
    let (vertices, closed) = &pieces[0];
    assert!(closed);
    assert_eq!(vertices.len(), 2 * 7);
    // Lower forward then upper backward: the first and last vertices share an x, upper above.
    assert!((vertices[0][0] - vertices[13][0]).abs() < 0.01);
    assert!(vertices[13][1] < vertices[0][1]);
    assert!(vertices[..7].windows(2).all(|w| w[1][0] > w[0][0]));
}

#[test]
fn the_legend_lists_exactly_the_series_marked_for_it() {
    let fig = Figure::new("", "", "")
        .with(Series::line("alpha", RED, vec![[0.0, 0.0], [1.0, 1.0]]))
        .with(Series::points("beta", RED, vec![[0.5, 0.5]]).hidden_from_legend())
        .with(Series::hline("gamma", RED, 0.5).dashed())
        .with(Series::band(
            "delta",
            RED,
            vec![0.0, 1.0],
            vec![0.0; 2],
            vec![1.0; 2],
        ));
    let svg = parse(&to_svg(&fig, 900, 560));
    let entries = svg.one("legend").class("legend-entry");
    let names: Vec<&str> = entries
        .iter()
        .flat_map(|e| e.find(&|t| t.name == "text"))
        .map(|t| t.text.as_str())
        .collect();
    assert_eq!(names, ["alpha", "gamma", "delta"]);
    let everywhere = svg.find(&|t| t.name == "text" && t.text == "beta");
    assert!(everywhere.is_empty());
    // All four are drawn, hidden or not.
    assert_eq!(svg.one("data").class("series").len(), 4);
    // No legend at all for a figure without entries.
    let none = Figure::new("", "", "").with(Series::line("x", RED, vec![]).hidden_from_legend());
    assert!(parse(&to_svg(&none, 900, 560))
        .one("legend")
        .children
        .is_empty());
}

#[test]
fn text_is_escaped() {
    let name = "ρ<λ>&Δ \"q\" 'a'\u{1}";
    let fig = Figure::new("T<&>", "λ (nm) <x>", "Δ & ρ").with(Series::line(
        name,
        RED,
        vec![[0.0, 0.0], [1.0, 1.0]],
    ));
    let out = to_svg(&fig, 900, 560);
    let svg = parse(&out);
    assert!(out.contains("ρ&lt;λ&gt;&amp;Δ \"q\" 'a'\u{fffd}"), "{out}");
    for raw in ["T<&>", "<x>", "Δ & ρ", "ρ<λ", "\u{1}"] {
        assert!(!out.contains(raw), "{raw} unescaped");
    }
    assert_eq!(svg.one("title").text, "T&lt;&amp;&gt;");
    assert_eq!(svg.one("x-label").text, "λ (nm) &lt;x&gt;");
    assert_eq!(svg.one("y-label").text, "Δ &amp; ρ");
    let titles = svg.find(&|e| e.name == "title");
    assert_eq!(titles.len(), 1);
    assert_eq!(titles[0].text, "T&lt;&amp;&gt;");
}

fn assert_finite_output(fig: &Figure, w: u32, h: u32) -> El {
    let out = to_svg(fig, w, h);
    let lower = out.to_lowercase();
    assert!(!lower.contains("nan") && !lower.contains("inf"), "{out}");
    let svg = parse(&out);
    svg.one("frame");
    svg
}

#[test]
fn nasty_inputs_still_give_a_valid_svg_without_nan_or_inf() {
    let (nan, inf) = (f64::NAN, f64::INFINITY);
    let nasty_points = vec![[nan, nan], [inf, 0.0], [0.0, -inf], [nan, 1.0]];
    let all_nasty = |fig: Figure| {
        fig.with(Series::line("l", RED, nasty_points.clone()).width(f32::NAN))
            .with(
                Series::points("p", RED, nasty_points.clone())
                    .marker(Marker::Square, f32::INFINITY),
            )
            .with(
                Series::band("b", RED, vec![nan, inf], vec![0.0, nan], vec![inf, 1.0])
                    .fill(f32::NAN),
            )
            .with(Series::polygon("g", RED, nasty_points.clone()).fill(f32::NAN))
            .with(Series::hline("h", RED, nan))
            .with(Series::vline("v", RED, -inf))
    };
    // All data non-finite: an empty frame.
    for fig in [
        Figure::new("", "", ""),
        all_nasty(Figure::new("t", "x", "y")),
        all_nasty(Figure::new("t", "x", "y").y_log10().equal_aspect()),
        all_nasty(
            Figure::new("t", "x", "y")
                .x_range(nan, 1.0)
                .y_range(inf, -inf),
        ),
    ] {
        let svg = assert_finite_output(&fig, 900, 560);
        assert!(svg.one("data").children.is_empty(), "nothing to draw");
        assert!(
            !svg.one("ticks").children.is_empty(),
            "the axes still have ticks"
        );
    }
    // Extreme finite values, degenerate ranges and sizes.
    let big = f64::MAX;
    let unit = vec![[0.0, 0.0], [1.0, 1.0]];
    let extreme = vec![
        [-big, big],
        [big, -big],
        [0.0, f64::MIN_POSITIVE],
        [1e-320, 5e-324],
    ];
    let cases = [
        Figure::new("", "", "").with(Series::line("l", RED, extreme.clone())),
        Figure::new("", "", "")
            .with(Series::points("p", RED, extreme.clone()))
            .equal_aspect(),
        Figure::new("", "", "")
            .with(Series::polygon("g", RED, extreme.clone()).fill(0.5))
            .y_log10(),
        Figure::new("", "", "")
            .x_range(5.0, 5.0)
            .y_range(0.0, 0.0)
            .with(Series::line("l", RED, vec![[5.0, 0.0], [5.0, 0.0]])),
        Figure::new("", "", "")
            .x_range(1.0, 1.0 + 1e-15)
            .y_range(-big, big)
            .equal_aspect()
            .with(Series::line("l", RED, extreme.clone())),
        Figure::new("", "", "").with(Series::points("p", RED, vec![[1e-320, 1e-320]])),
        Figure::new("", "", "")
            .y_log10()
            .with(Series::hline("h", RED, 400.0)),
        // Finite data drawn with non-finite widths, radii and opacities.
        Figure::new("", "", "")
            .with(Series::line("l", RED, unit.clone()).width(f32::NAN))
            .with(Series::points("p", RED, unit.clone()).marker(Marker::Cross, f32::NAN))
            .with(Series::points("q", RED, unit.clone()).marker(Marker::Square, -f32::INFINITY))
            .with(Series::band("b", RED, vec![0.0, 1.0], vec![0.0; 2], vec![1.0; 2]).fill(f32::NAN))
            .with(
                Series::polygon("g", RED, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
                    .fill(f32::INFINITY),
            ),
    ];
    for fig in &cases {
        for (w, h) in [(900, 560), (0, 0), (1, 10_000), (50, 30)] {
            assert_finite_output(fig, w, h);
        }
    }
}

#[test]
fn equal_aspect_gives_both_axes_the_same_scale() {
    let data = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 1.0]];
    let scales = |fig: Figure| {
        let svg = parse(&to_svg(&fig, 900, 560));
        let piece = subpaths(&data_paths(&svg)[0]).remove(0).0;
        let per_x = (piece[1][0] - piece[0][0]) / 10.0;
        let per_y = (piece[1][1] - piece[2][1]) / 1.0;
        let f = frame(&svg);
        assert!(piece.iter().all(|p| f.contains(*p)), "all data still shown");
        (per_x, per_y)
    };
    let free = Figure::new("", "", "").with(Series::line("l", RED, data.clone()));
    let (fx, fy) = scales(free.clone());
    assert!(fy > 5.0 * fx, "free aspect stretches y: {fx} {fy}");
    let (ex, ey) = scales(free.clone().equal_aspect());
    assert!((ex - ey).abs() < 1e-3 * ex, "{ex} px per x, {ey} px per y");
    // The other way round (tall data) too.
    let tall = Figure::new("", "", "").equal_aspect().with(Series::line(
        "l",
        RED,
        vec![[0.0, 0.0], [0.1, 0.0], [0.1, 1.0]],
    ));
    let svg = parse(&to_svg(&tall, 900, 560));
    let p = subpaths(&data_paths(&svg)[0]).remove(0).0;
    let (px, py) = ((p[1][0] - p[0][0]) / 0.1, (p[1][1] - p[2][1]) / 1.0);
    assert!((px - py).abs() < 1e-3 * px, "{px} {py}");
}

#[test]
fn points_and_rules_are_drawn_where_their_values_are() {
    let fig = Figure::new("", "", "")
        .x_range(0.0, 4.0)
        .y_range(0.0, 2.0)
        .with(Series::points(
            "p",
            RED,
            vec![[1.0, 1.0], [3.0, 0.5], [9.0, 9.0]],
        ))
        .with(Series::hline("h", RED, 1.5))
        .with(Series::vline("v", RED, 2.0))
        .with(Series::hline("off", RED, 5.0));
    let svg = parse(&to_svg(&fig, 900, 560));
    let f = frame(&svg);
    let circles = svg.find(&|e| e.name == "circle" && !e.attrs.contains_key("fill"));
    let centres: Vec<[f64; 2]> = circles.iter().map(|c| [c.num("cx"), c.num("cy")]).collect();
    let px = |x: f64, y: f64| [f.left + x / 4.0 * f.width, f.bottom() - y / 2.0 * f.height];
    assert_eq!(centres.len(), 2, "the point out of range is left out");
    assert!(close(centres[0], px(1.0, 1.0)) && close(centres[1], px(3.0, 0.5)));
    let lines = svg.one("data").find(&|e| e.name == "line");
    assert_eq!(lines.len(), 2, "the rule out of range is left out");
    assert!((lines[0].num("y1") - px(0.0, 1.5)[1]).abs() < 0.011);
    assert!((lines[1].num("x1") - px(2.0, 0.0)[0]).abs() < 0.011);
}

#[test]
fn tick_labels_sit_at_their_ticks_and_read_powers_of_ten_on_a_log_axis() {
    let fig = Figure::new("", "", "")
        .x_range(0.0, 1.0)
        .y_range(-6.0, 0.0)
        .y_log10();
    let svg = parse(&to_svg(&fig, 900, 560));
    let labels: Vec<&str> = svg
        .one("tick-labels")
        .children
        .iter()
        .map(|t| t.text.as_str())
        .collect();
    for want in ["0", "0.2", "1.0", "1e-6", "1e-3", "1e0"] {
        assert!(labels.contains(&want), "{want} in {labels:?}");
    }
    let f = frame(&svg);
    let top = svg
        .one("tick-labels")
        .children
        .iter()
        .find(|t| t.text == "1e0")
        .unwrap();
    assert!(
        (top.num("y") - 4.0 - f.top).abs() < 0.011,
        "1e0 at the top edge"
    );
}

#[test]
fn write_svg_leaves_the_whole_file_or_nothing() {
    let dir = std::env::temp_dir().join(format!("metamer-figure-svg-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let fig = Figure::new("t", "x", "y").with(Series::line("l", RED, vec![[0.0, 0.0], [1.0, 2.0]]));

    let missing = dir.join("no-such-folder").join("plot.svg");
    let err = write_svg(&fig, &missing).unwrap_err();
    assert!(
        matches!(err, crate::core::error::Error::Write { .. }),
        "{err}"
    );
    assert!(!dir.join("no-such-folder").exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);

    let target = dir.join("plot.svg");
    write_svg(&fig, &target).unwrap();
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["plot.svg"]);
    let written = std::fs::read_to_string(&target).unwrap();
    assert_eq!(written, to_svg(&fig, DEFAULT_WIDTH_PX, DEFAULT_HEIGHT_PX));
    parse(&written);
    std::fs::remove_dir_all(&dir).unwrap();
}
