//! Smits 1999: seven smooth basis reflectances — white, cyan, magenta, yellow, red, green, blue —
//! each the smoothest spectrum in [0, 1] with its colour, and a rule that builds any colour from
//! the white and at most two of the others with non-negative weights (the paper's ref. \[3\]).
//!
//! B. Smits, "An RGB-to-Spectrum Conversion for Reflectances", Journal of Graphics Tools
//! 4(4):11–22, 1999. doi:10.1080/10867651.1999.10487511
//!
//! The seven spectra are recomputed here by Smits' own construction rather than copied from his
//! 10-bin table: for each basis colour c,
//!
//!   minimise Σᵢ (ρᵢ₊₁ − ρᵢ)²   subject to   A·ρ = c,   0 ≤ ρᵢ ≤ 1,
//!
//! a quadratic programme solved by the clarabel interior-point solver on the frame's grid. So the
//! basis matches our CIE data and D65 exactly, and the method reproduces every colour it can build.
//!
//! The rule, for the smallest component first (here r ≤ g ≤ b):
//!   ρ = r·white + (g − r)·cyan + (b − g)·blue,
//! and likewise for the other orders. The weights sum to max(r, g, b), so any pixel of the sRGB
//! cube gives 0 ≤ ρ ≤ 1. Assumes: reflectance under D65, linear sRGB. Failure mode: a colour
//! outside the cube (a component < 0 or > 1) takes a negative weight or a sum above 1, and the
//! spectrum leaves [0, 1] — "some colours cannot be built", as the paper says of ref. \[3\].

use super::linear::check_target;
use super::{Frame, Recover, Recovery};
use crate::core::error::{Error, Result};
use crate::core::spectra::space::Target;
use crate::core::spectra::srgb::LinearSrgb;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

/// The seven basis colours in linear sRGB, in the order of [`Smits1999::basis`].
pub const BASIS_COLOURS: [(&str, [f64; 3]); 7] = [
    ("white", [1.0, 1.0, 1.0]),
    ("cyan", [0.0, 1.0, 1.0]),
    ("magenta", [1.0, 0.0, 1.0]),
    ("yellow", [1.0, 1.0, 0.0]),
    ("red", [1.0, 0.0, 0.0]),
    ("green", [0.0, 1.0, 0.0]),
    ("blue", [0.0, 0.0, 1.0]),
];

/// The seven smoothest basis reflectances and the frame.
#[derive(Debug, Clone)]
pub struct Smits1999 {
    /// white, cyan, magenta, yellow, red, green, blue.
    pub basis: [Vec<f64>; 7],
    frame: Frame,
}

