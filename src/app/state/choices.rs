//! The explorer's editable settings, as the user chooses them, and their translation to core
//! [`Settings`]. This is what persists between runs (serde).

use crate::core::solve::constraint::ConstraintForm;
use crate::core::solve::reconstruct::Settings;
use crate::core::spectra::basis::BasisSpec;
use serde::{Deserialize, Serialize};

/// Which basis functions, as chosen in the settings panel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum BasisChoice {
    /// The response curves themselves (the paper's default).
    Response,
    /// CRT phosphor emission spectra.
    Phosphors,
    /// Constant, sine, cosine (Glassner 1989).
    Glassner,
    /// One Gaussian per channel: (centre nm, σ nm).
    Gaussians(Vec<(f64, f64)>),
    /// The response curves through the least-slope kernel of this length (nm).
    #[serde(alias = "Smoothed")]
    LeastSlope(f64),
    /// A CSV file.
    Csv(String),
}

/// One link of the constraint chain, with its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ConstraintChoice {
    /// S ≥ 0.
    NonNegative,
    /// lo ≤ S ≤ hi.
    Box {
        /// The lower bound.
        lo: f64,
        /// The upper bound.
        hi: f64,
    },
    /// |ΔS| ≤ d per grid step.
    Slope {
        /// The largest change between neighbouring samples.
        d: f64,
    },
    /// Gaussian blur, σ nm.
    Smooth {
        /// The blur's standard deviation, nm.
        sigma_nm: f64,
    },
    /// S = 0 outside [lo, hi] nm.
    Band {
        /// The band's lower edge, nm.
        lo_nm: f64,
        /// The band's upper edge, nm.
        hi_nm: f64,
    },
}

impl ConstraintChoice {
    /// Every kind with default parameters, for the "add" menu.
    pub const KINDS: [ConstraintChoice; 5] = [
        ConstraintChoice::NonNegative,
        ConstraintChoice::Box { lo: 0.0, hi: 1.0 },
        ConstraintChoice::Slope { d: 0.05 },
        ConstraintChoice::Smooth { sigma_nm: 15.0 },
        ConstraintChoice::Band {
            lo_nm: 400.0,
            hi_nm: 700.0,
        },
    ];

    /// The core spelling, e.g. `box:0,1`.
    pub fn spec(&self) -> String {
        match *self {
            Self::NonNegative => "nonneg".into(),
            Self::Box { lo, hi } => format!("box:{lo},{hi}"),
            Self::Slope { d } => format!("slope:{d}"),
            Self::Smooth { sigma_nm } => format!("smooth:{sigma_nm}"),
            Self::Band { lo_nm, hi_nm } => format!("band:{lo_nm},{hi_nm}"),
        }
    }

    /// The core's name of this kind (`nonneg`, `box`, …).
    fn core_name(&self) -> &'static str {
        match self {
            Self::NonNegative => "nonneg",
            Self::Box { .. } => "box",
            Self::Slope { .. } => "slope",
            Self::Smooth { .. } => "smooth",
            Self::Band { .. } => "band",
        }
    }

    /// The core's description of this kind ([`crate::core::solve::constraint::CONSTRAINT_FORMS`]).
    fn form(&self) -> &'static ConstraintForm {
        ConstraintForm::of(self.core_name()).expect("every kind has a form")
    }

    /// A short name for menus.
    pub fn kind_name(&self) -> &'static str {
        self.form().label
    }

    /// What it does, for tooltips.
    pub fn help(&self) -> &'static str {
        self.form().help
    }
}

