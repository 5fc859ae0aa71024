//! The Mismatch body view driven as a person would: the body appears for a pick inside its
//! object-colour solid, a click inside it gives the metamer that lands there (with its
//! convergence), dragging the point moves it and re-solves, CIELAB draws the same body, the
//! reference methods' answers appear once Compare has them, another light recomputes it, an
//! empty body says why, and leaving the view cancels the work.

use super::common::*;

use egui_kittest::kittest::Queryable;
use metamer::app::jobs::job::Exec;
use metamer::app::state::body_state::BodySpace;
use metamer::app::state::choices::ConstraintChoice;
use metamer::app::state::command::Command;
use metamer::app::state::session::Tab;
use metamer::app::StartOptions;
use metamer::core::metamers::body::BodyStatus;
use metamer::core::metamers::body_setup::OtherViewing;
use metamer::core::solve::Status;

fn open_body_view(h: &mut egui_kittest::Harness<'_, metamer::app::Explorer>) {
    h.get_by_label("Body").click();
    settle(h);
    assert_eq!(h.state().session.saved.view.tab, Tab::Body);
}

#[test]
fn a_pick_shows_its_body_and_a_click_inside_gives_the_metamer_there() {
    let mut h = harness();
    open_body_view(&mut h);
    let (x, y) = patch_centre(&h, "purplish blue");
    click_pixel(&mut h, x, y);
    let (body, coarse) = h.state().session.body.shown.clone().expect("a body");
    assert!(!coarse, "the exact body replaces the coarse one");
    assert_eq!(body.status, BodyStatus::Ok);
    assert!(body.volume > 0.0 && body.refined());
    h.get_by_label_contains("mismatch body:");
    let pick = metamer::app::jobs::body::pick_colour(&h.state().session).expect("converged");
    // The pick's own spectrum is a metamer, so its colour under F11 is inside the body: below the
    // body's support in every direction (its vertices' largest reading).
    for d in [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, -1.0],
        [0.6, -0.8, 0.0],
    ] {
        let h = |p: &[f64; 3]| d[0] * p[0] + d[1] * p[1] + d[2] * p[2];
        let support = body
            .vertices
            .iter()
            .map(h)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(h(&pick) <= support + 1e-6 * body.size, "{d:?}");
    }
    // A click in the middle of the drawing: the body's centre, inside it.
    let rect = h.state().session.body.drawn_at.expect("drawn");
    h.event(egui::Event::PointerMoved(rect.center()));
    h.step();
    press(&mut h, rect.center(), true);
    h.step();
    press(&mut h, rect.center(), false);
    settle(&mut h);
    let point = h.state().session.body.point.expect("a point");
    let solved = h
        .state()
        .session
        .body
        .metamer
        .clone()
        .expect("solved")
        .expect("no error");
    let metamer = &solved.solution;
    assert_eq!(metamer.status, Status::Converged, "{:?}", metamer.status);
    // Its convergence: from ‖t‖ at step 0 to the recomputed residual at the last step.
    assert_eq!(solved.trace[0][0], 0.0);
    assert_eq!(
        *solved.trace.last().unwrap(),
        [metamer.steps as f64, metamer.residual]
    );
    // The spectrum has the pick's colour under D65 and the point's under F11, recomputed here.
    let setup = h.state().session.setup.clone().unwrap();
    let target = h
        .state()
        .session
        .live
        .as_ref()
        .unwrap()
        .state
        .target
        .clone();
    let f11 = OtherViewing {
        illuminant: Some("f11".into()),
        response: None,
    }
    .space(&setup)
    .unwrap();
    let under_d65 = setup.space.achieved(&metamer.values).0;
    let under_f11 = f11.achieved(&metamer.values).0;
    for (a, b) in under_d65
        .iter()
        .zip(&target.0)
        .chain(under_f11.iter().zip(&point))
    {
        assert!((a - b).abs() <= metamer.threshold, "{a} vs {b}");
    }
    h.get_by_label_contains("converged in");
    h.get_by_label_contains("spectroscope");
}

/// The body view on the purplish-blue patch with the exact body shown.
fn body_of_a_patch() -> egui_kittest::Harness<'static, metamer::app::Explorer> {
    let mut h = harness();
    open_body_view(&mut h);
    let (x, y) = patch_centre(&h, "purplish blue");
    click_pixel(&mut h, x, y);
    assert!(h.state().session.body.shown.is_some());
    h
}

