//! Reference methods for recovering a reflectance from a colour, one module each, reached through
//! one dispatcher: [`Method::parse`] names a method, [`Method::prepare`] builds what it needs once
//! (bases, tables, matrices), and [`Recover::recover`] turns one target into a spectrum.
//!
//! Every method works in the same [`Frame`] (reflectance under D65, linear sRGB, 380–780 nm at
//! 5 nm), so their errors against the same targets can be compared; `metamer report` does that and
//! the explorer's "Compare" view shows it for one pixel.
//!
//! | name | module | kind |
//! | --- | --- | --- |
//! | `paper`, `paper-sor`, `paper-newton`, `paper-plausible` | [`paper`] | iterative (the paper's method) |
//! | `phosphors` | [`phosphors`] | closed form, unbounded (the paper's ref. \[1\]) |
//! | `glassner1989` | [`glassner1989`] | closed form, unbounded (ref. \[2\]) |
//! | `smits1999` | [`smits1999`] | closed form, bounded (ref. \[3\]) |
//! | `jakob2019`, `jakob2019-table` | [`jakob2019`] | Gauss–Newton fit / coefficient table, bounded |
//! | `burns2020-llss`, `burns2020-illss` | [`burns2020`] | Newton, positive / bounded |
//! | `mallett2019` | [`mallett2019`] | closed form, bounded inside the sRGB cube |
//! | `otsu2018` | [`otsu2018`] | closed form, data-driven |
//!
//! Beside them: [`frame`] (the common frame), [`linear`] (what the closed forms share),
//! [`compare`] (every method on one colour) and [`record`] (what the CLI prints per colour).

pub mod burns2020;
pub mod compare;
pub mod frame;
pub mod glassner1989;
pub mod jakob2019;
pub mod linear;
pub mod mallett2019;
pub mod otsu2018;
pub mod paper;
pub mod phosphors;
pub mod record;
pub mod smits1999;

pub use frame::{rmse, Frame};

use crate::core::error::{Error, Result};
use crate::core::spectra::space::Target;
use std::path::PathBuf;

/// How close an iterative method must come, and how long it may try.
///
/// The default, 1e-6 relative, is the paper solver's default tolerance; each method documents what
/// one iteration is (a channel step of the cycle, a Newton or Gauss–Newton step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accuracy {
    /// Stop when ‖t − A·ρ‖ ≤ tolerance · ‖t‖ (finite, > 0).
    pub rel_tolerance: f64,
    /// Stop after this many iterations whatever the residual (≥ 1).
    pub max_iterations: usize,
}

impl Accuracy {
    /// `rel_tolerance` with `max_iterations`, checked.
    pub fn new(rel_tolerance: f64, max_iterations: usize) -> Result<Self> {
        if !(rel_tolerance.is_finite() && rel_tolerance > 0.0) {
            return Err(Error::BadTolerance {
                name: "the relative tolerance",
                value: rel_tolerance,
            });
        }
        if max_iterations == 0 {
            return Err(Error::BadArgument(
                "the iteration cap must be at least 1".into(),
            ));
        }
        Ok(Self {
            rel_tolerance,
            max_iterations,
        })
    }

    /// The absolute bound on ‖t − A·ρ‖ for a target (an absolute floor of 1e-14 keeps black reachable).
    pub fn threshold(&self, target: &Target) -> f64 {
        (self.rel_tolerance * target.norm()).max(1e-14)
    }
}

/// What a method returns for one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// The reflectance, one value per grid sample (it may leave [0, 1] where the method allows).
    pub values: Vec<f64>,
    /// Iterations taken (0 for a closed-form method).
    pub iterations: usize,
    /// Whether the method met its accuracy: closed-form methods always do what they do, so `true`;
    /// an iterative method that stopped on its cap or could not progress says `false`.
    pub converged: bool,
}

impl Recovery {
    /// A closed-form result.
    pub fn direct(values: Vec<f64>) -> Self {
        Self {
            values,
            iterations: 0,
            converged: true,
        }
    }
}

/// A prepared method: everything it needs is built; [`Recover::recover`] does one target.
pub trait Recover: Send + Sync {
    /// The reflectance for `target` (errors: a non-finite target; nothing else is an error, a
    /// target outside the method's domain gives its best answer with `converged = false` or a
    /// spectrum outside [0, 1], which the caller measures).
    fn recover(&self, target: &Target) -> Result<Recovery>;
}

/// What preparing a method may use: a directory to cache generated tables in, a progress sink
/// and a cancel flag (generating the Jakob table takes seconds).
pub struct Preparation<'a> {
    /// Where generated tables are kept between runs (`None`: generate in memory every time).
    pub cache_dir: Option<PathBuf>,
    /// Called with a fraction in [0, 1] while a table is generated.
    pub progress: &'a (dyn Fn(f64) + Sync),
    /// Asked now and then while a table is generated; `true` stops it with [`Error::Cancelled`].
    pub cancelled: &'a (dyn Fn() -> bool + Sync),
}

