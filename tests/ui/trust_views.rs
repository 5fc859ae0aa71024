//! The explorer's views say plainly what they show: which spectra are metamers of the pick, an
//! envelope drawn within bounds, wavelengths on the xy locus, one colour per method, a scale that
//! holds still, the pick's readout, answers without waiting for the animation, and a typed path
//! when no file dialog can open.

use super::common::*;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use metamer::app::explorer::Explorer;
use metamer::app::state::choices::ConstraintChoice;
use metamer::app::state::command::Command;
use metamer::app::state::session::Tab;
use metamer::core::figure::data::SeriesKind;
use metamer::core::methods::Method;

fn set_constraints(h: &mut Harness<'_, Explorer>, chain: Vec<ConstraintChoice>) {
    h.state_mut().session.saved.choices.constraints = chain;
    h.state_mut().command(Command::SettingsChanged);
    settle(h);
}

fn quick_methods(h: &mut Harness<'_, Explorer>) {
    let c = &mut h.state_mut().session.compare;
    c.cache_dir = None;
    c.methods = vec![Method::Smits1999, Method::Mallett2019];
}

/// The Mismatch view of a scene patch under `chain`, with the quick reference methods.
fn mismatch_of(chain: Vec<ConstraintChoice>, patch: &str) -> Harness<'static, Explorer> {
    let mut h = harness();
    quick_methods(&mut h);
    set_constraints(&mut h, chain);
    h.state_mut().session.saved.view.tab = Tab::Mismatch;
    settle(&mut h);
    let (x, y) = patch_centre(&h, patch);
    click_pixel(&mut h, x, y);
    h
}

/// The largest finite y of a series.
fn top(kind: &SeriesKind) -> f64 {
    match kind {
        SeriesKind::Line { points, .. } => points
            .iter()
            .map(|p| p[1])
            .filter(|y| y.is_finite())
            .fold(f64::NEG_INFINITY, f64::max),
        _ => f64::NEG_INFINITY,
    }
}

/// With S ≥ 0 alone a reflectance's envelope runs to ~1e5: the plot holds it at a few times the
/// other spectra, the legend says it is clipped, and the summary says what it reaches, which rows
/// match the pick and how far the metamers part under each other viewing, in sentences.
#[test]
fn the_mismatch_view_bounds_the_envelope_and_says_which_rows_match() {
    let h = mismatch_of(vec![ConstraintChoice::NonNegative], "purplish blue");
    let session = &h.state().session;
    let shown = session.mismatch.shown.clone().expect("swatches");
    let fig = metamer::app::views::mismatch::figure(session).unwrap();
    let others = fig
        .series
        .iter()
        .filter(|s| !s.name.starts_with("envelope") && s.in_legend)
        .map(|s| top(&s.kind))
        .fold(0.0, f64::max);
    let highest = fig
        .series
        .iter()
        .find(|s| s.name.starts_with("envelope: highest"))
        .expect("the envelope's highest spectrum");
    let bound = metamer::app::views::mismatch::ENVELOPE_CLIP * others;
    assert!(
        top(&highest.kind) <= bound * (1.0 + 1e-12),
        "{}",
        top(&highest.kind)
    );
    assert!(highest.name.contains("clipped"), "{}", highest.name);
    let lines = metamer::app::views::mismatch::summary(&shown);
    let text = lines.join("\n");
    assert!(text.contains("give the pick's colour"), "{text}");
    assert!(text.contains("no physical surface"), "{text}");
    assert!(
        !text.contains("Under reference:") && !text.contains("Under seen by"),
        "{text}"
    );
    assert!(
        text.contains("Relit under f11") || text.contains("Relit under"),
        "{text}"
    );
    h.get_by_label_contains("Under the settings' own viewing");
}

/// A row that does not give the pick's colour under the reference viewing is named as such, not
/// counted among the metamers.
#[test]
fn a_row_that_misses_the_colour_is_named_not_counted() {
    let h = mismatch_of(
        vec![ConstraintChoice::Box { lo: 0.0, hi: 1.0 }],
        "purplish blue",
    );
    let mut shown = (*h.state().session.mismatch.shown.clone().expect("swatches")).clone();
    let k = shown
        .metamers
        .names
        .iter()
        .position(|n| n == "smits1999")
        .unwrap();
    shown.rows[0].swatches[k].delta_e = 2.03;
    let lines = metamer::app::views::mismatch::summary(&shown);
    let n = shown.metamers.names.len();
    assert!(
        lines[0].contains(&format!("{} of {n} spectra give the pick's colour", n - 1))
            && lines[0].contains("1 does not: smits1999 (2.03)"),
        "{lines:?}"
    );
}

