//! `metamer slices` and `metamer cube` through the real binary: what they write, what they print,
//! and the bad inputs that must each give one line and leave nothing behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn metamer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metamer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure: non-zero exit, nothing on stdout, exactly one line on stderr, no panic.
fn assert_one_line_error(o: &Output, needle: &str) {
    let err = stderr(o);
    assert!(!o.status.success(), "exit 0 with stderr {err:?}");
    assert!(
        o.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(err.lines().count(), 1, "stderr: {err:?}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(needle), "{err:?} lacks {needle:?}");
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metamer-cli-img-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small photo-like 8-bit PNG.
fn png(d: &Path) -> PathBuf {
    let p = d.join("in.png");
    let codes = metamer::core::image::synthetic::photo_like_codes(24, 12, 6, 3);
    image::RgbImage::from_raw(24, 12, codes)
        .unwrap()
        .save(&p)
        .unwrap();
    p
}

#[test]
fn slices_writes_one_png_per_wavelength_and_lists_them() {
    let d = dir("slices");
    let input = png(&d);
    let out = d.join("out");
    let o = metamer(&[
        "slices",
        "--image",
        s(&input),
        "--wavelengths",
        "450,552.5",
        "--out",
        s(&out),
        "--bits",
        "8",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stderr.is_empty(), "--quiet: {}", stderr(&o));
    let listed: Vec<String> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(
        listed,
        [
            s(&out.join("slice_450nm.png")),
            s(&out.join("slice_552.5nm.png"))
        ]
    );
    let img = image::open(&listed[1]).unwrap();
    assert_eq!((img.width(), img.height()), (24, 12));
    assert!(matches!(img, image::DynamicImage::ImageLuma8(_)));
    // Without --quiet, the summary names the pixels and colours.
    let o = metamer(&["slices", "--image", s(&input), "--out", s(&out)]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("288 pixels"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("interpolation"), "{}", stderr(&o));
    // A wavelength between grid samples is read by interpolation, and said so (issue 36,
    // item 9); one off the grid is refused in one line.
    let o = metamer(&[
        "slices",
        "--image",
        s(&input),
        "--wavelengths",
        "452",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "452 nm lies between the grid's samples 450 and 455 nm: read by linear interpolation"
        ),
        "{}",
        stderr(&o)
    );
    let o = metamer(&[
        "slices",
        "--image",
        s(&input),
        "--wavelengths",
        "452,850",
        "--out",
        s(&out),
    ]);
    assert_one_line_error(&o, "850 nm is outside the grid 380–780 nm");
    assert!(
        image::open(out.join("slice_650nm.png"))
            .unwrap()
            .as_luma16()
            .is_some(),
        "16-bit by default"
    );
}

#[test]
fn cube_writes_exr_envi_and_csv() {
    let d = dir("cube");
    let input = png(&d);
    for name in ["c.exr", "c.hdr"] {
        let o = metamer(&[
            "cube",
            "--image",
            s(&input),
            "--out",
            s(&d.join(name)),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(
        std::fs::metadata(d.join("c.raw")).unwrap().len(),
        24 * 12 * 81 * 4
    );
    let o = metamer(&[
        "cube",
        "--image",
        s(&input),
        "--out",
        s(&d.join("p.csv")),
        "--pixel",
        "3,4",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("p.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), "wavelength_nm,x3_y4");
    assert_eq!(text.lines().count(), 82);
    // The CSV's spectrum is what `reconstruct` gives that pixel.
    let code = image::open(&input).unwrap().to_rgb8().get_pixel(3, 4).0;
    let rgb = format!(
        "{},{},{}",
        code[0] as f64 / 255.0,
        code[1] as f64 / 255.0,
        code[2] as f64 / 255.0
    );
    // (`cube` reads a photo as reflectances under D65 in [0, 1] by default; `reconstruct` is told.)
    let o = metamer(&[
        "reconstruct",
        "--rgb",
        &rgb,
        "--rgb-space",
        "srgb",
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let want = v["values"].as_array().unwrap();
    for (line, w) in text.lines().skip(1).zip(want) {
        let got: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
        let w = w.as_f64().unwrap();
        assert!((got - w).abs() <= 1e-6 * w.abs().max(1e-9), "{got} vs {w}");
    }
}

#[test]
fn nan_pixels_of_an_exr_are_reported_per_pixel_and_written_as_zero() {
    let d = dir("nan");
    let input = d.join("nan.exr");
    let mut img = image::Rgb32FImage::from_pixel(6, 4, image::Rgb([0.2, 0.3, 0.1]));
    img.put_pixel(2, 1, image::Rgb([f32::NAN, 0.3, 0.1]));
    img.put_pixel(5, 3, image::Rgb([0.2, f32::INFINITY, 0.1]));
    img.save(&input).unwrap();
    let out = d.join("c.hdr");
    let o = metamer(&["cube", "--image", s(&input), "--out", s(&out), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("2 pixel(s) hold NaN or ±∞")
            && err.contains("(2, 1)")
            && err.contains("(5, 3)"),
        "{err}"
    );
    let raw = std::fs::read(d.join("c.raw")).unwrap();
    let at = |b: usize, x: usize, y: usize| {
        f32::from_le_bytes(raw[((b * 4 + y) * 6 + x) * 4..][..4].try_into().unwrap())
    };
    for b in 0..81 {
        assert_eq!(at(b, 2, 1), 0.0);
        assert_eq!(at(b, 5, 3), 0.0);
        assert!(at(b, 0, 0).is_finite());
    }
    assert!((0..81).any(|b| at(b, 0, 0) > 0.0));
    // The status side file marks exactly those two pixels invalid (code 0), the rest converged.
    let status = std::fs::read(d.join("c.status.raw")).unwrap();
    assert_eq!(status.len(), 6 * 4 * 2 * 4);
    for y in 0..4 {
        for x in 0..6 {
            let code = f32::from_le_bytes(status[(y * 6 + x) * 4..][..4].try_into().unwrap());
            let invalid = (x, y) == (2, 1) || (x, y) == (5, 3);
            assert_eq!(code == 0.0, invalid, "({x}, {y}): code {code}");
            assert!(
                invalid || code == 1.0 || code == 2.0,
                "({x}, {y}): code {code}"
            );
        }
    }
}

#[test]
fn bad_inputs_get_one_line_and_leave_nothing() {
    let d = dir("bad");
    let input = png(&d);
    let junk = d.join("junk.png");
    std::fs::write(&junk, "not an image").unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let plain = d.join("plain");
    std::fs::write(&plain, "x").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "slices".into(),
                "--image".into(),
                s(&junk).into(),
                "--out".into(),
                s(&out).into(),
            ],
            "cannot read the image",
        ),
        (
            vec![
                "cube".into(),
                "--image".into(),
                s(&junk).into(),
                "--out".into(),
                s(&out.join("c.exr")).into(),
            ],
            "cannot read the image",
        ),
        (
            vec![
                "slices".into(),
                "--image".into(),
                s(&d.join("missing.png")).into(),
                "--out".into(),
                s(&out).into(),
            ],
            "cannot read the image",
        ),
        (
            vec![
                "slices".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&plain.join("sub")).into(),
            ],
            "cannot write",
        ),
        (
            vec![
                "cube".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&plain.join("c.exr")).into(),
            ],
            "cannot write",
        ),
        (
            vec![
                "cube".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out.join("c.tif")).into(),
            ],
            "unknown spectral cube extension",
        ),
        (
            vec![
                "cube".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out.join("c.exr")).into(),
                "--region".into(),
                "0,0,2,2".into(),
            ],
            "write a .csv",
        ),
        (
            vec![
                "cube".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out.join("c.csv")).into(),
            ],
            "--pixel X,Y or --region",
        ),
        (
            vec![
                "cube".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out.join("c.csv")).into(),
                "--pixel".into(),
                "99,0".into(),
            ],
            "does not lie inside the 24×12 image",
        ),
        (
            vec![
                "slices".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out).into(),
                "--wavelengths".into(),
                "300".into(),
            ],
            "outside the grid",
        ),
        (
            vec![
                "slices".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out).into(),
                "--bits".into(),
                "12".into(),
            ],
            "--bits must be 8 or 16",
        ),
        (
            vec![
                "slices".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out).into(),
                "--rel-eps".into(),
                "0".into(),
            ],
            "rel-eps must be a finite number > 0",
        ),
        (
            vec![
                "slices".into(),
                "--image".into(),
                s(&input).into(),
                "--out".into(),
                s(&out).into(),
                "--white".into(),
                "-1".into(),
            ],
            "white must be a finite number > 0",
        ),
    ];
    for (args, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_one_line_error(&metamer(&args), needle);
    }
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        0,
        "nothing written or left half-written"
    );
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        4,
        "no temporaries beside the inputs"
    );
}