/// The smoothest ρ ∈ [0, 1]ᴸ with A·ρ = t (module doc), by clarabel.
pub fn smoothest_bounded(frame: &Frame, target: &Target) -> Result<Vec<f64>> {
    let a = frame.response_rows();
    let l = frame.samples();
    // ½ρᵀPρ with P = 2·DᵀD, D the first difference: upper triangle only, as clarabel takes it.
    let mut p = vec![vec![0.0; l]; l];
    for i in 0..l {
        let neighbours = usize::from(i > 0) + usize::from(i + 1 < l);
        p[i][i] = 2.0 * neighbours as f64;
        if i + 1 < l {
            p[i][i + 1] = -2.0;
        }
    }
    // Rows: A·ρ = t (zero cone), −ρ ≤ 0 and ρ ≤ 1 (non-negative cone).
    let mut g: Vec<Vec<f64>> = a.clone();
    let mut h: Vec<f64> = target.0.clone();
    for i in 0..l {
        let mut row = vec![0.0; l];
        row[i] = -1.0;
        g.push(row);
        h.push(0.0);
    }
    for i in 0..l {
        let mut row = vec![0.0; l];
        row[i] = 1.0;
        g.push(row);
        h.push(1.0);
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .max_iter(200)
        .build()
        .map_err(|e| Error::BadArgument(format!("smits1999: solver settings: {e:?}")))?;
    let cones = [ZeroConeT(a.len()), NonnegativeConeT(2 * l)];
    let q = vec![0.0; l];
    let mut solver = DefaultSolver::new(
        &CscMatrix::from(&p),
        &q,
        &CscMatrix::from(&g),
        &h,
        &cones,
        settings,
    )
    .map_err(|e| Error::BadArgument(format!("smits1999: {e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver
            .solution
            .x
            .iter()
            .map(|v| v.clamp(0.0, 1.0))
            .collect()),
        status => Err(Error::BadArgument(format!(
            "smits1999: no reflectance in [0, 1] has the colour {:?} ({status:?})",
            target.0
        ))),
    }
}

impl Smits1999 {
    /// The seven basis spectra for `frame` (seven small quadratic programmes).
    pub fn new(frame: &Frame) -> Result<Self> {
        let mut basis: [Vec<f64>; 7] = Default::default();
        for (b, (_, c)) in basis.iter_mut().zip(BASIS_COLOURS) {
            *b = smoothest_bounded(frame, &frame.target_of_srgb(LinearSrgb(c)))?;
        }
        Ok(Self {
            basis,
            frame: frame.clone(),
        })
    }

    /// Smits' weights of the seven spectra for a linear-sRGB colour (module doc).
    pub fn weights(rgb: [f64; 3]) -> [f64; 7] {
        let [r, g, b] = rgb;
        let mut w = [0.0; 7];
        let (white, cyan, magenta, yellow, red, green, blue) = (0, 1, 2, 3, 4, 5, 6);
        if r <= g && r <= b {
            w[white] = r;
            if g <= b {
                w[cyan] = g - r;
                w[blue] = b - g;
            } else {
                w[cyan] = b - r;
                w[green] = g - b;
            }
        } else if g <= r && g <= b {
            w[white] = g;
            if r <= b {
                w[magenta] = r - g;
                w[blue] = b - r;
            } else {
                w[magenta] = b - g;
                w[red] = r - b;
            }
        } else {
            w[white] = b;
            if r <= g {
                w[yellow] = r - b;
                w[green] = g - r;
            } else {
                w[yellow] = g - b;
                w[red] = r - g;
            }
        }
        w
    }
}

impl Recover for Smits1999 {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        let w = Self::weights(self.frame.space.linear_srgb_of(&target.0).0);
        let values = (0..self.frame.samples())
            .map(|i| (0..7).map(|k| w[k] * self.basis[k][i]).sum())
            .collect();
        Ok(Recovery::direct(values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_is_flat_and_every_basis_is_bounded_with_its_colour() {
        let f = Frame::new().unwrap();
        let s = Smits1999::new(&f).unwrap();
        // The smoothest reflectance of white is the constant 1 (zero slope, the right colour).
        for v in &s.basis[0] {
            assert!((v - 1.0).abs() < 1e-5, "{v}");
        }
        for (b, (name, c)) in s.basis.iter().zip(BASIS_COLOURS) {
            assert!(b.iter().all(|v| (0.0..=1.0).contains(v)), "{name}");
            let t = f.target_of_srgb(LinearSrgb(c));
            let got = f.target_of(b);
            assert!(
                t.distance(&crate::core::spectra::space::Achieved(got.0)) < 1e-6,
                "{name}"
            );
        }
    }

    #[test]
    fn the_srgb_cube_gives_bounded_spectra_of_the_right_colour() {
        let f = Frame::new().unwrap();
        let s = Smits1999::new(&f).unwrap();
        let steps = [0.0, 0.3, 0.6, 1.0];
        for r in steps {
            for g in steps {
                for b in steps {
                    let t = f.target_of_srgb(LinearSrgb([r, g, b]));
                    let rho = s.recover(&t).unwrap().values;
                    assert!(rho.iter().all(|v| (-1e-9..=1.0 + 1e-9).contains(v)));
                    assert!(f.delta_e(&t, &rho) < 1e-3, "{r} {g} {b}");
                    // The weights sum to the largest component.
                    let w: f64 = Smits1999::weights([r, g, b]).iter().sum();
                    assert!((w - r.max(g).max(b)).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn colours_outside_the_cube_cannot_be_built_in_range() {
        let f = Frame::new().unwrap();
        let s = Smits1999::new(&f).unwrap();
        let rho = s
            .recover(&f.target_of_srgb(LinearSrgb([-0.2, 0.5, 0.5])))
            .unwrap()
            .values;
        assert!(rho.iter().any(|v| *v < 0.0));
    }
}
