//! The per-colour fit of [`super`]: Gauss–Newton on the three coefficients in CIELAB.

use crate::core::error::Result;
use crate::core::methods::linear::check_target;
use crate::core::methods::{Accuracy, Frame, Recover, Recovery};
use crate::core::spectra::space::Target;
use nalgebra::{Matrix3, Vector3};

/// The bound on each coefficient's magnitude: it keeps |z| ≤ 3·10⁶, so S(z) stays strictly inside
/// (0, 1) in f64 (1 − S(z) ≈ 1/(4z²) ≥ 2.7·10⁻¹⁴) and nothing overflows.
pub const MAX_COEFFICIENT: f64 = 1e6;

/// S(z) = ½ + z / (2√(1 + z²)), written without cancellation: for z < 0 it is
/// 1 / (2√(1 + z²)(√(1 + z²) − z)), and S(z) = 1 − S(−z) for z ≥ 0.
fn sigmoid(z: f64) -> f64 {
    let r = (1.0 + z * z).sqrt();
    if z < 0.0 {
        0.5 / (r * (r - z))
    } else {
        1.0 - 0.5 / (r * (r + z))
    }
}

/// S'(z) = ½ (1 + z²)^(−3/2).
fn sigmoid_slope(z: f64) -> f64 {
    let r2 = 1.0 + z * z;
    0.5 / (r2 * r2.sqrt())
}

/// CIELAB of an XYZ against `white` and its Jacobian ∂Lab/∂XYZ (the formula of
/// [`crate::core::spectra::colorimetry::Xyz::to_lab`]): with f(t) = t^(1/3) above (6/29)³, else
/// t/(3(6/29)²) + 4/29, and f_X = f(X/Xn) etc.,
///
///   L = 116 f_Y − 16,  a = 500 (f_X − f_Y),  b = 200 (f_Y − f_Z),
///
/// so ∂L/∂Y = 116 f'_Y, ∂a/∂X = 500 f'_X, ∂a/∂Y = −500 f'_Y, ∂b/∂Y = 200 f'_Y, ∂b/∂Z = −200 f'_Z,
/// with f'_X = f'(X/Xn)/Xn, f'(t) = t^(−2/3)/3 above (6/29)³, else 1/(3(6/29)²).
pub(super) fn lab_and_jacobian(xyz: [f64; 3], white: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    const D: f64 = 6.0 / 29.0;
    let mut f = [0.0; 3];
    let mut df = [0.0; 3];
    for k in 0..3 {
        let t = xyz[k] / white[k];
        if t > D * D * D {
            let c = t.cbrt();
            f[k] = c;
            df[k] = 1.0 / (3.0 * c * c * white[k]);
        } else {
            f[k] = t / (3.0 * D * D) + 4.0 / 29.0;
            df[k] = 1.0 / (3.0 * D * D * white[k]);
        }
    }
    let lab = [
        116.0 * f[1] - 16.0,
        500.0 * (f[0] - f[1]),
        200.0 * (f[1] - f[2]),
    ];
    let jac = [
        [0.0, 116.0 * df[1], 0.0],
        [500.0 * df[0], -500.0 * df[1], 0.0],
        [0.0, 200.0 * df[1], -200.0 * df[2]],
    ];
    (lab, jac)
}

/// One evaluation of the model at coefficients c.
pub(super) struct Evaluation {
    /// CIELAB of ρ(c).
    pub(super) lab: [f64; 3],
    /// ∂Lab/∂c (rows: L, a, b; columns: c₀, c₁, c₂).
    pub(super) jacobian: [[f64; 3]; 3],
    /// The frame's colour A·ρ(c).
    pub(super) colour: [f64; 3],
}

