//! Each bad input gets its own clear error, never a panic.

use metamer::core::error::Error;
use metamer::core::solve::Chain;
use metamer::core::solve::System;
use metamer::core::solve::{reconstruct, Settings};
use metamer::core::spectra::Curves;
use metamer::core::spectra::Target;
use metamer::core::spectra::WavelengthGrid;

fn setup() -> metamer::core::solve::reconstruct::Setup {
    Settings::default().prepare().unwrap()
}

fn prepare_err(settings: Settings) -> String {
    settings.prepare().unwrap_err().to_string()
}

#[test]
fn nan_and_inf_targets() {
    let s = setup();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = reconstruct(&Target(vec![0.1, bad, 0.2]), &s).unwrap_err();
        assert!(
            matches!(e, Error::NonFiniteTarget { channel: 1, .. }),
            "{e}"
        );
    }
}

#[test]
fn wrong_number_of_target_components() {
    let e = reconstruct(&Target(vec![0.1, 0.2]), &setup()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Mismatch {
                expected: 3,
                found: 2,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn tolerances_must_be_positive_and_finite() {
    for (eps, rel) in [
        (Some(0.0), None),
        (Some(-1e-3), None),
        (None, Some(0.0)),
        (None, Some(f64::NAN)),
    ] {
        let e = prepare_err(Settings {
            eps,
            rel_eps: rel,
            ..Settings::default()
        });
        assert!(e.contains("must be a finite number > 0"), "{e}");
    }
    let e = prepare_err(Settings {
        eps: None,
        rel_eps: None,
        ..Settings::default()
    });
    assert!(e.contains("tolerance"), "{e}");
}

#[test]
fn zero_step_cap() {
    let e = prepare_err(Settings {
        max_steps: 0,
        ..Settings::default()
    });
    assert!(e.contains("max-steps"), "{e}");
}

#[test]
fn a_zero_basis_names_its_channel() {
    // A Gaussian centred far outside the grid is 0 at every sample.
    let e = prepare_err(Settings {
        basis: "gaussian:600/30,5000/10,450/30".into(),
        ..Settings::default()
    });
    assert!(e.contains("basis function 1") && e.contains("zero"), "{e}");
}

#[test]
fn an_orthogonal_basis_names_its_channel() {
    // x̄ is (numerically) zero beyond 720 nm... but not exactly; the camera's blue is exactly zero
    // outside 400–680 nm, so a bump at 760 nm is orthogonal to it.
    let e = prepare_err(Settings {
        response: "sigma-sd-merrill".into(),
        basis: "gaussian:600/30,540/30,770/2".into(),
        ..Settings::default()
    });
    assert!(
        e.contains("basis function 2") && e.contains("orthogonal"),
        "{e}"
    );
}

#[test]
fn collinear_basis_functions_are_named() {
    let e = prepare_err(Settings {
        basis: "gaussian:600/30,550/30,550/30".into(),
        ..Settings::default()
    });
    assert!(
        e.contains("basis functions 1") && e.contains("and 2") && e.contains("collinear"),
        "{e}"
    );
}

#[test]
fn curves_of_different_lengths() {
    let grid = WavelengthGrid::default();
    let good = Curves {
        name: "r".into(),
        grid,
        labels: vec!["a".into(), "b".into(), "c".into()],
        values: vec![
            vec![1.0; 81],
            vec![0.5; 81],
            (0..81).map(f64::from).collect(),
        ],
        resampled: false,
    };
    let mut short = good.clone();
    short.values[2].truncate(80);
    let e = System::new(&good, &short, Chain::none()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Mismatch {
                expected: 81,
                found: 80,
                ..
            }
        ),
        "{e}"
    );
    let mut two = good.clone();
    two.values.pop();
    two.labels.pop();
    let e = System::new(&good, &two, Chain::none()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Mismatch {
                expected: 3,
                found: 2,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn a_basis_file_with_the_wrong_channel_count() {
    let dir = std::env::temp_dir().join(format!("metamer-basis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("two.csv");
    std::fs::write(&path, "nm,a,b\n380,1,0\n780,0,1\n").unwrap();
    let e = prepare_err(Settings {
        basis: path.display().to_string(),
        ..Settings::default()
    });
    assert!(e.contains("expected 3, found 2"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unknown_names_list_the_valid_ones() {
    let cases = [
        (
            Settings {
                response: "cie2006".into(),
                ..Settings::default()
            },
            "cie1931-xyz",
        ),
        (
            Settings {
                basis: "wavelets".into(),
                ..Settings::default()
            },
            "glassner",
        ),
        (
            Settings {
                mode: "transmission".into(),
                ..Settings::default()
            },
            "reflectance:ILLUMINANT",
        ),
        (
            Settings {
                mode: "reflectance:f12".into(),
                ..Settings::default()
            },
            "d65, a, e",
        ),
        (
            Settings {
                constraints: vec!["clip".into()],
                ..Settings::default()
            },
            "box:LO,HI",
        ),
        (
            Settings {
                solver: "simplex".into(),
                ..Settings::default()
            },
            "cycle",
        ),
        (
            Settings {
                order: "random".into(),
                ..Settings::default()
            },
            "largest-residual",
        ),
    ];
    for (settings, valid) in cases {
        let e = prepare_err(settings);
        assert!(e.contains("valid") && e.contains(valid), "{e}");
    }
}

#[test]
fn a_bad_response_file_is_reported_with_its_line() {
    let dir = std::env::temp_dir().join(format!("metamer-resp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cam.csv");
    std::fs::write(&path, "nm,r,g,b\n400,1,0,0\n500,0,x,0\n600,0,0,1\n").unwrap();
    let e = prepare_err(Settings {
        response: path.display().to_string(),
        ..Settings::default()
    });
    assert!(
        e.contains("cam.csv: line 3") && e.contains("`x` is not a number"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
