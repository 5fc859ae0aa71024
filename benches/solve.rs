//! `cargo bench --bench solve`: the paper's cycle on the 24 ColorChecker colours (D65, linear
//! sRGB, Base = response curves, S ≥ 0, relative ε = 1e-6), the setting of METHOD.md's measurements.
//! Criterion reports the time for all 24; divide by 24 for the time per colour. Also: the exact
//! solver on the 379 colours of the monochromatic stress sweep.

// criterion_group! defines an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use metamer::core::solve::{reconstruct, Settings};
use metamer::core::spectra::builtin::reflectances;
use std::hint::black_box;

fn colorchecker(c: &mut Criterion) {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let patches = reflectances("colorchecker")
        .unwrap()
        .on_grid(&setup.settings.grid);
    let targets: Vec<_> = patches
        .values
        .iter()
        .map(|r| setup.space.target_of(r))
        .collect();
    c.bench_function("cycle_nonneg_colorchecker_24", |b| {
        b.iter(|| {
            for t in &targets {
                black_box(reconstruct(black_box(t), &setup).unwrap());
            }
        })
    });
    let unconstrained = Settings {
        constraints: vec!["none".into()],
        ..setup.settings.clone()
    }
    .prepare()
    .unwrap();
    c.bench_function("cycle_none_colorchecker_24", |b| {
        b.iter(|| {
            for t in &targets {
                black_box(reconstruct(black_box(t), &unconstrained).unwrap());
            }
        })
    });
}

/// The monochromatic sweep of the stress suite (379 colours, every built-in response set, S ≥ 0)
/// with the exact solver: criterion reports the time for all of them.
fn monochromatic(c: &mut Criterion) {
    use metamer::core::report::stress::cases;
    // One prepared setup per case (the settings are built once, as for an image), then solves only.
    let sweep: Vec<_> = cases()
        .unwrap()
        .into_iter()
        .filter(|c| c.group == "monochromatic")
        .map(|c| {
            let settings = Settings {
                solver: "newton".into(),
                ..c.settings.clone()
            };
            (settings.prepare().unwrap(), c.target)
        })
        .collect();
    c.bench_function("newton_monochromatic_379", |b| {
        b.iter(|| {
            for (setup, target) in &sweep {
                black_box(reconstruct(black_box(target), setup).unwrap());
            }
        })
    });
}

criterion_group!(benches, colorchecker, monochromatic);
criterion_main!(benches);
