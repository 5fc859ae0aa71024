//! Error against run time: every reference method ([`crate::core::methods`]) on the same test sets,
//! in one run. Made by `metamer report --out DIR`, which writes `report.csv`, `report.md` and the
//! plots of [`crate::core::report::error_plot`].
//!
//! The test sets, all in the comparison frame (reflectance under D65, linear sRGB):
//! - `colorchecker`: the 24 measured reflectances; their colours are the targets, the spectra the truth;
//! - `monochromatic`: 81 one-sample reflectances, ρ = 1 at one grid wavelength (every 5 nm,
//!   380–780 nm) and 0 elsewhere: the narrowest reflectance of each hue, truth known;
//! - `random-srgb`: [`RANDOM_COUNT`] linear-sRGB colours drawn uniformly from the cube (seed
//!   [`RANDOM_SEED`]), no truth;
//! - `scene`: the distinct pixel colours of the built-in scene (its emission lights included), no truth;
//! - `image`: the distinct colours of a user's image, at most [`IMAGE_MAX_COLOURS`] taken evenly
//!   through the list of distinct colours, non-finite pixels skipped; no truth.
//!
//! Iterative methods run along a ladder of tolerances and step budgets ([`ladder`]), so each gives
//! a curve of error against time; closed-form methods give one point, the Jakob table one point
//! per table resolution. Each colour is timed alone, on one thread (`Instant`, whose resolution of
//! tens of nanoseconds is the floor of the fastest methods' times).

use crate::core::error::Result;
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::UniqueColours;
use crate::core::image::scene::Scene;
use crate::core::methods::{rmse, Accuracy, Frame, Method, Preparation, Recover};
use crate::core::spectra::space::Target;
use crate::core::spectra::srgb::LinearSrgb;
use rand::{Rng, SeedableRng};
use std::time::Instant;

/// Colours in the `random-srgb` set.
pub const RANDOM_COUNT: usize = 500;
/// The seed of the `random-srgb` set (rand's `StdRng`).
pub const RANDOM_SEED: u64 = 2019;
/// The most colours taken from a user's image.
pub const IMAGE_MAX_COLOURS: usize = 2000;
/// A value below −this counts as negative, above 1 + this as above one (rounding is not a violation).
pub const RANGE_SLACK: f64 = 1e-9;

/// Targets, and the true spectra where they are known.
#[derive(Debug, Clone)]
pub struct TestSet {
    /// The set's name, as in the CSV.
    pub name: String,
    /// One target per colour.
    pub targets: Vec<Target>,
    /// The true reflectance per colour, where known.
    pub truth: Option<Vec<Vec<f64>>>,
}

impl TestSet {
    /// The set of targets of known reflectances.
    fn of_spectra(name: &str, frame: &Frame, spectra: Vec<Vec<f64>>) -> Self {
        Self {
            name: name.into(),
            targets: spectra.iter().map(|s| frame.target_of(s)).collect(),
            truth: Some(spectra),
        }
    }

    /// The set of the distinct colours of an image (at most `max`, evenly spaced; non-finite skipped).
    pub fn of_image(name: &str, frame: &Frame, image: &LinearImage, max: usize) -> Self {
        let finite = image
            .linear_pixels()
            .filter(|p| p.iter().all(|v| v.is_finite()));
        let unique = UniqueColours::of(finite).colours;
        let stride = unique.len().div_ceil(max.max(1)).max(1);
        Self {
            name: name.into(),
            targets: unique
                .iter()
                .step_by(stride)
                .map(|p| frame.target_of_srgb(LinearSrgb(p.map(f64::from))))
                .collect(),
            truth: None,
        }
    }
}

