//! What a new user meets on the first day: extreme and mistyped inputs end with an honest answer
//! or one clear line, never a `null` where a number belongs.

use super::common::*;
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let o = metamer(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

#[test]
fn a_huge_target_prints_a_finite_residual_and_an_honest_status() {
    for extra in [
        &[][..],
        &["--mode", "reflectance:d65", "--constraint", "box:0,1"][..],
    ] {
        let mut args = vec!["reconstruct", "--rgb", "1e200,1e200,1e200"];
        args.extend_from_slice(extra);
        let v = json(&args);
        let residual = v["residual"].as_f64().expect("a number, not null");
        assert!(residual.is_finite());
        assert!(
            v["de2000"].as_f64().is_some(),
            "{extra:?}: de2000 {}",
            v["de2000"]
        );
        let expected = if extra.is_empty() {
            "converged"
        } else {
            "infeasible"
        };
        assert_eq!(v["status"], expected, "{extra:?}");
        // Converged means the printed residual holds the relative tolerance.
        if extra.is_empty() {
            assert!(v["relative_residual"].as_f64().unwrap() <= 1e-6);
            assert!(v["steps"].as_u64().unwrap() > 0);
        }
    }
}
