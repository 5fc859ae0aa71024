//! `cargo bench --bench methods`: every reference method at its default setting on the 24
//! ColorChecker colours (reflectance under D65, linear sRGB), prepared once outside the timing.
//! Criterion reports the time for all 24; divide by 24 for the time per colour. The Jakob table is
//! built in memory (not from the cache) before its measurement.

// criterion_group! defines an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use metamer::core::methods::{Frame, Method, Preparation};
use metamer::core::spectra::builtin::reflectances;
use std::hint::black_box;

fn methods(c: &mut Criterion) {
    let frame = Frame::new().unwrap();
    let targets: Vec<_> = reflectances("colorchecker")
        .unwrap()
        .on_grid(frame.grid())
        .values
        .iter()
        .map(|r| frame.target_of(r))
        .collect();
    let mut group = c.benchmark_group("colorchecker_24");
    for method in Method::all() {
        let prepared = method.prepare(&frame, &Preparation::default()).unwrap();
        group.bench_function(method.name(), |b| {
            b.iter(|| {
                for t in &targets {
                    black_box(prepared.recover(black_box(t)).unwrap());
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, methods);
criterion_main!(benches);
