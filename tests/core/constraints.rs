//! A chain's output satisfies every constraint in it; so does the solver's result.

use metamer::core::solve::Chain;
use metamer::core::solve::Status;
use metamer::core::solve::{reconstruct, Settings};
use metamer::core::spectra::Target;
use metamer::core::spectra::WavelengthGrid;
use proptest::prelude::*;

// Sets that share a point (the zero spectrum), so every chain of them can be satisfied.
const SETS: [&str; 5] = [
    "nonneg",
    "box:0,1",
    "slope:0.02",
    "band:420,680",
    "box:-0.5,0.6",
];

fn chains() -> impl Strategy<Value = Vec<String>> {
    proptest::sample::subsequence(SETS.to_vec(), 1..=4)
        .prop_shuffle()
        .prop_map(|v| v.into_iter().map(String::from).collect())
}

proptest! {
    #[test]
    fn a_chain_satisfies_each_of_its_constraints(
        specs in chains(),
        values in proptest::collection::vec(-2.0f64..3.0, 81),
    ) {
        let grid = WavelengthGrid::default();
        let chain = Chain::parse(&specs).unwrap();
        let mut s = values.clone();
        chain.apply(&mut s, &grid);
        for link in chain.links() {
            prop_assert!(link.violation(&s, &grid) <= 1e-9, "{} broken after {specs:?}", link.spec());
        }
        // Applying it again changes nothing that matters: the result is (nearly) a fixed point.
        let mut again = s.clone();
        chain.apply(&mut again, &grid);
        for link in chain.links() {
            prop_assert!(link.violation(&again, &grid) <= 1e-9);
        }
    }

    #[test]
    fn smoothing_keeps_bounds_and_constants(c in -1.0f64..1.0, sigma in 1.0f64..40.0) {
        let grid = WavelengthGrid::default();
        let chain = Chain::parse(&[format!("smooth:{sigma}")]).unwrap();
        let mut flat = vec![c; 81];
        chain.apply(&mut flat, &grid);
        prop_assert!(flat.iter().all(|v| (v - c).abs() < 1e-12));
    }
}

#[test]
fn solver_results_satisfy_their_chain() {
    for chain in [
        vec!["box:0,1"],
        vec!["nonneg", "slope:0.05"],
        vec!["band:400,700", "box:0,1"],
        vec!["slope:0.03", "band:410,690", "box:0,1"],
    ] {
        let setup = Settings {
            constraints: chain.iter().map(|s| s.to_string()).collect(),
            mode: "reflectance:d65".into(),
            ..Settings::default()
        }
        .prepare()
        .unwrap();
        for t in [[0.2, 0.2, 0.2], [0.4, 0.3, 0.1], [0.1, 0.3, 0.5]] {
            let sol = reconstruct(&Target(t.to_vec()), &setup).unwrap();
            for link in setup.system.constraint.links() {
                assert!(
                    link.violation(&sol.values, setup.system.grid()) <= 1e-9,
                    "{} broken ({chain:?}, {t:?})",
                    link.spec()
                );
            }
            if chain == ["box:0,1"] {
                assert!(sol.values.iter().all(|&v| (0.0..=1.0).contains(&v)));
                assert_eq!(sol.status, Status::Converged, "{t:?}: {sol:?}");
            }
        }
    }
}