impl Default for Preparation<'_> {
    fn default() -> Self {
        Self {
            cache_dir: None,
            progress: &|_| {},
            cancelled: &|| false,
        }
    }
}

impl Preparation<'_> {
    /// The user's cache directory for generated tables: `$METAMER_CACHE_DIR`, else the platform's
    /// own (by `directories`: `$XDG_CACHE_HOME/metamer` or `~/.cache/metamer` on Linux,
    /// `~/Library/Caches/metamer` on macOS, `%LOCALAPPDATA%\metamer\cache` on Windows); `None`
    /// when there is no home folder.
    pub fn default_cache_dir() -> Option<PathBuf> {
        std::env::var_os("METAMER_CACHE_DIR")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| {
                directories::ProjectDirs::from("", "", "metamer")
                    .map(|d| d.cache_dir().to_path_buf())
            })
    }
}

/// A method and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum Method {
    /// The paper's iterative method with a basis, a constraint chain and a solver.
    Paper(paper::PaperMethod),
    /// A 3×3 combination of CRT phosphor spectra (the paper's ref. \[1\]).
    Phosphors,
    /// Glassner 1989: constant, sine and cosine.
    Glassner1989,
    /// Smits 1999: seven smooth bounded basis spectra.
    Smits1999,
    /// Jakob & Hanika 2019 by a Gauss–Newton fit per colour.
    Jakob2019(Accuracy),
    /// Jakob & Hanika 2019 by a precomputed coefficient table of this resolution per axis.
    Jakob2019Table(usize),
    /// Burns 2020 least log slope squared.
    Burns2020Llss(Accuracy),
    /// Burns 2020 iterative LLSS, bounded by 1.
    Burns2020Illss(Accuracy),
    /// Mallett & Yuksel 2019: three fixed sRGB basis reflectances.
    Mallett2019,
    /// Otsu et al. 2018: clustered PCA bases; `clip` clips the result to [0, 1] as published.
    Otsu2018 {
        /// Clip the reconstruction to [0, 1] (the method itself can leave it).
        clip: bool,
    },
}

/// The method names [`Method::parse`] reads, with a one-line description each.
pub const METHODS: &[(&str, &str)] = &[
    (
        "paper",
        "the paper's cycle: Base = response curves, S ≥ 0 (its default)",
    ),
    (
        "paper-sor",
        "the paper's cycle over-relaxed, ω = 1.1 (response basis, S ≥ 0)",
    ),
    (
        "paper-newton",
        "the paper's problem (response basis, S ≥ 0) by the exact Newton solver",
    ),
    (
        "paper-plausible",
        "the paper's cycle with the plausible-reflectance preset: least-slope basis, 0 ≤ S ≤ 1",
    ),
    (
        "phosphors",
        "3×3 combination of CRT phosphor spectra (ref. [1]; unbounded)",
    ),
    (
        "glassner1989",
        "constant, sine, cosine, 3×3 solve (ref. [2]; unbounded)",
    ),
    (
        "smits1999",
        "seven smoothest bounded spectra, combined by Smits' rule (ref. [3])",
    ),
    (
        "jakob2019",
        "sigmoid of a quadratic, Gauss–Newton fit per colour (bounded)",
    ),
    (
        "jakob2019-table",
        "sigmoid of a quadratic, coefficients from a 3×64³ table (bounded)",
    ),
    (
        "burns2020-llss",
        "least log slope squared, Newton (positive, unbounded above)",
    ),
    (
        "burns2020-illss",
        "iterative least log slope squared, Newton (0 < ρ ≤ 1)",
    ),
    (
        "mallett2019",
        "three fixed sRGB basis reflectances (bounded in the sRGB cube)",
    ),
    (
        "otsu2018",
        "clustered PCA of measured reflectances, clipped to [0, 1]",
    ),
];

/// The default resolution of the Jakob & Hanika table per axis (the paper's 64).
pub const JAKOB_TABLE_RESOLUTION: usize = 64;

