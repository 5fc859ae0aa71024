//! The metamer-set views driven as a person would: the envelope band, the mismatch view, the xy
//! diagram, A/B, sessions and plot files.

use super::common::*;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use metamer::app::state::choices::ConstraintChoice;
use metamer::app::state::command::Command;
use metamer::app::state::session::{Selection, Tab};
use metamer::app::Explorer;
use metamer::core::figure::SeriesKind;
use metamer::core::metamers::{envelope, EnvelopeStatus};
use metamer::core::methods::Method;
use metamer::core::solve::Status;

/// Sets the constraint chain as the settings panel would, and re-solves.
fn set_constraints(h: &mut Harness<'_, Explorer>, chain: Vec<ConstraintChoice>) {
    h.state_mut().session.saved.choices.constraints = chain;
    h.state_mut().command(Command::SettingsChanged);
    settle(h);
}

fn box_and_slope() -> Vec<ConstraintChoice> {
    vec![
        ConstraintChoice::Box { lo: 0.0, hi: 1.0 },
        ConstraintChoice::Slope { d: 0.05 },
    ]
}

/// Only fast reference methods, prepared in memory.
fn quick_methods(h: &mut Harness<'_, Explorer>) {
    let c = &mut h.state_mut().session.compare;
    c.cache_dir = None;
    c.methods = vec![Method::Smits1999, Method::Mallett2019];
}

#[test]
fn the_envelope_is_shaded_behind_the_pick_with_its_time() {
    let mut h = harness();
    set_constraints(&mut h, box_and_slope());
    let (x, y) = patch_centre(&h, "moderate red");
    click_pixel(&mut h, x, y);
    let s = &h.state().session;
    let live = &s.live.as_ref().unwrap().state;
    assert_eq!(live.status, Some(Status::Converged));
    let shown = s.envelope.shown.clone().expect("an envelope");
    assert_eq!(shown.status, EnvelopeStatus::Solved);
    // The view shows what the core computes for the same settings and target.
    let setup = s.setup.as_ref().unwrap();
    let core = envelope(&setup.system, &live.target, None).unwrap();
    assert_eq!(shown.lower, core.lower);
    assert_eq!(shown.upper, core.upper);
    // The reconstruction is one of the metamers: inside the band.
    for (i, v) in live.values.iter().enumerate() {
        assert!(shown.lower[i].unwrap() - 1e-4 <= *v && *v <= shown.upper[i].unwrap() + 1e-4);
    }
    // Drawn behind the spectrum, with its computation time.
    h.get_by_label("metamer envelope");
    h.get_by_label_contains("162 linear programmes in");
    let fig = metamer::app::views::spectrum::figure(&h.state().session)
        .unwrap()
        .0;
    assert_eq!(fig.series[0].name, "metamer envelope");
    assert!(matches!(fig.series[0].kind, SeriesKind::Band { .. }));

    // Under a box alone single samples say little, and the view says so; window means say more.
    set_constraints(&mut h, vec![ConstraintChoice::Box { lo: 0.0, hi: 1.0 }]);
    h.get_by_label_contains("single samples can take any value the constraint allows");
    h.state_mut().session.saved.view.envelope_window_nm = 40.0;
    settle(&mut h);
    h.get_by_label("metamer envelope (40 nm means)");
    assert!(h
        .query_by_label_contains("single samples can take any value")
        .is_none());

    // Only a view that shows it computes it: a setting changed on the Slices tab starts no
    // envelope; back in Explore the band is computed for the new settings.
    h.get_by_label("Slices").click();
    settle(&mut h);
    let before = h.state().session.envelope.generation;
    set_constraints(&mut h, box_and_slope());
    let e = &h.state().session.envelope;
    assert!(e.job.is_none());
    assert_eq!(e.generation, before);
    h.get_by_label("Explore").click();
    settle(&mut h);
    let e = &h.state().session.envelope;
    assert!(e.generation > before);
    assert!(e.shown.as_ref().unwrap().region.max_step.is_finite());

    // The envelope checkbox turns it off; nothing is computed or drawn.
    h.get_by_label("envelope").click();
    settle(&mut h);
    assert!(h.state().session.envelope.shown.is_none());
    assert!(h.query_by_label_contains("metamer envelope").is_none());
}