/// The built-in test sets (module doc), plus `image` when one is given.
pub fn test_sets(frame: &Frame, image: Option<&LinearImage>) -> Result<Vec<TestSet>> {
    let l = frame.samples();
    let colorchecker = frame.colorchecker();
    let monochromatic = (0..l)
        .map(|i| {
            let mut rho = vec![0.0; l];
            rho[i] = 1.0;
            rho
        })
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(RANDOM_SEED);
    let random = (0..RANDOM_COUNT)
        .map(|_| frame.target_of_srgb(LinearSrgb([rng.random(), rng.random(), rng.random()])))
        .collect();
    let mut sets = vec![
        TestSet::of_spectra("colorchecker", frame, colorchecker),
        TestSet::of_spectra("monochromatic", frame, monochromatic),
        TestSet {
            name: "random-srgb".into(),
            targets: random,
            truth: None,
        },
        TestSet::of_image("scene", frame, &Scene::builtin().image, usize::MAX),
    ];
    if let Some(img) = image {
        let set = TestSet::of_image("image", frame, img, IMAGE_MAX_COLOURS);
        if set.targets.is_empty() {
            return Err(crate::core::error::Error::BadArgument(format!(
                "{}: the image has no finite pixel to measure",
                img.name
            )));
        }
        sets.push(set);
    }
    Ok(sets)
}

/// One row of `report.csv`: a method at one setting on one test set.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The method's name.
    pub method: String,
    /// Its parameters ([`Method::settings`]).
    pub settings: String,
    /// The test set's name.
    pub test_set: String,
    /// Colours measured.
    pub n: usize,
    /// Mean ΔE₀₀ between target and the recovered spectrum's colour.
    pub de2000_mean: f64,
    /// Largest ΔE₀₀.
    pub de2000_max: f64,
    /// Mean spectral RMSE against the truth, where known.
    pub rmse_mean: Option<f64>,
    /// Largest spectral RMSE, where known.
    pub rmse_max: Option<f64>,
    /// Median seconds per colour.
    pub time_per_colour_median_s: f64,
    /// 95th-percentile seconds per colour.
    pub time_per_colour_p95_s: f64,
    /// Colours whose spectrum goes below 0 somewhere.
    pub n_negative: usize,
    /// Colours whose spectrum goes above 1 somewhere.
    pub n_above_one: usize,
    /// Colours where the method did not meet its accuracy.
    pub n_not_converged: usize,
    /// Seconds spent preparing the method (bases, tables), not counted per colour.
    pub prepare_s: f64,
    /// A fixed step budget rung of the ladder (its tolerance, [`BUDGET_TOLERANCE`], never stops it).
    pub budget: bool,
}

/// The tolerance of the ladder's step-budget rungs: below rounding, so only the budget stops them.
pub const BUDGET_TOLERANCE: f64 = 1e-15;

/// The tolerance × budget ladder of an iterative method, the table resolutions of
/// `jakob2019-table`, or the method alone.
///
/// The ladder has three short budgets at a tolerance that cannot stop them (the error after 3, 10,
/// 30 steps for the cycle; 1, 2, 4 for Newton-type methods), then tolerances 1e-1 … 1e-8 under
/// the method's own cap, so the method's default setting (1e-6) is one of the rungs.
pub fn ladder(method: &Method) -> Vec<Method> {
    match method {
        Method::Jakob2019Table(_) => [8, 16, 32, 64]
            .into_iter()
            .map(Method::Jakob2019Table)
            .collect(),
        m if m.is_iterative() => {
            let budgets = match m {
                Method::Paper(p)
                    if p.solver != crate::core::solve::reconstruct::SolverKind::Newton =>
                {
                    [3, 10, 30]
                }
                _ => [1, 2, 4],
            };
            let cap = m.accuracy().map_or(100, |a| a.max_iterations);
            let short = budgets.into_iter().map(|b| Accuracy {
                rel_tolerance: BUDGET_TOLERANCE,
                max_iterations: b,
            });
            let tolerances = [1e-1, 1e-2, 1e-3, 1e-4, 1e-6, 1e-8].map(|t| Accuracy {
                rel_tolerance: t,
                max_iterations: cap,
            });
            short
                .chain(tolerances)
                .map(|a| m.with_accuracy(a))
                .collect()
        }
        m => vec![m.clone()],
    }
}

