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
//! running sum must be added strictly in order, which no compiler may vectorise), and a clamped
//! step can take two colours at once ([`fused`], for [`super::lockstep`]); with FMA each
//! product is added without rounding it first, so the last bits differ from the reference path's
//! (the tests hold them to 1e-12 relative).

use crate::core::solve::system::{System, BLOCK};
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
            let colour = ColourStep {
                values,
                basis,
                k,
                target,
                residual,
            };
            fused([colour], system, lo, hi);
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
        // (FMA is an x86 feature name: elsewhere, the web's wasm32 among them, the clones
        // multiply and add.)
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        const FMA: bool = multiversion::target::selected_target!().supports_feature_str("fma");
        #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
        const FMA: bool = false;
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

/// The lanes of [`fused_clamp`]'s sums, and the samples of one block of
/// [`System::packed`](System)'s rows: one AVX2 register.
const LANES: usize = BLOCK;

/// One colour's part of a fused step: S, its channel's Base_c, k, t and r (which the step sets).
pub(crate) struct ColourStep<'a> {
    /// S, updated in place.
    pub(crate) values: &'a mut [f64],
    /// Base_c of the channel this colour's step corrects.
    pub(crate) basis: &'a [f64],
    /// The step's k.
    pub(crate) k: f64,
    /// The target t.
    pub(crate) target: &'a [f64],
    /// r = t − A·S′, written by the step.
    pub(crate) residual: &'a mut [f64],
}

/// S := clamp(S + k·Base_c, lo, hi) and r := t − A·S′ for one colour or two ([`fused_clamp`]),
/// under one system of at most [`MAX_FUSED_CHANNELS`] channels.
pub(crate) fn fused<const M: usize>(colours: [ColourStep; M], system: &System, lo: f64, hi: f64) {
    let rows = Rows {
        blocked: &system.packed,
        flat: &system.response_flat,
        step_nm: system.grid().step_nm(),
    };
    if hi < f64::INFINITY {
        by_channels::<M, true>(colours, &rows, system.channels(), lo, hi);
    } else {
        by_channels::<M, false>(colours, &rows, system.channels(), lo, hi);
    }
}

/// [`fused_clamp`] for `n` channels (one to four), with `CAPPED` chosen by [`fused`].
fn by_channels<const M: usize, const CAPPED: bool>(
    colours: [ColourStep; M],
    rows: &Rows,
    n: usize,
    lo: f64,
    hi: f64,
) {
    match n {
        1 => fused_clamp::<1, M, CAPPED>(colours, rows, lo, hi),
        2 => fused_clamp::<2, M, CAPPED>(colours, rows, lo, hi),
        3 => fused_clamp::<3, M, CAPPED>(colours, rows, lo, hi),
        _ => fused_clamp::<4, M, CAPPED>(colours, rows, lo, hi),
    }
}

/// The response as [`fused_clamp`] reads it.
struct Rows<'a> {
    /// [`System::packed`](System)'s blocks.
    blocked: &'a [f64],
    /// Row-major N×L (for the tail).
    flat: &'a [f64],
    /// Δλ.
    step_nm: f64,
}

/// One block of [`LANES`] samples of one colour: s := clamp(s + k·b, lo, hi), then
/// acc[j] += s·r[j] for each channel j, lane by lane.
///
/// The clamp is written as two selections, `v > lo ? v : lo` then `v < hi ? v : hi`, which are
/// one instruction per four lanes each; a NaN goes to `lo`, as `max(0, ·)` sends it under S ≥ 0,
/// and for every other value it is `v.clamp(lo, hi)`.
///
/// `FMA`: the caller's clone has fused multiply-add (each a·b + c rounded once). `CAPPED`: `hi`
/// is finite. When it is +∞ (S ≥ 0) the second selection is left out: after the first, v is a
/// number or +∞, and `v < ∞ ? v : ∞` is v for both, so the result is the same to the bit.
#[inline(always)]
fn block<const N: usize, const FMA: bool, const CAPPED: bool>(
    k: f64,
    (lo, hi): (f64, f64),
    s: &mut [f64],
    b: &[f64],
    r: &[[f64; LANES]; N],
    acc: &mut [[f64; LANES]; N],
) {
    let fma = |a: f64, b: f64, c: f64| if FMA { a.mul_add(b, c) } else { a * b + c };
    let mut v = [0.0f64; LANES];
    for i in 0..LANES {
        let x = fma(k, b[i], s[i]);
        let x = if x > lo { x } else { lo };
        v[i] = if !CAPPED || x < hi { x } else { hi };
    }
    s.copy_from_slice(&v);
    for (acc, row) in acc.iter_mut().zip(r) {
        for i in 0..LANES {
            acc[i] = fma(v[i], row[i], acc[i]);
        }
    }
}

