//! How far a recovered spectrum is from the true one, under the names and definitions of the
//! spectral-recovery literature (the CAVE, ICVL and ARAD/NTIRE benchmarks), and their statistics
//! over an image's pixels.
//!
//! For a true spectrum t and a recovered one r on the same L samples:
//!
//! ```text
//! RMSE = √( Σᵢ (rᵢ − tᵢ)² / L )
//! MRAE = Σᵢ∈P |rᵢ − tᵢ| / tᵢ  /  |P|,  P = { i : tᵢ > 0 }      (NTIRE's relative error)
//! SAM  = arccos( t·r / (‖t‖ ‖r‖) )  in degrees                   (the spectral angle)
//! ```
//!
//! MRAE leaves out the samples where the truth is 0 (a relative error there has no value; NTIRE
//! divides by the truth as it is), and is NaN when every sample is; the spectral angle is NaN when
//! either spectrum is all zero (it has no direction). Statistics leave NaN out and count it.

/// The root-mean-square difference of `recovered` from `truth` (same length).
pub fn rmse(truth: &[f64], recovered: &[f64]) -> f64 {
    let n = truth.len().min(recovered.len());
    if n == 0 {
        return f64::NAN;
    }
    let sum: f64 = truth
        .iter()
        .zip(recovered)
        .map(|(t, r)| (r - t) * (r - t))
        .sum();
    (sum / n as f64).sqrt()
}

/// The mean relative absolute error over the samples where the truth is positive (module doc).
pub fn mrae(truth: &[f64], recovered: &[f64]) -> f64 {
    let (sum, count) = truth
        .iter()
        .zip(recovered)
        .filter(|(t, _)| **t > 0.0)
        .fold((0.0, 0usize), |(s, n), (t, r)| {
            (s + (r - t).abs() / t, n + 1)
        });
    if count == 0 {
        f64::NAN
    } else {
        sum / count as f64
    }
}

/// The spectral angle between `truth` and `recovered`, degrees (module doc).
pub fn sam_deg(truth: &[f64], recovered: &[f64]) -> f64 {
    let dot: f64 = truth.iter().zip(recovered).map(|(t, r)| t * r).sum();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let (nt, nr) = (norm(truth), norm(recovered));
    if nt == 0.0 || nr == 0.0 {
        return f64::NAN;
    }
    // (Rounding can put the cosine a hair past ±1.)
    (dot / (nt * nr)).clamp(-1.0, 1.0).acos().to_degrees()
}

/// A metric's statistics over many pixels: mean, median, 95th percentile and maximum of the
/// finite values, and how many were not (NaN: no value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// The mean.
    pub mean: f64,
    /// The median (the 50th percentile).
    pub median: f64,
    /// The 95th percentile.
    pub p95: f64,
    /// The largest value.
    pub max: f64,
    /// Values left out because they were NaN.
    pub undefined: usize,
}

impl Stats {
    /// The statistics of `values`; percentiles interpolate linearly between the sorted values,
    /// at position q·(n − 1) (numpy's default). All NaN when no value is finite.
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
        let undefined = values.len() - v.len();
        if v.is_empty() {
            return Stats {
                mean: f64::NAN,
                median: f64::NAN,
                p95: f64::NAN,
                max: f64::NAN,
                undefined,
            };
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| {
            let pos = q * (v.len() - 1) as f64;
            let (i, frac) = (pos.floor() as usize, pos - pos.floor());
            match v.get(i + 1) {
                Some(next) => v[i] + frac * (next - v[i]),
                None => v[i],
            }
        };
        Stats {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            median: at(0.5),
            p95: at(0.95),
            max: v[v.len() - 1],
            undefined,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_metrics_on_cases_worked_by_hand() {
        assert_eq!(rmse(&[0.0; 4], &[1.0; 4]), 1.0);
        assert!((rmse(&[1.0, 2.0], &[2.0, 4.0]) - (2.5f64).sqrt()).abs() < 1e-15);
        // |1.5 − 1|/1 and |1 − 2|/2: a mean of 0.5; the zero sample is left out.
        assert!((mrae(&[1.0, 2.0, 0.0], &[1.5, 1.0, 9.0]) - 0.5).abs() < 1e-15);
        assert!(mrae(&[0.0, 0.0], &[1.0, 1.0]).is_nan());
        assert!((sam_deg(&[1.0, 0.0], &[1.0, 1.0]) - 45.0).abs() < 1e-12);
        assert!((sam_deg(&[1.0, 0.0], &[0.0, 3.0]) - 90.0).abs() < 1e-12);
        assert_eq!(
            sam_deg(&[0.2, 0.4], &[0.4, 0.8]),
            0.0,
            "a scaled spectrum has no angle"
        );
        assert!(sam_deg(&[0.0, 0.0], &[1.0, 1.0]).is_nan());
        assert!(rmse(&[], &[]).is_nan());
    }

    #[test]
    fn statistics_interpolate_as_numpy_and_leave_nan_out() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let s = Stats::of(&v);
        assert_eq!(
            (s.mean, s.median, s.max, s.undefined),
            (50.5, 50.5, 100.0, 0)
        );
        // numpy.percentile(range(1, 101), 95) = 95.05
        assert!((s.p95 - 95.05).abs() < 1e-12, "{}", s.p95);
        let s = Stats::of(&[3.0, f64::NAN, 1.0, 2.0, 4.0]);
        assert_eq!((s.mean, s.median, s.max, s.undefined), (2.5, 2.5, 4.0, 1));
        assert!((s.p95 - 3.85).abs() < 1e-12);
        let one = Stats::of(&[7.0]);
        assert_eq!((one.median, one.p95, one.max), (7.0, 7.0, 7.0));
        let none = Stats::of(&[f64::NAN]);
        assert!(none.mean.is_nan() && none.undefined == 1);
    }
}
