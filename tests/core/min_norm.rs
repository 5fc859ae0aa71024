//! With no constraint and Base = the response curves, the paper's cycle is Kaczmarz's method from
//! S₀ = 0, so it must land on the minimum-norm solution S* = Tᵀ(TTᵀ)⁻¹t (the paper's equivalence
//! with its ref. [1]). T is computed here independently with nalgebra from the raw curve values.

use metamer::core::solve::{reconstruct, Settings};
use metamer::core::spectra::builtin::RESPONSES;
use metamer::core::spectra::Target;
use nalgebra::{DMatrix, DVector};

fn settings(response: &str, mode: &str) -> Settings {
    Settings {
        response: response.into(),
        constraints: vec!["none".into()],
        mode: mode.into(),
        rel_eps: Some(1e-15),
        max_steps: 2_000_000,
        ..Settings::default()
    }
}

#[test]
fn unconstrained_cycle_is_the_minimum_norm_solution_for_every_builtin_set() {
    for (name, _) in RESPONSES {
        for mode in ["emission", "reflectance:d65"] {
            let setup = settings(name, mode).prepare().unwrap();
            let curves = &setup.space.effective;
            let step = curves.grid.step_nm();
            let t_mat = DMatrix::from_fn(3, curves.grid.len(), |c, i| curves.values[c][i] * step);
            // Targets of different shapes, including negative components (allowed without a constraint).
            let scale = t_mat.row_sum().amax();
            for t in [[0.2, 0.4, 0.1], [1.0, 1.0, 1.0], [0.05, -0.02, 0.3]] {
                let t = DVector::from_column_slice(&t) * scale;
                let gram = &t_mat * t_mat.transpose();
                let s_star = t_mat.transpose() * gram.try_inverse().unwrap() * &t;
                let sol = reconstruct(&Target(t.iter().copied().collect()), &setup).unwrap();
                let s = DVector::from_vec(sol.values.clone());
                let rel = (&s - &s_star).norm() / s_star.norm();
                assert!(
                    rel < 1e-9,
                    "{name} {mode} t={t:?}: ‖S − S*‖/‖S*‖ = {rel:e} after {} steps ({:?})",
                    sol.steps,
                    sol.status
                );
            }
        }
    }
}
