//! Glassner 1989: the spectrum as a combination of a constant, a sine and a cosine over the
//! visible range, with the weights from a 3×3 linear system (the paper's ref. \[2\]).
//!
//! A. S. Glassner, "How to derive a spectrum from an RGB triplet", IEEE Computer Graphics and
//! Applications 9(4):95–99, 1989. doi:10.1109/38.31468
//!
//! ρ(λ) = w₀ + w₁·sin x + w₂·cos x, x = 2π(λ − 380 nm)/(780 nm − 380 nm), w = (A·B)⁻¹·t.
//!
//! Assumes: nothing about the range. The colour is matched exactly; saturated colours make the
//! sinusoids swing below 0 (its failure mode), and the spectrum is never narrow.

use super::linear::LinearCombination;
use super::Frame;
use crate::core::error::Result;
use crate::core::spectra::basis::BasisSpec;

/// Glassner's basis in `frame`.
pub fn prepare(frame: &Frame) -> Result<LinearCombination> {
    let b = BasisSpec::Glassner.build(&frame.space.effective)?;
    let basis = [
        b.values[0].clone(),
        b.values[1].clone(),
        b.values[2].clone(),
    ];
    LinearCombination::new(frame, vec![0.0; frame.samples()], basis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::methods::Recover;
    use crate::core::spectra::space::Target;

    #[test]
    fn grey_is_flat_colours_match_and_saturated_ones_go_negative() {
        let f = Frame::new().unwrap();
        let m = prepare(&f).unwrap();
        // A neutral target: the constant alone reproduces it to the white's rounding.
        let white = f.target_of(&vec![0.5; f.samples()]);
        let r = m.recover(&white).unwrap();
        for v in &r.values {
            assert!((v - 0.5).abs() < 1e-9, "{v}");
        }
        let t = Target(vec![0.3, 0.2, 0.6]);
        let got = f.achieved_by(&m.recover(&t).unwrap().values);
        for c in 0..3 {
            assert!((got.0[c] - t.0[c]).abs() < 1e-12);
        }
        let r = m.recover(&Target(vec![0.05, 0.6, 0.05])).unwrap();
        assert!(
            r.values.iter().any(|v| *v < 0.0),
            "a saturated green swings below 0"
        );
    }
}
