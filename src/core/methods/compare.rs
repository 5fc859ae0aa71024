//! One colour through every method: the spectra overlaid in the explorer's "Compare" view, each
//! with its colour error, its spectral error where the truth is known, and its time.
//!
//! Methods are prepared once ([`PreparedMethods`]); a comparison then costs one recovery per
//! method, timed as the median of [`REPEATS`] runs (a single run of a sub-microsecond method is
//! below the clock's resolution).

use super::{rmse, Frame, Method, Preparation, Recover};
use crate::core::error::{Error, Result};
use crate::core::spectra::space::Target;
use crate::core::spectra::srgb::LinearSrgb;
use std::path::PathBuf;
use std::time::Instant;

/// Runs per method whose median time is reported.
pub const REPEATS: usize = 5;

/// Methods ready to run, and those that could not be prepared (with why).
pub struct PreparedMethods {
    /// The frame they work in.
    pub frame: Frame,
    /// The prepared methods, in the order asked for.
    pub methods: Vec<(Method, Box<dyn Recover>)>,
    /// Methods that failed to prepare: (name, the error's one line).
    pub failures: Vec<(String, String)>,
}

impl PreparedMethods {
    /// Prepares each method, caching generated tables in `cache_dir`. `cancelled()` is asked
    /// between methods and inside long ones (a cancel returns `None`); `progress(fraction)` hears
    /// of the whole, a table's generation included.
    pub fn prepare(
        methods: &[Method],
        cache_dir: Option<PathBuf>,
        cancelled: &(dyn Fn() -> bool + Sync),
        progress: &(dyn Fn(f64) + Sync),
    ) -> Result<Option<Self>> {
        let frame = Frame::new()?;
        let mut ready = Vec::new();
        let mut failures = Vec::new();
        let n = methods.len().max(1) as f64;
        for (i, m) in methods.iter().enumerate() {
            if cancelled() {
                return Ok(None);
            }
            let within = |f: f64| progress((i as f64 + f.clamp(0.0, 1.0)) / n);
            let how = Preparation {
                cache_dir: cache_dir.clone(),
                progress: &within,
                cancelled,
            };
            match m.prepare(&frame, &how) {
                Ok(p) => ready.push((m.clone(), p)),
                Err(Error::Cancelled) => return Ok(None),
                Err(e) => failures.push((m.name().to_string(), e.to_string())),
            }
            progress((i + 1) as f64 / n);
        }
        Ok(Some(Self {
            frame,
            methods: ready,
            failures,
        }))
    }
}

/// One method's answer for the colour.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRow {
    /// The method's name.
    pub method: String,
    /// Its parameters.
    pub settings: String,
    /// The recovered reflectance.
    pub values: Vec<f64>,
    /// ΔE00 between the target and the spectrum's colour.
    pub de2000: f64,
    /// RMSE against the truth, where known.
    pub rmse: Option<f64>,
    /// Median seconds of one recovery.
    pub time_s: f64,
    /// Whether the method met its accuracy.
    pub converged: bool,
    /// Whether the method iterates toward an accuracy (the paper's cycle, Burns' ILLSS, …): only
    /// then is "converged" a verdict. A closed-form method (Smits, Mallett, Otsu) has an error,
    /// its ΔE00, and no convergence.
    pub iterative: bool,
    /// The smallest and largest value of the spectrum.
    pub range: (f64, f64),
}

/// Every method's answer for one colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The pixel compared.
    pub rgb: LinearSrgb,
    /// Its target in the frame.
    pub target: Target,
    /// The grid's wavelengths.
    pub wavelengths_nm: Vec<f64>,
    /// The true reflectance, where known.
    pub truth: Option<Vec<f64>>,
    /// One row per prepared method.
    pub rows: Vec<CompareRow>,
}

/// Runs every prepared method on `rgb` (errors: a non-finite pixel).
pub fn compare(
    prepared: &PreparedMethods,
    rgb: LinearSrgb,
    truth: Option<Vec<f64>>,
) -> Result<Comparison> {
    let methods = prepared.methods.iter().map(|(m, p)| (m, p.as_ref()));
    compare_with(&prepared.frame, methods, rgb, truth, &|| false)
}