/// The p-quantile of sorted values (nearest rank).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// Measures one prepared method on one set.
pub fn measure(
    method: &Method,
    prepared: &dyn Recover,
    prepare_s: f64,
    frame: &Frame,
    set: &TestSet,
) -> Result<Entry> {
    let mut times = Vec::with_capacity(set.targets.len());
    let (mut de_sum, mut de_max) = (0.0, 0.0f64);
    let (mut rmse_sum, mut rmse_max) = (0.0, 0.0f64);
    let (mut negative, mut above, mut not_converged) = (0, 0, 0);
    for (i, t) in set.targets.iter().enumerate() {
        let started = Instant::now();
        let r = prepared.recover(t)?;
        times.push(started.elapsed().as_secs_f64());
        let de = frame.delta_e(t, &r.values);
        de_sum += de;
        de_max = de_max.max(de);
        if let Some(truth) = &set.truth {
            let e = rmse(&r.values, &truth[i]);
            rmse_sum += e;
            rmse_max = rmse_max.max(e);
        }
        negative += usize::from(r.values.iter().any(|v| *v < -RANGE_SLACK));
        above += usize::from(r.values.iter().any(|v| *v > 1.0 + RANGE_SLACK));
        not_converged += usize::from(!r.converged);
    }
    times.sort_by(f64::total_cmp);
    let n = set.targets.len();
    // (An empty set's mean is 0/0, NaN.)
    let mean = |s: f64| s / n as f64;
    Ok(Entry {
        method: method.name().into(),
        settings: method.settings(),
        test_set: set.name.clone(),
        n,
        de2000_mean: mean(de_sum),
        de2000_max: de_max,
        rmse_mean: set.truth.as_ref().map(|_| mean(rmse_sum)),
        rmse_max: set.truth.as_ref().map(|_| rmse_max),
        time_per_colour_median_s: quantile(&times, 0.5),
        time_per_colour_p95_s: quantile(&times, 0.95),
        n_negative: negative,
        n_above_one: above,
        n_not_converged: not_converged,
        prepare_s,
        budget: method
            .accuracy()
            .is_some_and(|a| a.rel_tolerance == BUDGET_TOLERANCE),
    })
}

/// Runs every method of `methods` along its [`ladder`] on every set; `progress(done, total, what)`
/// before each step (preparing a method, measuring it on a set), naming the step about to run,
/// and once at the end.
pub fn run(
    frame: &Frame,
    sets: &[TestSet],
    methods: &[Method],
    how: &Preparation,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Vec<Entry>> {
    let rungs: Vec<Method> = methods.iter().flat_map(ladder).collect();
    let total = rungs.len() * sets.len();
    let mut out = Vec::with_capacity(total);
    for m in &rungs {
        progress(
            out.len(),
            total,
            &format!("preparing {} {}", m.name(), m.settings()),
        );
        let started = Instant::now();
        let prepared = m.prepare(frame, how)?;
        let prepare_s = started.elapsed().as_secs_f64();
        for set in sets {
            progress(
                out.len(),
                total,
                &format!("{} {} on {}", m.name(), m.settings(), set.name),
            );
            out.push(measure(m, prepared.as_ref(), prepare_s, frame, set)?);
        }
    }
    progress(out.len(), total, "done");
    Ok(out)
}

/// The columns of `report.csv`, in order.
pub const CSV_COLUMNS: &[&str] = &[
    "method",
    "settings",
    "test_set",
    "n",
    "de2000_mean",
    "de2000_max",
    "rmse_mean",
    "rmse_max",
    "time_per_colour_median_s",
    "time_per_colour_p95_s",
    "n_negative",
    "n_above_one",
    "n_not_converged",
];

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:e}")).unwrap_or_default()
}

