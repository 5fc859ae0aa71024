//! The built-in scene: a chart rendered from real spectra, with the true spectrum of every patch.
//!
//! Four rows are the 24 ColorChecker reflectances (BabelColor average) under D65; a fifth row holds
//! emitted lights: four narrow bands (Gaussians of σ = 5 nm) and two fluorescent-like spectra
//! (mercury lines over broad phosphor bands, and a tri-band lamp), each scaled to luminance Y = 0.3.
//! The background is a flat 8 % grey reflector. Every pixel therefore has a known spectrum, so a
//! reconstruction can be compared with the truth.
//!
//! The scene is data: `assets/scene/spectra.csv` (every patch's spectrum), `assets/scene/layout.csv`
//! (name, kind and rectangle of each patch) and `assets/scene/chart.exr` (linear sRGB, float, so the
//! narrow-band lights keep their out-of-gamut, negative components). [`render`] makes the image from
//! the first two; `metamer scene --out DIR` writes all three, and a test checks that the shipped
//! image is the rendering of the shipped spectra.
//!
//! Rendering: a reflectance ρ has XYZ = ∫ρ·I·x̄ dλ / ∫I·ȳ dλ under D65 (white Y = 1); an emitted
//! light S has XYZ = ∫S·x̄ dλ. A pixel is linear sRGB = M⁻¹·XYZ, where for reflectances XYZ is first
//! scaled by the ratio of the sRGB white to the tabulated D65 white, the inverse of the adaptation
//! [`crate::core::spectra::space::ResponseSpace::target_from_linear_srgb`] applies, so that each patch maps
//! back exactly to its own colour in its own mode.

use crate::core::error::{Error, Result};
use crate::core::image::cube_truth::seen_in_mode;
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::PixelRect;
use crate::core::image::spectral_cube::SpectrumKind;
use crate::core::spectra::basis::gaussian;
use crate::core::spectra::builtin;
use crate::core::spectra::csv_curves::parse_csv;
use crate::core::spectra::curve_set::CurveSet;
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::space::{Mode, ResponseSpace};
use crate::core::spectra::srgb::{xy_to_xyz_unit, xyz_to_srgb_matrix, SRGB_WHITE_XY};
use nalgebra::Vector3;

/// Whether a patch's spectrum is a reflectance (lit by D65) or emitted light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PatchKind {
    /// A reflectance ρ(λ) in [0, 1], lit by D65.
    Reflectance,
    /// Emitted light, in the units of emission mode.
    Emission,
}

/// One patch: its name, kind, rectangle in pixels and true spectrum on the default grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    /// The patch's name (the ColorChecker's, or the light's).
    pub name: String,
    /// Reflectance or emission.
    pub kind: PatchKind,
    /// Where it is drawn.
    pub rect: PixelRect,
    /// The true spectrum on [`WavelengthGrid::default`].
    pub spectrum: Vec<f64>,
}

/// The image and the truth behind it.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The rendered image.
    pub image: LinearImage,
    /// The patches; the first is the background and covers the whole image.
    pub patches: Vec<Patch>,
}

const PATCH: usize = 80;
const GAP: usize = 20;
const COLUMNS: usize = 6;
const ROWS: usize = 5;
/// Image size.
pub const WIDTH: usize = COLUMNS * PATCH + (COLUMNS + 1) * GAP;
/// Image size.
pub const HEIGHT: usize = ROWS * PATCH + (ROWS + 1) * GAP;
const EMISSION_Y: f64 = 0.3;
const BACKGROUND_REFLECTANCE: f64 = 0.08;

const SPECTRA_CSV: &str = include_str!("../../../assets/scene/spectra.csv");
const LAYOUT_CSV: &str = include_str!("../../../assets/scene/layout.csv");
const CHART_EXR: &[u8] = include_bytes!("../../../assets/scene/chart.exr");

fn weighted_sum(grid: &WavelengthGrid, parts: &[(f64, f64, f64)]) -> Vec<f64> {
    let mut s = vec![0.0; grid.len()];
    for &(weight, centre, sigma) in parts {
        for (v, l) in s.iter_mut().zip(gaussian(grid, centre, sigma)) {
            *v += weight * l;
        }
    }
    s
}

