//! Tests of the ENVI files, and of what both formats share (temporaries, cancel, refusals).

use super::*;

/// The ENVI header as key → value, a braced value kept whole (it may span lines).
fn parse_envi_header(text: &str) -> HashMap<String, String> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("ENVI"));
    let lines: Vec<&str> = lines.collect();
    let mut fields = HashMap::new();
    let mut i = 0;
    while i < lines.len() {
        let (key, value) = lines[i].split_once(" = ").expect("key = value");
        let mut value = value.to_string();
        if value.starts_with('{') {
            while !value.ends_with('}') {
                i += 1;
                value.push('\n');
                value.push_str(lines[i]);
            }
        }
        assert!(
            fields.insert(key.to_string(), value).is_none(),
            "{key} twice"
        );
        i += 1;
    }
    fields
}

fn envi_list(value: &str) -> Vec<String> {
    let inner = value.strip_prefix('{').unwrap().strip_suffix('}').unwrap();
    inner.split(',').map(|s| s.trim().to_string()).collect()
}

/// Reads the raw file by offset and checks every sample.
fn check_envi(path: &Path, h: &CubeHeader) {
    let fields = parse_envi_header(&fs::read_to_string(path).unwrap());
    for (key, value) in [
        ("samples", h.width.to_string()),
        ("lines", h.height.to_string()),
        ("bands", h.bands().to_string()),
        ("header offset", "0".into()),
        ("file type", "ENVI Standard".into()),
        ("data type", "4".into()),
        ("interleave", "bsq".into()),
        ("byte order", "0".into()),
        ("wavelength units", "Nanometers".into()),
        (
            "spectrum kind",
            match h.kind {
                SpectrumKind::Emission => "emission",
                SpectrumKind::Reflectance => "reflectance",
            }
            .into(),
        ),
    ] {
        assert_eq!(fields.get(key), Some(&value), "{key}");
    }
    let wavelengths: Vec<f64> = envi_list(&fields["wavelength"])
        .iter()
        .map(|w| w.parse().unwrap())
        .collect();
    assert_eq!(wavelengths, h.wavelengths_nm);
    let names = envi_list(&fields["band names"]);
    let expected: Vec<String> = h
        .wavelengths_nm
        .iter()
        .map(|w| format!("{w:.6} nm"))
        .collect();
    assert_eq!(names, expected);
    assert_eq!(
        fields["description"],
        format!("{{{}}}", h.description.replace('{', "(").replace('}', ")"))
    );

    let raw = fs::read(envi_data_path(path)).unwrap();
    assert_eq!(raw.len(), h.width * h.height * h.bands() * 4);
    for b in 0..h.bands() {
        for y in 0..h.height {
            for x in 0..h.width {
                let at = ((b * h.height + y) * h.width + x) * 4;
                let v = f32::from_le_bytes(raw[at..at + 4].try_into().unwrap());
                assert_eq!(v, value(x, y, b), "({x}, {y}, {b})");
            }
        }
    }
    check_envi_status(path, h);
}

/// The status side file: the same size, two bands (code, relative residual), the legend.
fn check_envi_status(path: &Path, h: &CubeHeader) {
    let status = envi_status_path(path);
    let fields = parse_envi_header(&fs::read_to_string(&status).unwrap());
    for (key, value) in [
        ("samples", h.width.to_string()),
        ("lines", h.height.to_string()),
        ("bands", "2".into()),
        ("data type", "4".into()),
        ("interleave", "bsq".into()),
        ("byte order", "0".into()),
        ("band names", "{ status, relative residual }".into()),
        ("status codes", format!("{{{}}}", status_legend())),
    ] {
        assert_eq!(fields.get(key), Some(&value), "{key}");
    }
    let raw = fs::read(envi_data_path(&status)).unwrap();
    assert_eq!(raw.len(), h.width * h.height * 2 * 4);
    let sample = |b: usize, x: usize, y: usize| {
        let at = ((b * h.height + y) * h.width + x) * 4;
        f32::from_le_bytes(raw[at..at + 4].try_into().unwrap())
    };
    for y in 0..h.height {
        for x in 0..h.width {
            assert_eq!(sample(0, x, y), status_value(x, y) as f32, "({x}, {y})");
            assert_eq!(sample(1, x, y), residual_value(x, y), "({x}, {y})");
        }
    }
}

