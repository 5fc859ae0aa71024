//! The response space a target lives in: the curves, the mode (emission or reflectance under an
//! illuminant), and the stated mapping from pixels and XYZ into it.
//!
//! **Emission.** A spectrum S is light; its colour on channel c is ∫ S(λ) c(λ) dλ, unnormalised
//! (so XYZ are the CIE's with k = 1).
//!
//! **Reflectance under an illuminant I.** A spectrum ρ is a reflectance; its colour is
//! ∫ ρ(λ) I(λ) c(λ) dλ / N with N = ∫ I(λ) ȳ(λ) dλ, so the perfect reflector ρ ≡ 1 has luminance
//! Y = 1 and its colour is the illuminant's white point. The solver sees the *effective* curves
//! c'(λ) = I(λ)·c(λ)/N, and nothing else changes. Which ȳ (the observer's own, the CIE 1931 one
//! or a camera channel), and which XYZ colours are reported in, is [`luminance`]'s rule.
//!
//! [`luminance`]: crate::core::spectra::luminance
//!
//! **Pixels.** A pixel is linear sRGB (after decoding), hence XYZ by the sRGB matrix. It reaches a
//! response space through the N×3 matrix M that best expresses the effective response curves R
//! (N×L) as combinations of the effective CIE 1931 curves X̄ (3×L): M = R·X̄ᵀ·(X̄·X̄ᵀ)⁻¹, the least
//! squares fit. For a set that is a linear transform of XYZ (sRGB, XYZ) the fit is exact and M is
//! that transform; for others (cone fundamentals, cameras) it is the best linear approximation,
//! and [`PixelMapping::fit_residual`] says how good. In reflectance mode under an illuminant other
//! than D65 the pixel is first adapted by scaling XYZ by the ratio of the whites (the "XYZ
//! scaling" chromatic adaptation), so that pixel white means the perfect reflector.

use crate::core::error::{Error, Result};
use crate::core::spectra::builtin;
use crate::core::spectra::colorimetry::{delta_e_2000, Xyz};
use crate::core::spectra::csv_curves::load_csv_path;
use crate::core::spectra::curve_set::{CurveSet, Curves};
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::luminance::{is_observer, Luminance, Resolved};
use crate::core::spectra::srgb::{srgb_to_xyz_matrix, xy_to_xyz_unit, LinearSrgb, SRGB_WHITE_XY};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How a spectrum is read: as light, or as a reflectance lit by an illuminant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Mode {
    /// The spectrum is emitted light (≥ 0, unbounded).
    Emission,
    /// The spectrum is a reflectance under the named illuminant (a built-in name or a CSV path).
    Reflectance {
        /// A built-in illuminant's name or a CSV file.
        illuminant: String,
    },
}

impl Mode {
    /// Reads `emission`, `reflectance` (under D65) or `reflectance:ILLUMINANT`.
    pub fn parse(spec: &str) -> Result<Self> {
        match spec.trim() {
            "emission" => Ok(Self::Emission),
            "reflectance" => Ok(Self::Reflectance {
                illuminant: "d65".into(),
            }),
            s => match s.strip_prefix("reflectance:") {
                Some(ill) if !ill.is_empty() => Ok(Self::Reflectance {
                    illuminant: ill.to_string(),
                }),
                _ => Err(Error::UnknownName {
                    kind: "mode",
                    name: s.to_string(),
                    valid: "emission, reflectance, reflectance:ILLUMINANT".into(),
                }),
            },
        }
    }

    /// The spelling [`Mode::parse`] reads back.
    pub fn spec(&self) -> String {
        match self {
            Self::Emission => "emission".into(),
            Self::Reflectance { illuminant } => format!("reflectance:{illuminant}"),
        }
    }
}

/// A colour to reach, in the space of the chosen response curves (one value per channel).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Target(pub Vec<f64>);

/// The colour a spectrum actually gives, recomputed from the spectrum, in the same space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Achieved(pub Vec<f64>);

impl Target {
    /// Errors if any component is NaN or infinite.
    pub fn validate(&self) -> Result<()> {
        match self.0.iter().position(|v| !v.is_finite()) {
            Some(channel) => Err(Error::NonFiniteTarget {
                channel,
                value: self.0[channel],
            }),
            None => Ok(()),
        }
    }

