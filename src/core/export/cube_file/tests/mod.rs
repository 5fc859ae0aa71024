//! Tests of the cube writers: shared helpers and the EXR files; the ENVI files in [`envi`].

use super::*;
use std::collections::HashMap;
use std::fs;

/// A fresh, empty folder for one test, removed when the test passes (kept to look at when
/// it fails).
struct TestDir(PathBuf);

impl std::ops::Deref for TestDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = fs::remove_dir_all(&self.0);
        }
    }
}

fn test_dir(name: &str) -> TestDir {
    let dir = std::env::temp_dir().join(format!("metamer-cube-file-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    TestDir(dir)
}

/// The names in a folder, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A value that differs for every (x, y, b), so a misplaced sample fails.
fn value(x: usize, y: usize, b: usize) -> f32 {
    x as f32 + 10.0 * y as f32 + 1000.0 * b as f32 + 0.25
}

fn preview_value(x: usize, y: usize, c: usize) -> f32 {
    -(x as f32 + 10.0 * y as f32) - 0.5 - 100_000.0 * c as f32
}

/// A status code that differs between neighbours, every code appearing.
fn status_value(x: usize, y: usize) -> u32 {
    ((x + 3 * y) % STATUS_CODES.len()) as u32
}

fn residual_value(x: usize, y: usize) -> f32 {
    1e-7 * (1 + x + 100 * y) as f32
}

fn header(width: usize, height: usize, wavelengths_nm: &[f64], kind: SpectrumKind) -> CubeHeader {
    CubeHeader {
        width,
        height,
        wavelengths_nm: wavelengths_nm.to_vec(),
        kind,
        description: "test cube λ, method=x {a}\nsecond line".to_string(),
    }
}

/// Writes the cube of [`value`], recording each call's (y0, rows) and checking that the
/// buffers are one zeroed block, no more.
fn write_test_cube(path: &Path, h: &CubeHeader) -> Result<Vec<(usize, usize)>> {
    let mut calls = Vec::new();
    let (width, bands) = (h.width, h.bands());
    write_cube(path, h, &mut |block: &mut RowBlock| {
        calls.push((block.y0, block.rows));
        assert!(block.rows >= 1 && block.rows <= ROWS_PER_BLOCK);
        assert_eq!((block.width, block.bands), (width, bands));
        assert_eq!(block.spectra.len(), block.rows * width * bands);
        assert_eq!(block.preview.len(), block.rows * width * 3);
        assert!(block
            .spectra
            .iter()
            .chain(&block.preview)
            .all(|&v| v == 0.0));
        assert!(block.status.iter().all(|&c| c == 0), "zeroed to invalid");
        assert!(block.relative_residual.iter().all(|v| v.is_nan()));
        assert_eq!(block.status.len(), block.rows * width);
        assert_eq!(block.relative_residual.len(), block.rows * width);
        for r in 0..block.rows {
            for x in 0..width {
                let y = block.y0 + r;
                for (b, v) in block.spectrum_mut(r, x).iter_mut().enumerate() {
                    *v = value(x, y, b);
                }
                for (c, v) in block.preview_mut(r, x).iter_mut().enumerate() {
                    *v = preview_value(x, y, c);
                }
                block.status[r * width + x] = status_value(x, y);
                block.relative_residual[r * width + x] = residual_value(x, y);
            }
        }
        Ok(())
    })?;
    Ok(calls)
}

fn exr_text(value: &::exr::meta::attribute::AttributeValue) -> String {
    match value {
        ::exr::meta::attribute::AttributeValue::Text(t) => t.to_string(),
        other => panic!("not a text attribute: {other:?}"),
    }
}

/// Reads the EXR back with the exr crate and checks every sample and the channel names.
fn check_exr(path: &Path, h: &CubeHeader, expected_names: &[&str]) -> ::exr::image::FlatImage {
    use ::exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).unwrap();
    assert_eq!(image.layer_data.len(), 1);
    let layer = &image.layer_data[0];
    assert_eq!(layer.size, Vec2(h.width, h.height));
    let names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    assert_eq!(names, expected_names);
    for channel in &layer.channel_data.list {
        let name = channel.name.to_string();
        if name == EXR_STATUS_CHANNEL {
            let FlatSamples::U32(codes) = &channel.sample_data else {
                panic!("{name} is not UINT");
            };
            for y in 0..h.height {
                for x in 0..h.width {
                    assert_eq!(codes[y * h.width + x], status_value(x, y), "({x}, {y})");
                }
            }
            continue;
        }
        let samples = match &channel.sample_data {
            FlatSamples::F32(v) => v,
            other => panic!("{name} is not FLOAT: {other:?}"),
        };
        assert_eq!(samples.len(), h.width * h.height);
        let expected = |x: usize, y: usize| match name.as_str() {
            "R" => preview_value(x, y, 0),
            "G" => preview_value(x, y, 1),
            "B" => preview_value(x, y, 2),
            EXR_RESIDUAL_CHANNEL => residual_value(x, y),
            _ => {
                let b = h
                    .wavelengths_nm
                    .iter()
                    .position(|&nm| exr_channel_name(h.kind, nm) == name)
                    .unwrap_or_else(|| panic!("unexpected channel {name}"));
                value(x, y, b)
            }
        };
        for y in 0..h.height {
            for x in 0..h.width {
                assert_eq!(
                    samples[y * h.width + x],
                    expected(x, y),
                    "{name} at ({x}, {y})"
                );
            }
        }
    }
    assert_eq!(
        layer.encoding.compression,
        ::exr::compression::Compression::ZIP16
    );
    assert_eq!(layer.encoding.blocks, ::exr::image::Blocks::ScanLines);
    let legend =
        &layer.attributes.other[&::exr::meta::attribute::Text::from(EXR_STATUS_CODES_ATTRIBUTE)];
    assert_eq!(exr_text(legend), status_legend());
    assert_eq!(
        layer.encoding.line_order,
        ::exr::meta::attribute::LineOrder::Increasing
    );
    image
}

#[test]
fn format_comes_from_the_extension() {
    assert_eq!(
        CubeFormat::from_path(Path::new("a/cube.exr")).unwrap(),
        CubeFormat::Exr
    );
    assert_eq!(
        CubeFormat::from_path(Path::new("cube.EXR")).unwrap(),
        CubeFormat::Exr
    );
    assert_eq!(
        CubeFormat::from_path(Path::new("a/cube.hdr")).unwrap(),
        CubeFormat::Envi
    );
    assert_eq!(
        CubeFormat::from_path(Path::new("cube.Hdr")).unwrap(),
        CubeFormat::Envi
    );
}

#[test]
fn unknown_extension_is_refused() {
    for (path, shown) in [
        ("cube.tif", "`.tif`"),
        ("cube.raw", "`.raw`"),
        ("cube", "(none)"),
    ] {
        let Err(Error::BadArgument(message)) = CubeFormat::from_path(Path::new(path)) else {
            panic!("{path} accepted");
        };
        assert!(message.contains(shown), "{message}");
        assert!(
            message.contains(".exr") && message.contains(".hdr"),
            "{message}"
        );
    }
    let dir = test_dir("unknown-extension");
    let h = header(2, 2, &[500.0], SpectrumKind::Emission);
    let mut called = false;
    let e = write_cube(&dir.join("cube.tif"), &h, &mut |_| {
        called = true;
        Ok(())
    })
    .unwrap_err();
    assert!(matches!(e, Error::BadArgument(_)), "{e:?}");
    assert!(!called);
    assert!(listing(&dir).is_empty());
}

#[test]
fn exr_channel_names_use_a_comma_and_six_decimals() {
    assert_eq!(
        exr_channel_name(SpectrumKind::Emission, 550.0),
        "S0.550,000000nm"
    );
    assert_eq!(
        exr_channel_name(SpectrumKind::Reflectance, 380.0),
        "T.380,000000nm"
    );
    assert_eq!(
        exr_channel_name(SpectrumKind::Reflectance, 550.5),
        "T.550,500000nm"
    );
    assert_eq!(
        exr_channel_name(SpectrumKind::Emission, 1000.125),
        "S0.1000,125000nm"
    );
}

#[test]
fn exr_reflectance_round_trip() {
    let dir = test_dir("exr-reflectance");
    let path = dir.join("cube.exr");
    // 1000 nm sorts before 380 nm by name, so the channel order is not the band order.
    let h = header(
        7,
        5,
        &[380.0, 450.0, 550.5, 1000.0],
        SpectrumKind::Reflectance,
    );
    let calls = write_test_cube(&path, &h).unwrap();
    assert_eq!(calls, vec![(0, 5)]);
    let expected = [
        "B",
        "G",
        "R",
        "T.1000,000000nm",
        "T.380,000000nm",
        "T.450,000000nm",
        "T.550,500000nm",
        "metamer.relative_residual",
        "metamer.status",
    ];
    let image = check_exr(&path, &h, &expected);
    let attributes = &image.layer_data[0].attributes;
    assert_eq!(
        exr_text(
            &attributes.other[&::exr::meta::attribute::Text::from(EXR_LAYOUT_VERSION_ATTRIBUTE)]
        ),
        "1.0"
    );
    assert!(!attributes
        .other
        .contains_key(&::exr::meta::attribute::Text::from(
            EXR_EMISSIVE_UNITS_ATTRIBUTE
        )));
    assert_eq!(
        attributes.comments.as_ref().unwrap().bytes(),
        h.description.as_bytes()
    );
    assert!(image.attributes.chromaticities.is_some());
    assert_eq!(listing(&dir), vec!["cube.exr"]);
}

#[test]
fn exr_emission_has_s0_channels_and_units() {
    let dir = test_dir("exr-emission");
    let path = dir.join("cube.exr");
    let h = header(7, 5, &[400.0, 500.0, 600.0, 700.0], SpectrumKind::Emission);
    write_test_cube(&path, &h).unwrap();
    let expected = [
        "B",
        "G",
        "R",
        "S0.400,000000nm",
        "S0.500,000000nm",
        "S0.600,000000nm",
        "S0.700,000000nm",
        "metamer.relative_residual",
        "metamer.status",
    ];
    let image = check_exr(&path, &h, &expected);
    let other = &image.layer_data[0].attributes.other;
    assert_eq!(
        exr_text(&other[&::exr::meta::attribute::Text::from(EXR_EMISSIVE_UNITS_ATTRIBUTE)]),
        EXR_EMISSIVE_UNITS
    );
    assert_eq!(
        exr_text(&other[&::exr::meta::attribute::Text::from(EXR_LAYOUT_VERSION_ATTRIBUTE)]),
        "1.0"
    );
}

#[test]
fn exr_blocks_of_16_rows_with_a_shorter_last() {
    let dir = test_dir("exr-blocks");
    let path = dir.join("tall.exr");
    let h = header(3, 37, &[450.0, 650.0], SpectrumKind::Reflectance);
    let calls = write_test_cube(&path, &h).unwrap();
    assert_eq!(calls, vec![(0, 16), (16, 16), (32, 5)]);
    check_exr(
        &path,
        &h,
        &[
            "B",
            "G",
            "R",
            "T.450,000000nm",
            "T.650,000000nm",
            "metamer.relative_residual",
            "metamer.status",
        ],
    );
    let meta = ::exr::meta::MetaData::read_from_file(&path, true).unwrap();
    assert_eq!(meta.headers[0].chunk_count, 3);
}

mod envi;