/// S := clamp(S + k·B, lo, hi) and r := t − A·S′ in one pass over S, for M = 1 or 2 colours at
/// once (each with its own channel, k and S) under one system of N channels.
///
/// Per block of [`LANES`] samples the response rows are loaded once and serve both colours;
/// each colour's samples are updated and its channels' lane sums `acc[j][lane] += c_j(λ)·S′(λ)`
/// formed ([`block`]); the tail of the grid goes into lane 0. Then
/// r_j = t_j − Δλ·(the lanes' [`halving_sum`]). A colour does exactly the same arithmetic, in
/// the same order, alone or beside another: its spectrum does not depend on its neighbour, to
/// the last bit.
///
/// Why two: one colour's step waits on its channels' running sums (one multiply-add per block
/// each, each waiting on the last), and reads five registers' worth of data per block for four
/// multiply-adds. A second colour's sums are independent of the first's, so they fill the wait,
/// and it shares the rows' reads.
#[multiversion(targets("x86_64+avx2+fma"))]
fn fused_clamp<const N: usize, const M: usize, const CAPPED: bool>(
    colours: [ColourStep; M],
    rows: &Rows,
    lo: f64,
    hi: f64,
) {
    let l = rows.flat.len() / N;
    let body = l - l % LANES;
    assert!(rows.blocked.len() == N * body && rows.flat.len() == N * l);
    for colour in &colours {
        assert!(colour.values.len() == l && colour.basis.len() == l && colour.residual.len() == N);
    }
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    const FMA: bool = multiversion::target::selected_target!().supports_feature_str("fma");
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    const FMA: bool = false;
    let bounds = (lo, hi);
    let blocks = rows
        .blocked
        .chunks_exact(N * LANES)
        .map(|r| -> [[f64; LANES]; N] {
            std::array::from_fn(|j| std::array::from_fn(|i| r[j * LANES + i]))
        });
    let mut colours = colours;
    let mut accs = [[[0.0f64; LANES]; N]; M];
    match colours.as_mut_slice() {
        [one] => {
            let mut acc = [[0.0f64; LANES]; N];
            let s = one.values[..body].chunks_exact_mut(LANES);
            let b = one.basis[..body].chunks_exact(LANES);
            for ((s, b), r) in s.zip(b).zip(blocks) {
                block::<N, FMA, CAPPED>(one.k, bounds, s, b, &r, &mut acc);
            }
            accs[0] = acc;
        }
        [one, two] => {
            let (mut acc1, mut acc2) = ([[0.0f64; LANES]; N], [[0.0f64; LANES]; N]);
            let s1 = one.values[..body].chunks_exact_mut(LANES);
            let b1 = one.basis[..body].chunks_exact(LANES);
            let s2 = two.values[..body].chunks_exact_mut(LANES);
            let b2 = two.basis[..body].chunks_exact(LANES);
            for ((((s1, b1), s2), b2), r) in s1.zip(b1).zip(s2).zip(b2).zip(blocks) {
                block::<N, FMA, CAPPED>(one.k, bounds, s1, b1, &r, &mut acc1);
                block::<N, FMA, CAPPED>(two.k, bounds, s2, b2, &r, &mut acc2);
            }
            accs[0] = acc1;
            accs[1] = acc2;
        }
        _ => unreachable!("one colour or two"),
    }
    for (colour, acc) in colours.iter_mut().zip(accs.iter_mut()) {
        for i in body..l {
            let x = mul_add!(colour.k, colour.basis[i], colour.values[i]);
            let x = if x > lo { x } else { lo };
            let s = if x < hi { x } else { hi };
            colour.values[i] = s;
            for (j, acc) in acc.iter_mut().enumerate() {
                acc[0] = mul_add!(s, rows.flat[j * l + i], acc[0]);
            }
        }
        for ((r, t), a) in colour
            .residual
            .iter_mut()
            .zip(colour.target)
            .zip(acc.iter())
        {
            *r = t - halving_sum(*a) * rows.step_nm;
        }
    }
}

/// The sum of the lanes by halving: lane i + lane i + W/2 for W = LANES, LANES/2, …, 2.
#[inline(always)]
fn halving_sum(mut a: [f64; LANES]) -> f64 {
    let mut width = LANES;
    while width > 1 {
        width /= 2;
        for i in 0..width {
            a[i] += a[i + width];
        }
    }
    a[0]
}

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
