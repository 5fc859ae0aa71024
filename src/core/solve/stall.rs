//! The cycle's stall rule, on its own: a pure function of the residual norms at the ends of the
//! sweeps and of how far the colour moved in the last one, so that each boundary of the rule can be
//! tested (the window length, the least progress, the projection against the step cap, a transient).
//!
//! At the end of sweep m (a sweep is N steps) with residual norms r₀ (before the first step),
//! r₁, …, r_m, a window of w sweeps and the colour's move over the sweep d_m = ‖r⃗_m − r⃗_{m−1}‖:
//!
//! ```text
//!     best_before = min(r₀, …, r_{m−w})          (kept as a running minimum: O(1) per sweep)
//!     recent      = min(r_{m−w+1}, …, r_m)       (kept with where it is: O(1) per sweep but
//!                                                 when that leaves the window, then O(w))
//!     q           = min(recent / best_before, r_m / r_{m−w})     the window's progress: against
//!                   the best before it, or its own trend, whichever is faster
//!     in time     ⇔  q < 1  and  w·log(τ/recent) / log q ≤ sweeps left     (ρ = q^(1/w) per sweep)
//!     no progress ⇔  recent > best_before · (1 − p)                  p = the least progress
//!     moving      ⇔  d_m > p · r_m,  r_m < r₀  and the best residual is less than 10·w sweeps old
//!
//!     rising      ⇔  r_m ≥ r_{m−w}                               the window climbs
//!
//!     in time                                → go on (a steady decline, however slow, that the
//!                                              cap lets finish)
//!     moving, and no progress or rising      → go on (a transient: the colour travels while ‖r‖
//!                                              rises or wanders)
//!     no progress                            → stalled (no progress)
//!     progress, not in time                  → stalled (too slow)
//! ```
//!
//! τ is the tolerance's bound on ‖t − achieved‖. Nothing is judged before the window is full
//! (m < w). "In time" is the geometric projection: at the window's rate ρ per sweep, reaching τ
//! needs log(τ/recent)/log ρ more sweeps; more than the step cap leaves means the cap would end the
//! run with the target still missed. Most sweeps are far from that line; a bound without logarithms
//! settles them (`surely_in_time`), and only the rest compute it.
//!
//! Why the two rates and the transient (issue 36): from XYZ, the smooth preset's cycle on a grey
//! falls for 29 sweeps, rises by 14 % over the next 20 while the colour still moves by 0.55 % of
//! the residual per sweep, and then falls steadily at 0.75 % per sweep to converge after 966
//! sweeps. The rule of a window against the best before it stopped it as stalled at sweep 49
//! (where the fallback then wrote a vertex of the metamer set), and would have stopped it again
//! when it first dipped below its old best, where the window's progress against that best is nil
//! but its own trend is the steady rate. A true stall stops moving (its iterate settles on a
//! point the constraint holds); a colour that keeps travelling without a new best for 10·w
//! sweeps is stopped too.

/// What the stall rule says at the end of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepVerdict {
    /// Enough progress (or the window is not full yet): go on.
    GoOn,
    /// The best residual of the window is not below the best before it by the least progress.
    NoProgress,
    /// Progress, but at the window's rate the tolerance lies beyond the step cap.
    TooSlow,
}

/// The stall rule's parameters ([`crate::core::solve::settings::SolverSettings`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallRule {
    /// w, the window in sweeps (≥ 1).
    pub window_sweeps: usize,
    /// p, the least relative decrease of the best residual over a window, in [0, 1).
    pub min_progress: f64,
    /// τ, the bound on the residual norm that counts as converged.
    pub threshold: f64,
}

/// The residual norms at the ends of the sweeps so far, and the best before the current window.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepHistory {
    norms: Vec<f64>,
    best_before_window: f64,
    /// The minimum of the last w norms (fewer while there are fewer), and the index in `norms`
    /// of its latest occurrence ([`SweepHistory::push`]).
    recent: (f64, usize),
    /// The least norm so far and the index of its first occurrence (how old the best is).
    best: (f64, usize),
}