#[test]
fn envi_round_trip() {
    let dir = test_dir("envi");
    let path = dir.join("cube.hdr");
    let h = header(7, 5, &[380.0, 450.0, 550.5, 1000.0], SpectrumKind::Emission);
    let calls = write_test_cube(&path, &h).unwrap();
    assert_eq!(calls, vec![(0, 5)]);
    check_envi(&path, &h);
    assert_eq!(
        listing(&dir),
        vec!["cube.hdr", "cube.raw", "cube.status.hdr", "cube.status.raw"]
    );
}

#[test]
fn envi_blocks_of_16_rows_with_a_shorter_last() {
    let dir = test_dir("envi-blocks");
    let path = dir.join("tall.hdr");
    let h = header(3, 37, &[450.0, 550.0, 650.0], SpectrumKind::Reflectance);
    let calls = write_test_cube(&path, &h).unwrap();
    assert_eq!(calls, vec![(0, 16), (16, 16), (32, 5)]);
    check_envi(&path, &h);
}

/// During `fill` only the temporaries exist; the targets appear at the end.
#[test]
fn temporaries_beside_the_target_until_the_end() {
    for (file, during, after) in [
        ("cube.exr", vec![".cube.exr.partial"], vec!["cube.exr"]),
        (
            "cube.hdr",
            vec![
                ".cube.hdr.partial",
                ".cube.raw.partial",
                ".cube.status.hdr.partial",
                ".cube.status.raw.partial",
            ],
            vec!["cube.hdr", "cube.raw", "cube.status.hdr", "cube.status.raw"],
        ),
    ] {
        let dir = test_dir(&format!("temporaries-{file}"));
        let h = header(2, 20, &[500.0, 600.0], SpectrumKind::Emission);
        let mut calls = 0;
        write_cube(&dir.join(file), &h, &mut |_| {
            calls += 1;
            assert_eq!(listing(&dir), during);
            Ok(())
        })
        .unwrap();
        assert_eq!(calls, 2);
        assert_eq!(listing(&dir), after);
    }
}

/// The ENVI data files are sized to the whole cube before the first block is filled (the layout:
/// each block then writes its rows of every band at their offsets), the status file to two bands.
#[test]
fn envi_data_files_have_their_full_size_from_the_start() {
    let dir = test_dir("envi-sized");
    let h = header(3, 37, &[450.0, 550.0, 650.0, 750.0], SpectrumKind::Emission);
    let mut calls = 0;
    write_cube(&dir.join("cube.hdr"), &h, &mut |_| {
        calls += 1;
        if calls == 1 {
            let size = |name: &str| fs::metadata(dir.join(name)).unwrap().len();
            assert_eq!(size(".cube.raw.partial"), 3 * 37 * 4 * 4);
            assert_eq!(size(".cube.status.raw.partial"), 3 * 37 * 2 * 4);
        }
        Ok(())
    })
    .unwrap();
    assert_eq!(calls, 3);
}

#[test]
fn cancelled_halfway_leaves_nothing() {
    for file in ["cube.exr", "cube.hdr"] {
        let dir = test_dir(&format!("cancel-{file}"));
        let h = header(3, 37, &[500.0, 600.0], SpectrumKind::Reflectance);
        let mut calls = Vec::new();
        let e = write_cube(&dir.join(file), &h, &mut |block| {
            calls.push(block.y0);
            if block.y0 >= 16 {
                return Err(Error::Cancelled);
            }
            block.spectra.fill(1.0);
            Ok(())
        })
        .unwrap_err();
        assert_eq!(e, Error::Cancelled, "{file}");
        assert_eq!(calls, vec![0, 16], "{file}");
        assert!(listing(&dir).is_empty(), "{file}: {:?}", listing(&dir));
    }
}

#[test]
fn cancelled_keeps_the_old_files() {
    for (file, targets) in [
        ("cube.exr", vec!["cube.exr"]),
        ("cube.hdr", vec!["cube.hdr", "cube.raw"]),
    ] {
        let dir = test_dir(&format!("keep-{file}"));
        for t in &targets {
            fs::write(dir.join(t), "old").unwrap();
        }
        let h = header(3, 37, &[500.0], SpectrumKind::Emission);
        let e = write_cube(&dir.join(file), &h, &mut |block| {
            if block.y0 > 0 {
                Err(Error::Cancelled)
            } else {
                Ok(())
            }
        })
        .unwrap_err();
        assert_eq!(e, Error::Cancelled);
        assert_eq!(listing(&dir), targets);
        for t in &targets {
            assert_eq!(fs::read_to_string(dir.join(t)).unwrap(), "old", "{t}");
        }
    }
}

