//! Metamer mismatch: how spectra that match under one condition look under another.
//!
//! A *viewing* v is a response set (an observer's or a camera's curves) read in a mode, i.e. a
//! [`ResponseSpace`] with effective curves C′ᵥ (N×L), white Wᵥ and stated mapping Mᵥ (XYZ → the
//! space; [`crate::core::spectra::space`]). The colour of a spectrum s under v is
//!
//! ```text
//!     aᵥ(s)   = Σᵢ s(λᵢ)·C′ᵥ(λᵢ)·Δλ            the response the observer or camera gives
//!     XYZᵥ(s) = Mᵥ⁺ · aᵥ(s)                     that response expressed in XYZ
//!     Labᵥ(s) = CIELAB(XYZᵥ(s); white Wᵥ)
//!     ΔEᵥ(j)  = ΔE₀₀(Labᵥ(s₀), Labᵥ(sⱼ))        CIEDE2000, spectrum 0 as the reference
//! ```
//!
//! Taking a camera's colour to XYZ through Mᵥ⁺ (exact for a set linear in XYZ with N = 3, least
//! squares otherwise) keeps what the camera *reports*: two spectra with equal camera responses get
//! equal XYZ and ΔE = 0 under that viewing, whatever the eye would see.
//!
//! Two spectra are metamers under v when aᵥ(s₀) = aᵥ(sⱼ), i.e. sⱼ − s₀ lies in the null space of
//! C′ᵥ (a "metameric black"); the mismatch is then how far apart the same pair lands under another
//! viewing u, ΔEᵤ(j). Relighting ([`Viewing::relit`]) keeps the observer and changes the
//! illuminant I; the CIELAB white is then I's own (Y = 1), so ΔE is that of an observer fully
//! adapted to I. It exists only in reflectance mode: in emission mode the spectra are lights and
//! nothing lights them.
//!
//! The display swatch is the colour's linear sRGB from [`ResponseSpace::linear_srgb_of`] (which
//! adapts a reflectance white to D65 by XYZ scaling), encoded with the sRGB transfer function after
//! clipping to [0, 1] and rounded to 8 bits; `clipped` says that some linear component lay outside
//! [0, 1] by more than [`GAMUT_TOLERANCE`]. In emission mode XYZ are unnormalised (k = 1) and
//! CIELAB is against D65 with Y = 1, as everywhere in the program, so bright lights clip.

use crate::core::error::{Error, Result};
use crate::core::spectra::colorimetry::{delta_e_2000, Lab, Xyz};
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::space::{load_response, Mode, ResponseSpace};
use crate::core::spectra::srgb::LinearSrgb;
use serde::{Deserialize, Serialize};

/// How far outside [0, 1] a linear-sRGB component may lie before the swatch counts as clipped:
/// rounding of the data and of the matrices (the perfect reflector under D65 gives 1 ± 1e-15).
pub const GAMUT_TOLERANCE: f64 = 1e-9;

/// One way of looking at a spectrum: a response set (built-in name or CSV path) read in a mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Viewing {
    /// What to call it in a table or a legend.
    pub label: String,
    /// The response set: a built-in name or a CSV path.
    pub response: String,
    /// Emission, or reflectance under an illuminant.
    pub mode: Mode,
}

impl Viewing {
    /// The settings' own condition.
    pub fn reference(response: &str, mode: &Mode) -> Viewing {
        Viewing {
            label: format!("reference: {response}, {}", mode.spec()),
            response: response.to_string(),
            mode: mode.clone(),
        }
    }

    /// The same observer under another illuminant (a built-in name or a CSV path).
    ///
    /// Only for reflectance mode: in emission mode the spectra are lights, so there is no
    /// illuminant to change and this is [`Error::BadArgument`].
    pub fn relit(response: &str, mode: &Mode, illuminant: &str) -> Result<Viewing> {
        match mode {
            Mode::Emission => Err(Error::BadArgument(format!(
                "cannot relight under `{illuminant}` in emission mode: the spectra are lights, not reflectances"
            ))),
            Mode::Reflectance { .. } => {
                let mode = Mode::Reflectance {
                    illuminant: illuminant.to_string(),
                };
                Ok(Viewing {
                    label: format!("{response} under {illuminant}"),
                    response: response.to_string(),
                    mode,
                })
            }
        }
    }

    /// Another observer or camera (response set) in the same mode.
    pub fn observed_by(response: &str, mode: &Mode) -> Viewing {
        Viewing {
            label: format!("seen by {response}, {}", mode.spec()),
            response: response.to_string(),
            mode: mode.clone(),
        }
    }
}

