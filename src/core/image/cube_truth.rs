//! A spectral cube as the truth of an image: its spectra on the working grid by a stated rule,
//! and the picture they make.
//!
//! **Resampling.** The cube's bands rarely sit on the working grid (CAVE's 400–700 nm every
//! 10 nm against the default 380–780 nm every 5 nm). The truth at a grid wavelength λ is
//!
//! - inside the cube's span [λ₀, λ_last]: linear interpolation between the two bands around λ,
//!   s(λ) = (1 − t)·s_k + t·s_{k+1}, t = (λ − λ_k) / (λ_{k+1} − λ_k) (exact at a band; no
//!   overshoot, so a reflectance in [0, 1] stays there);
//! - outside it: the nearest end band's value (constant extrapolation, what colour-science's
//!   `SpectralDistribution.align` does by default), so that the truth has a colour over the whole
//!   response; these grid samples are **not scored**: every metric is taken over
//!   [`CubeTruth::scored`] only.
//!
//! Bands beyond the grid's span are not used, and [`CubeTruth::notes`] says how many and where,
//! as it does for grid samples outside the cube. (colour-science interpolates uniform data with
//! Sprague's quintic instead; on a grid whose samples are the cube's bands the two agree exactly.)
//!
//! **The picture.** [`CubeTruth::picture_in`] draws the cube as the explorer's settings see it:
//! each pixel is the linear-sRGB pixel whose target is the truth's colour under the chosen
//! response and illuminant, so a pick solves exactly that colour. Without settings (or for a set
//! of other than three channels) the cube is drawn in linear sRGB as the built-in scene is
//! ([`crate::core::image::scene::patch_colour`]): a reflectance ρ under D65 has XYZ =
//! ∫ρ·D65·x̄ dλ / ∫D65·ȳ dλ, scaled by the ratio of the sRGB white to the tabulated D65 white; an
//! emission S has XYZ = ∫S·x̄ dλ; the pixel is M⁻¹·XYZ. Since both are linear in the spectrum,
//! each is one 3 × L matrix applied to every pixel's resampled truth.

use crate::core::error::{Error, Result};
use crate::core::image::linear::LinearImage;
use crate::core::image::spectral_cube::{SpectralCube, SpectrumKind};
use crate::core::spectra::builtin;
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::space::{Mode, ResponseSpace};
use crate::core::spectra::srgb::{xy_to_xyz_unit, xyz_to_srgb_matrix, SRGB_WHITE_XY};
use rayon::prelude::*;
use std::sync::Arc;

/// A cube and the rule that puts its spectra on a working grid (module doc).
#[derive(Debug, Clone)]
pub struct CubeTruth {
    /// The cube as read (shared: the explorer keeps one cube for every grid it is seen on).
    pub cube: Arc<SpectralCube>,
    /// The working grid.
    pub grid: WavelengthGrid,
    /// Per grid sample: the band at or below it and the weight t of the band above (module doc).
    taps: Vec<(usize, f64)>,
    /// Per grid sample: inside the cube's span, so compared (module doc).
    pub scored: Vec<bool>,
    /// What was not used or not scored, and the cube's own notes.
    pub notes: Vec<String>,
}

