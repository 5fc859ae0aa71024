//! Basis functions Base_c(λ): the direction the solver moves along when it corrects channel c.
//!
//! The paper's default is Base_c = the response curve of channel c. The others:
//! - `phosphors`: the emission spectra of CRT phosphors (Brainard 1997), as in the paper's ref. \[1\];
//! - `glassner`: 1, sin x, cos x, sin 2x, cos 2x, … with x = 2π(λ − λ_first)/(λ_last − λ_first),
//!   the constant/sine/cosine basis of ref. \[2\] (Glassner 1989), one function per channel;
//! - `gaussian:C/W,C/W,…`: exp(−(λ − C)²/(2W²)), one bump per channel, centre C and width
//!   (standard deviation) W in nm;
//! - `least-slope:L`: the response curves passed through the least-slope kernel
//!   K = (DᵀD + α·I)⁻¹, α = (Δλ/L)², D the first difference between neighbouring samples:
//!   Base_c = K·c. The unconstrained cycle is then Kaczmarz's method in the metric K⁻¹, so it
//!   converges to the spectrum of least Σᵢ(ρᵢ₊₁ − ρᵢ)² + α·Σᵢρᵢ² that has the colour,
//!   ρ = K·Aᵀ(A·K·Aᵀ)⁻¹·t: the smoothest answer, with L (nm) the length over which a constant
//!   offset costs as much as a slope. (K is the Green's function of −d²/dλ² + 1/L², a kernel
//!   that decays as exp(−|λ − λ'|/L).)
//! - a CSV file: one column per channel, resampled onto the grid.
//!
//! **The dual basis.** The cycle is Gauss–Seidel on the matrix Mᵢⱼ = ∫Base_j(λ)·cᵢ(λ) dλ: a step
//! along Base_c zeroes channel c's error but moves every other channel by M_ic·k. When M is far
//! from diagonally dominant (Glassner's sines, whose columns all see every channel) the sweeps
//! amplify the error and the cycle diverges. [`dual_basis`] replaces the basis by its
//! biorthogonal dual Base′_c = Σⱼ Base_j·(M⁻¹)ⱼc, with ∫Base′_j·cᵢ dλ = δᵢⱼ: each step then zeroes
//! its channel without disturbing the others, and the unconstrained cycle converges in one sweep.
//! The dual spans the same functions, so the same spectra are reachable; it is off by default
//! (the paper's method uses its basis as given).
//!
//! Each yields as many functions as there are channels; N is not fixed at 3 except for the
//! phosphors, which are three spectra.

use crate::core::error::{Error, Result};
use crate::core::spectra::builtin;
use crate::core::spectra::csv_curves::load_csv_path;
use crate::core::spectra::curve_set::{CurveSet, Curves};
use crate::core::spectra::grid::WavelengthGrid;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Which basis functions to use, as chosen by name.
#[derive(Debug, Clone, PartialEq)]
pub enum BasisSpec {
    /// Base_c = the response curve of channel c (the paper's default).
    Response,
    /// CRT phosphor emission spectra (3 channels).
    Phosphors,
    /// Constant, sine, cosine, … (Glassner 1989).
    Glassner,
    /// One Gaussian per channel: (centre nm, standard deviation nm).
    Gaussians(Vec<(f64, f64)>),
    /// The response curves through the least-slope kernel of this length (nm).
    LeastSlope(f64),
    /// Curves from a CSV file, one per channel.
    Csv(PathBuf),
    /// Curves given as data (the Python package's arrays), one per channel, resampled onto the
    /// grid as a file's are. Never read from a name: [`BasisSpec::spec`] gives the set's name.
    Given(CurveSet),
}

