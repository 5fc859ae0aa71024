//! The metamer envelope: for one colour, the lowest and the highest value each wavelength can take
//! over *all* spectra that give that colour under the chosen constraints.
//!
//! A reconstruction is one point of the metamer set
//!
//! ```text
//!     M(t) = { S ∈ ℝᴸ : A·S = t,  lᵢ ≤ Sᵢ ≤ uᵢ,  |Sᵢ₊₁ − Sᵢ| ≤ D }
//! ```
//!
//! with A the N×L response matrix (`A[c][i] = c(λᵢ)·Δλ`, the effective curves of the mode) and the
//! constraint chain written as linear inequalities ([`LinearRegion`]: S ≥ 0, boxes and bands give
//! per-sample bounds, a slope limit gives D). M(t) is a convex polytope, so the extremes of any
//! linear reading of S over it are linear programmes. For each wavelength λᵢ, with wᵢ the weights
//! of the reading,
//!
//! ```text
//!     lowerᵢ = min { wᵢ·S : S ∈ M(t) },      upperᵢ = max { wᵢ·S : S ∈ M(t) }.
//! ```
//!
//! By default wᵢ = eᵢ, the sample itself. With a window of W nm, wᵢ averages the samples within
//! W/2 of λᵢ (wᵢⱼ = 1/nᵢ for |λⱼ − λᵢ| ≤ W/2, nᵢ of them; clipped at the grid's ends): the bounds
//! of the window's mean. Under a box alone the per-sample bounds are the box itself almost
//! everywhere (a narrow spike can carry any single sample to 0 or 1 at little cost in colour), and
//! only the window means say something; [`Envelope::at_region_limits`] counts such samples.
//!
//! The 2L programmes share everything but the objective, so each worker thread sets up one
//! clarabel interior-point solver and only replaces q = ±wᵢ between solves (clarabel's
//! `update_q`, which keeps the factorisation's structure and the equilibration). The answer is
//! exact to the solver's tolerances ([`TOLERANCE`]); tests check it against an independent simplex
//! solver. An empty M(t) is reported as [`EnvelopeStatus::Infeasible`] with no bounds at all; a
//! side that is unbounded (no constraint above, say, in emission mode where all curves vanish) is
//! `None` at that wavelength and the status is [`EnvelopeStatus::Unbounded`].

use crate::core::error::{Error, Result};
use crate::core::solve::constraint::LinearRegion;
use crate::core::solve::control::Control;
use crate::core::solve::system::System;
use crate::core::spectra::space::Target;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus, SupportedConeT, ZeroConeT,
};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The interior-point solver's gap and feasibility tolerances.
pub const TOLERANCE: f64 = 1e-12;

/// How the metamer set turned out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvelopeStatus {
    /// Every bound is finite.
    Solved,
    /// The set is not empty but some bound is infinite (`None` in the bounds).
    Unbounded,
    /// No spectrum meets the constraints and the colour together: there are no bounds.
    Infeasible,
}

/// The bounds of the metamer set of one colour, wavelength by wavelength.
#[derive(Debug, Clone)]
pub struct Envelope {
    /// λᵢ, the grid (the window centres when a window is set).
    pub wavelengths_nm: Vec<f64>,
    /// The window width W in nm, if the bounds are of window means.
    pub window_nm: Option<f64>,
    /// Solved, unbounded or infeasible.
    pub status: EnvelopeStatus,
    /// lowerᵢ (`None`: −∞). Empty when infeasible.
    pub lower: Vec<Option<f64>>,
    /// upperᵢ (`None`: +∞). Empty when infeasible.
    pub upper: Vec<Option<f64>>,
    /// The spectrum attaining lowerᵢ, one per wavelength (empty when infeasible).
    pub lowest: Vec<Option<Vec<f64>>>,
    /// The spectrum attaining upperᵢ.
    pub highest: Vec<Option<Vec<f64>>>,
    /// The constraints as the linear region the programmes used.
    pub region: LinearRegion,
    /// How many programmes did not reach [`TOLERANCE`]: clarabel's `AlmostSolved` (within its
    /// looser reduced tolerances), or solved only by the 1e-10 fallback after the tight
    /// settings stalled. A few of the 162 for many colours, since 1e-12 is near the limit of
    /// double precision; their bounds matched the simplex to 1e-6 of the box span in every test
    /// but a near-black colour's (2e-6).
    pub reduced_accuracy: usize,
    /// Wall-clock time of the whole computation.
    pub elapsed: Duration,
}

