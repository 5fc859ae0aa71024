//! The fixed part of a reconstruction problem: response curves, basis and constraint, checked once.
//!
//! Solving many colours with the same settings (a region, an image, a batch file) shares one
//! [`System`]; only the target changes. Everything that can be wrong with the settings is found
//! here, before any solve starts, so the hot loop needs no checks.

use crate::core::error::{Error, Result};
use crate::core::solve::bvls::{bvls, distance_lower_bound};
use crate::core::solve::constraint::Chain;
use crate::core::solve::dual_newton::dual_newton_within;
use crate::core::spectra::curve_set::Curves;
use crate::core::spectra::grid::{integrate_rows, WavelengthGrid, MAX_FUSED_CHANNELS};
use crate::core::spectra::space::{Achieved, Target};
use nalgebra::DMatrix;

/// A basis function whose ⟨Base_c, c⟩ is below this fraction of ‖Base_c‖·‖c‖ counts as orthogonal.
const ORTHOGONAL_RELATIVE: f64 = 1e-12;
/// Two basis functions whose |cos angle| is within this of 1 count as collinear.
const COLLINEAR_GAP: f64 = 1e-12;
/// A coupling matrix ⟨c_i, Base_j⟩ with a condition number above this counts as singular.
const MAX_CONDITION: f64 = 1e12;

/// Response curves, basis functions and constraint chain, validated against each other.
#[derive(Debug, Clone)]
pub struct System {
    /// The curves the solver integrates against (the effective response of the mode).
    pub response: Curves,
    /// Base_c, one per channel.
    pub basis: Curves,
    /// Constrain(S), applied after every correction.
    pub constraint: Chain,
    /// Row-major N×L copy of `response.values`, for the hot loop.
    pub(crate) response_flat: Vec<f64>,
    /// Row-major N×L copy of `basis.values`.
    pub(crate) basis_flat: Vec<f64>,
    /// d_c = ∫ Base_c(λ)·c(λ) dλ, the denominator of the paper's k.
    pub(crate) denominators: Vec<f64>,
    /// A·Base_c, channel by channel: `coupling[c·N + j]` = ∫ c_j(λ)·Base_c(λ) dλ, the change of
    /// the achieved colour per unit k of an unconstrained step ([`crate::core::solve::step`]).
    pub(crate) coupling: Vec<f64>,
    /// The response rows interleaved block by block, for the fused step under a clamp
    /// ([`pack`]); empty for more channels than it takes.
    pub(crate) packed: Vec<f64>,
}

impl System {
    /// Checks and assembles a system (errors: sizes, non-finite samples, a basis function
    /// orthogonal to its channel or zero, two collinear basis functions, a singular coupling).
    pub fn new(response: &Curves, basis: &Curves, constraint: Chain) -> Result<Self> {
        let grid = response.grid;
        let n = response.len();
        if n == 0 {
            return Err(Error::BadArgument("the response set has no curves".into()));
        }
        response.check_shape(&grid, n, "response")?;
        if basis.grid != grid {
            return Err(Error::BadArgument(format!(
                "the basis `{}` is on a different wavelength grid from the response curves",
                basis.name
            )));
        }
        basis.check_shape(&grid, n, "basis")?;

        let norm = |v: &[f64]| grid.integrate(v, v).sqrt();
        let mut denominators = Vec::with_capacity(n);
        for c in 0..n {
            let (b, r) = (&basis.values[c], &response.values[c]);
            let d = grid.integrate(b, r);
            let scale = norm(b) * norm(r);
            if scale == 0.0 || d.abs() <= ORTHOGONAL_RELATIVE * scale {
                return Err(Error::DegenerateBasis {
                    channel: c,
                    label: basis.labels[c].clone(),
                    why: if norm(b) == 0.0 {
                        "zero, hence orthogonal"
                    } else {
                        "orthogonal"
                    },
                    integral: d,
                });
            }
            denominators.push(d);
        }
        for a in 0..n {
            for b in a + 1..n {
                let (u, v) = (&basis.values[a], &basis.values[b]);
                let cos = grid.integrate(u, v) / (norm(u) * norm(v));
                if cos.abs() >= 1.0 - COLLINEAR_GAP {
                    return Err(Error::CollinearBasis {
                        a,
                        b,
                        label_a: basis.labels[a].clone(),
                        label_b: basis.labels[b].clone(),
                    });
                }
            }
        }
        let coupling = DMatrix::from_fn(n, n, |i, j| {
            grid.integrate(&response.values[i], &basis.values[j])
        });
        let sv = coupling.singular_values();
        let condition = sv.max() / sv.min();
        if condition.is_nan() || condition > MAX_CONDITION {
            return Err(Error::SingularBasis { condition });
        }

        let coupling_by_basis = (0..n)
            .flat_map(|c| (0..n).map(move |j| (c, j)))
            .map(|(c, j)| coupling[(j, c)])
            .collect();
        Ok(Self {
            response: response.clone(),
            basis: basis.clone(),
            constraint,
            response_flat: response.values.concat(),
            basis_flat: basis.values.concat(),
            denominators,
            coupling: coupling_by_basis,
            packed: pack(&response.values),
        })
    }