/// The built-in basis names, with a one-line description each.
pub const BASES: &[(&str, &str)] = &[
    (
        "response",
        "the response curves themselves (the paper's default)",
    ),
    (
        "phosphors",
        "CRT phosphor emission spectra, Brainard 1997 (ref. [1])",
    ),
    (
        "glassner",
        "constant, sine, cosine over the grid's range (ref. [2], Glassner 1989)",
    ),
    (
        "gaussian:C/W,…",
        "one Gaussian per channel, centre C nm and standard deviation W nm",
    ),
    (
        "least-slope:L",
        "the response curves through the least-slope kernel of length L nm (smooth spectra)",
    ),
    ("FILE.csv", "one column per channel from a CSV file"),
];

impl BasisSpec {
    /// Reads a basis from its name: a built-in name, `gaussian:C/W,…`, or a path to a `.csv` file.
    pub fn parse(spec: &str) -> Result<Self> {
        let spec = spec.trim();
        match spec {
            "response" => return Ok(Self::Response),
            "phosphors" => return Ok(Self::Phosphors),
            "glassner" => return Ok(Self::Glassner),
            _ => {}
        }
        if let Some(args) = spec.strip_prefix("gaussian:") {
            return Self::parse_gaussians(spec, args);
        }
        if let Some(arg) = spec.strip_prefix("least-slope:") {
            return match arg.trim().parse::<f64>() {
                Ok(l) if l.is_finite() && l > 0.0 => Ok(Self::LeastSlope(l)),
                _ => Err(Error::BadArgument(format!(
                    "bad basis `{spec}`: the kernel length must be a finite number of nm > 0"
                ))),
            };
        }
        if spec.to_ascii_lowercase().ends_with(".csv") {
            return Ok(Self::Csv(PathBuf::from(spec)));
        }
        Err(Error::UnknownName {
            kind: "basis",
            name: spec.to_string(),
            valid: BASES.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
        })
    }

    fn parse_gaussians(spec: &str, args: &str) -> Result<Self> {
        let bad = |why: String| Error::BadArgument(format!("bad basis `{spec}`: {why}"));
        let mut bumps = Vec::new();
        for part in args.split(',') {
            let (c, w) = part
                .split_once('/')
                .ok_or_else(|| bad(format!("`{part}` is not CENTRE/WIDTH")))?;
            let parse = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
            let (Some(c), Some(w)) = (parse(c), parse(w)) else {
                return Err(bad(format!("`{part}` is not two finite numbers")));
            };
            if w <= 0.0 {
                return Err(bad(format!("width {w} nm must be > 0")));
            }
            bumps.push((c, w));
        }
        Ok(Self::Gaussians(bumps))
    }

    /// The spelling [`BasisSpec::parse`] reads back.
    pub fn spec(&self) -> String {
        match self {
            Self::Response => "response".into(),
            Self::Phosphors => "phosphors".into(),
            Self::Glassner => "glassner".into(),
            Self::Gaussians(b) => format!(
                "gaussian:{}",
                b.iter()
                    .map(|(c, w)| format!("{c}/{w}"))
                    .collect::<Vec<_>>()
                    .join(",")
            ),
            Self::LeastSlope(l) => format!("least-slope:{l}"),
            Self::Csv(p) => p.display().to_string(),
            Self::Given(set) => set.name.clone(),
        }
    }

