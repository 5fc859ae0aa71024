//! "Nice" ticks for an axis (1, 2 or 5 times a power of ten) and their labels.

/// Tick positions along one axis: multiples of `step`, which is 1, 2 or 5 times a power of ten.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// The spacing; 0 when there are no ticks.
    pub step: f64,
    /// The ticks inside the range, increasing.
    pub values: Vec<f64>,
}

/// At most `max_count + 1` "nice" ticks covering `[lo, hi]` (swapped if `lo > hi`): the smallest
/// step of 1, 2 or 5 × 10^k that is at least `(hi − lo) / max_count`, and every multiple of it in
/// the range, ends included.
///
/// A zero-width range gets the one tick `lo`, with the step 10^⌊log10 |lo|⌋ (1 for 0) so that its
/// label has the right precision. A non-finite end, or `max_count` 0, gives no ticks.
pub fn nice_ticks(lo: f64, hi: f64, max_count: usize) -> Ticks {
    let none = Ticks {
        step: 0.0,
        values: Vec::new(),
    };
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let span = hi - lo;
    if !span.is_finite() || max_count == 0 {
        return none;
    }
    if span == 0.0 {
        let exp = if lo == 0.0 {
            0
        } else {
            lo.abs().log10().floor() as i32
        };
        return Ticks {
            step: 10f64.powi(exp),
            values: vec![lo],
        };
    }
    let raw = span / max_count as f64;
    let exp = raw.log10().floor() as i32;
    let base = 10f64.powi(exp);
    let mantissa = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m| m * base >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0);
    let step = mantissa * base;
    let (first, last) = ((lo / step).ceil(), (hi / step).floor());
    if !(first.is_finite() && last.is_finite()) || last - first > 10.0 * max_count as f64 {
        return none;
    }
    // k · m / 10^-e rather than k · step, so that 0.1-steps land on 0.3 and not 0.30000000000000004.
    let at = |k: f64| {
        let v = if exp < 0 {
            k * mantissa / 10f64.powi(-exp)
        } else {
            k * mantissa * 10f64.powi(exp)
        };
        if v == 0.0 {
            0.0 // never -0
        } else {
            v
        }
    };
    let values = (0..=(last - first) as i64)
        .map(|i| at(first + i as f64))
        .filter(|v| (lo..=hi).contains(v))
        .collect();
    Ticks { step, values }
}

/// Ticks for an axis of log10 values: whole decades (a step of 1, 2, 5… decades) when the range
/// spans at least two, else [`nice_ticks`] within the decade.
pub(super) fn log_ticks(lo: f64, hi: f64, max_count: usize) -> Ticks {
    let span = (hi - lo).abs();
    if span >= 2.0 {
        nice_ticks(lo, hi, max_count.min(span.floor() as usize).max(1))
    } else {
        nice_ticks(lo, hi, max_count)
    }
}