    /// The colour of a spectrum, ∫ S·c_j dλ for each channel: [`Curves::response`], bit for bit,
    /// in one pass over S when there are few channels ([`integrate_rows`]).
    pub fn colour(&self, values: &[f64]) -> Vec<f64> {
        let n = self.channels();
        if n > MAX_FUSED_CHANNELS {
            return self.response.response(values);
        }
        let mut out = vec![0.0; n];
        integrate_rows(values, &self.response_flat, self.grid().step_nm(), &mut out);
        out
    }

    /// The response as the matrix A of A·S = colour: `A[c][i]` = c(λᵢ)·Δλ.
    pub fn response_matrix(&self) -> Vec<Vec<f64>> {
        self.response.matrix()
    }

    /// For a chain of bounds only (none, S ≥ 0, boxes): the reachable colour nearest `target`
    /// and the distance to it, by bounded least squares. `None` for other constraints, where
    /// reachability is not decided.
    pub fn reachability(&self, target: &Target) -> Option<Reachability> {
        let (lo, hi) = self.constraint.bounds()?;
        if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
            // No bound: every colour is reachable when the coupling is regular, which new() checked.
            return None;
        }
        let a = self.response_matrix();
        let r = bvls(&a, &target.0, lo, hi);
        Some(Reachability {
            distance_lower_bound: distance_lower_bound(&a, &target.0, &r.nearest, lo, hi),
            nearest: r.nearest,
            distance: r.distance,
            spectrum: r.x,
        })
    }

    /// For a chain of bounds only: the spectrum nearest `from` that gives `target` to within
    /// `threshold` inside the bounds, the least change
    ///
    /// ```text
    ///     min ½‖S − S₀‖²  subject to  A·S = t,  lo ≤ S ≤ hi          (S₀ = `from`)
    /// ```
    ///
    /// solved as the minimum-norm problem in D = S − S₀ (target t − A·S₀, bounds lo − S₀ and
    /// hi − S₀) by the dual Newton method. It is the cycle's fallback when it stalls on a
    /// reachable colour: the cycle's own spectrum (smooth under a smooth basis) moved as little
    /// as the colour needs, where bounded least squares would give a vertex of the metamer set
    /// (mostly 0s and 1s under a box). `None` for other constraints, for `from` outside the
    /// bounds, and when the method does not finish (its recomputed residual above `threshold`).
    pub fn least_change(&self, from: &[f64], target: &Target, threshold: f64) -> Option<Vec<f64>> {
        let (lo, hi) = self.constraint.bounds()?;
        if from.iter().any(|s| !(lo..=hi).contains(s)) {
            return None;
        }
        let achieved = self.colour(from);
        let t: Vec<f64> = target.0.iter().zip(&achieved).map(|(t, a)| t - a).collect();
        let lo_d: Vec<f64> = from.iter().map(|s| lo - s).collect();
        let hi_d: Vec<f64> = from.iter().map(|s| hi - s).collect();
        let a = self.response_matrix();
        let d = dual_newton_within(&a, &t, &lo_d, &hi_d, 0.5 * threshold, 100);
        let values: Vec<f64> = from
            .iter()
            .zip(&d.values)
            .map(|(s, d)| (s + d).clamp(lo, hi))
            .collect();
        let residual = target.distance(&Achieved(self.colour(&values)));
        (residual <= threshold).then_some(values)
    }

    /// The wavelength grid.
    pub fn grid(&self) -> &WavelengthGrid {
        &self.response.grid
    }

    /// The number of channels N.
    pub fn channels(&self) -> usize {
        self.denominators.len()
    }

    /// The number of wavelength samples L.
    pub fn samples(&self) -> usize {
        self.response.grid.len()
    }
}

