//! Constraints: procedures `Constrain(S)` that move a "wrong" spectrum toward a "right" one.
//!
//! The paper applies one after every correction step (its choice: set negative values to 0).
//! Each constraint here is a value implementing [`Constraint`]; new ones are added by implementing
//! the trait. They compose into a [`Chain`], applied in the order given.
//!
//! Two kinds exist. *Sets* (non-negative, box, slope limit, band) have a feasible region and a
//! [`Constraint::violation`] that is 0 inside it; `apply` maps any spectrum into the set. *Operators*
//! (smoothing) reshape the spectrum and have no region, so their violation is always 0.
//!
//! | file | what it holds |
//! |------|---------------|
//! | `nonneg.rs`, `box_bound.rs`, `slope.rs`, `band.rs` | the sets: S ≥ 0, LO ≤ S ≤ HI, \|ΔS\| ≤ D, zero outside a band |
//! | `smooth.rs` | the operator: a Gaussian blur |
//! | `chain.rs` | constraints applied in order ([`Chain`]) |
//! | `linear.rs` | a chain as linear inequalities, for the exact solvers and the envelope |

mod band;
mod box_bound;
mod chain;
mod linear;
mod nonneg;
mod slope;
mod smooth;

pub use band::Band;
pub use box_bound::BoxBound;
pub use chain::Chain;
pub use linear::{LinearRegion, LinearRows};
pub use nonneg::NonNegative;
pub use slope::SlopeLimit;
pub use smooth::Smooth;

use crate::core::error::{Error, Result};
use crate::core::spectra::grid::WavelengthGrid;
use std::fmt::Debug;
use std::sync::Arc;

/// A step that moves a spectrum toward what is physically allowed or plausible.
pub trait Constraint: Debug + Send + Sync {
    /// The command-line spelling, e.g. `box:0,1`; [`parse_constraint`] reads it back.
    fn spec(&self) -> String;
    /// Moves `values` (samples on `grid`) into the constraint, in place.
    fn apply(&self, values: &mut [f64], grid: &WavelengthGrid);
    /// How far `values` is outside the constraint (0 inside); always 0 for operators such as smoothing.
    fn violation(&self, values: &[f64], grid: &WavelengthGrid) -> f64;
    /// For a constraint that is a plain bound lo ≤ S(λ) ≤ hi at every sample, those bounds; the
    /// exact solvers and the reachability test handle exactly these. `None` for anything else.
    fn bounds(&self) -> Option<(f64, f64)> {
        None
    }
    /// The same constraint for spectra multiplied by `factor` > 0: S is allowed exactly when
    /// factor·S is allowed by the scaled one. Bounds and slope limits scale with the spectrum;
    /// S ≥ 0, bands and smoothing are homogeneous and come back unchanged. (The solvers scale a
    /// target of extreme magnitude into the normal range and the problem with it.)
    fn scaled(&self, factor: f64) -> Arc<dyn Constraint>;
    /// For a set constraint, intersects `region` with its set and returns `true`; `false` for an
    /// operator (smoothing), which has no set to write as linear inequalities. By default the
    /// plain [`Constraint::bounds`] at every sample, if there are any.
    fn narrow(&self, region: &mut LinearRegion, grid: &WavelengthGrid) -> bool {
        match self.bounds() {
            Some((lo, hi)) => {
                region.bound(lo, hi, grid, |_| true);
                true
            }
            None => false,
        }
    }
}

/// One way to spell a constraint: the form [`parse_constraint`] reads, a short name for menus, and
/// what it does (the CLI's `curves` list and the explorer's tooltips both read this).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConstraintForm {
    /// The spelling, with its parameters in capitals (`box:LO,HI`).
    pub form: &'static str,
    /// A short name for menus.
    pub label: &'static str,
    /// What it does, in a sentence.
    pub help: &'static str,
}

impl ConstraintForm {
    /// The name before the `:` (`box`).
    pub fn name(&self) -> &'static str {
        self.form.split(':').next().unwrap_or(self.form)
    }

    /// The form of the constraint called `name` (`box`, `slope`, …).
    pub fn of(name: &str) -> Option<&'static ConstraintForm> {
        CONSTRAINT_FORMS.iter().find(|f| f.name() == name)
    }
}

