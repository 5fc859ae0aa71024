//! Spectral images in the explorer: opened with their truth, picks and regions drawn beside it,
//! and the Error map view, driven as a person would.

use super::common::*;
use egui_kittest::kittest::Queryable;
use metamer::app::jobs::job::Exec;
use metamer::app::state::session::{Selection, Tab};
use metamer::app::StartOptions;
use metamer::core::image::spectral_cube::SpectrumKind;
use metamer::core::solve::Status;
use std::path::PathBuf;

fn ces99() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/cubes/ces99.hdr"
    ))
}

fn on_cube(pick: Option<(usize, usize)>) -> egui_kittest::Harness<'static, metamer::app::Explorer> {
    harness_with(
        Exec::Inline,
        StartOptions {
            image: Some(ces99()),
            pick,
            ..StartOptions::default()
        },
    )
}

#[test]
fn a_spectral_image_opens_with_its_truth_beside_a_pick() {
    let mut h = on_cube(Some((20, 10)));
    let s = &h.state().session;
    let cube = s.cube.clone().expect("the cube is kept as truth");
    assert_eq!(
        (cube.width, cube.height, cube.kind),
        (66, 54, SpectrumKind::Reflectance)
    );
    assert!(s.scene.is_none());
    assert_eq!((s.image.width, s.image.height), (66, 54));
    assert_eq!(s.selection, Selection::Pixel { x: 20, y: 10 });
    let live = &s.live.as_ref().expect("a live run").state;
    assert_eq!(live.status, Some(Status::Converged));
    // (20, 10) is in column 3, row 1 of the 6-pixel patches: CES15. Its truth is the CSV's.
    let ces = metamer::core::spectra::builtin::reflectances("cie2017-ces").unwrap();
    let expected: Vec<f32> = ces.columns[14].iter().map(|v| *v as f32).collect();
    assert_eq!(cube.spectrum(20, 10), expected);
    // The picture is the truth's colour: the target of the pick is the truth's target.
    h.get_by_label("truth: pixel (20, 10)");
    h.get_by_label_contains("a spectral image, 66 × 54 pixels, 81 bands");
    h.get_by_label("converged");
    // A region over two patches shows the truth's mean and spread beside the reconstruction's.
    drag_pixels(&mut h, (2, 2), (9, 4));
    h.run();
    h.get_by_label("region mean");
    h.get_by_label_contains("truth: region mean (");
    h.get_by_label("truth: region min–max");
}

#[test]
fn the_error_map_scores_every_pixel_as_the_core_does() {
    use metamer::core::image::cube_truth::CubeTruth;
    use metamer::core::report::evaluate::{evaluate, Recoverer};
    let mut h = on_cube(None);
    h.get_by_label("Error map").click();
    h.run();
    assert_eq!(h.state().session.saved.view.tab, Tab::ErrorMap);
    let map = h.state().session.error_map.map.as_ref().expect("a map");
    assert_eq!(map.scores.name, "paper");
    // The same numbers as the core's evaluation at the panel's settings.
    let s = &h.state().session;
    let setup = s.setup.clone().unwrap();
    let truth = CubeTruth::new(s.cube.clone().unwrap(), &setup.settings.grid).unwrap();
    let flag = std::sync::atomic::AtomicBool::new(false);
    let control = metamer::core::solve::Control {
        cancel: &flag,
        progress: &|_| {},
    };
    let core = evaluate(&truth, &[Recoverer::Paper(&setup)], "f11", &control).unwrap();
    let (ours, theirs) = (&map.scores, &core.methods[0]);
    assert_eq!(ours.maps[0], theirs.maps[0]);
    assert_eq!(ours.statuses, theirs.statuses);
    let mean = theirs.stats[0].mean;
    h.get_by_label_contains(&format!("paper: spectral RMSE: mean {mean:.4}"));
    h.get_by_label_contains("3564 converged");
    // The colour bar's top: the 95th percentile, where the scale saturates.
    h.get_by_label(&format!("≥ {:.3}", theirs.stats[0].p95));
    // Another metric: the same map's spectral angle, no new solve.
    h.get_by_value("spectral RMSE").click();
    h.run();
    h.get_by_label("spectral angle").click();
    h.run();
    let sam = theirs.stats[2].mean;
    h.get_by_label_contains(&format!("spectral angle: mean {sam:.4}"));
    // Another method: a new map, of smits1999.
    h.get_by_value("paper").click();
    h.run();
    h.get_by_label("smits1999").click();
    h.run();
    let map = h.state().session.error_map.map.as_ref().expect("a map");
    assert_eq!(map.scores.name, "smits1999");
    h.get_by_label_contains("smits1999: spectral angle: mean");
}

#[test]
fn the_error_map_asks_for_a_spectral_image_on_an_ordinary_one() {
    let mut h = harness();
    h.get_by_label("Error map").click();
    h.run();
    h.get_by_label_contains("Open a spectral image");
    assert!(h.state().session.error_map.job.is_none());
}