impl SweepHistory {
    /// A history holding r₀, the residual norm before the first step.
    pub fn new(initial_norm: f64) -> Self {
        let mut history = Self {
            // (Room for the sweeps of most runs, so that few grow it.)
            norms: Vec::with_capacity(64),
            best_before_window: f64::INFINITY,
            recent: (f64::INFINITY, 0),
            best: (f64::INFINITY, 0),
        };
        history.reset(initial_norm);
        history
    }

    /// Empties the history for a new run from `initial_norm` (keeping its room).
    pub fn reset(&mut self, initial_norm: f64) {
        self.norms.clear();
        self.best_before_window = f64::INFINITY;
        self.recent = (f64::INFINITY, 0);
        self.best = (initial_norm, 0);
        // (The window's length does not matter while only r₀ is in it.)
        self.push(initial_norm, 1);
    }

    /// Appends a norm and keeps `recent` the window's minimum, as
    /// `fold(∞, f64::min)` over the last w norms gives it (a NaN is never the minimum; a window
    /// of NaNs gives ∞). A new norm at or below the minimum takes its place. Otherwise the
    /// minimum stands while its index is still in the window, and is found again by a scan
    /// when it has left. Residual norms mostly fall from sweep to sweep, so the scan is rare.
    fn push(&mut self, norm: f64, w: usize) {
        self.norms.push(norm);
        let len = self.norms.len();
        let start = len.saturating_sub(w);
        if norm <= self.recent.0 {
            self.recent = (norm, len - 1);
        } else if self.recent.1 < start {
            self.recent = self.norms[start..].iter().enumerate().fold(
                (f64::INFINITY, len - 1),
                |(min, at), (i, &v)| if v <= min { (v, start + i) } else { (min, at) },
            );
        }
    }

    /// Records `norm`, the residual norm at the end of a sweep, and judges progress (module doc);
    /// `moved` is d_m, how far the colour moved over the sweep (‖r⃗_m − r⃗_{m−1}‖), and
    /// `sweeps_left` how many sweeps the step cap still allows.
    pub fn end_sweep(
        &mut self,
        norm: f64,
        moved: f64,
        rule: &StallRule,
        sweeps_left: f64,
    ) -> SweepVerdict {
        let w = rule.window_sweeps;
        self.push(norm, w);
        let len = self.norms.len();
        if norm < self.best.0 {
            self.best = (norm, len - 1);
        }
        if len <= w {
            return SweepVerdict::GoOn;
        }
        // r_{m−w} has just left the window (len − 1 = m).
        let leaving = self.norms[len - 1 - w];
        self.best_before_window = self.best_before_window.min(leaving);
        let recent = self.recent.0;
        let q = (recent / self.best_before_window).min(norm / leaving);
        if rule.threshold > 0.0 && q < 1.0 && in_time(recent, q, rule.threshold, w, sweeps_left) {
            return SweepVerdict::GoOn;
        }
        let no_progress = recent > self.best_before_window * (1.0 - rule.min_progress);
        // A transient: the colour still travels, below where it started (above it, the run went
        // the wrong way), with a best at most 10 windows old, and either no progress or a rise
        // over the window (the best at the window's start, ‖r‖ climbing since: a decline too
        // slow for the cap is no transient).
        let transient = (no_progress || norm >= leaving)
            && moved > rule.min_progress * norm
            && norm < self.norms[0]
            && len - 1 - self.best.1 < TRANSIENT_WINDOWS * w;
        if transient {
            SweepVerdict::GoOn
        } else if no_progress {
            SweepVerdict::NoProgress
        } else if rule.threshold > 0.0 {
            SweepVerdict::TooSlow
        } else {
            SweepVerdict::GoOn
        }
    }
}

/// How many windows a moving colour may go without a new best residual (module doc: `moving`).
pub const TRANSIENT_WINDOWS: usize = 10;

/// Whether τ is reached within `sweeps_left` at the window's progress q < 1 over w sweeps
/// (module doc: `in time`), the shortcut first.
fn in_time(recent: f64, q: f64, threshold: f64, w: usize, sweeps_left: f64) -> bool {
    if surely_in_time(recent, q, threshold, w, sweeps_left) {
        return true;
    }
    // log ρ = log q / w: the rate's logarithm without the power (the rule runs at the end of
    // every sweep, and a power is two logarithms' work).
    let log_rate = q.ln() / w as f64;
    log_rate < 0.0 && (threshold / recent).ln() / log_rate <= sweeps_left
}

