//! Settling a step's "go on" from ‖r‖² alone, without its square root.
//!
//! After every step the run compares ‖r‖ = fl(√s), s = Σ rⱼ², with the tolerance τ (converged
//! when ‖r‖ ≤ τ) and with the divergence limit D (diverged when ‖r‖ > D). Most steps are far from
//! both, and the square root is a long wait on the step's sums. So the run first asks whether s
//! lies surely between the two: s > τ²·(1 + δ) and s < D²·(1 − δ), with δ = 2⁻⁴⁹ and both
//! products rounded. Then ‖r‖ > τ and ‖r‖ < D, whatever the roundings, and the step goes on exactly
//! as the comparisons of ‖r‖ would have said; anywhere else (near either bound, a non-finite s,
//! a sweep's end) the run takes the square root and compares as always.
//!
//! Why the margin suffices, with u = 2⁻⁵³ the unit roundoff (each rounding to nearest is within a
//! factor 1 ± u, and √ is correctly rounded):
//!
//! - s > fl(fl(τ²)·(1 + δ)) ≥ τ²(1 − u)²(1 + δ), so fl(√s) ≥ √s·(1 − u) > τ(1 − u)³·√(1 + δ)
//!   > τ(1 − 3u)(1 + δ/2 − δ²/8) > τ, as δ/2 = 2⁻⁵⁰ is 8u.
//! - s < fl(fl(D²)·(1 − δ)) ≤ D²(1 + u)²(1 − δ), so fl(√s) ≤ √s·(1 + u) < D(1 + u)²·√(1 − δ)
//!   < D(1 + 2u + u²)(1 − δ/2) < D.
//!
//! Both need τ² and D² to be normal numbers (no underflow, no overflow); where either is not, the
//! band is empty and every step takes the square root.

/// The open interval of ‖r‖² that surely lies above the tolerance and below the divergence limit
/// (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NormBand {
    /// s must exceed this: τ²·(1 + δ), or +∞ (never) when τ² is not normal.
    above: f64,
    /// s must be under this: D²·(1 − δ), or −∞ (never) when D² is not normal.
    below: f64,
}

/// δ, the band's relative margin (module doc).
const MARGIN: f64 = 1.0 / (1u64 << 49) as f64;

impl NormBand {
    /// The band for the tolerance τ = `threshold` and the divergence limit D = `limit`.
    pub(crate) fn new(threshold: f64, limit: f64) -> Self {
        let (t2, d2) = (threshold * threshold, limit * limit);
        NormBand {
            above: if t2.is_normal() {
                t2 * (1.0 + MARGIN)
            } else {
                f64::INFINITY
            },
            below: if d2.is_normal() {
                d2 * (1.0 - MARGIN)
            } else {
                f64::NEG_INFINITY
            },
        }
    }

    /// An empty band: nothing is settled without the square root.
    pub(crate) fn empty() -> Self {
        NormBand {
            above: f64::INFINITY,
            below: f64::NEG_INFINITY,
        }
    }

    /// True when `squares` = Σ rⱼ² surely has τ < fl(√squares) < D (false for NaN and ∞).
    #[inline]
    pub(crate) fn settles(&self, squares: f64) -> bool {
        squares > self.above && squares < self.below
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ‖r‖ from its squares, as the run computes it.
    fn norm_of(squares: f64) -> f64 {
        squares.sqrt()
    }

    /// `count` floats on each side of `x`, one unit in the last place apart, and x itself.
    fn ulps_around(x: f64, count: u64) -> impl Iterator<Item = f64> {
        let bits = x.to_bits();
        (bits - count..=bits + count).map(f64::from_bits)
    }

    #[test]
    fn what_the_band_settles_the_square_root_confirms() {
        // Tolerances and limits over many magnitudes, each squared and stepped a few thousand
        // ulps both ways across its own square: the band never says "between" where the square
        // root would say converged or diverged.
        let mut settled = 0;
        for e in -60..60 {
            for m in [1.0, 1.1, 1.5, 1.9999999999, 3.0f64.sqrt()] {
                let bound = m * 2f64.powi(e);
                let band = NormBand::new(bound, bound * 1e6);
                for s in ulps_around(bound * bound, 3000) {
                    if band.settles(s) {
                        settled += 1;
                        assert!(norm_of(s) > bound, "τ = {bound:e}, s = {s:e}");
                    }
                }
                let limit = bound * 1e6;
                for s in ulps_around(limit * limit, 3000) {
                    if band.settles(s) {
                        settled += 1;
                        assert!(norm_of(s) <= limit, "D = {limit:e}, s = {s:e}");
                    }
                }
            }
        }
        // And it does settle, well away from the bounds (here within a few thousand ulps).
        assert!(settled > 1_000_000, "{settled}");
        let band = NormBand::new(1e-6, 1e3);
        assert!(band.settles(1e-6) && band.settles(1.0) && band.settles(9.9e5));
        assert!(!band.settles(1e-12) && !band.settles(1e6) && !band.settles(f64::NAN));
        assert!(!band.settles(f64::INFINITY));
    }

    #[test]
    fn a_bound_whose_square_is_not_normal_settles_nothing() {
        for (threshold, limit) in [
            (0.0, 1.0),
            (1e-170, 1.0),
            (1e-3, 1e160),
            (1e-3, f64::INFINITY),
        ] {
            let band = NormBand::new(threshold, limit);
            for s in [1e-300, 1e-6, 1.0, 1e100, 1e300] {
                assert!(!band.settles(s), "{threshold:e} {limit:e} {s:e}");
            }
        }
        assert!(!NormBand::empty().settles(1.0));
    }
}