/// The function space on the frame's grid, and the Gauss–Newton fit in it.
#[derive(Debug, Clone)]
pub(super) struct Sigmoid {
    /// Normalised wavelengths xᵢ ∈ [0, 1].
    x: Vec<f64>,
    /// x̄ȳz̄ · D65 / N · Δλ: XYZ(ρ) = Σᵢ xyzᵢ ρᵢ (Y = 1 for ρ ≡ 1).
    xyz: [Vec<f64>; 3],
    /// The frame's response rows A (Δλ folded in).
    rows: [Vec<f64>; 3],
    /// The white CIELAB is relative to.
    pub(super) white: [f64; 3],
    /// M⁺: XYZ of a target colour.
    to_xyz: [[f64; 3]; 3],
}

impl Sigmoid {
    pub(super) fn new(frame: &Frame) -> Self {
        let grid = frame.grid();
        let (first, last) = (grid.start_nm(), grid.end_nm());
        let x = grid
            .wavelengths_nm()
            .iter()
            .map(|l| (l - first) / (last - first))
            .collect();
        let step = grid.step_nm();
        let weighted = |c: &Vec<f64>| c.iter().map(|v| v * step).collect::<Vec<f64>>();
        let xyz = &frame.space.xyz.values;
        let rows = frame.response_rows();
        let m = &frame.space.mapping.to_xyz;
        Self {
            x,
            xyz: [weighted(&xyz[0]), weighted(&xyz[1]), weighted(&xyz[2])],
            rows: [rows[0].clone(), rows[1].clone(), rows[2].clone()],
            white: frame.space.white.0,
            to_xyz: std::array::from_fn(|r| std::array::from_fn(|k| m[(r, k)])),
        }
    }

    /// ρᵢ = S(c₀xᵢ² + c₁xᵢ + c₂).
    pub(super) fn spectrum(&self, c: [f64; 3]) -> Vec<f64> {
        self.x
            .iter()
            .map(|x| sigmoid((c[0] * x + c[1]) * x + c[2]))
            .collect()
    }

    /// Lab, ∂Lab/∂c and A·ρ at c: ∂ρᵢ/∂c_k = S'(zᵢ)·xᵢ^(2−k), ∂XYZ/∂c_k = Σᵢ xyzᵢ ∂ρᵢ/∂c_k, and
    /// ∂Lab/∂c = ∂Lab/∂XYZ · ∂XYZ/∂c.
    pub(super) fn evaluate(&self, c: [f64; 3]) -> Evaluation {
        let (mut xyz, mut colour) = ([0.0; 3], [0.0; 3]);
        let mut dxyz = [[0.0; 3]; 3];
        for (i, &x) in self.x.iter().enumerate() {
            let z = (c[0] * x + c[1]) * x + c[2];
            let (rho, slope) = (sigmoid(z), sigmoid_slope(z));
            let d = [slope * x * x, slope * x, slope];
            for j in 0..3 {
                xyz[j] += self.xyz[j][i] * rho;
                colour[j] += self.rows[j][i] * rho;
                for k in 0..3 {
                    dxyz[j][k] += self.xyz[j][i] * d[k];
                }
            }
        }
        let (lab, dlab) = lab_and_jacobian(xyz, self.white);
        let jacobian = std::array::from_fn(|r| {
            std::array::from_fn(|k| (0..3).map(|j| dlab[r][j] * dxyz[j][k]).sum())
        });
        Evaluation {
            lab,
            jacobian,
            colour,
        }
    }

    /// CIELAB of a target colour (through M⁺, as the frame measures ΔE).
    fn target_lab(&self, t: [f64; 3]) -> [f64; 3] {
        let xyz = std::array::from_fn(|r| (0..3).map(|k| self.to_xyz[r][k] * t[k]).sum());
        lab_and_jacobian(xyz, self.white).0
    }

