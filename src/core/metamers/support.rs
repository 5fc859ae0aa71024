//! The support of a metamer set's image: the most of a linear reading that any allowed spectrum
//! with the given colour reaches, by a bounded-variable primal simplex that is warm-started from
//! the last answer.
//!
//! The programme, for an objective c ∈ ℝᴸ (for a body, c = A₂ᵀ·d: the reading of direction d of
//! the second viewing's colour space):
//!
//! ```text
//!     h(c) = max { cᵀS :  E·S = t,  lᵢ ≤ Sᵢ ≤ uᵢ,  |Sᵢ₊₁ − Sᵢ| ≤ D }
//! ```
//!
//! with E the m×L matrix of the fixed colours (m = 3 for one viewing, 6 for two, 0 for the
//! object-colour solid) and the bounds of the constraint chain (S ≥ 0: lᵢ = 0, uᵢ = ∞; a box; a
//! band). The feasible set is the same for every c, so a first phase finds a vertex of it once
//! (or proves it empty) and every later objective starts from the previous optimum, which for a
//! neighbouring direction is a few pivots away.
//!
//! A basis is m columns B (of E, or of the artificial columns σᵣ·eᵣ the first phase adds); every
//! other variable sits at one of its bounds (or at 0 when it has none). The basic values follow:
//! S_B = B⁻¹·(t − N·S_N). A step brings in the nonbasic j whose reduced cost
//! dⱼ = cⱼ − yᵀ·aⱼ (y = B⁻ᵀ·c_B) says the objective grows as Sⱼ leaves its bound, moves it by the
//! largest θ that keeps every basic variable within its bounds (the ratio test; θ = uⱼ − lⱼ flips
//! Sⱼ to its other bound), and swaps it with the basic variable that stopped the move. No
//! improving j left: optimal. No bound stops the move: the objective is unbounded.
//!
//! The optimum is a vertex: at most m samples lie strictly between their bounds, the rest sit on
//! one. That is the bang-bang shape of an optimal metamer (a reflectance of 0s and 1s with few
//! transitions). Dantzig's rule (largest |dⱼ|) picks the entering variable; after a run of
//! degenerate steps (θ = 0) Bland's rule (smallest index) takes over, which cannot cycle. The
//! basis matrix is m×m (m ≤ 6 or so), inverted afresh each step: exact to rounding, never drifting.
//!
//! A slope limit D is written with bounded variables too ([`SupportLp::start_with_slope`]): one
//! more variable per step, Δᵢ = Sᵢ₊₁ − Sᵢ with −D ≤ Δᵢ ≤ D, and one more row per step,
//! Sᵢ₊₁ − Sᵢ − Δᵢ = 0 (its colour 0). The programme then has m + L − 1 rows (83 for RGB on 81
//! samples) and 2L − 1 structural variables; the objective gives the Δs no weight and the answer is
//! the first L of them. A basis that large is not inverted afresh each step: B⁻¹ is updated by the
//! pivot's elementary row operations (the product form), kept from one objective to the next, and
//! inverted afresh every [`REFRESH_EVERY`] pivots, which bounds the drift.
//!
//! Why not a general LP crate: the project has clarabel (interior point, no warm start from a
//! vertex, a factorisation of the full L-variable system per solve) and microlp as the tests'
//! independent check; neither restarts from the previous vertex when only the objective changes,
//! which is what makes a body of hundreds of directions take milliseconds here.

use crate::core::error::{Error, Result};
use nalgebra::DMatrix;
use std::sync::Arc;

/// Where a variable stands outside or inside the basis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Basic,
    AtLower,
    AtUpper,
    /// No finite bound: nonbasic at 0.
    Free,
}

/// Degenerate steps in a row after which Bland's rule replaces Dantzig's.
const DEGENERATE_RUN: usize = 30;
/// A pivot element below this (relative to the column's largest) is treated as zero.
const PIVOT_TOLERANCE: f64 = 1e-11;
/// A reduced cost below this (relative to the objective's largest coefficient) is zero.
const OPTIMALITY_TOLERANCE: f64 = 1e-12;
/// Bases of up to this many rows are inverted afresh at every step (exact to rounding); larger
/// ones (a slope limit's) are updated in product form.
const FRESH_ROWS: usize = 8;
/// Pivots between fresh inversions of a basis updated in product form.
pub const REFRESH_EVERY: usize = 50;
/// The first phase's remaining infeasibility, relative to max(1, ‖t‖∞·…), that counts as none.
pub const FEASIBILITY_TOLERANCE: f64 = 1e-9;