impl CubeTruth {
    /// The cube on `grid`; refused when no grid sample lies inside the cube's span.
    pub fn new(cube: Arc<SpectralCube>, grid: &WavelengthGrid) -> Result<Self> {
        let nm = &cube.wavelengths_nm;
        let (lo, hi) = (nm[0], nm[nm.len() - 1]);
        let grid_nm = grid.wavelengths_nm();
        let mut taps = Vec::with_capacity(grid_nm.len());
        let mut scored = Vec::with_capacity(grid_nm.len());
        for &l in &grid_nm {
            // (A tolerance of a millionth of a nm, so a band written with six decimals counts as
            // the grid sample it was.)
            let inside = l >= lo - 1e-6 && l <= hi + 1e-6;
            scored.push(inside);
            taps.push(if l <= lo {
                (0, 0.0)
            } else if l >= hi {
                (nm.len() - 1, 0.0)
            } else {
                let k = nm.partition_point(|&b| b <= l) - 1;
                (k, (l - nm[k]) / (nm[k + 1] - nm[k]))
            });
        }
        let count = scored.iter().filter(|s| **s).count();
        if count == 0 {
            return Err(Error::BadArgument(format!(
                "the cube's bands ({lo}–{hi} nm) lie outside the working grid ({}–{} nm)",
                grid_nm[0],
                grid_nm[grid_nm.len() - 1]
            )));
        }
        let mut notes = cube.notes.clone();
        let beyond = nm
            .iter()
            .filter(|&&b| b < grid_nm[0] - 1e-6 || b > grid_nm[grid_nm.len() - 1] + 1e-6)
            .count();
        if beyond > 0 {
            notes.push(format!(
                "{beyond} of the cube's {} bands lie beyond the working grid ({}–{} nm) and are \
                 not used",
                nm.len(),
                grid_nm[0],
                grid_nm[grid_nm.len() - 1]
            ));
        }
        if count < grid_nm.len() {
            notes.push(format!(
                "{} of the {} grid samples lie outside the cube's bands ({lo}–{hi} nm): there the \
                 truth is held at the nearest band, and they are not scored",
                grid_nm.len() - count,
                grid_nm.len()
            ));
        }
        Ok(Self {
            cube,
            grid: *grid,
            taps,
            scored,
            notes,
        })
    }

    /// The scored grid samples' wavelengths, nm ([`CubeTruth::scored`]).
    pub fn scored_wavelengths(&self) -> Vec<f64> {
        self.grid
            .wavelengths_nm()
            .into_iter()
            .zip(&self.scored)
            .filter_map(|(l, s)| s.then_some(l))
            .collect()
    }

    /// Pixels in the image.
    pub fn pixels(&self) -> usize {
        self.cube.pixels()
    }

    /// Pixel `i`'s truth on the grid, written into `out` (one value per grid sample).
    pub fn spectrum_into(&self, i: usize, out: &mut [f64]) {
        let s = self.cube.pixel(i);
        for (o, &(k, t)) in out.iter_mut().zip(&self.taps) {
            let a = f64::from(s[k]);
            *o = if t == 0.0 {
                a
            } else {
                (1.0 - t) * a + t * f64::from(s[k + 1])
            };
        }
    }

    /// Pixel `i`'s truth on the grid.
    pub fn spectrum(&self, i: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.grid.len()];
        self.spectrum_into(i, &mut out);
        out
    }

    /// Pixel `i`'s truth as seen in `mode` ([`seen_in_mode`]).
    pub fn spectrum_in_mode(&self, i: usize, mode: &Mode) -> Result<Vec<f64>> {
        seen_in_mode(self.cube.kind, self.spectrum(i), mode, &self.grid)
    }

    /// Whether pixel `i`'s truth is finite at every band.
    pub fn is_finite(&self, i: usize) -> bool {
        self.cube.pixel(i).iter().all(|v| v.is_finite())
    }

    /// The picture of the cube in linear sRGB (module doc), named `name`.
    pub fn picture(&self, name: &str) -> Result<LinearImage> {
        let rows = srgb_rows(self.cube.kind, &self.grid)?;
        let (w, l) = (self.cube.width, self.grid.len());
        let mut pixels = vec![[0.0f32; 3]; self.pixels()];
        pixels.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
            let mut s = vec![0.0; l];
            for (x, p) in row.iter_mut().enumerate() {
                self.spectrum_into(y * w + x, &mut s);
                for c in 0..3 {
                    p[c] = rows[c].iter().zip(&s).map(|(a, b)| a * b).sum::<f64>() as f32;
                }
            }
        });
        Ok(LinearImage::from_linear(
            name,
            self.cube.width,
            self.cube.height,
            &pixels,
        ))
    }
}

