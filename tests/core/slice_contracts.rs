//! The slice export's rules, each at its boundary: which wavelengths and bit depths it takes, the
//! palette budget, a given full scale, invalid pixels named in order, and progress.

use super::image_export::{control, fresh_dir, read_png, setup_with};
use metamer::core::error::Error;
use metamer::core::export::slice_png::{
    check_wavelengths, palette_budget, parse_wavelengths, slice_file_name, wavelength_notes,
    write_slice_pngs, write_slice_pngs_within, Depth, SliceRequest,
};
use metamer::core::image::linear::{LinearImage, PixelData};
use metamer::core::image::synthetic::photo_like;
use metamer::core::solve::Control;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

/// Both ends of the grid are slices; a hair beyond either is not, nor NaN, nor nothing, nor one
/// wavelength twice (550 and 550.0 name the same file). Each error names the wavelength.
#[test]
fn wavelengths_must_lie_on_the_grid_once_each() {
    let setup = setup_with(&["nonneg"], None);
    assert!(check_wavelengths(&setup, &[380.0, 552.5, 780.0]).is_ok());
    for bad in [379.99, 780.01, f64::NAN, f64::INFINITY] {
        let e = check_wavelengths(&setup, &[550.0, bad]).unwrap_err();
        assert!(matches!(e, Error::BadArgument(_)), "{bad}: {e}");
        assert!(e.to_string().contains(&format!("{bad} nm")), "{e}");
        assert!(e.to_string().contains("380–780 nm"), "{e}");
    }
    let e = check_wavelengths(&setup, &[550.0, 600.0, 550.0]).unwrap_err();
    assert!(e.to_string().contains("550 nm is given twice"), "{e}");
    assert!(check_wavelengths(&setup, &[]).is_err());
    assert_eq!(slice_file_name(550.0), "slice_550nm.png");
    assert_eq!(slice_file_name(552.5), "slice_552.5nm.png");
}

/// What is typed is read by the same rules, a word refused by name; a wavelength between samples
/// gets a note, one on a sample (or an end) none.
#[test]
fn typed_wavelengths_are_checked_and_interpolation_is_said() {
    let grid = setup_with(&["nonneg"], None).settings.grid;
    assert_eq!(
        parse_wavelengths(" 450, 552.5 ,", &grid).unwrap(),
        [450.0, 552.5]
    );
    let e = parse_wavelengths("450, abc", &grid)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`abc` is not a wavelength in nm"), "{e}");
    let e = parse_wavelengths("452, 850", &grid)
        .unwrap_err()
        .to_string();
    assert!(e.contains("850 nm is outside the grid 380–780 nm"), "{e}");
    assert!(parse_wavelengths(" , ", &grid).is_err());
    assert!(wavelength_notes(&grid, &[380.0, 550.0, 780.0]).is_empty());
    assert_eq!(
        wavelength_notes(&grid, &[452.0, 550.0, 777.5]),
        [
            "452 nm lies between the grid's samples 450 and 455 nm: read by linear interpolation",
            "777.5 nm lies between the grid's samples 775 and 780 nm: read by linear interpolation"
        ]
    );
}

#[test]
fn only_8_and_16_bits_are_depths() {
    assert_eq!(Depth::parse(8).unwrap(), Depth::Eight);
    assert_eq!(Depth::parse(16).unwrap(), Depth::Sixteen);
    for bits in [0, 1, 12, 32] {
        let e = Depth::parse(bits).unwrap_err();
        assert!(e.to_string().contains(&format!("got {bits}")), "{e}");
    }
}

/// 1.5 × the decoded image, and never under 16 MiB.
#[test]
fn the_palette_budget_is_one_and_a_half_images_at_least_16_mib() {
    let small = photo_like(40, 20, 6, 1);
    assert_eq!(palette_budget(&small), 16 << 20);
    // 8 M float samples: 32 MiB decoded, so a 48 MiB budget.
    let big = LinearImage::from_data(
        "big",
        2048,
        1366,
        PixelData::Linear(vec![0.25; 2048 * 1366 * 3]),
    );
    assert_eq!(big.data.bytes(), 2048 * 1366 * 3 * 4);
    assert_eq!(palette_budget(&big), 2048 * 1366 * 3 * 4 * 3 / 2);
}

