//! In reflectance mode the perfect reflector ρ ≡ 1 is the response space's white, exactly: pixel
//! white is reachable under box:0,1 for every built-in response set and illuminant.

use metamer::core::solve::{reconstruct, Settings, Status};
use metamer::core::spectra::builtin::{ILLUMINANTS, RESPONSES};
use metamer::core::spectra::space::load_response;
use metamer::core::spectra::srgb::{xy_to_xyz_unit, LinearSrgb, SRGB_WHITE_XY};
use metamer::core::spectra::{Mode, ResponseSpace, WavelengthGrid};

fn space(response: &str, illuminant: &str) -> ResponseSpace {
    let mode = Mode::Reflectance {
        illuminant: illuminant.into(),
    };
    ResponseSpace::new(
        &load_response(response).unwrap(),
        &WavelengthGrid::default(),
        mode,
    )
    .unwrap()
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= tol * y.abs().max(1.0))
}

#[test]
fn the_perfect_reflector_is_pixel_white_for_every_response_set_and_illuminant() {
    for (response, _) in RESPONSES {
        for (illuminant, _) in ILLUMINANTS {
            let space = space(response, illuminant);
            let ones = vec![1.0; space.grid().len()];
            let reflector = space.achieved(&ones).0;
            let white = space.target_from_linear_srgb(LinearSrgb([1.0; 3])).0;
            assert!(
                close(&reflector, &white, 1e-12),
                "{response} under {illuminant}: ρ ≡ 1 gives {reflector:?}, pixel white {white:?}"
            );
            // And its XYZ is the white CIELAB is relative to.
            let xyz = space.xyz.response(&ones);
            assert!(
                close(&xyz, &space.white.0, 1e-12),
                "{response}/{illuminant}"
            );
        }
    }
}

#[test]
fn linear_srgb_white_under_d65_is_one_one_one() {
    let space = space("srgb", "d65");
    let ones = vec![1.0; space.grid().len()];
    let white = space.achieved(&ones).0;
    assert!(close(&white, &[1.0; 3], 1e-12), "{white:?}");
    // The XYZ white is the sRGB standard's D65 (x, y) = (0.3127, 0.3290), Y = 1.
    let d65 = xy_to_xyz_unit(SRGB_WHITE_XY);
    let xyz = space.xyz.response(&ones);
    assert!(close(&xyz, d65.as_slice(), 1e-12), "{xyz:?}");
}

#[test]
fn pixel_white_converges_under_a_box_for_every_response_set_and_illuminant() {
    for (response, _) in RESPONSES {
        for (illuminant, _) in ILLUMINANTS {
            let setup = Settings {
                response: response.to_string(),
                mode: format!("reflectance:{illuminant}"),
                constraints: vec!["box:0,1".into()],
                ..Settings::default()
            }
            .prepare()
            .unwrap();
            let t = setup.space.target_from_linear_srgb(LinearSrgb([1.0; 3]));
            let s = reconstruct(&t, &setup).unwrap();
            assert_eq!(
                s.status,
                Status::Converged,
                "{response} under {illuminant}: {:?} at {:e}",
                s.status,
                s.residual
            );
            assert!(s.values.iter().all(|v| (0.0..=1.0).contains(v)));
        }
    }
}