    /// The Euclidean norm ‖t‖ ([`euclidean`]: no overflow for any finite target).
    pub fn norm(&self) -> f64 {
        euclidean(self.0.iter().copied())
    }

    /// ‖t − achieved‖, the residual every solver reports ([`euclidean`]).
    pub fn distance(&self, achieved: &Achieved) -> f64 {
        euclidean(self.0.iter().zip(&achieved.0).map(|(t, a)| t - a))
    }
}

/// The Euclidean norm √Σvᵢ², computed as m·√Σ(vᵢ/m)² with m = max |vᵢ|, so that the squares
/// neither overflow (a component of 1e200) nor underflow (1e-300): finite for any finite input.
pub fn euclidean(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let m = values.clone().fold(0.0f64, |m, v| m.max(v.abs()));
    if m == 0.0 || !m.is_finite() {
        // (0 for black; NaN or ∞ pass through as themselves.)
        return if m.is_nan() { f64::NAN } else { m };
    }
    m * values.map(|v| (v / m) * (v / m)).sum::<f64>().sqrt()
}

/// The stated map from XYZ into a response space (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct PixelMapping {
    /// M, N×3: target = M · XYZ.
    pub from_xyz: DMatrix<f64>,
    /// The pseudo-inverse of M, 3×N: XYZ ≈ M⁺ · target (exact inverse when N = 3).
    pub to_xyz: DMatrix<f64>,
    /// ‖R − M·X̄‖ / ‖R‖ (Frobenius): 0 for a set linearly related to XYZ.
    pub fit_residual: f64,
}

impl PixelMapping {
    /// True when the response set is a linear transform of XYZ, to rounding of the data.
    pub fn is_exact(&self) -> bool {
        self.fit_residual < 1e-9
    }

    /// Scales the rows of M so that the XYZ that M took to `lands` goes to `white` instead
    /// (a per-channel gain, 1 to rounding for a set linear in XYZ), and recomputes M⁺.
    fn preserve(&mut self, white: &[f64], lands: &[f64]) -> Result<()> {
        for (c, (&w, &l)) in white.iter().zip(lands).enumerate() {
            let g = w / l;
            if !(g.is_finite() && g > 0.0) {
                return Err(Error::BadArgument(format!(
                    "channel {c} of the pixel mapping takes white to {l:e}, the perfect reflector to {w:e}: \
                     they cannot be matched"
                )));
            }
            self.from_xyz.row_mut(c).scale_mut(g);
        }
        self.to_xyz = self
            .from_xyz
            .clone()
            .pseudo_inverse(1e-12)
            .map_err(|e| Error::BadArgument(format!("cannot invert the pixel mapping: {e}")))?;
        Ok(())
    }
}

/// Response curves in a mode, on a grid: everything needed to turn spectra into targets and back.
#[derive(Debug, Clone)]
pub struct ResponseSpace {
    /// The response curves as loaded (an observer's or camera's own curves).
    pub raw: Curves,
    /// The curves the solver integrates against: `raw` in emission mode, I·c/N in reflectance mode.
    pub effective: Curves,
    /// The XYZ curves colours are reported in, in the same mode: the set itself when it is an
    /// observer, the CIE 1931 x̄ȳz̄ otherwise ([`crate::core::spectra::luminance`]).
    pub xyz: Curves,
    /// Emission or reflectance.
    pub mode: Mode,
    /// The white that CIELAB is relative to: the illuminant's (Y = 1) in reflectance mode, D65 (Y = 1) in emission mode.
    pub white: Xyz,
    /// XYZ → target.
    pub mapping: PixelMapping,
    /// The resolved rule for reflectance mode's scale (`cie1931` or `channel:LABEL`), as the
    /// settings record it.
    pub luminance: String,
}

/// A response set by built-in name or CSV path.
pub fn load_response(spec: &str) -> Result<CurveSet> {
    if spec.to_ascii_lowercase().ends_with(".csv") {
        Ok(load_csv_path(csv_file(spec, "response curves")?)?)
    } else {
        // (A built-in name wins over a folder that happens to share it.)
        builtin::response(spec).or_else(|e| not_a_path(spec, "response curves").and(Err(e)))
    }
}