/// Runs `methods` (prepared in `frame`) on `rgb`: [`compare`] with a list of one's own, e.g. the
/// prepared methods and the paper's method at the explorer's current settings. `cancelled()` is
/// asked before each run; a cancel is [`Error::Cancelled`].
pub fn compare_with<'a>(
    frame: &Frame,
    methods: impl Iterator<Item = (&'a Method, &'a dyn Recover)>,
    rgb: LinearSrgb,
    truth: Option<Vec<f64>>,
    cancelled: &dyn Fn() -> bool,
) -> Result<Comparison> {
    let target = frame.target_of_srgb(rgb);
    target.validate()?;
    let mut rows = Vec::new();
    for (method, p) in methods {
        let mut times = Vec::with_capacity(REPEATS);
        let mut last = None;
        for _ in 0..REPEATS {
            if cancelled() {
                return Err(Error::Cancelled);
            }
            let started = Instant::now();
            let r = p.recover(&target)?;
            times.push(started.elapsed().as_secs_f64());
            last = Some(r);
        }
        let r = last.expect("REPEATS ≥ 1");
        times.sort_by(f64::total_cmp);
        let (lo, hi) = r
            .values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        rows.push(CompareRow {
            method: method.name().into(),
            settings: method.settings(),
            de2000: frame.delta_e(&target, &r.values),
            rmse: truth.as_ref().map(|t| rmse(&r.values, t)),
            time_s: times[REPEATS / 2],
            converged: r.converged,
            iterative: r.iterations > 0 || !r.converged,
            range: (lo, hi),
            values: r.values,
        });
    }
    Ok(Comparison {
        rgb,
        target,
        wavelengths_nm: frame.grid().wavelengths_nm(),
        truth,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_answers_a_colorchecker_patch_with_its_errors() {
        let methods: Vec<Method> = ["paper", "smits1999", "mallett2019", "glassner1989"]
            .iter()
            .map(|n| Method::parse(n).unwrap())
            .collect();
        let p = PreparedMethods::prepare(&methods, None, &|| false, &|_| {})
            .unwrap()
            .unwrap();
        assert!(p.failures.is_empty());
        let rho = p.frame.colorchecker()[2].clone();
        let rgb = p.frame.space.linear_srgb_of(&p.frame.achieved_by(&rho).0);
        let c = compare(&p, rgb, Some(rho.clone())).unwrap();
        assert_eq!(c.rows.len(), 4);
        for row in &c.rows {
            assert!(row.de2000 < 0.05, "{}: {}", row.method, row.de2000);
            assert_eq!(row.rmse, Some(rmse(&row.values, &rho)));
            assert!(row.time_s > 0.0);
            assert!(row.range.0 <= row.range.1);
        }
        assert!(compare(&p, LinearSrgb([f64::NAN, 0.0, 0.0]), None).is_err());
        // A cancelled comparison says so instead of returning part of the rows.
        let methods = p.methods.iter().map(|(m, r)| (m, r.as_ref()));
        let e = compare_with(&p.frame, methods, rgb, None, &|| true).unwrap_err();
        assert_eq!(e, Error::Cancelled);
    }

    #[test]
    fn a_cancel_stops_preparing_even_inside_a_table() {
        let p = PreparedMethods::prepare(&Method::all(), None, &|| true, &|_| {}).unwrap();
        assert!(p.is_none());
        // A cancel that comes while the table is being generated (the first question is the one
        // between methods; the next ones come from inside the generation).
        let asked = std::sync::atomic::AtomicUsize::new(0);
        let later = || asked.fetch_add(1, std::sync::atomic::Ordering::Relaxed) >= 1;
        let table = [Method::Jakob2019Table(16)];
        assert!(PreparedMethods::prepare(&table, None, &later, &|_| {})
            .unwrap()
            .is_none());
        assert!(asked.load(std::sync::atomic::Ordering::Relaxed) > 1);
    }
}
