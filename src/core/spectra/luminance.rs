//! Which curve sets reflectance mode's scale, and which XYZ the colours are reported in.
//!
//! In reflectance mode a colour is c = k·∫ ρ(λ)·I(λ)·c̄(λ) dλ with k = 1 / ∫ I(λ)·ȳ(λ) dλ, so
//! that the perfect reflector ρ ≡ 1 has Y = 1 (CIE 15:2018 §7; colour-science's `sd_to_XYZ`
//! gives 100·this). The ȳ in k is the observer's own: a target computed with the CIE 1964 10°
//! observer means Y = 1 for white under *that* observer's ȳ, and scaling by the 1931 ȳ instead
//! makes every colour 5–11 % off (issue 36).
//!
//! | rule | k from | for |
//! |------|--------|-----|
//! | `auto` (default) | the set's own ȳ when it is an observer, else the CIE 1931 2° ȳ | every set |
//! | `cie1931` | the built-in CIE 1931 2° ȳ | sets meant in the 1931 frame (sRGB, cameras calibrated to it) |
//! | `channel:NAME` | the set's channel NAME (its label or its 0-based index) | a camera whose white should read 1 on one channel |
//!
//! A set *is an observer* when it has three curves labelled x̄, ȳ, z̄ (`x_bar,y_bar,z_bar`, as
//! colour-science and `assets/curves/cie1931_xyz_2deg.csv` name them, or `x,y,z`). An observer's
//! colours are its own XYZ, so XYZ, CIELAB and ΔE00 are reported in its frame (its curves, its
//! white); for any other set they are CIE 1931 XYZ. Emission mode has k = 1 whatever the rule.

use crate::core::error::{Error, Result};
use crate::core::spectra::curve_set::Curves;
use serde::{Deserialize, Serialize};

/// The rule for reflectance mode's scale k (module doc).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Luminance {
    /// The set's own ȳ for an observer, the CIE 1931 ȳ otherwise.
    #[default]
    Auto,
    /// The built-in CIE 1931 2° ȳ.
    Cie1931,
    /// One of the set's channels, by label or 0-based index.
    Channel(String),
}

/// What `auto` resolves to for `curves`, and the curve k integrates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resolved {
    /// The CIE 1931 ȳ.
    Cie1931,
    /// The set's channel with this index.
    Channel(usize),
}

impl Luminance {
    /// Reads `auto`, `cie1931` or `channel:NAME`.
    pub fn parse(spec: &str) -> Result<Self> {
        match spec.trim() {
            "auto" | "" => Ok(Self::Auto),
            "cie1931" => Ok(Self::Cie1931),
            s => match s.strip_prefix("channel:") {
                Some(name) if !name.trim().is_empty() => Ok(Self::Channel(name.trim().to_string())),
                _ => Err(Error::UnknownName {
                    kind: "luminance rule",
                    name: s.to_string(),
                    valid: "auto, cie1931, channel:NAME (a label of the response set, or its 0-based index)".into(),
                }),
            },
        }
    }

    /// The spelling [`Luminance::parse`] reads back.
    pub fn spec(&self) -> String {
        match self {
            Self::Auto => "auto".into(),
            Self::Cie1931 => "cie1931".into(),
            Self::Channel(name) => format!("channel:{name}"),
        }
    }

    /// The rule for `set`: `auto` becomes its ȳ channel or the CIE 1931 ȳ; a channel must exist.
    pub fn resolve(&self, set: &Curves) -> Result<Resolved> {
        match self {
            Self::Auto => Ok(match observer_y(&set.labels) {
                Some(y) => Resolved::Channel(y),
                None => Resolved::Cie1931,
            }),
            Self::Cie1931 => Ok(Resolved::Cie1931),
            Self::Channel(name) => {
                let by_label = set.labels.iter().position(|l| l.eq_ignore_ascii_case(name));
                let by_index = name.parse::<usize>().ok().filter(|&i| i < set.len());
                by_label.or(by_index).map(Resolved::Channel).ok_or_else(|| {
                    Error::BadArgument(format!(
                        "luminance channel `{name}` is not in `{}`: its channels are {} (or 0–{})",
                        set.name,
                        set.labels.join(", "),
                        set.len().saturating_sub(1)
                    ))
                })
            }
        }
    }
}

impl Resolved {
    /// The rule as a spelling, with the label a channel has in `set` (the set it was resolved
    /// for): what the settings record (`channel:y_bar` for an observer under `auto`).
    pub fn spec(self, set: &Curves) -> String {
        match self {
            Resolved::Cie1931 => "cie1931".into(),
            Resolved::Channel(c) => format!("channel:{}", set.labels[c]),
        }
    }
}

/// True when the labels are an observer's x̄, ȳ, z̄ (module doc).
pub fn is_observer(labels: &[String]) -> bool {
    observer_y(labels).is_some()
}

/// The index of ȳ when the labels are x̄, ȳ, z̄ in that order.
fn observer_y(labels: &[String]) -> Option<usize> {
    let bare: Vec<String> = labels
        .iter()
        .map(|l| {
            let l = l.trim().to_ascii_lowercase();
            l.strip_suffix("_bar")
                .or_else(|| l.strip_suffix("bar"))
                .unwrap_or(&l)
                .to_string()
        })
        .collect();
    (bare == ["x", "y", "z"]).then_some(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectra::grid::WavelengthGrid;

    fn set(labels: &[&str]) -> Curves {
        let grid = WavelengthGrid::default();
        Curves {
            name: "test".into(),
            values: vec![vec![1.0; grid.len()]; labels.len()],
            labels: labels.iter().map(|s| s.to_string()).collect(),
            grid,
            resampled: false,
        }
    }

    #[test]
    fn an_observer_is_three_curves_labelled_x_y_z() {
        for labels in [
            ["x_bar", "y_bar", "z_bar"],
            ["X", "Y", "Z"],
            ["xbar", "ybar", "zbar"],
        ] {
            let curves = set(&labels);
            assert!(is_observer(&curves.labels), "{labels:?}");
            assert_eq!(
                Luminance::Auto.resolve(&curves).unwrap(),
                Resolved::Channel(1)
            );
        }
        for labels in [
            &["r", "g", "b"][..],
            &["l_bar", "m_bar", "s_bar"],
            &["y_bar", "x_bar", "z_bar"],
            &["x_bar", "y_bar", "z_bar", "w"],
        ] {
            let curves = set(labels);
            assert!(!is_observer(&curves.labels), "{labels:?}");
            assert_eq!(Luminance::Auto.resolve(&curves).unwrap(), Resolved::Cie1931);
        }
    }

    #[test]
    fn a_channel_is_found_by_label_or_index_and_refused_otherwise() {
        let camera = set(&["R", "G", "B"]);
        let g = Luminance::parse("channel:g").unwrap();
        assert_eq!(g.resolve(&camera).unwrap(), Resolved::Channel(1));
        assert_eq!(g.resolve(&camera).unwrap().spec(&camera), "channel:G");
        let two = Luminance::parse("channel:2").unwrap();
        assert_eq!(two.resolve(&camera).unwrap(), Resolved::Channel(2));
        let err = Luminance::parse("channel:3")
            .unwrap()
            .resolve(&camera)
            .unwrap_err()
            .to_string();
        assert!(err.contains("R, G, B"), "{err}");
        assert!(Luminance::parse("photopic").is_err());
        for spec in ["auto", "cie1931", "channel:G"] {
            assert_eq!(Luminance::parse(spec).unwrap().spec(), spec);
        }
    }
}
