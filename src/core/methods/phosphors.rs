//! The paper's ref. \[1\]: the spectrum as a linear combination of the emission spectra of three
//! CRT phosphors, with the weights from a 3×3 linear system (module [`super::linear`]).
//!
//! The paper cites it without a bibliography in our copy, so the module is named after what it does;
//! the phosphor spectra are the typical CRT phosphors tabulated by Brainard (1997), shipped in
//! `assets/curves/` (provenance in `assets/README.md`).
//!
//! Assumes: nothing about the result's range. The colour is matched exactly for every target, and
//! the spectrum goes negative wherever the target is outside the phosphors' gamut (its failure mode:
//! e.g. a saturated cyan). In the D65 frame the mix is read as a reflectance: its shape is that of
//! the phosphors' emission, not of any surface.

use super::linear::LinearCombination;
use super::Frame;
use crate::core::error::Result;
use crate::core::spectra::builtin;

/// The phosphor combination in `frame`.
pub fn prepare(frame: &Frame) -> Result<LinearCombination> {
    let p = builtin::phosphors().on_grid(frame.grid());
    let basis = [
        p.values[0].clone(),
        p.values[1].clone(),
        p.values[2].clone(),
    ];
    LinearCombination::new(frame, vec![0.0; frame.samples()], basis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::methods::Recover;
    use crate::core::spectra::space::Target;

    #[test]
    fn matches_every_colour_and_goes_negative_outside_the_phosphor_gamut() {
        let f = Frame::new().unwrap();
        let m = prepare(&f).unwrap();
        for t in [
            [0.2, 0.3, 0.4],
            [1.0, 1.0, 1.0],
            [0.0, 0.0, 0.0],
            [0.9, 0.05, 0.1],
        ] {
            let r = m.recover(&Target(t.to_vec())).unwrap();
            let got = f.target_of(&r.values);
            for c in 0..3 {
                assert!((got.0[c] - t[c]).abs() < 1e-12, "{t:?} → {got:?}");
            }
        }
        // A saturated cyan far outside the phosphors' triangle needs a negative red phosphor.
        let r = m.recover(&Target(vec![-0.5, 0.5, 0.5])).unwrap();
        assert!(r.values.iter().any(|v| *v < 0.0));
    }
}
