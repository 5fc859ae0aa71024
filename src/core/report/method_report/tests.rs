//! Tests of the method report: the ladder, the measures and their counts, the progress, the
//! tables' number formats.

use super::*;
use crate::core::methods::Recovery;

#[test]
fn quantiles_are_nearest_rank() {
    let v: Vec<f64> = (1..=20).map(f64::from).collect();
    assert_eq!(quantile(&v, 0.5), 10.0);
    assert_eq!(quantile(&v, 0.95), 19.0);
    assert_eq!(quantile(&v[..1], 0.95), 1.0);
    assert!(quantile(&[], 0.5).is_nan());
}

#[test]
fn ladders_tighten_and_closed_forms_are_one_point() {
    for m in Method::all() {
        let l = ladder(&m);
        if m.is_iterative() {
            assert!(l.len() >= 6, "{}", m.name());
            assert!(l.iter().all(|r| r.name() == m.name()));
        }
        // Every method's default setting is measured, so the summary tables have a row.
        assert!(l.contains(&m), "{}: its default is not a rung", m.name());
        // Budgets grow, then tolerances shrink, under one cap.
        let acc: Vec<Accuracy> = l.iter().filter_map(|r| r.accuracy()).collect();
        let (budgets, tolerances): (Vec<Accuracy>, Vec<Accuracy>) = acc
            .iter()
            .partition(|a| a.rel_tolerance == BUDGET_TOLERANCE);
        assert!(budgets
            .windows(2)
            .all(|w| w[0].max_iterations < w[1].max_iterations));
        assert!(tolerances
            .windows(2)
            .all(|w| w[0].rel_tolerance > w[1].rel_tolerance));
        assert!(tolerances
            .iter()
            .all(|a| Some(a.max_iterations) == m.accuracy().map(|d| d.max_iterations)));
        if !m.is_iterative() && !matches!(m, Method::Jakob2019Table(_)) {
            assert_eq!(l, vec![m.clone()]);
        }
    }
}

#[test]
fn the_short_budgets_fit_the_way_each_method_steps() {
    // The cycle corrects one channel per step: 3, 10 and 30 steps. A Newton-type method
    // converges in a few iterations: 1, 2 and 4.
    let budgets = |name: &str| -> Vec<usize> {
        ladder(&Method::parse(name).unwrap())
            .iter()
            .filter_map(|r| r.accuracy())
            .filter(|a| a.rel_tolerance == BUDGET_TOLERANCE)
            .map(|a| a.max_iterations)
            .collect()
    };
    assert_eq!(budgets("paper"), [3, 10, 30]);
    assert_eq!(budgets("paper-sor"), [3, 10, 30]);
    assert_eq!(budgets("paper-newton"), [1, 2, 4]);
    assert_eq!(budgets("jakob2019"), [1, 2, 4]);
}

/// Answers the k-th colour (its first component) with the k-th spectrum.
struct Given(Vec<Vec<f64>>);

impl Recover for Given {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        let k = target.0[0] as usize;
        Ok(Recovery {
            values: self.0[k].clone(),
            iterations: 1,
            // Every third one says it missed its accuracy.
            converged: !k.is_multiple_of(3),
        })
    }
}

#[test]
fn values_past_the_range_count_beyond_its_slack_only() {
    let f = Frame::new().unwrap();
    let l = f.samples();
    let with = |pairs: &[(usize, f64)]| {
        let mut v = vec![0.5; l];
        pairs.iter().for_each(|&(i, x)| v[i] = x);
        v
    };
    let given = Given(vec![
        with(&[(0, 0.0), (1, 1.0)]), // the range's own ends
        with(&[(0, -RANGE_SLACK), (1, 1.0 + RANGE_SLACK)]), // its slack, exactly
        with(&[(5, -0.01)]),
        with(&[(5, -3.0)]),
        with(&[(7, 1.01)]),
        with(&[(7, 2.0), (8, -1.0)]), // both
    ]);
    let set = TestSet {
        name: "given".into(),
        targets: (0..given.0.len())
            .map(|k| Target(vec![k as f64, 0.0, 0.0]))
            .collect(),
        truth: None,
    };
    let e = measure(&Method::Glassner1989, &given, 0.0, &f, &set).unwrap();
    assert_eq!((e.n_negative, e.n_above_one), (3, 2));
    assert_eq!(e.n_not_converged, 2);
    assert!(!e.budget);
    // An entry says whether it measured a step-budget rung of the ladder.
    let paper = Method::parse("paper").unwrap();
    for rung in ladder(&paper) {
        let e = measure(&rung, &given, 0.0, &f, &set).unwrap();
        assert_eq!(
            e.budget,
            rung.accuracy().unwrap().rel_tolerance == BUDGET_TOLERANCE,
            "{}",
            rung.settings()
        );
    }
    assert!(
        measure(&ladder(&paper)[0], &given, 0.0, &f, &set)
            .unwrap()
            .budget
    );
    assert!(!measure(&paper, &given, 0.0, &f, &set).unwrap().budget);
}