/// The answer of one programme.
#[derive(Debug, Clone, PartialEq)]
pub enum Support {
    /// The optimum, attained by `spectrum` (within its bounds, E·S = t to rounding).
    At {
        /// An optimal spectrum (a vertex of the feasible set).
        spectrum: Vec<f64>,
        /// cᵀS.
        value: f64,
    },
    /// Some allowed spectrum with the colour has cᵀS as large as one likes.
    Unbounded,
}

/// How the first phase ended.
#[derive(Debug, Clone)]
pub enum Feasibility {
    /// A vertex of the feasible set, ready for objectives.
    Feasible(SupportLp),
    /// No spectrum within the bounds has the colour: `residual` is the ‖t − E·S‖₁ the first phase
    /// could not remove.
    Infeasible {
        /// The smallest ‖t − E·S‖₁ over the bounds the first phase found.
        residual: f64,
    },
}

/// The programme's fixed part and its current basis (module doc).
#[derive(Debug, Clone)]
pub struct SupportLp {
    m: usize,
    /// Structural variables: the L samples, then (under a slope limit) the L − 1 steps Δ.
    l: usize,
    /// L: the structural variables that are the spectrum.
    samples: usize,
    /// E column by column: `columns[j·m + r]` = E[r][j] (shared by the clones that warm-start
    /// other directions).
    columns: Arc<[f64]>,
    t: Arc<[f64]>,
    /// Bounds of the L samples, then of the m artificials ([0, 0] after the first phase).
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// σᵣ: the sign of artificial r's column σᵣ·eᵣ.
    sign: Vec<f64>,
    /// The basic variable of each row.
    basis: Vec<usize>,
    state: Vec<State>,
    /// Every variable's value.
    x: Vec<f64>,
    /// B⁻¹ of the current basis where it is updated in product form (more than [`FRESH_ROWS`]
    /// rows), kept from one objective to the next, and the pivots since it was inverted afresh.
    kept: Option<Box<(DMatrix<f64>, usize)>>,
}

impl SupportLp {
    /// [`SupportLp::start`] with the slope limit |Sᵢ₊₁ − Sᵢ| ≤ `max_step` as well (module doc); an
    /// infinite `max_step` is no limit.
    pub fn start_with_slope(
        rows: &[Vec<f64>],
        t: &[f64],
        lower: &[f64],
        upper: &[f64],
        max_step: f64,
    ) -> Result<Feasibility> {
        if max_step.is_infinite() && max_step > 0.0 {
            return Self::start(rows, t, lower, upper);
        }
        if max_step.is_nan() || max_step < 0.0 {
            return Err(Error::BadArgument(format!(
                "support programme: the slope limit {max_step} must be ≥ 0"
            )));
        }
        let l = lower.len();
        if l < 2 || rows.iter().any(|r| r.len() != l) {
            return Self::start(rows, t, lower, upper);
        }
        // The lifted programme: [E 0; Δ-rows] over (S, Δ), colours (t, 0).
        let steps = l - 1;
        let mut lifted: Vec<Vec<f64>> = rows
            .iter()
            .map(|r| r.iter().copied().chain(vec![0.0; steps]).collect())
            .collect();
        for i in 0..steps {
            let mut row = vec![0.0; l + steps];
            row[i + 1] = 1.0;
            row[i] = -1.0;
            row[l + i] = -1.0;
            lifted.push(row);
        }
        let t: Vec<f64> = t.iter().copied().chain(vec![0.0; steps]).collect();
        let lower: Vec<f64> = lower
            .iter()
            .copied()
            .chain(vec![-max_step; steps])
            .collect();
        let upper: Vec<f64> = upper.iter().copied().chain(vec![max_step; steps]).collect();
        Self::start_lifted(&lifted, &t, &lower, &upper, l)
    }