/// An illuminant by built-in name or CSV path (its first curve column).
pub fn load_illuminant(spec: &str) -> Result<CurveSet> {
    if spec.to_ascii_lowercase().ends_with(".csv") {
        let set = load_csv_path(csv_file(spec, "an illuminant")?)?;
        Ok(set.select(&[0]))
    } else {
        builtin::illuminant(spec).or_else(|e| not_a_path(spec, "an illuminant").and(Err(e)))
    }
}

/// `spec` as the path of a CSV file of `what`; a folder of that name is refused as one.
pub fn csv_file<'a>(spec: &'a str, what: &str) -> Result<&'a Path> {
    let path = Path::new(spec);
    if path.is_dir() {
        return Err(Error::BadArgument(format!(
            "{spec} is a folder; {what} are read from one CSV file (a wavelength column, then one \
             column per curve)"
        )));
    }
    Ok(path)
}

/// An error when `spec`, which named no built-in, names a folder or a file that is not a CSV: it
/// was meant as a path, and "unknown name" would not say what is wrong. (Called only after the
/// built-in look-up failed, so a folder that shares a built-in's name changes nothing.)
pub fn not_a_path(spec: &str, what: &str) -> Result<()> {
    let path = Path::new(spec);
    if path.is_dir() {
        csv_file(spec, what)?;
    }
    if path.is_file() && (spec.contains('/') || spec.contains('\\') || spec.contains('.')) {
        return Err(Error::BadArgument(format!(
            "{spec}: {what} are read from a file whose name ends in .csv (a wavelength column, \
             then one column per curve)"
        )));
    }
    Ok(())
}

impl ResponseSpace {
    /// The response curves `raw` (any set, resampled onto `grid`) read in `mode`.
    pub fn new(raw: &CurveSet, grid: &WavelengthGrid, mode: Mode) -> Result<Self> {
        Self::with_illuminant(raw, grid, mode, None)
    }

    /// As [`ResponseSpace::new`], with reflectance mode's illuminant given as data
    /// (`illuminant_given`, its first curve) instead of loaded by the name in `mode`, which then only labels it (the
    /// Python package's arrays). An illuminant given in emission mode is an error: nothing lights
    /// a light.
    pub fn with_illuminant(
        raw: &CurveSet,
        grid: &WavelengthGrid,
        mode: Mode,
        illuminant_given: Option<&CurveSet>,
    ) -> Result<Self> {
        Self::with_luminance(raw, grid, mode, illuminant_given, &Luminance::Auto)
    }