/// Each method has one colour, the same in Compare and in Mismatch.
#[test]
fn a_method_has_the_same_colour_in_compare_and_mismatch() {
    let h = mismatch_of(vec![ConstraintChoice::Box { lo: 0.0, hi: 1.0 }], "orange");
    let s = &h.state().session;
    let compare =
        metamer::app::views::compare::figure(&s.compare.shown.as_ref().unwrap().comparison);
    let mismatch = metamer::app::views::mismatch::figure(s).unwrap();
    for name in ["smits1999", "mallett2019"] {
        let a = compare
            .series
            .iter()
            .find(|x| x.name == name)
            .unwrap()
            .colour;
        let b = mismatch
            .series
            .iter()
            .find(|x| x.name == name)
            .unwrap()
            .colour;
        assert_eq!(a, b, "{name}");
    }
    let a = compare
        .series
        .iter()
        .find(|x| x.name == "smits1999")
        .unwrap()
        .colour;
    let b = compare
        .series
        .iter()
        .find(|x| x.name == "mallett2019")
        .unwrap()
        .colour;
    assert_ne!(a, b);
}

/// The xy diagram writes wavelengths beside the locus, where they belong, and saves them.
#[test]
fn the_locus_has_wavelength_marks() {
    let mut h = harness();
    h.state_mut().session.saved.view.tab = Tab::Chromaticity;
    settle(&mut h);
    let fig = metamer::app::views::chromaticity::figure(&h.state().session);
    let (points, texts) = fig
        .series
        .iter()
        .find_map(|s| match &s.kind {
            SeriesKind::Labels { points, texts } => Some((points.clone(), texts.clone())),
            _ => None,
        })
        .expect("wavelength marks");
    assert!(
        texts.iter().any(|t| t == "520") && texts.iter().any(|t| t == "480"),
        "{texts:?}"
    );
    // 520 nm is the top of the locus (y ≈ 0.83); its text sits just outside it.
    let at = points[texts.iter().position(|t| t == "520").unwrap()];
    assert!(at[1] > 0.83 && at[1] < 0.9 && at[0] < 0.1, "{at:?}");
    let dir = out_dir("xy-marks");
    let path = dir.join("xy.svg");
    metamer::core::figure::svg_file::write_svg(&fig, &path).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(
        svg.contains("<text") && svg.lines().any(|l| l.trim() == "520"),
        "the saved plot has the marks too"
    );
}

/// A black pick's envelope is 0 to rounding: no band is drawn and the caption says why.
#[test]
fn a_black_pick_draws_no_round_off_envelope() {
    let dir = out_dir("black");
    let path = dir.join("black.png");
    image::RgbImage::from_pixel(8, 8, image::Rgb([0, 0, 0]))
        .save(&path)
        .unwrap();
    let mut h = harness();
    h.state_mut().session.saved.view.show_envelope = true;
    h.state_mut().apply(Command::LoadImage(path));
    settle(&mut h);
    h.state_mut().apply(Command::Pick { x: 3, y: 3 });
    settle(&mut h);
    let s = &h.state().session;
    assert!(s.envelope.shown.is_some(), "an envelope was computed");
    let fig = metamer::app::views::spectrum::figure(s).unwrap().0;
    let band = fig
        .series
        .iter()
        .find_map(|s| match &s.kind {
            SeriesKind::Band { lower, upper, .. } => Some((lower.clone(), upper.clone())),
            _ => None,
        })
        .expect("the envelope band");
    assert!(band.0.iter().chain(&band.1).all(|&v| v == 0.0), "{band:?}");
    let caption = h
        .get_all_by_label_contains("metamer envelope")
        .filter_map(|n| n.value())
        .collect::<Vec<_>>()
        .join(" | ");
    assert!(caption.contains("S = 0 is the only spectrum"), "{caption}");
}

/// Dragging the λ slider moves the large slice, not the scale of every tile.
#[test]
fn the_slices_scale_holds_while_the_wavelength_moves() {
    let mut h = harness();
    h.state_mut().session.saved.view.tab = Tab::Slices;
    settle(&mut h);
    let caption = |h: &Harness<'_, Explorer>| {
        // (A label keeps its text as its accesskit value.)
        h.get_by_label_contains("Shared scale")
            .value()
            .unwrap_or_default()
    };
    let before = caption(&h);
    assert!(
        before.contains("white = ") && !before.contains("white = 0.0000"),
        "{before}"
    );
    for nm in [400.0, 700.0, 450.0] {
        h.state_mut().session.saved.view.slice_wavelength = nm;
        settle(&mut h);
        assert_eq!(caption(&h), before, "at {nm} nm");
    }
}

