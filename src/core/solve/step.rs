//! The arithmetic of one step of the cycle, S := Constrain(S + k·Base_c), and the residual
//! r = t − A·S that follows it (A[j][i] = c_j(λᵢ)·Δλ).
//!
//! The paper's order is an update pass over S and then N dot products over S. Here:
//!
//! - **No constraint:** δ = k·Base_c, so A·δ = k·(A·Base_c), a column precomputed when the
//!   [`System`] is built: r′ = r − k·(A·Base_c) costs N multiply-adds instead of N×L. The
//!   [`Run`](super::cycle::Run) recomputes r from S at the end of every sweep and wherever a
//!   decision rests on it (a claim of convergence or divergence, a non-finite value), so the
//!   rounding it carries between those points stays a few units in the last place.
//! - **S ≥ 0 or a box:** the clamp moves samples off the line S + k·Base_c, so A·δ is not a
//!   precomputed column. Carrying it anyway (the column, plus a correction A_i·(S′ᵢ − vᵢ) for
//!   each sample the clamp cut) was measured slower than the dense sums: the cut samples must be
//!   found with a branch per sample, which stops the pass from being vectorised, while the dense
//!   sums are vectorised. So the update, the clamp and the N sums are one pass over S
//!   ([`fused_clamp`]): S is read once, r is recomputed exactly from S′, nothing is carried.
//! - **Any other chain** (slope, smoothing, band, several links) is applied after the update and
//!   r is recomputed, as the paper writes it; so is every step of a run asked to
//!   ([`Run::recomputing`](super::cycle::Run::recomputing)): the reference the fast paths are
//!   tested against.
//!
//! The fast paths are compiled twice ([`multiversion`]): for the baseline processor and for AVX2
//! with fused multiply-add, chosen at run time. Their sums run in four interleaved lanes (a single
//! running sum must be added strictly in order, which no compiler may vectorise); with FMA each
//! product is added without rounding it first, so the last bits differ from the reference path's
//! (the tests hold them to 1e-12 relative).

use crate::core::solve::system::System;
use crate::core::spectra::grid::{integrate, integrate_rows, MAX_FUSED_CHANNELS};
use multiversion::multiversion;

/// How a step applies the constraint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kernel {
    /// No constraint.
    Free,
    /// S ≥ 0 alone: max(0, ·), as [`crate::core::solve::constraint::nonneg`] does.
    NonNegative,
    /// One box: clamp(·, lo, hi), as the box constraint does.
    Box(f64, f64),
    /// Anything else: the chain itself.
    Chain,
}

impl Kernel {
    /// True when the constraint leaves S = 0 as it is (no constraint, S ≥ 0, a box with
    /// LO ≤ 0 ≤ HI): a run's start need not apply it to S₀. A chain is applied, whatever it is.
    pub(crate) fn keeps_zero(self) -> bool {
        match self {
            Kernel::Free | Kernel::NonNegative => true,
            Kernel::Box(lo, hi) => lo <= 0.0 && 0.0 <= hi,
            Kernel::Chain => false,
        }
    }

    /// The kernel for `system`'s constraint chain.
    pub(crate) fn of(system: &System) -> Self {
        match system.constraint.links() {
            [] => Kernel::Free,
            // (By its bounds, not its spelling: no allocation per run. A single plain bound is
            // S ≥ 0 or a box; for finite values max(0, ·) and clamp(·, 0, ∞) agree.)
            [only] => match only.bounds() {
                Some((lo, hi)) if lo == 0.0 && hi == f64::INFINITY => Kernel::NonNegative,
                Some((lo, hi)) => Kernel::Box(lo, hi),
                None => Kernel::Chain,
            },
            _ => Kernel::Chain,
        }
    }
}

/// S := Constrain(S + k·Base_c) for channel `c`, and r = t − A·S after it (`target` is t).
///
/// Returns true when r was carried (updated from the step, not recomputed from S): the caller
/// then recomputes it where a decision rests on it (module doc).
#[allow(clippy::too_many_arguments)]
pub(crate) fn step(
    system: &System,
    kernel: Kernel,
    recompute: bool,
    c: usize,
    k: f64,
    values: &mut [f64],
    target: &[f64],
    residual: &mut [f64],
) -> bool {
    let (n, l) = (system.channels(), system.samples());
    let basis = &system.basis_flat[c * l..(c + 1) * l];
    if !recompute {
        if kernel == Kernel::Free {
            add_scaled(values, basis, k);
            // r′ = r − k·(A·Base_c).
            let column = &system.coupling[c * n..(c + 1) * n];
            for (r, a) in residual.iter_mut().zip(column) {
                *r -= k * a;
            }
            return true;
        }
        let bounds = match kernel {
            Kernel::NonNegative => Some((0.0, f64::INFINITY)),
            Kernel::Box(lo, hi) => Some((lo, hi)),
            _ => None,
        };
        // (A system has at least one channel; more than four take the general path below.)
        if let Some((lo, hi)) = bounds.filter(|_| n <= MAX_FUSED_CHANNELS) {
            let (rows, step) = (&system.response_flat, system.grid().step_nm());
            let (s, r) = (&mut *values, &mut *residual);
            match n {
                1 => fused_clamp::<1>(s, basis, rows, k, lo, hi, step, target, r),
                2 => fused_clamp::<2>(s, basis, rows, k, lo, hi, step, target, r),
                3 => fused_clamp::<3>(s, basis, rows, k, lo, hi, step, target, r),
                _ => fused_clamp::<4>(s, basis, rows, k, lo, hi, step, target, r),
            }
            return false;
        }
    }
    let update = values.iter_mut().zip(basis);
    match kernel {
        Kernel::Free => update.for_each(|(s, b)| *s += k * b),
        Kernel::NonNegative => update.for_each(|(s, b)| *s = (*s + k * b).max(0.0)),
        Kernel::Box(lo, hi) => update.for_each(|(s, b)| *s = (*s + k * b).clamp(lo, hi)),
        Kernel::Chain => {
            update.for_each(|(s, b)| *s += k * b);
            system.constraint.apply(values, system.grid());
        }
    }
    recompute_residual(system, values, target, residual);
    false
}