/// The samples of one block of [`System::packed`]: one AVX2 register of the fused step's lanes.
pub(crate) const BLOCK: usize = 4;

/// [`System::packed`]: the response rows interleaved in blocks of [`BLOCK`] samples, so that a
/// step reads them as one stream, front to back, with no index to check:
///
/// ```text
///     [ r₀[0..4] r₁[0..4] … r_{N−1}[0..4] | r₀[4..8] r₁[4..8] … | … ]
/// ```
///
/// The samples past the last whole block (L mod 4 of them) are read from the flat rows instead.
/// Empty when there are more channels than the fused step takes.
fn pack(rows: &[Vec<f64>]) -> Vec<f64> {
    let n = rows.len();
    if n > MAX_FUSED_CHANNELS {
        return Vec::new();
    }
    let l = rows.first().map_or(0, Vec::len);
    let mut packed = Vec::with_capacity(n * l);
    for at in (0..l - l % BLOCK).step_by(BLOCK) {
        for row in rows {
            packed.extend_from_slice(&row[at..at + BLOCK]);
        }
    }
    packed
}

/// The reachable colour nearest to a target, for bound constraints (by [`crate::core::solve::bvls`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Reachability {
    /// The nearest colour the constraint allows.
    pub nearest: Vec<f64>,
    /// ‖target − nearest‖: 0 (to rounding) when the target is reachable.
    pub distance: f64,
    /// A proven lower bound on the distance (a separating-plane certificate,
    /// [`crate::core::solve::bvls::distance_lower_bound`]); a target is `infeasible` only when this
    /// exceeds the tolerance.
    pub distance_lower_bound: f64,
    /// A spectrum within the constraint that gives `nearest`.
    pub spectrum: Vec<f64>,
}

impl Reachability {
    /// True when the target is proven out of reach at tolerance τ: the separating-plane bound
    /// exceeds τ. The search's own distance is not proof (a search that stopped early overstates
    /// it), so a target is `infeasible` only on this.
    pub fn proves_unreachable(&self, threshold: f64) -> bool {
        self.distance_lower_bound > threshold
    }
}

#[cfg(test)]
mod tests {
    use super::Reachability;

    fn reach(distance: f64, distance_lower_bound: f64) -> Reachability {
        Reachability {
            nearest: vec![0.0; 3],
            distance,
            distance_lower_bound,
            spectrum: vec![0.0; 4],
        }
    }

    #[test]
    fn only_the_proven_bound_makes_a_target_unreachable() {
        let tau = 1e-3;
        // The search says far, the proof says nothing: not infeasible.
        assert!(!reach(1.0, 0.0).proves_unreachable(tau));
        assert!(
            !reach(1.0, tau).proves_unreachable(tau),
            "a bound of exactly τ is still a match"
        );
        assert!(reach(1.0, f64::from_bits(tau.to_bits() + 1)).proves_unreachable(tau));
        // The proof decides even where the search's distance is small.
        assert!(reach(0.0, 2.0 * tau).proves_unreachable(tau));
    }
}