/// The colour of one spectrum under one viewing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Swatch {
    /// XYZᵥ(s) = Mᵥ⁺·aᵥ(s): what the response set reports, in XYZ.
    pub xyz: Xyz,
    /// CIELAB against the viewing's white.
    pub lab: Lab,
    /// The display colour: sRGB-encoded, 8 bits, by the image's rule (scaled down whole when
    /// brighter than the display, negatives clipped).
    pub srgb8: [u8; 3],
    /// Some linear-sRGB component lay outside [0, 1] (beyond [`GAMUT_TOLERANCE`]) before clipping.
    pub clipped: bool,
    /// ΔE₀₀ from spectrum 0 under the same viewing (0 for spectrum 0).
    pub delta_e: f64,
}

/// Every spectrum's swatch under one viewing, in the order of the spectra.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViewingRow {
    /// The viewing.
    pub viewing: Viewing,
    /// One swatch per spectrum.
    pub swatches: Vec<Swatch>,
}

/// For each viewing, the colour of each spectrum and its CIEDE2000 difference from spectrum 0
/// under that same viewing (module doc).
///
/// Errors when there are no spectra, when a spectrum does not have one sample per grid
/// wavelength or holds a non-finite sample, and when a viewing's response set or illuminant
/// cannot be loaded. No viewings give no rows.
pub fn mismatch(
    spectra: &[Vec<f64>],
    grid: &WavelengthGrid,
    viewings: &[Viewing],
) -> Result<Vec<ViewingRow>> {
    validate(spectra, grid)?;
    viewings
        .iter()
        .map(|viewing| {
            let space = ResponseSpace::new(
                &load_response(&viewing.response)?,
                grid,
                viewing.mode.clone(),
            )?;
            let colours: Vec<(Xyz, Lab, LinearSrgb)> = spectra
                .iter()
                .map(|s| {
                    let achieved = space.achieved(s);
                    let xyz = space.xyz_of(&achieved.0);
                    (
                        xyz,
                        xyz.to_lab(space.white),
                        space.linear_srgb_of(&achieved.0),
                    )
                })
                .collect();
            let lab0 = colours[0].1;
            let swatches = colours
                .iter()
                .enumerate()
                .map(|(j, &(xyz, lab, linear))| {
                    let (srgb8, clipped) = display(linear);
                    Swatch {
                        xyz,
                        lab,
                        srgb8,
                        clipped,
                        delta_e: if j == 0 { 0.0 } else { delta_e_2000(lab0, lab) },
                    }
                })
                .collect();
            Ok(ViewingRow {
                viewing: viewing.clone(),
                swatches,
            })
        })
        .collect()
}

/// At least one spectrum, each with one finite sample per grid wavelength.
fn validate(spectra: &[Vec<f64>], grid: &WavelengthGrid) -> Result<()> {
    if spectra.is_empty() {
        return Err(Error::BadArgument(
            "metamer mismatch needs at least one spectrum".into(),
        ));
    }
    for (j, s) in spectra.iter().enumerate() {
        if s.len() != grid.len() {
            return Err(Error::Mismatch {
                what: format!("samples in spectrum {j}"),
                expected: grid.len(),
                found: s.len(),
            });
        }
        if let Some(i) = s.iter().position(|v| !v.is_finite()) {
            return Err(Error::BadArgument(format!(
                "spectrum {j} is {} at {} nm: every sample must be a finite number",
                s[i],
                grid.wavelength_nm(i)
            )));
        }
    }
    Ok(())
}