#[test]
fn an_infeasible_envelope_says_so_and_draws_no_band() {
    let mut h = harness();
    // No reflectance at most 0.3 has the white patch's colour.
    set_constraints(&mut h, vec![ConstraintChoice::Box { lo: 0.0, hi: 0.3 }]);
    let (x, y) = patch_centre(&h, "white 9.5 (.05 D)");
    click_pixel(&mut h, x, y);
    let e = h.state().session.envelope.shown.clone().unwrap();
    assert_eq!(e.status, EnvelopeStatus::Infeasible);
    assert!(e.lower.is_empty() && e.upper.is_empty());
    h.get_by_label_contains("metamer envelope: infeasible");
    let fig = metamer::app::views::spectrum::figure(&h.state().session)
        .unwrap()
        .0;
    assert!(fig.series.iter().all(|s| !s.name.contains("envelope")));
    // An operator has no set to bound: the view says why there is no envelope.
    set_constraints(&mut h, vec![ConstraintChoice::Smooth { sigma_nm: 15.0 }]);
    h.get_by_label_contains("is an operator");
}

#[test]
fn the_mismatch_view_shows_metamers_apart_under_another_light() {
    let mut h = harness();
    quick_methods(&mut h);
    set_constraints(&mut h, box_and_slope());
    h.get_by_label("Mismatch").click();
    settle(&mut h);
    assert_eq!(h.state().session.saved.view.tab, Tab::Mismatch);
    let (x, y) = patch_centre(&h, "purplish blue");
    click_pixel(&mut h, x, y);
    let shown = h.state().session.mismatch.shown.clone().expect("swatches");
    let names = &shown.metamers.names;
    // This reconstruction, the methods (with the paper's at these settings), the envelope's extremes.
    let rows = h
        .state()
        .session
        .compare
        .shown
        .clone()
        .unwrap()
        .comparison
        .rows
        .len();
    assert_eq!(names.len(), 1 + rows + 2, "{names:?}");
    assert!(names.iter().any(|n| n == "smits1999") && names.iter().any(|n| n == "mallett2019"));
    assert!(names.iter().any(|n| n.starts_with("envelope: lowest")));
    assert_eq!(shown.rows.len(), 3);
    let reference = &shown.rows[0];
    assert!(reference.viewing.label.starts_with("reference"));
    // Metamers under the reference: equal colours (the envelope's to LP precision).
    for sw in &reference.swatches {
        assert!(sw.delta_e < 0.05, "{}", sw.delta_e);
    }
    // Under F11 the envelope's two extremes come apart.
    assert!(shown.rows[1].viewing.label.contains("f11"));
    let relit = &shown.rows[1].swatches;
    let n = relit.len();
    assert!(
        relit[n - 2].delta_e > 0.5 || relit[n - 1].delta_e > 0.5,
        "{relit:?}"
    );
    // The table shows that difference as a number in the extreme's row.
    let extreme = format!("{:.2}", relit[n - 1].delta_e);
    h.get_all_by_label(&extreme)
        .next()
        .unwrap_or_else(|| panic!("no cell {extreme}"));
    h.get_all_by_label_contains("Under the settings' own viewing (srgb, reflectance:d65)")
        .next()
        .expect("the reference viewing, in a sentence");
    // Another light, chosen in its list.
    h.get_by_value("f11").click();
    settle(&mut h);
    h.get_by_label("a").click();
    settle(&mut h);
    let shown = h.state().session.mismatch.shown.clone().unwrap();
    assert!(
        shown.rows[1].viewing.label.contains("under a"),
        "{}",
        shown.rows[1].viewing.label
    );
    // Emission: nothing relights a light; the view says so and offers reflectance.
    // (The illuminant last chosen for reflectance is A; the button reads under D65 all the same.)
    h.state_mut().session.saved.choices.illuminant = "a".into();
    h.get_by_label("emission").click();
    settle(&mut h);
    let shown = h.state().session.mismatch.shown.clone().unwrap();
    assert_eq!(shown.rows.len(), 2);
    h.get_by_label_contains("No relit row");
    h.get_by_label("Read as reflectance under D65").click();
    settle(&mut h);
    assert!(h.state().session.saved.choices.reflectance);
    assert_eq!(h.state().session.saved.choices.illuminant, "d65");
    assert_eq!(
        h.state()
            .session
            .mismatch
            .shown
            .as_ref()
            .unwrap()
            .rows
            .len(),
        3
    );
}

