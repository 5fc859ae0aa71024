//! One colour, one verdict (issue 36, item 7): where the envelope's linear programmes prove a
//! colour unreachable under box + slope, `reconstruct` says `infeasible` too, with the proven
//! distance (it said `stalled`), and where `reconstruct` says so the envelope agrees.

use metamer::core::metamers::envelope::{envelope, EnvelopeStatus};
use metamer::core::solve::{reconstruct, Finish, Settings, Status};
use metamer::core::spectra::LinearSrgb;
use rand::{Rng, SeedableRng};

#[test]
fn the_envelope_and_reconstruct_give_one_verdict_under_box_and_slope() {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into(), "slope:0.05".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(36);
    let (mut infeasible, mut count) = (0, 0);
    for _ in 0..40 {
        // Saturated and ordinary pixels alike: one channel high, the others anywhere.
        let mut rgb = [
            rng.random::<f64>() * 0.1,
            rng.random::<f64>() * 0.1,
            rng.random::<f64>() * 0.3,
        ];
        rgb[rng.random_range(0..3)] = 0.6 + 0.35 * rng.random::<f64>();
        let t = setup.space.target_from_linear_srgb(LinearSrgb(rgb));
        let s = reconstruct(&t, &setup).unwrap();
        let e = envelope(&setup.system, &t, None).unwrap();
        count += 1;
        let proven = e.status == EnvelopeStatus::Infeasible;
        assert_eq!(
            s.status == Status::Infeasible,
            proven,
            "{rgb:?}: reconstruct {:?}, envelope {:?}",
            s.status,
            e.status
        );
        if proven {
            infeasible += 1;
            let r = s.reachability.as_ref().expect("decided by the programme");
            assert!(r.distance_lower_bound > s.threshold && r.distance_lower_bound <= s.residual);
            assert_eq!(
                s.finish,
                Finish::Solver,
                "the spectrum stays the cycle's own"
            );
            let notes = metamer::core::solve::record::solution_notes(&s);
            assert!(
                notes.iter().any(|n| n.contains("proven at least")),
                "{notes:?}"
            );
        }
    }
    assert!(
        infeasible >= 5 && infeasible < count,
        "{infeasible} of {count} infeasible"
    );
}