/// a·b + c, fused (one rounding) in the clone compiled for FMA, multiplied and added in the others.
/// (`FMA` is a constant of each clone: the test costs nothing at run time.)
macro_rules! mul_add {
    ($a:expr, $b:expr, $c:expr) => {{
        const FMA: bool = multiversion::target::selected_target!().supports_feature_str("fma");
        if FMA {
            $a.mul_add($b, $c)
        } else {
            $a * $b + $c
        }
    }};
}

/// S := S + k·B (the unconstrained update).
#[multiversion(targets("x86_64+avx2+fma"))]
fn add_scaled(values: &mut [f64], basis: &[f64], k: f64) {
    for (s, b) in values.iter_mut().zip(basis) {
        *s = mul_add!(k, *b, *s);
    }
}

/// S := clamp(S + k·B, lo, hi) and r := t − A·S′ in one pass over S, for N channels.
///
/// Per block of [`LANES`] samples: the updated samples, then each channel's lane sums
/// `acc[j][lane] += c_j(λ)·S′(λ)`; the tail of the grid goes into lane 0. Then
/// r_j = t_j − Δλ·(the lanes summed pairwise). Eight lanes, not four: with four, each channel's
/// sum waits on its previous multiply-add every block, and three channels do not fill the time.
/// The clamp is written as two selections, `v > lo ? v : lo` then `v < hi ? v : hi`, which are
/// one instruction per four lanes each; a NaN goes to `lo`, as `max(0, ·)` sends it under S ≥ 0,
/// and for every other value it is `v.clamp(lo, hi)`.
#[multiversion(targets("x86_64+avx2+fma"))]
#[allow(clippy::too_many_arguments)]
fn fused_clamp<const N: usize>(
    values: &mut [f64],
    basis: &[f64],
    rows: &[f64],
    k: f64,
    lo: f64,
    hi: f64,
    step_nm: f64,
    target: &[f64],
    residual: &mut [f64],
) {
    let l = values.len();
    assert!(basis.len() == l && rows.len() == N * l && residual.len() == N);
    let rows: [&[f64]; N] = std::array::from_fn(|j| &rows[j * l..(j + 1) * l]);
    let clamp = |v: f64| {
        let v = if v > lo { v } else { lo };
        if v < hi {
            v
        } else {
            hi
        }
    };
    let mut acc = [[0.0f64; LANES]; N];
    let body = l - l % LANES;
    let blocks = values[..body]
        .chunks_exact_mut(LANES)
        .zip(basis[..body].chunks_exact(LANES));
    for (block, (s, b)) in blocks.enumerate() {
        for lane in 0..LANES {
            s[lane] = clamp(mul_add!(k, b[lane], s[lane]));
        }
        let at = block * LANES;
        for (acc, row) in acc.iter_mut().zip(&rows) {
            let row = &row[at..at + LANES];
            for lane in 0..LANES {
                acc[lane] = mul_add!(s[lane], row[lane], acc[lane]);
            }
        }
    }
    for i in body..l {
        let s = clamp(mul_add!(k, basis[i], values[i]));
        values[i] = s;
        for (acc, row) in acc.iter_mut().zip(&rows) {
            acc[0] = mul_add!(s, row[i], acc[0]);
        }
    }
    for ((r, t), a) in residual.iter_mut().zip(target).zip(&acc) {
        let sum = ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]));
        *r = t - sum * step_nm;
    }
}

/// The lanes of [`fused_clamp`]'s sums: two AVX2 registers per channel.
const LANES: usize = 8;

/// r := t − A·S, from S (all channels in one pass over S when there are few: the same sums as
/// one `integrate` per channel).
pub(crate) fn recompute_residual(
    system: &System,
    values: &[f64],
    target: &[f64],
    residual: &mut [f64],
) {
    let (n, l) = (system.channels(), system.samples());
    let step = system.grid().step_nm();
    if n <= MAX_FUSED_CHANNELS {
        let mut sums = [0.0f64; MAX_FUSED_CHANNELS];
        integrate_rows(values, &system.response_flat, step, &mut sums[..n]);
        for (i, r) in residual.iter_mut().enumerate() {
            *r = target[i] - sums[i];
        }
    } else {
        for (i, r) in residual.iter_mut().enumerate() {
            let curve = &system.response_flat[i * l..(i + 1) * l];
            *r = target[i] - integrate(values, curve, step);
        }
    }
}