#[test]
fn the_chromaticity_diagram_marks_unreachable_targets() {
    let mut h = harness();
    h.get_by_label("xy").click();
    settle(&mut h);
    h.get_by_label("spectral locus (380–780 nm)");
    h.get_by_label("gamut of srgb (every channel ≥ 0)");
    // A box that the bright patches exceed: those targets are unreachable.
    set_constraints(&mut h, vec![ConstraintChoice::Box { lo: 0.0, hi: 0.35 }]);
    let a = patch_centre(&h, "white 9.5 (.05 D)");
    let b = patch_centre(&h, "black 2 (1.5 D)");
    drag_pixels(&mut h, a, b);
    let s = &h.state().session;
    let Selection::Region(_) = s.selection else {
        panic!("no region")
    };
    let r = s.region.clone().unwrap();
    assert!(
        r.counts.infeasible > 0,
        "some pixels infeasible: {:?}",
        r.counts
    );
    let fig = metamer::app::views::chromaticity::figure(s);
    let unreachable = fig
        .series
        .iter()
        .find(|s| s.name.starts_with("region: unreachable"))
        .expect("unreachable targets marked");
    let SeriesKind::Points { points, marker, .. } = &unreachable.kind else {
        panic!("points expected")
    };
    assert_eq!(*marker, metamer::core::figure::data::Marker::Cross);
    // The greys are at the white point's chromaticity, inside the gamut.
    for p in points {
        assert!(
            (p[0] - 0.3127).abs() < 0.02 && (p[1] - 0.329).abs() < 0.02,
            "{p:?}"
        );
    }
    h.get_by_label_contains("region: unreachable under the constraint");
    h.get_by_label_contains("region: reached");
    // A pick that cannot be reached is marked as such.
    click_pixel(&mut h, a.0, a.1);
    h.get_by_label_contains("pick (");
    h.get_by_label_contains("): unreachable");
}

