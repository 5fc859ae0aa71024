//! What a new user meets on the first day: extreme and mistyped inputs end with an honest answer
//! or one clear line, never a `null` where a number belongs.

use super::common::*;
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let o = metamer(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

#[test]
fn a_huge_target_prints_a_finite_residual_and_an_honest_status() {
    for extra in [
        &[][..],
        &["--mode", "reflectance:d65", "--constraint", "box:0,1"][..],
    ] {
        let mut args = vec!["reconstruct", "--rgb", "1e200,1e200,1e200"];
        args.extend_from_slice(extra);
        let v = json(&args);
        let residual = v["residual"].as_f64().expect("a number, not null");
        assert!(residual.is_finite());
        assert!(
            v["de2000"].as_f64().is_some(),
            "{extra:?}: de2000 {}",
            v["de2000"]
        );
        let expected = if extra.is_empty() {
            "converged"
        } else {
            "infeasible"
        };
        assert_eq!(v["status"], expected, "{extra:?}");
        // Converged means the printed residual holds the relative tolerance.
        if extra.is_empty() {
            assert!(v["relative_residual"].as_f64().unwrap() <= 1e-6);
            assert!(v["steps"].as_u64().unwrap() > 0);
        }
    }
}

fn photo() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/photos/astronaut.png")
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("metamer-trust-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_truncated_jpeg_is_refused_and_a_whole_one_read() {
    let d = dir("jpeg");
    let img = image::open(photo()).unwrap().to_rgb8();
    let whole = d.join("whole.jpg");
    img.save(&whole).unwrap();
    let bytes = std::fs::read(&whole).unwrap();
    let cut = d.join("cut.jpg");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = metamer(&[
        "slices",
        "--image",
        cut.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
        "--quiet",
    ]);
    assert_one_line_error(&o, "truncated");
    assert!(!d.join("out").join("slice_450nm.png").exists());
    // The same file whole is an image (a 64×64 crop, to keep the test quick).
    let small = d.join("small.jpg");
    image::imageops::crop_imm(&img, 200, 200, 64, 64)
        .to_image()
        .save(&small)
        .unwrap();
    let o = metamer(&[
        "slices",
        "--image",
        small.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn encoded_srgb_outside_zero_to_one_is_refused_and_the_rgb_space_is_recorded() {
    let o = metamer(&["reconstruct", "--rgb-space", "srgb", "--rgb", "128,128,128"]);
    assert_one_line_error(&o, "encoded sRGB is 0–1, got 128");
    let v = json(&["reconstruct", "--rgb-space", "srgb", "--rgb", "0.5,0.5,0.5"]);
    assert_eq!(v["settings"]["rgb_space"], "srgb");
    let v = json(&["reconstruct", "--rgb", "0.5,0.5,0.5"]);
    assert_eq!(v["settings"]["rgb_space"], "target");
}

#[test]
fn csv_files_with_a_byte_order_mark_are_read() {
    let rows = tmp("bom_rows.csv", "\u{feff}r,g,b\n0.2,0.3,0.4\n");
    let v = json(&["reconstruct", "--rgb-file", rows.to_str().unwrap()]);
    assert_eq!(v["status"], "converged");
    let curves = tmp(
        "bom_basis.csv",
        &format!(
            "\u{feff}wavelength_nm,a,b,c\n{}",
            (0..=80)
                .map(|i| {
                    let nm = 380 + 5 * i;
                    let g = |c: f64| (-((nm as f64 - c) / 40.0).powi(2)).exp();
                    format!("{nm},{},{},{}\n", g(600.0), g(540.0), g(450.0))
                })
                .collect::<String>()
        ),
    );
    let v = json(&[
        "reconstruct",
        "--rgb",
        "0.2,0.3,0.4",
        "--basis",
        curves.to_str().unwrap(),
    ]);
    assert_eq!(v["status"], "converged");
}

#[test]
fn a_region_past_the_image_is_refused_and_a_region_csv_gets_a_summary() {
    let d = dir("region");
    let out = d.join("r.csv");
    let o = metamer(&[
        "cube",
        "--image",
        photo().to_str().unwrap(),
        "--region",
        "500,500,100,100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "does not lie inside the 512×512 image");
    assert!(!out.exists());
    let o = metamer(&[
        "cube",
        "--image",
        photo().to_str().unwrap(),
        "--region",
        "10,10,3,2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("6 pixels") && stderr(&o).contains("converged"),
        "{}",
        stderr(&o)
    );
}

/// A float image of white (ρ ≡ 1, reachable) and of a grey brighter than white (linear 1.5,
/// beyond any reflectance: infeasible under box:0,1).
fn white_and_bright(d: &std::path::Path) -> std::path::PathBuf {
    let p = d.join("wb.exr");
    let mut img = image::Rgb32FImage::new(2, 1);
    img.put_pixel(0, 0, image::Rgb([1.0, 1.0, 1.0]));
    img.put_pixel(1, 0, image::Rgb([1.5, 1.5, 1.5]));
    img.save(&p).unwrap();
    p
}

#[test]
fn the_same_colour_reads_the_same_in_reconstruct_slices_cube_and_a_region() {
    let d = dir("same");
    let png = white_and_bright(&d);
    let flags = ["--mode", "reflectance:d65", "--constraint", "box:0,1"];
    let mut args = vec![
        "reconstruct",
        "--rgb-space",
        "linear-srgb",
        "--rgb",
        "1,1,1",
    ];
    args.extend_from_slice(&flags);
    assert_eq!(
        json(&args)["status"],
        "converged",
        "white is the perfect reflector"
    );
    let mut args = vec![
        "reconstruct",
        "--rgb-space",
        "linear-srgb",
        "--rgb",
        "1.5,1.5,1.5",
    ];
    args.extend_from_slice(&flags);
    let v = json(&args);
    assert_eq!(
        (v["status"].as_str(), v["spectrum_from"].as_str()),
        (Some("infeasible"), Some("nearest_reachable"))
    );
    let expected = "1 converged";
    for (cmd, out) in [
        ("slices", d.join("s")),
        ("cube", d.join("c.exr")),
        ("cube-region", d.join("r.csv")),
    ] {
        let mut args = vec![
            if cmd == "cube-region" { "cube" } else { cmd },
            "--image",
            png.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        if cmd == "cube-region" {
            args.extend_from_slice(&["--region", "0,0,2,1"]);
        }
        args.extend_from_slice(&flags);
        let o = metamer(&args);
        assert!(o.status.success(), "{cmd}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(expected) && err.contains("1 infeasible (1 nearest reachable written)"),
            "{cmd}: {err}"
        );
        // Each says how it counted its colours (a cube solves per block of rows).
        let counted = match cmd {
            "slices" => "distinct colours solved",
            "cube" => "colour solves (a cube is solved by blocks of 16 rows",
            _ => "the region solved",
        };
        assert!(err.contains(counted), "{cmd}: {err}");
        if cmd == "cube" {
            // And it says where to find that pixel afterwards.
            assert!(
                err.contains("1 pixel(s) did not converge") && err.contains("metamer.status"),
                "{err}"
            );
        }
    }
}

#[test]
#[cfg(feature = "gui")]
fn a_screenshot_with_a_bad_session_or_image_fails_instead_of_saving_the_chart() {
    let d = dir("shot");
    let png = d.join("shot.png");
    let bad_session = tmp(
        "bad_session.json",
        "{\"format\": \"metamer-session\", \"version\": 7}",
    );
    let o = metamer(&[
        "--session",
        bad_session.to_str().unwrap(),
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "session version 7");
    let missing = d.join("nope.png");
    let o = metamer(&[
        missing.to_str().unwrap(),
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "nope.png");
    assert!(!png.exists());
}

#[test]
fn a_real_photo_converges_as_a_reflectance_white_included() {
    // assets/photos/astronaut.png has 213 pure-white pixels (255, 255, 255). The whole photo is
    // the example of docs/images.md (release build); here the crop that holds its white, to stay quick
    // in a debug build.
    let d = dir("photo");
    let img = image::open(photo()).unwrap().to_rgb8();
    let white: Vec<(u32, u32)> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| p.0 == [255, 255, 255])
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(white.len() >= 200, "{} white pixels", white.len());
    // A 40×40 crop around the white pixel with the most white neighbours (a highlight).
    let near = |c: &(u32, u32)| {
        white
            .iter()
            .filter(|p| p.0.abs_diff(c.0) < 20 && p.1.abs_diff(c.1) < 20)
            .count()
    };
    let (cx, cy) = *white.iter().max_by_key(|c| near(c)).unwrap();
    let (x0, y0) = (
        cx.saturating_sub(20).min(512 - 40),
        cy.saturating_sub(20).min(512 - 40),
    );
    let crop = image::imageops::crop_imm(&img, x0, y0, 40, 40).to_image();
    let inside = crop.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    assert!(
        inside >= 10,
        "{inside} white pixels in the crop at ({x0}, {y0})"
    );
    let path = d.join("white_part.png");
    crop.save(&path).unwrap();
    let o = metamer(&[
        "slices",
        "--image",
        path.to_str().unwrap(),
        "--mode",
        "reflectance:d65",
        "--constraint",
        "box:0,1",
        "--wavelengths",
        "550",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let n = crop.width() * crop.height();
    assert!(
        err.contains(&format!("{n} pixels")) && err.contains(&format!(": {n} converged")),
        "{err}"
    );
    assert!(
        err.contains("0 stalled") && err.contains("0 infeasible"),
        "{err}"
    );
}

#[test]
fn a_spectral_exr_given_as_input_says_that_only_its_rgb_is_used() {
    let d = dir("spectral");
    let img = image::open(photo()).unwrap().to_rgb8();
    let small = d.join("small.png");
    image::imageops::crop_imm(&img, 100, 100, 8, 8)
        .to_image()
        .save(&small)
        .unwrap();
    let cube = d.join("cube.exr");
    let o = metamer(&[
        "cube",
        "--image",
        small.to_str().unwrap(),
        "--out",
        cube.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = metamer(&[
        "slices",
        "--image",
        cube.to_str().unwrap(),
        "--out",
        d.join("s").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("a spectral EXR (81 spectral channels); only its RGB is used"),
        "{}",
        stderr(&o)
    );
}
