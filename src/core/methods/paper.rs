//! The paper's iterative method in the comparison frame: start from S = 0, cycle over the channels
//! adding k·Base_c so that channel c's error becomes 0 (k = diff / ∫Base_c·c dλ), apply the
//! constraint, repeat until ‖t − A·S‖ ≤ ε (`METHOD.md`; the solver is [`crate::core::solve::cycle`]).
//!
//! "An iterative method for reconstructing a spectrum from an RGB colour" (in Russian; the copy in
//! `shared/seed/` carries no bibliographic record, so the module is named after the paper, not its
//! authors).
//!
//! Assumes: any response set, basis and constraint chain; here the frame's reflectance under D65
//! with linear-sRGB curves. Four presets:
//! - `paper`: Base = the response curves, S ≥ 0, the published cycle (its default). Exact colours,
//!   implausible spectra (peaky, unbounded above);
//! - `paper-sor`: the same cycle over-relaxed (ω = 1.1), the cheap acceleration;
//! - `paper-newton`: the same problem (the minimum-norm S ≥ 0 spectrum) by the exact solver;
//! - `paper-plausible`: [`PLAUSIBLE_BASIS`] and [`PLAUSIBLE_CONSTRAINTS`] (below), the cycle.
//!
//! Failure mode: a target the constraint cannot reach (e.g. a monochromatic colour under
//! 0 ≤ S ≤ 1) ends `stalled` or `infeasible` with `converged = false`.

use super::{Accuracy, Frame, Recover, Recovery};
use crate::core::error::Result;
use crate::core::names::Choice;
use crate::core::solve::cycle::Status;
use crate::core::solve::reconstruct::{reconstruct, Settings, Setup, SolverKind};
use crate::core::spectra::space::Target;

/// The name of the paper's method at the settings panel's own settings, among the methods.
pub const PAPER_SETTINGS: &str = "paper-settings";

/// The plausible-reflectance preset's basis: the response curves through the least-slope kernel
/// of length 500 nm (`least-slope:500`, [`crate::core::spectra::basis::BasisSpec::LeastSlope`]).
///
/// Why it works: with Base_c = K·a_c, K = (DᵀD + α·I)⁻¹, the unconstrained cycle is Kaczmarz's
/// method in the metric K⁻¹, so it converges to the spectrum of least Σ(ρᵢ₊₁ − ρᵢ)² + α·Σρᵢ² that
/// has the colour: the smoothest reflectance, the criterion Smits and Burns use. The clamp to
/// [0, 1] then keeps it a reflectance. α trades two things: a larger α lets the spectrum sag
/// toward 0 away from the curves' peaks (the α·Σρᵢ² term pulls it down), a smaller one is smoother
/// still but the cycle converges ever more slowly (the metric grows ill-conditioned). α = 1e-4
/// (L = 500 nm, longer than the visible range) is where the test
/// `the_plausible_preset_is_as_close_to_the_measured_spectra_as_smits` holds and every ColorChecker
/// patch converges (`every_preset_matches_the_colorchecker_to_its_tolerance`); `metamer report`
/// measures the result.
pub const PLAUSIBLE_BASIS: &str = "least-slope:500";
/// The plausible-reflectance preset's constraint: a reflectance stays in [0, 1].
pub const PLAUSIBLE_CONSTRAINTS: &[&str] = &["box:0,1"];

/// A configuration of the paper's method (basis, constraint chain, solver, accuracy).
#[derive(Debug, Clone, PartialEq)]
pub struct PaperMethod {
    /// The preset's name (`paper`, `paper-newton`, `paper-plausible`).
    pub name: &'static str,
    /// A basis spelling.
    pub basis: String,
    /// Constraint spellings.
    pub constraints: Vec<String>,
    /// The solver.
    pub solver: SolverKind,
    /// ε (relative) and the step cap.
    pub accuracy: Accuracy,
    /// An absolute ε as well, if any (the explorer's settings may carry one).
    pub abs_eps: Option<f64>,
    /// The channel order (`cyclic`, the paper's, or `largest-residual`).
    pub order: String,
}

/// The paper's default accuracy: relative ε = 1e-6 and the solver's step cap of 100 000.
pub const DEFAULT_ACCURACY: Accuracy = Accuracy {
    rel_tolerance: 1e-6,
    max_iterations: 100_000,
};

impl PaperMethod {
    /// Base = response, S ≥ 0, the cycle.
    pub fn default_cycle() -> Self {
        Self {
            name: "paper",
            basis: "response".into(),
            constraints: vec!["nonneg".into()],
            solver: SolverKind::Cycle,
            accuracy: DEFAULT_ACCURACY,
            abs_eps: None,
            order: "cyclic".into(),
        }
    }

    /// The same cycle over-relaxed (ω = [`crate::core::solve::reconstruct::SOR_OMEGA`]).
    pub fn sor() -> Self {
        Self {
            name: "paper-sor",
            solver: SolverKind::CycleSor,
            ..Self::default_cycle()
        }
    }

    /// The same problem by the exact solver.
    pub fn newton() -> Self {
        Self {
            name: "paper-newton",
            solver: SolverKind::Newton,
            ..Self::default_cycle()
        }
    }

    /// The plausible-reflectance preset (module doc).
    pub fn plausible() -> Self {
        Self {
            name: "paper-plausible",
            basis: PLAUSIBLE_BASIS.into(),
            constraints: PLAUSIBLE_CONSTRAINTS
                .iter()
                .map(|s| s.to_string())
                .collect(),
            ..Self::default_cycle()
        }
    }

