//! Spectral cubes and a region's spectra as files: EXR and ENVI read back by independent readers
//! (the exr crate, colour-science), and the region CSV.

use super::image_export::{alone, control, fresh_dir, setup_with};
use metamer::core::export::cube_export::{export_cube, region_spectra, write_spectra_csv};
use metamer::core::image::pixel_target;
use metamer::core::image::synthetic::{photo_like, photo_like_float};
use metamer::core::image::{LinearImage, PixelRect};
use metamer::core::solve::{Control, Settings};
use std::collections::HashSet;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

/// The spectral channels of an EXR by wavelength, and its R, G, B channels.
/// An EXR read back: bands by wavelength, the R, G, B planes, and the attributes as text.
type ExrParts = (Vec<(f64, Vec<f32>)>, [Vec<f32>; 3], Vec<(String, String)>);

fn read_exr(path: &Path) -> ExrParts {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).unwrap();
    let layer = &image.layer_data[0];
    let mut bands = Vec::new();
    let mut rgb: [Vec<f32>; 3] = Default::default();
    for ch in &layer.channel_data.list {
        let name = ch.name.to_string();
        if name.starts_with("metamer.") {
            continue; // the status channels: read by `status_channels`
        }
        let FlatSamples::F32(v) = &ch.sample_data else {
            panic!("{name} not float")
        };
        match name.as_str() {
            "R" => rgb[0] = v.clone(),
            "G" => rgb[1] = v.clone(),
            "B" => rgb[2] = v.clone(),
            _ => {
                let nm = name
                    .split_once('.')
                    .unwrap()
                    .1
                    .trim_end_matches("nm")
                    .replace(',', ".");
                bands.push((nm.parse::<f64>().unwrap(), v.clone()));
            }
        }
    }
    bands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let attrs = image
        .attributes
        .other
        .iter()
        .chain(&layer.attributes.other)
        .map(|(k, v)| (k.to_string(), format!("{v:?}")))
        .collect();
    (bands, rgb, attrs)
}

/// A photo's defaults: reflectance under D65 in [0, 1].
fn reflectance_setup() -> metamer::core::solve::Setup {
    Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

/// The EXR's per-pixel status codes and relative residuals.
fn status_channels(path: &Path) -> (Vec<u32>, Vec<f32>) {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).unwrap();
    let list = &image.layer_data[0].channel_data.list;
    let find = |n: &str| list.iter().find(|c| c.name.to_string() == n).unwrap();
    let FlatSamples::U32(codes) = &find("metamer.status").sample_data else {
        panic!("metamer.status is not UINT")
    };
    let FlatSamples::F32(residuals) = &find("metamer.relative_residual").sample_data else {
        panic!("metamer.relative_residual is not FLOAT")
    };
    (codes.clone(), residuals.clone())
}

