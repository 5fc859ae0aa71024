//! The columns `reconstruct` returns, written in place: one buffer per column for the whole
//! batch, cut into a chunk per worker, each row written by the worker that solves it. A column
//! the call does not keep is an empty buffer, and spectra may be float32 ([`Sample`]), so memory
//! is what was asked for and nothing is copied on the way out. Rows that repeat a colour are
//! filled from its one solve afterwards ([`Columns::gather`]).

use metamer::core::solve::record::relative_residual;
use metamer::core::solve::Solution;
use numpy::Element;
use rayon::prelude::*;

/// The statuses, in the order of their codes (fixed, so every worker codes them alike); `invalid`
/// is the image engine's name for a pixel that is no colour (`StatusCounts::summary`).
pub(crate) const STATUSES: [&str; 6] = [
    "converged",
    "step_cap",
    "stalled",
    "diverged",
    "infeasible",
    "invalid",
];

/// Where a spectrum came from, in the order of their codes; `none` for an invalid row.
pub(crate) const FINISHES: [&str; 5] = [
    "solver",
    "least_change",
    "exact_fallback",
    "nearest_reachable",
    "none",
];

/// The code of `name` in `table`.
fn code(table: &[&str], name: &str) -> u8 {
    table
        .iter()
        .position(|t| *t == name)
        .expect("a status or finish the table lists") as u8
}

/// A spectrum's number type: float64, or float32 at half the memory.
pub(crate) trait Sample: Element + Copy + Default + Send + Sync {
    /// The value of an invalid row.
    const NAN: Self;
    /// `v` in this type (float32: rounded to nearest).
    fn of(v: f64) -> Self;
}

impl Sample for f64 {
    const NAN: Self = f64::NAN;
    fn of(v: f64) -> Self {
        v
    }
}

impl Sample for f32 {
    const NAN: Self = f32::NAN;
    fn of(v: f64) -> Self {
        v as f32
    }
}

/// Which columns a call keeps (the package's `keep=`); the status, notes and errors always.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Keep {
    pub(crate) values: bool,
    pub(crate) target: bool,
    pub(crate) achieved: bool,
    pub(crate) residual: bool,
    pub(crate) relative_residual: bool,
    pub(crate) steps: bool,
    pub(crate) elapsed_s: bool,
    pub(crate) spectrum_from: bool,
    /// `reachability_decided`, `nearest_reachable`, `distance_to_reachable`,
    /// `distance_lower_bound`.
    pub(crate) reachability: bool,
}

impl Keep {
    /// The columns named (the package has checked the names).
    pub(crate) fn of(names: &[String]) -> Self {
        let has = |n: &str| names.iter().any(|k| k == n);
        Keep {
            values: has("values"),
            target: has("target"),
            achieved: has("achieved"),
            residual: has("residual"),
            relative_residual: has("relative_residual"),
            steps: has("steps"),
            elapsed_s: has("elapsed_s"),
            spectrum_from: has("spectrum_from"),
            reachability: has("reachability"),
        }
    }
}

/// The output columns of some rows, row-major; a column not kept is empty.
pub(crate) struct Columns<T> {
    pub(crate) values: Vec<T>,
    pub(crate) target: Vec<f64>,
    pub(crate) achieved: Vec<f64>,
    pub(crate) residual: Vec<f64>,
    pub(crate) relative: Vec<f64>,
    pub(crate) steps: Vec<i64>,
    pub(crate) elapsed: Vec<f64>,
    pub(crate) status: Vec<u8>,
    pub(crate) from: Vec<u8>,
    pub(crate) decided: Vec<bool>,
    pub(crate) nearest: Vec<f64>,
    pub(crate) distance: Vec<f64>,
    pub(crate) bound: Vec<f64>,
}

/// One chunk's rows of every column, written by the worker that solves them.
pub(crate) struct ColumnsMut<'a, T> {
    values: &'a mut [T],
    target: &'a mut [f64],
    achieved: &'a mut [f64],
    residual: &'a mut [f64],
    relative: &'a mut [f64],
    steps: &'a mut [i64],
    elapsed: &'a mut [f64],
    status: &'a mut [u8],
    from: &'a mut [u8],
    decided: &'a mut [bool],
    nearest: &'a mut [f64],
    distance: &'a mut [f64],
    bound: &'a mut [f64],
}

