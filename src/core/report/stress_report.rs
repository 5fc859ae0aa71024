//! The stress suite as tables: one row per case and solver (`stress.csv`), and a summary per group
//! and solver (`stress.md`, the table in docs/stiff-cases.md). Made by `metamer report --out DIR`.

use crate::core::error::Result;
use crate::core::report::stress::{cases, check, run, solvers_for, StressRun};
use crate::core::solve::cycle::Status;
use crate::core::solve::record::relative_residual;

/// Runs every case with every solver that applies; `progress(done, total)` after each case.
pub fn run_suite(progress: &dyn Fn(usize, usize)) -> Result<Vec<StressRun>> {
    let cases = cases()?;
    let mut out = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        for solver in solvers_for(case) {
            out.push(run(case, solver)?);
        }
        progress(i + 1, cases.len());
    }
    Ok(out)
}

/// One CSV row per run: group, case, solver, status, where the spectrum came from, steps, relative residual, distance to the
/// reachable set (lower bound and nearest found, where decided), seconds, and any broken promise.
pub fn to_csv(runs: &[StressRun]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    w.write_record([
        "group",
        "case",
        "solver",
        "status",
        "spectrum_from",
        "steps",
        "relative_residual",
        "distance_lower_bound",
        "distance_nearest",
        "time_s",
        "problem",
    ])
    .expect("in-memory CSV");
    for r in runs {
        let reach = r.solution.reachability.as_ref();
        w.write_record([
            r.case.group.to_string(),
            r.case.name.clone(),
            r.solver.to_string(),
            r.solution.status.name().to_string(),
            r.solution.finish.name().to_string(),
            r.solution.steps.to_string(),
            // (The record's own relative residual: one definition for every table.)
            format!("{:e}", relative_residual(&r.solution)),
            reach.map_or(String::new(), |x| format!("{:e}", x.distance_lower_bound)),
            reach.map_or(String::new(), |x| format!("{:e}", x.distance)),
            format!("{:e}", r.solution.elapsed.as_secs_f64()),
            check(r).unwrap_or_default(),
        ])
        .expect("in-memory CSV");
    }
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("UTF-8 cells")
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

/// The summary table in Markdown: per group and solver, the count per status, the median and
/// largest steps, the median and largest time per colour, and the number of broken promises.
pub fn summary_markdown(runs: &[StressRun]) -> String {
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in runs {
        let k = (r.case.group, r.solver);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut s = String::from(
        "| group | solver | cases | converged | of them by exact fallback | stalled | diverged | step cap | infeasible | steps median / max | time median / max | broken promises |\n| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for (group, solver) in keys {
        let rs: Vec<&StressRun> = runs
            .iter()
            .filter(|r| r.case.group == group && r.solver == solver)
            .collect();
        let count = |st: Status| rs.iter().filter(|r| r.solution.status == st).count();
        let mut steps: Vec<f64> = rs.iter().map(|r| r.solution.steps as f64).collect();
        let mut times: Vec<f64> = rs
            .iter()
            .map(|r| r.solution.elapsed.as_secs_f64())
            .collect();
        let max_steps = steps.iter().cloned().fold(0.0, f64::max);
        let max_time = times.iter().cloned().fold(0.0, f64::max);
        let broken = rs.iter().filter(|r| check(r).is_some()).count();
        s.push_str(&format!(
            "| {group} | {solver} | {} | {} | {} | {} | {} | {} | {} | {:.0} / {:.0} | {} / {} | {broken} |\n",
            rs.len(),
            count(Status::Converged),
            rs.iter()
                .filter(|r| r.solution.finish.is_exact_fallback())
                .count(),
            count(Status::Stalled),
            count(Status::Diverged),
            count(Status::StepCap),
            count(Status::Infeasible),
            median(&mut steps),
            max_steps,
            human_time(median(&mut times)),
            human_time(max_time),
        ));
    }
    s
}

/// The inputs the suite must refuse (ε = 0, ε < 0, NaN and ∞ targets), each with the error the
/// core gives, as a Markdown table. A refused input that was accepted is listed as such.
pub fn refused_markdown() -> String {
    use crate::core::solve::reconstruct::{reconstruct, Settings};
    use crate::core::spectra::space::Target;
    let mut s = String::from("| input | outcome |\n| --- | --- |\n");
    let settings_cases = [
        (
            "absolute ε = 0",
            Settings {
                eps: Some(0.0),
                ..Settings::default()
            },
        ),
        (
            "relative ε = 0",
            Settings {
                rel_eps: Some(0.0),
                ..Settings::default()
            },
        ),
        (
            "relative ε = −1e-6",
            Settings {
                rel_eps: Some(-1e-6),
                ..Settings::default()
            },
        ),
    ];
    for (name, settings) in settings_cases {
        let outcome = match settings.prepare() {
            Err(e) => format!("refused: {e}"),
            Ok(_) => "ACCEPTED (should be refused)".into(),
        };
        s.push_str(&format!("| {name} | {outcome} |\n"));
    }
    for solver in ["cycle", "newton"] {
        let Ok(setup) = (Settings {
            solver: solver.into(),
            ..Settings::default()
        })
        .prepare() else {
            continue;
        };
        for (name, bad) in [("NaN", f64::NAN), ("+∞", f64::INFINITY)] {
            let outcome = match reconstruct(&Target(vec![0.2, bad, 0.1]), &setup) {
                Err(e) => format!("refused: {e}"),
                Ok(_) => "ACCEPTED (should be refused)".into(),
            };
            s.push_str(&format!(
                "| {name} target component, {solver} | {outcome} |\n"
            ));
        }
    }
    s
}

fn human_time(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.0} µs", s * 1e6)
    } else {
        format!("{:.1} ms", s * 1e3)
    }
}

#[cfg(test)]
mod tests {
    use super::{human_time, median, refused_markdown};

    #[test]
    fn times_read_in_microseconds_below_a_millisecond_and_in_milliseconds_from_one() {
        assert_eq!(human_time(42e-6), "42 µs");
        assert_eq!(human_time(0.000_999_4), "999 µs");
        assert_eq!(human_time(1e-3), "1.0 ms");
        assert_eq!(human_time(0.25), "250.0 ms");
    }

    #[test]
    fn every_refused_input_has_its_row_and_its_error() {
        let t = refused_markdown();
        let rows: Vec<&str> = t.lines().skip(2).collect();
        assert_eq!(rows.len(), 3 + 2 * 2, "{t}");
        for name in [
            "absolute ε = 0",
            "relative ε = 0",
            "relative ε = −1e-6",
            "NaN target component, cycle",
            "+∞ target component, cycle",
            "NaN target component, newton",
            "+∞ target component, newton",
        ] {
            assert!(t.contains(&format!("| {name} | refused: ")), "{name}: {t}");
        }
    }

    #[test]
    fn the_median_is_the_middle_value_the_upper_of_two_and_nan_for_none() {
        assert_eq!(median(&mut [30.0, 10.0, 20.0]), 20.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 3.0);
        assert_eq!(median(&mut [7.5]), 7.5);
        assert!(median(&mut []).is_nan());
    }
}