#[test]
fn a_b_compares_two_settings_for_one_pick() {
    let mut h = harness();
    let (x, y) = patch_centre(&h, "dark skin");
    click_pixel(&mut h, x, y);
    h.get_by_label("📌 Pin as A").click();
    settle(&mut h);
    let a = h.state().session.pinned.clone().expect("A pinned");
    assert_eq!(a.pixel, (x, y));
    set_constraints(
        &mut h,
        vec![
            ConstraintChoice::Box { lo: 0.0, hi: 1.0 },
            ConstraintChoice::Slope { d: 0.01 },
        ],
    );
    h.get_by_label("A/B").click();
    settle(&mut h);
    h.get_by_label_contains("ΔE₀₀(A, B) =");
    h.get_by_label_contains("spectral RMS difference");
    // The differing setting is in the table, both ways.
    h.get_by_label("box:0,1");
    h.get_by_label("box:0,1 slope:0.01");
    // Both times come from live runs, and say so.
    assert_eq!(h.get_all_by_label_contains("µs (live run)").count(), 2);
    let b = metamer::app::state::features::Pinned::current(&h.state().session).unwrap();
    assert_ne!(a.values, b.values);
    // The same colour, two metamers.
    let de = metamer::app::views::ab::delta_e(&h.state().session, &a, &b).unwrap();
    assert!(de < 0.01, "{de}");
    // Another pick is B too.
    let (x2, y2) = patch_centre(&h, "orange");
    click_pixel(&mut h, x2, y2);
    let image = h.state().session.image.name.clone();
    h.get_by_label(&format!("({x2}, {y2}) of {image}"));
    // Back to A restores its settings and its pixel.
    h.get_by_label("Back to A").click();
    settle(&mut h);
    let s = &h.state().session;
    assert_eq!(s.saved.choices, a.choices);
    assert_eq!(s.selection, Selection::Pixel { x, y });

    // B may read colours in another space, even with four channels: A keeps its own colours.
    let dir = out_dir("ab-four");
    let camera = dir.join("four.csv");
    let mut csv = String::from("wavelength_nm,c1,c2,c3,c4\n");
    for nm in (380..=780).step_by(5) {
        let g = |c: f64| (-((nm as f64 - c) / 25.0).powi(2) / 2.0).exp();
        csv += &format!("{nm},{},{},{},{}\n", g(450.0), g(520.0), g(590.0), g(650.0));
    }
    std::fs::write(&camera, csv).unwrap();
    h.state_mut().session.saved.choices.response = camera.display().to_string();
    h.state_mut().command(Command::SettingsChanged);
    settle(&mut h);
    assert_eq!(
        h.state().session.setup.as_ref().unwrap().space.channels(),
        4
    );
    // (Still on the A/B tab, whose heading is "A/B" too.)
    assert_eq!(h.state().session.saved.view.tab, Tab::AB);
    h.get_by_label_contains("different response spaces");
    h.get_by_label("xy").click();
    settle(&mut h);
    assert_eq!(h.state().session.saved.view.tab, Tab::Chromaticity);
    let fig = metamer::app::views::chromaticity::figure(&h.state().session);
    let point = fig
        .series
        .iter()
        .find(|s| s.name == "A")
        .expect("A in the diagram");
    let SeriesKind::Points { points, .. } = &point.kind else {
        panic!("A is a point");
    };
    let [x0, y0, z0] = a.target_xyz.0;
    let sum = x0 + y0 + z0;
    assert!((points[0][0] - x0 / sum).abs() < 1e-12 && (points[0][1] - y0 / sum).abs() < 1e-12);
}

