//! The record `metamer reconstruct` prints for each colour (DESIGN.md's command-line contract), as a
//! type: the CLI serialises it, the tests read its fields, and any other front end that reports a
//! solution uses the same one, so the contract is written down once.

use crate::core::solve::cycle::{Finish, Solution, Status};
use crate::core::solve::reconstruct::{Settings, Setup};
use crate::core::spectra::colour_input::ColourInput;
use serde::{Deserialize, Serialize};

/// One solution as the contract's JSON object, field by field in the printed order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolutionRecord {
    /// The grid, nm.
    pub wavelengths_nm: Vec<f64>,
    /// The spectrum, one value per wavelength.
    pub values: Vec<f64>,
    /// The colour asked for, in the response space.
    pub target: Vec<f64>,
    /// The colour the spectrum gives, recomputed from it.
    pub achieved: Vec<f64>,
    /// ‖target − achieved‖.
    pub residual: f64,
    /// ‖target − achieved‖ / ‖target‖ (the residual itself for black).
    pub relative_residual: f64,
    /// ΔE2000 between target and achieved, for three-channel spaces.
    pub de2000: Option<f64>,
    /// Correction steps taken.
    pub steps: usize,
    /// How the run ended.
    pub status: Status,
    /// Where `values` came from: `solver` (its own iterate), `least_change` (the cycle stalled on
    /// a reachable colour; its spectrum moved as little as reaching it needs), `exact_fallback`
    /// (the same, where that did not finish: bounded least squares reached it) or
    /// `nearest_reachable` (the colour is out of reach; the nearest reachable spectrum).
    pub spectrum_from: Finish,
    /// The reachable colour nearest the target, where reachability was decided.
    pub nearest_reachable: Option<Vec<f64>>,
    /// ‖target − nearest reachable‖.
    pub distance_to_reachable: Option<f64>,
    /// A proven lower bound on that distance.
    pub distance_lower_bound: Option<f64>,
    /// Solver time, s.
    pub elapsed_s: f64,
    /// Every setting, as given.
    pub settings: Settings,
    /// How the settings were read (curves resampled, an inexact pixel mapping).
    pub notes: Vec<String>,
}

impl SolutionRecord {
    /// The record of `s`, solved under `setup` from colours given as `input`.
    pub fn of(s: &Solution, setup: &Setup, input: ColourInput) -> Self {
        let reach = s.reachability.as_ref();
        SolutionRecord {
            wavelengths_nm: setup.settings.grid.wavelengths_nm(),
            values: s.values.clone(),
            target: s.target.0.clone(),
            achieved: s.achieved.0.clone(),
            residual: s.residual,
            relative_residual: relative_residual(s),
            de2000: de2000(s, setup),
            steps: s.steps,
            status: s.status,
            spectrum_from: s.finish,
            nearest_reachable: reach.map(|r| r.nearest.clone()),
            distance_to_reachable: reach.map(|r| r.distance),
            distance_lower_bound: reach.map(|r| r.distance_lower_bound),
            elapsed_s: s.elapsed.as_secs_f64(),
            settings: setup.settings.clone(),
            notes: {
                let mut notes = setup_notes(setup, input);
                notes.extend(solution_notes(s));
                notes
            },
        }
    }
}

/// ‖target − achieved‖ / ‖target‖, the record's `relative_residual` (the residual itself for black).
pub fn relative_residual(s: &Solution) -> f64 {
    let norm = s.target.norm();
    if norm > 0.0 {
        s.residual / norm
    } else {
        s.residual
    }
}

/// ΔE2000 between target and achieved, the record's `de2000`: for three-channel spaces only.
pub fn de2000(s: &Solution, setup: &Setup) -> Option<f64> {
    let space = &setup.space;
    (space.channels() == 3).then(|| space.delta_e(&s.target.0, &s.achieved.0))
}