    /// As [`ResponseSpace::with_illuminant`], with reflectance mode's scale k = 1/∫I·ȳ taken by
    /// `luminance`'s rule ([`crate::core::spectra::luminance`]).
    pub fn with_luminance(
        raw: &CurveSet,
        grid: &WavelengthGrid,
        mode: Mode,
        illuminant_given: Option<&CurveSet>,
        luminance: &Luminance,
    ) -> Result<Self> {
        if let (Mode::Emission, Some(given)) = (&mode, illuminant_given) {
            return Err(Error::BadArgument(format!(
                "an illuminant (`{}`) was given in emission mode: the spectra are lights, not \
                 reflectances; use reflectance mode",
                given.name
            )));
        }
        let raw = raw.on_grid(grid);
        raw.check_shape(grid, raw.len(), "response")?;
        if raw.is_empty() {
            return Err(Error::BadArgument("the response set has no curves".into()));
        }
        // The reporting frame: an observer's own XYZ, else CIE 1931's (luminance.rs).
        let cie1931 = builtin::cie1931_xyz().on_grid(grid);
        let observer = is_observer(&raw.labels);
        let xyz_raw = if observer {
            Curves {
                labels: cie1931.labels.clone(),
                ..raw.clone()
            }
        } else {
            cie1931.clone()
        };
        let rule = luminance.resolve(&raw)?;
        let y_curve = match rule {
            Resolved::Cie1931 => &cie1931.values[1],
            Resolved::Channel(c) => &raw.values[c],
        };
        // Sets that are not observers (sRGB, cameras) are balanced to the sRGB standard's D65
        // white when k is the 1931 ȳ, so that pixel white is exactly ρ ≡ 1 on them. An observer's
        // XYZ are colour-science's and CIE 15's: its own discrete white, untouched.
        let standard_frame = !observer && matches!(rule, Resolved::Cie1931);
        let luminance_spec = rule.spec(&raw);
        let (effective, xyz, white) = match &mode {
            Mode::Emission => {
                let white = if standard_frame {
                    Xyz(xy_to_xyz_unit(SRGB_WHITE_XY).into())
                } else {
                    emission_white(&xyz_raw, grid)?
                };
                (raw.clone(), xyz_raw, white)
            }
            Mode::Reflectance { illuminant } => {
                let ill = match illuminant_given {
                    Some(given) => given.select(&[0]).on_grid(grid),
                    None => load_illuminant(illuminant)?.on_grid(grid),
                };
                let power = &ill.values[0];
                if let Some(bad) = power.iter().find(|p| !p.is_finite() || **p < 0.0) {
                    return Err(Error::BadArgument(format!(
                        "illuminant `{illuminant}` has the invalid power {bad}: it must be finite and ≥ 0"
                    )));
                }
                let norm = grid.integrate(power, y_curve);
                if norm.is_nan() || norm <= 0.0 {
                    return Err(Error::BadArgument(format!(
                        "illuminant `{illuminant}` has no luminance on {}–{} nm",
                        grid.start_nm(),
                        grid.end_nm()
                    )));
                }
                let weigh = |c: &Curves| Curves {
                    values: c
                        .values
                        .iter()
                        .map(|v| v.iter().zip(power).map(|(x, p)| x * p / norm).collect())
                        .collect(),
                    ..c.clone()
                };
                let balanced = white_balanced(
                    &weigh(&raw),
                    &weigh(&xyz_raw),
                    &raw,
                    &xyz_raw,
                    illuminant,
                    illuminant_given.is_none() && standard_frame,
                )?;
                (balanced.effective, balanced.xyz, balanced.white)
            }
        };
        let mut mapping = fit_mapping(&effective, &xyz)?;
        if let Mode::Reflectance { .. } = mode {
            // Pixel white is the perfect reflector: scale M's rows so that it lands on ρ ≡ 1's
            // colour exactly, for sets that are not linear in XYZ too (module doc).
            let ones = vec![1.0; grid.len()];
            let reflector = effective.response(&ones);
            let pixel_white = srgb_to_xyz_matrix() * nalgebra::Vector3::new(1.0, 1.0, 1.0);
            let lands = &mapping.from_xyz * adapt_xyz(pixel_white, &white);
            mapping.preserve(&reflector, lands.as_slice())?;
        }
        Ok(Self {
            raw,
            effective,
            xyz,
            mode,
            white,
            mapping,
            luminance: luminance_spec,
        })
    }

    /// The grid everything is sampled on.
    pub fn grid(&self) -> &WavelengthGrid {
        &self.effective.grid
    }

    /// The number of channels N.
    pub fn channels(&self) -> usize {
        self.effective.len()
    }

    /// The colour of spectrum `s` in this space: Σᵢ s(λᵢ)·c'(λᵢ)·Δλ per channel.
    pub fn achieved(&self, s: &[f64]) -> Achieved {
        Achieved(self.effective.response(s))
    }

    /// The target colour of a known spectrum (e.g. a measured reflectance in reflectance mode).
    pub fn target_of(&self, s: &[f64]) -> Target {
        Target(self.effective.response(s))
    }

    /// The target for a linear-sRGB pixel (module doc: through XYZ and M, adapted in reflectance mode).
    pub fn target_from_linear_srgb(&self, rgb: LinearSrgb) -> Target {
        let xyz = srgb_to_xyz_matrix() * nalgebra::Vector3::from(rgb.0);
        let adapted = match self.mode {
            Mode::Reflectance { .. } => adapt_xyz(xyz, &self.white),
            Mode::Emission => DVector::from_column_slice(xyz.as_slice()),
        };
        Target((&self.mapping.from_xyz * adapted).iter().copied().collect())
    }

