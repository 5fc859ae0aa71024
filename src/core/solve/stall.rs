//! The cycle's stall rule, on its own: a pure function of the residual norms at the ends of the
//! sweeps, so that each boundary of the rule can be tested (the window length, the least progress,
//! the projection against the step cap).
//!
//! At the end of sweep m (a sweep is N steps) with residual norms r₀ (before the first step),
//! r₁, …, r_m and a window of w sweeps:
//!
//! ```text
//!     best_before = min(r₀, …, r_{m−w})          (kept as a running minimum: O(1) per sweep)
//!     recent      = min(r_{m−w+1}, …, r_m)       (kept with where it is: O(1) per sweep but
//!                                                 when that leaves the window, then O(w))
//!     no progress   ⇔  recent > best_before · (1 − p)            p = the least progress
//!     too slow      ⇔  ρ = (recent / best_before)^(1/w) < 1  and  log(τ/recent) / log ρ > sweeps left
//! ```
//!
//! τ is the tolerance's bound on ‖t − achieved‖. Nothing is judged before the window is full
//! (m < w). "Too slow" is the geometric projection: at the window's rate ρ per sweep, reaching τ
//! needs log(τ/recent)/log ρ more sweeps; more than the step cap leaves means the cap would end
//! the run with the target still missed, so it stops now. Most sweeps are far from that line; a
//! bound without logarithms settles them (`surely_in_time`), and only the rest compute it.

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
}

impl SweepHistory {
    /// A history holding r₀, the residual norm before the first step.
    pub fn new(initial_norm: f64) -> Self {
        let mut history = Self {
            // (Room for the sweeps of most runs, so that few grow it.)
            norms: Vec::with_capacity(64),
            best_before_window: f64::INFINITY,
            recent: (f64::INFINITY, 0),
        };
        history.reset(initial_norm);
        history
    }

    /// Empties the history for a new run from `initial_norm` (keeping its room).
    pub fn reset(&mut self, initial_norm: f64) {
        self.norms.clear();
        self.best_before_window = f64::INFINITY;
        self.recent = (f64::INFINITY, 0);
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
    /// `sweeps_left` is how many sweeps the step cap still allows.
    pub fn end_sweep(&mut self, norm: f64, rule: &StallRule, sweeps_left: f64) -> SweepVerdict {
        let w = rule.window_sweeps;
        self.push(norm, w);
        let len = self.norms.len();
        if len <= w {
            return SweepVerdict::GoOn;
        }
        // r_{m−w} has just left the window (len − 1 = m).
        self.best_before_window = self.best_before_window.min(self.norms[len - 1 - w]);
        let recent = self.recent.0;
        if recent > self.best_before_window * (1.0 - rule.min_progress) {
            return SweepVerdict::NoProgress;
        }
        if rule.threshold > 0.0
            && recent < self.best_before_window
            && surely_in_time(
                recent,
                self.best_before_window,
                rule.threshold,
                w,
                sweeps_left,
            )
        {
            return SweepVerdict::GoOn;
        }
        // log ρ = log(recent / best_before) / w: the rate's logarithm without the power (the
        // rule runs at the end of every sweep, and a power is two logarithms' work).
        let log_rate = (recent / self.best_before_window).ln() / w as f64;
        if rule.threshold > 0.0 && log_rate < 0.0 {
            let sweeps_needed = (rule.threshold / recent).ln() / log_rate;
            if sweeps_needed > sweeps_left {
                return SweepVerdict::TooSlow;
            }
        }
        SweepVerdict::GoOn
    }
}

/// Whether the projection surely ends in time, judged without a logarithm (the rule runs at the end
/// of every sweep, and its two logarithms are a good part of a short sweep's work).
///
/// With x = recent/τ > 1 and q = recent/best_before < 1 the projection needs
/// n = w·ln x / ln(1/q) sweeps. Bounds that need no logarithm: x = m·2ᵉ with 1 ≤ m < 2 gives
/// ln x < (e + 1)·ln 2, and ln(1/q) ≥ 1 − q. So (e + 1)·ln 2·w ≤ (1 − q)·sweeps_left proves
/// n < sweeps_left. A margin of 1e-9 covers the rounding of the rule's own floating-point
/// result (whose relative error is below 1e-12 while 1 − q ≥ 1e-6, the only case taken here);
/// anything else is left to the exact computation, so the verdict is always the exact rule's.
fn surely_in_time(
    recent: f64,
    best_before: f64,
    threshold: f64,
    w: usize,
    sweeps_left: f64,
) -> bool {
    let x = recent / threshold;
    let q = recent / best_before;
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
                        if super::surely_in_time(recent, best, threshold, w, left) {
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
        norms.iter().map(|&r| h.end_sweep(r, rule, 1e12)).collect()
    }

    /// The verdict on the last of `norms` (after r₀ = 1) when `sweeps_left` remain; the sweeps
    /// before it have plenty.
    fn last_verdict(rule: &StallRule, norms: &[f64], sweeps_left: f64) -> SweepVerdict {
        let mut h = SweepHistory::new(1.0);
        let (last, before) = norms.split_last().unwrap();
        for &r in before {
            assert_eq!(h.end_sweep(r, rule, 1e9), SweepVerdict::GoOn);
        }
        h.end_sweep(*last, rule, sweeps_left)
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
}