/// A click at screen point `p`.
fn click_at(h: &mut egui_kittest::Harness<'_, metamer::app::Explorer>, p: egui::Pos2) {
    h.event(egui::Event::PointerMoved(p));
    h.step();
    press(h, p, true);
    h.step();
    press(h, p, false);
    settle(h);
}

#[test]
fn the_body_sits_inside_the_object_colour_solid() {
    let h = body_of_a_patch();
    let b = &h.state().session.body;
    let solid = b.solid.clone().expect("the solid");
    assert_eq!(solid.status, BodyStatus::Ok);
    let body = b.shown.clone().unwrap().0;
    assert!(solid.volume > body.volume);
    // Every vertex of the body is a colour of an allowed spectrum: inside the solid, below its
    // support in every direction.
    for d in [
        [1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.5, 0.5, -0.7],
        [-0.6, 0.3, 0.74],
    ] {
        let h = |p: &[f64; 3]| d[0] * p[0] + d[1] * p[1] + d[2] * p[2];
        let support = solid
            .vertices
            .iter()
            .map(h)
            .fold(f64::NEG_INFINITY, f64::max);
        for v in &body.vertices {
            assert!(h(v) <= support + 1e-3 * solid.size, "{d:?}");
        }
    }
    h.get_by_label_contains("object-colour solid (outline): volume");
}

#[test]
fn dragging_the_point_moves_it_and_solves_again() {
    let mut h = body_of_a_patch();
    let rect = h.state().session.body.drawn_at.unwrap();
    click_at(&mut h, rect.center());
    let first = h.state().session.body.point.expect("a point");
    let before = h.state().session.body.metamer.clone().unwrap().unwrap();
    // Press on the point (drawn at the centre), move a few pixels, let go.
    let start = rect.center();
    h.event(egui::Event::PointerMoved(start));
    h.step();
    press(&mut h, start, true);
    h.step();
    for i in 1..=4 {
        h.event(egui::Event::PointerMoved(
            start + egui::vec2(3.0 * i as f32, -2.0 * i as f32),
        ));
        h.step();
    }
    press(&mut h, start + egui::vec2(12.0, -8.0), false);
    settle(&mut h);
    let b = &h.state().session.body;
    let moved = b.point.expect("still a point");
    assert!(!b.dragging_point);
    assert_ne!(moved, first, "the drag moved the point");
    // The body did not turn: the drag was the point's.
    assert_eq!((b.yaw, b.pitch), (0.6, 0.4));
    let after = b.metamer.clone().unwrap().unwrap();
    assert_eq!(after.solution.status, Status::Converged);
    assert_ne!(after.solution.values, before.solution.values);
    let seen = b.seen.clone().unwrap();
    for (a, p) in seen.achieved(&after.solution.values).0.iter().zip(&moved) {
        assert!((a - p).abs() <= after.solution.threshold, "{a} vs {p}");
    }
}

#[test]
fn body_centre_solves_the_metamer_at_the_centre_once_the_body_is_shown() {
    let mut h = harness_with(
        Exec::Inline,
        StartOptions {
            tab: Some(Tab::Body),
            body_centre: true,
            ..Default::default()
        },
    );
    settle(&mut h);
    let b = &h.state().session.body;
    let body = b.shown.clone().expect("a body").0;
    let point = b.point.expect("the centre was picked");
    let n = body.vertices.len() as f64;
    // The centre of the body shown first (the coarse one), inside the exact one too.
    assert!(point.iter().all(|v| v.is_finite()));
    assert!(
        (0..3).all(|k| {
            let (lo, hi) = body
                .vertices
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v[k]), hi.max(v[k]))
                });
            point[k] > lo && point[k] < hi
        }),
        "{point:?} of {n} vertices"
    );
    assert!(!b.centre_on_show, "done once");
    let m = b.metamer.clone().unwrap().unwrap();
    assert_eq!(m.solution.status, Status::Converged);
}

