//! Colorimetry for reporting errors: XYZ, xyY, CIELAB and the CIEDE2000 colour difference.
//!
//! CIELAB (CIE 15): with the white (Xn, Yn, Zn), f(t) = t^(1/3) for t > (6/29)³ else
//! t/(3·(6/29)²) + 4/29; L* = 116·f(Y/Yn) − 16, a* = 500·(f(X/Xn) − f(Y/Yn)), b* = 200·(f(Y/Yn) − f(Z/Zn)).
//! CIEDE2000 follows Sharma, Wu & Dalal, "The CIEDE2000 color-difference formula: implementation
//! notes, supplementary test data, and mathematical observations", Color Res. Appl. 30(1), 2005,
//! doi:10.1002/col.20070, equations (1)–(22), with kL = kC = kH = 1.

use serde::{Deserialize, Serialize};

/// CIE XYZ tristimulus values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Xyz(pub [f64; 3]);

/// CIE xyY: chromaticity and luminance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct XyY(pub [f64; 3]);

/// CIELAB L*, a*, b*.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lab(pub [f64; 3]);

impl Xyz {
    /// Chromaticity and luminance; black maps to chromaticity (0, 0) with Y = 0.
    pub fn to_xyy(self) -> XyY {
        let [x, y, z] = self.0;
        let s = x + y + z;
        if s == 0.0 {
            return XyY([0.0, 0.0, 0.0]);
        }
        XyY([x / s, y / s, y])
    }

    /// CIELAB relative to `white`.
    pub fn to_lab(self, white: Xyz) -> Lab {
        const D: f64 = 6.0 / 29.0;
        let f = |t: f64| {
            if t > D * D * D {
                t.cbrt()
            } else {
                t / (3.0 * D * D) + 4.0 / 29.0
            }
        };
        let [x, y, z] = self.0;
        let [xn, yn, zn] = white.0;
        let (fx, fy, fz) = (f(x / xn), f(y / yn), f(z / zn));
        Lab([116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)])
    }
}

impl Lab {
    /// Back to XYZ relative to `white`: the inverse of [`Xyz::to_lab`], with
    /// f⁻¹(u) = u³ for u > 6/29 else 3·(6/29)²·(u − 4/29), and fy = (L* + 16)/116,
    /// fx = fy + a*/500, fz = fy − b*/200.
    pub fn to_xyz(self, white: Xyz) -> Xyz {
        const D: f64 = 6.0 / 29.0;
        let inverse = |u: f64| {
            if u > D {
                u * u * u
            } else {
                3.0 * D * D * (u - 4.0 / 29.0)
            }
        };
        let [l, a, b] = self.0;
        let fy = (l + 16.0) / 116.0;
        let (fx, fz) = (fy + a / 500.0, fy - b / 200.0);
        let [xn, yn, zn] = white.0;
        Xyz([xn * inverse(fx), yn * inverse(fy), zn * inverse(fz)])
    }
}

impl XyY {
    /// Back to XYZ; a zero y gives black.
    pub fn to_xyz(self) -> Xyz {
        let [x, y, yy] = self.0;
        if y == 0.0 {
            return Xyz([0.0, 0.0, 0.0]);
        }
        Xyz([x * yy / y, yy, (1.0 - x - y) * yy / y])
    }
}