impl Method {
    /// A method by name with its default parameters; an unknown name lists the valid ones.
    pub fn parse(name: &str) -> Result<Self> {
        let iterative = Accuracy {
            rel_tolerance: 1e-6,
            max_iterations: 50,
        };
        Ok(match name.trim() {
            "paper" => Self::Paper(paper::PaperMethod::default_cycle()),
            "paper-sor" => Self::Paper(paper::PaperMethod::sor()),
            "paper-newton" => Self::Paper(paper::PaperMethod::newton()),
            "paper-plausible" => Self::Paper(paper::PaperMethod::plausible()),
            "phosphors" => Self::Phosphors,
            "glassner1989" => Self::Glassner1989,
            "smits1999" => Self::Smits1999,
            "jakob2019" => Self::Jakob2019(iterative),
            "jakob2019-table" => Self::Jakob2019Table(JAKOB_TABLE_RESOLUTION),
            "burns2020-llss" => Self::Burns2020Llss(iterative),
            "burns2020-illss" => Self::Burns2020Illss(iterative),
            "mallett2019" => Self::Mallett2019,
            "otsu2018" => Self::Otsu2018 { clip: true },
            other => {
                return Err(Error::UnknownName {
                    kind: "method",
                    name: other.into(),
                    valid: METHODS
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", "),
                })
            }
        })
    }

    /// Every method with its default parameters, in the order of [`METHODS`].
    pub fn all() -> Vec<Self> {
        METHODS
            .iter()
            .map(|(n, _)| Self::parse(n).expect("every listed method parses"))
            .collect()
    }

    /// The name [`Method::parse`] reads back (the family, without parameters).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Paper(p) => p.name(),
            Self::Phosphors => "phosphors",
            Self::Glassner1989 => "glassner1989",
            Self::Smits1999 => "smits1999",
            Self::Jakob2019(_) => "jakob2019",
            Self::Jakob2019Table(_) => "jakob2019-table",
            Self::Burns2020Llss(_) => "burns2020-llss",
            Self::Burns2020Illss(_) => "burns2020-illss",
            Self::Mallett2019 => "mallett2019",
            Self::Otsu2018 { .. } => "otsu2018",
        }
    }

    /// The parameters in one short string, e.g. `rel_eps=1e-6 max_steps=100000` (empty for none).
    pub fn settings(&self) -> String {
        let acc = |a: &Accuracy| {
            format!(
                "rel_eps={:e} max_iter={}",
                a.rel_tolerance, a.max_iterations
            )
        };
        match self {
            Self::Paper(p) => p.settings(),
            Self::Jakob2019(a) | Self::Burns2020Llss(a) | Self::Burns2020Illss(a) => acc(a),
            Self::Jakob2019Table(r) => format!("resolution={r}"),
            Self::Otsu2018 { clip } => format!("clip={clip}"),
            _ => String::new(),
        }
    }

    /// True for methods whose error depends on an accuracy or budget (they get a ladder in the report).
    pub fn is_iterative(&self) -> bool {
        matches!(
            self,
            Self::Paper(_) | Self::Jakob2019(_) | Self::Burns2020Llss(_) | Self::Burns2020Illss(_)
        )
    }

    /// The accuracy of an iterative method.
    pub fn accuracy(&self) -> Option<Accuracy> {
        match self {
            Self::Paper(p) => Some(p.accuracy),
            Self::Jakob2019(a) | Self::Burns2020Llss(a) | Self::Burns2020Illss(a) => Some(*a),
            _ => None,
        }
    }

    /// The same method with another accuracy (methods without one are returned unchanged).
    pub fn with_accuracy(&self, accuracy: Accuracy) -> Self {
        match self {
            Self::Paper(p) => Self::Paper(p.with_accuracy(accuracy)),
            Self::Jakob2019(_) => Self::Jakob2019(accuracy),
            Self::Burns2020Llss(_) => Self::Burns2020Llss(accuracy),
            Self::Burns2020Illss(_) => Self::Burns2020Illss(accuracy),
            other => other.clone(),
        }
    }

    /// Builds what the method needs (bases, matrices, the Jakob table) for `frame`.
    pub fn prepare(&self, frame: &Frame, how: &Preparation) -> Result<Box<dyn Recover>> {
        Ok(match self {
            Self::Paper(p) => Box::new(p.prepare(frame)?),
            Self::Phosphors => Box::new(phosphors::prepare(frame)?),
            Self::Glassner1989 => Box::new(glassner1989::prepare(frame)?),
            Self::Smits1999 => Box::new(smits1999::Smits1999::new(frame)?),
            Self::Jakob2019(a) => Box::new(jakob2019::Jakob2019Fit::new(frame, *a)?),
            Self::Jakob2019Table(r) => {
                Box::new(jakob2019::Jakob2019Table::prepare(frame, *r, how)?)
            }
            Self::Burns2020Llss(a) => Box::new(burns2020::Llss::new(frame, *a)?),
            Self::Burns2020Illss(a) => Box::new(burns2020::Illss::new(frame, *a)?),
            Self::Mallett2019 => Box::new(mallett2019::Mallett2019::new(frame)?),
            Self::Otsu2018 { clip } => Box::new(otsu2018::Otsu2018::new(frame, *clip)?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_lists_the_valid() {
        for (name, _) in METHODS {
            assert_eq!(Method::parse(name).unwrap().name(), *name);
        }
        let e = Method::parse("meng2015").unwrap_err().to_string();
        assert!(e.contains("meng2015") && e.contains("smits1999"), "{e}");
    }

    #[test]
    fn accuracy_refuses_bad_values() {
        assert!(Accuracy::new(0.0, 10).is_err());
        assert!(Accuracy::new(-1e-3, 10).is_err());
        assert!(Accuracy::new(f64::NAN, 10).is_err());
        assert!(Accuracy::new(1e-3, 0).is_err());
        assert!(Accuracy::new(1e-3, 1).is_ok());
    }
}
