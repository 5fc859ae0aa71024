//! Reflectance mode's frame for every CIE observer, against colour-science: the XYZ of each
//! built-in ColorChecker reflectance (and of the perfect reflector) under D65, A, FL11 and LED-B3,
//! as colour-science 0.4.7's `sd_to_XYZ` (ASTM E308) gives it, divided by 100
//! (`tests/data/observer_frames.csv`, written by `scripts/export_observer_frames.py`).
//!
//! The scale k = 1/∫I·ȳ must use the observer's own ȳ (src/core/spectra/luminance.rs): with the
//! 1931 ȳ for every observer, the 10° and 2015 observers' colours were 5–11 % off (issue 36).

use metamer::core::solve::{reconstruct, Settings, Status};
use metamer::core::spectra::builtin;
use metamer::core::spectra::delta_e_2000;
use metamer::core::spectra::Xyz;

const TABLE: &str = include_str!("../data/observer_frames.csv");

struct Row {
    observer: String,
    illuminant: String,
    patch: String,
    xyz: [f64; 3],
}

fn rows() -> Vec<Row> {
    TABLE
        .lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            Row {
                observer: f[0].into(),
                illuminant: f[1].into(),
                patch: f[2].into(),
                xyz: [f[3], f[4], f[5]].map(|v| v.parse().unwrap()),
            }
        })
        .collect()
}

fn setup(observer: &str, illuminant: &str) -> metamer::core::solve::Setup {
    Settings {
        response: observer.into(),
        mode: format!("reflectance:{illuminant}"),
        constraints: vec!["box:0,1".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

#[test]
fn every_observer_s_reflectance_frame_is_colour_science_s() {
    let checker = builtin::reflectances("colorchecker").unwrap();
    let rows = rows();
    assert_eq!(rows.len(), 4 * 4 * 25);
    let mut worst = (0.0f64, String::new());
    let mut worst_de = (0.0f64, String::new());
    for row in &rows {
        let setup = setup(&row.observer, &row.illuminant);
        let grid = setup.settings.grid;
        let rho = match checker.labels.iter().position(|l| *l == row.patch) {
            Some(c) => checker.select(&[c]).on_grid(&grid).values[0].clone(),
            None => vec![1.0; grid.len()],
        };
        // For an observer the target is its XYZ, and XYZ is reported in its own frame.
        let target = setup.space.target_of(&rho).0;
        let reported = setup.space.xyz_of(&target).0;
        let white = Xyz(setup.space.white.0);
        let de = delta_e_2000(Xyz(row.xyz).to_lab(white), Xyz(reported).to_lab(white));
        if de > worst_de.0 {
            worst_de = (
                de,
                format!("{} {} {}", row.observer, row.illuminant, row.patch),
            );
        }
        for (k, (got, want)) in target.iter().zip(&row.xyz).enumerate() {
            let d = (got - want).abs();
            if d > worst.0 {
                worst = (
                    d,
                    format!("{} {} {} ch {k}", row.observer, row.illuminant, row.patch),
                );
            }
        }
        assert!(
            de < 2e-2,
            "{} under {}, {}: Metamer {target:?}, colour-science {:?}, ΔE00 {de:.2e}",
            row.observer,
            row.illuminant,
            row.patch,
            row.xyz
        );
    }
    // ASTM E308 integrates 360–780 nm (the reflectance's first sample held below 380), the grid
    // 380–780: that range is the whole difference, at most 1.7e-4 (Z of white under D65, where
    // z̄ is largest below 380 nm), ΔE00 0.014. The 1931 ȳ for every observer was 5–11 % off.
    assert!(
        worst.0 < 2e-4,
        "largest difference {:.2e} at {}",
        worst.0,
        worst.1
    );
    eprintln!(
        "worst ΔE00 {:.2e} at {}; largest difference {:.2e} at {}",
        worst_de.0, worst_de.1, worst.0, worst.1
    );
}

#[test]
fn the_perfect_reflector_is_white_y_1_for_every_observer_and_converges_to_itself() {
    for row in rows().iter().filter(|r| r.patch == "perfect reflector") {
        let setup = setup(&row.observer, &row.illuminant);
        let ones = vec![1.0; setup.settings.grid.len()];
        let white = setup.space.achieved(&ones).0;
        assert!(
            (white[1] - 1.0).abs() < 1e-12,
            "{} {}: Y = {}",
            row.observer,
            row.illuminant,
            white[1]
        );
        assert_eq!(
            setup.settings.luminance, "channel:y_bar",
            "an observer's scale is its own ȳ"
        );
        let s = reconstruct(&metamer::core::spectra::Target(white), &setup).unwrap();
        assert_eq!(
            s.status,
            Status::Converged,
            "{} {}",
            row.observer,
            row.illuminant
        );
        let (lo, hi) = s
            .values
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
        // Where the observer under the light sees a sample, ρ ≡ 1 (white is a vertex of the
        // metamer set under the box); where it sees almost nothing (the 2015 observers below
        // 390 nm, F11's red tail at 1e-8 of the colour, LED-B3 below 400 nm) the sample is free
        // within the tolerance, and the least change leaves it near the cycle's own.
        let eff = &setup.space.effective.values;
        let weight = |i: usize| eff.iter().map(|c| c[i].abs()).sum::<f64>();
        let peak = (0..s.values.len()).map(weight).fold(0.0, f64::max);
        let seen: Vec<f64> = (0..s.values.len())
            .filter(|&i| weight(i) >= 1e-3 * peak)
            .map(|i| s.values[i])
            .collect();
        assert!(
            seen.iter().all(|v| (v - 1.0).abs() < 1e-4),
            "{} {}: ρ from {lo} to {hi}",
            row.observer,
            row.illuminant
        );
    }
}

#[test]
fn sets_that_are_not_observers_keep_the_cie_1931_scale_and_a_camera_may_choose_a_channel() {
    let srgb = setup("srgb", "d65");
    assert_eq!(srgb.settings.luminance, "cie1931");
    let camera = Settings {
        response: "sigma-sd-merrill".into(),
        mode: "reflectance:d65".into(),
        luminance: "channel:green".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    assert_eq!(camera.settings.luminance, "channel:green");
    let ones = vec![1.0; camera.settings.grid.len()];
    let white = camera.space.achieved(&ones).0;
    assert!(
        (white[1] - 1.0).abs() < 1e-12,
        "the green channel of white reads {}",
        white[1]
    );
}