#[test]
fn ctrl_c_cancels_and_leaves_nothing() {
    signal_cancels_and_leaves_nothing("INT");
}

/// `kill`, `timeout` and batch schedulers send SIGTERM: the same clean cancel as Ctrl-C (and
/// SIGHUP, a closed terminal's).
#[test]
fn sigterm_and_sighup_cancel_and_leave_nothing() {
    signal_cancels_and_leaves_nothing("TERM");
    signal_cancels_and_leaves_nothing("HUP");
}

/// `metamer cube` on a large image, sent `kill -SIGNAL` mid-way: `metamer: cancelled`, and no
/// cube and no temporary left.
fn signal_cancels_and_leaves_nothing(signal: &str) {
    let d = dir(&format!("sig{signal}"));
    let input = d.join("noise.png");
    let codes = metamer::core::image::synthetic::photo_like_codes(512, 512, 60, 9);
    image::RgbImage::from_raw(512, 512, codes)
        .unwrap()
        .save(&input)
        .unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_metamer"))
        .args([
            "cube",
            "--image",
            s(&input),
            "--out",
            s(&out.join("c.hdr")),
            "--quiet",
        ])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Once a temporary exists the work is under way (and the Ctrl-C handler installed); the
    // 512×512 cube of distinct colours then takes seconds more, so the signal lands mid-way.
    let started = std::time::Instant::now();
    while std::fs::read_dir(&out).unwrap().next().is_none() {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(120),
            "no temporary appeared"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let killed = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_one_line_error(&o, "cancelled");
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        0,
        "SIG{signal}: no cube and no temporary"
    );
}

#[test]
fn a_wavelength_given_twice_is_refused_before_any_work() {
    let d = dir("twice");
    let input = png(&d);
    let out = d.join("out");
    let o = metamer(&[
        "slices",
        "--image",
        s(&input),
        "--out",
        s(&out),
        "--wavelengths",
        "550,550.0",
    ]);
    assert_one_line_error(&o, "wavelength 550 nm is given twice");
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().count() == 0);
}
