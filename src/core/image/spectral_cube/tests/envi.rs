//! The ENVI reader on every layout, data type and byte order, and its refusals.

use crate::core::image::spectral_cube::SpectralCube;
use std::path::{Path, PathBuf};

/// A 3 × 2 cube of 4 bands whose value at (x, y, b) is 60·b + 10·y + x (within a byte), in `layout`
/// as `dtype` numbers (`big`-endian or not) after `offset` bytes, with its header.
fn write(dir: &Path, layout: &str, dtype: u32, big: bool, offset: usize) -> PathBuf {
    let (w, h, b) = (3usize, 2usize, 4usize);
    let value = |x: usize, y: usize, band: usize| (60 * band + 10 * y + x) as f64;
    let mut order = Vec::new();
    match layout {
        "bsq" => {
            for band in 0..b {
                for y in 0..h {
                    for x in 0..w {
                        order.push(value(x, y, band));
                    }
                }
            }
        }
        "bil" => {
            for y in 0..h {
                for band in 0..b {
                    for x in 0..w {
                        order.push(value(x, y, band));
                    }
                }
            }
        }
        _ => {
            for y in 0..h {
                for x in 0..w {
                    for band in 0..b {
                        order.push(value(x, y, band));
                    }
                }
            }
        }
    }
    let mut bytes = vec![7u8; offset];
    for v in order {
        let mut push = |le: Vec<u8>, be: Vec<u8>| bytes.extend(if big { be } else { le });
        match dtype {
            1 => push(vec![v as u8], vec![v as u8]),
            2 => push(
                (v as i16).to_le_bytes().to_vec(),
                (v as i16).to_be_bytes().to_vec(),
            ),
            12 => push(
                (v as u16).to_le_bytes().to_vec(),
                (v as u16).to_be_bytes().to_vec(),
            ),
            4 => push(
                (v as f32).to_le_bytes().to_vec(),
                (v as f32).to_be_bytes().to_vec(),
            ),
            _ => push(v.to_le_bytes().to_vec(), v.to_be_bytes().to_vec()),
        }
    }
    let name = format!("c_{layout}_{dtype}_{big}_{offset}");
    std::fs::write(dir.join(format!("{name}.img")), bytes).unwrap();
    let hdr = dir.join(format!("{name}.hdr"));
    std::fs::write(
        &hdr,
        format!(
            "ENVI\nsamples = {w}\nlines = {h}\nbands = {b}\nheader offset = {offset}\n\
             data type = {dtype}\ninterleave = {layout}\nbyte order = {}\n\
             wavelength units = Micrometers\nwavelength = {{0.4, 0.5,\n 0.6, 0.7}}\n",
            big as u8
        ),
    )
    .unwrap();
    hdr
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metamer-envi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_layout_type_and_byte_order_reads_the_same_cube() {
    let d = dir("layouts");
    for layout in ["bsq", "bil", "bip"] {
        for dtype in [1, 2, 4, 5, 12] {
            for big in [false, true] {
                let hdr = write(&d, layout, dtype, big, if big { 5 } else { 0 });
                let cube = SpectralCube::read_envi(&hdr)
                    .unwrap_or_else(|e| panic!("{layout} {dtype} {big}: {e}"));
                assert_eq!((cube.width, cube.height, cube.bands()), (3, 2, 4));
                assert_eq!(cube.wavelengths_nm, [400.0, 500.0, 600.0, 700.0]);
                for y in 0..2 {
                    for x in 0..3 {
                        let expected: Vec<f32> =
                            (0..4).map(|b| (60 * b + 10 * y + x) as f32).collect();
                        assert_eq!(cube.spectrum(x, y), expected, "{layout} {dtype} {big}");
                    }
                }
            }
        }
    }
}

#[test]
fn a_header_that_does_not_add_up_is_refused_with_what_was_found() {
    let d = dir("bad");
    let hdr = write(&d, "bsq", 4, false, 0);
    let text = std::fs::read_to_string(&hdr).unwrap();
    for (change, needle) in [
        (
            text.replace("bands = 4", "bands = 5"),
            "4 wavelengths for 5 bands",
        ),
        (
            text.replace("data type = 4", "data type = 3"),
            "data type 3",
        ),
        (
            text.replace("interleave = bsq", "interleave = xyz"),
            "interleave `xyz`",
        ),
        (text.replace("0.6, 0.7", "0.6, 0.55"), "must increase"),
        (
            text.replace("wavelength = {0.4, 0.5,\n 0.6, 0.7}\n", ""),
            "no `wavelength`",
        ),
        (text.replace("ENVI\n", "NOPE\n"), "first line"),
        (
            text.replace("samples = 3", "samples = x"),
            "not a whole number",
        ),
        (
            text.replace(
                "wavelength units = Micrometers",
                "wavelength units = Parsecs",
            ),
            "parsecs",
        ),
    ] {
        std::fs::write(&hdr, &change).unwrap();
        let e = SpectralCube::read_envi(&hdr).unwrap_err().to_string();
        assert!(
            needle.split('|').any(|n| e.contains(n)),
            "{e:?} lacks {needle:?}"
        );
        assert!(
            e.contains(&*hdr.file_name().unwrap().to_string_lossy()),
            "{e}"
        );
    }
    // A data file of another size than the header says.
    std::fs::write(&hdr, &text).unwrap();
    std::fs::write(hdr.with_extension("img"), [0u8; 10]).unwrap();
    let e = SpectralCube::read_envi(&hdr).unwrap_err().to_string();
    assert!(e.contains("holds 10 bytes") && e.contains("need 96"), "{e}");
}

#[test]
fn a_cube_written_by_metamer_cube_reads_back_exactly() {
    use crate::core::export::cube_file::{write_cube, CubeHeader, RowBlock, SpectrumKind};
    let d = dir("round-trip");
    let path = d.join("cube.hdr");
    let header = CubeHeader {
        width: 5,
        height: 19,
        wavelengths_nm: vec![380.0, 450.5, 550.0, 700.0],
        kind: SpectrumKind::Reflectance,
        description: "round trip".into(),
    };
    let value = |x: usize, y: usize, b: usize| 0.001 * (x + 10 * y + 1000 * b) as f32;
    write_cube(&path, &header, &mut |block: &mut RowBlock| {
        let (y0, width) = (block.y0, block.width);
        for r in 0..block.rows {
            for x in 0..width {
                for (b, v) in block.spectrum_mut(r, x).iter_mut().enumerate() {
                    *v = value(x, y0 + r, b);
                }
            }
        }
        Ok(())
    })
    .unwrap();
    let cube = SpectralCube::read_envi(&path).unwrap();
    assert_eq!((cube.width, cube.height), (5, 19));
    assert_eq!(cube.wavelengths_nm, header.wavelengths_nm);
    for y in 0..19 {
        for x in 0..5 {
            let expected: Vec<f32> = (0..4).map(|b| value(x, y, b)).collect();
            assert_eq!(cube.spectrum(x, y), expected);
        }
    }
}
