//! The built-in curve sets, read from the CSV files in `assets/curves/` (provenance:
//! `assets/README.md`). The files are compiled into the binary, so the program needs no data
//! directory at run time; they are parsed with the same loader as a user's file.

use crate::core::error::{Error, Result};
use crate::core::spectra::csv_curves::parse_csv;
use crate::core::spectra::curve_set::CurveSet;
use crate::core::spectra::srgb::xyz_to_srgb_matrix;

/// A built-in CSV: its file name and its text.
struct Asset {
    file: &'static str,
    text: &'static str,
}

macro_rules! asset {
    ($file:literal) => {
        Asset {
            file: $file,
            text: include_str!(concat!("../../../assets/curves/", $file)),
        }
    };
}

const CIE1931_RGB: Asset = asset!("cie1931_rgb_wright_guild_2deg.csv");
const CIE1931_XYZ: Asset = asset!("cie1931_xyz_2deg.csv");
const CIE1964_XYZ: Asset = asset!("cie1964_xyz_10deg.csv");
const CIE2015_2_XYZ: Asset = asset!("cie2015_xyz_2deg.csv");
const CIE2015_10_XYZ: Asset = asset!("cie2015_xyz_10deg.csv");
const LMS: Asset = asset!("stockman_sharpe_2deg_lms.csv");
const SIGMA: Asset = asset!("camera_sigma_sdmerrill_npl.csv");
const D65: Asset = asset!("cie_d65.csv");
const ILLUMINANT_A: Asset = asset!("cie_a.csv");
const FL2: Asset = asset!("cie_fl2.csv");
const FL7: Asset = asset!("cie_fl7.csv");
const FL11: Asset = asset!("cie_fl11.csv");
const LED_B3: Asset = asset!("cie_led_b3.csv");
const LED_RGB1: Asset = asset!("cie_led_rgb1.csv");
const COLORCHECKER: Asset = asset!("colorchecker_babelcolor_avg.csv");
const CES99: Asset = asset!("cie2017_ces99.csv");
const PHOSPHORS: Asset = asset!("crt_phosphors_brainard1997.csv");
const MALLETT2019: Asset = asset!("mallett2019_srgb_basis.csv");
const OTSU2018_BASIS: Asset = asset!("otsu2018_basis.csv");
/// The Otsu et al. 2018 cluster selector (a kd-tree table, not a spectral file).
pub const OTSU2018_SELECTOR_CSV: &str =
    include_str!("../../../assets/curves/otsu2018_selector.csv");

/// The built-in response curve sets, with a one-line description each.
pub const RESPONSES: &[(&str, &str)] = &[
    (
        "srgb",
        "linear sRGB: CIE 1931 x̄ȳz̄ × the XYZ→sRGB matrix (D65), the default",
    ),
    (
        "cie1931-rgb",
        "CIE 1931 RGB colour-matching functions r̄ḡb̄ (Wright & Guild; the paper's Fig. 1)",
    ),
    ("cie1931-xyz", "CIE 1931 2° standard observer x̄ȳz̄"),
    ("cie1964-xyz", "CIE 1964 10° standard observer x̄₁₀ȳ₁₀z̄₁₀"),
    (
        "cie2015-2-xyz",
        "CIE 2015 2° observer (cone-fundamental-based x̄ȳz̄, 390 nm on)",
    ),
    (
        "cie2015-10-xyz",
        "CIE 2015 10° observer (cone-fundamental-based x̄ȳz̄, 390 nm on)",
    ),
    ("lms", "Stockman & Sharpe 2000 2° cone fundamentals l̄m̄s̄"),
    (
        "sigma-sd-merrill",
        "Sigma SD Merrill camera sensitivities (NPL), 400–680 nm",
    ),
];

