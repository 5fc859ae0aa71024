//! Mallett & Yuksel 2019: every sRGB colour as the same linear combination of three fixed basis
//! reflectances, ρ = r·B_r + g·B_g + b·B_b with (r, g, b) the linear-sRGB weights.
//!
//! I. Mallett and C. Yuksel, "Spectral Primary Decomposition for Rendering with sRGB Reflectance",
//! Eurographics Symposium on Rendering (DL-only track), 2019. doi:10.2312/sr.20191216
//!
//! The bases were optimised by the authors to be smooth, to lie in [0, 1] and to sum to 1, so that
//! white is ρ ≡ 1 and any pixel in the sRGB cube gives a reflectance in [0, 1].
//!
//! Assumes: D65, linear sRGB, the authors' 380–780 nm 5 nm tabulation (`assets/curves/`).
//! The colour is exact only to the accuracy of the authors' fit under our CIE data (measured in the
//! tests). Failure mode: a colour outside the sRGB cube (a negative weight or one above 1) gives a
//! reflectance below 0 or above 1.

use super::linear::check_target;
use super::{Frame, Recover, Recovery};
use crate::core::error::Result;
use crate::core::spectra::builtin;
use crate::core::spectra::space::Target;

/// The three basis reflectances on the frame's grid and the frame (for the pixel → weight map).
#[derive(Debug, Clone)]
pub struct Mallett2019 {
    /// B_r, B_g, B_b.
    pub basis: [Vec<f64>; 3],
    frame: Frame,
}

impl Mallett2019 {
    /// The basis resampled onto `frame`'s grid.
    pub fn new(frame: &Frame) -> Result<Self> {
        let b = builtin::mallett2019_basis().on_grid(frame.grid());
        Ok(Self {
            basis: [
                b.values[0].clone(),
                b.values[1].clone(),
                b.values[2].clone(),
            ],
            frame: frame.clone(),
        })
    }
}

impl Recover for Mallett2019 {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        let w = self.frame.space.linear_srgb_of(&target.0).0;
        let values = (0..self.basis[0].len())
            .map(|i| (0..3).map(|k| w[k] * self.basis[k][i]).sum())
            .collect();
        Ok(Recovery::direct(values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectra::srgb::LinearSrgb;

    #[test]
    fn the_basis_sums_to_one_and_lies_in_the_unit_interval() {
        let m = Mallett2019::new(&Frame::new().unwrap()).unwrap();
        for i in 0..m.basis[0].len() {
            let sum: f64 = (0..3).map(|k| m.basis[k][i]).sum();
            // The published table is rounded: the sums are 1 to about 1e-6.
            assert!((sum - 1.0).abs() < 1e-5, "sample {i}: {sum}");
            assert!((0..3).all(|k| (0.0..=1.0).contains(&m.basis[k][i])));
        }
    }

    #[test]
    fn srgb_cube_round_trips_within_its_stated_error_and_stays_bounded() {
        let f = Frame::new().unwrap();
        let m = Mallett2019::new(&f).unwrap();
        let steps = [0.0, 0.25, 0.5, 0.75, 1.0];
        let mut worst: f64 = 0.0;
        for r in steps {
            for g in steps {
                for b in steps {
                    let t = f.target_of_srgb(LinearSrgb([r, g, b]));
                    let rho = m.recover(&t).unwrap().values;
                    assert!(
                        rho.iter().all(|v| (-1e-9..=1.0 + 1e-5).contains(v)),
                        "{r} {g} {b}"
                    );
                    worst = worst.max(f.delta_e(&t, &rho));
                }
            }
        }
        // The authors' fit, read with our CIE 1931 / D65 data, is close but not exact.
        assert!(worst < 0.02, "worst ΔE00 {worst}");
        assert!(
            worst > 1e-6,
            "an exact fit would mean the data were refitted: {worst}"
        );
    }

    #[test]
    fn colours_outside_the_cube_leave_the_unit_interval() {
        let f = Frame::new().unwrap();
        let m = Mallett2019::new(&f).unwrap();
        let rho = m
            .recover(&f.target_of_srgb(LinearSrgb([-0.2, 0.6, 0.3])))
            .unwrap()
            .values;
        assert!(rho.iter().any(|v| *v < 0.0));
        let rho = m
            .recover(&f.target_of_srgb(LinearSrgb([1.5, 1.2, 1.1])))
            .unwrap()
            .values;
        assert!(rho.iter().any(|v| *v > 1.0));
    }
}
