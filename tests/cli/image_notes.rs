//! What `metamer cube` says on stderr beside what it writes: the pixels a region leaves out, the
//! pixels that did not converge (counted without the invalid ones) and where their status is
//! kept, and neither line when there is nothing to say.

use super::common::*;
use std::path::{Path, PathBuf};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A 6×4 linear EXR of one colour with two pixels that cannot be targets: (2, 1) NaN, (5, 3) +∞.
fn two_bad_pixels(d: &Path) -> PathBuf {
    let p = d.join("in.exr");
    let mut img = image::Rgb32FImage::from_pixel(6, 4, image::Rgb([0.2, 0.3, 0.1]));
    img.put_pixel(2, 1, image::Rgb([f32::NAN, 0.3, 0.1]));
    img.put_pixel(5, 3, image::Rgb([0.2, f32::INFINITY, 0.1]));
    img.save(&p).unwrap();
    p
}

#[test]
fn a_region_names_the_pixels_it_left_out_only_when_there_are_some() {
    let d = fresh_dir("notes-region");
    let input = two_bad_pixels(&d);
    let out = d.join("r.csv");
    let o = metamer(&[
        "cube",
        "--image",
        s(&input),
        "--out",
        s(&out),
        "--region",
        "0,0,6,4",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("2 pixel(s) hold NaN or ±∞ and were left out"),
        "{e}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(header.split(',').count(), 1 + 22, "{header}");
    assert!(
        !header.contains("x2_y1") && !header.contains("x5_y3"),
        "{header}"
    );
    // The two columns left of the bad pixels hold none of them: no such line.
    let o = metamer(&[
        "cube",
        "--image",
        s(&input),
        "--out",
        s(&out),
        "--region",
        "0,0,2,4",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("NaN"), "{}", stderr(&o));
}

#[test]
fn a_cube_counts_the_pixels_that_did_not_converge_and_says_where_their_status_is() {
    let d = fresh_dir("notes-unconverged");
    let input = two_bad_pixels(&d);
    // One step cannot match three channels: all 22 valid pixels end unconverged (the 2 invalid
    // ones are counted apart, in their own line).
    let starved = ["--max-steps", "1", "--no-fallback"];
    for (name, place) in [
        ("c.hdr", "c.status.hdr"),
        (
            "c.exr",
            "the channels metamer.status and metamer.relative_residual",
        ),
    ] {
        let out = d.join(name);
        let mut args = vec!["cube", "--image", s(&input), "--out", s(&out)];
        args.extend(starved);
        let o = metamer(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let e = stderr(&o);
        let line = e
            .lines()
            .find(|l| l.contains("did not converge"))
            .unwrap_or_else(|| panic!("no line on unconverged pixels: {e}"));
        assert!(
            line.starts_with("metamer: 22 pixel(s) did not converge"),
            "{line}"
        );
        assert!(line.contains(place), "{line}");
        // --quiet keeps only what is wrong with the input.
        args.push("--quiet");
        let o = metamer(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(!e.contains("did not converge"), "{e}");
        assert!(e.contains("2 pixel(s) hold NaN"), "{e}");
    }
    // With the default settings every valid pixel converges: no such line.
    let o = metamer(&["cube", "--image", s(&input), "--out", s(&d.join("ok.hdr"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("did not converge"), "{}", stderr(&o));
}
