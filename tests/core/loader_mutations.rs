//! The loaders of a user's files never panic on damaged input: byte mutations (flips, inserts,
//! deletions, truncation) of real seeds — the shipped curve CSVs, files of colours (CSV and NumPy)
//! and small images in every format the explorer opens — must each end in a value or an error. The bounded, stable part of
//! the fuzzing: a few thousand cases per run, in plain `cargo test`.

use metamer::core::image::LinearImage;
use metamer::core::spectra::colour_npy::{colour_array, header_depth, MAX_HEADER_DEPTH};
use metamer::core::spectra::colour_rows::colour_rows;
use metamer::core::spectra::csv_curves::parse_csv;
use proptest::prelude::*;

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    Set(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    Truncate(usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Set(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Insert(i, b)),
        any::<usize>().prop_map(Edit::Delete),
        any::<usize>().prop_map(Edit::Truncate),
    ];
    proptest::collection::vec(edit, 1..8)
}

fn mutate(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for e in edits {
        let n = v.len().max(1);
        match *e {
            Edit::Set(i, b) if !v.is_empty() => v[i % n] = b,
            Edit::Insert(i, b) => v.insert(i % (v.len() + 1), b),
            Edit::Delete(i) if !v.is_empty() => {
                v.remove(i % n);
            }
            Edit::Truncate(i) => v.truncate(i % n),
            _ => {}
        }
    }
    v
}

/// The shipped curve files (the seeds of the CSV loader).
fn csv_seeds() -> Vec<(String, Vec<u8>)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/curves");
    let mut seeds: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    seeds.sort();
    seeds
}

/// A small image in each format the loader reads.
fn image_seeds() -> Vec<Vec<u8>> {
    let rgb = image::RgbImage::from_fn(12, 9, |x, y| {
        image::Rgb([(x * 20) as u8, (y * 25) as u8, 128])
    });
    let float = image::Rgb32FImage::from_fn(6, 5, |x, y| {
        image::Rgb([x as f32 * 0.2, y as f32 * 0.3, 0.5])
    });
    let encode = |img: image::DynamicImage, format: image::ImageFormat| {
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, format).unwrap();
        out.into_inner()
    };
    vec![
        encode(rgb.clone().into(), image::ImageFormat::Png),
        encode(rgb.clone().into(), image::ImageFormat::Jpeg),
        encode(rgb.into(), image::ImageFormat::Tiff),
        encode(float.clone().into(), image::ImageFormat::OpenExr),
        encode(float.into(), image::ImageFormat::Hdr),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_curve_csvs_are_read_or_refused_never_a_panic(seed in 0usize..64, e in edits()) {
        let seeds = csv_seeds();
        let (name, bytes) = &seeds[seed % seeds.len()];
        let damaged = mutate(bytes, &e);
        // The loader takes text: invalid UTF-8 is refused before parsing (lossy here, to reach
        // the parser with the rest).
        let text = String::from_utf8_lossy(&damaged);
        if let Ok(set) = parse_csv(name, &text) {
            // What is accepted is sane: finite samples on a grid of increasing wavelengths.
            prop_assert!(set.columns.iter().flatten().all(|v| v.is_finite()));
            prop_assert!(set.wavelengths_nm.windows(2).all(|w| w[0] < w[1]));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_images_are_read_or_refused_never_a_panic(seed in 0usize..5, e in edits()) {
        let seeds = image_seeds();
        let damaged = mutate(&seeds[seed], &e);
        if let Ok(img) = LinearImage::from_bytes("damaged", &damaged) {
            prop_assert!(img.width > 0 && img.height > 0);
        }
    }
}

/// The files of a seed folder of `fuzz/seeds/`, in name order.
fn seeds_in(folder: &str) -> Vec<Vec<u8>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/seeds")
        .join(folder);
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    paths.sort();
    paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

/// Files of colours as people write them (the seeds of the `--rgb-file` loader,
/// `fuzz/seeds/rgb_file/`).
fn colour_file_seeds() -> Vec<Vec<u8>> {
    seeds_in("rgb_file")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_colour_files_are_read_or_refused_never_a_panic(seed in 0usize..16, e in edits()) {
        let seeds = colour_file_seeds();
        let damaged = mutate(&seeds[seed % seeds.len()], &e);
        let text = String::from_utf8_lossy(&damaged);
        match colour_rows(&text) {
            // What is accepted has a line for every row, in order.
            Ok(rows) => {
                prop_assert!(!rows.is_empty());
                prop_assert!(rows.windows(2).all(|w| w[0].line < w[1].line));
            }
            // A refusal names the line it stopped at (or says the file has no row).
            Err(e) => {
                let m = e.to_string();
                prop_assert!(m.starts_with("line ") || m.contains("no target rows") || m.contains("CSV"), "{}", m);
            }
        }
    }
}

/// NumPy arrays of colours (the seeds of the `--rgb-file X.npy` loader, `fuzz/seeds/rgb_npy/`,
/// written by numpy: float64 and float32, C and Fortran order, both byte orders, one colour, four
/// channels).
fn npy_seeds() -> Vec<Vec<u8>> {
    seeds_in("rgb_npy")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_npy_colour_arrays_are_read_or_refused_never_a_panic(seed in 0usize..16, e in edits()) {
        let seeds = npy_seeds();
        let damaged = mutate(&seeds[seed % seeds.len()], &e);
        // What is accepted is rows of one common, non-zero length.
        if let Ok(rows) = colour_array(&damaged) {
            prop_assert!(!rows.is_empty());
            prop_assert!(!rows[0].is_empty());
            prop_assert!(rows.iter().all(|r| r.len() == rows[0].len()));
        }
    }
}

/// The seeds themselves read as the colours numpy wrote.
#[test]
fn the_npy_seeds_read_as_written() {
    let seeds = npy_seeds();
    assert_eq!(seeds.len(), 5);
    let rgb = [
        [0.2, 0.4, 0.1],
        [0.0, 0.0, 0.0],
        [0.9, 0.8, 0.7],
        [0.3, -0.5, 0.2],
    ];
    for bytes in seeds {
        let rows = colour_array(&bytes).unwrap();
        let first = rows[0].clone();
        // (float32 seeds: each value is the float32 nearest the float64 one.)
        for (a, b) in first.iter().zip(&rgb[0]) {
            assert_eq!(*a as f32, *b as f32, "{rows:?}");
        }
        if rows.len() > 1 {
            assert_eq!(rows.len(), 4);
            assert_eq!(rows[3][1] as f32, -0.5);
            assert!(rows.iter().all(|r| r.len() == 3 || r.len() == 4));
        }
    }
}

/// What the fuzz target `image` found: a 3 KB EXR (a mutated seed) whose header declares a
/// 117 440 513 × 6 image; the decoder asked for 34 GB and the process aborted. It is refused from
/// its header now, with the size it declares.
#[test]
fn an_exr_declaring_a_huge_image_is_refused_before_decoding() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/exr_huge_header.exr");
    let bytes = std::fs::read(&path).unwrap();
    let e = LinearImage::from_bytes("huge.exr", &bytes)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("declares a 117440513×6 image") && e.contains("512 MiB"),
        "{e}"
    );
    // The seeds it came from still read.
    for seed in image_seeds() {
        LinearImage::from_bytes("seed", &seed).unwrap();
    }
}

