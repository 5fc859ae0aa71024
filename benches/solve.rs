//! `cargo bench --bench solve`: the paper's cycle on the 24 ColorChecker colours (D65, linear
//! sRGB, Base = response curves, S ≥ 0, relative ε = 1e-6), the setting of METHOD.md's measurements.
//! Criterion reports the time for all 24; divide by 24 for the time per colour. Also: the exact
//! solver on the 379 colours of the monochromatic stress sweep, and a batch of 20 000 colours in
//! one process and one thread (the seeded colours of `examples/batch_colours.rs`, as linear sRGB,
//! the defaults: emission, S ≥ 0), for the time per colour of a large batch without its files.
//! The `_batch` and `_lockstep` benches give the same colours to `reconstruct_many` at once, which
//! solves them two at a time in lockstep (`src/core/solve/lockstep.rs`), with the same results.

// criterion_group! defines an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use metamer::core::solve::{reconstruct, reconstruct_many, Settings};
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
    // The same 24 colours as one batch, solved in lockstep (`reconstruct_many`, one thread):
    // what an image or a batch file goes through.
    c.bench_function("cycle_nonneg_colorchecker_24_batch", |b| {
        b.iter(|| black_box(reconstruct_many(black_box(&targets), &setup)))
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

/// 20 000 colours, each 0.02 + 0.88·U(0, 1) per channel from the seed 2026 (as
/// `examples/batch_colours.rs` writes them), solved one after another with the default settings.
fn batch(c: &mut Criterion) {
    use metamer::core::spectra::srgb::LinearSrgb;
    use rand::{Rng, SeedableRng};
    let setup = Settings::default().prepare().unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(2026);
    let targets: Vec<_> = (0..20_000)
        .map(|_| {
            let rgb = std::array::from_fn(|_| 0.02 + 0.88 * rng.random::<f64>());
            setup.space.target_from_linear_srgb(LinearSrgb(rgb))
        })
        .collect();
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    group.bench_function("cycle_nonneg_20000", |b| {
        b.iter(|| {
            for t in &targets {
                black_box(reconstruct(black_box(t), &setup).unwrap());
            }
        })
    });
    // The same colours in batches of 256, each solved two at a time in lockstep
    // (`reconstruct_many`), one thread: what `--rgb-file` and the image engine do per chunk.
    group.bench_function("cycle_nonneg_20000_lockstep", |b| {
        b.iter(|| {
            for chunk in targets.chunks(256) {
                black_box(reconstruct_many(black_box(chunk), &setup));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, colorchecker, monochromatic, batch);
criterion_main!(benches);