/// `n` rows of `width` zeros when `kept` (zeroed pages, allocated lazily), else nothing.
fn column<X: Copy + Default>(kept: bool, n: usize, width: usize) -> Vec<X> {
    if kept {
        vec![X::default(); n * width]
    } else {
        Vec::new()
    }
}

/// `v` cut into `chunks` pieces of `rows` rows of `width` (empty pieces for an empty column).
fn pieces<X>(v: &mut [X], width: usize, rows: usize, chunks: usize) -> Vec<&mut [X]> {
    if v.is_empty() {
        return (0..chunks).map(|_| <&mut [X]>::default()).collect();
    }
    v.chunks_mut(width * rows).collect()
}

/// Row `i` of `from` gathered into every row whose entry it is: `out[r] = from[entry[r]]`.
fn gather<X: Copy + Default + Send + Sync>(from: &[X], width: usize, entry: &[u32]) -> Vec<X> {
    if from.is_empty() {
        return Vec::new();
    }
    let mut out = vec![X::default(); entry.len() * width];
    out.par_chunks_mut(width)
        .zip(entry.par_iter())
        .for_each(|(o, &e)| o.copy_from_slice(&from[e as usize * width..(e as usize + 1) * width]));
    out
}

impl<T: Sample> Columns<T> {
    /// The columns `keep` names for `n` rows.
    pub(crate) fn new(keep: Keep, n: usize, channels: usize, samples: usize) -> Self {
        let r = keep.reachability;
        Columns {
            values: column(keep.values, n, samples),
            target: column(keep.target, n, channels),
            achieved: column(keep.achieved, n, channels),
            residual: column(keep.residual, n, 1),
            relative: column(keep.relative_residual, n, 1),
            steps: column(keep.steps, n, 1),
            elapsed: column(keep.elapsed_s, n, 1),
            status: column(true, n, 1),
            from: column(keep.spectrum_from, n, 1),
            decided: column(r, n, 1),
            nearest: column(r, n, channels),
            distance: column(r, n, 1),
            bound: column(r, n, 1),
        }
    }

    /// The columns in chunks of `rows` rows, for the workers.
    pub(crate) fn split(
        &mut self,
        rows: usize,
        n: usize,
        channels: usize,
        samples: usize,
    ) -> Vec<ColumnsMut<'_, T>> {
        let chunks = n.div_ceil(rows).max(1);
        let mut values = pieces(&mut self.values, samples, rows, chunks).into_iter();
        let mut target = pieces(&mut self.target, channels, rows, chunks).into_iter();
        let mut achieved = pieces(&mut self.achieved, channels, rows, chunks).into_iter();
        let mut residual = pieces(&mut self.residual, 1, rows, chunks).into_iter();
        let mut relative = pieces(&mut self.relative, 1, rows, chunks).into_iter();
        let mut steps = pieces(&mut self.steps, 1, rows, chunks).into_iter();
        let mut elapsed = pieces(&mut self.elapsed, 1, rows, chunks).into_iter();
        let mut status = pieces(&mut self.status, 1, rows, chunks).into_iter();
        let mut from = pieces(&mut self.from, 1, rows, chunks).into_iter();
        let mut decided = pieces(&mut self.decided, 1, rows, chunks).into_iter();
        let mut nearest = pieces(&mut self.nearest, channels, rows, chunks).into_iter();
        let mut distance = pieces(&mut self.distance, 1, rows, chunks).into_iter();
        let mut bound = pieces(&mut self.bound, 1, rows, chunks).into_iter();
        (0..chunks)
            .map(|_| ColumnsMut {
                values: values.next().unwrap_or_default(),
                target: target.next().unwrap_or_default(),
                achieved: achieved.next().unwrap_or_default(),
                residual: residual.next().unwrap_or_default(),
                relative: relative.next().unwrap_or_default(),
                steps: steps.next().unwrap_or_default(),
                elapsed: elapsed.next().unwrap_or_default(),
                status: status.next().unwrap_or_default(),
                from: from.next().unwrap_or_default(),
                decided: decided.next().unwrap_or_default(),
                nearest: nearest.next().unwrap_or_default(),
                distance: distance.next().unwrap_or_default(),
                bound: bound.next().unwrap_or_default(),
            })
            .collect()
    }

    /// Every row of the batch from its entry's row (rows that repeat a colour share its answer).
    pub(crate) fn gather(&self, entry: &[u32], channels: usize, samples: usize) -> Self {
        Columns {
            values: gather(&self.values, samples, entry),
            target: gather(&self.target, channels, entry),
            achieved: gather(&self.achieved, channels, entry),
            residual: gather(&self.residual, 1, entry),
            relative: gather(&self.relative, 1, entry),
            steps: gather(&self.steps, 1, entry),
            elapsed: gather(&self.elapsed, 1, entry),
            status: gather(&self.status, 1, entry),
            from: gather(&self.from, 1, entry),
            decided: gather(&self.decided, 1, entry),
            nearest: gather(&self.nearest, channels, entry),
            distance: gather(&self.distance, 1, entry),
            bound: gather(&self.bound, 1, entry),
        }
    }
}

