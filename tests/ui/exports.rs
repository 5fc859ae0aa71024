//! The explorer's export menu: slices, cubes and the selection written from the UI, with progress
//! and cancel.

use super::common::*;
use egui_kittest::kittest::Queryable;
use metamer::app::jobs::job::Exec;
use metamer::app::state::session::Selection;
use metamer::app::StartOptions;

#[test]
fn the_export_menu_writes_slices_cubes_and_the_selection() {
    use metamer::app::state::command::Command;
    use metamer::app::state::features::ExportKind;
    let mut h = harness();
    // The menu lists every export; the CSV needs a selection first.
    h.get_by_label("💾 Export").click();
    h.run();
    for kind in ExportKind::ALL {
        h.get_by_label(kind.label());
    }
    let dir = out_dir("export");
    // (The native dialog cannot be driven headless: the path it would return is sent directly.)
    // With nothing selected, the CSV is refused with a message.
    h.state_mut().session.selection = Selection::None;
    h.state_mut().apply(Command::ExportTo(
        ExportKind::SelectionCsv,
        dir.join("none.csv"),
    ));
    h.run();
    let notice = h.state().session.notice.clone().unwrap();
    assert!(
        notice.error && notice.text.contains("pick a pixel"),
        "{notice:?}"
    );
    assert!(!dir.join("none.csv").exists());

    h.get_by_label("Slices").click();
    h.run();
    let wavelengths = h.state().session.saved.view.slice_wavelengths.clone();
    h.state_mut().apply(Command::ExportTo(
        ExportKind::SlicesPng { sixteen: true },
        dir.join("slices"),
    ));
    h.run();
    let text = h.state().session.notice.clone().unwrap().text;
    assert!(
        text.starts_with(&format!("wrote {} slice PNGs", wavelengths.len())),
        "{text}"
    );
    // The status counts the CLI prints for the same settings and image (issue 36, item 10: the
    // export said only how many files it wrote).
    {
        let s = &h.state().session;
        let setup = s.setup.as_ref().unwrap();
        let never = std::sync::atomic::AtomicBool::new(false);
        let control = metamer::core::solve::Control {
            cancel: &never,
            progress: &|_| {},
        };
        let core = metamer::core::image::slices::compute_slices(
            setup,
            &s.image,
            &wavelengths,
            1,
            &control,
        )
        .unwrap();
        let counts = format!("{} pixels, {}", core.counts.total(), core.counts.summary());
        assert!(text.ends_with(&counts), "{text} — the CLI's: {counts}");
    }
    let (w, hh) = (
        h.state().session.image.width as u32,
        h.state().session.image.height as u32,
    );
    for nm in &wavelengths {
        let img = image::open(dir.join("slices").join(format!("slice_{nm}nm.png"))).unwrap();
        assert_eq!(
            (img.width(), img.height()),
            (w, hh),
            "full resolution, not the view's"
        );
        assert!(img.as_luma16().is_some());
    }

    h.state_mut().apply(Command::ExportTo(
        ExportKind::CubeEnvi,
        dir.join("cube.hdr"),
    ));
    h.run();
    let raw = std::fs::metadata(dir.join("cube.raw")).unwrap().len();
    assert_eq!(raw, (w * hh) as u64 * 81 * 4);
    h.state_mut()
        .apply(Command::ExportTo(ExportKind::CubeExr, dir.join("cube.exr")));
    h.run();
    assert!(
        h.state()
            .session
            .notice
            .clone()
            .unwrap()
            .text
            .starts_with("wrote"),
        "{:?}",
        h.state().session.notice
    );
    assert!(dir.join("cube.exr").exists());

    h.get_by_label("Explore").click();
    h.run();
    let (x, y) = patch_centre(&h, "dark skin");
    click_pixel(&mut h, x, y);
    h.state_mut().apply(Command::ExportTo(
        ExportKind::SelectionCsv,
        dir.join("pick.csv"),
    ));
    h.run();
    let csv = std::fs::read_to_string(dir.join("pick.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        format!("wavelength_nm,x{x}_y{y}")
    );
    // The pick's CSV is the spectrum the live run converged to (same core, same settings).
    let live: Vec<f64> = h
        .state()
        .session
        .live
        .as_ref()
        .unwrap()
        .state
        .values
        .clone();
    for (line, want) in csv.lines().skip(1).zip(&live) {
        let got: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
        assert!(
            (got - want).abs() <= 1e-6 * want.abs().max(1e-9),
            "{got} vs {want}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_export_shows_progress_and_cancel_leaves_nothing() {
    use metamer::app::state::command::Command;
    use metamer::app::state::features::ExportKind;
    let dir = out_dir("export-cancel");
    let path = dir.join("noise.png");
    let codes = metamer::core::image::synthetic::photo_like_codes(512, 512, 40, 1);
    image::RgbImage::from_raw(512, 512, codes)
        .unwrap()
        .save(&path)
        .unwrap();
    let mut h = harness_with(
        Exec::Threads,
        StartOptions {
            image: Some(path),
            ..Default::default()
        },
    );
    wait_for_load(&mut h);
    assert_eq!(h.state().session.image.width, 512);
    h.state_mut()
        .apply(Command::ExportTo(ExportKind::CubeExr, dir.join("cube.exr")));
    h.step();
    assert!(
        h.state().session.export.busy(),
        "exporting in the background"
    );
    h.get_by_label("Cancel export").click();
    for _ in 0..1000 {
        h.step();
        if !h.state().session.export.busy() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let s = &h.state().session;
    assert!(!s.export.busy());
    assert_eq!(
        s.notice.as_ref().map(|n| n.text.as_str()),
        Some("export cancelled: nothing was written")
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        [std::ffi::OsString::from("noise.png")],
        "no cube and no temporary"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