/// A cube says how each pixel ended: white converges, a colour past the box is infeasible with
/// the nearest reachable spectrum, NaN is invalid; the residual channel is the residual of the
/// spectrum written, in the EXR and in the ENVI side file alike.
#[test]
fn cubes_carry_each_pixels_status_and_residual() {
    let pixels = [
        [1.0, 1.0, 1.0],
        [0.2, 0.3, 0.4],
        [1.6, -0.05, 0.1],
        [f32::NAN, 0.5, 0.5],
        [0.0, 0.0, 0.0],
        [0.05, 0.6, 0.02],
    ];
    let image = LinearImage::from_linear("status", 3, 2, &pixels);
    let setup = reflectance_setup();
    let dir = fresh_dir("status");
    let done = export_cube(&setup, &image, &dir.join("c.exr"), &control()).unwrap();
    export_cube(&setup, &image, &dir.join("c.hdr"), &control()).unwrap();
    let (bands, _, attrs) = read_exr(&dir.join("c.exr"));
    let (codes, residuals) = status_channels(&dir.join("c.exr"));
    let legend = attrs
        .iter()
        .find(|(k, _)| k == "metamerStatusCodes")
        .map(|(_, v)| v.clone())
        .unwrap();
    assert!(legend.contains("6 = infeasible"), "{legend}");
    // What a solve of each pixel alone says, as a code.
    let expected: Vec<u32> = (0..image.len())
        .map(|i| {
            let target = pixel_target(&setup.space, image.linear(i));
            match metamer::core::solve::reconstruct::reconstruct(&target, &setup) {
                Ok(s) => metamer::core::image::pixel::PixelOutcome::of(&s).code(),
                Err(_) => 0,
            }
        })
        .collect();
    assert_eq!(codes, expected);
    // (White is a corner of the box, where the cycle stalls and the exact fallback ends it.)
    assert!(matches!(codes[0], 1 | 2), "white converges: {}", codes[0]);
    assert_eq!(
        codes[2], 6,
        "past the box: infeasible, nearest reachable written"
    );
    assert_eq!(codes[3], 0, "NaN: invalid");
    assert_eq!(done.counts.infeasible, 1);
    assert!(residuals[3].is_nan());
    for i in [0, 1, 2, 4, 5] {
        let s: Vec<f64> = bands.iter().map(|(_, v)| v[i] as f64).collect();
        let target = pixel_target(&setup.space, image.linear(i));
        let achieved = setup.space.achieved(&s);
        let miss: f64 = target
            .0
            .iter()
            .zip(&achieved.0)
            .map(|(t, a)| (t - a).powi(2))
            .sum::<f64>()
            .sqrt();
        let norm = target.norm();
        let recomputed = if norm > 0.0 { miss / norm } else { miss };
        let written = residuals[i] as f64;
        assert!(
            (written - recomputed).abs() <= 1e-6 + 1e-3 * recomputed,
            "pixel {i}: written {written}, recomputed from the cube {recomputed}"
        );
    }
    assert!(residuals[2] > 1e-3, "{}", residuals[2]);
    // The ENVI side file holds the same two planes.
    let raw = std::fs::read(dir.join("c.status.raw")).unwrap();
    let plane = |b: usize| -> Vec<f32> {
        (0..image.len())
            .map(|i| {
                let o = (b * image.len() + i) * 4;
                f32::from_le_bytes(raw[o..o + 4].try_into().unwrap())
            })
            .collect()
    };
    assert_eq!(
        plane(0),
        codes.iter().map(|&c| c as f32).collect::<Vec<_>>()
    );
    let envi_residuals = plane(1);
    for i in 0..image.len() {
        assert_eq!(
            envi_residuals[i].to_bits(),
            residuals[i].to_bits(),
            "pixel {i}"
        );
    }
    let side = std::fs::read_to_string(dir.join("c.status.hdr")).unwrap();
    assert!(
        side.contains("band names = { status, relative residual }"),
        "{side}"
    );
}

/// What a cube export reports, against the image: the colours solved are each block of 16 rows'
/// distinct colours, summed; the invalid pixels are counted, and the first ten named by their
/// (x, y) in the image, in reading order, from any block; progress is the fraction of rows
/// written, once per block, ending at 1. The same for EXR and ENVI.
#[test]
fn a_cube_export_reports_its_colours_invalid_pixels_and_progress() {
    let (width, height) = (3, 40);
    let nan = [
        (0, 2),
        (2, 5),
        (1, 15),
        (0, 16),
        (1, 17),
        (2, 20),
        (0, 31),
        (1, 32),
        (2, 33),
        (0, 35),
        (1, 38),
        (2, 39),
    ];
    let pixels: Vec<[f32; 3]> = (0..width * height)
        .map(|i| {
            let (x, y) = (i % width, i / width);
            if nan.contains(&(x, y)) {
                [f32::NAN, 0.5, 0.5]
            } else {
                let k = ((x + 2 * y) % 7) as f32;
                [0.1 + 0.1 * k, 0.6 - 0.05 * k, 0.3]
            }
        })
        .collect();
    let image = LinearImage::from_linear("report", width, height, &pixels);
    // The box is not homogeneous, so colours are grouped by value alone, not by ray.
    let setup = reflectance_setup();
    let distinct_per_block: usize = pixels
        .chunks(16 * width)
        .map(|rows| {
            rows.iter()
                .filter(|p| p.iter().all(|v| v.is_finite()))
                .map(|p| p.map(f32::to_bits))
                .collect::<HashSet<_>>()
                .len()
        })
        .sum();
    let dir = fresh_dir("report");
    let mut reports = Vec::new();
    for file in ["c.exr", "c.hdr"] {
        let seen = Mutex::new(Vec::new());
        let record = |f: f32| seen.lock().unwrap().push(f);
        let ctl = Control {
            cancel: &AtomicBool::new(false),
            progress: &record,
        };
        let done = export_cube(&setup, &image, &dir.join(file), &ctl).unwrap();
        assert_eq!(done.colours_solved, distinct_per_block, "{file}");
        assert_eq!(done.counts.invalid, nan.len(), "{file}");
        assert_eq!(done.counts.total(), width * height, "{file}");
        assert_eq!(done.invalid_pixels, nan[..10], "{file}");
        let rows_done = [16.0f32, 32.0, 40.0].map(|r| r / height as f32);
        assert_eq!(*seen.lock().unwrap(), rows_done, "{file}");
        reports.push(done);
    }
    assert_eq!(reports[0], reports[1]);
}

