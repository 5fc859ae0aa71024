//! The explorer driven as a person would, through egui_kittest: clicks and drags on the real app.
//! Jobs run inline (synchronously) unless a test needs real background threads.

use super::common::*;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use metamer::app::jobs::job::Exec;
use metamer::app::state::session::{Saved, Selection, Tab};
use metamer::app::{Explorer, StartOptions};
use metamer::core::solve::Status;

#[test]
fn picking_a_pixel_shows_its_spectrum() {
    let mut h = harness();
    let (x, y) = patch_centre(&h, "blue sky");
    click_pixel(&mut h, x, y);
    let s = &h.state().session;
    assert_eq!(s.selection, Selection::Pixel { x, y });
    let live = &s.live.as_ref().expect("a live run").state;
    assert_eq!(live.status, Some(Status::Converged));
    assert!(
        live.values.iter().any(|&v| v > 0.01),
        "a non-trivial spectrum"
    );
    // The spectrum and the truth are in the plot's legend; the swatches show ΔE.
    h.get_by_label_contains("S after step");
    h.get_by_label("truth: blue sky");
    h.get_by_label_contains("ΔE₀₀");
    h.get_by_label("converged");
}

#[test]
fn changing_a_constraint_re_solves() {
    let mut h = harness();
    let before = h.state().session.settings_generation;
    h.get_by_label("➕ add constraint").click();
    h.run();
    h.get_by_label("slope limit").click();
    h.run();
    let s = &h.state().session;
    assert_eq!(s.settings_generation, before + 1);
    let setup = s.setup.as_ref().expect("valid settings");
    let specs = setup.system.constraint.specs();
    assert_eq!(specs[0], "box:0,1", "the default: a reflectance in [0, 1]");
    assert!(
        specs.len() == 2 && specs[1].starts_with("slope:"),
        "{specs:?}"
    );
    let live = &s.live.as_ref().expect("re-run").state;
    assert!(
        live.values.iter().all(|&v| (0.0..=1.0 + 1e-9).contains(&v)),
        "the new chain holds"
    );
    assert!(live.status.is_some());
    // Removing it goes back to the default chain.
    h.get_all_by_label("✖").last().unwrap().click();
    h.run();
    let specs = h
        .state()
        .session
        .setup
        .as_ref()
        .unwrap()
        .system
        .constraint
        .specs();
    assert_eq!(specs, ["box:0,1"]);
}

#[test]
fn reset_step_and_play_drive_the_run() {
    let mut h = harness();
    h.get_by_label("⟲ Reset").click();
    h.run();
    let steps = |h: &Harness<'_, Explorer>| h.state().session.live.as_ref().unwrap().state.steps();
    assert_eq!(steps(&h), 0);
    h.get_by_label("⏭ Step").click();
    h.run();
    assert_eq!(steps(&h), 1);
    h.get_by_label("⏭ Step").click();
    h.run();
    assert_eq!(steps(&h), 2);
    let live = &h.state().session.live.as_ref().unwrap().state;
    assert_eq!(
        live.correction.map(|c| c.0),
        Some(1),
        "the second step corrects channel 1 (G)"
    );
    h.get_by_label_contains("last correction k·Base_g");
    // Between steps the run waits, and says so (not "running").
    h.get_by_label("paused");
    h.get_by_label("▶ Play").click();
    h.run();
    let live = &h.state().session.live.as_ref().unwrap().state;
    assert_eq!(live.status, Some(Status::Converged));
    assert!(live.steps() > 2);
    assert_eq!(
        live.trace.len(),
        live.steps() + 1,
        "one trace point per step, plus the start"
    );
}

#[test]
fn a_region_is_solved_and_summarised() {
    let mut h = harness();
    let (x, y) = patch_centre(&h, "red");
    drag_pixels(&mut h, (x - 30, y - 10), (x + 30, y + 10));
    let s = &h.state().session;
    let Selection::Region(rect) = s.selection else {
        panic!("no region: {:?}", s.selection)
    };
    assert!(rect.width >= 55 && rect.height >= 18, "{rect:?}");
    let r = s.region.as_ref().expect("the region was solved");
    assert_eq!(r.outcomes.len(), rect.area());
    assert_eq!(r.counts.total(), rect.area());
    h.get_by_label("region mean");
    h.get_by_label("region min–max");
    h.get_by_label_contains("distinct colours");
    // Its swatches and ΔE are means, and say so (issue 36, item 12).
    assert!(shows(&h, "mean target"));
    assert!(shows(&h, "mean spectrum's colour"));
    assert!(shows(&h, "ΔE₀₀ of the means"));
}