/// A given full scale is used as given (codes are round(clamp(v / white) · 255)), and only a
/// finite white > 0 is taken.
#[test]
fn a_given_white_is_the_full_scale() {
    let image = photo_like(24, 12, 6, 3);
    let setup = setup_with(&["nonneg"], None);
    let dir = fresh_dir("given-white");
    let auto = write_slice_pngs(
        &setup,
        &image,
        &[550.0],
        &dir,
        Depth::Eight,
        None,
        &control(),
    )
    .unwrap();
    let half = auto.white / 2.0;
    let dir2 = fresh_dir("given-white-half");
    let given = write_slice_pngs(
        &setup,
        &image,
        &[550.0],
        &dir2,
        Depth::Eight,
        Some(half),
        &control(),
    )
    .unwrap();
    assert_eq!(given.white, half);
    let (a, b) = (read_png(&auto.files[0]).3, read_png(&given.files[0]).3);
    for (i, (&ca, &cb)) in a.iter().zip(&b).enumerate() {
        // Half the white doubles every code that is not clipped.
        let want = (2.0 * ca as f64).min(255.0);
        assert!(
            (cb as f64 - want).abs() <= 1.0 + 1e-9,
            "pixel {i}: {cb} vs 2 × {ca}"
        );
    }
    for white in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let e = write_slice_pngs(
            &setup,
            &image,
            &[550.0],
            &dir2,
            Depth::Eight,
            Some(white),
            &control(),
        )
        .unwrap_err();
        assert!(
            matches!(e, Error::BadTolerance { name: "white", .. }),
            "{white}: {e}"
        );
    }
}

/// Pixels that are not colours are counted, written as 0, and the first ten named in reading
/// order (row by row).
#[test]
fn invalid_pixels_are_named_in_reading_order() {
    let (w, h) = (8usize, 40usize);
    let mut flat = vec![0.2f32; w * h * 3];
    let bad: Vec<usize> = (0..14).map(|k| 3 + 13 * k).collect();
    for &i in &bad {
        flat[3 * i] = f32::NAN;
    }
    let image = LinearImage::from_data("nan", w, h, PixelData::Linear(flat));
    let setup = setup_with(&["nonneg"], None);
    let dir = fresh_dir("invalid");
    let done = write_slice_pngs(
        &setup,
        &image,
        &[550.0],
        &dir,
        Depth::Eight,
        None,
        &control(),
    )
    .unwrap();
    assert_eq!(done.counts.invalid, 14);
    assert_eq!(done.counts.converged, w * h - 14);
    let want: Vec<(usize, usize)> = bad.iter().take(10).map(|&i| (i % w, i / w)).collect();
    assert_eq!(done.invalid_pixels, want);
}

/// Progress ends at exactly 1 and never passes it, whether the palette is solved whole or by blocks.
#[test]
fn progress_ends_at_one() {
    let image = photo_like(16, 70, 6, 9);
    let setup = setup_with(&["nonneg"], None);
    let seen = Mutex::new(Vec::new());
    let progress = |f: f32| seen.lock().unwrap().push(f);
    let cancel = AtomicBool::new(false);
    let ctl = Control {
        cancel: &cancel,
        progress: &progress,
    };
    let dir = fresh_dir("progress");
    write_slice_pngs(
        &setup,
        &image,
        &[500.0, 600.0],
        &dir,
        Depth::Eight,
        None,
        &ctl,
    )
    .unwrap();
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.last(), Some(&1.0), "{seen:?}");
    assert!(seen.iter().all(|f| (0.0..=1.0).contains(f)), "{seen:?}");
    // The writing part (after the solve's 90 %) rises block by block: 32, 64, 70 of 70 rows.
    let tail: Vec<f32> = seen.iter().rev().take(3).rev().copied().collect();
    let want: Vec<f32> = [32.0f32, 64.0, 70.0]
        .iter()
        .map(|r| 0.9 + 0.1 * (r / 70.0))
        .collect();
    assert_eq!(tail, want, "{seen:?}");
}