/// What the user should know about how this solution ended, beyond its status.
pub fn solution_notes(s: &Solution) -> Vec<String> {
    let norm = s.target.norm();
    match (s.status, s.finish) {
        (Status::Diverged, _) => {
            vec![format!(
            "the residual grew {:.3e}-fold: for this basis the cycle is Gauss–Seidel on a matrix \
             that is not diagonally dominant; --dual-basis cures it",
            if norm > 0.0 { s.residual / norm } else { s.residual }
        )]
        }
        (_, Finish::LeastChange) => vec![format!(
            "the cycle stalled after {} steps short of this reachable colour; the spectrum is \
             its own moved as little as reaching the colour within the bounds needs (least \
             change, dual Newton; --no-fallback for the cycle's own)",
            s.steps
        )],
        (_, Finish::ExactFallback) => vec![format!(
            "the cycle stalled after {} steps short of this reachable colour; the spectrum is \
             the bounded least-squares one, which reaches it (a vertex of the metamer set: the \
             least change to the cycle's own did not finish; --no-fallback for the cycle's own)",
            s.steps
        )],
        (Status::Infeasible, Finish::Solver) => {
            vec![format!(
            "no spectrum within the constraints gives this colour (every one is proven at least \
             {:.3e} away); the spectrum is the cycle's own",
            s.reachability.as_ref().map_or(f64::NAN, |r| r.distance_lower_bound)
        )]
        }
        (_, Finish::NearestReachable) => vec![
            "no spectrum within the constraint gives this colour; the spectrum is the nearest \
             reachable one (bounded least squares)"
                .into(),
        ],
        _ => Vec::new(),
    }
}

/// What the user should know about how the settings were read (e.g. curves resampled), for
/// colours given as `input`: the pixel mapping's fit is said only where pixels were mapped.
pub fn setup_notes(setup: &Setup, input: ColourInput) -> Vec<String> {
    let grid = &setup.settings.grid;
    let mut notes = Vec::new();
    for (what, curves) in [
        ("response curves", &setup.space.raw),
        ("basis", &setup.system.basis),
    ] {
        if curves.resampled {
            notes.push(format!(
                "{what} `{}` resampled onto {}–{} nm at {} nm (linear, zero outside their range)",
                curves.name,
                grid.start_nm(),
                grid.end_nm(),
                grid.step_nm()
            ));
        }
    }
    if input != ColourInput::Target && !setup.space.mapping.is_exact() {
        notes.push(format!(
            "pixels map into `{}` by least squares (fit residual {:.1e})",
            setup.settings.response, setup.space.mapping.fit_residual
        ));
    }
    notes
}

/// What a whole batch says when every colour in it is out of reach because its numbers are on
/// another scale: colour-science and most tables give XYZ as 0–100 (white Y = 100), where Metamer
/// reads 0–1 (white Y = 1), so under `box:0,1` such a batch is all `infeasible`, each row with the
/// generic note. Collected row by row ([`BatchScale::add`]), merged across workers
/// ([`BatchScale::merge`]), read once ([`BatchScale::note`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BatchScale {
    /// Rows solved (not invalid).
    pub solved: usize,
    /// Of those, rows infeasible with their nearest reachable colour known.
    pub out_of_reach: usize,
    /// The largest ‖target‖ among those rows.
    pub brightest_target: f64,
    /// The largest ‖nearest reachable‖ among them: how bright a colour the constraint reaches
    /// in the targets' directions.
    pub brightest_reachable: f64,
}

impl BatchScale {
    /// Counts one solved row.
    pub fn add(&mut self, s: &Solution) {
        self.solved += 1;
        if let (Status::Infeasible, Some(r)) = (s.status, &s.reachability) {
            self.out_of_reach += 1;
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            self.brightest_target = self.brightest_target.max(s.target.norm());
            self.brightest_reachable = self.brightest_reachable.max(norm(&r.nearest));
        }
    }

    /// Both parts of a batch together.
    pub fn merge(self, o: BatchScale) -> BatchScale {
        BatchScale {
            solved: self.solved + o.solved,
            out_of_reach: self.out_of_reach + o.out_of_reach,
            brightest_target: self.brightest_target.max(o.brightest_target),
            brightest_reachable: self.brightest_reachable.max(o.brightest_reachable),
        }
    }