    /// The paper's method at reconstruction settings, if they are in `frame`'s response, mode and
    /// grid (else its answer would not be comparable), named [`PAPER_SETTINGS`].
    pub fn from_settings(settings: &Settings, frame: &Frame) -> Option<Self> {
        let in_frame = settings.response == super::frame::RESPONSE
            && settings.mode == super::frame::MODE
            && settings.grid == *frame.grid();
        in_frame.then(|| Self {
            name: PAPER_SETTINGS,
            basis: settings.basis.clone(),
            constraints: settings.constraints.clone(),
            solver: SolverKind::parse(&settings.solver).unwrap_or_default(),
            accuracy: Accuracy {
                rel_tolerance: settings.rel_eps.unwrap_or(DEFAULT_ACCURACY.rel_tolerance),
                max_iterations: settings.max_steps,
            },
            abs_eps: settings.eps,
            order: settings.order.clone(),
        })
    }

    /// The preset's name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// `basis=… constraint=… solver=… rel_eps=… max_steps=…` (and `eps=…`, `order=…` where they
    /// differ from the defaults).
    pub fn settings(&self) -> String {
        let mut s = format!(
            "basis={} constraint={} solver={} rel_eps={:e} max_steps={}",
            self.basis,
            self.constraints.join("+"),
            self.solver.name(),
            self.accuracy.rel_tolerance,
            self.accuracy.max_iterations
        );
        if let Some(e) = self.abs_eps {
            s.push_str(&format!(" eps={e:e}"));
        }
        if self.order != "cyclic" {
            s.push_str(&format!(" order={}", self.order));
        }
        s
    }

    /// The same with another accuracy.
    pub fn with_accuracy(&self, accuracy: Accuracy) -> Self {
        Self {
            accuracy,
            ..self.clone()
        }
    }

    /// The reconstruction settings in `frame`'s response and mode.
    pub fn reconstruct_settings(&self, frame: &Frame) -> Settings {
        Settings {
            response: super::frame::RESPONSE.into(),
            basis: self.basis.clone(),
            constraints: self.constraints.clone(),
            mode: super::frame::MODE.into(),
            eps: self.abs_eps,
            rel_eps: Some(self.accuracy.rel_tolerance),
            max_steps: self.accuracy.max_iterations,
            order: self.order.clone(),
            solver: self.solver.name().into(),
            grid: *frame.grid(),
            dual_basis: false,
            // The report measures the method itself: its own iterate, never a fallback's.
            fallback: false,
            luminance: "auto".into(),
        }
    }

    /// Builds the system once.
    pub fn prepare(&self, frame: &Frame) -> Result<PaperRecover> {
        Ok(PaperRecover {
            setup: self.reconstruct_settings(frame).prepare()?,
        })
    }
}

/// The prepared method: the checked system and solver settings.
#[derive(Debug, Clone)]
pub struct PaperRecover {
    /// What the settings built.
    pub setup: Setup,
}

impl Recover for PaperRecover {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        let s = reconstruct(target, &self.setup)?;
        Ok(Recovery {
            converged: s.status == Status::Converged,
            values: s.values,
            iterations: s.steps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_matches_the_colorchecker_to_its_tolerance() {
        let f = Frame::new().unwrap();
        for m in [
            PaperMethod::default_cycle(),
            PaperMethod::sor(),
            PaperMethod::newton(),
            PaperMethod::plausible(),
        ] {
            let p = m.prepare(&f).unwrap();
            for rho in f.colorchecker() {
                let t = f.target_of(&rho);
                let r = p.recover(&t).unwrap();
                assert!(r.converged, "{} did not converge", m.name);
                let residual = t.distance(&f.space.achieved(&r.values));
                assert!(
                    residual <= 1e-6 * t.norm() * (1.0 + 1e-9),
                    "{}: {residual}",
                    m.name
                );
                assert!(r.values.iter().all(|v| *v >= 0.0));
            }
        }
    }

    #[test]
    fn the_plausible_preset_is_as_close_to_the_measured_spectra_as_smits() {
        use crate::core::methods::{rmse, smits1999::Smits1999};
        let f = Frame::new().unwrap();
        let plausible = PaperMethod::plausible().prepare(&f).unwrap();
        let default = PaperMethod::default_cycle().prepare(&f).unwrap();
        let smits = Smits1999::new(&f).unwrap();
        let mean = |m: &dyn Recover| {
            f.colorchecker()
                .iter()
                .map(|rho| rmse(&m.recover(&f.target_of(rho)).unwrap().values, rho))
                .sum::<f64>()
                / 24.0
        };
        let (p, d, s) = (mean(&plausible), mean(&default), mean(&smits));
        assert!(p <= 1.02 * s, "plausible {p} vs Smits {s}");
        assert!(p < d / 2.0, "plausible {p} vs the default {d}");
        let r = plausible
            .recover(&f.target_of(&f.colorchecker()[0]))
            .unwrap();
        assert!(r.values.iter().all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn a_colour_the_constraint_cannot_reach_is_not_converged() {
        // Brighter than the perfect white: no reflectance in [0, 1] has this colour.
        let f = Frame::new().unwrap();
        let p = PaperMethod::plausible().prepare(&f).unwrap();
        let t = f.target_of(&vec![1.3; f.samples()]);
        let r = p.recover(&t).unwrap();
        assert!(!r.converged);
        assert!(r.values.iter().all(|v| (0.0..=1.0).contains(v)));
        assert!(t.distance(&f.space.achieved(&r.values)) > 0.1 * t.norm());
    }

    #[test]
    fn a_step_cap_of_one_is_reported_as_not_converged() {
        let f = Frame::new().unwrap();
        let m = PaperMethod::default_cycle().with_accuracy(Accuracy::new(1e-12, 1).unwrap());
        let p = m.prepare(&f).unwrap();
        let r = p.recover(&Target(vec![0.2, 0.4, 0.3])).unwrap();
        assert!(!r.converged);
        assert_eq!(r.iterations, 1);
    }
}