/// The spellings [`parse_constraint`] accepts, with what each does.
pub const CONSTRAINT_FORMS: &[ConstraintForm] = &[
    ConstraintForm {
        form: "none",
        label: "none",
        help: "no constraint: the unconstrained cycle (minimum-norm solution)",
    },
    ConstraintForm {
        form: "nonneg",
        label: "non-negative",
        help: "S(λ) ≥ 0: negative samples are set to 0 after every step (the paper's choice)",
    },
    ConstraintForm {
        form: "box:LO,HI",
        label: "box",
        help: "LO ≤ S(λ) ≤ HI: samples are clipped; box:0,1 is a physical reflectance",
    },
    ConstraintForm {
        form: "slope:D",
        label: "slope limit",
        help: "|S(λᵢ₊₁) − S(λᵢ)| ≤ D per grid step: the mean of a forward and a backward clamping pass",
    },
    ConstraintForm {
        form: "smooth:SIGMA",
        label: "smooth",
        help: "Gaussian blur of standard deviation SIGMA nm. An operator, not a bound: the cycle usually settles slightly off the colour, and says so (stalled)",
    },
    ConstraintForm {
        form: "band:LO,HI",
        label: "band",
        help: "S(λ) = 0 outside LO–HI nm",
    },
];

/// Reads one constraint from its spelling (see [`CONSTRAINT_FORMS`]); `none` gives `None`.
pub fn parse_constraint(spec: &str) -> Result<Option<Box<dyn Constraint>>> {
    let spec = spec.trim();
    let (name, args) = spec.split_once(':').unwrap_or((spec, ""));
    let bad = |why: String| Error::BadConstraint {
        spec: spec.to_string(),
        why,
    };
    let numbers = |count: usize| -> Result<Vec<f64>> {
        let parts: Vec<&str> = args.split(',').map(str::trim).collect();
        if args.is_empty() || parts.len() != count {
            return Err(bad(format!("expected {count} number(s) after `{name}:`")));
        }
        parts
            .iter()
            .map(|p| match p.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(format!("`{p}` is not a finite number"))),
            })
            .collect()
    };
    let no_args = || -> Result<()> {
        if args.is_empty() {
            Ok(())
        } else {
            Err(bad(format!("`{name}` takes no parameters")))
        }
    };
    Ok(Some(match name {
        "none" => {
            no_args()?;
            return Ok(None);
        }
        "nonneg" => {
            no_args()?;
            Box::new(NonNegative)
        }
        "box" => {
            let v = numbers(2)?;
            Box::new(BoxBound::new(v[0], v[1]).map_err(bad)?)
        }
        "slope" => Box::new(SlopeLimit::new(numbers(1)?[0]).map_err(bad)?),
        "smooth" => Box::new(Smooth::new(numbers(1)?[0]).map_err(bad)?),
        "band" => {
            let v = numbers(2)?;
            Box::new(Band::new(v[0], v[1]).map_err(bad)?)
        }
        _ => {
            let valid: Vec<&str> = CONSTRAINT_FORMS.iter().map(|f| f.form).collect();
            return Err(bad(format!(
                "unknown constraint; valid: {}",
                valid.join(", ")
            )));
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_round_trip() {
        for spec in [
            "nonneg",
            "box:0,1",
            "slope:0.05",
            "smooth:15",
            "band:400,700",
        ] {
            let c = parse_constraint(spec).unwrap().unwrap();
            assert_eq!(c.spec(), spec);
        }
        assert!(parse_constraint("none").unwrap().is_none());
    }

    #[test]
    fn every_form_is_found_by_its_name_and_parses() {
        let names: Vec<&str> = CONSTRAINT_FORMS.iter().map(|f| f.name()).collect();
        assert_eq!(names, ["none", "nonneg", "box", "slope", "smooth", "band"]);
        for form in CONSTRAINT_FORMS {
            assert_eq!(ConstraintForm::of(form.name()), Some(form));
            // The form with its parameters filled in is what the parser reads.
            let spec = form
                .form
                .replace("LO,HI", "400,700")
                .replace(":D", ":0.1")
                .replace("SIGMA", "5");
            let parsed = parse_constraint(&spec).unwrap();
            assert_eq!(parsed.map(|c| c.spec()).unwrap_or("none".into()), spec);
        }
        assert_eq!(ConstraintForm::of("clip"), None);
        assert_eq!(ConstraintForm::of("box:LO,HI"), None);
    }

    #[test]
    fn bad_specs_say_why() {
        for (spec, needle) in [
            ("box:1,0", "LO"),
            ("box:0", "2 number"),
            ("slope:-1", "> 0"),
            // Read as a number first, so the message names the text, not the parameter.
            ("smooth:nan", "`nan` is not a finite number"),
            ("box:0,inf", "`inf` is not a finite number"),
            ("slope:x", "`x` is not a finite number"),
            ("band:700,400", "LO"),
            ("clip", "valid: none, nonneg"),
            ("nonneg:3", "no parameters"),
        ] {
            let e = parse_constraint(spec).unwrap_err().to_string();
            assert!(e.contains(needle), "{spec}: {e}");
        }
    }
}
