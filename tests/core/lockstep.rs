//! Batches solved in lockstep (`src/core/solve/lockstep.rs`) against the same colours solved one
//! at a time: for the stress suite's targets and the ColorChecker under every constraint the
//! fused step takes and some it does not, with invalid and extreme targets mixed in, every
//! colour's spectrum, colour, residual, steps, status, finish and reachability are the same to
//! the last bit, and in the order given.

use crate::shared::colorchecker;
use metamer::core::report::stress::cases;
use metamer::core::solve::reconstruct::reconstruct_each;
use metamer::core::solve::{reconstruct, reconstruct_many, Settings, Setup, Solution};
use metamer::core::spectra::Target;

/// Everything of a solution but its time, with the floats as bits (so that a NaN equals itself).
fn key(s: &Solution) -> String {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    format!(
        "{:?} {:?} {:?} {} {} {} {:?} {:?} {:?}",
        bits(&s.values),
        bits(&s.target.0),
        bits(&s.achieved.0),
        s.residual.to_bits(),
        s.threshold.to_bits(),
        s.steps,
        s.status,
        s.finish,
        s.reachability.as_ref().map(|r| (
            bits(&r.nearest),
            r.distance.to_bits(),
            bits(&r.spectrum)
        )),
    )
}

/// Asserts that the batch gives what one colour at a time gives, also when every solution is
/// handed back for its buffers to serve the next colour (`reconstruct_each`, as the image engine
/// does); returns the steps taken.
fn same_as_alone(setup: &Setup, targets: &[Target], what: &str) -> usize {
    let batch = reconstruct_many(targets, setup);
    assert_eq!(batch.len(), targets.len(), "{what}");
    let mut handed_back: Vec<Option<std::result::Result<String, String>>> =
        vec![None; targets.len()];
    reconstruct_each(targets, setup, |i, solved| {
        assert!(
            handed_back[i].is_none(),
            "{what}: colour {i} answered twice"
        );
        handed_back[i] = Some(solved.as_ref().map(key).map_err(|e| e.to_string()));
        solved.ok()
    });
    for (i, (b, h)) in batch.iter().zip(&handed_back).enumerate() {
        let b = b.as_ref().map(key).map_err(|e| e.to_string());
        assert_eq!(Some(b), *h, "{what}: colour {i}, buffers reused");
    }
    let mut steps = 0;
    for (i, (t, b)) in targets.iter().zip(&batch).enumerate() {
        match (reconstruct(t, setup), b) {
            (Ok(alone), Ok(b)) => {
                assert_eq!(key(&alone), key(b), "{what}: colour {i}");
                steps += alone.steps;
            }
            (Err(alone), Err(b)) => assert_eq!(alone.to_string(), b.to_string(), "{what}: {i}"),
            (alone, b) => panic!("{what}: colour {i}: alone {alone:?}, in the batch {b:?}"),
        }
    }
    steps
}

#[test]
fn a_batch_gives_every_colour_what_it_gets_alone() {
    let mut steps = 0;
    for (mode, constraints, response) in [
        ("reflectance:d65", vec!["nonneg"], "srgb"),
        ("reflectance:d65", vec!["box:0,1"], "srgb"),
        ("emission", vec!["nonneg"], "srgb"),
        ("emission", vec!["box:0.001,0.02"], "cie1931-xyz"),
        // Not the fused step: solved one by one, still the same.
        ("reflectance:d65", vec!["box:0,1", "smooth:0.1"], "srgb"),
        ("emission", vec!["none"], "srgb"),
    ] {
        for solver in ["cycle", "cycle-sor", "newton"] {
            let settings = Settings {
                mode: mode.into(),
                constraints: constraints.iter().map(|c| c.to_string()).collect(),
                response: response.into(),
                solver: solver.into(),
                ..Settings::default()
            };
            let setup = match settings.prepare() {
                Ok(setup) => setup,
                // (newton takes bounds only.)
                Err(_) if solver == "newton" && constraints.len() > 1 => continue,
                Err(e) => panic!("{mode} {constraints:?} {solver}: {e}"),
            };
            let mut targets = colorchecker(&setup);
            // Mixed in: black (converged at once), a colour out of reach, one too bright to
            // solve unscaled, a NaN, one of the wrong length, and a repeat.
            let scale = targets[0].0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            targets.insert(3, Target(vec![0.0; targets[0].0.len()]));
            targets.insert(7, Target(vec![scale, -scale, scale]));
            targets.insert(8, Target(targets[5].0.iter().map(|v| v * 1e200).collect()));
            targets.insert(11, Target(vec![f64::NAN, 0.1, 0.1]));
            targets.insert(12, Target(vec![0.1, 0.1]));
            targets.push(targets[1].clone());
            steps += same_as_alone(
                &setup,
                &targets,
                &format!("{mode} {constraints:?} {response} {solver}"),
            );
        }
    }
    assert!(steps > 5_000, "the batches did work: {steps} steps");
}

#[test]
fn the_stress_suite_in_one_batch_per_setting_is_the_same() {
    // The cases grouped by their settings, each group one batch, in the suite's order.
    let mut groups: Vec<(Settings, Vec<Target>)> = Vec::new();
    for case in cases().unwrap() {
        match groups.iter_mut().find(|(s, _)| *s == case.settings) {
            Some((_, targets)) => targets.push(case.target),
            None => groups.push((case.settings, vec![case.target])),
        }
    }
    let mut steps = 0;
    for (settings, targets) in &groups {
        let setup = settings.prepare().unwrap();
        steps += same_as_alone(&setup, targets, &settings.constraints.join(" "));
    }
    assert!(
        groups.len() > 3 && steps > 1_000,
        "{} groups, {steps} steps",
        groups.len()
    );
}

#[test]
fn an_empty_batch_is_empty() {
    let setup = Settings::default().prepare().unwrap();
    assert!(reconstruct_many(&[], &setup).is_empty());
}
