//! The record a user reads (`metamer reconstruct`'s JSON, the batch `.npz`, Python's results) says
//! what the solution is: its relative residual and ΔE2000 are those of the record's own target and
//! achieved colours, and every ending other than the solver's own convergence carries a note that
//! says how the spectrum was produced. (Issue 36, item 14: each of these could be replaced by a
//! constant, or a note dropped, without a test noticing.)

use metamer::core::solve::record::{solution_notes, SolutionRecord};
use metamer::core::solve::{reconstruct, Finish, Settings, Solution, Status};
use metamer::core::spectra::colour_input::ColourInput;
use metamer::core::spectra::space::Target;

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// A run cut short after two steps (no fallback), so that its residual is far from zero.
fn cut_short(target: &[f64], mode: &str, constraints: &[&str]) -> (Solution, SolutionRecord) {
    let setup = Settings {
        mode: mode.into(),
        constraints: constraints.iter().map(|c| c.to_string()).collect(),
        max_steps: 2,
        fallback: false,
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let s = reconstruct(&Target(target.to_vec()), &setup).unwrap();
    let r = SolutionRecord::of(&s, &setup, ColourInput::Target);
    assert_eq!(
        r.de2000.map(|d| d.to_bits()),
        Some(setup.space.delta_e(&r.target, &r.achieved).to_bits()),
        "ΔE2000 of the record's own colours"
    );
    (s, r)
}

#[test]
fn the_relative_residual_and_de2000_are_those_of_the_record_s_own_colours() {
    let (s, r) = cut_short(&[0.2, 0.4, 0.6], "emission", &["nonneg"]);
    assert_ne!(s.status, Status::Converged);
    let gap: Vec<f64> = r
        .target
        .iter()
        .zip(&r.achieved)
        .map(|(t, a)| t - a)
        .collect();
    assert!((r.residual - norm(&gap)).abs() <= 1e-12 * r.residual);
    let relative = r.residual / norm(&r.target);
    assert!(relative > 1e-3, "not cut short: {relative}");
    assert!(
        (r.relative_residual - relative).abs() <= 1e-12 * relative,
        "{} vs {relative}",
        r.relative_residual
    );
    let de = r.de2000.unwrap();
    assert!(de > 1.0 && de.is_finite(), "ΔE2000 {de}");
    // Black has no norm to divide by: the relative residual is the residual itself. Under a
    // floor of 0.1 black is out of reach, so that residual is not 0.
    let (_, black) = cut_short(&[0.0, 0.0, 0.0], "reflectance:d65", &["box:0.1,1"]);
    assert!(black.residual > 1e-3, "{}", black.residual);
    assert_eq!(black.relative_residual, black.residual);
}

/// `s` as if it had ended as (status, finish): the note follows the ending alone.
fn ended(s: &Solution, status: Status, finish: Finish) -> Solution {
    Solution {
        status,
        finish,
        ..s.clone()
    }
}

#[test]
fn every_ending_but_the_solver_s_own_convergence_carries_its_note() {
    let setup = Settings::default().prepare().unwrap();
    let s = reconstruct(&Target(vec![0.2, 0.4, 0.6]), &setup).unwrap();
    assert_eq!((s.status, s.finish), (Status::Converged, Finish::Solver));
    assert!(solution_notes(&s).is_empty(), "{:?}", solution_notes(&s));
    let steps = format!("after {} steps", s.steps);
    for (status, finish, says) in [
        (Status::Converged, Finish::LeastChange, "least change"),
        (
            Status::Converged,
            Finish::ExactFallback,
            "bounded least-squares",
        ),
        (
            Status::Infeasible,
            Finish::NearestReachable,
            "nearest reachable",
        ),
    ] {
        let notes = solution_notes(&ended(&s, status, finish));
        assert_eq!(notes.len(), 1, "{finish:?}: {notes:?}");
        assert!(notes[0].contains(says), "{finish:?}: {notes:?}");
        if finish != Finish::NearestReachable {
            assert!(notes[0].contains(&steps), "{finish:?}: {notes:?}");
        }
    }
    // A real divergence: Glassner's basis grows the residual; the note says by how much and
    // names the cure.
    let glassner = Settings {
        basis: "glassner".into(),
        constraints: vec![],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let target = Target(vec![0.2, 0.3, 0.6]);
    let d = reconstruct(&target, &glassner).unwrap();
    assert_eq!(d.status, Status::Diverged);
    let notes = solution_notes(&d);
    assert_eq!(notes.len(), 1, "{notes:?}");
    let grew = format!("the residual grew {:.3e}-fold", d.residual / target.norm());
    assert!(notes[0].starts_with(&grew), "{notes:?} lacks {grew:?}");
    assert!(notes[0].contains("--dual-basis"), "{notes:?}");
    // A real nearest-reachable ending: negative green is outside the cone of S ≥ 0.
    let n = reconstruct(&Target(vec![0.4, -0.1, 0.2]), &setup).unwrap();
    assert_eq!(
        (n.status, n.finish),
        (Status::Infeasible, Finish::NearestReachable)
    );
    let record = SolutionRecord::of(&n, &setup, ColourInput::Target);
    assert!(
        record
            .notes
            .iter()
            .any(|x| x.contains("nearest reachable one")),
        "{:?}",
        record.notes
    );
}