/// The emitted lights of the fifth row, each scaled to Y = [`EMISSION_Y`].
fn lights(grid: &WavelengthGrid) -> Vec<(String, Vec<f64>)> {
    let xyz = builtin::cie1931_xyz().on_grid(grid);
    let raw = vec![
        ("narrow 450 nm".to_string(), gaussian(grid, 450.0, 5.0)),
        ("narrow 530 nm".to_string(), gaussian(grid, 530.0, 5.0)),
        ("narrow 590 nm".to_string(), gaussian(grid, 590.0, 5.0)),
        ("narrow 630 nm".to_string(), gaussian(grid, 630.0, 5.0)),
        (
            // Mercury lines over two broad phosphor bands, like a cool-white tube.
            "fluorescent cool white".to_string(),
            weighted_sum(
                grid,
                &[
                    (0.4, 405.0, 2.0),
                    (1.0, 436.0, 2.0),
                    (1.2, 546.0, 2.0),
                    (0.6, 578.0, 2.0),
                    (0.25, 470.0, 35.0),
                    (0.45, 590.0, 45.0),
                ],
            ),
        ),
        (
            // Three narrow phosphor bands, like a tri-band (F11-type) lamp.
            "tri-band lamp".to_string(),
            weighted_sum(
                grid,
                &[(0.5, 450.0, 10.0), (1.0, 545.0, 6.0), (0.9, 611.0, 6.0)],
            ),
        ),
    ];
    raw.into_iter()
        .map(|(name, s)| {
            let y = grid.integrate(&s, &xyz.values[1]);
            (name, s.iter().map(|v| v * EMISSION_Y / y).collect())
        })
        .collect()
}

/// The patches of the scene, from the ColorChecker data and the lights' definitions.
pub fn generate_patches() -> Vec<Patch> {
    let grid = WavelengthGrid::default();
    let mut patches = vec![Patch {
        name: "background".into(),
        kind: PatchKind::Reflectance,
        rect: PixelRect::new(0, 0, WIDTH, HEIGHT),
        spectrum: vec![BACKGROUND_REFLECTANCE; grid.len()],
    }];
    let rect = |i: usize| {
        let (col, row) = (i % COLUMNS, i / COLUMNS);
        PixelRect::new(
            GAP + col * (PATCH + GAP),
            GAP + row * (PATCH + GAP),
            PATCH,
            PATCH,
        )
    };
    let chart = builtin::reflectances("colorchecker")
        .expect("built in")
        .on_grid(&grid);
    for (i, (name, rho)) in chart.labels.iter().zip(&chart.values).enumerate() {
        patches.push(Patch {
            name: name.clone(),
            kind: PatchKind::Reflectance,
            rect: rect(i),
            spectrum: rho.clone(),
        });
    }
    for (j, (name, s)) in lights(&grid).into_iter().enumerate() {
        patches.push(Patch {
            name,
            kind: PatchKind::Emission,
            rect: rect(24 + j),
            spectrum: s,
        });
    }
    patches
}

/// The linear-sRGB colour of a patch (module doc).
pub fn patch_colour(patch: &Patch) -> Result<[f32; 3]> {
    let grid = WavelengthGrid::default();
    let xyz_curves = builtin::cie1931_xyz();
    let xyz = match patch.kind {
        PatchKind::Emission => {
            let space = ResponseSpace::new(&xyz_curves, &grid, Mode::Emission)?;
            let v = space.target_of(&patch.spectrum).0;
            Vector3::new(v[0], v[1], v[2])
        }
        PatchKind::Reflectance => {
            let space = ResponseSpace::new(
                &xyz_curves,
                &grid,
                Mode::Reflectance {
                    illuminant: "d65".into(),
                },
            )?;
            let v = space.target_of(&patch.spectrum).0;
            let standard = xy_to_xyz_unit(SRGB_WHITE_XY);
            Vector3::new(
                v[0] * standard[0] / space.white.0[0],
                v[1] * standard[1] / space.white.0[1],
                v[2] * standard[2] / space.white.0[2],
            )
        }
    };
    let rgb = xyz_to_srgb_matrix() * xyz;
    Ok([rgb[0] as f32, rgb[1] as f32, rgb[2] as f32])
}

/// Renders the image of `patches` (each later patch drawn over the earlier ones).
pub fn render(patches: &[Patch]) -> Result<LinearImage> {
    let mut pixels = vec![[0.0f32; 3]; WIDTH * HEIGHT];
    for p in patches {
        let colour = patch_colour(p)?;
        let PixelRect {
            x: x0,
            y: y0,
            width: w,
            height: h,
        } = p.rect;
        for y in y0..(y0 + h).min(HEIGHT) {
            for x in x0..(x0 + w).min(WIDTH) {
                pixels[y * WIDTH + x] = colour;
            }
        }
    }
    Ok(LinearImage::from_linear(
        "built-in chart",
        WIDTH,
        HEIGHT,
        &pixels,
    ))
}