/// The built-in illuminants, with a one-line description each.
pub const ILLUMINANTS: &[(&str, &str)] = &[
    ("d65", "CIE standard illuminant D65 (daylight, 6504 K)"),
    ("a", "CIE standard illuminant A (tungsten, 2856 K)"),
    ("e", "equal-energy illuminant E (constant 1)"),
    ("f2", "CIE illuminant F2 (cool-white fluorescent)"),
    ("f7", "CIE illuminant F7 (broadband daylight fluorescent)"),
    ("f11", "CIE illuminant F11 (narrow tri-band fluorescent)"),
    (
        "led-b3",
        "CIE illuminant LED-B3 (phosphor-converted white LED, 4103 K)",
    ),
    (
        "led-rgb1",
        "CIE illuminant LED-RGB1 (a mix of red, green and blue LEDs)",
    ),
];

/// The built-in reflectance sets, with a one-line description each.
pub const REFLECTANCES: &[(&str, &str)] = &[
    (
        "colorchecker",
        "the 24 ColorChecker patches (BabelColor average)",
    ),
    (
        "cie2017-ces",
        "the 99 colour evaluation samples of CIE 224:2017 (measured: skin, textiles, paints, nature)",
    ),
];

fn parse(asset: &Asset) -> CurveSet {
    // The assets are part of the program; a parse failure here is a packaging bug, caught by the
    // test `every_builtin_parses`.
    parse_csv(asset.file, asset.text).unwrap_or_else(|e| panic!("built-in asset {e}"))
}

fn names(table: &[(&str, &str)]) -> String {
    table.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}

fn unknown(kind: &'static str, name: &str, table: &[(&str, &str)]) -> Error {
    Error::UnknownName {
        kind,
        name: name.to_string(),
        valid: names(table),
    }
}

/// A built-in response curve set by name.
pub fn response(name: &str) -> Result<CurveSet> {
    let mut set = match name {
        "cie1931-rgb" => parse(&CIE1931_RGB),
        "cie1931-xyz" => cie1931_xyz(),
        "cie1964-xyz" => parse(&CIE1964_XYZ),
        "cie2015-2-xyz" => parse(&CIE2015_2_XYZ),
        "cie2015-10-xyz" => parse(&CIE2015_10_XYZ),
        "lms" => parse(&LMS),
        "sigma-sd-merrill" => parse(&SIGMA),
        "srgb" => linear_srgb_curves(),
        _ => return Err(unknown("response curve set", name, RESPONSES)),
    };
    set.name = name.to_string();
    Ok(set)
}

/// The CIE 1931 2° colour-matching functions x̄, ȳ, z̄.
pub fn cie1931_xyz() -> CurveSet {
    let mut set = parse(&CIE1931_XYZ);
    set.name = "cie1931-xyz".into();
    set
}

/// Linear-sRGB response curves: (r̄, ḡ, b̄)ᵀ = M_XYZ→sRGB · (x̄, ȳ, z̄)ᵀ, sample by sample.
///
/// A spectrum's response on these curves is then exactly its XYZ mapped to linear sRGB.
fn linear_srgb_curves() -> CurveSet {
    let xyz = cie1931_xyz();
    let m = xyz_to_srgb_matrix();
    let columns = (0..3)
        .map(|r| {
            (0..xyz.wavelengths_nm.len())
                .map(|i| (0..3).map(|k| m[(r, k)] * xyz.columns[k][i]).sum())
                .collect()
        })
        .collect();
    CurveSet {
        name: "srgb".into(),
        wavelengths_nm: xyz.wavelengths_nm,
        labels: vec!["r".into(), "g".into(), "b".into()],
        columns,
    }
}