/// A full disk fails the export and leaves no slice behind, whether the write error comes while the
/// rows are written (a large image) or only when the last buffered bytes are flushed as the file
/// closes (an image whose whole PNG fits the 8 KiB write buffer): the encoder writes its last chunk
/// from its own `Drop`, where an error would otherwise vanish. Each slice's temporary is made a
/// link to `/dev/full`, whose every write fails with "no space left on device".
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_fails_the_export_and_places_nothing() {
    assert!(
        std::path::Path::new("/dev/full").exists(),
        "this test needs Linux's /dev/full"
    );
    let setup = setup_with(&["nonneg"], None);
    for (name, w, h) in [("full-small", 6usize, 4usize), ("full-large", 256, 200)] {
        let image = photo_like(w, h, 6, 5);
        let dir = fresh_dir(name);
        // The first slice writes to a real file, the second to a full disk.
        let full = dir.join(format!(".{}.partial", slice_file_name(600.0)));
        std::os::unix::fs::symlink("/dev/full", &full).unwrap();
        let e = write_slice_pngs(
            &setup,
            &image,
            &[500.0, 600.0],
            &dir,
            Depth::Sixteen,
            Some(1.0),
            &control(),
        )
        .unwrap_err();
        assert!(matches!(e, Error::Write { .. }), "{name}: {e}");
        let text = e.to_string();
        assert!(text.contains(&slice_file_name(600.0)), "{name}: {text}");
        assert!(
            !text.contains(".partial"),
            "{name}: the user's path: {text}"
        );
        let left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|f| f.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(left.is_empty(), "{name}: {left:?}");
    }
}

/// The default white is the 99th percentile only when that is positive: where 99 % of the values
/// are 0 (black but for one pixel in 200) it is 1, so the export is the one with a white of 1
/// given, byte for byte, and the bright pixel keeps its own code rather than full scale; the same
/// when the full scale is estimated from a preview, as when solving by blocks.
#[test]
fn a_black_percentile_gives_a_white_of_one() {
    let (w, h) = (20usize, 10usize);
    let mut flat = vec![0.0f32; w * h * 3];
    flat[3 * 57..3 * 57 + 3].copy_from_slice(&[0.3, 0.2, 0.1]);
    let image = LinearImage::from_data("dark", w, h, PixelData::Linear(flat));
    let setup = setup_with(&["nonneg"], None);
    let export = |dir: &std::path::Path, white, budget| {
        let r = SliceRequest {
            setup: &setup,
            image: &image,
            wavelengths_nm: &[450.0, 600.0],
            dir,
            depth: Depth::Sixteen,
            white,
            budget,
        };
        write_slice_pngs_within(&r, &control()).unwrap()
    };
    let read = |p: &std::path::Path| std::fs::read(p).unwrap();
    let given_dir = fresh_dir("dark-given");
    let given = export(&given_dir, Some(1.0), usize::MAX);
    for (name, budget) in [("dark-whole", usize::MAX), ("dark-blocks", 0)] {
        let dir = fresh_dir(name);
        let auto = export(&dir, None, budget);
        assert_eq!(auto.by_blocks, budget == 0);
        assert_eq!(auto.white, 1.0, "{name}");
        for (a, g) in auto.files.iter().zip(&given.files) {
            assert!(read(a) == read(g), "{name}: {a:?} differs from white 1");
        }
    }
    // The bright pixel is neither black nor clipped at either wavelength.
    for f in &given.files {
        let buf = read_png(f).3;
        let code = u16::from_be_bytes([buf[2 * 57], buf[2 * 57 + 1]]);
        assert!(code > 0 && code < 65535, "{f:?}: {code}");
        let others = buf
            .chunks(2)
            .enumerate()
            .filter(|&(i, c)| i != 57 && c != [0, 0]);
        assert_eq!(others.count(), 0, "{f:?}");
    }
}

/// The palette is solved whole exactly when its kept values (colours × wavelengths × 4 bytes of
/// f32) fit the budget: at that many bytes it is, at one byte fewer it goes by blocks.
#[test]
fn the_whole_palette_is_solved_when_it_fits_the_budget_exactly() {
    let image = photo_like(24, 12, 6, 4);
    let setup = setup_with(&["nonneg"], None);
    let wavelengths = [450.0, 550.0, 650.0];
    let run = |name: &str, budget: usize| {
        let dir = fresh_dir(name);
        let r = SliceRequest {
            setup: &setup,
            image: &image,
            wavelengths_nm: &wavelengths,
            dir: &dir,
            depth: Depth::Eight,
            white: Some(1.0),
            budget,
        };
        write_slice_pngs_within(&r, &control()).unwrap()
    };
    let colours = run("budget-any", usize::MAX).colours;
    assert!(colours > 1, "{colours}");
    let fits = colours * wavelengths.len() * 4;
    assert!(!run("budget-exact", fits).by_blocks);
    assert!(run("budget-short", fits - 1).by_blocks);
}