#[test]
fn scrolling_over_the_body_zooms_it() {
    let mut h = body_of_a_patch();
    let rect = h.state().session.body.drawn_at.unwrap();
    h.event(egui::Event::PointerMoved(rect.center()));
    h.step();
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Line,
        delta: egui::vec2(0.0, 3.0),
        phase: egui::TouchPhase::Move,
        modifiers: egui::Modifiers::NONE,
    });
    settle(&mut h);
    let zoom = h.state().session.body.zoom;
    assert!(zoom > 1.05, "zoom {zoom}");
}

#[test]
fn in_cielab_a_click_still_gives_a_metamer_of_both_colours() {
    let mut h = body_of_a_patch();
    h.get_by_value("response space").click();
    h.run();
    h.get_by_label("CIELAB").click();
    settle(&mut h);
    assert_eq!(h.state().session.body.space, BodySpace::Lab);
    let rect = h.state().session.body.drawn_at.unwrap();
    click_at(&mut h, rect.center());
    let b = &h.state().session.body;
    let point = b.point.expect("a point");
    let m = b.metamer.clone().unwrap().unwrap();
    assert_eq!(m.solution.status, Status::Converged);
    // The point is a colour of the second viewing (taken back from CIELAB), and the metamer has it.
    let seen = b.seen.clone().unwrap();
    for (a, p) in seen.achieved(&m.solution.values).0.iter().zip(&point) {
        assert!((a - p).abs() <= m.solution.threshold, "{a} vs {p}");
    }
}

#[test]
fn the_reference_methods_appear_in_the_body_once_compare_has_them() {
    use metamer::core::methods::Method;
    let mut h = harness();
    h.state_mut().session.compare.cache_dir = None;
    h.state_mut().session.compare.methods = Method::all()
        .into_iter()
        .filter(|m| !matches!(m, Method::Jakob2019Table(_)))
        .collect();
    let (x, y) = patch_centre(&h, "purplish blue");
    click_pixel(&mut h, x, y);
    open_body_view(&mut h);
    h.get_by_label_contains("open Compare for this pick");
    h.get_by_label("Compare").click();
    h.run();
    open_body_view(&mut h);
    h.get_by_label_contains("the reference methods (from Compare)");
    let shown = h.state().session.compare.shown.clone().unwrap();
    for row in &shown.comparison.rows {
        assert!(
            h.get_all_by_label_contains(&row.method).count() >= 1,
            "{} is not listed",
            row.method
        );
    }
}

#[test]
fn another_light_recomputes_the_body() {
    let mut h = harness();
    open_body_view(&mut h);
    let (x, y) = patch_centre(&h, "purplish blue");
    click_pixel(&mut h, x, y);
    let f11 = h.state().session.body.shown.clone().unwrap().0;
    h.get_by_value("f11").click();
    settle(&mut h);
    h.get_by_label("a").click();
    settle(&mut h);
    let key = h.state().session.body.key.clone().unwrap();
    assert!(key.2.contains("under a"), "{}", key.2);
    let a = h.state().session.body.shown.clone().unwrap().0;
    // Incandescent light is closer to daylight than the tri-band fluorescent: a smaller body.
    assert!(a.volume < f11.volume, "{} vs {}", a.volume, f11.volume);
}

#[test]
fn an_unreachable_pick_shows_no_body_and_says_why() {
    let mut h = harness();
    h.state_mut().session.saved.choices.constraints =
        vec![ConstraintChoice::Box { lo: 0.0, hi: 0.3 }];
    h.state_mut().command(Command::SettingsChanged);
    settle(&mut h);
    open_body_view(&mut h);
    let (x, y) = patch_centre(&h, "white 9.5 (.05 D)");
    click_pixel(&mut h, x, y);
    let (body, _) = h.state().session.body.shown.clone().unwrap();
    assert_eq!(body.status, BodyStatus::Infeasible);
    assert!(body.vertices.is_empty());
    h.get_by_label_contains("mismatch body: infeasible");
}

#[test]
fn leaving_the_view_cancels_the_body() {
    let mut h = harness_with(Exec::Threads, StartOptions::default());
    wait_for_load(&mut h);
    open_body_view(&mut h);
    let (x, y) = patch_centre(&h, "purplish blue");
    click_pixel(&mut h, x, y);
    h.step();
    h.get_by_label("Explore").click();
    h.step();
    h.step();
    let b = &h.state().session.body;
    assert!(!b.busy() && b.shown.is_none() && b.key.is_none());
}