/// `report.csv`: one row per [`Entry`], the columns of [`CSV_COLUMNS`]; `rmse_*` empty without truth.
pub fn to_csv(entries: &[Entry]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    w.write_record(CSV_COLUMNS).expect("in-memory CSV");
    for e in entries {
        w.write_record([
            e.method.clone(),
            e.settings.clone(),
            e.test_set.clone(),
            e.n.to_string(),
            format!("{:e}", e.de2000_mean),
            format!("{:e}", e.de2000_max),
            opt(e.rmse_mean),
            opt(e.rmse_max),
            format!("{:e}", e.time_per_colour_median_s),
            format!("{:e}", e.time_per_colour_p95_s),
            e.n_negative.to_string(),
            e.n_above_one.to_string(),
            e.n_not_converged.to_string(),
        ])
        .expect("in-memory CSV");
    }
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("CSV of UTF-8 fields")
}

/// A number for the tables: 3 significant digits.
pub fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&v.abs()) {
        format!("{v:.3}")
    } else {
        format!("{v:.2e}")
    }
}

/// A time for the tables, in µs with 3 decimals.
pub fn micros(s: f64) -> String {
    format!("{:.3}", s * 1e6)
}

/// The table of one test set (Markdown), the same numbers as the CSV rounded for reading.
pub fn set_table(entries: &[Entry], set: &str) -> String {
    let mut s = String::from(
        "| method | settings | n | ΔE00 mean | ΔE00 max | RMSE mean | RMSE max | µs/colour median | µs/colour p95 | < 0 | > 1 | not converged |\n\
         | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for e in entries.iter().filter(|e| e.test_set == set) {
        let o = |v: Option<f64>| v.map(short).unwrap_or_else(|| "—".into());
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            e.method,
            if e.settings.is_empty() {
                "—"
            } else {
                &e.settings
            },
            e.n,
            short(e.de2000_mean),
            short(e.de2000_max),
            o(e.rmse_mean),
            o(e.rmse_max),
            micros(e.time_per_colour_median_s),
            micros(e.time_per_colour_p95_s),
            e.n_negative,
            e.n_above_one,
            e.n_not_converged
        ));
    }
    s
}

/// Each method's row at its default setting ([`Method::parse`]) on a set, in the order of the entries.
pub fn defaults(entries: &[Entry], set: &str) -> Vec<Entry> {
    entries
        .iter()
        .filter(|e| e.test_set == set)
        .filter(|e| Method::parse(&e.method).is_ok_and(|m| m.settings() == e.settings))
        .cloned()
        .collect()
}

/// `report.md`: one table per test set, every row of the CSV, with how it was made.
pub fn to_markdown(entries: &[Entry], sets: &[TestSet], command: &str) -> String {
    let mut s = format!(
        "# Error against run time\n\nMade by `{command}`. Frame: reflectance under D65, linear sRGB, \
         CIE 1931 2°, 380–780 nm at 5 nm. Error: ΔE00 between the target and the colour of the \
         recovered spectrum; RMSE against the true reflectance where one is known. Time: per \
         colour, one thread, median and 95th percentile. `< 0`, `> 1`: colours whose spectrum \
         leaves [0, 1] (by more than {RANGE_SLACK:e}). Every row is a row of report.csv.\n\n"
    );
    for (title, all) in [
        ("Each method at its default setting", false),
        ("Every setting", true),
    ] {
        s.push_str(&format!("## {title}\n\n"));
        for set in sets {
            s.push_str(&format!(
                "### {} ({} colours)\n\n",
                set.name,
                set.targets.len()
            ));
            let rows = if all {
                entries.to_vec()
            } else {
                defaults(entries, &set.name)
            };
            s.push_str(&set_table(&rows, &set.name));
            s.push('\n');
        }
    }
    s.push_str("## Preparation\n\nSeconds to build each method once (bases, tables), not counted per colour.\n\n| method | settings | seconds |\n| --- | --- | ---: |\n");
    let mut seen = Vec::new();
    for e in entries {
        let key = (e.method.clone(), e.settings.clone());
        if !seen.contains(&key) {
            s.push_str(&format!(
                "| {} | {} | {} |\n",
                e.method,
                e.settings,
                short(e.prepare_s)
            ));
            seen.push(key);
        }
    }
    s
}

#[cfg(test)]
mod tests;
