//! The plausible preset (least-slope:500, box:0,1) gives spectra as good from XYZ as from linear
//! sRGB: the two are one linear map apart (issue 36, item 2). From XYZ the stall rule used to stop
//! runs that were still converging, and bounded least squares then wrote a vertex of the metamer
//! set (Ohta's neutral 5: 69 of 81 samples at 0 and 9 at 1, read `converged`).

use metamer::core::solve::{reconstruct, Finish, Settings, Status};
use metamer::core::spectra::builtin;

fn preset(response: &str) -> metamer::core::solve::Setup {
    Settings {
        response: response.into(),
        mode: "reflectance:d65".into(),
        basis: "least-slope:500".into(),
        constraints: vec!["box:0,1".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap()
}

/// Spectral RMSE, statuses, fallbacks and comb-like spectra (more than half the samples at a
/// bound) over the built-in measured reflectances, targets computed from them in `response`.
fn run(response: &str) -> (f64, usize, usize, usize, usize) {
    let setup = preset(response);
    let grid = setup.settings.grid;
    let (mut sq, mut n, mut converged, mut fallback, mut combs, mut count) = (0.0, 0, 0, 0, 0, 0);
    for set in ["colorchecker", "cie2017-ces"] {
        let curves = builtin::reflectances(set).unwrap().on_grid(&grid);
        for rho in &curves.values {
            let t = setup.space.target_of(rho);
            let s = reconstruct(&t, &setup).unwrap();
            count += 1;
            converged += (s.status == Status::Converged) as usize;
            fallback += s.finish.is_exact_fallback() as usize;
            let at_bounds = s
                .values
                .iter()
                .filter(|v| **v <= 1e-9 || **v >= 1.0 - 1e-9)
                .count();
            combs += (at_bounds * 2 > s.values.len()) as usize;
            sq += s
                .values
                .iter()
                .zip(rho)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>();
            n += rho.len();
        }
    }
    assert_eq!(count, 24 + 99);
    ((sq / n as f64).sqrt(), converged, fallback, combs, count)
}

#[test]
fn the_preset_is_as_good_from_xyz_as_from_linear_srgb() {
    let (rmse_srgb, conv_srgb, fb_srgb, comb_srgb, count) = run("srgb");
    let (rmse_xyz, conv_xyz, fb_xyz, comb_xyz, _) = run("cie1931-xyz");
    eprintln!(
        "{count} reflectances: linear sRGB RMSE {rmse_srgb:.4} ({conv_srgb} converged, {fb_srgb} \
         by fallback, {comb_srgb} combs); XYZ RMSE {rmse_xyz:.4} ({conv_xyz} converged, {fb_xyz} \
         by fallback, {comb_xyz} combs)"
    );
    assert_eq!(
        (conv_srgb, conv_xyz),
        (count, count),
        "every reflectance's colour is reachable"
    );
    assert_eq!(
        (comb_srgb, comb_xyz),
        (0, 0),
        "no fallback writes a vertex of the metamer set"
    );
    assert!(
        rmse_xyz <= 1.05 * rmse_srgb && rmse_srgb <= 1.05 * rmse_xyz,
        "XYZ {rmse_xyz} against linear sRGB {rmse_srgb}"
    );
}

#[test]
fn ohta_s_neutral_5_from_xyz_is_flat_not_a_comb() {
    // The case of the issue: the cycle itself converges (it rose for 20 sweeps, then fell
    // steadily), so no fallback is needed; with the fallback off it is the same spectrum.
    let setup = preset("cie1931-xyz");
    let t = metamer::core::spectra::Target(vec![0.193103, 0.203054, 0.221568]);
    for fallback in [true, false] {
        let mut s = setup.clone();
        s.solver.fallback = fallback;
        let sol = reconstruct(&t, &s).unwrap();
        assert_eq!(
            (sol.status, sol.finish),
            (Status::Converged, Finish::Solver)
        );
        let (lo, hi) = sol
            .values
            .iter()
            .fold((1.0f64, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
        assert!(lo > 0.19 && hi < 0.21, "ρ from {lo} to {hi}");
    }
}
