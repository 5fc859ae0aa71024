//! The loaders against files written by the project's own writers and by hand (the ENVI layouts
//! are in `envi.rs`; files written by colour-science and numpy are read in
//! `python/tests/test_evaluate.py`).

mod envi;

use super::*;
use crate::core::export::cube_file::{write_cube, CubeHeader, RowBlock};
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metamer-cube-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A value per (x, y, band) that no two places share.
fn value(x: usize, y: usize, b: usize) -> f32 {
    0.001 * (x + 10 * y + 1000 * b) as f32
}

fn write_with_metamer(path: &Path, kind: SpectrumKind, nm: &[f64], w: usize, h: usize) {
    let header = CubeHeader {
        width: w,
        height: h,
        wavelengths_nm: nm.to_vec(),
        kind,
        description: "round trip".into(),
    };
    write_cube(path, &header, &mut |block: &mut RowBlock| {
        let y0 = block.y0;
        for r in 0..block.rows {
            for x in 0..w {
                for (b, v) in block.spectrum_mut(r, x).iter_mut().enumerate() {
                    *v = value(x, y0 + r, b);
                }
            }
        }
        Ok(())
    })
    .unwrap();
}

fn assert_cube(cube: &SpectralCube, nm: &[f64], w: usize, h: usize) {
    assert_eq!((cube.width, cube.height), (w, h));
    assert_eq!(cube.wavelengths_nm, nm);
    for y in 0..h {
        for x in 0..w {
            let expected: Vec<f32> = (0..nm.len()).map(|b| value(x, y, b)).collect();
            assert_eq!(cube.spectrum(x, y), expected, "({x}, {y})");
        }
    }
}

#[test]
fn an_exr_written_by_metamer_cube_reads_back_exactly_in_both_kinds() {
    let d = dir("exr");
    // 1000 nm sorts before 380 nm by name: the reader must order the bands by wavelength.
    let nm = [380.0, 450.5, 550.0, 1000.0];
    for kind in [SpectrumKind::Emission, SpectrumKind::Reflectance] {
        let path = d.join(format!("{}.exr", kind.name()));
        write_with_metamer(&path, kind, &nm, 5, 37);
        let cube = SpectralCube::open(&path).unwrap();
        assert_eq!(cube.kind, kind);
        assert_cube(&cube, &nm, 5, 37);
        // The preview and the status channels are reported as left out.
        assert!(
            cube.notes
                .iter()
                .any(|n| n.contains("metamer.status") && n.contains("R")),
            "{:?}",
            cube.notes
        );
    }
}

/// Writes an EXR of the given channels (each a function of (x, y)) with the exr crate's
/// high-level writer, `f16` or f32 samples.
fn write_channels(path: &Path, w: usize, h: usize, names: &[&str], half: bool) {
    use ::exr::prelude::*;
    let list: Vec<AnyChannel<FlatSamples>> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let v = (0..w * h).map(move |i| 0.25 * (c + 1) as f32 + 0.001 * i as f32);
            let samples = if half {
                FlatSamples::F16(v.map(f16::from_f32).collect())
            } else {
                FlatSamples::F32(v.collect())
            };
            AnyChannel::new(*name, samples)
        })
        .collect();
    let layer = Layer::new(
        (w, h),
        LayerAttributes::named("spectral"),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list.into()),
    );
    Image::from_layer(layer).write().to_file(path).unwrap();
}