#[test]
fn the_tables_numbers_have_three_significant_digits_and_times_are_in_microseconds() {
    assert_eq!(short(0.0), "0");
    assert_eq!(short(0.123456), "0.123");
    assert_eq!(short(-42.0), "-42.000");
    assert_eq!(short(0.00123456), "1.23e-3");
    assert_eq!(short(12345.0), "1.23e4");
    assert_eq!(micros(1.5e-6), "1.500");
    assert_eq!(micros(0.25), "250000.000");
}

#[test]
fn the_progress_counts_every_rung_on_every_set_and_ends_at_its_total() {
    let f = Frame::new().unwrap();
    let sets = test_sets(&f, None).unwrap();
    let methods = [Method::Glassner1989, Method::parse("paper-newton").unwrap()];
    let rungs = methods.iter().map(|m| ladder(m).len()).sum::<usize>();
    let mut calls = Vec::new();
    let entries = run(
        &f,
        &sets,
        &methods,
        &Preparation::default(),
        &mut |d, t, w| calls.push((d, t, w.to_string())),
    )
    .unwrap();
    let total = rungs * sets.len();
    assert_eq!(entries.len(), total);
    assert!(
        calls.iter().all(|&(d, t, _)| t == total && d <= t),
        "{calls:?}"
    );
    assert_eq!(calls.last().unwrap(), &(total, total, "done".to_string()));
}

#[test]
fn an_image_without_finite_pixels_is_refused() {
    let f = Frame::new().unwrap();
    let img = LinearImage::from_linear("nan.exr", 1, 1, &[[f32::NAN; 3]]);
    let e = test_sets(&f, Some(&img)).unwrap_err().to_string();
    assert!(
        e.contains("nan.exr") && e.contains("no finite pixel"),
        "{e}"
    );
}

#[test]
fn measure_counts_range_violations_and_truth_errors() {
    let f = Frame::new().unwrap();
    let sets = test_sets(&f, None).unwrap();
    let cc = &sets[0];
    assert_eq!(cc.targets.len(), 24);
    assert_eq!(sets[1].targets.len(), 81);
    assert_eq!(sets[2].targets.len(), RANDOM_COUNT);
    assert!(sets[3].truth.is_none() && !sets[3].targets.is_empty());
    // Glassner goes negative on saturated patches, matches every colour, and has a truth error.
    let m = Method::Glassner1989;
    let p = m.prepare(&f, &Preparation::default()).unwrap();
    let e = measure(&m, p.as_ref(), 0.0, &f, cc).unwrap();
    assert_eq!(e.n, 24);
    assert!(e.de2000_max < 1e-9);
    assert!(e.n_negative > 0 && e.n_negative <= 24);
    assert!(e.rmse_mean.unwrap() > 0.0 && e.rmse_max.unwrap() >= e.rmse_mean.unwrap());
    assert!(e.time_per_colour_p95_s >= e.time_per_colour_median_s);
    let csv = to_csv(std::slice::from_ref(&e));
    assert!(csv.starts_with(&CSV_COLUMNS.join(",")));
}

#[test]
fn the_markdown_has_each_default_once_per_set_every_row_and_each_preparation_once() {
    let f = Frame::new().unwrap();
    let sets = test_sets(&f, None).unwrap();
    let newton = Method::parse("paper-newton").unwrap();
    let methods = [Method::Glassner1989, newton.clone()];
    let entries = run(
        &f,
        &sets,
        &methods,
        &Preparation::default(),
        &mut |_, _, _| {},
    )
    .unwrap();
    // The defaults of one set: Glassner's one point and Newton's default rung, nothing else.
    let d = defaults(&entries, "colorchecker");
    let rows: Vec<(&str, &str, &str)> = d
        .iter()
        .map(|e| (e.method.as_str(), e.settings.as_str(), e.test_set.as_str()))
        .collect();
    let newton_default = newton.settings();
    assert_eq!(
        rows,
        [
            ("glassner1989", "", "colorchecker"),
            ("paper-newton", newton_default.as_str(), "colorchecker"),
        ]
    );
    // A closed form has no settings: its cell says so with a dash; a rung names its own.
    let table = set_table(&d, "colorchecker");
    assert!(table.contains("| glassner1989 | — | 24 |"), "{table}");
    assert!(
        table.contains(&format!("| paper-newton | {newton_default} | 24 |")),
        "{table}"
    );
    let md = to_markdown(&entries, &sets, "metamer report");
    let preparation = md.split("## Preparation").nth(1).unwrap();
    let prepared_rows = preparation
        .lines()
        .filter(|l| l.starts_with("| glassner1989") || l.starts_with("| paper-newton"))
        .count();
    let rungs = methods.iter().map(|m| ladder(m).len()).sum::<usize>();
    assert_eq!(prepared_rows, rungs, "{preparation}");
    // Every row of the CSV is in the "Every setting" half.
    let every = md.split("## Every setting").nth(1).unwrap();
    let every = every.split("## Preparation").next().unwrap();
    let table_rows = every
        .lines()
        .filter(|l| l.starts_with("| glassner1989") || l.starts_with("| paper-newton"))
        .count();
    assert_eq!(table_rows, entries.len());
}