    /// The note, when every solved row is out of reach and the brightest target lies 20–300×
    /// beyond the brightest reachable colour: divided by 100, the batch would lie where the
    /// constraint reaches (a 0–1 batch that is merely out of gamut lies within a few times it).
    pub fn note(&self) -> Option<String> {
        if self.solved == 0 || self.out_of_reach < self.solved || self.brightest_reachable <= 0.0 {
            return None;
        }
        let ratio = self.brightest_target / self.brightest_reachable;
        (20.0..=300.0).contains(&ratio).then(|| {
            format!(
                "every colour is out of reach, the brightest {ratio:.0}× beyond the brightest \
                 reachable one: the numbers look like the 0–100 scale (colour-science's XYZ, \
                 white Y = 100; or 8-bit codes, 0–255); Metamer reads 0–1 (white Y = 1), so \
                 divide them by 100 (or 255)"
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::BatchScale;
    use crate::core::solve::cycle::{Finish, Solution, Status};
    use crate::core::solve::system::Reachability;
    use crate::core::spectra::{Achieved, Target};

    /// A solution with `status` for `target`, its nearest reachable colour `nearest` if any.
    fn solution(status: Status, target: [f64; 3], nearest: Option<[f64; 3]>) -> Solution {
        Solution {
            values: vec![0.0; 3],
            target: Target(target.to_vec()),
            achieved: Achieved(vec![0.0; 3]),
            residual: 0.0,
            threshold: 0.0,
            steps: 0,
            status,
            elapsed: std::time::Duration::ZERO,
            reachability: nearest.map(|n| Reachability {
                nearest: n.to_vec(),
                distance: 0.0,
                distance_lower_bound: 0.0,
                spectrum: vec![],
            }),
            finish: Finish::Solver,
        }
    }

    #[test]
    fn the_scale_counts_each_row_and_keeps_the_brightest_out_of_reach() {
        let mut b = BatchScale::default();
        b.add(&solution(Status::Converged, [9.0, 9.0, 9.0], None));
        b.add(&solution(
            Status::Infeasible,
            [30.0, 40.0, 0.0],
            Some([0.6, 0.8, 0.0]),
        ));
        b.add(&solution(
            Status::Infeasible,
            [3.0, 4.0, 0.0],
            Some([0.3, 0.4, 0.0]),
        ));
        // (An infeasible row whose reachability is unknown counts as solved, not out of reach.)
        b.add(&solution(Status::Infeasible, [99.0, 0.0, 0.0], None));
        assert_eq!(b, batch(4, 2, 50.0, 1.0));
        assert!(b.note().is_none(), "two rows are in reach or undecided");
    }

    fn batch(solved: usize, out_of_reach: usize, target: f64, reachable: f64) -> BatchScale {
        BatchScale {
            solved,
            out_of_reach,
            brightest_target: target,
            brightest_reachable: reachable,
        }
    }

    #[test]
    fn the_scale_note_needs_every_row_out_of_reach_20_to_300_times_over() {
        assert!(batch(24, 24, 160.0, 1.8)
            .note()
            .unwrap()
            .contains("89× beyond"));
        assert!(batch(3, 3, 20.0, 1.0).note().is_some());
        assert!(batch(3, 3, 300.0, 1.0).note().is_some());
        // Merely out of gamut, or beyond any such scale: no note.
        assert!(batch(3, 3, 19.9, 1.0).note().is_none());
        assert!(batch(3, 3, 301.0, 1.0).note().is_none());
        // One row in reach, no rows, or nothing reachable: no note.
        assert!(batch(24, 23, 160.0, 1.8).note().is_none());
        assert!(batch(0, 0, 0.0, 0.0).note().is_none());
        assert!(batch(2, 2, 50.0, 0.0).note().is_none());
        let merged = batch(1, 1, 100.0, 1.0).merge(batch(2, 2, 40.0, 1.5));
        assert_eq!(merged, batch(3, 3, 100.0, 1.5));
    }
}
