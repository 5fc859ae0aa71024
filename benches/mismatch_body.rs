//! `cargo bench --bench mismatch_body`: the metamer mismatch body of ColorChecker patches as
//! reflectances (box:0,1) under D65 with linear-sRGB curves, seen under F11 and under A, at the
//! default tolerance (1e-6 of the body's size) on the default 81-sample grid; what the explorer
//! does after a pick before it can draw the coarse body (load the second viewing, build the
//! problem with its reachability verdict, refine to [`COARSE_TOLERANCE`]); and a body under a
//! slope limit (box:0,1 + slope:0.05, 83-row programmes) at 1e-4.

// criterion_group! defines an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use metamer::core::metamers::body::{mismatch_body, BodyOptions, COARSE_TOLERANCE};
use metamer::core::metamers::body_setup::{body_problem, OtherViewing};
use metamer::core::solve::control::Control;
use metamer::core::solve::Settings;
use metamer::core::spectra::builtin::reflectances;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;

fn bodies(c: &mut Criterion) {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let patches = reflectances("colorchecker")
        .unwrap()
        .on_grid(&setup.settings.grid);
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    for light in ["f11", "a"] {
        let seen = OtherViewing {
            illuminant: Some(light.into()),
            response: None,
        }
        .space(&setup)
        .unwrap();
        let mut group = c.benchmark_group(format!("body_d65_to_{light}"));
        group.sample_size(10);
        // Patch 2 (light skin) and patch 13 (blue).
        for k in [1, 12] {
            let target = setup.space.target_of(&patches.values[k]);
            let problem = body_problem(&setup, &target, &seen, &[]).unwrap();
            group.bench_function(format!("patch_{}", k + 1), |b| {
                b.iter(|| {
                    black_box(mismatch_body(&problem, BodyOptions::default(), &control).unwrap())
                })
            });
        }
        group.finish();
    }
    let mut group = c.benchmark_group("body_after_pick");
    group.sample_size(20);
    let target = setup.space.target_of(&patches.values[1]);
    group.bench_function("coarse_patch_2_f11", |b| {
        b.iter(|| {
            let seen = OtherViewing {
                illuminant: Some("f11".into()),
                response: None,
            }
            .space(&setup)
            .unwrap();
            let problem = body_problem(&setup, &target, &seen, &[]).unwrap();
            let options = BodyOptions {
                tolerance: COARSE_TOLERANCE,
                ..BodyOptions::default()
            };
            black_box(mismatch_body(&problem, options, &control).unwrap())
        })
    });
    group.finish();
    let sloped = Settings {
        constraints: vec!["box:0,1".into(), "slope:0.05".into()],
        ..setup.settings.clone()
    }
    .prepare()
    .unwrap();
    let seen = OtherViewing {
        illuminant: Some("f11".into()),
        response: None,
    }
    .space(&sloped)
    .unwrap();
    let problem = body_problem(&sloped, &target, &seen, &[]).unwrap();
    let mut group = c.benchmark_group("body_slope");
    group.sample_size(10);
    group.bench_function("patch_2_f11_1e-4", |b| {
        let options = BodyOptions {
            tolerance: 1e-4,
            ..BodyOptions::default()
        };
        b.iter(|| black_box(mismatch_body(&problem, options, &control).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bodies);
criterion_main!(benches);