/// A cube says where it came from: the EXR `comments` attribute is JSON naming the software, the
/// source image and every setting; the ENVI `description` is the same text, braces written as
/// parentheses.
#[test]
fn a_cube_carries_its_source_and_settings() {
    let image = photo_like(4, 3, 6, 5);
    let setup = reflectance_setup();
    let dir = fresh_dir("provenance");
    export_cube(&setup, &image, &dir.join("c.exr"), &control()).unwrap();
    export_cube(&setup, &image, &dir.join("c.hdr"), &control()).unwrap();
    let exr = exr::prelude::read_all_flat_layers_from_file(dir.join("c.exr")).unwrap();
    let comments = exr.layer_data[0]
        .attributes
        .comments
        .as_ref()
        .expect("a comments attribute")
        .to_string();
    let json: serde_json::Value = serde_json::from_str(&comments).unwrap();
    assert_eq!(
        json["software"],
        format!("metamer {}", env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(json["source"], image.name.as_str());
    assert_eq!(
        json["settings"],
        serde_json::to_value(&setup.settings).unwrap()
    );
    // And what its residuals are against: the target rule, with the matrix and white it used
    // (issue 36, item 5), enough to recompute a pixel's target from its linear sRGB.
    assert!(
        json["target"]
            .as_str()
            .unwrap()
            .contains("relative residual"),
        "{json}"
    );
    let m: Vec<Vec<f64>> = serde_json::from_value(json["from_xyz"].clone()).unwrap();
    let white: Vec<f64> = serde_json::from_value(json["white_xyz"].clone()).unwrap();
    let px = image.pixel(1, 1).unwrap();
    let xyz = metamer::core::spectra::srgb::srgb_to_xyz_matrix() * nalgebra::Vector3::from(px.0);
    let d65 =
        metamer::core::spectra::srgb::xy_to_xyz_unit(metamer::core::spectra::srgb::SRGB_WHITE_XY);
    let adapted: Vec<f64> = (0..3).map(|k| xyz[k] * white[k] / d65[k]).collect();
    let from_file: Vec<f64> = m
        .iter()
        .map(|row| row.iter().zip(&adapted).map(|(a, b)| a * b).sum())
        .collect();
    let target = setup.space.target_from_linear_srgb(px).0;
    for (a, b) in from_file.iter().zip(&target) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "{from_file:?} against {target:?}"
        );
    }
    let header = std::fs::read_to_string(dir.join("c.hdr")).unwrap();
    let flat = comments.replace('{', "(").replace('}', ")");
    assert!(
        header.contains(&format!("description = {{{flat}}}\n")),
        "{header}"
    );
}

#[test]
fn the_exr_cube_integrates_back_to_the_image_colours() {
    let image = photo_like(24, 40, 6, 9);
    let setup = setup_with(&["nonneg"], None);
    let dir = fresh_dir("exr");
    let path = dir.join("cube.exr");
    let done = export_cube(&setup, &image, &path, &control()).unwrap();
    assert_eq!(done.counts.converged, image.len());
    let (bands, rgb, attrs) = read_exr(&path);
    assert_eq!(bands.len(), 81);
    assert_eq!(bands[0].0, 380.0);
    assert!(
        attrs
            .iter()
            .any(|(k, v)| k == "spectralLayoutVersion" && v.contains("1.0")),
        "{attrs:?}"
    );
    assert!(attrs.iter().any(|(k, _)| k == "emissiveUnits"));
    let mut worst = 0.0f64;
    for i in 0..image.len() {
        let s: Vec<f64> = bands.iter().map(|(_, v)| v[i] as f64).collect();
        let colour = image.linear(i);
        let target = pixel_target(&setup.space, colour);
        let de = setup.space.delta_e(&target.0, &setup.space.achieved(&s).0);
        worst = worst.max(de);
        for c in 0..3 {
            assert_eq!(rgb[c][i], colour[c]);
        }
    }
    assert!(worst < 0.01, "ΔE2000 up to {worst}");
}