/// With the pointer off the image, the readout shows the pick.
#[test]
fn the_readout_shows_the_pick_when_the_pointer_leaves() {
    let mut h = harness();
    let (x, y) = patch_centre(&h, "foliage");
    click_pixel(&mut h, x, y);
    h.event(egui::Event::PointerMoved(egui::pos2(2.0, 890.0)));
    settle(&mut h);
    h.get_by_label_contains(&format!("pick ({x}, {y}) · foliage"));
}

/// A/B, Mismatch and pinning use the pick's answer at once, while the live run still animates.
#[test]
fn views_that_need_the_answer_do_not_wait_for_the_animation() {
    let mut h = harness();
    quick_methods(&mut h);
    let (x, y) = patch_centre(&h, "orange");
    click_pixel(&mut h, x, y);
    // Back to step 0, paused: the animation has not begun.
    h.get_by_label("⟲ Reset").click();
    settle(&mut h);
    let s = &h.state().session;
    assert_eq!(
        s.live.as_ref().unwrap().state.status,
        None,
        "paused at S = 0"
    );
    let answer = s.answer.clone().expect("solved at once");
    h.state_mut().session.saved.view.tab = Tab::Mismatch;
    settle(&mut h);
    let shown = h
        .state()
        .session
        .mismatch
        .shown
        .clone()
        .expect("no waiting");
    assert_eq!(shown.metamers.spectra[0], answer.values);
    h.state_mut().session.saved.view.tab = Tab::Explore;
    settle(&mut h);
    h.get_by_label("📌 Pin as A").click();
    settle(&mut h);
    let a = h.state().session.pinned.clone().expect("pinned at once");
    assert_eq!(a.values, answer.values);
    // The animation reaches the same answer.
    h.get_by_label("▶ Play").click();
    settle(&mut h);
    let live = &h.state().session.live.as_ref().unwrap().state;
    assert_eq!(live.status, Some(answer.status));
    for (l, a) in live.values.iter().zip(&answer.values) {
        assert!((l - a).abs() <= 1e-12 * (1.0 + a.abs()), "{l} vs {a}");
    }
}

/// Without a file dialog, the explorer says so and takes a typed path through the same checks.
#[test]
fn without_a_file_dialog_a_typed_path_stands_in() {
    metamer::app::state::dialogs::disable_native("test: no desktop portal and no zenity");
    let dir = out_dir("typed-path");
    let path = dir.join("typed.png");
    image::RgbImage::from_pixel(5, 4, image::Rgb([200, 60, 40]))
        .save(&path)
        .unwrap();
    let mut h = harness();
    h.get_by_label("📂 Open image…").click();
    settle(&mut h);
    h.get_by_label_contains("no file dialog could open (test: no desktop portal");
    assert!(h.state().session.path_prompt.is_some());
    // A path that is not a file is refused in place; the prompt stays. (The prompt's field is
    // the topmost text field: it sits under the top bar.)
    let topmost = |h: &Harness<'_, Explorer>| {
        h.get_all_by_role(Role::TextInput)
            .min_by(|a, b| a.rect().min.y.total_cmp(&b.rect().min.y))
            .unwrap()
            .rect()
            .center()
    };
    let at = topmost(&h);
    h.event(egui::Event::PointerMoved(at));
    press(&mut h, at, true);
    press(&mut h, at, false);
    settle(&mut h);
    h.event(egui::Event::Text(
        dir.join("missing.png").display().to_string(),
    ));
    settle(&mut h);
    h.get_by_label("OK").click();
    settle(&mut h);
    h.get_by_label_contains("missing.png is not a file");
    assert!(h.state().session.path_prompt.is_some());
    // A real one opens, through the same command as a chosen file.
    h.state_mut().session.path_prompt.as_mut().unwrap().text = path.display().to_string();
    h.get_by_label("OK").click();
    settle(&mut h);
    assert!(h.state().session.path_prompt.is_none());
    assert_eq!(h.state().session.image.width, 5);
    // Saving a session: the typed name gets its extension.
    h.state_mut().apply(Command::SaveSession);
    settle(&mut h);
    h.state_mut().session.path_prompt.as_mut().unwrap().text =
        dir.join("mine").display().to_string();
    h.get_by_label("OK").click();
    settle(&mut h);
    assert!(dir.join("mine.json").is_file());
}