/// What the fuzz target `rgb_npy` found: a 200-byte `.npy` (a mutated seed) whose header nests
/// brackets about twenty deep; npyz's parser of the header's Python literal backtracked on it for
/// half a minute before refusing it. It is refused from its nesting now, before npyz reads it,
/// and the seeds (numpy's own headers, two deep) still read.
#[test]
fn an_npy_header_nested_too_deep_is_refused_before_parsing() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/npy_nested_header.npy");
    let bytes = std::fs::read(&path).unwrap();
    assert!(header_depth(&bytes).unwrap() > MAX_HEADER_DEPTH);
    let e = colour_array(&bytes).unwrap_err().to_string();
    assert!(e.contains("nests brackets") && e.contains("deep"), "{e}");
    for seed in npy_seeds() {
        assert_eq!(header_depth(&seed), Some(2));
        colour_array(&seed).unwrap();
    }
    // Not a .npy at all: no depth, and npyz's own refusal.
    assert_eq!(header_depth(b"r,g,b\n"), None);
    // A header npyz cannot parse: its error, which it draws over several lines, in one.
    let mut broken = npy_seeds()[0].clone();
    let at = broken.windows(6).position(|w| w == b"'shape").unwrap();
    broken[at + 10] = b'+';
    let e = colour_array(&broken).unwrap_err().to_string();
    assert!(
        !e.contains('\n') && e.starts_with("not a NumPy .npy array"),
        "{e}"
    );
}

/// An ENVI seed split as the fuzz target splits it: the header's text, then the data.
fn envi_parts(bytes: &[u8]) -> Option<(String, Vec<u8>)> {
    let split = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    let header = String::from_utf8(bytes[..split].to_vec()).ok()?;
    Some((header, bytes.get(split + 1..).unwrap_or(&[]).to_vec()))
}

#[test]
fn the_spectral_seeds_read_as_written() {
    use metamer::core::image::spectral_cube::SpectralCube;
    // The ENVI seeds: a 3 × 2 cube of 4 bands, value 60·b + 10·y + x, stored ×100 in u16 ones
    // (their reflectance scale factor is 100).
    for bytes in seeds_in("spectral_envi") {
        let (header, data) = envi_parts(&bytes).unwrap();
        let cube = SpectralCube::envi_from_bytes(&header, &data).unwrap();
        for y in 0..2 {
            for x in 0..3 {
                let expected: Vec<f32> = (0..4)
                    .map(|b| (60 * b + 10 * y + x) as f32 / 100.0)
                    .collect();
                assert_eq!(cube.spectrum(x, y), expected);
            }
        }
    }
    let exr = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/cubes/ohta1997_colorchecker.exr"),
    )
    .unwrap();
    let cube = SpectralCube::exr_from_bytes("ohta", &exr).unwrap();
    assert_eq!((cube.width, cube.height, cube.bands()), (6, 4, 16));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_envi_cubes_are_read_or_refused_never_a_panic(seed in 0usize..6, e in edits()) {
        use metamer::core::image::spectral_cube::SpectralCube;
        let seeds = seeds_in("spectral_envi");
        let damaged = mutate(&seeds[seed % seeds.len()], &e);
        if let Some((header, data)) = envi_parts(&damaged) {
            if let Ok(cube) = SpectralCube::envi_from_bytes(&header, &data) {
                prop_assert_eq!(cube.values.len(), cube.pixels() * cube.bands());
            }
        }
    }

    #[test]
    fn damaged_spectral_exrs_are_read_or_refused_never_a_panic(seed in 0usize..2, e in edits()) {
        use metamer::core::image::spectral_cube::SpectralCube;
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let seeds = [
            root.join("assets/cubes/ohta1997_colorchecker.exr"),
            root.join("fuzz/seeds/image/spectral.exr"),
        ];
        let damaged = mutate(&std::fs::read(&seeds[seed]).unwrap(), &e);
        if let Ok(cube) = SpectralCube::exr_from_bytes("damaged", &damaged) {
            prop_assert_eq!(cube.values.len(), cube.pixels() * cube.bands());
        }
    }
}