#[test]
fn a_folder_of_band_images_opens_by_drop_and_a_bad_cube_is_refused() {
    let dir = out_dir("bands");
    let bands = dir.join("scene");
    std::fs::create_dir_all(&bands).unwrap();
    for (b, nm) in [450, 550, 650].iter().enumerate() {
        let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(8, 6, |x, _| {
            image::Luma([(4000 * (b as u32 + 1) + 1000 * x) as u16])
        });
        img.save(bands.join(format!("scene_{nm}.png"))).unwrap();
    }
    let mut h = harness();
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(bands.clone())));
    h.run();
    let cube = h.state().session.cube.clone().expect("a cube");
    assert_eq!((cube.width, cube.height, cube.bands()), (8, 6, 3));
    assert_eq!(cube.spectrum(2, 0)[1], 10000.0 / 65535.0);
    // An ENVI header whose data does not add up: the message says why, the image stays.
    let hdr = dir.join("bad.hdr");
    std::fs::write(
        &hdr,
        "ENVI\nsamples = 4\nlines = 4\nbands = 2\ndata type = 4\nwavelength = {500, 600}\n",
    )
    .unwrap();
    std::fs::write(dir.join("bad.raw"), [0u8; 10]).unwrap();
    let generation = h.state().session.image_generation;
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(hdr)));
    h.run();
    let s = &h.state().session;
    assert_eq!(s.image_generation, generation);
    let notice = s.notice.as_ref().expect("a message");
    assert!(
        notice.error && notice.text.contains("holds 10 bytes"),
        "{notice:?}"
    );
}

#[test]
fn a_spectral_exr_opens_with_its_truth_and_its_error_map() {
    let exr = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/cubes/ohta1997_colorchecker.exr"
    ));
    let mut h = harness_with(
        Exec::Inline,
        StartOptions {
            image: Some(exr),
            pick: Some((2, 1)),
            ..StartOptions::default()
        },
    );
    let cube = h
        .state()
        .session
        .cube
        .clone()
        .expect("read by its spectra, not its preview");
    assert_eq!((cube.width, cube.height, cube.bands()), (6, 4, 16));
    h.get_by_label("truth: pixel (2, 1)");
    h.get_by_label("Error map").click();
    h.run();
    let map = h.state().session.error_map.map.as_ref().expect("a map");
    assert_eq!(map.scores.maps[0].len(), 24);
    // 400–700 nm inside the default grid: 20 samples outside are held, not scored.
    h.get_by_label_contains("24 converged");
}

#[test]
fn the_picture_follows_the_illuminant_so_a_pick_solves_the_truth_s_colour_under_it() {
    use metamer::core::image::cube_truth::CubeTruth;
    use metamer::core::spectra::space::Mode;
    let mut h = on_cube(Some((20, 10)));
    let before = h.state().session.image.linear(10 * 66 + 20);
    // The illuminant's combo box shows its value; A is tungsten light.
    h.get_by_value("d65").click();
    h.run();
    h.get_by_label("a").click();
    h.run();
    let s = &h.state().session;
    let setup = s.setup.clone().unwrap();
    assert_eq!(setup.settings.mode, "reflectance:a");
    assert_eq!(
        s.selection,
        Selection::Pixel { x: 20, y: 10 },
        "the pick is kept"
    );
    let after = s.image.linear(10 * 66 + 20);
    assert_ne!(before, after, "the picture is drawn under A");
    // The pick's target is the truth's colour under A, to the picture's f32 rounding.
    let truth = CubeTruth::new(s.cube.clone().unwrap(), &setup.settings.grid).unwrap();
    let mode = Mode::parse(&setup.settings.mode).unwrap();
    let seen = truth.spectrum_in_mode(10 * 66 + 20, &mode).unwrap();
    let expected = setup.space.target_of(&seen);
    let live = &s.live.as_ref().expect("the pick solved again").state;
    for (a, b) in live.target.0.iter().zip(&expected.0) {
        assert!(
            (a - b).abs() < 1e-6 * (1.0 + b.abs()),
            "{:?} vs {:?}",
            live.target,
            expected
        );
    }
    assert_eq!(live.status, Some(Status::Converged));
}

#[test]
fn a_radiance_hdr_picture_opens_as_an_rgb_image_not_as_a_cube() {
    let hdr = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fuzz/seeds/image/float.hdr"
    ));
    let h = harness_with(
        Exec::Inline,
        StartOptions {
            image: Some(hdr),
            ..StartOptions::default()
        },
    );
    let s = &h.state().session;
    assert!(s.cube.is_none());
    assert_eq!(
        s.image_path.as_ref().and_then(|p| p.file_name()).unwrap(),
        "float.hdr"
    );
    assert!(
        !s.notice.as_ref().is_some_and(|n| n.error),
        "{:?}",
        s.notice
    );
}