/// The label of a tick at `value` on an axis whose ticks are `step` apart: as many decimals as
/// the step needs, in exponent form for very large or small numbers; on a log10 axis, the power
/// of ten (`1e-3`) for whole decades, else 10^value to two digits (`6.3e-4`).
pub(super) fn tick_label(value: f64, step: f64, log10: bool) -> String {
    let step_exp = if step > 0.0 {
        step.log10().floor() as i32
    } else {
        0
    };
    if log10 {
        if value.fract() == 0.0 {
            return format!("1e{}", value as i64);
        }
        let power = 10f64.powf(value);
        if power.is_finite() && power > 0.0 {
            return format!("{power:.1e}");
        }
        return format!("1e{value}");
    }
    if value == 0.0 {
        return "0".to_string();
    }
    let magnitude = value.abs();
    if (1e-4..1e6).contains(&magnitude) && step_exp >= -4 {
        format!("{value:.*}", (-step_exp).max(0) as usize)
    } else {
        let value_exp = magnitude.log10().floor() as i32;
        format!("{value:.*e}", (value_exp - step_exp).max(0) as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ticks(lo: f64, hi: f64, n: usize) -> (f64, Vec<f64>) {
        let t = nice_ticks(lo, hi, n);
        (t.step, t.values)
    }

    #[test]
    fn ticks_of_familiar_ranges() {
        assert_eq!(
            ticks(0.0, 1.0, 5),
            (0.2, vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
        );
        assert_eq!(
            ticks(0.0, 1.0, 10),
            (
                0.1,
                vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
            )
        );
        assert_eq!(
            ticks(380.0, 780.0, 5),
            (100.0, vec![400.0, 500.0, 600.0, 700.0])
        );
        assert_eq!(
            ticks(380.0, 780.0, 8),
            (
                50.0,
                vec![400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0, 750.0]
            )
        );
        assert_eq!(ticks(-3.2, 0.1, 5), (1.0, vec![-3.0, -2.0, -1.0, 0.0]));
        assert_eq!(
            ticks(-3.2, 0.1, 10),
            (0.5, vec![-3.0, -2.5, -2.0, -1.5, -1.0, -0.5, 0.0])
        );
        assert_eq!(ticks(1.0, 0.0, 5), ticks(0.0, 1.0, 5), "a reversed range");
        assert!(ticks(0.0, 1.0, 5)
            .1
            .iter()
            .all(|v| v.to_bits() != (-0.0f64).to_bits()));
    }

    #[test]
    fn ticks_of_degenerate_ranges() {
        assert_eq!(ticks(3.0, 3.0, 5), (1.0, vec![3.0]));
        assert_eq!(ticks(0.0, 0.0, 5), (1.0, vec![0.0]));
        assert_eq!(ticks(-0.04, -0.04, 5), (0.01, vec![-0.04]));
        assert_eq!(ticks(f64::NAN, 1.0, 5), (0.0, vec![]));
        assert_eq!(ticks(0.0, f64::INFINITY, 5), (0.0, vec![]));
        assert_eq!(ticks(0.0, 1.0, 0), (0.0, vec![]));
        assert_eq!(
            ticks(-f64::MAX, f64::MAX, 5),
            (0.0, vec![]),
            "the span overflows"
        );
    }

    #[test]
    fn ticks_are_nice_steps_covering_any_range() {
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let scale = 10f64.powf(rand() * 40.0 - 20.0);
            let lo = (rand() - 0.5) * scale * 10.0;
            let hi = lo + rand() * scale + scale * 1e-6;
            let n = 1 + (rand() * 12.0) as usize;
            let t = nice_ticks(lo, hi, n);
            let mantissa = t.step / 10f64.powf(t.step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                "step {} for {lo}..{hi}",
                t.step
            );
            assert!(
                t.step >= (hi - lo) / n as f64 * (1.0 - 1e-9),
                "at most n intervals"
            );
            assert!(
                t.step < (hi - lo) / n as f64 * 5.0 + 1e-300,
                "the smallest such step"
            );
            assert!(t.values.len() <= n + 1);
            assert!(t.values.iter().all(|v| (lo..=hi).contains(v)));
            assert!(t.values.windows(2).all(|w| w[1] > w[0]));
            if let (Some(first), Some(last)) = (t.values.first(), t.values.last()) {
                assert!(
                    first - t.step < lo && last + t.step > hi,
                    "every multiple in range"
                );
            }
        }
    }

    #[test]
    fn log_ticks_are_whole_decades_over_two_or_more() {
        assert_eq!(
            log_ticks(-6.0, 0.0, 10).values,
            [-6.0, -5.0, -4.0, -3.0, -2.0, -1.0, 0.0]
        );
        assert_eq!(log_ticks(-12.0, 0.0, 4).values, [-10.0, -5.0, 0.0]);
        assert_eq!(log_ticks(-3.2, -2.9, 3).values, [-3.2, -3.1, -3.0, -2.9]);
    }

    #[test]
    fn tick_labels_have_the_precision_of_their_step() {
        assert_eq!(tick_label(0.0, 0.2, false), "0");
        assert_eq!(tick_label(0.4, 0.2, false), "0.4");
        assert_eq!(tick_label(1.0, 0.2, false), "1.0");
        assert_eq!(tick_label(-2.5, 0.5, false), "-2.5");
        assert_eq!(tick_label(450.0, 50.0, false), "450");
        assert_eq!(tick_label(0.05, 0.01, false), "0.05");
        assert_eq!(tick_label(3.5e-7, 5e-8, false), "3.5e-7");
        assert_eq!(tick_label(2e7, 1e6, false), "2.0e7");
        assert_eq!(tick_label(-3.0, 1.0, true), "1e-3");
        assert_eq!(tick_label(0.0, 1.0, true), "1e0");
        assert_eq!(tick_label(-3.2, 0.1, true), "6.3e-4");
    }
}