impl Envelope {
    /// How many wavelengths have bounds equal (to 1e-6 of the region's span) to the region's own
    /// per-sample limits: there the colour says nothing the constraint did not already say.
    pub fn at_region_limits(&self) -> usize {
        (0..self.lower.len())
            .filter(|&i| {
                let (lo, hi) = (self.region.lower[i], self.region.upper[i]);
                let tol = 1e-6 * (hi - lo).abs().max(1.0);
                let same = |b: Option<f64>, r: f64| match b {
                    Some(b) => r.is_finite() && (b - r).abs() <= tol,
                    None => !r.is_finite(),
                };
                same(self.lower[i], lo) && same(self.upper[i], hi)
            })
            .count()
    }

    /// The index of the wavelength with the widest finite band (upper − lower).
    pub fn widest(&self) -> Option<usize> {
        (0..self.lower.len())
            .filter_map(|i| Some((i, self.upper[i]? - self.lower[i]?)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }
}

/// The weights wᵢ of the reading at each wavelength (module doc): eᵢ, or the mean over the window.
fn readings(system: &System, window_nm: Option<f64>) -> Result<Vec<Vec<f64>>> {
    let grid = system.grid();
    let l = grid.len();
    let Some(w) = window_nm else {
        return Ok((0..l)
            .map(|i| (0..l).map(|j| f64::from(u8::from(i == j))).collect())
            .collect());
    };
    if !(w.is_finite() && w > 0.0) {
        return Err(Error::BadArgument(format!(
            "--band {w}: the window width must be a finite number of nm > 0"
        )));
    }
    // Half a window, widened by a hair so that a window of exactly k steps includes both ends.
    let half = 0.5 * w + 1e-9 * grid.step_nm();
    Ok((0..l)
        .map(|i| {
            let centre = grid.wavelength_nm(i);
            let inside: Vec<bool> = (0..l)
                .map(|j| (grid.wavelength_nm(j) - centre).abs() <= half)
                .collect();
            let n = inside.iter().filter(|&&b| b).count() as f64;
            inside
                .iter()
                .map(|&b| if b { 1.0 / n } else { 0.0 })
                .collect()
        })
        .collect())
}

/// The programme's fixed part: minimise qᵀS subject to rows·S + s = b, s in the cones.
struct Programme {
    rows: Vec<Vec<f64>>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    samples: usize,
}

impl Programme {
    /// Equalities A·S = t and Sᵢ = lᵢ where lᵢ = uᵢ (zero cone), then Sᵢ ≤ uᵢ, −Sᵢ ≤ −lᵢ and
    /// ±(Sᵢ₊₁ − Sᵢ) ≤ D wherever finite (non-negative cone).
    fn new(system: &System, target: &Target, region: &LinearRegion) -> Self {
        let l = system.samples();
        let region_rows = region.rows(l);
        let mut rows = system.response_matrix();
        let mut b = target.0.clone();
        rows.extend(region_rows.equalities);
        b.extend(region_rows.equal_to);
        let equalities = rows.len();
        rows.extend(region_rows.inequalities);
        b.extend(region_rows.at_most);
        let inequalities = rows.len() - equalities;
        let mut cones = vec![ZeroConeT(equalities)];
        if inequalities > 0 {
            cones.push(NonnegativeConeT(inequalities));
        }
        Self {
            rows,
            b,
            cones,
            samples: l,
        }
    }

    /// Tolerances of [`TOLERANCE`] with iterative refinement of each Newton step. With 1e-10 and no
    /// refinement (twice as fast) clarabel reported `Solved` 1e-4 (relative) short of the
    /// optimum on ill-scaled programmes (S ≥ 0 alone in reflectance, bounds of 1e5) and let a
    /// near-black colour move bounds by 3e-5; either change alone fixed only one of the two
    /// (tests/core/envelope.rs: `large_bounds_…`, `near_black_…`).
    fn settings() -> DefaultSettings<f64> {
        Self::settings_with(TOLERANCE, true)
    }

    /// The fallback for a programme that did not finish with [`Self::settings`]: 1e-10, no
    /// refinement. It finishes where the tight settings stall, as proving an empty set can.
    fn settings_fast() -> DefaultSettings<f64> {
        Self::settings_with(1e-10, false)
    }

    fn settings_with(tolerance: f64, refine: bool) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(tolerance)
            .tol_gap_rel(tolerance)
            .tol_feas(tolerance)
            .max_iter(200)
            .iterative_refinement_enable(refine)
            // Presolve would drop rows and forbid replacing q between solves.
            .presolve_enable(false)
            .build()
            .expect("the envelope's clarabel settings are valid")
    }

    /// When there are no inequalities the set is the affine space {S : E·S = b}: a reading w is
    /// bounded on it only if w lies in the row space of E, and then it is constant, w·x₀ for the
    /// least-squares x₀ = E⁺b. (An interior-point method cannot certify this case.)
    fn solve_affine(&self, objectives: &[Vec<f64>]) -> Vec<Extreme> {
        let e = DMatrix::from_fn(self.rows.len(), self.samples, |r, c| self.rows[r][c]);
        let b = DVector::from_column_slice(&self.b);
        let Ok(pinv) = e.clone().pseudo_inverse(1e-12) else {
            return objectives.iter().map(|_| Extreme::Empty).collect();
        };
        let x0 = &pinv * &b;
        if (&e * &x0 - &b).norm() > 1e-9 * (1.0 + b.norm()) {
            return objectives.iter().map(|_| Extreme::Empty).collect();
        }
        let projector = &pinv * &e;
        objectives
            .iter()
            .map(|q| {
                let w = DVector::from_column_slice(q);
                if (&w - &projector * &w).norm() <= 1e-9 * w.norm() {
                    Extreme::At(x0.iter().copied().collect())
                } else {
                    Extreme::Unbounded
                }
            })
            .collect()
    }

    /// One solver for a run of objectives: set up with the first, `update_q` for the rest.
    /// Stops between programmes once `control` is cancelled; `done` counts finished ones.
    fn solve_all(
        &self,
        objectives: &[Vec<f64>],
        control: &Control,
        done: &AtomicUsize,
        reduced: &AtomicUsize,
        total: usize,
    ) -> Result<Vec<Extreme>> {
        let Some(first) = objectives.first() else {
            return Ok(Vec::new());
        };
        if self.cones.len() == 1 {
            return Ok(self.solve_affine(objectives));
        }
        let p = CscMatrix::zeros((self.samples, self.samples));
        let a = CscMatrix::from(&self.rows);
        let lp_error =
            |e: &dyn std::fmt::Debug| Error::BadArgument(format!("metamer envelope: {e:?}"));
        let mut solver = DefaultSolver::new(&p, first, &a, &self.b, &self.cones, Self::settings())
            .map_err(|e| lp_error(&e))?;
        let mut out = Vec::with_capacity(objectives.len());
        for (k, q) in objectives.iter().enumerate() {
            if control.cancelled() {
                return Err(Error::Cancelled);
            }
            if k > 0 {
                solver.update_q(q).map_err(|e| lp_error(&e))?;
            }
            solver.solve();
            let (extreme, exact) = match outcome(&solver) {
                Some(found) => found,
                // Stalled or out of iterations at the tight tolerances (e.g. proving an empty
                // set): once more at the fast ones, which are never exact in this sense.
                None => {
                    let settings = Self::settings_fast();
                    let mut again = DefaultSolver::new(&p, q, &a, &self.b, &self.cones, settings)
                        .map_err(|e| lp_error(&e))?;
                    again.solve();
                    let (extreme, _) = outcome(&again).ok_or_else(|| {
                        Error::BadArgument(format!(
                            "metamer envelope: the linear programme did not finish ({:?})",
                            again.solution.status
                        ))
                    })?;
                    (extreme, false)
                }
            };
            if !exact && matches!(extreme, Extreme::At(_)) {
                reduced.fetch_add(1, Ordering::Relaxed);
            }
            out.push(extreme);
            let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
            (control.progress)(finished as f32 / total as f32);
        }
        Ok(out)
    }
}

/// What a finished solve says, and whether it reached [`TOLERANCE`] (`AlmostSolved` did not);
/// `None` if it did not finish (stalled, out of iterations, a numerical failure).
fn outcome(solver: &DefaultSolver<f64>) -> Option<(Extreme, bool)> {
    let x = || Extreme::At(solver.solution.x.clone());
    Some(match solver.solution.status {
        SolverStatus::Solved => (x(), true),
        SolverStatus::AlmostSolved => (x(), false),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            (Extreme::Empty, true)
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            (Extreme::Unbounded, true)
        }
        _ => return None,
    })
}