/// Writes `v` into row `k` of `column` (of rows of `v.len()`), when the column is kept.
fn put<X: Copy>(column: &mut [X], k: usize, v: &[X]) {
    if !column.is_empty() {
        column[k * v.len()..(k + 1) * v.len()].copy_from_slice(v);
    }
}

impl<T: Sample> ColumnsMut<'_, T> {
    /// Row `k`'s numbers from its solution (the record's own functions, as `metamer reconstruct`
    /// prints them).
    pub(crate) fn solved(&mut self, k: usize, s: &Solution, channels: usize) {
        if !self.values.is_empty() {
            let n = s.values.len();
            for (o, &v) in self.values[k * n..(k + 1) * n].iter_mut().zip(&s.values) {
                *o = T::of(v);
            }
        }
        put(self.target, k, &s.target.0);
        put(self.achieved, k, &s.achieved.0);
        put(self.residual, k, &[s.residual]);
        put(self.relative, k, &[relative_residual(s)]);
        put(self.steps, k, &[s.steps as i64]);
        put(self.elapsed, k, &[s.elapsed.as_secs_f64()]);
        self.status[k] = code(&STATUSES, s.status.name());
        put(self.from, k, &[code(&FINISHES, s.finish.name())]);
        // Reachability, where it was decided; NaN elsewhere beside `reachability_decided`, as in
        // the CLI's `.npz`.
        let (nearest, d, lower) = match &s.reachability {
            Some(r) if r.nearest.len() == channels => {
                (r.nearest.clone(), r.distance, r.distance_lower_bound)
            }
            Some(r) => (vec![f64::NAN; channels], r.distance, r.distance_lower_bound),
            None => (vec![f64::NAN; channels], f64::NAN, f64::NAN),
        };
        put(self.decided, k, &[s.reachability.is_some()]);
        put(self.nearest, k, &nearest);
        put(self.distance, k, &[d]);
        put(self.bound, k, &[lower]);
    }

    /// Row `k` as no target: NaN numbers, no steps, status `invalid`.
    pub(crate) fn invalid(&mut self, k: usize, channels: usize, samples: usize) {
        put(self.values, k, &vec![T::NAN; samples]);
        for (column, width) in [
            (&mut *self.target, channels),
            (&mut *self.achieved, channels),
            (&mut *self.residual, 1),
            (&mut *self.relative, 1),
            (&mut *self.elapsed, 1),
            (&mut *self.nearest, channels),
            (&mut *self.distance, 1),
            (&mut *self.bound, 1),
        ] {
            put(column, k, &vec![f64::NAN; width]);
        }
        put(self.steps, k, &[0]);
        self.status[k] = code(&STATUSES, "invalid");
        put(self.from, k, &[code(&FINISHES, "none")]);
        put(self.decided, k, &[false]);
    }
}