/// Every choice the settings panel offers (fields missing from a file take their defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Choices {
    /// A built-in response set name, or a CSV path.
    pub response: String,
    /// The basis.
    pub basis: BasisChoice,
    /// The constraint chain, in order.
    pub constraints: Vec<ConstraintChoice>,
    /// Reflectance (true) or emission mode.
    pub reflectance: bool,
    /// The illuminant in reflectance mode (built-in name or CSV path).
    pub illuminant: String,
    /// Relative tolerance.
    pub rel_eps: f64,
    /// Absolute tolerance, when enabled.
    pub abs_eps: Option<f64>,
    /// Step cap.
    pub max_steps: usize,
    /// `cyclic` or `largest-residual`.
    pub order: String,
    /// The solver's name (`cycle`, `cycle-sor`, `newton`).
    #[serde(default = "default_solver")]
    pub solver: String,
    /// Use the basis's biorthogonal dual (each step leaves the other channels alone).
    #[serde(default)]
    pub dual_basis: bool,
    /// Finish a stalled cycle by the least change to its spectrum (bounded least squares the
    /// last resort) and an unreachable colour by the nearest reachable spectrum; off keeps the
    /// cycle's own, as the CLI's `--no-fallback`.
    #[serde(default = "yes")]
    pub fallback: bool,
    /// Which ȳ sets reflectance mode's scale (`auto`, `cie1931`, `channel:NAME`:
    /// [`crate::core::spectra::luminance`]).
    #[serde(default = "auto")]
    pub luminance: String,
}

/// The default of [`Choices::luminance`] in sessions saved before it existed.
fn auto() -> String {
    "auto".into()
}

fn default_solver() -> String {
    "cycle".into()
}

/// The default of [`Choices::fallback`] in sessions saved before it existed.
fn yes() -> bool {
    true
}

impl Default for Choices {
    /// A photo's natural reading, and the built-in scene's: reflectances under D65 in [0, 1]
    /// (physical surfaces), linear sRGB, the paper's basis. The command line's `slices` and `cube`
    /// default to the same, so default slices are the same in both.
    fn default() -> Self {
        Self {
            response: "srgb".into(),
            basis: BasisChoice::Response,
            constraints: vec![ConstraintChoice::Box { lo: 0.0, hi: 1.0 }],
            reflectance: true,
            illuminant: "d65".into(),
            rel_eps: 1e-6,
            abs_eps: None,
            max_steps: 100_000,
            order: "cyclic".into(),
            solver: default_solver(),
            dual_basis: false,
            fallback: true,
            luminance: auto(),
        }
    }
}

impl Choices {
    /// The plausible-reflectance preset of the paper's method
    /// ([`crate::core::methods::paper::PLAUSIBLE_BASIS`]): reflectance under D65, Base = the
    /// least-slope kernel applied to the response curves, 0 ≤ S ≤ 1, the cycle. The response set
    /// and the tolerance are kept.
    pub fn apply_plausible_preset(&mut self) {
        let basis = crate::core::methods::paper::PLAUSIBLE_BASIS;
        let length = basis
            .strip_prefix("least-slope:")
            .and_then(|l| l.parse().ok())
            .expect("the preset's basis is a least-slope kernel");
        self.basis = BasisChoice::LeastSlope(length);
        self.constraints = vec![ConstraintChoice::Box { lo: 0.0, hi: 1.0 }];
        self.reflectance = true;
        self.illuminant = "d65".into();
        self.solver = "cycle".into();
    }

    /// The core settings these choices name.
    pub fn to_settings(&self) -> Settings {
        // The core's own spelling, so the app and the CLI name a basis the same way.
        let basis = match &self.basis {
            BasisChoice::Response => BasisSpec::Response,
            BasisChoice::Phosphors => BasisSpec::Phosphors,
            BasisChoice::Glassner => BasisSpec::Glassner,
            BasisChoice::Gaussians(b) => BasisSpec::Gaussians(b.clone()),
            BasisChoice::LeastSlope(l) => BasisSpec::LeastSlope(*l),
            BasisChoice::Csv(path) => BasisSpec::Csv(path.into()),
        }
        .spec();
        let mut constraints: Vec<String> = self.constraints.iter().map(|c| c.spec()).collect();
        if constraints.is_empty() {
            constraints.push("none".into());
        }
        Settings {
            response: self.response.clone(),
            basis,
            constraints,
            mode: if self.reflectance {
                format!("reflectance:{}", self.illuminant)
            } else {
                "emission".into()
            },
            eps: self.abs_eps,
            rel_eps: Some(self.rel_eps),
            max_steps: self.max_steps,
            order: self.order.clone(),
            solver: self.solver.clone(),
            dual_basis: self.dual_basis,
            fallback: self.fallback,
            luminance: self.luminance.clone(),
            ..Settings::default()
        }
    }
}
