//! `cargo bench --bench envelope`: the metamer envelope at the 81 wavelengths of the default grid
//! (380–780 nm, 5 nm) for ColorChecker patches as reflectances under D65, linear-sRGB curves:
//! 162 linear programmes per envelope. Under box:0,1 + slope:0.05 (the case), box:0,1
//! alone, and box:0,1 with 40 nm window means.

// criterion_group! defines an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use metamer::core::metamers::envelope;
use metamer::core::solve::Settings;
use metamer::core::spectra::builtin::reflectances;
use std::hint::black_box;

fn envelopes(c: &mut Criterion) {
    for (name, constraints, window) in [
        ("envelope_81_box_slope", vec!["box:0,1", "slope:0.05"], None),
        ("envelope_81_box", vec!["box:0,1"], None),
        ("envelope_81_box_window40", vec!["box:0,1"], Some(40.0)),
    ] {
        let setup = Settings {
            mode: "reflectance:d65".into(),
            constraints: constraints.iter().map(|s| s.to_string()).collect(),
            ..Settings::default()
        }
        .prepare()
        .unwrap();
        let patches = reflectances("colorchecker")
            .unwrap()
            .on_grid(&setup.settings.grid);
        // Patch 2 (light skin) and patch 13 (blue): a dull and a saturated colour.
        let targets: Vec<_> = [1, 12]
            .iter()
            .map(|&k| setup.space.target_of(&patches.values[k]))
            .collect();
        let mut group = c.benchmark_group(name);
        group.sample_size(30);
        for (k, t) in [1, 12].iter().zip(&targets) {
            group.bench_function(format!("patch_{}", k + 1), |b| {
                b.iter(|| black_box(envelope(&setup.system, black_box(t), window).unwrap()))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, envelopes);
criterion_main!(benches);
