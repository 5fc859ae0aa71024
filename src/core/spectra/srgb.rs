//! sRGB (IEC 61966-2-1): the transfer function and the linear-sRGB ↔ XYZ matrix.
//!
//! The matrix is not typed in: it is derived from the standard's definition, the chromaticities of
//! its primaries and of its white (D65), by the usual construction. With the primaries' xyz columns
//! P = [x/y, 1, (1−x−y)/y] for R, G, B and the white W (Y = 1), the scales s = P⁻¹·W make
//! M = P·diag(s), so that linear sRGB (1, 1, 1) maps to the white point.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The chromaticities (x, y) of the sRGB red, green and blue primaries.
pub const SRGB_PRIMARIES_XY: [[f64; 2]; 3] = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];
/// The chromaticity (x, y) of the sRGB white, D65 as the standard rounds it.
pub const SRGB_WHITE_XY: [f64; 2] = [0.3127, 0.3290];

/// An sRGB colour as stored in a file: gamma-encoded, nominally 0–1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EncodedSrgb(pub [f64; 3]);

/// An sRGB colour with the transfer function removed: proportional to light.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearSrgb(pub [f64; 3]);

impl EncodedSrgb {
    /// Removes the sRGB transfer function from each component.
    pub fn to_linear(self) -> LinearSrgb {
        LinearSrgb(self.0.map(srgb_decode))
    }
}

impl LinearSrgb {
    /// Applies the sRGB transfer function to each component.
    pub fn to_encoded(self) -> EncodedSrgb {
        EncodedSrgb(self.0.map(srgb_encode))
    }
}

/// The sRGB decoding function: V ≤ 0.04045 → V/12.92, else ((V + 0.055)/1.055)^2.4 (odd-extended for V < 0).
pub fn srgb_decode(v: f64) -> f64 {
    let a = v.abs();
    let l = if a <= 0.04045 {
        a / 12.92
    } else {
        ((a + 0.055) / 1.055).powf(2.4)
    };
    l.copysign(v)
}

/// The sRGB encoding function, the inverse of [`srgb_decode`].
pub fn srgb_encode(l: f64) -> f64 {
    let a = l.abs();
    let v = if a <= 0.0031308 {
        a * 12.92
    } else {
        1.055 * a.powf(1.0 / 2.4) - 0.055
    };
    v.copysign(l)
}

/// XYZ of a chromaticity (x, y) with luminance Y = 1.
pub fn xy_to_xyz_unit(xy: [f64; 2]) -> Vector3<f64> {
    let [x, y] = xy;
    Vector3::new(x / y, 1.0, (1.0 - x - y) / y)
}

/// The matrix from linear RGB to XYZ for primaries `primaries_xy` and white `white_xy` (module doc).
pub fn rgb_to_xyz_matrix(primaries_xy: [[f64; 2]; 3], white_xy: [f64; 2]) -> Matrix3<f64> {
    let p = Matrix3::from_columns(&primaries_xy.map(xy_to_xyz_unit));
    let w = xy_to_xyz_unit(white_xy);
    let s = p
        .try_inverse()
        .expect("standard primaries are linearly independent")
        * w;
    p * Matrix3::from_diagonal(&s)
}

/// Linear sRGB → XYZ (D65 white, Y = 1 for RGB = (1, 1, 1)).
///
/// (Computed once: every pixel's target goes through it, and deriving it inverts a matrix.)
pub fn srgb_to_xyz_matrix() -> Matrix3<f64> {
    static MATRIX: std::sync::LazyLock<Matrix3<f64>> =
        std::sync::LazyLock::new(|| rgb_to_xyz_matrix(SRGB_PRIMARIES_XY, SRGB_WHITE_XY));
    *MATRIX
}

/// XYZ → linear sRGB, the inverse of [`srgb_to_xyz_matrix`].
pub fn xyz_to_srgb_matrix() -> Matrix3<f64> {
    srgb_to_xyz_matrix()
        .try_inverse()
        .expect("the sRGB matrix is invertible")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfer_function_round_trips() {
        for i in 0..=100 {
            let v = i as f64 / 100.0;
            assert!((srgb_encode(srgb_decode(v)) - v).abs() < 1e-12);
        }
        assert_eq!(srgb_decode(-0.5), -srgb_decode(0.5));
    }

    #[test]
    fn matrix_maps_white_and_matches_the_standard() {
        let m = srgb_to_xyz_matrix();
        let white = m * Vector3::new(1.0, 1.0, 1.0);
        let expected = xy_to_xyz_unit(SRGB_WHITE_XY);
        assert!((white - expected).norm() < 1e-12);
        // The standard's own rounded matrix, to its 4 printed decimals.
        assert!((m[(0, 0)] - 0.4124).abs() < 1e-4);
        assert!((m[(1, 1)] - 0.7152).abs() < 1e-4);
        assert!((m[(2, 2)] - 0.9505).abs() < 1e-4);
    }
}
