//! What the numbers of a colour given by a user are, and the target they name: already a target in
//! the response space (one value per channel), or an sRGB pixel, linear or encoded, mapped into the
//! space by its stated matrix ([`ResponseSpace::target_from_linear_srgb`]). The CLI's `--rgb-space`
//! and the Python package's `rgb_space=` both read colours through here.

use crate::core::error::{Error, Result};
use crate::core::names::{Choice, Named};
use crate::core::spectra::space::{ResponseSpace, Target};
use crate::core::spectra::srgb::{EncodedSrgb, LinearSrgb};

/// What a colour's numbers are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColourInput {
    /// Already a target in the space of the response curves (one value per channel).
    #[default]
    Target,
    /// Linear sRGB, mapped into the response space by the stated matrix.
    LinearSrgb,
    /// sRGB-encoded (0–1, as in an 8-bit file divided by 255): decoded, then as linear sRGB.
    Srgb,
}

impl Choice for ColourInput {
    const KIND: &'static str = "rgb space";
    const TABLE: &'static [Named<Self>] = &[
        Named {
            value: Self::Target,
            name: "target",
            help: "a target in the response space, one value per channel",
        },
        Named {
            value: Self::LinearSrgb,
            name: "linear-srgb",
            help: "linear sRGB, mapped into the response space by the stated matrix",
        },
        Named {
            value: Self::Srgb,
            name: "srgb",
            help: "sRGB-encoded 0–1 (an 8-bit value / 255), decoded, then as linear-srgb",
        },
    ];
}

impl ColourInput {
    /// How many numbers one colour has: one per channel of `space` for a target, three for a pixel.
    pub fn values_per_colour(self, space: &ResponseSpace) -> usize {
        match self {
            Self::Target => space.channels(),
            Self::LinearSrgb | Self::Srgb => 3,
        }
    }

    /// The target that `values` name in `space`: checked to be finite and one per channel (three
    /// for an sRGB pixel), an encoded sRGB value also to lie in [0, 1] (128 is an 8-bit value,
    /// which would silently become a target of 1e5). A pixel whose mapped target is not finite
    /// (linear values near f64's limit) is refused too: the solver would be handed an infinite
    /// colour. `at` starts every error ("line 3: ").
    pub fn target(self, values: Vec<f64>, space: &ResponseSpace, at: &str) -> Result<Target> {
        let channels = self.values_per_colour(space);
        if values.len() != channels {
            return Err(Error::Mismatch {
                what: format!("{at}target components (one per response channel)"),
                expected: channels,
                found: values.len(),
            });
        }
        let given = Target(values);
        given
            .validate()
            .map_err(|e| Error::BadArgument(format!("{at}{e}")))?;
        if self == Self::Srgb {
            if let Some(v) = given.0.iter().find(|v| !(0.0..=1.0).contains(*v)) {
                return Err(Error::BadArgument(format!(
                    "{at}encoded sRGB is 0–1, got {v}: divide 8-bit values by 255 (or give \
                     --rgb-space linear-srgb for a linear value)"
                )));
            }
        }
        let rgb = |v: &[f64]| [v[0], v[1], v[2]];
        let target = match self {
            Self::Target => given,
            Self::LinearSrgb => space.target_from_linear_srgb(LinearSrgb(rgb(&given.0))),
            Self::Srgb => space.target_from_linear_srgb(EncodedSrgb(rgb(&given.0)).to_linear()),
        };
        if let Some(v) = target.0.iter().find(|v| !v.is_finite()) {
            return Err(Error::BadArgument(format!(
                "{at}this pixel maps to the target component {v} in the response space: it is \
                 too large to solve"
            )));
        }
        Ok(target)
    }
}
