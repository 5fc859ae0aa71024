//! `cargo run --release --no-default-features --example compute_limit`: how fast the paper's cycle
//! could be on this machine, for the table against the compute limit in docs/speed.md.
//!
//! 1. The work: the ColorChecker's 24 colours under the bench's settings (D65 reflectance, linear
//!    sRGB, Base = the curves, S ≥ 0, relative ε = 1e-6) are solved and their steps counted. A
//!    step over L samples and N channels is, per sample, one multiply-add (S + k·Base), the clamp
//!    (under S ≥ 0 a max alone: the step leaves out the min with +∞) and N multiply-adds (the
//!    sums): 2 + 1 + 2N floating-point operations, counting a multiply-add as two.
//! 2. The machine: the same kind of loop, a sum of products over L-long arrays that sit in the
//!    first-level cache, timed two ways: *scalar* (one running sum, added strictly in order, as a
//!    compiler must without licence to reassociate) and *SIMD* (interleaved sums, compiled for AVX2
//!    with FMA where the processor has them, as the solver's step is). Each is the
//!    median of 31 timings of 16 million values each, on arrays of
//!    80 values (a step's length: what one pass gets, call included) and of 2 048 (the steady rate).
//! 3. The limit: operations per colour ÷ throughput, scalar and SIMD; the solver's own time per
//!    colour is criterion's (`cargo bench --bench solve -- cycle_nonneg_colorchecker_24`, ÷ 24).

use metamer::core::solve::Settings;
use metamer::core::spectra::builtin::reflectances;
use multiversion::multiversion;
use std::hint::black_box;
use std::time::Instant;

/// Σ aᵢ·bᵢ with one running sum, in order.
fn scalar_dot(a: &[f64], b: &[f64]) -> f64 {
    let mut sum = 0.0;
    for (x, y) in a.iter().zip(b) {
        sum += x * y;
    }
    sum
}

/// Σ aᵢ·bᵢ in `LANES` interleaved sums (fused multiply-adds in the AVX2 + FMA clone).
#[multiversion(targets("x86_64+avx2+fma"))]
fn simd_dot<const LANES: usize>(a: &[f64], b: &[f64]) -> f64 {
    const FMA: bool = multiversion::target::selected_target!().supports_feature_str("fma");
    let mut acc = [0.0f64; LANES];
    for (x, y) in a.chunks_exact(LANES).zip(b.chunks_exact(LANES)) {
        for lane in 0..LANES {
            acc[lane] = if FMA {
                x[lane].mul_add(y[lane], acc[lane])
            } else {
                x[lane] * y[lane] + acc[lane]
            };
        }
    }
    acc.iter().sum()
}

/// Floating-point operations per second of `dot` on `len`-long arrays (2 per product).
fn throughput(dot: fn(&[f64], &[f64]) -> f64, len: usize) -> f64 {
    let a: Vec<f64> = (0..len).map(|i| 1.0 + i as f64 * 1e-3).collect();
    let b: Vec<f64> = (0..len).map(|i| 0.5 - i as f64 * 1e-4).collect();
    let passes = 16_000_000 / len;
    let mut rates: Vec<f64> = (0..31)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..passes {
                black_box(dot(black_box(&a), black_box(&b)));
            }
            (2 * len * passes) as f64 / start.elapsed().as_secs_f64()
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    rates[rates.len() / 2]
}

fn main() {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        ..Settings::default()
    }
    .prepare()
    .expect("the bench's settings");
    let patches = reflectances("colorchecker")
        .expect("the ColorChecker")
        .on_grid(&setup.settings.grid);
    let steps: usize = patches
        .values
        .iter()
        .map(|r| {
            let target = setup.space.target_of(r);
            setup
                .system
                .solve(&target, &setup.solver)
                .expect("a ColorChecker colour")
                .steps
        })
        .sum();
    let (n, l) = (setup.system.channels(), setup.system.samples());
    let per_step = (2 + 1 + 2 * n) * l;
    let per_colour = per_step as f64 * steps as f64 / patches.values.len() as f64;
    println!("ColorChecker, S ≥ 0: {steps} steps for 24 colours, {n} channels × {l} samples");
    println!("operations per step: (2 + 1 + 2·{n})·{l} = {per_step}");
    println!("operations per colour: {per_colour:.0}");
    // 80 values in eight sums: the grid's 81 less its tail, as a step's sums run (eight lanes,
    // call and reduction included); 2048 values in 32 sums: the processor's steady rate (eight
    // AVX2 registers of sums hide the multiply-add's latency; two 16 KiB arrays stay in the
    // first-level cache).
    let scalar = throughput(scalar_dot, 2048);
    println!(
        "scalar (one running sum, 2048 values): {:.2} Gflop/s → {:.2} µs per colour",
        scalar / 1e9,
        per_colour / scalar * 1e6
    );
    for (what, dot, len) in [
        (
            "8 sums, 80 values",
            simd_dot::<8> as fn(&[f64], &[f64]) -> f64,
            80,
        ),
        ("32 sums, 2048 values", simd_dot::<32>, 2048),
    ] {
        let simd = throughput(dot, len);
        println!(
            "SIMD ({what}, AVX2+FMA where present): {:.2} Gflop/s → {:.2} µs per colour",
            simd / 1e9,
            per_colour / simd * 1e6
        );
    }
}
