//! One colour per source of a spectrum, the same in every view: the reconstruction, A and B, the
//! truth, the envelope's extremes, and each reference method by name, so that `smits1999` is the
//! same line in Compare, in Mismatch and in a saved plot.

use crate::core::methods::paper::PAPER_SETTINGS;
use crate::core::methods::METHODS;
use egui::Color32;

/// The pick's own reconstruction (the spectrum view's line, the first row of Mismatch).
pub const RECONSTRUCTION: Color32 = Color32::from_rgb(250, 250, 250);
/// A, the pinned pick.
pub const A: Color32 = Color32::from_rgb(255, 200, 80);
/// B, the current pick beside A.
pub const B: Color32 = Color32::from_rgb(110, 200, 255);
/// The built-in scene's true spectrum.
pub const TRUTH: Color32 = Color32::from_rgb(80, 220, 120);
/// The envelope spectrum lowest at the chosen wavelength.
pub const ENVELOPE_LOWEST: Color32 = Color32::from_rgb(90, 140, 255);
/// The envelope spectrum highest at the chosen wavelength.
pub const ENVELOPE_HIGHEST: Color32 = Color32::from_rgb(255, 120, 60);

/// The methods' colours: `paper-settings` first, then [`METHODS`] in order. None is close to the
/// colours above.
const METHOD_COLOURS: [Color32; 14] = [
    Color32::from_rgb(255, 110, 110),
    Color32::from_rgb(200, 200, 60),
    Color32::from_rgb(255, 175, 200),
    Color32::from_rgb(190, 140, 255),
    Color32::from_rgb(255, 110, 230),
    Color32::from_rgb(190, 130, 100),
    Color32::from_rgb(170, 170, 150),
    Color32::from_rgb(80, 210, 230),
    Color32::from_rgb(150, 100, 200),
    Color32::from_rgb(170, 200, 240),
    Color32::from_rgb(0, 160, 160),
    Color32::from_rgb(255, 235, 180),
    Color32::from_rgb(230, 90, 160),
    Color32::from_rgb(120, 170, 130),
];

/// The colour of a reference method by its name (grey for a name the table does not know).
pub fn method_colour(name: &str) -> Color32 {
    let index = if name == PAPER_SETTINGS {
        Some(0)
    } else {
        METHODS.iter().position(|(n, _)| *n == name).map(|i| i + 1)
    };
    index.map_or(Color32::GRAY, |i| METHOD_COLOURS[i % METHOD_COLOURS.len()])
}

/// The colour of any spectrum the views name: `this reconstruction …`, `A: …`, `B: …`,
/// `truth: …`, `envelope: lowest …` / `envelope: highest …`, or a method's name.
pub fn spectrum_colour(name: &str) -> Color32 {
    if name.starts_with("this reconstruction") {
        RECONSTRUCTION
    } else if name.starts_with("A:") {
        A
    } else if name.starts_with("B:") {
        B
    } else if name.starts_with("truth") {
        TRUTH
    } else if name.starts_with("envelope: lowest") {
        ENVELOPE_LOWEST
    } else if name.starts_with("envelope: highest") {
        ENVELOPE_HIGHEST
    } else {
        method_colour(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every method has a colour of its own, distinct from the fixed ones.
    #[test]
    fn every_method_has_its_own_colour() {
        let mut seen = vec![
            RECONSTRUCTION,
            A,
            B,
            TRUTH,
            ENVELOPE_LOWEST,
            ENVELOPE_HIGHEST,
        ];
        let names = std::iter::once(PAPER_SETTINGS).chain(METHODS.iter().map(|(n, _)| *n));
        for name in names {
            let c = method_colour(name);
            assert!(!seen.contains(&c), "{name} repeats a colour");
            assert_ne!(c, Color32::GRAY, "{name} has no colour");
            seen.push(c);
        }
        assert_eq!(spectrum_colour("smits1999"), method_colour("smits1999"));
        assert_eq!(spectrum_colour("A: (1, 2) cycle nonneg"), A);
    }
}
