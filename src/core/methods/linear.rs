//! A spectrum as a fixed linear combination of three basis functions, with the weights from a 3×3
//! solve: the shape shared by the paper's refs. \[1\] and \[2\] and by Otsu et al.'s per-cluster step.
//!
//! With basis B (L×3) and the frame's response A (3×L), the colour of ρ = m + B·w is A·m + (A·B)·w,
//! so the exact weights for a target t are
//!
//!   w = (A·B)⁻¹ · (t − A·m),
//!
//! undefined when A·B is singular (the basis cannot make every colour). Nothing keeps ρ ≥ 0.

use super::{Frame, Recover, Recovery};
use crate::core::error::{Error, Result};
use crate::core::spectra::space::Target;
use nalgebra::{Matrix3, Vector3};

/// ρ = mean + Σₖ wₖ·basisₖ with w from the 3×3 solve (module doc).
#[derive(Debug, Clone)]
pub struct LinearCombination {
    /// The offset m (zeros for refs. \[1\], \[2\]).
    pub mean: Vec<f64>,
    /// The three basis functions on the frame's grid.
    pub basis: [Vec<f64>; 3],
    /// (A·B)⁻¹.
    inverse: Matrix3<f64>,
    /// A·m.
    mean_colour: Vector3<f64>,
}

impl LinearCombination {
    /// The combination of `basis` around `mean` in `frame`; errors when A·B is singular.
    pub fn new(frame: &Frame, mean: Vec<f64>, basis: [Vec<f64>; 3]) -> Result<Self> {
        let colours: Vec<Vec<f64>> = basis.iter().map(|b| frame.target_of(b).0).collect();
        let ab = Matrix3::from_fn(|r, k| colours[k][r]);
        let svd = ab.svd(false, false);
        let (max, min) = (svd.singular_values.max(), svd.singular_values.min());
        let condition = if min > 0.0 { max / min } else { f64::INFINITY };
        if !condition.is_finite() || condition > 1e12 {
            return Err(Error::SingularBasis { condition });
        }
        let inverse = ab.try_inverse().ok_or(Error::SingularBasis { condition })?;
        let m = frame.target_of(&mean).0;
        Ok(Self {
            mean_colour: Vector3::new(m[0], m[1], m[2]),
            mean,
            basis,
            inverse,
        })
    }

    /// ρ = B·w with no offset, for the first three curves of `basis` (refs. \[1\] and \[2\]).
    pub fn of_basis(
        frame: &Frame,
        basis: &crate::core::spectra::curve_set::Curves,
    ) -> Result<Self> {
        let b = |k: usize| basis.values.get(k).cloned().unwrap_or_default();
        Self::new(frame, vec![0.0; frame.samples()], [b(0), b(1), b(2)])
    }

    /// The weights w = (A·B)⁻¹ · (t − A·m).
    pub fn weights(&self, target: &Target) -> [f64; 3] {
        let t = Vector3::new(target.0[0], target.0[1], target.0[2]);
        let w = self.inverse * (t - self.mean_colour);
        [w[0], w[1], w[2]]
    }

    /// m + Σₖ wₖ·basisₖ.
    pub fn spectrum(&self, w: [f64; 3]) -> Vec<f64> {
        (0..self.mean.len())
            .map(|i| self.mean[i] + (0..3).map(|k| w[k] * self.basis[k][i]).sum::<f64>())
            .collect()
    }
}

/// Checks a frame target: three finite components.
pub fn check_target(target: &Target) -> Result<()> {
    target.validate()?;
    if target.0.len() != 3 {
        return Err(Error::Mismatch {
            what: "target components of the D65 / sRGB frame".into(),
            expected: 3,
            found: target.0.len(),
        });
    }
    Ok(())
}

impl Recover for LinearCombination {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        Ok(Recovery::direct(self.spectrum(self.weights(target))))
    }
}