/// The CIEDE2000 colour difference ΔE₀₀ between two CIELAB colours (kL = kC = kH = 1).
pub fn delta_e_2000(lab1: Lab, lab2: Lab) -> f64 {
    let [l1, a1, b1] = lab1.0;
    let [l2, a2, b2] = lab2.0;
    let pow7 = |x: f64| x.powi(7);
    // c⁷ / (c⁷ + 25⁷), written as 1 / (1 + (25/c)⁷), which neither overflows for a huge chroma nor
    // divides 0 by 0 for black.
    let seventh = |c: f64| {
        if c == 0.0 {
            0.0
        } else {
            1.0 / (1.0 + pow7(25.0 / c))
        }
    };

    // (2)–(5): chroma-dependent stretch of a*.
    let c_bar = ((a1.hypot(b1)) + (a2.hypot(b2))) / 2.0;
    let g = 0.5 * (1.0 - seventh(c_bar).sqrt());
    let a1p = (1.0 + g) * a1;
    let a2p = (1.0 + g) * a2;
    let c1p = a1p.hypot(b1);
    let c2p = a2p.hypot(b2);
    // (7): hue angles in degrees, 0 for achromatic colours.
    let hue = |b: f64, ap: f64| {
        if b == 0.0 && ap == 0.0 {
            0.0
        } else {
            let h = b.atan2(ap).to_degrees();
            if h < 0.0 {
                h + 360.0
            } else {
                h
            }
        }
    };
    let h1p = hue(b1, a1p);
    let h2p = hue(b2, a2p);

    // (8)–(10): differences.
    let dlp = l2 - l1;
    let dcp = c2p - c1p;
    let dhp = if c1p * c2p == 0.0 {
        0.0
    } else {
        let d = h2p - h1p;
        if d > 180.0 {
            d - 360.0
        } else if d < -180.0 {
            d + 360.0
        } else {
            d
        }
    };
    let dhp_big = 2.0 * (c1p * c2p).sqrt() * (dhp.to_radians() / 2.0).sin();

    // (12)–(14): means, with the hue mean taken the short way round.
    let lbp = (l1 + l2) / 2.0;
    let cbp = (c1p + c2p) / 2.0;
    let hbp = if c1p * c2p == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        (h1p + h2p) / 2.0
    } else if h1p + h2p < 360.0 {
        (h1p + h2p + 360.0) / 2.0
    } else {
        (h1p + h2p - 360.0) / 2.0
    };

    // (15)–(21): weights and the rotation term.
    let t = 1.0 - 0.17 * (hbp - 30.0).to_radians().cos()
        + 0.24 * (2.0 * hbp).to_radians().cos()
        + 0.32 * (3.0 * hbp + 6.0).to_radians().cos()
        - 0.20 * (4.0 * hbp - 63.0).to_radians().cos();
    let d_theta = 30.0 * (-((hbp - 275.0) / 25.0).powi(2)).exp();
    let rc = 2.0 * seventh(cbp).sqrt();
    let lm50 = (lbp - 50.0).powi(2);
    let sl = 1.0 + 0.015 * lm50 / (20.0 + lm50).sqrt();
    let sc = 1.0 + 0.045 * cbp;
    let sh = 1.0 + 0.015 * cbp * t;
    let rt = -(2.0 * d_theta).to_radians().sin() * rc;

    // (22)
    let (tl, tc, th) = (dlp / sl, dcp / sc, dhp_big / sh);
    (tl * tl + tc * tc + th * th + rt * tc * th).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lab_round_trips_on_both_branches_of_f() {
        let white = Xyz([0.95047, 1.0, 1.08883]);
        // Bright, mid, and below (6/29)³ of the white in every component (the linear branch).
        for c in [
            [0.9, 0.8, 1.2],
            [0.2, 0.3, 0.4],
            [0.001, 0.002, 0.0005],
            [0.5, 0.004, 0.3],
        ] {
            let back = Xyz(c).to_lab(white).to_xyz(white);
            for i in 0..3 {
                assert!((back.0[i] - c[i]).abs() < 1e-14, "{c:?} → {:?}", back.0);
            }
        }
        // And a known value: the white itself is L* = 100, a* = b* = 0.
        let w = Lab([100.0, 0.0, 0.0]).to_xyz(white);
        assert!((0..3).all(|i| (w.0[i] - white.0[i]).abs() < 1e-14));
    }

    #[test]
    fn xyy_round_trips() {
        let c = Xyz([0.2, 0.3, 0.4]);
        let back = c.to_xyy().to_xyz();
        for i in 0..3 {
            assert!((back.0[i] - c.0[i]).abs() < 1e-15);
        }
    }

    /// xyY is (X/Σ, Y/Σ, Y) and back, exactly on binary fractions; black (and y = 0) is black,
    /// not 0/0.
    #[test]
    fn xyy_is_the_ratio_form_and_black_is_black() {
        assert_eq!(Xyz([0.25, 0.5, 0.25]).to_xyy(), XyY([0.25, 0.5, 0.5]));
        assert_eq!(XyY([0.25, 0.5, 0.5]).to_xyz(), Xyz([0.25, 0.5, 0.25]));
        assert_eq!(Xyz([0.0; 3]).to_xyy(), XyY([0.0; 3]));
        assert_eq!(XyY([0.3, 0.0, 0.5]).to_xyz(), Xyz([0.0; 3]));
    }

    /// CIELAB against CIE 15's other statement of the same function, with κ = 24389/27 and
    /// ε = 216/24389: f(t) = ∛t above ε and (κ·t + 16)/116 below, on ratios in both branches
    /// (and each channel's ratio different, so a swapped channel shows).
    #[test]
    fn lab_is_cie_15_in_both_branches() {
        let kappa = 24389.0 / 27.0;
        let eps = 216.0 / 24389.0;
        let f = |t: f64| {
            if t > eps {
                t.cbrt()
            } else {
                (kappa * t + 16.0) / 116.0
            }
        };
        let ratios = [0.0, 0.001, 0.008, 0.0089, 0.2, 0.5, 1.0, 1.3];
        // A white of Y = 1 and one on CIE's 0–100 scale: only the ratios count.
        for scale in [1.0, 100.0] {
            let white = Xyz([0.95047 * scale, scale, 1.08883 * scale]);
            for (i, &rx) in ratios.iter().enumerate() {
                let ry = ratios[(i + 3) % ratios.len()];
                let rz = ratios[(i + 5) % ratios.len()];
                let c = Xyz([rx * white.0[0], ry * white.0[1], rz * white.0[2]]);
                let want = [
                    116.0 * f(ry) - 16.0,
                    500.0 * (f(rx) - f(ry)),
                    200.0 * (f(ry) - f(rz)),
                ];
                let got = c.to_lab(white).0;
                for k in 0..3 {
                    assert!(
                        (got[k] - want[k]).abs() < 1e-12,
                        "ratios ({rx}, {ry}, {rz}), component {k}: {} vs {}",
                        got[k],
                        want[k]
                    );
                }
            }
        }
    }

    #[test]
    fn white_is_l100_and_neutral() {
        let w = Xyz([0.95047, 1.0, 1.08883]);
        let lab = w.to_lab(w);
        assert!((lab.0[0] - 100.0).abs() < 1e-12);
        assert!(lab.0[1].abs() < 1e-12 && lab.0[2].abs() < 1e-12);
    }

    #[test]
    fn delta_e_is_symmetric_and_zero_on_identity() {
        let a = Lab([50.0, 2.6772, -79.7751]);
        let b = Lab([50.0, 0.0, -82.7485]);
        assert_eq!(delta_e_2000(a, a), 0.0);
        assert!((delta_e_2000(a, b) - delta_e_2000(b, a)).abs() < 1e-12);
        // Sharma et al. 2005, Table 1, pair 1.
        assert!((delta_e_2000(a, b) - 2.0425).abs() < 1e-4);
    }
}