/// Whether the projection surely ends in time, judged without a logarithm (the rule runs at the end
/// of every sweep, and its two logarithms are a good part of a short sweep's work).
///
/// With x = recent/τ > 1 and the window's progress q < 1 the projection needs
/// n = w·ln x / ln(1/q) sweeps. Bounds that need no logarithm: x = m·2ᵉ with 1 ≤ m < 2 gives
/// ln x < (e + 1)·ln 2, and ln(1/q) ≥ 1 − q. So (e + 1)·ln 2·w ≤ (1 − q)·sweeps_left proves
/// n < sweeps_left. A margin of 1e-9 covers the rounding of the rule's own floating-point
/// result (whose relative error is below 1e-12 while 1 − q ≥ 1e-6, the only case taken here);
/// anything else is left to the exact computation, so the verdict is always the exact rule's.
fn surely_in_time(recent: f64, q: f64, threshold: f64, w: usize, sweeps_left: f64) -> bool {
    let x = recent / threshold;
    // Normal, finite and above 1 (recent > τ); an exponent from the bits (x > 1 is normal).
    if !(x > 1.0 && x < 2f64.powi(1000) && q > 0.0 && q <= 1.0 - 1e-6) {
        return false;
    }
    let e = ((x.to_bits() >> 52) & 0x7ff) as f64 - 1023.0;
    (e + 1.0) * std::f64::consts::LN_2 * w as f64 <= (1.0 - q) * sweeps_left * (1.0 - 1e-9)
}