#[test]
fn a_large_region_shows_progress_and_can_be_cancelled() {
    // A noisy 384×384 image: ~147 000 distinct colours, several seconds of work in a debug build.
    let dir = std::env::temp_dir().join(format!("metamer-ui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("noise.png");
    let mut seed = 12345u32;
    let img = image::RgbImage::from_fn(384, 384, |_, _| {
        let mut next = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 24) as u8
        };
        image::Rgb([next(), next(), next()])
    });
    img.save(&path).unwrap();
    let mut h = harness_with(
        Exec::Threads,
        StartOptions {
            image: Some(path),
            ..Default::default()
        },
    );
    wait_for_load(&mut h);
    assert_eq!(h.state().session.image.width, 384);
    drag_pixels(&mut h, (0, 0), (383, 383));
    assert!(
        h.state().session.region_job.is_some(),
        "solving in the background"
    );
    h.get_by_label("Cancel").click();
    for _ in 0..500 {
        h.step();
        if h.state().session.region_job.is_none() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let s = &h.state().session;
    assert!(s.region_job.is_none(), "the job stopped");
    assert!(s.region.is_none());
    assert_eq!(
        s.notice.as_ref().map(|n| n.text.as_str()),
        Some("region cancelled")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_slices_are_shown() {
    let mut h = harness();
    h.get_by_label("Slices").click();
    h.run();
    let s = &h.state().session;
    assert_eq!(s.saved.view.tab, Tab::Slices);
    let slices = s.slices.slices.as_ref().expect("slices computed");
    assert_eq!(
        slices.stride, 2,
        "tiles refined to the view's resolution, ≤ 512 px across"
    );
    let single = s.slice_single.slices.as_ref().expect("the large slice");
    assert_eq!(
        single.stride, 1,
        "the large slice at all of the 620×520 scene"
    );
    // A large image's slices are computed at most 1024 (the large one) or 512 (the tiles) pixels
    // along the longer side; exports write it whole.
    use metamer::app::jobs::slices::{view_stride, SLICE_GRID_SIDE, SLICE_VIEW_SIDE};
    assert_eq!(view_stride(4096, 2048, SLICE_VIEW_SIDE), 4);
    assert_eq!(view_stride(4096, 2048, SLICE_GRID_SIDE), 8);
    assert_eq!(view_stride(1024, 700, SLICE_VIEW_SIDE), 1);
    assert_eq!(
        slices.wavelengths_nm,
        [400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0]
    );
    for nm in [400, 450, 500, 550, 600, 650, 700] {
        h.get_by_label(&format!("slice {nm} nm"));
    }
    h.get_by_label("large slice");
    assert!(s.slice_single.slices.is_some());
    // The grey rendering is a click away, and the cache is not recomputed for it.
    let generation = h.state().session.slices.generation;
    h.get_by_label("grey").click();
    h.run();
    assert!(!h.state().session.saved.view.slice_tint);
    assert_eq!(h.state().session.slices.generation, generation);
}

#[test]
fn a_bad_file_gives_a_message_and_the_image_stays() {
    let mut h = harness();
    let dir = std::env::temp_dir().join(format!("metamer-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("broken.png");
    std::fs::write(&path, b"this is not a PNG").unwrap();
    let generation = h.state().session.image_generation;
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(path)));
    h.run();
    let s = &h.state().session;
    assert_eq!(s.image_generation, generation, "the current image stays");
    assert!(s.scene.is_some());
    let notice = s.notice.as_ref().expect("a message");
    assert!(
        notice.error && notice.text.contains("broken.png: cannot read the image"),
        "{notice:?}"
    );
    h.get_by_label_contains("cannot read the image");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_setting_is_shown_and_nothing_panics() {
    let mut h = harness();
    h.state_mut().session.saved.choices.basis =
        metamer::app::state::choices::BasisChoice::Gaussians(vec![
            (600.0, 30.0),
            (550.0, 30.0),
            (550.0, 30.0),
        ]);
    h.state_mut()
        .command(metamer::app::state::command::Command::SettingsChanged);
    h.run();
    let s = &h.state().session;
    assert!(s.setup.is_err());
    assert!(s.live.is_none());
    // Shown in the settings panel and in the status bar.
    assert!(h.get_all_by_label_contains("collinear").count() >= 1);
}

#[test]
fn settings_persist_as_json() {
    let mut saved = Saved::default();
    saved
        .choices
        .constraints
        .push(metamer::app::state::choices::ConstraintChoice::Smooth { sigma_nm: 12.0 });
    saved.view.slice_wavelengths = vec![450.0, 550.0];
    let text = serde_json::to_string(&saved).unwrap();
    let back: Saved = serde_json::from_str(&text).unwrap();
    assert_eq!(back, saved);
}

#[test]
fn the_exact_solver_can_be_chosen_and_agrees_with_the_core() {
    let mut h = harness();
    // The solver's combo box shows its current value.
    h.get_by_value("cycle").click();
    h.run();
    h.get_by_label("newton").click();
    h.run();
    let s = &h.state().session;
    assert_eq!(s.saved.choices.solver, "newton");
    let live = &s.live.as_ref().expect("the pick re-solved").state;
    assert!(live.exact);
    assert_eq!(live.status, Some(Status::Converged));
    // The same spectrum the core (and so the CLI) gives for these settings.
    let setup = s.setup.as_ref().unwrap();
    let Selection::Pixel { x, y } = s.selection else {
        panic!()
    };
    let target = setup
        .space
        .target_from_linear_srgb(s.image.pixel(x, y).unwrap());
    let direct = metamer::core::solve::reconstruct::reconstruct(&target, setup).unwrap();
    assert_eq!(direct.values, live.values);
    h.get_by_label_contains("solved in one go");
}

#[test]
fn an_unreachable_pick_says_infeasible_and_shows_the_nearest_colour() {
    let mut h = harness();
    // A [0, 1] reflectance cannot send back the light of a narrow 450 nm band at this luminance.
    h.state_mut().session.saved.choices.constraints =
        vec![metamer::app::state::choices::ConstraintChoice::Box { lo: 0.0, hi: 1.0 }];
    h.state_mut()
        .command(metamer::app::state::command::Command::SettingsChanged);
    h.run();
    let (x, y) = patch_centre(&h, "narrow 450 nm");
    click_pixel(&mut h, x, y);
    let live = &h.state().session.live.as_ref().unwrap().state;
    assert_eq!(live.status, Some(Status::Infeasible));
    let nearest = live.nearest.as_ref().expect("the nearest reachable colour");
    assert!(nearest.distance_lower_bound > live.threshold);
    h.get_by_label("infeasible");
    h.get_by_label_contains("unreachable under this constraint");
}

#[test]
fn compare_overlays_every_method_for_the_pick() {
    use metamer::core::methods::Method;
    let mut h = harness();
    // Every method, with a small Jakob table so that a debug build prepares it quickly, in memory
    // (a test does not write into the user's cache).
    h.state_mut().session.compare.cache_dir = None;
    h.state_mut().session.compare.methods = Method::all()
        .into_iter()
        .map(|m| match m {
            Method::Jakob2019Table(_) => Method::Jakob2019Table(8),
            m => m,
        })
        .collect();
    h.get_by_label("Compare").click();
    h.run();
    let shown = h
        .state()
        .session
        .compare
        .shown
        .clone()
        .expect("a comparison");
    let c = &shown.comparison;
    let failures = h.state().session.compare.failures.clone();
    assert!(failures.is_empty(), "{failures:?}");
    // Every method, and the paper's method at the panel's settings (box:0,1, not a preset).
    assert_eq!(c.rows.len(), Method::all().len() + 1);
    // The start pick is a ColorChecker patch: the truth is known and every row has an RMSE.
    assert!(c.truth.is_some());
    for row in &c.rows {
        assert!(
            h.get_all_by_label(&row.method).count() >= 1,
            "{} is not shown",
            row.method
        );
        assert!(row.rmse.is_some() && row.time_s > 0.0, "{}", row.method);
    }
    // A closed-form method has an error, not a convergence (issue 36, item 12: otsu2018 read
    // "converged" at ΔE00 1.09); the paper's cycle iterates and has one.
    for (method, iterative) in [
        ("otsu2018", false),
        ("smits1999", false),
        ("mallett2019", false),
    ] {
        let row = c.rows.iter().find(|r| r.method == method).expect(method);
        assert_eq!(row.iterative, iterative, "{method}");
    }
    assert!(c
        .rows
        .iter()
        .any(|r| r.method.starts_with("paper") && r.iterative));
    assert!(shows(&h, "closed form"));
    // The exact methods match the colour.
    let de = |name: &str| c.rows.iter().find(|r| r.method == name).unwrap().de2000;
    assert!(de("paper-newton") < 1e-6 && de("smits1999") < 1e-6);
    // Picking another patch re-compares with the methods prepared once.
    let prepared = h.state().session.compare.prepared.clone().unwrap();
    let (x, y) = patch_centre(&h, "blue sky");
    click_pixel(&mut h, x, y);
    h.run();
    let s = &h.state().session;
    assert!(std::sync::Arc::ptr_eq(
        &prepared,
        s.compare.prepared.as_ref().unwrap()
    ));
    let now = s.compare.shown.as_ref().unwrap();
    assert_eq!(
        now.pixel,
        (x, y),
        "the header and the rows describe the new pick"
    );
    assert_eq!(now.truth_name.as_deref(), Some("blue sky"));
    assert_ne!(now.comparison.rgb, c.rgb);
    // Settings that are not a preset join the comparison as `paper-settings`, and follow the panel.
    h.get_by_label("➕ add constraint").click();
    h.run();
    h.get_by_label("slope limit").click();
    h.run();
    let shown = h.state().session.compare.shown.clone().unwrap();
    let c = &shown.comparison;
    assert_eq!(c.rows.len(), Method::all().len() + 1);
    let own = &c.rows[0];
    assert_eq!(own.method, "paper-settings");
    assert!(
        own.settings.contains("constraint=box:0,1+slope:"),
        "{}",
        own.settings
    );
    assert!(own.range.0 >= 0.0 && own.range.1 <= 1.0);
}

#[test]
fn cancelling_the_preparation_waits_for_the_next_pick() {
    use metamer::app::state::command::Command;
    let mut h = harness_with(Exec::Threads, StartOptions::default());
    h.state_mut().session.compare.cache_dir = None;
    // A large table: its generation is still running when the cancel comes.
    h.state_mut().session.compare.methods =
        vec![metamer::core::methods::Method::Jakob2019Table(48)];
    h.get_by_label("Compare").click();
    for _ in 0..3 {
        h.step();
    }
    assert!(h.state().session.compare.prepare_job.is_some(), "preparing");
    h.state_mut().command(Command::CancelCompare);
    // Wait (bounded) for the worker to notice.
    for _ in 0..600 {
        h.step();
        if h.state().session.compare.prepare_job.is_none() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let s = &h.state().session;
    assert!(s.compare.prepare_job.is_none(), "the preparation stopped");
    assert!(s.compare.prepared.is_none() && s.compare.declined);
    // Nothing restarts by itself, not even when a setting changes.
    h.state_mut().session.saved.choices.rel_eps = 1e-5;
    h.state_mut().command(Command::SettingsChanged);
    for _ in 0..3 {
        h.step();
    }
    assert!(h.state().session.compare.prepare_job.is_none());
    // A pick tries again.
    h.state_mut().command(Command::Pick { x: 60, y: 160 });
    for _ in 0..3 {
        h.step();
    }
    assert!(
        h.state().session.compare.prepare_job.is_some(),
        "retried on a pick"
    );
    h.state_mut().command(Command::CancelCompare);
}

#[test]
fn the_plausible_preset_is_one_click() {
    use metamer::core::methods::paper::{PLAUSIBLE_BASIS, PLAUSIBLE_CONSTRAINTS};
    let mut h = harness();
    h.get_by_label("Plausible preset").click();
    h.run();
    let s = &h.state().session;
    let settings = s.saved.choices.to_settings();
    assert_eq!(settings.basis, PLAUSIBLE_BASIS);
    assert_eq!(settings.constraints, PLAUSIBLE_CONSTRAINTS);
    assert_eq!(settings.mode, "reflectance:d65");
    let live = s.live.as_ref().expect("the pick re-solves");
    assert_eq!(live.state.status, Some(Status::Converged));
    assert!(live.state.values.iter().all(|v| (0.0..=1.0).contains(v)));
}

/// Whether some text on screen contains `text` (labels beside a field included).
fn shows(h: &Harness<'_, Explorer>, text: &str) -> bool {
    h.query_all(
        egui_kittest::kittest::By::new()
            .label_contains(text)
            .include_labels(),
    )
    .next()
    .is_some()
}

/// Types `text` into the Slices tab's wavelength list (replacing it) and leaves the field.
fn type_wavelengths(h: &mut Harness<'_, Explorer>, text: &str) {
    let current = h
        .state()
        .session
        .saved
        .view
        .slice_wavelengths
        .iter()
        .map(|w| format!("{w}"))
        .collect::<Vec<_>>()
        .join(", ");
    h.get_all_by_value(&current).next().unwrap().focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    h.get_all_by_value(&current).next().unwrap().type_text(text);
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
}

/// Issue 36, item 9: a wavelength off the grid is refused with the reason, one between samples is
/// said to be interpolated, and a word is refused by name; the list stays as it was.
#[test]
fn slice_wavelengths_off_the_grid_are_refused_and_between_samples_said_to_be_interpolated() {
    let mut h = harness();
    h.get_by_label("Slices").click();
    h.run();
    let before = h.state().session.saved.view.slice_wavelengths.clone();
    type_wavelengths(&mut h, "452, 850");
    assert_eq!(h.state().session.saved.view.slice_wavelengths, before);
    assert!(shows(
        &h,
        "850 nm is outside the grid 380–780 nm: kept the last list"
    ));
    type_wavelengths(&mut h, "abc");
    assert_eq!(h.state().session.saved.view.slice_wavelengths, before);
    assert!(shows(&h, "`abc` is not a wavelength in nm"));
    type_wavelengths(&mut h, "452, 600");
    assert_eq!(
        h.state().session.saved.view.slice_wavelengths,
        [452.0, 600.0]
    );
    assert!(shows(
        &h,
        "452 nm lies between the grid's samples 450 and 455 nm: read by linear"
    ));
    assert!(!shows(&h, "not a wavelength"), "the refusal is gone");
}

/// Issue 36, item 6: where a fallback produced the spectrum, the headline, the convergence plot
/// and the spectrum's legend say which method produced what; the fallback can be switched off,
/// as the CLI's --no-fallback. (x̄ȳz̄ curves, emission, S ≥ 0: on the narrow 530 nm light the
/// cycle stalls, as the stress suite's 520 nm spike does.)
#[test]
fn a_fallback_is_named_where_its_spectrum_is_shown_and_can_be_switched_off() {
    use metamer::app::state::choices::ConstraintChoice;
    use metamer::app::state::command::Command;
    use metamer::core::solve::Finish;
    let mut h = harness();
    {
        let c = &mut h.state_mut().session.saved.choices;
        c.response = "cie1931-xyz".into();
        c.reflectance = false;
        c.constraints = vec![ConstraintChoice::NonNegative];
    }
    h.state_mut().command(Command::SettingsChanged);
    h.run();
    let (x, y) = patch_centre(&h, "narrow 530 nm");
    click_pixel(&mut h, x, y);
    let live = h
        .state()
        .session
        .live
        .as_ref()
        .expect("a live run")
        .state
        .clone();
    assert_eq!(
        (live.status, live.finish),
        (Some(Status::Converged), Finish::LeastChange)
    );
    // One verdict, said once: where the cycle stopped and what finished it.
    assert!(
        shows(&h, "the cycle stalled at relative"),
        "the headline names the stall"
    );
    assert!(shows(&h, "the least change to its spectrum finished it"));
    let fig = metamer::app::views::convergence::figure(&live, false);
    let names: Vec<&str> = fig.series.iter().map(|s| s.name.as_str()).collect();
    assert!(names.contains(&"the cycle's residual"), "{names:?}");
    assert!(
        names.contains(&"the least change to its spectrum: residual"),
        "{names:?}"
    );
    assert!(shows(
        &h,
        "S by the least change to its spectrum (the cycle stopped at step"
    ));
    // Off: the cycle's own spectrum, stalled, and said so.
    h.get_by_label("finish a stall").click();
    h.run();
    assert!(!h.state().session.saved.choices.fallback);
    let live = &h.state().session.live.as_ref().expect("re-solved").state;
    assert_eq!(
        (live.status, live.finish),
        (Some(Status::Stalled), Finish::Solver)
    );
    assert!(!shows(&h, "finished it"));
    assert!(shows(&h, "S after step"));
}

/// Issue 36, item 1 in the explorer: the scale's rule can be chosen (a camera's green channel),
/// and reaches the core's settings.
#[test]
fn the_reflectance_scale_can_be_chosen_per_response_set() {
    use metamer::app::state::command::Command;
    let mut h = harness();
    h.state_mut().session.saved.choices.response = "sigma-sd-merrill".into();
    h.state_mut().command(Command::SettingsChanged);
    h.run();
    let setup = h.state().session.setup.as_ref().unwrap();
    assert_eq!(
        setup.settings.luminance, "cie1931",
        "a camera keeps the 1931 ȳ by default"
    );
    h.get_by_value("auto").click();
    h.run();
    h.get_by_label("channel:green").click();
    h.run();
    let s = &h.state().session;
    assert_eq!(s.saved.choices.luminance, "channel:green");
    assert_eq!(
        s.setup.as_ref().unwrap().settings.luminance,
        "channel:green"
    );
    // The camera's white reads 1 on green.
    let setup = s.setup.as_ref().unwrap();
    let white = setup
        .space
        .achieved(&vec![1.0; setup.settings.grid.len()])
        .0;
    assert!((white[1] - 1.0).abs() < 1e-12, "{white:?}");
}