    /// Levenberg–Marquardt-damped Gauss–Newton on E(c) = ‖Lab(t) − Lab(ρ(c))‖² from `start`.
    ///
    /// With r = Lab(t) − Lab(ρ(c)) and J = ∂Lab/∂c, each step solves
    /// (JᵀJ + μ·(diag(JᵀJ) + 10⁻¹²·tr(JᵀJ)·I))·δ = Jᵀr and moves to c + δ (clamped to
    /// ±[`MAX_COEFFICIENT`]) only if E decreases; otherwise μ grows tenfold (from 10⁻⁶) and the
    /// step is retried, and μ shrinks tenfold after a success (back to 0, the plain Gauss–Newton
    /// step, which converges quadratically near a match). Stops with `converged` when
    /// ‖t − A·ρ‖ ≤ `accuracy.threshold(t)`, otherwise after `max_iterations` accepted steps or when
    /// no damping decreases E. Returns (c, accepted steps, converged).
    pub(super) fn fit(
        &self,
        t: [f64; 3],
        start: [f64; 3],
        accuracy: &Accuracy,
    ) -> ([f64; 3], usize, bool) {
        let threshold = accuracy.threshold(&Target(t.to_vec()));
        let lab_t = self.target_lab(t);
        let cost = |e: &Evaluation| (0..3).map(|k| (lab_t[k] - e.lab[k]).powi(2)).sum::<f64>();
        let clamp = |c: [f64; 3]| c.map(|v| v.clamp(-MAX_COEFFICIENT, MAX_COEFFICIENT));
        let mut c = clamp(start);
        let mut e = self.evaluate(c);
        let mut e_cost = cost(&e);
        let mut mu = 0.0;
        let mut steps = 0;
        loop {
            let residual = (0..3)
                .map(|k| (t[k] - e.colour[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            if residual <= threshold {
                return (c, steps, true);
            }
            if steps >= accuracy.max_iterations {
                return (c, steps, false);
            }
            let j = Matrix3::from_fn(|r, k| e.jacobian[r][k]);
            let r = Vector3::from_fn(|k, _| lab_t[k] - e.lab[k]);
            let (h, g) = (j.transpose() * j, j.transpose() * r);
            let floor = 1e-12 * h.trace();
            let mut accepted = false;
            for _ in 0..40 {
                let mut damped = h;
                for k in 0..3 {
                    damped[(k, k)] += mu * (h[(k, k)] + floor);
                }
                let delta = damped
                    .lu()
                    .solve(&g)
                    .filter(|d| d.iter().all(|v| v.is_finite()));
                if let Some(d) = delta {
                    let next = clamp([c[0] + d[0], c[1] + d[1], c[2] + d[2]]);
                    let en = self.evaluate(next);
                    let en_cost = cost(&en);
                    if en_cost < e_cost {
                        (c, e, e_cost) = (next, en, en_cost);
                        mu = if mu <= 1e-6 { 0.0 } else { mu * 0.1 };
                        accepted = true;
                        break;
                    }
                }
                mu = if mu == 0.0 { 1e-6 } else { mu * 10.0 };
            }
            if !accepted {
                return (c, steps, false);
            }
            steps += 1;
        }
    }
}

/// Jakob & Hanika 2019 by a Gauss–Newton fit per colour, from c = 0 (ρ ≡ ½).
///
/// Its stated accuracy in the D65 / sRGB frame at the default setting (10⁻⁶ relative, 50 steps):
/// every colour of a 5×5×5 grid over [0.02, 0.98]³ converges with ΔE₀₀ below 10⁻⁴ (the test
/// `the_fit_reproduces_in_gamut_srgb`); `metamer report` gives its ColorChecker and other figures.
#[derive(Debug, Clone)]
pub struct Jakob2019Fit {
    model: Sigmoid,
    accuracy: Accuracy,
}

impl Jakob2019Fit {
    /// The fit in `frame` with `accuracy` (an iteration is one accepted Gauss–Newton step).
    pub fn new(frame: &Frame, accuracy: Accuracy) -> Result<Self> {
        Ok(Self {
            model: Sigmoid::new(frame),
            accuracy,
        })
    }
}

impl Recover for Jakob2019Fit {
    fn recover(&self, target: &Target) -> Result<Recovery> {
        check_target(target)?;
        let t = [target.0[0], target.0[1], target.0[2]];
        let (c, iterations, converged) = self.model.fit(t, [0.0; 3], &self.accuracy);
        Ok(Recovery {
            values: self.model.spectrum(c),
            iterations,
            converged,
        })
    }
}