/// Linear sRGB → (8-bit encoded sRGB by the image's display rule, whether the screen cannot show
/// it as it is: [`crate::core::image::linear::display_srgb8_marked`], whose tolerance is
/// [`GAMUT_TOLERANCE`]).
fn display(linear: LinearSrgb) -> ([u8; 3], bool) {
    crate::core::image::linear::display_srgb8_marked(linear.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectra::builtin;
    use nalgebra::{DMatrix, DVector};

    fn grid() -> WavelengthGrid {
        WavelengthGrid::default()
    }

    fn d65() -> Mode {
        Mode::parse("reflectance:d65").unwrap()
    }

    fn patch(label: &str) -> Vec<f64> {
        let chart = builtin::reflectances("colorchecker").unwrap();
        let c = chart.labels.iter().position(|l| l == label).unwrap();
        chart.select(&[c]).on_grid(&grid()).values.remove(0)
    }

    /// ρ + t·b with b a metameric black of `space` (b = v − C′ᵀ(C′C′ᵀ)⁻¹C′v for a wiggly v, so
    /// C′b = 0) and t 90 % of the largest step that keeps ρ + t·b in [0, 1].
    fn metamer_of(rho: &[f64], space: &ResponseSpace) -> Vec<f64> {
        let l = rho.len();
        let c = DMatrix::from_fn(space.channels(), l, |k, i| space.effective.values[k][i]);
        let v = DVector::from_fn(l, |i, _| (i as f64 * 0.45).sin());
        let gram_inv = (&c * c.transpose()).try_inverse().unwrap();
        let b = &v - c.transpose() * (gram_inv * (&c * &v));
        assert!((&c * &b).norm() < 1e-12 * (&c * &v).norm());
        let t = rho
            .iter()
            .zip(b.iter())
            .filter(|(_, &bi)| bi != 0.0)
            .map(|(&r, &bi)| if bi > 0.0 { (1.0 - r) / bi } else { r / -bi })
            .fold(f64::INFINITY, f64::min)
            * 0.9;
        let out: Vec<f64> = rho.iter().zip(b.iter()).map(|(r, bi)| r + t * bi).collect();
        assert!(out.iter().all(|x| (0.0..=1.0).contains(x)));
        out
    }

    #[test]
    fn metamers_under_the_reference_come_apart_under_other_light() {
        let mode = d65();
        let reference =
            ResponseSpace::new(&builtin::response("srgb").unwrap(), &grid(), mode.clone()).unwrap();
        let rho = patch("neutral 6.5 (.44 D)");
        let other = metamer_of(&rho, &reference);
        let change: f64 = rho
            .iter()
            .zip(&other)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            change > 0.05,
            "the two spectra differ (max |Δρ| = {change})"
        );

        let viewings = [
            Viewing::reference("srgb", &mode),
            Viewing::relit("srgb", &mode, "a").unwrap(),
            Viewing::relit("srgb", &mode, "f11").unwrap(),
        ];
        let rows = mismatch(&[rho, other], &grid(), &viewings).unwrap();
        let de: Vec<f64> = rows.iter().map(|r| r.swatches[1].delta_e).collect();
        assert!(de[0] < 1e-6, "metamers under the reference: ΔE = {}", de[0]);
        assert!(de[1] > 0.5 && de[2] > 0.5, "ΔE under A, F11: {de:?}");
    }

    #[test]
    fn a_spectrum_against_itself_is_zero_everywhere() {
        let mode = d65();
        let rho = patch("orange");
        let viewings = [
            Viewing::reference("srgb", &mode),
            Viewing::relit("srgb", &mode, "f2").unwrap(),
            Viewing::relit("cie1931-xyz", &mode, "f7").unwrap(),
            Viewing::observed_by("lms", &mode),
            Viewing::observed_by("sigma-sd-merrill", &mode),
            Viewing::reference("srgb", &Mode::Emission),
        ];
        let rows = mismatch(&[rho.clone(), rho.clone(), rho], &grid(), &viewings).unwrap();
        assert_eq!(rows.len(), viewings.len());
        for row in &rows {
            assert_eq!(row.swatches.len(), 3);
            for s in &row.swatches {
                assert_eq!(s.delta_e, 0.0, "{}", row.viewing.label);
                assert_eq!(
                    s,
                    &Swatch {
                        delta_e: 0.0,
                        ..row.swatches[0].clone()
                    }
                );
            }
        }
    }

    #[test]
    fn relighting_needs_reflectance_mode() {
        let e = Viewing::relit("srgb", &Mode::Emission, "a").unwrap_err();
        assert!(
            matches!(&e, Error::BadArgument(m) if m.contains("emission")),
            "{e}"
        );
        let v = Viewing::relit("srgb", &d65(), "f11").unwrap();
        assert_eq!(v.mode, Mode::parse("reflectance:f11").unwrap());
    }

    #[test]
    fn delta_e_matches_an_independent_computation_from_xyz_curves() {
        // XYZ by hand: Σ ρ·I·x̄·Δλ / Σ I·ȳ·Δλ, from the raw curves, not through any ResponseSpace.
        let g = grid();
        let xyz_bar = builtin::cie1931_xyz().on_grid(&g).values;
        let power = builtin::illuminant("d65")
            .unwrap()
            .on_grid(&g)
            .values
            .remove(0);
        let weighted = |rho: &[f64], c: &[f64]| -> f64 {
            (0..g.len()).map(|i| rho[i] * power[i] * c[i]).sum::<f64>() * g.step_nm()
        };
        let ones = vec![1.0; g.len()];
        let norm = weighted(&ones, &xyz_bar[1]);
        let unbalanced = |rho: &[f64]| [0, 1, 2].map(|k| weighted(rho, &xyz_bar[k]) / norm);
        // White-balanced as the response space is: ρ ≡ 1 is the sRGB standard's D65 white.
        let grid_white = unbalanced(&ones);
        let nominal =
            crate::core::spectra::srgb::xy_to_xyz_unit(crate::core::spectra::srgb::SRGB_WHITE_XY);
        let xyz = |rho: &[f64]| {
            let u = unbalanced(rho);
            Xyz([0, 1, 2].map(|k| u[k] * nominal[k] / grid_white[k]))
        };
        let white = xyz(&ones);

        let spectra: Vec<Vec<f64>> = [
            "dark skin",
            "blue sky",
            "foliage",
            "purple",
            "cyan",
            "yellow",
        ]
        .iter()
        .map(|l| patch(l))
        .collect();
        let rows = mismatch(&spectra, &g, &[Viewing::reference("srgb", &d65())]).unwrap();
        let lab0 = xyz(&spectra[0]).to_lab(white);
        for (j, (s, swatch)) in spectra.iter().zip(&rows[0].swatches).enumerate() {
            let expected = xyz(s);
            for k in 0..3 {
                assert!(
                    (swatch.xyz.0[k] - expected.0[k]).abs() < 1e-9,
                    "spectrum {j}"
                );
            }
            let want = delta_e_2000(lab0, expected.to_lab(white));
            assert!(
                (swatch.delta_e - want).abs() < 1e-9,
                "spectrum {j}: {} vs {want}",
                swatch.delta_e
            );
            if j > 0 {
                assert!(want > 1.0, "distinct patches differ");
            }
        }
    }

    #[test]
    fn the_perfect_reflector_is_display_white() {
        let ones = vec![1.0; grid().len()];
        let rows = mismatch(&[ones], &grid(), &[Viewing::reference("srgb", &d65())]).unwrap();
        let s = &rows[0].swatches[0];
        assert!(s.srgb8.iter().all(|&c| c >= 254), "{:?}", s.srgb8);
        assert!(!s.clipped);
        assert!((s.lab.0[0] - 100.0).abs() < 1e-9);
    }

    #[test]
    fn the_swatch_clips_only_beyond_the_gamut_tolerance() {
        // Linear 0.5 encodes to 0.7354 → code 188; the ends of the range are exact.
        assert_eq!(display(LinearSrgb([0.0, 0.5, 1.0])), ([0, 188, 255], false));
        // Within the tolerance of either end is rounding, not clipping.
        let t = GAMUT_TOLERANCE;
        assert_eq!(
            display(LinearSrgb([-0.5 * t, 0.5, 1.0 + 0.5 * t])),
            ([0, 188, 255], false)
        );
        // Beyond it, clipped, to the nearest end.
        assert_eq!(
            display(LinearSrgb([-2.0 * t, 0.5, 0.5])),
            ([0, 188, 188], true)
        );
        assert_eq!(
            display(LinearSrgb([0.5, 1.0 + 2.0 * t, 0.5])),
            ([188, 255, 188], true)
        );
        // Too bright and outside: scaled down whole (by 3, keeping the hue), then the negative
        // clipped, as the image draws it: blue 0.5/3 encodes to 113.
        let (code, marked) = display(LinearSrgb([3.0, -1.0, 0.5]));
        assert!(marked);
        assert_eq!((code[0], code[1]), (255, 0));
        assert!((112..=114).contains(&code[2]), "{code:?}");
    }

    #[test]
    fn bad_inputs_are_errors() {
        let g = grid();
        let viewings = [Viewing::reference("srgb", &d65())];
        let e = mismatch(&[], &g, &viewings).unwrap_err();
        assert!(matches!(e, Error::BadArgument(_)), "{e}");

        let short = vec![0.5; g.len() - 1];
        let e = mismatch(&[vec![0.5; g.len()], short], &g, &viewings).unwrap_err();
        assert!(
            matches!(&e, Error::Mismatch { expected, found, .. } if *expected == g.len() && *found == g.len() - 1),
            "{e}"
        );

        let mut nan = vec![0.5; g.len()];
        nan[10] = f64::NAN;
        let e = mismatch(&[nan], &g, &viewings).unwrap_err();
        assert!(
            matches!(&e, Error::BadArgument(m) if m.contains("NaN") && m.contains("430 nm")),
            "{e}"
        );

        let e = mismatch(
            &[vec![0.5; g.len()]],
            &g,
            &[Viewing::observed_by("cie2006", &d65())],
        )
        .unwrap_err();
        assert!(matches!(e, Error::UnknownName { .. }), "{e}");
    }
}