#[test]
fn reflectance_cubes_use_t_channels_and_envi_matches_the_exr() {
    let image = photo_like(20, 18, 6, 4);
    let setup = reflectance_setup();
    let dir = fresh_dir("envi");
    export_cube(&setup, &image, &dir.join("c.exr"), &control()).unwrap();
    export_cube(&setup, &image, &dir.join("c.hdr"), &control()).unwrap();
    let (bands, _, attrs) = read_exr(&dir.join("c.exr"));
    assert!(!attrs.iter().any(|(k, _)| k == "emissiveUnits"));
    let names: Vec<String> = exr::prelude::read_all_flat_layers_from_file(dir.join("c.exr"))
        .unwrap()
        .layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    assert!(names.contains(&"T.550,000000nm".to_string()), "{names:?}");
    let header = std::fs::read_to_string(dir.join("c.hdr")).unwrap();
    assert!(
        header.contains("interleave = bsq")
            && header.contains("bands = 81")
            && header.contains("samples = 20")
            && header.contains("lines = 18"),
        "{header}"
    );
    let raw = std::fs::read(dir.join("c.raw")).unwrap();
    assert_eq!(raw.len(), 20 * 18 * 81 * 4);
    for (b, (_, v)) in bands.iter().enumerate() {
        for (i, want) in v.iter().enumerate() {
            let o = (b * image.len() + i) * 4;
            let x = f32::from_le_bytes(raw[o..o + 4].try_into().unwrap());
            assert_eq!(x, *want, "band {b} pixel {i}");
            assert!((0.0..=1.0).contains(&x));
        }
    }
}

#[test]
fn region_csv_has_a_column_per_pixel() {
    let image = photo_like(30, 10, 6, 2);
    let setup = setup_with(&["nonneg"], None);
    let (cols, counts) = region_spectra(
        &setup,
        &image,
        PixelRect {
            x: 28,
            y: 8,
            width: 2,
            height: 2,
        },
        &control(),
    )
    .unwrap();
    assert_eq!((counts.invalid, counts.total()), (0, 4));
    assert_eq!(counts.converged, 4, "{}", counts.summary());
    assert_eq!(cols.len(), 2 * 2);
    assert_eq!(cols[1].0, "x29_y8");
    let want = alone(&setup, &image, 8 * 30 + 29);
    for (a, b) in cols[1].1.iter().zip(&want) {
        assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-9));
    }
    let dir = fresh_dir("csv");
    let path = dir.join("region.csv");
    write_spectra_csv(&path, &setup.settings.grid.wavelengths_nm(), &cols).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "wavelength_nm,x28_y8,x29_y8,x28_y9,x29_y9"
    );
    assert_eq!(lines.count(), 81);
    // A rectangle reaching past the image is refused, not clipped: wholly outside, or partly.
    // An empty one is refused too: it names no pixel.
    for (x, y, width, height) in [
        (40, 0, 2, 2),
        (28, 8, 5, 5),
        (0, 0, 31, 1),
        (3, 3, 0, 2),
        (3, 3, 2, 0),
    ] {
        let e = region_spectra(
            &setup,
            &image,
            PixelRect {
                x,
                y,
                width,
                height,
            },
            &control(),
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("does not lie inside the 30×10 image"),
            "{e}"
        );
    }
}

/// colour-science's reader (through OpenImageIO) sees the values we wrote. `.ci/run` installs it
/// and sets METAMER_REQUIRE_COLOUR=1, which makes a missing reader a failure rather than a skip.
#[test]
fn colour_science_reads_the_exr_back() {
    let have = std::process::Command::new("python3")
        .args(["-c", "import colour, OpenImageIO"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var_os("METAMER_REQUIRE_COLOUR").is_none(),
            "colour-science and OpenImageIO are required (METAMER_REQUIRE_COLOUR is set)"
        );
        eprintln!("skipped: python3 with colour-science and OpenImageIO is not installed");
        return;
    }
    let image = photo_like_float(9, 5, 1);
    for (mode, constraint, component) in [
        ("emission", "nonneg", "S0"),
        ("reflectance:d65", "box:0,1", "T"),
    ] {
        let setup = Settings {
            mode: mode.into(),
            constraints: vec![constraint.into()],
            ..Settings::default()
        }
        .prepare()
        .unwrap();
        let dir = fresh_dir(&format!("colour-{component}"));
        let path = dir.join("cube.exr");
        export_cube(&setup, &image, &path, &control()).unwrap();
        let json = dir.join("cube.json");
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/read_exr_colour.py");
        let o = std::process::Command::new("python3")
            .arg(script)
            .arg(&path)
            .arg(&json)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(v["component"], component);
        assert_eq!(
            (v["width"].as_u64(), v["height"].as_u64()),
            (Some(9), Some(5))
        );
        let wl: Vec<f64> = v["wavelengths_nm"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(wl, setup.settings.grid.wavelengths_nm());
        let (bands, _, _) = read_exr(&path);
        for y in 0..5 {
            for x in 0..9 {
                for (b, (_, plane)) in bands.iter().enumerate() {
                    let theirs = v["values"][y][x][b].as_f64().unwrap();
                    assert_eq!(
                        theirs as f32,
                        plane[y * 9 + x],
                        "{component} ({x}, {y}) band {b}"
                    );
                }
            }
        }
    }
}
