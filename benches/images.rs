//! `cargo bench --bench images`: whole images through the image engine, end to end (decode from
//! the file's bytes, solve, encode and write), on images the bench generates itself
//! ([`metamer::core::image::synthetic`]): a 4096×2048 8-bit photo-like PNG and a float EXR of the same
//! size, and a 1024×512 crop of the same generator for the slower exports (81 slices and cubes,
//! which at full size take a minute each; the `/usr/bin/time -v` commands of docs/images.md time those).
//!
//! Settings: the defaults (linear-sRGB curves, Base = the curves, the paper's cycle with S ≥ 0,
//! relative ε = 1e-6). Throughput is in pixels per second (criterion's "elements"); the number of
//! distinct colours solved is printed before each group, so colours per second is that number
//! over the median time.

// criterion_group! defines an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use metamer::core::export::export_cube;
use metamer::core::export::{write_slice_pngs, Depth};
use metamer::core::image::distinct::{Palette, View};
use metamer::core::image::synthetic::{photo_like_codes, photo_like_float};
use metamer::core::image::LinearImage;
use metamer::core::solve::Control;
use metamer::core::solve::Settings;
use std::io::Cursor;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// The generated image encoded as a file would hold it (PNG or EXR bytes).
fn encoded(w: usize, h: usize, float: bool) -> Vec<u8> {
    let mut bytes = Cursor::new(Vec::new());
    if float {
        let img = photo_like_float(w, h, 2019);
        let flat: Vec<f32> = img.linear_pixels().flatten().collect();
        image::Rgb32FImage::from_raw(w as u32, h as u32, flat)
            .unwrap()
            .write_to(&mut bytes, image::ImageFormat::OpenExr)
            .unwrap();
    } else {
        image::RgbImage::from_raw(w as u32, h as u32, photo_like_codes(w, h, 6, 2019))
            .unwrap()
            .write_to(&mut bytes, image::ImageFormat::Png)
            .unwrap();
    }
    bytes.into_inner()
}

fn images(c: &mut Criterion) {
    let setup = Settings::default().prepare().unwrap();
    let cancel = AtomicBool::new(false);
    let control = Control {
        cancel: &cancel,
        progress: &|_| {},
    };
    let out = std::env::temp_dir().join(format!("metamer-bench-{}", std::process::id()));
    let all: Vec<f64> = setup.settings.grid.wavelengths_nm();
    let three = [450.0, 550.0, 650.0];

    for (name, w, h, float) in [
        ("photo_4096x2048_8bit", 4096, 2048, false),
        ("exr_4096x2048_float", 4096, 2048, true),
        ("photo_1024x512_8bit", 1024, 512, false),
    ] {
        let bytes = encoded(w, h, float);
        let decoded = LinearImage::from_bytes(name, &bytes).unwrap();
        let colours = Palette::of(&decoded, View::whole(&decoded), true).len();
        println!(
            "{name}: {} pixels, {colours} distinct colours (rays under S ≥ 0), {} file bytes",
            w * h,
            bytes.len()
        );
        let mut group = c.benchmark_group(name);
        group
            .sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(20));
        group.throughput(Throughput::Elements((w * h) as u64));
        group.bench_function("slices_3", |b| {
            b.iter(|| {
                let image = LinearImage::from_bytes(name, &bytes).unwrap();
                write_slice_pngs(&setup, &image, &three, &out, Depth::Eight, None, &control)
                    .unwrap()
            })
        });
        if w == 1024 {
            group.bench_function("slices_81", |b| {
                b.iter(|| {
                    let image = LinearImage::from_bytes(name, &bytes).unwrap();
                    write_slice_pngs(&setup, &image, &all, &out, Depth::Eight, None, &control)
                        .unwrap()
                })
            });
            for ext in ["exr", "hdr"] {
                group.bench_function(format!("cube_{ext}"), |b| {
                    b.iter(|| {
                        let image = LinearImage::from_bytes(name, &bytes).unwrap();
                        export_cube(&setup, &image, &out.join(format!("cube.{ext}")), &control)
                            .unwrap()
                    })
                });
            }
        }
        group.finish();
    }
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, images);
criterion_main!(benches);