impl CubeTruth {
    /// The picture of the cube as `space` sees it: each pixel the linear-sRGB pixel whose target
    /// in `space` ([`ResponseSpace::target_from_linear_srgb`]) is the truth's colour there, A·s
    /// with s seen in the space's mode ([`seen_in_mode`]), so that a pick's target is the truth's
    /// colour under the chosen response and illuminant. Exact (to f32) for a set of 3 channels,
    /// whose mapping M is invertible; `None` for another number of channels (the caller then
    /// draws [`CubeTruth::picture`]).
    pub fn picture_in(&self, space: &ResponseSpace, name: &str) -> Result<Option<LinearImage>> {
        if space.channels() != 3 || space.grid() != &self.grid {
            return Ok(None);
        }
        let (w, l) = (self.cube.width, self.grid.len());
        let kind = self.cube.kind;
        let mode = space.mode.clone();
        let mut pixels = vec![[0.0f32; 3]; self.pixels()];
        pixels
            .par_chunks_mut(w)
            .enumerate()
            .try_for_each(|(y, row)| -> Result<()> {
                let mut s = vec![0.0; l];
                for (x, p) in row.iter_mut().enumerate() {
                    self.spectrum_into(y * w + x, &mut s);
                    let seen = seen_in_mode(kind, s.clone(), &mode, &self.grid)?;
                    let rgb = space.linear_srgb_of(&space.target_of(&seen).0).0;
                    *p = [rgb[0] as f32, rgb[1] as f32, rgb[2] as f32];
                }
                Ok(())
            })?;
        Ok(Some(LinearImage::from_linear(
            name,
            self.cube.width,
            self.cube.height,
            &pixels,
        )))
    }
}

/// The 3 × L matrix that takes a spectrum of `kind` on `grid` to linear sRGB (module doc).
pub fn srgb_rows(kind: SpectrumKind, grid: &WavelengthGrid) -> Result<[Vec<f64>; 3]> {
    let xyz_curves = builtin::cie1931_xyz();
    let (space, scale) = match kind {
        SpectrumKind::Emission => (
            ResponseSpace::new(&xyz_curves, grid, Mode::Emission)?,
            [1.0; 3],
        ),
        SpectrumKind::Reflectance => {
            let space = ResponseSpace::new(
                &xyz_curves,
                grid,
                Mode::Reflectance {
                    illuminant: "d65".into(),
                },
            )?;
            let standard = xy_to_xyz_unit(SRGB_WHITE_XY);
            let scale = std::array::from_fn(|c| standard[c] / space.white.0[c]);
            (space, scale)
        }
    };
    let m = xyz_to_srgb_matrix();
    let mut rows: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; grid.len()]);
    let mut unit = vec![0.0; grid.len()];
    for i in 0..grid.len() {
        unit[i] = 1.0;
        let v = space.target_of(&unit).0;
        unit[i] = 0.0;
        let xyz = nalgebra::Vector3::new(v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]);
        let rgb = m * xyz;
        for c in 0..3 {
            rows[c][i] = rgb[c];
        }
    }
    Ok(rows)
}