#[test]
fn a_session_saves_and_opens_as_it_was() {
    let dir = out_dir("session");
    let path = dir.join("lesson.json");
    let mut h = harness();
    set_constraints(&mut h, box_and_slope());
    let (x, y) = patch_centre(&h, "yellow green");
    click_pixel(&mut h, x, y);
    h.get_by_label("📌 Pin as A").click();
    settle(&mut h);
    h.state_mut().session.saved.view.mismatch_illuminant = "a".into();
    h.state_mut().session.saved.view.envelope_window_nm = 20.0;
    h.state_mut().command(Command::SaveSessionTo(path.clone()));
    settle(&mut h);
    let n = h.state().session.notice.clone().unwrap();
    assert!(n.text.starts_with("session saved to"), "{}", n.text);
    let saved = std::fs::read_to_string(&path).unwrap();
    let v: serde_json::Value = serde_json::from_str(&saved).unwrap();
    assert_eq!(v["format"], "metamer-session");
    assert!(v["image"].is_null());
    assert_eq!(v["selection"]["kind"], "pixel");
    assert_eq!(v["settings"]["constraints"][1], "slope:0.05");
    assert_eq!(v["pinned"]["x"], x);

    // A fresh explorer opens it as it was.
    let mut g = harness();
    g.state_mut().command(Command::LoadSession(path.clone()));
    settle(&mut g);
    let (a, b) = (&h.state().session, &g.state().session);
    assert_eq!(b.saved.choices, a.saved.choices);
    assert_eq!(b.saved.view, a.saved.view);
    assert_eq!(b.selection, Selection::Pixel { x, y });
    // A is solved again from its pick and settings: the same spectrum.
    let (pa, pb) = (a.pinned.as_ref().unwrap(), b.pinned.as_ref().unwrap());
    assert_eq!(
        (pb.pixel, &pb.choices, pb.status),
        (pa.pixel, &pa.choices, pa.status)
    );
    for (u, v) in pa.values.iter().zip(&pb.values) {
        assert!((u - v).abs() <= 1e-12, "{u} {v}");
    }
    assert_eq!(
        b.live.as_ref().unwrap().state.values,
        a.live.as_ref().unwrap().state.values
    );
    g.get_by_label("session opened");
    // The restored A was solved in one go: its time says so, beside B's live run.
    g.get_by_label("A/B").click();
    settle(&mut g);
    g.get_by_label_contains("µs (one solve)");
    g.get_by_label_contains("µs (live run)");

    // Bad files change nothing and say why in one line.
    let before = g.state().session.saved.clone();
    for (name, text, needle) in [
        ("broken.json", "{\"format\": ", "not JSON"),
        (
            "other.json",
            "{\"format\": \"something\"}",
            "not a Metamer session",
        ),
        (
            "future.json",
            "{\"format\": \"metamer-session\", \"version\": 99}",
            "version 99",
        ),
        (
            "gone.json",
            &saved.replace("\"image\": null", "\"image\": \"no/such/photo.png\""),
            "is not a file",
        ),
        (
            "badset.json",
            &saved.replace("\"response\": \"srgb\"", "\"response\": \"nonsense\""),
            "do not build",
        ),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        g.state_mut().command(Command::LoadSession(p));
        settle(&mut g);
        let n = g.state().session.notice.clone().unwrap();
        assert!(n.error && n.text.contains(needle), "{name}: {}", n.text);
        assert_eq!(
            g.state().session.saved,
            before,
            "{name} changed the session"
        );
    }
    // Saving into a folder that does not exist fails and leaves nothing.
    g.state_mut()
        .command(Command::SaveSessionTo(dir.join("missing").join("s.json")));
    settle(&mut g);
    assert!(g.state().session.notice.as_ref().unwrap().error);
    assert!(!dir.join("missing").exists());
}