/// The outcome of one programme.
enum Extreme {
    At(Vec<f64>),
    Unbounded,
    Empty,
}

/// The envelope of the metamer set of `target` under `system`'s response and constraints
/// (module doc), of single samples or of `window_nm`-wide window means.
///
/// ```
/// use metamer::core::metamers::envelope::{envelope, EnvelopeStatus};
/// use metamer::core::solve::{reconstruct, Settings};
/// use metamer::core::spectra::Target;
///
/// // Every reflectance within [0, 1] with this colour under D65 lies between the bounds.
/// let setup = Settings {
///     mode: "reflectance:d65".into(),
///     constraints: vec!["box:0,1".into()],
///     ..Settings::default()
/// }
/// .prepare()?;
/// let target = Target(vec![0.4, 0.2, 0.05]);
/// let band = envelope(&setup.system, &target, None)?;
/// assert_eq!(band.status, EnvelopeStatus::Solved);
///
/// // The paper's answer is one of those spectra.
/// let s = reconstruct(&target, &setup)?.values;
/// for ((v, lo), hi) in s.iter().zip(&band.lower).zip(&band.upper) {
///     assert!(lo.unwrap() - 1e-6 <= *v && *v <= hi.unwrap() + 1e-6);
/// }
/// # Ok::<(), metamer::core::error::Error>(())
/// ```
pub fn envelope(system: &System, target: &Target, window_nm: Option<f64>) -> Result<Envelope> {
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    envelope_with(system, target, window_nm, &control)
}

