//! The Mismatch body view driven as a person would: the body appears for a pick, a click inside
//! it gives the metamer that lands there, another light recomputes it, an empty body says why,
//! and leaving the view cancels the work.

use super::common::*;

use egui_kittest::kittest::Queryable;
use metamer::app::jobs::job::Exec;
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
    let metamer = h
        .state()
        .session
        .body
        .metamer
        .clone()
        .expect("solved")
        .expect("no error");
    assert_eq!(metamer.status, Status::Converged, "{:?}", metamer.status);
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
