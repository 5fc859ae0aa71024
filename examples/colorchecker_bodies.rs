//! `cargo run --release --no-default-features --example colorchecker_bodies`: the metamer
//! mismatch bodies of the 24 ColorChecker patches (reflectances, box:0,1, linear-sRGB curves
//! under D65) seen under F11, A, F2, the CIE LEDs B3 and RGB1, and by a camera (Sigma SD Merrill
//! under D65), at the default tolerance. Prints a markdown table: per viewing the median volume,
//! the median number of vertices and the median and largest time, and the patch with the largest
//! body.

use metamer::core::metamers::body::{mismatch_body, BodyOptions, BodyStatus};
use metamer::core::metamers::body_setup::{body_problem, OtherViewing};
use metamer::core::solve::control::Control;
use metamer::core::solve::Settings;
use metamer::core::spectra::builtin::reflectances;
use std::sync::atomic::AtomicBool;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into()],
        ..Settings::default()
    }
    .prepare()
    .expect("the settings are valid");
    let patches = reflectances("colorchecker")
        .expect("built in")
        .on_grid(&setup.settings.grid);
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    println!("| seen under | median volume | largest (patch) | median vertices | median / largest time, ms |");
    println!("|---|---:|---:|---:|---:|");
    for (label, illuminant, response) in [
        ("F11", Some("f11"), None),
        ("A", Some("a"), None),
        ("F2", Some("f2"), None),
        ("LED-B3", Some("led-b3"), None),
        ("LED-RGB1", Some("led-rgb1"), None),
        (
            "Sigma SD Merrill camera, D65",
            None,
            Some("sigma-sd-merrill"),
        ),
    ] {
        let seen = OtherViewing {
            illuminant: illuminant.map(str::to_string),
            response: response.map(str::to_string),
        }
        .space(&setup)
        .expect("the viewing loads");
        let (mut volumes, mut vertices, mut times) = (Vec::new(), Vec::new(), Vec::new());
        let mut largest = (0.0, 0);
        for (k, patch) in patches.values.iter().enumerate() {
            let target = setup.space.target_of(patch);
            let problem = body_problem(&setup, &target, &seen, &[]).expect("a problem");
            let body = mismatch_body(&problem, BodyOptions::default(), &control).expect("a body");
            assert_eq!(body.status, BodyStatus::Ok, "patch {}", k + 1);
            assert!(body.refined(), "patch {}", k + 1);
            if body.volume > largest.0 {
                largest = (body.volume, k + 1);
            }
            volumes.push(body.volume);
            vertices.push(body.vertices.len() as f64);
            times.push(body.elapsed.as_secs_f64() * 1e3);
        }
        let worst = times.iter().copied().fold(0.0, f64::max);
        println!(
            "| {label} | {:.3e} | {:.3e} ({}) | {:.0} | {:.0} / {:.0} |",
            median(volumes),
            largest.0,
            largest.1,
            median(vertices),
            median(times),
            worst
        );
    }
}