/// [`envelope`] with progress (the fraction of programmes solved) and cancel between programmes
/// ([`Error::Cancelled`]).
pub fn envelope_with(
    system: &System,
    target: &Target,
    window_nm: Option<f64>,
    control: &Control,
) -> Result<Envelope> {
    let started = Instant::now();
    target.validate()?;
    if target.0.len() != system.channels() {
        return Err(Error::Mismatch {
            what: "target components (one per response channel)".into(),
            expected: system.channels(),
            found: target.0.len(),
        });
    }
    let grid = *system.grid();
    let region = system.constraint.linear_region(&grid).map_err(|spec| {
        Error::BadArgument(format!(
            "the metamer envelope needs constraints that are sets (nonneg, box, slope, band); `{spec}` is an operator"
        ))
    })?;
    let weights = readings(system, window_nm)?;
    let infeasible = |region: LinearRegion| Envelope {
        wavelengths_nm: grid.wavelengths_nm(),
        window_nm,
        status: EnvelopeStatus::Infeasible,
        lower: Vec::new(),
        upper: Vec::new(),
        lowest: Vec::new(),
        highest: Vec::new(),
        region,
        reduced_accuracy: 0,
        elapsed: started.elapsed(),
    };
    if region.empty_at().is_some() {
        return Ok(infeasible(region));
    }
    // A target beyond the bounds' reach is proven unreachable without a programme, at any scale
    // (at 1e300 the programmes' equality rows lose their footing: src/core/solve/scale.rs).
    if system.beyond_reach(target, 0.0).is_some() {
        return Ok(infeasible(region));
    }
    let programme = Programme::new(system, target, &region);
    // Objectives: min wᵢ·S (q = wᵢ) for every i, then max wᵢ·S (q = −wᵢ).
    let objectives: Vec<Vec<f64>> = weights
        .iter()
        .cloned()
        .chain(weights.iter().map(|w| w.iter().map(|v| -v).collect()))
        .collect();
    let per_worker = objectives
        .len()
        .div_ceil(rayon::current_num_threads().max(1));
    let done = AtomicUsize::new(0);
    let reduced = AtomicUsize::new(0);
    let extremes: Vec<Extreme> = objectives
        .par_chunks(per_worker.max(1))
        .map(|chunk| programme.solve_all(chunk, control, &done, &reduced, objectives.len()))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .collect();
    // Every programme has the same feasible set M(t): one point found proves it is not empty,
    // so "infeasible" needs every programme to say so. A mix means the colour sits on the edge
    // of what the constraints reach (M(t) with no interior), where the solver cannot decide.
    let empty = extremes
        .iter()
        .filter(|e| matches!(e, Extreme::Empty))
        .count();
    if empty > 0 {
        if extremes.iter().all(|e| matches!(e, Extreme::Empty)) {
            return Ok(infeasible(region));
        }
        return Err(Error::BadArgument(format!(
            "metamer envelope: {empty} of {} linear programmes found no spectrum with this colour and the others did: \
             the colour is on the edge of what the constraints reach, where the set has no width to bound",
            extremes.len()
        )));
    }
    let l = weights.len();
    // wᵢ·x, held inside [wᵢ·l, wᵢ·u] where those are finite: the true optimum is there, and the
    // solver's last digits (−1e−12 for a bound of 0) should not show.
    let dot = |w: &[f64], v: &[f64]| -> f64 {
        w.iter()
            .zip(v)
            .filter(|(w, _)| **w != 0.0)
            .map(|(w, v)| w * v)
            .sum()
    };
    let value = |i: usize, e: &Extreme| match e {
        Extreme::At(x) => {
            let (lo, hi) = (
                dot(&weights[i], &region.lower),
                dot(&weights[i], &region.upper),
            );
            let v = dot(&weights[i], x);
            Some(
                v.max(if lo.is_finite() { lo } else { v })
                    .min(if hi.is_finite() { hi } else { v }),
            )
        }
        _ => None,
    };
    let spectrum = |e: &Extreme| match e {
        Extreme::At(x) => Some(x.clone()),
        _ => None,
    };
    let lower: Vec<Option<f64>> = (0..l).map(|i| value(i, &extremes[i])).collect();
    let upper: Vec<Option<f64>> = (0..l).map(|i| value(i, &extremes[l + i])).collect();
    let status = if lower.iter().chain(&upper).all(Option::is_some) {
        EnvelopeStatus::Solved
    } else {
        EnvelopeStatus::Unbounded
    };
    Ok(Envelope {
        wavelengths_nm: grid.wavelengths_nm(),
        window_nm,
        status,
        lower,
        upper,
        lowest: extremes[..l].iter().map(spectrum).collect(),
        highest: extremes[l..].iter().map(spectrum).collect(),
        region,
        reduced_accuracy: reduced.into_inner(),
        elapsed: started.elapsed(),
    })
}