#[test]
fn a_resized_buffer_is_refused() {
    for file in ["cube.exr", "cube.hdr"] {
        let dir = test_dir(&format!("resized-{file}"));
        let h = header(3, 4, &[500.0, 600.0], SpectrumKind::Emission);
        let e = write_cube(&dir.join(file), &h, &mut |block| {
            block.spectra.push(0.0);
            Ok(())
        })
        .unwrap_err();
        assert!(
            matches!(
                e,
                Error::Mismatch {
                    expected: 24,
                    found: 25,
                    ..
                }
            ),
            "{file}: {e:?}"
        );
        assert!(listing(&dir).is_empty(), "{file}");
    }
}

#[test]
fn a_missing_folder_is_a_write_error() {
    for file in ["cube.exr", "cube.hdr"] {
        let dir = test_dir(&format!("missing-{file}"));
        let path = dir.join("no such folder").join(file);
        let h = header(2, 2, &[500.0], SpectrumKind::Emission);
        let mut called = false;
        let e = write_cube(&path, &h, &mut |_| {
            called = true;
            Ok(())
        })
        .unwrap_err();
        let Error::Write { file: named, .. } = &e else {
            panic!("{file}: {e:?}");
        };
        // ENVI checks its data file first.
        let expected = if file == "cube.hdr" {
            envi_data_path(&path)
        } else {
            path.clone()
        };
        assert_eq!(named, &expected.display().to_string());
        let message = e.to_string();
        assert!(
            message.starts_with(&format!("{}: cannot write: ", expected.display())),
            "{message}"
        );
        assert!(message.contains("no such folder"), "{message}");
        assert!(!called);
        assert!(listing(&dir).is_empty());
    }
}

#[test]
fn a_target_that_is_a_folder_is_a_write_error() {
    for (file, folder) in [
        ("cube.exr", "cube.exr"),
        ("cube.hdr", "cube.raw"),
        ("cube.hdr", "cube.hdr"),
    ] {
        let dir = test_dir(&format!("folder-{file}-{folder}"));
        fs::create_dir(dir.join(folder)).unwrap();
        let h = header(2, 2, &[500.0], SpectrumKind::Reflectance);
        let mut called = false;
        let e = write_cube(&dir.join(file), &h, &mut |_| {
            called = true;
            Ok(())
        })
        .unwrap_err();
        let message = e.to_string();
        assert!(matches!(e, Error::Write { .. }), "{e:?}");
        assert!(
            message.contains(folder) && message.contains("cannot write"),
            "{message}"
        );
        assert!(!called);
        assert_eq!(listing(&dir), vec![folder]);
    }
}

#[test]
fn impossible_headers_are_refused_before_any_file() {
    let good = header(2, 2, &[500.0, 600.0], SpectrumKind::Emission);
    let mut cases = Vec::new();
    cases.push(CubeHeader {
        width: 0,
        ..good.clone()
    });
    cases.push(CubeHeader {
        height: 0,
        ..good.clone()
    });
    cases.push(CubeHeader {
        wavelengths_nm: vec![],
        ..good.clone()
    });
    cases.push(CubeHeader {
        wavelengths_nm: vec![500.0, f64::NAN],
        ..good.clone()
    });
    cases.push(CubeHeader {
        wavelengths_nm: vec![-1.0, 500.0],
        ..good.clone()
    });
    cases.push(CubeHeader {
        wavelengths_nm: vec![0.0, 500.0],
        ..good.clone()
    });
    cases.push(CubeHeader {
        wavelengths_nm: vec![600.0, 500.0],
        ..good.clone()
    });
    cases.push(CubeHeader {
        wavelengths_nm: vec![500.0000001, 500.0000002],
        ..good.clone()
    });
    cases.push(CubeHeader {
        width: usize::MAX,
        height: usize::MAX,
        ..good.clone()
    });
    for file in ["cube.exr", "cube.hdr"] {
        let dir = test_dir(&format!("bad-header-{file}"));
        write_cube(&dir.join(file), &good, &mut |_| Ok(())).unwrap();
        fs::remove_file(dir.join(file)).unwrap();
        for other in ["cube.raw", "cube.status.hdr", "cube.status.raw"] {
            let _ = fs::remove_file(dir.join(other));
        }
        for h in &cases {
            let e = write_cube(&dir.join(file), h, &mut |_| Ok(())).unwrap_err();
            assert!(matches!(e, Error::BadArgument(_)), "{h:?}: {e:?}");
            assert!(listing(&dir).is_empty(), "{h:?}");
        }
    }
}