    /// Sets up the programme E·S = t (`rows`: m rows of L), l ≤ S ≤ u, and finds a first vertex,
    /// or proves that there is none.
    pub fn start(
        rows: &[Vec<f64>],
        t: &[f64],
        lower: &[f64],
        upper: &[f64],
    ) -> Result<Feasibility> {
        Self::start_lifted(rows, t, lower, upper, lower.len())
    }

    /// The programme over `lower.len()` structural variables of which the first `samples` are
    /// the spectrum.
    fn start_lifted(
        rows: &[Vec<f64>],
        t: &[f64],
        lower: &[f64],
        upper: &[f64],
        samples: usize,
    ) -> Result<Feasibility> {
        let m = rows.len();
        let l = lower.len();
        if t.len() != m || upper.len() != l || rows.iter().any(|r| r.len() != l) {
            return Err(Error::BadArgument(
                "support programme: the rows, the colour and the bounds disagree in size".into(),
            ));
        }
        if let Some(i) = (0..l).find(|&i| lower[i] > upper[i]) {
            return Err(Error::BadArgument(format!(
                "support programme: sample {i} has the empty range [{}, {}]",
                lower[i], upper[i]
            )));
        }
        let mut columns = vec![0.0; l * m];
        for (r, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                columns[j * m + r] = *v;
            }
        }
        // Every sample starts at a bound (the lower one where finite), or at 0 if it has none.
        let mut state = Vec::with_capacity(l + m);
        let mut x = Vec::with_capacity(l + m);
        for i in 0..l {
            let (s, v) = if lower[i].is_finite() {
                (State::AtLower, lower[i])
            } else if upper[i].is_finite() {
                (State::AtUpper, upper[i])
            } else {
                (State::Free, 0.0)
            };
            state.push(s);
            x.push(v);
        }
        // The artificials absorb what is left: aᵣ = |t − E·S|ᵣ ≥ 0 with column σᵣ·eᵣ.
        let mut residual = t.to_vec();
        for j in 0..l {
            for r in 0..m {
                residual[r] -= columns[j * m + r] * x[j];
            }
        }
        let sign: Vec<f64> = residual
            .iter()
            .map(|r| if *r < 0.0 { -1.0 } else { 1.0 })
            .collect();
        for r in &residual {
            state.push(State::Basic);
            x.push(r.abs());
        }
        let mut lp = SupportLp {
            m,
            l,
            samples,
            columns: columns.into(),
            t: t.into(),
            lower: lower.iter().copied().chain(vec![0.0; m]).collect(),
            upper: upper
                .iter()
                .copied()
                .chain(vec![f64::INFINITY; m])
                .collect(),
            sign,
            basis: (l..l + m).collect(),
            state,
            x,
            kept: None,
        };
        // Phase one: maximise −Σ aᵣ.
        let phase_one: Vec<f64> = (0..l + m).map(|j| if j < l { 0.0 } else { -1.0 }).collect();
        lp.iterate(&phase_one)?;
        let left: f64 = lp.x[l..].iter().sum();
        let scale = t
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        if left > FEASIBILITY_TOLERANCE * scale {
            return Ok(Feasibility::Infeasible { residual: left });
        }
        // The artificials are done: fixed at 0 from now on (a basic one stays, degenerate, until
        // a pivot removes it; it never moves again).
        for r in 0..m {
            lp.upper[l + r] = 0.0;
            lp.x[l + r] = 0.0;
        }
        lp.refresh_basic(&lp.inverse()?);
        Ok(Feasibility::Feasible(lp))
    }

    /// The number of samples L.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// max cᵀS over the feasible set, starting from the current vertex (module doc).
    pub fn maximise(&mut self, c: &[f64]) -> Result<Support> {
        if c.len() != self.samples {
            return Err(Error::BadArgument(format!(
                "support programme: an objective of {} values for {} samples",
                c.len(),
                self.samples
            )));
        }
        let full: Vec<f64> = c
            .iter()
            .copied()
            .chain(vec![0.0; self.l - self.samples + self.m])
            .collect();
        if !self.iterate(&full)? {
            return Ok(Support::Unbounded);
        }
        let spectrum: Vec<f64> = (0..self.samples)
            .map(|i| self.x[i].clamp(self.lower[i], self.upper[i]))
            .collect();
        let value = c.iter().zip(&spectrum).map(|(c, s)| c * s).sum();
        Ok(Support::At { spectrum, value })
    }

    /// Column j: E's column for a sample, σᵣ·eᵣ for an artificial.
    fn column(&self, j: usize, out: &mut [f64]) {
        if j < self.l {
            out.copy_from_slice(&self.columns[j * self.m..(j + 1) * self.m]);
        } else {
            out.fill(0.0);
            out[j - self.l] = self.sign[j - self.l];
        }
    }

    /// B⁻¹ for the current basis, into `out` (m×m; nalgebra inverts up to 4×4 in closed form
    /// and in place, larger ones by LU).
    fn invert_into(&self, out: &mut DMatrix<f64>, col: &mut [f64]) -> Result<()> {
        let m = self.m;
        for (i, &j) in self.basis.iter().enumerate() {
            self.column(j, col);
            for r in 0..m {
                out[(r, i)] = col[r];
            }
        }
        if out.try_inverse_mut() {
            Ok(())
        } else {
            Err(Error::BadArgument(
                "support programme: the simplex basis became singular".into(),
            ))
        }
    }

    /// B⁻¹ for the current basis.
    fn inverse(&self) -> Result<DMatrix<f64>> {
        let mut out = DMatrix::zeros(self.m, self.m);
        self.invert_into(&mut out, &mut vec![0.0; self.m])?;
        Ok(out)
    }

    /// S_B = B⁻¹·(t − N·S_N): the basic values from the nonbasic ones, recomputed from scratch.
    fn refresh_basic(&mut self, inverse: &DMatrix<f64>) {
        let m = self.m;
        let mut rhs = self.t.to_vec();
        for j in 0..self.l + m {
            if self.state[j] != State::Basic && self.x[j] != 0.0 {
                let xj = self.x[j];
                if j < self.l {
                    for (r, a) in rhs.iter_mut().zip(&self.columns[j * m..(j + 1) * m]) {
                        *r -= a * xj;
                    }
                } else {
                    rhs[j - self.l] -= self.sign[j - self.l] * xj;
                }
            }
        }
        for (i, &j) in self.basis.iter().enumerate() {
            self.x[j] = (0..m).map(|r| inverse[(i, r)] * rhs[r]).sum();
        }
    }

    /// Simplex steps on objective `c` (over all L + m variables) until optimal (`true`) or
    /// unbounded (`false`).
    fn iterate(&mut self, c: &[f64]) -> Result<bool> {
        let (m, n) = (self.m, self.l + self.m);
        let c_scale = c.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if c_scale == 0.0 {
            return Ok(true);
        }
        let tolerance = OPTIMALITY_TOLERANCE * c_scale;
        let mut degenerate = 0;
        // (The step's vectors and B⁻¹ live in these for the whole call: no allocation per pivot.)
        let (mut col, mut y, mut w) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let mut inverse = DMatrix::zeros(m, m);
        let cap = 50 * n + 1000;
        // The basic values are recomputed from scratch before the first step and at the end, and
        // updated by the step in between (the drift over a few dozen pivots is at rounding level).
        let fresh = m <= FRESH_ROWS;
        let mut updates = 0;
        match self.kept.take().map(|k| *k) {
            Some((kept, since)) if !fresh => {
                inverse = kept;
                updates = since;
            }
            _ => self.invert_into(&mut inverse, &mut col)?,
        }
        self.refresh_basic(&inverse);
        for _ in 0..cap {
            if fresh || updates >= REFRESH_EVERY {
                self.invert_into(&mut inverse, &mut col)?;
                updates = 0;
            }
            // y = B⁻ᵀ·c_B.
            for (k, y) in y.iter_mut().enumerate() {
                *y = self
                    .basis
                    .iter()
                    .enumerate()
                    .map(|(i, &b)| inverse[(i, k)] * c[b])
                    .sum();
            }
            let bland = degenerate >= DEGENERATE_RUN;
            // The entering variable and its direction (+1: up from the lower bound).
            let mut entering: Option<(usize, f64, f64)> = None;
            for j in 0..n {
                let s = self.state[j];
                if s == State::Basic || self.lower[j] == self.upper[j] {
                    continue;
                }
                let d = c[j]
                    - if j < self.l {
                        let a = &self.columns[j * m..(j + 1) * m];
                        a.iter().zip(y.iter()).map(|(a, y)| a * y).sum::<f64>()
                    } else {
                        y[j - self.l] * self.sign[j - self.l]
                    };
                let direction = match s {
                    State::AtLower if d > tolerance => 1.0,
                    State::AtUpper if d < -tolerance => -1.0,
                    State::Free if d.abs() > tolerance => d.signum(),
                    _ => continue,
                };
                if bland {
                    entering = Some((j, direction, d.abs()));
                    break;
                }
                if entering.is_none_or(|(_, _, best)| d.abs() > best) {
                    entering = Some((j, direction, d.abs()));
                }
            }
            let Some((j, direction, _)) = entering else {
                self.refresh_basic(&inverse);
                if !fresh {
                    self.kept = Some(Box::new((inverse, updates)));
                }
                return Ok(true);
            };
            // Moving Sⱼ by θ·direction moves S_B by −θ·w, w = direction·B⁻¹·aⱼ.
            self.column(j, &mut col);
            for (i, w) in w.iter_mut().enumerate() {
                *w = direction * (0..m).map(|r| inverse[(i, r)] * col[r]).sum::<f64>();
            }
            let w_scale = w.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            let mut theta = self.upper[j] - self.lower[j];
            let mut leaving: Option<(usize, f64)> = None;
            for i in 0..m {
                let (b, wi) = (self.basis[i], w[i]);
                if wi.abs() <= PIVOT_TOLERANCE * w_scale.max(1e-300) {
                    continue;
                }
                let room = if wi > 0.0 {
                    self.x[b] - self.lower[b]
                } else {
                    self.upper[b] - self.x[b]
                };
                if !room.is_finite() {
                    continue;
                }
                let limit = room.max(0.0) / wi.abs();
                let better = match leaving {
                    _ if limit < theta => true,
                    Some((k, _)) if limit == theta => {
                        if bland {
                            b < self.basis[k]
                        } else {
                            wi.abs() > w[k].abs()
                        }
                    }
                    None if limit == theta => true,
                    _ => false,
                };
                if better {
                    theta = limit;
                    leaving = Some((i, wi));
                }
            }
            if !theta.is_finite() {
                if !fresh {
                    self.kept = Some(Box::new((inverse, updates)));
                }
                return Ok(false);
            }
            degenerate = if theta <= 0.0 { degenerate + 1 } else { 0 };
            self.x[j] += direction * theta;
            for (&b, wi) in self.basis.iter().zip(&w) {
                self.x[b] -= theta * wi;
            }
            match leaving {
                Some((i, wi)) => {
                    let b = self.basis[i];
                    // The leaving variable stops exactly on the bound it reached.
                    let (state, value) = if wi > 0.0 {
                        (State::AtLower, self.lower[b])
                    } else {
                        (State::AtUpper, self.upper[b])
                    };
                    self.state[b] = state;
                    self.x[b] = value;
                    self.basis[i] = j;
                    self.state[j] = State::Basic;
                    if !fresh {
                        // B⁻¹ of the new basis from the old (product form): with u = B⁻¹·aⱼ
                        // (= direction·w), row i is divided by uᵢ and u_k times it is taken
                        // from every other row k.
                        // (Column by column: nalgebra stores columns contiguously.)
                        let pivot = direction * wi;
                        for c in 0..m {
                            let column = &mut inverse.column_mut(c);
                            let head = column[i] / pivot;
                            column[i] = head;
                            if head != 0.0 {
                                for (k, wk) in w.iter().enumerate() {
                                    if k != i {
                                        column[k] -= direction * wk * head;
                                    }
                                }
                            }
                        }
                        updates += 1;
                    }
                }
                None => {
                    // A bound flip: Sⱼ went all the way to its other bound.
                    let (state, value) = if direction > 0.0 {
                        (State::AtUpper, self.upper[j])
                    } else {
                        (State::AtLower, self.lower[j])
                    };
                    self.state[j] = state;
                    self.x[j] = value;
                }
            }
        }
        Err(Error::BadArgument(format!(
            "support programme: the simplex did not finish in {cap} steps"
        )))
    }
}