/// A spectrum of `kind` as seen in `mode` on `grid`.
///
/// In its own mode a spectrum is returned as it is. A reflectance read in emission mode is the
/// light it sends back under D65, ρ·I_D65/N (N = ∫I_D65·ȳ dλ); an emission read as a reflectance
/// is the reflectance that would send the same light under D65, S·N/I_D65 ("equivalent"). Under
/// another illuminant the reflectance is still the object's.
pub fn seen_in_mode(
    kind: SpectrumKind,
    native: Vec<f64>,
    mode: &Mode,
    grid: &WavelengthGrid,
) -> Result<Vec<f64>> {
    if matches!(
        (kind, mode),
        (SpectrumKind::Reflectance, Mode::Reflectance { .. })
            | (SpectrumKind::Emission, Mode::Emission)
    ) {
        return Ok(native);
    }
    let d65 = builtin::illuminant("d65")?.on_grid(grid).values.remove(0);
    let ybar = builtin::cie1931_xyz().on_grid(grid).values.remove(1);
    let norm = grid.integrate(&d65, &ybar);
    Ok(match (kind, mode) {
        (SpectrumKind::Reflectance, Mode::Reflectance { .. })
        | (SpectrumKind::Emission, Mode::Emission) => native,
        (SpectrumKind::Reflectance, Mode::Emission) => {
            native.iter().zip(&d65).map(|(r, i)| r * i / norm).collect()
        }
        (SpectrumKind::Emission, Mode::Reflectance { .. }) => native
            .iter()
            .zip(&d65)
            .map(|(s, i)| if *i > 0.0 { s * norm / i } else { 0.0 })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(nm: Vec<f64>, values: Vec<f32>, kind: SpectrumKind) -> SpectralCube {
        SpectralCube {
            width: 1,
            height: values.len() / nm.len(),
            wavelengths_nm: nm,
            values,
            kind,
            notes: vec![],
        }
    }

    #[test]
    fn the_truth_is_interpolated_inside_held_outside_and_scored_inside_only() {
        // Bands at 400, 420, 460 nm; s = λ/100 there, so the interpolation is exact for a line.
        let c = cube(
            vec![400.0, 420.0, 460.0, 900.0],
            vec![4.0, 4.2, 4.6, 0.5],
            SpectrumKind::Reflectance,
        );
        let grid = WavelengthGrid::new(390.0, 10.0, 9).unwrap(); // 390 … 470
        let t = CubeTruth::new(Arc::new(c), &grid).unwrap();
        let s = t.spectrum(0);
        let expected = [4.0, 4.0, 4.1, 4.2, 4.3, 4.4, 4.5, 4.6];
        for (i, (a, b)) in s.iter().zip(expected).enumerate() {
            assert!((a - b).abs() < 1e-6, "sample {i}: {a} vs {b}");
        }
        // 470 nm lies between 460 and 900: interpolated, not held.
        let at470 = 4.6 + (470.0 - 460.0) / 440.0 * (0.5 - 4.6);
        assert!((s[8] - at470).abs() < 1e-6, "{}", s[8]);
        assert_eq!(
            t.scored,
            [false, true, true, true, true, true, true, true, true]
        );
        let notes = t.notes.join(" | ");
        assert!(
            notes.contains("1 of the cube's 4 bands lie beyond"),
            "{notes}"
        );
        assert!(
            notes.contains("1 of the 9 grid samples lie outside"),
            "{notes}"
        );
        // No grid sample inside the cube: refused.
        let far = cube(
            vec![800.0, 900.0],
            vec![1.0, 1.0],
            SpectrumKind::Reflectance,
        );
        let e = CubeTruth::new(Arc::new(far), &grid)
            .unwrap_err()
            .to_string();
        assert!(e.contains("outside the working grid"), "{e}");
    }

    #[test]
    fn the_picture_of_a_cube_is_the_built_in_scene_s_rendering() {
        use crate::core::image::pixel::PixelRect;
        use crate::core::image::scene::{patch_colour, Patch, PatchKind};
        let grid = WavelengthGrid::default();
        let cc = builtin::reflectances("colorchecker")
            .unwrap()
            .on_grid(&grid)
            .values;
        let light: Vec<f64> = grid
            .wavelengths_nm()
            .iter()
            .map(|l| (-((l - 520.0) / 30.0f64).powi(2)).exp())
            .collect();
        for (kind, spectrum) in [
            (SpectrumKind::Reflectance, cc[6].clone()),
            (SpectrumKind::Emission, light),
        ] {
            let c = cube(
                grid.wavelengths_nm(),
                spectrum.iter().map(|v| *v as f32).collect(),
                kind,
            );
            let t = CubeTruth::new(Arc::new(c), &grid).unwrap();
            let picture = t.picture("cube").unwrap();
            let patch = Patch {
                name: "p".into(),
                kind: match kind {
                    SpectrumKind::Reflectance => PatchKind::Reflectance,
                    SpectrumKind::Emission => PatchKind::Emission,
                },
                rect: PixelRect {
                    x: 0,
                    y: 0,
                    width: 1,
                    height: 1,
                },
                // The cube holds f32: the patch the same numbers.
                spectrum: spectrum.iter().map(|v| f64::from(*v as f32)).collect(),
            };
            let expected = patch_colour(&patch).unwrap();
            let got = picture.linear(0);
            for c in 0..3 {
                assert!(
                    (got[c] - expected[c]).abs() < 1e-6,
                    "{kind:?}: {got:?} vs {expected:?}"
                );
            }
        }
    }
}
