//! Monochromatic slices, as in the paper's Fig. 2: the image's reconstructed spectra read at one
//! wavelength each, S(x, y, λ).
//!
//! Only what is asked for is computed: the chosen wavelengths (not the whole cube) and, when a
//! `stride` > 1 is given, every stride-th pixel in each direction (a view-resolution preview,
//! refined later with stride 1). Each distinct colour is solved once. A wavelength between grid
//! samples is read by linear interpolation between the two neighbours; one outside the grid is
//! read at the nearest end.

use crate::core::image::distinct::View;
use crate::core::image::engine::{solve_view, Reading};
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::StatusCounts;
use crate::core::solve::control::{Cancelled, Control};
use crate::core::solve::reconstruct::Setup;
use crate::core::spectra::builtin;
use crate::core::spectra::srgb::xyz_to_srgb_matrix;
use nalgebra::Vector3;

/// Slices of an image at some wavelengths.
#[derive(Debug, Clone, PartialEq)]
pub struct Slices {
    /// The wavelengths, nm, one plane each.
    pub wavelengths_nm: Vec<f64>,
    /// Width of each plane (the image's width divided by the stride, rounded up).
    pub width: usize,
    /// Height of each plane.
    pub height: usize,
    /// 1 for full resolution; n when every n-th pixel was read.
    pub stride: usize,
    /// `planes[k][y * width + x]` = S(λₖ) at that pixel; NaN where the pixel could not be solved.
    pub planes: Vec<Vec<f32>>,
    /// The largest finite value over all planes.
    pub peak: f32,
    /// The 99th percentile of the finite values over all planes: a display scale that a few
    /// extreme pixels (saturated lights) do not darken for everyone else.
    pub white: f32,
    /// Distinct colours solved.
    pub colours: usize,
    /// How the pixels read ended, each pixel counted once (a pixel's status is its colour's).
    pub counts: StatusCounts,
}

/// Computes the slices of `image` at `wavelengths_nm`, reading every `stride`-th pixel, through the
/// image engine ([`crate::core::image::engine`]): each distinct colour solved once, only these
/// wavelengths kept. The planes are `width × height` of the strided view, which is what the
/// explorer shows; an export at full resolution streams instead ([`crate::core::export::slice_png`]).
///
/// ```
/// use metamer::core::image::scene::Scene;
/// use metamer::core::image::slices::compute_slices;
/// use metamer::core::solve::{Control, Settings};
/// use std::sync::atomic::AtomicBool;
///
/// // The built-in scene (ColorChecker patches and a row of lights), every 4th pixel, at 450,
/// // 550 and 650 nm, as emitted spectra S ≥ 0 (the default settings).
/// let scene = Scene::builtin();
/// let setup = Settings::default().prepare()?;
/// let never = AtomicBool::new(false);
/// let control = Control { cancel: &never, progress: &|_| {} };
/// let slices = compute_slices(&setup, &scene.image, &[450.0, 550.0, 650.0], 4, &control)?;
///
/// assert_eq!(slices.planes.len(), 3);
/// assert_eq!(slices.width, scene.image.width.div_ceil(4));
/// assert_eq!(slices.planes[0].len(), slices.width * slices.height);
/// // Each distinct colour was solved once, however many pixels share it.
/// assert!(slices.colours < slices.planes[0].len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compute_slices(
    setup: &Setup,
    image: &LinearImage,
    wavelengths_nm: &[f64],
    stride: usize,
    control: &Control,
) -> Result<Slices, Cancelled> {
    let view = View::strided(image, stride);
    let reading = Reading::at_wavelengths(&setup.settings.grid, wavelengths_nm);
    let solved = solve_view(setup, image, view, reading, false, control)?;
    let k = wavelengths_nm.len();
    let mut planes = vec![vec![f32::NAN; view.len()]; k];
    let mut values = vec![0.0f32; k];
    let mut peak = 0.0f32;
    let mut counts = StatusCounts::default();
    for j in 0..view.len() {
        let outcome = solved.read_pixel(setup, image, j, &mut values);
        counts.add(&outcome);
        if outcome.status.is_some() {
            for (plane, v) in planes.iter_mut().zip(&values) {
                plane[j] = *v;
                if v.is_finite() {
                    peak = peak.max(*v);
                }
            }
        }
    }
    let white = percentile(&planes, 0.99).unwrap_or(peak);
    Ok(Slices {
        wavelengths_nm: wavelengths_nm.to_vec(),
        width: view.width,
        height: view.height,
        stride: view.stride,
        planes,
        peak,
        white,
        colours: solved.colours(),
        counts,
    })
}

/// The `q`-quantile of the finite values of `planes` (over at most ~100 000 evenly spaced samples).
fn percentile(planes: &[Vec<f32>], q: f64) -> Option<f32> {
    let total: usize = planes.iter().map(Vec::len).sum();
    let every = (total / 100_000).max(1);
    let v: Vec<f32> = planes
        .iter()
        .flatten()
        .step_by(every)
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    quantile(v, q)
}

/// The `q`-quantile of `values` (the sample at rank round((n − 1)·q)); `None` when empty.
pub fn quantile(mut values: Vec<f32>, q: f64) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    let k = ((values.len() - 1) as f64 * q).round() as usize;
    let (_, x, _) = values.select_nth_unstable_by(k, f32::total_cmp);
    Some(*x)
}

/// The displayable colour of monochromatic light at `nm`, linear sRGB with its largest component 1.
///
/// XYZ = (x̄, ȳ, z̄)(λ) → linear sRGB; a spectral colour is outside the sRGB gamut, so white is added
/// until no component is negative (desaturation toward white keeps the hue), then it is scaled.
pub fn wavelength_colour(nm: f64) -> [f32; 3] {
    let cmf = builtin::cie1931_xyz();
    let xyz = Vector3::from_fn(|c, _| {
        crate::core::spectra::curve_set::interpolate(&cmf.wavelengths_nm, &cmf.columns[c], nm)
    });
    let rgb = xyz_to_srgb_matrix() * xyz;
    let lift = (-rgb.min()).max(0.0);
    let rgb = rgb.add_scalar(lift);
    let peak = rgb.max();
    if peak <= 0.0 {
        return [0.0; 3];
    }
    [
        (rgb[0] / peak) as f32,
        (rgb[1] / peak) as f32,
        (rgb[2] / peak) as f32,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectral_colours_have_the_right_hue() {
        let red = wavelength_colour(650.0);
        assert!(red[0] == 1.0 && red[1] < 0.3 && red[2] < 0.3, "{red:?}");
        let green = wavelength_colour(530.0);
        assert!(green[1] == 1.0 && green[0] < green[1], "{green:?}");
        let blue = wavelength_colour(450.0);
        assert!(blue[2] == 1.0, "{blue:?}");
        assert_eq!(wavelength_colour(900.0), [0.0; 3]);
    }

    #[test]
    fn positions_interpolate_and_clamp() {
        use crate::core::image::engine::position;
        use crate::core::spectra::grid::WavelengthGrid;
        let g = WavelengthGrid::default();
        assert_eq!(position(&g, 380.0), (0, 0.0));
        assert_eq!(position(&g, 552.5), (34, 0.5));
        assert_eq!(position(&g, 780.0), (79, 1.0));
        assert_eq!(position(&g, 900.0), (79, 1.0));
    }
}