    /// The basis functions on the grid of `response`, one per response channel.
    ///
    /// `response` is the effective response (illuminant-weighted in reflectance mode), so that
    /// Base_c = the response curve of channel c is the curve the solver integrates against.
    /// Errors when the basis has a different channel count.
    pub fn build(&self, response: &Curves) -> Result<Curves> {
        let grid = response.grid;
        let n = response.len();
        let curves = match self {
            Self::Response => Curves {
                name: "response".into(),
                ..response.clone()
            },
            Self::Phosphors => {
                let mut c = builtin::phosphors().on_grid(&grid);
                c.name = "phosphors".into();
                c
            }
            Self::Glassner => {
                let (lo, hi) = (grid.start_nm(), grid.end_nm());
                let values = (0..n)
                    .map(|c| {
                        grid.wavelengths_nm()
                            .into_iter()
                            .map(|l| glassner_function(c, 2.0 * PI * (l - lo) / (hi - lo)))
                            .collect()
                    })
                    .collect();
                Curves {
                    name: "glassner".into(),
                    grid,
                    labels: (0..n).map(glassner_label).collect(),
                    values,
                    resampled: false,
                }
            }
            Self::Gaussians(bumps) => Curves {
                name: self.spec(),
                grid,
                labels: bumps.iter().map(|(c, w)| format!("{c}/{w} nm")).collect(),
                values: bumps
                    .iter()
                    .map(|&(centre, width)| gaussian(&grid, centre, width))
                    .collect(),
                resampled: false,
            },
            Self::LeastSlope(length) => Curves {
                name: self.spec(),
                labels: response.labels.iter().map(|l| format!("K·{l}")).collect(),
                values: least_slope_kernel(&grid, *length, &response.values)?,
                ..response.clone()
            },
            Self::Csv(path) => {
                crate::core::spectra::space::csv_file(&path.to_string_lossy(), "basis functions")?;
                load_csv_path(path)?.on_grid(&grid)
            }
            Self::Given(set) => set.on_grid(&grid),
        };
        if curves.len() != n {
            return Err(Error::Mismatch {
                what: format!(
                    "number of basis functions in `{}` (one per response channel)",
                    curves.name
                ),
                expected: n,
                found: curves.len(),
            });
        }
        Ok(curves)
    }
}

/// K·c for each curve c, K = (DᵀD + α·I)⁻¹ with α = (Δλ/L)² (module doc): the solution x of the
/// tridiagonal system (DᵀD + α·I)·x = c, whose diagonal is α + 1 at both ends and α + 2 inside and
/// whose off-diagonals are −1. The matrix is symmetric positive definite (α > 0), so the Thomas
/// algorithm (Gaussian elimination without pivoting) is stable; O(L) time and memory.
fn least_slope_kernel(
    grid: &WavelengthGrid,
    length_nm: f64,
    curves: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>> {
    let l = grid.len();
    let alpha = (grid.step_nm() / length_nm).powi(2);
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(Error::BadArgument(format!(
            "basis least-slope:{length_nm}: the kernel needs a length with (Δλ/L)² finite and > 0"
        )));
    }
    let diagonal = |i: usize| alpha + f64::from(u8::from(i > 0)) + f64::from(u8::from(i + 1 < l));
    // Forward elimination of the sub-diagonal (−1): c'ᵢ = −1 / (dᵢ + c'ᵢ₋₁), the pivots dᵢ + c'ᵢ₋₁ > 0.
    let mut upper = vec![0.0; l];
    let mut pivot = vec![0.0; l];
    for i in 0..l {
        pivot[i] = diagonal(i) + if i > 0 { upper[i - 1] } else { 0.0 };
        upper[i] = -1.0 / pivot[i];
    }
    Ok(curves
        .iter()
        .map(|c| {
            let mut x = vec![0.0; l];
            for i in 0..l {
                let carried = if i > 0 { x[i - 1] } else { 0.0 };
                x[i] = (c[i] + carried) / pivot[i];
            }
            for i in (0..l.saturating_sub(1)).rev() {
                x[i] -= upper[i] * x[i + 1];
            }
            x
        })
        .collect())
}

/// The biorthogonal dual of `basis` against `response` (module doc): Base′_c = Σⱼ Base_j·(M⁻¹)ⱼc
/// with Mᵢⱼ = ∫Base_j·cᵢ dλ, so that ∫Base′_j·cᵢ dλ = δᵢⱼ. Errors when M is singular (a
/// degenerate basis, which [`crate::core::solve::System::new`] would refuse anyway).
pub fn dual_basis(response: &Curves, basis: &Curves) -> Result<Curves> {
    let grid = &response.grid;
    let n = response.len();
    if basis.len() != n || basis.grid != *grid {
        return Err(Error::Mismatch {
            what: "basis functions for the dual basis (one per response channel)".into(),
            expected: n,
            found: basis.len(),
        });
    }
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        grid.integrate(&basis.values[j], &response.values[i])
    });
    let condition = {
        let sv = m.singular_values();
        sv.max() / sv.min()
    };
    let inverse = m
        .try_inverse()
        .filter(|_| condition.is_finite() && condition < 1e12)
        .ok_or(Error::SingularBasis { condition })?;
    let values = (0..n)
        .map(|c| {
            (0..grid.len())
                .map(|l| (0..n).map(|j| basis.values[j][l] * inverse[(j, c)]).sum())
                .collect()
        })
        .collect();
    Ok(Curves {
        name: format!("dual of {}", basis.name),
        grid: *grid,
        labels: basis.labels.iter().map(|l| format!("{l}′")).collect(),
        values,
        resampled: basis.resampled,
    })
}