#[test]
fn an_exr_of_the_layout_is_read_by_its_spectral_channels_whatever_else_it_holds() {
    let d = dir("layout");
    // A bispectral reflectance with an emission beside it, f16, in micrometres and nanometres.
    let path = d.join("bi.exr");
    let names = [
        "T.0,5um",
        "T.400nm",
        "T.400nm.500nm",
        "S0.400nm",
        "S1.400nm",
        "R",
    ];
    write_channels(&path, 3, 2, &names, true);
    let cube = SpectralCube::read_exr(&path).unwrap();
    assert_eq!(cube.kind, SpectrumKind::Reflectance);
    assert_eq!(cube.wavelengths_nm, [400.0, 500.0]);
    // T.400nm is the channel written second (0.5), T.0,5um the first (0.25), to f16's precision.
    let expected = |c: usize, i: usize| 0.25 * (c + 1) as f32 + 0.001 * i as f32;
    for i in 0..6 {
        let got = cube.pixel(i);
        assert!((got[0] - expected(1, i)).abs() < 1e-3, "{got:?}");
        assert!((got[1] - expected(0, i)).abs() < 1e-3, "{got:?}");
    }
    let notes = cube.notes.join(" | ");
    for needle in [
        "re-radiation",
        "polarised",
        "the reflectance is read",
        "(R)",
    ] {
        assert!(notes.contains(needle), "{notes} lacks {needle}");
    }
    // An emission only: S0, f32, exact.
    let path = d.join("light.exr");
    write_channels(&path, 2, 2, &["S0.600nm", "S0.500nm"], false);
    let cube = SpectralCube::read_exr(&path).unwrap();
    assert_eq!(cube.kind, SpectrumKind::Emission);
    assert_eq!(cube.wavelengths_nm, [500.0, 600.0]);
    assert_eq!(cube.pixel(3), [expected(1, 3), expected(0, 3)]);
    // Refusals: no spectral channel, a frequency band, not an EXR at all.
    write_channels(&d.join("rgb.exr"), 2, 2, &["R", "G", "B"], false);
    let e = SpectralCube::read_exr(&d.join("rgb.exr"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no spectral channels") && e.contains("B, G, R"),
        "{e}"
    );
    write_channels(&d.join("hz.exr"), 2, 2, &["S0.5,4e14Hz", "S0.500nm"], false);
    let e = SpectralCube::read_exr(&d.join("hz.exr"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("frequency"), "{e}");
    std::fs::write(d.join("junk.exr"), b"not an exr").unwrap();
    let e = SpectralCube::open(&d.join("junk.exr"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("junk.exr") && e.contains("not a readable OpenEXR"),
        "{e}"
    );
}

/// Writes band `b` of [`value`] as a 16-bit PNG (the value × 10000 as the code).
fn write_band(path: &Path, w: usize, h: usize, b: usize) {
    let img =
        image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(w as u32, h as u32, |x, y| {
            image::Luma([(value(x as usize, y as usize, b) * 10000.0).round() as u16])
        });
    img.save(path).unwrap();
}

#[test]
fn a_band_folder_reads_16_bit_codes_with_the_wavelengths_of_the_names_or_given() {
    let d = dir("bands");
    let nm = [400.0, 550.0, 700.0];
    for (b, l) in nm.iter().enumerate() {
        write_band(&d.join(format!("scene_{l}.png")), 4, 3, b);
    }
    std::fs::write(d.join("readme.txt"), "not a band").unwrap();
    let cube = SpectralCube::open(&d).unwrap();
    assert_eq!(cube.wavelengths_nm, nm);
    assert_eq!(cube.kind, SpectrumKind::Reflectance);
    for y in 0..3 {
        for x in 0..4 {
            for b in 0..3 {
                let code = (value(x, y, b) * 10000.0).round();
                assert_eq!(cube.spectrum(x, y)[b], code / 65535.0);
            }
        }
    }
    assert!(
        cube.notes.iter().any(|n| n.contains("1 other file")),
        "{:?}",
        cube.notes
    );

    // CAVE's names number the bands: the wavelengths must be given.
    let cave = dir("cave");
    for b in 0..3 {
        write_band(&cave.join(format!("balloons_ms_{:02}.png", b + 1)), 4, 3, b);
    }
    let e = SpectralCube::open(&cave).unwrap_err().to_string();
    assert!(
        e.contains("number the bands (1–3)") && e.contains("give the wavelengths"),
        "{e}"
    );
    let cube = SpectralCube::read_band_folder(&cave, Some(&[400.0, 410.0, 420.0])).unwrap();
    assert_eq!(cube.wavelengths_nm, [400.0, 410.0, 420.0]);
    assert_eq!(
        cube.spectrum(3, 2)[2],
        (value(3, 2, 2) * 10000.0).round() / 65535.0
    );
    let e = SpectralCube::read_band_folder(&cave, Some(&[400.0, 410.0])).unwrap_err();
    assert!(
        e.to_string()
            .contains("2 wavelengths given for 3 band images"),
        "{e}"
    );
    let e = SpectralCube::read_band_folder(&cave, Some(&[400.0, 390.0, 420.0])).unwrap_err();
    assert!(e.to_string().contains("must increase"), "{e}");

    // A band of another size, and a folder with no bands.
    write_band(&cave.join("balloons_ms_04.png"), 5, 3, 0);
    let e = SpectralCube::read_band_folder(&cave, Some(&[1.0, 2.0, 3.0, 4.0])).unwrap_err();
    assert!(
        e.to_string().contains("5 × 3 pixels, but the first band"),
        "{e}"
    );
    let empty = dir("empty");
    let e = SpectralCube::open(&empty).unwrap_err().to_string();
    assert!(e.contains("no band images"), "{e}");
}

#[test]
fn band_numbers_are_read_from_the_end_of_the_name() {
    for (name, n) in [
        ("x_550.png", Some(550.0)),
        ("x_550nm.tif", Some(550.0)),
        ("x_412.5.png", Some(412.5)),
        ("balloons_ms_01.png", Some(1.0)),
        ("x.png", None),
        ("x_550.txt", None),
        ("x_550.jpg", None),
        // A name ending in a character of several bytes (found by the fuzz target band_folder).
        ("x_55\u{FFFD}nm.png", None),
        ("é_550.png", Some(550.0)),
        ("x_550\u{FFFD}.png", None),
    ] {
        assert_eq!(bands::band_number(Path::new(name)), n, "{name}");
    }
}

#[test]
fn open_names_what_it_reads_for_other_paths() {
    let d = dir("open");
    std::fs::write(d.join("x.png"), b"png").unwrap();
    let e = SpectralCube::open(&d.join("x.png"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not a spectral image") && e.contains(".hdr"),
        "{e}"
    );
    let e = SpectralCube::open(&d.join("missing.cube"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.cube"), "{e}");
}

#[test]
fn the_shipped_ces99_cube_holds_the_shipped_csv_in_its_documented_layout() {
    use crate::core::spectra::builtin;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cube = SpectralCube::open(&root.join("assets/cubes/ces99.hdr")).unwrap();
    let ces = builtin::reflectances("cie2017-ces").unwrap();
    assert_eq!(cube.wavelengths_nm, ces.wavelengths_nm);
    assert_eq!(
        (cube.width, cube.height, cube.kind),
        (66, 54, SpectrumKind::Reflectance)
    );
    assert!(cube.notes.is_empty(), "{:?}", cube.notes);
    for y in 0..54 {
        for x in 0..66 {
            let n = (y / 6) * 11 + x / 6;
            let expected: Vec<f32> = ces.columns[n].iter().map(|v| *v as f32).collect();
            assert_eq!(
                cube.spectrum(x, y),
                expected,
                "({x}, {y}) is CES{:02}",
                n + 1
            );
        }
    }
    let ohta = SpectralCube::open(&root.join("assets/cubes/ohta1997_colorchecker.exr")).unwrap();
    assert_eq!((ohta.width, ohta.height, ohta.bands()), (6, 4, 16));
    assert_eq!(ohta.kind, SpectrumKind::Reflectance);
}

#[test]
fn a_radiance_hdr_is_an_rgb_image_and_an_envi_header_a_cube() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let radiance = root.join("fuzz/seeds/image/float.hdr");
    assert!(!is_spectral_path(&radiance));
    assert!(crate::core::image::LinearImage::load(&radiance).is_ok());
    assert!(is_spectral_path(&root.join("assets/cubes/ces99.hdr")));
    assert!(is_spectral_path(
        &root.join("assets/cubes/ohta1997_colorchecker.exr")
    ));
    assert!(!is_spectral_path(&root.join("fuzz/seeds/image/float.exr")));
    assert!(!is_spectral_path(&root.join("assets/photos/astronaut.png")));
    assert!(is_spectral_path(&root.join("assets/cubes")));
}
