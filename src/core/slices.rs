//! Monochromatic slices, as in the paper's Fig. 2: the image's reconstructed spectra read at one
//! wavelength each, S(x, y, λ).
//!
//! Only what is asked for is computed: the chosen wavelengths (not the whole cube) and, when a
//! `stride` > 1 is given, every stride-th pixel in each direction (a view-resolution preview,
//! refined later with stride 1). Each distinct colour is solved once. A wavelength between grid
//! samples is read by linear interpolation between the two neighbours; one outside the grid is
//! read at the nearest end.

use crate::core::batch::{solve_colours, Cancelled, Control, UniqueColours};
use crate::core::builtin;
use crate::core::grid::WavelengthGrid;
use crate::core::image::LinearImage;
use crate::core::reconstruct::Setup;
use crate::core::srgb::xyz_to_srgb_matrix;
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
}

/// Where `nm` falls on `grid`: the lower sample and the weight of the upper one.
fn position(grid: &WavelengthGrid, nm: f64) -> (usize, f64) {
    let x = ((nm - grid.start_nm()) / grid.step_nm()).clamp(0.0, (grid.len() - 1) as f64);
    let i = (x.floor() as usize).min(grid.len() - 2);
    (i, x - i as f64)
}

/// Computes the slices of `image` at `wavelengths_nm`, reading every `stride`-th pixel.
pub fn compute_slices(
    setup: &Setup,
    image: &LinearImage,
    wavelengths_nm: &[f64],
    stride: usize,
    control: &Control,
) -> Result<Slices, Cancelled> {
    let stride = stride.max(1);
    let (w, h) = (image.width.div_ceil(stride), image.height.div_ceil(stride));
    let pixels = (0..h)
        .flat_map(|y| (0..w).map(move |x| image.pixels[(y * stride) * image.width + x * stride]));
    let unique = UniqueColours::of(pixels);
    let grid = setup.settings.grid;
    let at: Vec<(usize, f64)> = wavelengths_nm
        .iter()
        .map(|&nm| position(&grid, nm))
        .collect();
    let solved = solve_colours(setup, &unique.colours, control, |s| {
        at.iter()
            .map(|&(i, t)| ((1.0 - t) * s.values[i] + t * s.values[i + 1]) as f32)
            .collect::<Vec<f32>>()
    })?;
    let mut planes = vec![vec![f32::NAN; w * h]; wavelengths_nm.len()];
    let mut peak = 0.0f32;
    for (p, &u) in unique.index.iter().enumerate() {
        if let Some((_, values)) = &solved[u as usize] {
            for (k, v) in values.iter().enumerate() {
                planes[k][p] = *v;
                if v.is_finite() {
                    peak = peak.max(*v);
                }
            }
        }
    }
    let white = percentile(&planes, 0.99).unwrap_or(peak);
    Ok(Slices {
        wavelengths_nm: wavelengths_nm.to_vec(),
        width: w,
        height: h,
        stride,
        planes,
        peak,
        white,
    })
}

/// The `q`-quantile of the finite values of `planes` (over at most ~100 000 evenly spaced samples).
fn percentile(planes: &[Vec<f32>], q: f64) -> Option<f32> {
    let total: usize = planes.iter().map(Vec::len).sum();
    let every = (total / 100_000).max(1);
    let mut v: Vec<f32> = planes
        .iter()
        .flatten()
        .step_by(every)
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return None;
    }
    let k = ((v.len() - 1) as f64 * q).round() as usize;
    let (_, x, _) = v.select_nth_unstable_by(k, f32::total_cmp);
    Some(*x)
}

/// The displayable colour of monochromatic light at `nm`, linear sRGB with its largest component 1.
///
/// XYZ = (x̄, ȳ, z̄)(λ) → linear sRGB; a spectral colour is outside the sRGB gamut, so white is added
/// until no component is negative (desaturation toward white keeps the hue), then it is scaled.
pub fn wavelength_colour(nm: f64) -> [f32; 3] {
    let cmf = builtin::cie1931_xyz();
    let xyz = Vector3::from_fn(|c, _| {
        crate::core::curve_set::interpolate(&cmf.wavelengths_nm, &cmf.columns[c], nm)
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
        let g = WavelengthGrid::default();
        assert_eq!(position(&g, 380.0), (0, 0.0));
        assert_eq!(position(&g, 552.5), (34, 0.5));
        assert_eq!(position(&g, 780.0), (79, 1.0));
        assert_eq!(position(&g, 900.0), (79, 1.0));
    }
}