/// exp(−(λ − centre)²/(2σ²)) at every grid wavelength: a Gaussian bump of peak 1.
pub fn gaussian(grid: &WavelengthGrid, centre_nm: f64, sigma_nm: f64) -> Vec<f64> {
    grid.wavelengths_nm()
        .into_iter()
        .map(|l| (-(l - centre_nm).powi(2) / (2.0 * sigma_nm * sigma_nm)).exp())
        .collect()
}

/// Glassner's c-th function of x ∈ [0, 2π]: 1, sin x, cos x, sin 2x, cos 2x, …
fn glassner_function(c: usize, x: f64) -> f64 {
    if c == 0 {
        return 1.0;
    }
    let harmonic = c.div_ceil(2) as f64;
    if c % 2 == 1 {
        (harmonic * x).sin()
    } else {
        (harmonic * x).cos()
    }
}

fn glassner_label(c: usize) -> String {
    match c {
        0 => "constant".into(),
        c if c % 2 == 1 => format!("sin {}x", c.div_ceil(2)),
        c => format!("cos {}x", c / 2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_round_trip() {
        for s in [
            "response",
            "phosphors",
            "glassner",
            "gaussian:600/30,550/30,450/20",
            "least-slope:500",
        ] {
            assert_eq!(BasisSpec::parse(s).unwrap().spec(), s);
        }
    }

    #[test]
    fn bad_specs_are_refused() {
        let e = BasisSpec::parse("wavelets").unwrap_err().to_string();
        assert!(e.contains("wavelets") && e.contains("glassner"), "{e}");
        assert!(BasisSpec::parse("gaussian:600").is_err());
        assert!(BasisSpec::parse("gaussian:600/0").is_err());
        assert!(BasisSpec::parse("gaussian:600/x").is_err());
        assert!(BasisSpec::parse("least-slope:0").is_err());
        assert!(BasisSpec::parse("least-slope:nan").is_err());
    }

    #[test]
    fn the_least_slope_kernel_inverts_its_operator() {
        // (DᵀD + αI)·(K·c) = c: apply the operator to the basis and get the curve back.
        let grid = WavelengthGrid::default();
        let c: Vec<f64> = (0..grid.len())
            .map(|i| ((i as f64) * 0.2).sin() + 1.0)
            .collect();
        let k = least_slope_kernel(&grid, 500.0, std::slice::from_ref(&c))
            .unwrap()
            .remove(0);
        let alpha = (5.0f64 / 500.0).powi(2);
        let l = grid.len();
        for i in 0..l {
            let left = if i > 0 { k[i] - k[i - 1] } else { 0.0 };
            let right = if i + 1 < l { k[i] - k[i + 1] } else { 0.0 };
            assert!(
                (left + right + alpha * k[i] - c[i]).abs() < 1e-9,
                "sample {i}"
            );
        }
    }

    #[test]
    fn glassner_is_constant_sine_cosine() {
        assert_eq!(glassner_function(0, 1.3), 1.0);
        assert_eq!(glassner_function(1, 1.3), 1.3f64.sin());
        assert_eq!(glassner_function(2, 1.3), 1.3f64.cos());
        assert_eq!(glassner_function(3, 1.3), 2.6f64.sin());
    }
}