#[test]
fn every_plot_saves_as_svg_and_png() {
    let dir = out_dir("plots");
    let mut h = harness();
    set_constraints(&mut h, box_and_slope());
    let (x, y) = patch_centre(&h, "cyan");
    click_pixel(&mut h, x, y);
    // The menu is next to the plot.
    h.get_all_by_label("💾 plot").next().unwrap().click();
    settle(&mut h);
    h.get_by_label("Save as SVG…");
    h.get_by_label("Save as PNG…");
    let (fig, _) = metamer::app::views::spectrum::figure(&h.state().session).unwrap();
    let svg = dir.join("spectrum.svg");
    let png = dir.join("spectrum.png");
    for p in [&svg, &png] {
        h.state_mut()
            .command(Command::ExportPlotTo(Box::new(fig.clone()), p.clone()));
        settle(&mut h);
        assert!(
            h.state()
                .session
                .notice
                .as_ref()
                .unwrap()
                .text
                .contains("plot saved"),
            "{:?}",
            h.state().session.notice
        );
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("metamer envelope") && text.contains("<svg"));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (1800, 1120));
    // Not blank: a white page with dark ink and the envelope's blue.
    let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 50, "{} colours", colours.len());
    assert!(img.pixels().any(|p| p.0[2] > 200 && p.0[0] < 200));
    // The other views' plots too.
    for (tab, name) in [
        (Tab::Chromaticity, "xy.svg"),
        (Tab::Mismatch, "mismatch.png"),
    ] {
        h.state_mut().session.saved.view.tab = tab;
        settle(&mut h);
        let fig = match tab {
            Tab::Chromaticity => metamer::app::views::chromaticity::figure(&h.state().session),
            _ => metamer::app::views::mismatch::figure(&h.state().session).unwrap(),
        };
        h.state_mut()
            .command(Command::ExportPlotTo(Box::new(fig), dir.join(name)));
        settle(&mut h);
        assert!(dir.join(name).is_file(), "{name}");
    }
    // The convergence plot keeps its log scale in the file.
    let live = h.state().session.live.as_ref().unwrap().state.clone();
    let conv = metamer::app::views::convergence::figure(&live, false);
    let path = dir.join("convergence.svg");
    h.state_mut()
        .command(Command::ExportPlotTo(Box::new(conv), path.clone()));
    settle(&mut h);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("1e-6") && text.contains("tolerance"),
        "{text}"
    );
    // A wrong extension is refused and writes nothing.
    h.state_mut()
        .command(Command::ExportPlotTo(Box::new(fig), dir.join("plot.bmp")));
    settle(&mut h);
    let n = h.state().session.notice.clone().unwrap();
    assert!(n.error && n.text.contains(".svg or .png"), "{}", n.text);
    assert!(!dir.join("plot.bmp").exists());
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.contains("partial"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// Issue 36, item 8: under the default box 0..1 the envelope's extremes reach 1 only to the
/// programmes' rounding, and Mismatch must not say that the constraints do not bound a
/// reflectance by 1; under S ≥ 0 alone they do not, and it says so.
#[test]
fn mismatch_says_a_reflectance_is_unbounded_only_when_it_is() {
    let mut h = harness();
    quick_methods(&mut h);
    h.get_by_label("Mismatch").click();
    settle(&mut h);
    let says = |h: &mut Harness<'_, Explorer>, patch: &str| {
        let (x, y) = patch_centre(h, patch);
        click_pixel(h, x, y);
        let shown = h.state().session.mismatch.shown.clone().expect("swatches");
        metamer::app::views::mismatch::summary(&shown)
            .iter()
            .any(|l| l.contains("do not bound a reflectance"))
    };
    for patch in ["white 9.5 (.05 D)", "yellow", "cyan"] {
        assert!(!says(&mut h, patch), "{patch} under box 0..1");
    }
    set_constraints(&mut h, vec![ConstraintChoice::NonNegative]);
    assert!(
        says(&mut h, "white 9.5 (.05 D)"),
        "under S ≥ 0 the extreme exceeds 1"
    );
}

/// Issue 36, item 12: the envelope's caption names each open side: with no constraint at all the
/// band is open below zero as well as above (it said "unbounded above").
#[test]
fn the_envelope_caption_names_each_open_side() {
    let mut h = harness();
    let (x, y) = patch_centre(&h, "blue sky");
    click_pixel(&mut h, x, y);
    set_constraints(&mut h, vec![]);
    let caption = metamer::app::views::spectrum::envelope_caption(&h.state().session, false)
        .expect("a caption")
        .0;
    assert!(
        caption.contains("unbounded above at 81 and below at 81 of 81 wavelengths"),
        "{caption}"
    );
}

/// Issue 36, item 7 in the explorer: a pick the envelope proves unreachable (box + slope 0.05,
/// the narrow 530 nm light read as a surface) is `infeasible` in the headline too (it read
/// `stalled` beside the envelope's "infeasible").
#[test]
fn a_colour_the_envelope_proves_unreachable_is_infeasible_in_the_headline() {
    let mut h = harness();
    set_constraints(&mut h, box_and_slope());
    let (x, y) = patch_centre(&h, "narrow 530 nm");
    click_pixel(&mut h, x, y);
    settle(&mut h);
    let e = h
        .state()
        .session
        .envelope
        .shown
        .clone()
        .expect("an envelope");
    assert_eq!(
        e.status,
        metamer::core::metamers::envelope::EnvelopeStatus::Infeasible
    );
    let live = &h.state().session.live.as_ref().expect("a live run").state;
    assert_eq!(live.status, Some(metamer::core::solve::Status::Infeasible));
    h.get_by_label("infeasible");
}