/// A built-in illuminant's relative spectral power by name.
pub fn illuminant(name: &str) -> Result<CurveSet> {
    let mut set = match name {
        "d65" => parse(&D65),
        "a" => parse(&ILLUMINANT_A),
        "f2" => parse(&FL2),
        "f7" => parse(&FL7),
        "f11" => parse(&FL11),
        "led-b3" => parse(&LED_B3),
        "led-rgb1" => parse(&LED_RGB1),
        // Flat: two samples spanning every grid in use, so linear interpolation gives 1 throughout.
        "e" => CurveSet {
            name: "e".into(),
            wavelengths_nm: vec![0.0, 10_000.0],
            labels: vec!["relative_power".into()],
            columns: vec![vec![1.0, 1.0]],
        },
        _ => return Err(unknown("illuminant", name, ILLUMINANTS)),
    };
    set.name = name.to_string();
    Ok(set)
}

/// A built-in set of reflectances by name.
pub fn reflectances(name: &str) -> Result<CurveSet> {
    let mut set = match name {
        "colorchecker" => parse(&COLORCHECKER),
        "cie2017-ces" => parse(&CES99),
        _ => return Err(unknown("reflectance set", name, REFLECTANCES)),
    };
    set.name = name.into();
    Ok(set)
}

/// The CRT phosphor emission spectra (Brainard 1997): red, green, blue.
pub fn phosphors() -> CurveSet {
    let mut set = parse(&PHOSPHORS);
    set.name = "phosphors".into();
    set
}

/// The three sRGB basis reflectances of Mallett & Yuksel 2019: red, green, blue.
pub fn mallett2019_basis() -> CurveSet {
    let mut set = parse(&MALLETT2019);
    set.name = "mallett2019".into();
    set
}

/// The Otsu et al. 2018 dataset: per cluster k the columns `clusterk_mean`, `clusterk_basis0..2`.
pub fn otsu2018_basis() -> CurveSet {
    let mut set = parse(&OTSU2018_BASIS);
    set.name = "otsu2018".into();
    set
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_parses() {
        for (name, _) in RESPONSES {
            assert_eq!(response(name).unwrap().len(), 3, "{name}");
        }
        for (name, _) in ILLUMINANTS {
            assert_eq!(illuminant(name).unwrap().len(), 1, "{name}");
        }
        assert_eq!(reflectances("colorchecker").unwrap().len(), 24);
        assert_eq!(phosphors().len(), 3);
        assert_eq!(mallett2019_basis().len(), 3);
        assert_eq!(otsu2018_basis().len(), 32);
    }

    #[test]
    fn illuminant_whites_have_the_cie_chromaticities() {
        use crate::core::spectra::grid::WavelengthGrid;
        use crate::core::spectra::space::{Mode, ResponseSpace};
        // CIE 15:2004 Table T.8 and CIE 15:2018 (LED) (2° observer), as colour-science 0.4.7
        // records them in `CCS_ILLUMINANTS`; the tolerance allows for their 4 printed decimals and
        // the 5 nm sums.
        for (name, x, y) in [
            ("a", 0.44758, 0.40745),
            ("f2", 0.3721, 0.3751),
            ("f7", 0.3129, 0.3292),
            ("f11", 0.3805, 0.3769),
            ("led-b3", 0.3756, 0.3723),
            ("led-rgb1", 0.4557, 0.4211),
        ] {
            let mode = Mode::Reflectance {
                illuminant: name.into(),
            };
            let space =
                ResponseSpace::new(&cie1931_xyz(), &WavelengthGrid::default(), mode).unwrap();
            let xy = space.white.to_xyy();
            assert!(
                (xy.0[0] - x).abs() < 2e-4 && (xy.0[1] - y).abs() < 2e-4,
                "{name}: ({}, {}) vs ({x}, {y})",
                xy.0[0],
                xy.0[1]
            );
        }
    }

    #[test]
    fn unknown_names_list_the_valid_ones() {
        let e = response("cie2006").unwrap_err().to_string();
        assert!(e.contains("cie2006") && e.contains("cie1931-xyz") && e.contains("srgb"));
        let e = illuminant("f12").unwrap_err().to_string();
        assert!(
            e.contains("f12") && e.contains("d65") && e.contains(", a, e, f2, f7, f11, led-b3")
        );
    }
}
