//! Reachability under constraints that are sets but not bounds alone (a box with a slope limit, a
//! band): a linear programme that proves a colour unreachable, so that the cycle's verdict is the
//! envelope's (issue 36: under box + slope 0.05 the envelope said "infeasible" while
//! `reconstruct` said `stalled` for the same colour).
//!
//! ```text
//!     d₁ = min Σⱼ (uⱼ + vⱼ)   subject to   A·S + u − v = t,   S ∈ R,   u, v ≥ 0
//! ```
//!
//! R = {lᵢ ≤ Sᵢ ≤ uᵢ, |Sᵢ₊₁ − Sᵢ| ≤ D} is the chain's region
//! ([`crate::core::solve::constraint::LinearRegion`]); d₁ is the least 1-norm distance from t to a
//! reachable colour. Since ‖r‖₂ ≥ ‖r‖₁/√N, every reachable colour is at least d₁/√N away. The
//! bound used is the programme's *dual* objective (weak duality: a lower bound on d₁ whatever the
//! solver's accuracy), less its stated tolerance, so the proof holds to the solver's rounding.

use crate::core::solve::constraint::LinearRegion;
use crate::core::solve::system::{Reachability, System};
use crate::core::spectra::space::{Achieved, Target};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

/// The programme's gap and feasibility tolerance.
const TOLERANCE: f64 = 1e-9;

/// What the programme proves about a colour under a region.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionReach {
    /// A proven lower bound on ‖t − A·S‖₂ over every S in the region.
    pub distance_lower_bound: f64,
    /// The spectrum in the region nearest t in the 1-norm, and its colour.
    pub spectrum: Vec<f64>,
    /// A·spectrum.
    pub nearest: Vec<f64>,
}

/// The least 1-norm distance programme (module doc) for `target` under `region`, or `None` when
/// the solver does not finish.
pub fn region_reach(
    system: &System,
    target: &Target,
    region: &LinearRegion,
) -> Option<RegionReach> {
    let a = system.response_matrix();
    let (n, l) = (a.len(), system.samples());
    let vars = l + 2 * n;
    let region_rows = region.rows(vars);
    let (mut rows, mut b) = (Vec::new(), Vec::new());
    // A·S + u − v = t, and the samples the region fixes.
    for (j, aj) in a.iter().enumerate() {
        let mut r = aj.clone();
        r.resize(vars, 0.0);
        r[l + j] = 1.0;
        r[l + n + j] = -1.0;
        rows.push(r);
        b.push(target.0[j]);
    }
    rows.extend(region_rows.equalities);
    b.extend(region_rows.equal_to);
    let equalities = rows.len();
    // The region's inequalities, then u, v ≥ 0.
    rows.extend(region_rows.inequalities);
    b.extend(region_rows.at_most);
    for k in l..vars {
        let mut r = vec![0.0; vars];
        r[k] = -1.0;
        rows.push(r);
        b.push(0.0);
    }
    let cones = [
        ZeroConeT(equalities),
        NonnegativeConeT(rows.len() - equalities),
    ];
    let mut q = vec![0.0; vars];
    q[l..].iter_mut().for_each(|v| *v = 1.0);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(TOLERANCE)
        .tol_gap_rel(TOLERANCE)
        .tol_feas(TOLERANCE)
        .max_iter(200)
        .presolve_enable(false)
        .build()
        .ok()?;
    let p = CscMatrix::zeros((vars, vars));
    let am = CscMatrix::from(&rows);
    let mut solver = DefaultSolver::new(&p, &q, &am, &b, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    let spectrum: Vec<f64> = solver.solution.x[..l].to_vec();
    let nearest = system.colour(&spectrum);
    let scale = 1.0 + target.0.iter().map(|v| v.abs()).sum::<f64>();
    let dual = solver.solution.obj_val_dual - TOLERANCE * 10.0 * scale;
    Some(RegionReach {
        distance_lower_bound: (dual / (n as f64).sqrt()).max(0.0),
        spectrum,
        nearest,
    })
}

impl System {
    /// For a chain that is a set but not bounds alone (a box with a slope limit, a band): the
    /// least 1-norm distance to a reachable colour by linear programme, with its proven lower
    /// bound on the Euclidean distance ([`crate::core::solve::region_reach`]). `None` for
    /// bounds-only chains ([`System::reachability`] decides those), operators (smoothing) and a
    /// programme that does not finish.
    pub fn region_reachability(&self, target: &Target) -> Option<Reachability> {
        if self.constraint.bounds().is_some() {
            return None;
        }
        let region = self.constraint.linear_region(self.grid()).ok()?;
        let r = region_reach(self, target, &region)?;
        Some(Reachability {
            distance: target.distance(&Achieved(r.nearest.clone())),
            distance_lower_bound: r.distance_lower_bound,
            nearest: r.nearest,
            spectrum: r.spectrum,
        })
    }
}