/// The sweeps a step cap still allows after `steps` steps of N = `channels` each:
/// (max_steps − steps) / N, fractional (the projection compares it with a real number of sweeps).
pub fn sweeps_left(max_steps: usize, steps: usize, channels: usize) -> f64 {
    max_steps.saturating_sub(steps) as f64 / channels as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule's exact "too slow" test, written out again with both logarithms.
    fn exact_too_slow(recent: f64, best: f64, threshold: f64, w: usize, left: f64) -> bool {
        let log_rate = (recent / best).ln() / w as f64;
        threshold > 0.0 && log_rate < 0.0 && (threshold / recent).ln() / log_rate > left
    }

    #[test]
    fn the_shortcut_never_overrules_the_exact_projection() {
        // Wherever the shortcut says "in time", the exact projection says "not too slow": over
        // residuals, rates and sweeps left from tight to generous, on a grid that crosses the
        // boundary many times.
        let mut taken = 0;
        for i in 0..200 {
            let x = 1.0 + 10f64.powf(i as f64 * 0.08 - 3.0); // recent / τ: 1.001 … 1e13
            for j in 0..120 {
                let q = 1.0 - 10f64.powf(-(j as f64) * 0.06); // 0 … 1 − 1e-7
                for left in [1.0, 3.0, 10.0, 33.3, 100.0, 1e3, 3.3e4, 1e6] {
                    for w in [1, 5, 20] {
                        let threshold = 1e-7;
                        let recent = x * threshold;
                        let best = recent / q;
                        if super::surely_in_time(recent, q, threshold, w, left) {
                            taken += 1;
                            assert!(
                                !exact_too_slow(recent, best, threshold, w, left),
                                "x {x} q {q} left {left} w {w}"
                            );
                        }
                    }
                }
            }
        }
        // …and it is taken often enough to matter.
        assert!(taken > 50_000, "{taken} of 576 000");
    }

    #[test]
    fn the_sweeps_left_are_the_steps_left_over_the_channels() {
        assert_eq!(sweeps_left(300, 30, 3), 90.0);
        assert_eq!(sweeps_left(100, 99, 4), 0.25);
        assert_eq!(sweeps_left(10, 10, 3), 0.0);
    }

    fn rule(window_sweeps: usize, min_progress: f64) -> StallRule {
        StallRule {
            window_sweeps,
            min_progress,
            threshold: 0.0,
        }
    }

    /// The verdicts for r₀ = `start` followed by `norms`, with plenty of sweeps left.
    fn verdicts(start: f64, norms: &[f64], rule: &StallRule) -> Vec<SweepVerdict> {
        let mut h = SweepHistory::new(start);
        norms
            .iter()
            .map(|&r| h.end_sweep(r, 0.0, rule, 1e12))
            .collect()
    }

    /// The verdict on the last of `norms` (after r₀ = 1) when `sweeps_left` remain; the sweeps
    /// before it have plenty.
    fn last_verdict(rule: &StallRule, norms: &[f64], sweeps_left: f64) -> SweepVerdict {
        let mut h = SweepHistory::new(1.0);
        let (last, before) = norms.split_last().unwrap();
        for &r in before {
            assert_eq!(h.end_sweep(r, 0.0, rule, 1e9), SweepVerdict::GoOn);
        }
        h.end_sweep(*last, 0.0, rule, sweeps_left)
    }

    use SweepVerdict::{GoOn, NoProgress, TooSlow};

    #[test]
    fn the_kept_window_minimum_is_the_scanned_one_after_every_sweep() {
        // Falling, rising, flat, repeated and NaN norms, for windows of 1 to 7 sweeps: after
        // every push, `recent` is the minimum a scan of the window gives.
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(12345);
        let mut next = || rng.random::<f64>();
        let mut checked = 0;
        for w in 1..=7 {
            for run in 0..40 {
                let mut h = SweepHistory::new(1.0);
                let mut norm = 1.0;
                for m in 0..60 {
                    let u = next();
                    norm = match run % 4 {
                        0 => norm * (0.5 + 0.6 * u),  // mostly falling
                        1 => 0.1 * (u * 8.0).floor(), // few values: ties
                        2 if u < 0.1 => f64::NAN,     // a NaN now and then
                        _ => u,                       // anywhere
                    };
                    h.push(norm, w);
                    let len = h.norms.len();
                    let scanned = h.norms[len.saturating_sub(w)..]
                        .iter()
                        .fold(f64::INFINITY, |a, &v| a.min(v));
                    assert_eq!(
                        h.recent.0.to_bits(),
                        scanned.to_bits(),
                        "w {w} run {run} sweep {m}"
                    );
                    assert!(
                        h.recent.1 + w >= len,
                        "w {w} run {run} sweep {m}: index in the window"
                    );
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 7 * 40 * 60);
    }

    #[test]
    fn nothing_is_judged_before_the_window_is_full() {
        // Flat residuals stall, but only once w sweeps have followed r₀.
        assert_eq!(
            verdicts(1.0, &[1.0, 1.0, 1.0], &rule(3, 0.1)),
            [GoOn, GoOn, NoProgress]
        );
        assert_eq!(
            verdicts(1.0, &[1.0, 1.0], &rule(1, 0.1)),
            [NoProgress, NoProgress]
        );
    }

    #[test]
    fn the_least_progress_is_a_strict_bound_on_the_window_best() {
        // best_before = 1, p = 0.25: a window best of exactly 0.75 is progress, just above is not.
        let r = rule(2, 0.25);
        assert_eq!(verdicts(1.0, &[0.9, 0.75], &r), [GoOn, GoOn]);
        assert_eq!(verdicts(1.0, &[0.9, 0.750_000_1], &r), [GoOn, NoProgress]);
        // The window's best counts, not its last value.
        assert_eq!(verdicts(1.0, &[0.7, 0.8], &r), [GoOn, GoOn]);
        // p = 0: only a rise is no progress.
        assert_eq!(verdicts(1.0, &[1.0], &rule(1, 0.0)), [GoOn]);
        assert_eq!(verdicts(1.0, &[1.000_001], &rule(1, 0.0)), [NoProgress]);
    }

    #[test]
    fn the_best_before_the_window_is_the_minimum_of_everything_older() {
        // w = 2. After r₄ the window is (r₃, r₄) and best_before = min(r₀, r₁, r₂) = r₁ = 0.5,
        // so the window best 0.449 is more than 10 % below it: progress at p = 0.1, not at 0.11.
        let norms = [0.5, 0.6, 0.449, 0.449];
        assert_eq!(
            verdicts(1.0, &norms, &rule(2, 0.1)),
            [GoOn, GoOn, GoOn, GoOn]
        );
        assert_eq!(
            verdicts(1.0, &norms, &rule(2, 0.11)),
            [GoOn, GoOn, NoProgress, NoProgress]
        );
        // A rise after the best keeps the old best as the bar (the running minimum does not
        // forget): after r₄, best_before = min(1, 0.5, 2) = 0.5, and 0.48 > 0.5·0.95.
        let norms = [0.5, 2.0, 2.0, 0.48];
        assert_eq!(
            verdicts(1.0, &norms, &rule(2, 0.05)),
            [GoOn, GoOn, NoProgress, NoProgress]
        );
    }

    #[test]
    fn the_window_length_decides_which_sweeps_are_recent() {
        // r = 1, 0.5, 0.5, 0.5: with w = 2 the window (0.5, 0.5) is compared with best_before
        // = min(1, 0.5) = 0.5 and stalls; with w = 3 it is compared with 1 and goes on.
        let norms = [0.5, 0.5, 0.5];
        assert_eq!(
            verdicts(1.0, &norms, &rule(2, 0.1)),
            [GoOn, GoOn, NoProgress]
        );
        assert_eq!(verdicts(1.0, &norms, &rule(3, 0.1)), [GoOn, GoOn, GoOn]);
    }

    #[test]
    fn a_rate_that_cannot_reach_the_tolerance_in_the_sweeps_left_is_too_slow() {
        // w = 1, r halves each sweep: ρ = 1/2. From 0.25 to τ = 2⁻¹⁰ takes exactly 8 sweeps.
        let rule = StallRule {
            window_sweeps: 1,
            min_progress: 0.1,
            threshold: 2f64.powi(-10),
        };
        let at = |sweeps_left: f64| last_verdict(&rule, &[0.5, 0.25], sweeps_left);
        assert_eq!(at(8.0 + 1e-6), GoOn);
        assert_eq!(
            at(8.0),
            GoOn,
            "8 sweeps needed, 8 left: the cap is not yet in the way"
        );
        assert_eq!(at(8.0 - 1e-6), TooSlow);
        // A tolerance of 0 (never met) makes no projection.
        let exact = StallRule {
            threshold: 0.0,
            ..rule
        };
        assert_eq!(last_verdict(&exact, &[0.5, 0.25], 0.0), GoOn);
    }

    #[test]
    fn the_rate_is_per_sweep_over_the_whole_window() {
        // w = 2, r₀ = 1, then 0.5, 0.25: best_before = 1, recent = 0.25, ρ = 0.25^(1/2) = 0.5.
        // From 0.25 to τ = 2⁻¹⁰ at ρ = 0.5 takes 8 sweeps (at ρ = 0.25, the rate of a window of
        // one, it would take 4).
        let rule = StallRule {
            window_sweeps: 2,
            min_progress: 0.1,
            threshold: 2f64.powi(-10),
        };
        let at = |sweeps_left: f64| last_verdict(&rule, &[0.5, 0.25], sweeps_left);
        assert_eq!(at(8.0), GoOn);
        assert_eq!(at(7.9), TooSlow);
    }

    /// The verdicts for r₀ = 1 followed by `norms`, each sweep moving the colour by `moved`·r_m,
    /// with τ and the sweeps left given.
    fn moving_verdicts(
        norms: &[f64],
        moved: f64,
        rule: &StallRule,
        left: f64,
    ) -> Vec<SweepVerdict> {
        let mut h = SweepHistory::new(1.0);
        norms
            .iter()
            .map(|&r| h.end_sweep(r, moved * r, rule, left))
            .collect()
    }

    #[test]
    fn a_slow_steady_decline_that_the_cap_lets_finish_goes_on() {
        // ρ = 0.99997 per sweep: over a window of 20 the best falls by 0.06 %, less than the least
        // progress p = 0.1 %. From 1 to τ = 0.5 that takes ln 2 / 3e-5 ≈ 23 105 sweeps: with
        // 30 000 left it goes on (it was stopped as "no progress"), with 20 000 it is too slow
        // for the cap and stops as such.
        let rule = StallRule {
            window_sweeps: 20,
            min_progress: 1e-3,
            threshold: 0.5,
        };
        let norms: Vec<f64> = (1..=60).map(|m| 0.99997f64.powi(m)).collect();
        assert!(moving_verdicts(&norms, 0.0, &rule, 3e4)
            .iter()
            .all(|v| *v == GoOn));
        assert_eq!(moving_verdicts(&norms, 0.0, &rule, 2e4)[20], NoProgress);
        // A decline of p or more per window that the cap cannot let finish is too slow.
        let fast: Vec<f64> = (1..=30).map(|m| 0.999f64.powi(m)).collect();
        assert_eq!(moving_verdicts(&fast, 0.0, &rule, 100.0)[20], TooSlow);
    }

    /// The shape of the preset's grey from XYZ (module doc): a fall, a rise of 14 % over 20
    /// sweeps, then a steady fall; the colour moves by ≥ 0.55 % of ‖r‖ per sweep throughout.
    fn fall_bump_fall() -> Vec<f64> {
        let mut norms: Vec<f64> = (1..=29).map(|m| 0.9f64.powi(m)).collect();
        let low = norms[28];
        norms.extend((1..=20).map(|m| low * (1.0 + 0.007 * m as f64)));
        let high = *norms.last().unwrap();
        norms.extend((1..=200).map(|m| high * 0.9925f64.powi(m)));
        norms
    }

    #[test]
    fn a_transient_rise_while_the_colour_moves_is_not_a_stall() {
        let rule = StallRule {
            window_sweeps: 20,
            min_progress: 1e-3,
            threshold: 1e-6,
        };
        let norms = fall_bump_fall();
        // Moving by 0.55 % per sweep: it goes on through the rise, and past its old best
        // (where the window's trend, not the old best, gives the rate).
        let v = moving_verdicts(&norms, 5.5e-3, &rule, 3e4);
        assert!(
            v.iter().all(|v| *v == GoOn),
            "{:?}",
            v.iter().position(|v| *v != GoOn)
        );
        // A colour that has stopped moving stalls in the rise, as before.
        let still = moving_verdicts(&norms, 0.0, &rule, 3e4);
        assert_eq!(still.iter().position(|v| *v != GoOn), Some(48));
        assert_eq!(still[48], NoProgress);
        // Moving by p·‖r‖ per sweep or less is not moving.
        let v = moving_verdicts(&norms, 1e-3, &rule, 3e4);
        assert_eq!(v[48], NoProgress);
    }

    #[test]
    fn a_colour_that_travels_without_a_new_best_for_ten_windows_stalls() {
        // A limit cycle: the residual wanders between 0.5 and 0.6 for ever, the colour moving.
        let rule = StallRule {
            window_sweeps: 5,
            min_progress: 1e-3,
            threshold: 1e-6,
        };
        let mut norms = vec![0.5];
        norms.extend((1..200).map(|m| 0.55 + 0.05 * (m as f64).sin()));
        let v = moving_verdicts(&norms, 0.1, &rule, 1e9);
        let first = v.iter().position(|v| *v != GoOn).unwrap();
        assert_eq!(v[first], NoProgress);
        // The best (0.5, sweep 1) is 10·w = 50 sweeps old at sweep 51; until then it goes on, and
        // after it stops within a period of the wander (2π sweeps: in its falling half the
        // window's own trend projects in time).
        let sweep = first + 1;
        assert!((51..=51 + 7).contains(&sweep), "stopped at sweep {sweep}");
    }

    #[test]
    fn a_rise_just_after_the_best_is_a_transient_too_but_a_slow_decline_is_not() {
        // w = 3: the best 0.2399 opens the window, then ‖r‖ climbs to 0.26 above the 0.25 that
        // left it. Against the best before (0.25) that is 4 % progress, too slow for 10 sweeps
        // to reach τ; a moving colour goes on, a still one is too slow.
        let rule = StallRule {
            window_sweeps: 3,
            min_progress: 1e-3,
            threshold: 1e-9,
        };
        let norms = [0.5, 0.25, 0.2399, 0.245, 0.26];
        assert_eq!(moving_verdicts(&norms, 0.01, &rule, 10.0)[4], GoOn);
        assert_eq!(moving_verdicts(&norms, 0.0, &rule, 10.0)[4], TooSlow);
        // A steady decline, moving by its own 4 % per sweep, that the cap cannot let finish
        // stays too slow: it is no transient.
        let decline: Vec<f64> = (1..=6).map(|m| 0.96f64.powi(m)).collect();
        assert_eq!(moving_verdicts(&decline, 0.04, &rule, 10.0)[5], TooSlow);
    }
}
