//! The image engine and its exports, against the per-pixel solve they stand for: palettes (8-bit
//! codes, float rays), slices, streamed PNGs, spectral EXR (read back with the exr crate and with
//! colour-science), ENVI, region CSV, cancel, NaN pixels and unwritable paths.

use metamer::core::error::Error;
use metamer::core::export::cube_export::export_cube;
use metamer::core::export::slice_png::{
    write_slice_pngs, write_slice_pngs_within, Depth, SliceRequest,
};
use metamer::core::image::distinct::View;
use metamer::core::image::engine::{solve_view, Reading};
use metamer::core::image::linear::{LinearImage, PixelData};
use metamer::core::image::pixel_target;
use metamer::core::image::synthetic::{photo_like, photo_like_float};
use metamer::core::solve::Control;
use metamer::core::solve::Status;
use metamer::core::solve::{reconstruct, Settings, Setup};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

pub(super) fn no_cancel() -> &'static AtomicBool {
    static NO: AtomicBool = AtomicBool::new(false);
    &NO
}

pub(super) fn control() -> Control<'static> {
    Control {
        cancel: no_cancel(),
        progress: &|_| {},
    }
}

pub(super) fn setup_with(constraints: &[&str], eps: Option<f64>) -> Setup {
    Settings {
        constraints: constraints.iter().map(|s| s.to_string()).collect(),
        eps,
        rel_eps: if eps.is_some() { None } else { Some(1e-6) },
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

pub(super) fn fresh_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metamer-export-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The spectrum one pixel gets when solved on its own.
pub(super) fn alone(setup: &Setup, image: &LinearImage, i: usize) -> Vec<f64> {
    reconstruct(&pixel_target(&setup.space, image.linear(i)), setup)
        .unwrap()
        .values
}

#[test]
fn every_pixel_of_an_8_bit_image_reads_its_own_solution() {
    let image = photo_like(48, 24, 6, 7);
    let setup = setup_with(&["nonneg"], None);
    let wl = [452.5, 550.0, 700.0];
    let reading = Reading::at_wavelengths(&setup.settings.grid, &wl);
    let solved = solve_view(
        &setup,
        &image,
        View::whole(&image),
        reading,
        true,
        &control(),
    )
    .unwrap();
    assert!(
        solved.colours() < image.len(),
        "repeats exist in a noisy 8-bit image"
    );
    let mut out = [0.0f32; 3];
    for i in (0..image.len()).step_by(7) {
        let o = solved.read_pixel(&setup, &image, i, &mut out);
        assert_eq!(o.status, Some(Status::Converged));
        assert!(o.steps > 0);
        let s = alone(&setup, &image, i);
        // 452.5 nm is halfway between two samples; 550 and 700 are samples.
        let want = [0.5 * (s[14] + s[15]), s[34], s[64]];
        for k in 0..3 {
            assert!(
                (out[k] as f64 - want[k]).abs() <= 1e-6 * want[k].abs().max(1e-12),
                "pixel {i} band {k}: {} vs {}",
                out[k],
                want[k]
            );
        }
    }
}

#[test]
fn colours_on_one_ray_are_solved_once_and_scaled_only_when_that_is_exact() {
    // A float image of a few chromaticities at many intensities (shading), plus black.
    let bases = [[0.2f32, 0.05, 0.7], [0.6, 0.5, 0.1], [0.3, 0.3, 0.3]];
    let mut px = Vec::new();
    for y in 0..8 {
        for x in 0..12 {
            let b = bases[x % 3];
            let k = 0.05 + 0.11 * (y * 12 + x) as f32;
            px.push(b.map(|v| v * k));
        }
    }
    px[5] = [0.0; 3];
    let image = LinearImage::from_linear("rays", 12, 8, &px);
    for (constraints, eps, grouped) in [
        (&["nonneg"][..], None, true),
        (&["nonneg"][..], Some(1e-7), true),
        (&["none"][..], None, true),
        (&["box:0,1"][..], None, false),
    ] {
        let setup = setup_with(constraints, eps);
        let reading = Reading::all_bands(&setup.settings.grid);
        let solved = solve_view(
            &setup,
            &image,
            View::whole(&image),
            reading,
            true,
            &control(),
        )
        .unwrap();
        assert_eq!(solved.palette.by_direction(), grouped, "{constraints:?}");
        if grouped {
            assert!(
                solved.colours() < image.len() / 4,
                "{constraints:?}: {} colours",
                solved.colours()
            );
        } else {
            assert_eq!(solved.colours(), image.len());
        }
        let mut out = vec![0.0f32; setup.settings.grid.len()];
        for i in 0..image.len() {
            let o = solved.read_pixel(&setup, &image, i, &mut out);
            let target = pixel_target(&setup.space, image.linear(i));
            let achieved = setup
                .space
                .achieved(&out.iter().map(|&v| v as f64).collect::<Vec<_>>());
            // The pixel's own colour is matched to its own tolerance (f32 storage aside)...
            let threshold = setup.solver.tolerance.threshold(target.norm());
            assert_eq!(
                o.status,
                Some(Status::Converged),
                "{constraints:?} pixel {i}"
            );
            assert!(
                target.distance(&achieved) <= threshold + 2e-7 * target.norm() + 1e-12,
                "{constraints:?} pixel {i}"
            );
            // ...and the spectrum is the one the pixel gets alone, to the tolerance's order.
            let s = alone(&setup, &image, i);
            let peak = s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in out.iter().zip(&s) {
                assert!(
                    (*a as f64 - b).abs() <= 1e-4 * peak + 1e-9,
                    "{constraints:?} pixel {i}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn nan_pixels_are_invalid_and_touch_no_other_pixel() {
    let clean = photo_like_float(16, 8, 3);
    let mut flat: Vec<f32> = clean.linear_pixels().flatten().collect();
    for i in [0usize, 37, 100] {
        flat[3 * i + 1] = f32::NAN;
    }
    flat[3 * 50] = f32::INFINITY;
    let dirty = LinearImage::from_data("nan", 16, 8, PixelData::Linear(flat));
    assert_eq!(dirty.non_finite, 4);
    let setup = setup_with(&["nonneg"], None);
    let read = |img: &LinearImage| {
        let reading = Reading::at_wavelengths(&setup.settings.grid, &[550.0]);
        let solved = solve_view(&setup, img, View::whole(img), reading, false, &control()).unwrap();
        (0..img.len())
            .map(|i| {
                let mut v = [0.0f32];
                let o = solved.read_pixel(&setup, img, i, &mut v);
                (o.status, v[0])
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (read(&clean), read(&dirty));
    for i in 0..a.len() {
        if [0, 37, 50, 100].contains(&i) {
            assert_eq!(b[i], (None, 0.0), "pixel {i}");
        } else {
            assert_eq!(a[i], b[i], "pixel {i}");
        }
    }
}

/// Reads a greyscale PNG: its width, height, bit depth, decoded bytes and tEXt chunks.
pub(super) fn read_png(path: &Path) -> (u32, u32, png::BitDepth, Vec<u8>, Vec<(String, String)>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let texts = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .map(|t| (t.keyword.clone(), t.text.clone()))
        .collect();
    (info.width, info.height, info.bit_depth, buf, texts)
}

#[test]
fn slice_pngs_hold_the_slice_values_at_8_and_16_bits() {
    let image = photo_like(40, 20, 6, 11);
    let setup = setup_with(&["nonneg"], None);
    let wl = [450.0, 600.0];
    // Every pixel's value at each wavelength, from its own solve.
    let spectra: Vec<Vec<f64>> = (0..image.len()).map(|i| alone(&setup, &image, i)).collect();
    let values: Vec<Vec<f64>> = wl
        .iter()
        .map(|nm| {
            let at = ((nm - 380.0) / 5.0) as usize;
            spectra.iter().map(|s| s[at]).collect()
        })
        .collect();
    // The default white is the 99th percentile of all slice values: the value of rank
    // round(0.99·(n − 1)) in sorted order (an image this small is sampled whole).
    let mut all: Vec<f64> = values.concat();
    all.sort_by(f64::total_cmp);
    let p99 = all[(0.99 * (all.len() - 1) as f64).round() as usize];
    for (depth, max) in [(Depth::Eight, 255.0f64), (Depth::Sixteen, 65535.0)] {
        let dir = fresh_dir(&format!("png{max}"));
        let done = write_slice_pngs(&setup, &image, &wl, &dir, depth, None, &control()).unwrap();
        assert_eq!(done.counts.converged, image.len());
        assert!(
            (done.white as f64 - p99).abs() <= 1e-6 * p99,
            "white {} vs the 99th percentile {p99}",
            done.white
        );
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        for (k, file) in done.files.iter().enumerate() {
            let (w, h, bits, buf, texts) = read_png(file);
            assert_eq!((w, h), (40, 20));
            assert_eq!(
                bits,
                if max == 255.0 {
                    png::BitDepth::Eight
                } else {
                    png::BitDepth::Sixteen
                }
            );
            assert!(
                texts.contains(&("wavelength_nm".into(), wl[k].to_string())),
                "{texts:?}"
            );
            assert!(texts.contains(&("white".into(), done.white.to_string())));
            for (i, &v) in values[k].iter().enumerate() {
                let code = if max == 255.0 {
                    buf[i] as f64
                } else {
                    u16::from_be_bytes([buf[2 * i], buf[2 * i + 1]]) as f64
                };
                // code = round(clamp(v / white, 0, 1) · full scale), full scale 255 or 65535. The
                // slack beyond ½ code is the f32 rounding of v and white (a few 1e-8 relative).
                let want = (v / done.white as f64).clamp(0.0, 1.0) * max;
                assert!(
                    (code - want).abs() <= 0.5 + 1e-2,
                    "{file:?} pixel {i}: {code} vs {want}"
                );
            }
        }
    }
}

#[test]
fn cancel_and_unwritable_folders_leave_nothing() {
    let image = photo_like(32, 16, 6, 5);
    let setup = setup_with(&["nonneg"], None);
    let dir = fresh_dir("cancel");
    let cancel = AtomicBool::new(true);
    let c = Control {
        cancel: &cancel,
        progress: &|_| {},
    };
    let e = write_slice_pngs(&setup, &image, &[550.0], &dir, Depth::Eight, None, &c).unwrap_err();
    assert_eq!(e, Error::Cancelled);
    let e = export_cube(&setup, &image, &dir.join("c.exr"), &c).unwrap_err();
    assert_eq!(e, Error::Cancelled);
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing left behind"
    );
    // A folder that cannot be made: below a plain file.
    let file = dir.join("plain");
    std::fs::write(&file, "x").unwrap();
    let e = write_slice_pngs(
        &setup,
        &image,
        &[550.0],
        &file.join("sub"),
        Depth::Eight,
        None,
        &control(),
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Write { .. }) && e.to_string().contains("plain/sub"),
        "{e}"
    );
    let e = export_cube(&setup, &image, &file.join("c.exr"), &control()).unwrap_err();
    assert!(matches!(e, Error::Write { .. }), "{e}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

#[test]
fn slices_solved_by_blocks_are_the_slices_solved_at_once() {
    // 70 rows: two full blocks of 32 and a short one.
    let image = photo_like(20, 70, 6, 8);
    let setup = setup_with(&["nonneg"], None);
    let wl = [420.0, 500.0, 640.0];
    let (a, b) = (fresh_dir("whole"), fresh_dir("blocks"));
    let whole = write_slice_pngs_within(
        &SliceRequest {
            setup: &setup,
            image: &image,
            wavelengths_nm: &wl,
            dir: &a,
            depth: Depth::Sixteen,
            white: None,
            budget: usize::MAX,
        },
        &control(),
    )
    .unwrap();
    let blocks = write_slice_pngs_within(
        &SliceRequest {
            setup: &setup,
            image: &image,
            wavelengths_nm: &wl,
            dir: &b,
            depth: Depth::Sixteen,
            white: Some(whole.white),
            budget: 0,
        },
        &control(),
    )
    .unwrap();
    assert!(!whole.by_blocks && blocks.by_blocks);
    assert!(
        blocks.colours >= whole.colours,
        "a colour in several blocks is solved in each"
    );
    assert_eq!(whole.counts, blocks.counts);
    for (fa, fb) in whole.files.iter().zip(&blocks.files) {
        assert_eq!(read_png(fa).3, read_png(fb).3, "{fa:?}");
    }
    // Without a given white, the block path estimates it from a strided preview.
    let c = fresh_dir("blocks-white");
    let est = write_slice_pngs_within(
        &SliceRequest {
            setup: &setup,
            image: &image,
            wavelengths_nm: &wl,
            dir: &c,
            depth: Depth::Eight,
            white: None,
            budget: 0,
        },
        &control(),
    )
    .unwrap();
    assert!(
        (est.white / whole.white - 1.0).abs() < 0.2,
        "{} vs {}",
        est.white,
        whole.white
    );
}