    /// The linear-sRGB pixel of a colour of this space: the inverse of
    /// [`ResponseSpace::target_from_linear_srgb`] (through M⁺, exact when the set is linear in XYZ).
    pub fn linear_srgb_of(&self, colour: &[f64]) -> LinearSrgb {
        let mut xyz = self.xyz_of(colour).0;
        if matches!(self.mode, Mode::Reflectance { .. }) {
            let d65 = xy_to_xyz_unit(SRGB_WHITE_XY);
            for k in 0..3 {
                xyz[k] *= d65[k] / self.white.0[k];
            }
        }
        let rgb = crate::core::spectra::srgb::xyz_to_srgb_matrix() * nalgebra::Vector3::from(xyz);
        LinearSrgb([rgb[0], rgb[1], rgb[2]])
    }

    /// The colour of this space with XYZ `xyz`, through M: the inverse of
    /// [`ResponseSpace::xyz_of`] for a 3-channel set.
    pub fn colour_of_xyz(&self, xyz: Xyz) -> Vec<f64> {
        (&self.mapping.from_xyz * DVector::from_column_slice(&xyz.0))
            .iter()
            .copied()
            .collect()
    }

    /// XYZ of a colour in this space, through M⁺ (exact when the set is linear in XYZ and N = 3).
    pub fn xyz_of(&self, colour: &[f64]) -> Xyz {
        let v = &self.mapping.to_xyz * DVector::from_column_slice(colour);
        Xyz([v[0], v[1], v[2]])
    }

    /// ΔE₀₀ between two colours of this space, both taken to XYZ by M⁺ and to CIELAB against
    /// [`ResponseSpace::white`]. CIELAB is defined for colours no brighter than its white, and
    /// CIEDE2000's weights are not scale-free (a 1e-7 relative error reads ΔE 44 at Y = 1e200):
    /// when `a` is brighter than the white, both colours are first divided by Y_a / Y_white, so
    /// the difference is judged as it would be with `a` seen as the white's luminance.
    pub fn delta_e(&self, a: &[f64], b: &[f64]) -> f64 {
        let (mut xa, mut xb) = (self.xyz_of(a).0, self.xyz_of(b).0);
        let bright = xa[1] / self.white.0[1];
        if bright > 1.0 && bright.is_finite() {
            xa.iter_mut()
                .chain(xb.iter_mut())
                .for_each(|v| *v /= bright);
        }
        delta_e_2000(Xyz(xa).to_lab(self.white), Xyz(xb).to_lab(self.white))
    }
}

/// The XYZ of a pixel adapted to `white` by XYZ scaling: X·X_w/X_D65 per component (D65 being
/// the sRGB white, Y = 1), so that pixel white becomes `white`.
fn adapt_xyz(xyz: nalgebra::Vector3<f64>, white: &Xyz) -> DVector<f64> {
    let d65 = xy_to_xyz_unit(SRGB_WHITE_XY);
    DVector::from_fn(3, |k, _| xyz[k] * white.0[k] / d65[k])
}

/// Emission mode's CIELAB white in a frame other than the standard one: the built-in D65 seen
/// through the frame's own XYZ curves, scaled to Y = 1 (the sRGB white, as that observer sees it).
fn emission_white(xyz: &Curves, grid: &WavelengthGrid) -> Result<Xyz> {
    let d65 = builtin::illuminant("d65")?.on_grid(grid);
    let w = xyz.response(&d65.values[0]);
    if !(w[1].is_finite() && w[1] > 0.0) {
        return Err(Error::BadArgument(format!(
            "the observer `{}` sees no luminance in D65 on {}–{} nm",
            xyz.name,
            grid.start_nm(),
            grid.end_nm()
        )));
    }
    Ok(Xyz([w[0] / w[1], 1.0, w[2] / w[1]]))
}