/// `spectra.csv` and `layout.csv` for `patches`.
pub fn to_csv(patches: &[Patch]) -> (String, String) {
    let grid = WavelengthGrid::default();
    // Writing to a Vec cannot fail.
    let mut spectra = csv::Writer::from_writer(Vec::new());
    let header =
        std::iter::once("wavelength_nm".to_string()).chain(patches.iter().map(|p| p.name.clone()));
    spectra.write_record(header).expect("in-memory CSV");
    for (i, nm) in grid.wavelengths_nm().iter().enumerate() {
        let row = std::iter::once(nm.to_string())
            .chain(patches.iter().map(|p| p.spectrum[i].to_string()));
        spectra.write_record(row).expect("in-memory CSV");
    }
    let mut layout = csv::Writer::from_writer(Vec::new());
    layout
        .write_record(["name", "kind", "x", "y", "width", "height"])
        .expect("in-memory CSV");
    for p in patches {
        let kind = match p.kind {
            PatchKind::Reflectance => "reflectance",
            PatchKind::Emission => "emission",
        };
        let r = p.rect;
        let [x, y, w, h] = [r.x, r.y, r.width, r.height].map(|v| v.to_string());
        layout
            .write_record([p.name.as_str(), kind, &x, &y, &w, &h])
            .expect("in-memory CSV");
    }
    let text = |w: csv::Writer<Vec<u8>>| {
        String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("UTF-8 cells")
    };
    (text(spectra), text(layout))
}

/// Reads patches from the two CSV texts of [`to_csv`].
pub fn patches_from_csv(spectra: &str, layout: &str) -> Result<Vec<Patch>> {
    let set: CurveSet = parse_csv("scene/spectra.csv", spectra)?;
    let grid = WavelengthGrid::default();
    let curves = set.on_grid(&grid);
    let mut patches = Vec::new();
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(layout.as_bytes());
    for record in reader.records() {
        let record = record
            .map_err(|e| Error::BadArgument(format!("scene/layout.csv: malformed CSV: {e}")))?;
        let line = record.position().map_or(0, |p| p.line());
        let bad = |why: &str| Error::BadArgument(format!("scene/layout.csv: line {line}: {why}"));
        let cells: Vec<&str> = record.iter().collect();
        if cells.len() != 6 {
            return Err(bad("expected name,kind,x,y,width,height"));
        }
        let kind = match cells[1] {
            "reflectance" => PatchKind::Reflectance,
            "emission" => PatchKind::Emission,
            _ => return Err(bad("kind must be reflectance or emission")),
        };
        let mut v = [0usize; 4];
        for (r, c) in v.iter_mut().zip(&cells[2..]) {
            *r = c
                .parse()
                .map_err(|_| bad("a rectangle value is not a whole number"))?;
        }
        let column = curves
            .labels
            .iter()
            .position(|l| l == cells[0])
            .ok_or_else(|| bad("no spectrum of that name in spectra.csv"))?;
        patches.push(Patch {
            name: cells[0].to_string(),
            kind,
            rect: PixelRect::new(v[0], v[1], v[2], v[3]),
            spectrum: curves.values[column].clone(),
        });
    }
    Ok(patches)
}

impl Scene {
    /// The shipped scene: the image and the truth from `assets/scene/`.
    pub fn builtin() -> Self {
        let patches = patches_from_csv(SPECTRA_CSV, LAYOUT_CSV).expect("the shipped scene parses");
        let image = LinearImage::from_bytes("built-in chart", CHART_EXR)
            .expect("the shipped scene image decodes");
        Self { image, patches }
    }

    /// The one patch that covers every pixel of `rect`, if there is one: the rectangle lies inside
    /// that patch and no patch drawn over it touches the rectangle.
    pub fn patch_covering(&self, rect: PixelRect) -> Option<&Patch> {
        let i = self
            .patches
            .iter()
            .rposition(|p| p.rect.contains_rect(&rect))?;
        let covered = self.patches[i + 1..].iter().any(|p| p.rect.overlaps(&rect));
        (!covered).then_some(&self.patches[i])
    }

    /// The patch under pixel (x, y): the last one whose rectangle holds it.
    pub fn patch_at(&self, x: usize, y: usize) -> Option<&Patch> {
        self.patches.iter().rev().find(|p| p.rect.contains(x, y))
    }
}

/// The true spectrum of `patch` as seen in `mode` on `grid`, and whether it is exact.
///
/// In its own mode a patch's spectrum is returned as it is. A reflectance read in emission mode
/// is the light it sends back, ρ·I_D65/N; an emitted light read as a reflectance is the reflectance
/// that would send the same light under D65, S·N/I_D65 ("equivalent"). Under another illuminant the
/// reflectance is still the object's, but the scene was lit by D65, so its colour differs.
pub fn truth_in_mode(patch: &Patch, mode: &Mode, grid: &WavelengthGrid) -> Result<Vec<f64>> {
    let native = CurveSet {
        name: patch.name.clone(),
        wavelengths_nm: WavelengthGrid::default().wavelengths_nm(),
        labels: vec![patch.name.clone()],
        columns: vec![patch.spectrum.clone()],
    }
    .on_grid(grid)
    .values
    .remove(0);
    let kind = match patch.kind {
        PatchKind::Reflectance => SpectrumKind::Reflectance,
        PatchKind::Emission => SpectrumKind::Emission,
    };
    seen_in_mode(kind, native, mode, grid)
}
