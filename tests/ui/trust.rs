//! The explorer tells the truth on the inputs and settings that go wrong: a truncated photo, a
//! basis for which the paper's cycle diverges, a colour no reflectance can give.

use super::common::*;
use egui_kittest::kittest::Queryable;
use metamer::app::state::choices::{BasisChoice, ConstraintChoice};
use metamer::app::state::command::Command;
use metamer::core::solve::{Finish, Status};

#[test]
fn a_truncated_jpeg_is_refused_with_a_message() {
    let dir = std::env::temp_dir().join(format!("metamer-ui-jpeg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let img = image::RgbImage::from_fn(64, 64, |x, y| {
        image::Rgb([(x * 4) as u8, (y * 4) as u8, 90])
    });
    let whole = dir.join("whole.jpg");
    img.save(&whole).unwrap();
    let bytes = std::fs::read(&whole).unwrap();
    let cut = dir.join("cut.jpg");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let mut h = harness();
    let generation = h.state().session.image_generation;
    h.state_mut().apply(Command::LoadImage(cut));
    h.run();
    let s = &h.state().session;
    assert_eq!(s.image_generation, generation, "the current image stays");
    let notice = s.notice.as_ref().expect("a message");
    assert!(
        notice.error && notice.text.contains("truncated"),
        "{notice:?}"
    );
    h.get_by_label_contains("truncated");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_diverging_basis_says_diverged_and_offers_the_dual_basis() {
    let mut h = harness();
    {
        let c = &mut h.state_mut().session.saved.choices;
        c.basis = BasisChoice::Glassner;
        c.constraints = vec![];
    }
    h.state_mut().command(Command::SettingsChanged);
    h.run();
    let (x, y) = patch_centre(&h, "blue sky");
    click_pixel(&mut h, x, y);
    let live = &h.state().session.live.as_ref().unwrap().state;
    assert_eq!(live.status, Some(Status::Diverged));
    h.get_by_label("diverged");
    h.get_by_label_contains("The residual grew");
    h.get_by_label("Use the dual basis").click();
    h.run();
    assert!(h.state().session.saved.choices.dual_basis);
    let live = &h.state().session.live.as_ref().unwrap().state;
    assert_eq!(live.status, Some(Status::Converged));
    assert!(live.steps() <= 3, "one sweep: {} steps", live.steps());
}

#[test]
fn an_unreachable_pick_shows_the_nearest_reachable_spectrum() {
    let mut h = harness();
    h.state_mut().session.saved.choices.constraints =
        vec![ConstraintChoice::Box { lo: 0.0, hi: 1.0 }];
    h.state_mut().command(Command::SettingsChanged);
    h.run();
    let (x, y) = patch_centre(&h, "narrow 450 nm");
    click_pixel(&mut h, x, y);
    let s = &h.state().session;
    let live = &s.live.as_ref().unwrap().state;
    assert_eq!(
        (live.status, live.finish),
        (Some(Status::Infeasible), Finish::NearestReachable)
    );
    // The spectrum shown gives the nearest reachable colour, not wherever the cycle stopped.
    let setup = s.setup.as_ref().unwrap();
    let achieved = setup.space.achieved(&live.values).0;
    let nearest = &live.nearest.as_ref().unwrap().colour;
    for (a, n) in achieved.iter().zip(nearest) {
        assert!(
            (a - n).abs() <= 1e-6 * (1.0 + n.abs()),
            "{achieved:?} vs {nearest:?}"
        );
    }
    h.get_by_label_contains("the spectrum shown is the nearest reachable one");
}