/// The curves of reflectance mode after white balance (module doc).
struct Balanced {
    /// x̄ȳz̄ under the illuminant, scaled so that ρ ≡ 1 gives `white`.
    xyz: Curves,
    /// The response curves under the illuminant, with the same correction seen through the set.
    effective: Curves,
    /// The XYZ of ρ ≡ 1: the illuminant's nominal white, Y = 1.
    white: Xyz,
}

/// The nominal white of an illuminant, Y = 1: for the built-in D65 seen by a set that is not an
/// observer, with k from the CIE 1931 ȳ, the sRGB standard's (0.3127, 0.3290), which pixel white
/// means; otherwise (`by_name` false: any other illuminant, one given as data whatever its label,
/// any observer's own frame) its own white on this grid (`discrete`), which leaves its curves as
/// they are — so colour-science's D65 integrates exactly as colour-science does.
fn nominal_white(illuminant: &str, by_name: bool, discrete: [f64; 3]) -> [f64; 3] {
    if by_name && illuminant.eq_ignore_ascii_case("d65") {
        let w = xy_to_xyz_unit(SRGB_WHITE_XY);
        [w[0], w[1], w[2]]
    } else {
        discrete
    }
}

/// White balance of the discrete frame (module doc): `xyz_lit` and `lit` are x̄ȳz̄ and the response
/// curves times I/N; `raw` and `xyz_raw` the same curves unlit, for the set's own relation to XYZ.
fn white_balanced(
    lit: &Curves,
    xyz_lit: &Curves,
    raw: &Curves,
    xyz_raw: &Curves,
    illuminant: &str,
    by_name: bool,
) -> Result<Balanced> {
    let ones = vec![1.0; lit.grid.len()];
    let discrete = xyz_lit.response(&ones);
    let discrete = [discrete[0], discrete[1], discrete[2]];
    let nominal = nominal_white(illuminant, by_name, discrete);
    let gain = |c: &Curves, g: &[f64]| Curves {
        values: c
            .values
            .iter()
            .zip(g)
            .map(|(v, g)| v.iter().map(|x| x * g).collect())
            .collect(),
        ..c.clone()
    };
    let xyz_gain: Vec<f64> = (0..3).map(|k| nominal[k] / discrete[k]).collect();
    // The set's own M (unlit, so the same for every illuminant): w = a + M·(W_nominal − W_grid).
    let m = fit_mapping(raw, xyz_raw)?.from_xyz;
    let shift = &m * DVector::from_fn(3, |k, _| nominal[k] - discrete[k]);
    let a = lit.response(&ones);
    let mut set_gain = Vec::with_capacity(a.len());
    for (c, &ac) in a.iter().enumerate() {
        let g = (ac + shift[c]) / ac;
        if !(g.is_finite() && g > 0.0) {
            return Err(Error::BadArgument(format!(
                "channel {c} (`{}`) of `{}` sees {ac:e} from the perfect reflector under `{illuminant}`: \
                 it cannot be white-balanced for reflectance mode",
                lit.labels[c], lit.name
            )));
        }
        set_gain.push(g);
    }
    Ok(Balanced {
        xyz: gain(xyz_lit, &xyz_gain),
        effective: gain(lit, &set_gain),
        white: Xyz(nominal),
    })
}

/// The least-squares M with R ≈ M·X̄, its pseudo-inverse and the relative fit residual.
fn fit_mapping(response: &Curves, xyz: &Curves) -> Result<PixelMapping> {
    let l = response.grid.len();
    let r = DMatrix::from_fn(response.len(), l, |c, i| response.values[c][i]);
    let x = DMatrix::from_fn(3, l, |c, i| xyz.values[c][i]);
    let gram = &x * x.transpose();
    let gram_inv = gram.try_inverse().ok_or_else(|| {
        Error::BadArgument("the CIE 1931 curves are degenerate on this grid".into())
    })?;
    let m = &r * x.transpose() * gram_inv;
    let fit_residual = (&r - &m * &x).norm() / r.norm().max(f64::MIN_POSITIVE);
    let to_xyz = m
        .clone()
        .pseudo_inverse(1e-12)
        .map_err(|e| Error::BadArgument(format!("cannot invert the pixel mapping: {e}")))?;
    Ok(PixelMapping {
        from_xyz: m,
        to_xyz,
        fit_residual,
    })
}
