//! Unit tests of bounded least squares: small cases worked by hand, the ratio test, and the
//! invariants of the path on random problems. The optimality conditions, checked from outside,
//! are in tests/core/exact_contracts.rs.

use super::*;

#[test]
fn an_interior_target_is_reached_exactly() {
    let a = vec![vec![1.0, 0.0, 1.0], vec![0.0, 1.0, 1.0]];
    let r = bvls(&a, &[0.5, 0.25], 0.0, f64::INFINITY);
    assert!(r.optimal && r.distance < 1e-12, "{r:?}");
    assert!(r.x.iter().all(|&v| v >= 0.0));
}

#[test]
fn outside_the_cone_the_nearest_point_is_on_its_edge() {
    // Columns (1, 0) and (1, 1): the cone is 0 ≤ y ≤ x. The target (0, 1) projects onto the
    // ray through (1, 1) at (0.5, 0.5), at distance √0.5.
    let a = vec![vec![1.0, 1.0], vec![0.0, 1.0]];
    let r = bvls(&a, &[0.0, 1.0], 0.0, f64::INFINITY);
    assert!(r.optimal);
    assert!(
        (r.nearest[0] - 0.5).abs() < 1e-12 && (r.nearest[1] - 0.5).abs() < 1e-12,
        "{r:?}"
    );
    assert!((r.distance - 0.5f64.sqrt()).abs() < 1e-12);
    let bound = distance_lower_bound(&a, &[0.0, 1.0], &r.nearest, 0.0, f64::INFINITY);
    assert!((bound - 0.5f64.sqrt()).abs() < 1e-12, "{bound}");
    // A point that is not the nearest proves nothing about an interior target.
    assert_eq!(
        distance_lower_bound(&a, &[1.0, 0.5], &[0.0, 0.0], 0.0, f64::INFINITY),
        0.0
    );
}

/// The ratio test on steps worked by hand (x, z, the box): the smallest ratio wins, on either
/// side; the first of equal ones; nothing limits a step that stays inside; a variable already
/// at its bound blocks at 0; an x an ulp outside does not give a negative step.
#[test]
fn the_step_stops_at_the_first_bound_it_meets() {
    let v = |s: &[f64]| DVector::from_column_slice(s);
    let (lo, hi) = ([0.0; 4], [1.0; 4]);
    let free = [0, 1, 2, 3];
    // Inside: the full step.
    let x = v(&[0.5, 0.5, 0.5, 0.5]);
    assert_eq!(
        longest_step(&free, &x, &v(&[0.2, 0.9, 0.5, 0.1]), &lo, &hi),
        (1.0, None)
    );
    // Variable 1 reaches 0 at α = 0.5/2.5 = 0.2; variable 2 reaches 1 at α = 0.5/1.5 = 1/3.
    let (a, b) = longest_step(&free, &x, &v(&[0.2, -2.0, 2.0, 0.5]), &lo, &hi);
    assert_eq!((a, b), (0.2, Some((1, Bound::Lower))));
    // Now the upper one is nearer: (1 − 0.5)/(3 − 0.5) = 0.2, before variable 1 at 0.5/1.5.
    let (a, b) = longest_step(&free, &x, &v(&[0.2, -1.0, 3.0, 0.5]), &lo, &hi);
    assert_eq!((a, b), (0.5 / 2.5, Some((2, Bound::Upper))));
    // Equal ratios: the first free variable in order is the blocking one.
    let (a, b) = longest_step(&[3, 2], &x, &v(&[-0.5, 1.5]), &lo, &hi);
    assert_eq!((a, b), (0.5, Some((3, Bound::Lower))));
    // z on the bound: a limit at α = 1 (the variable is then fixed there).
    let (a, b) = longest_step(&free, &x, &v(&[0.5, 0.5, 1.0, 0.5]), &lo, &hi);
    assert_eq!((a, b), (1.0, Some((2, Bound::Upper))));
    // Already at the bound and pushed out: no step at all.
    let at = v(&[0.0, 0.5, 0.5, 0.5]);
    assert_eq!(
        longest_step(&free, &at, &v(&[-1.0, 0.5, 0.5, 0.5]), &lo, &hi),
        (0.0, Some((0, Bound::Lower)))
    );
    // An ulp outside (rounding): clipped to no step, not a negative one.
    let out = v(&[-1e-17, 0.5, 0.5, 1.0 + 2e-16]);
    assert_eq!(
        longest_step(&free, &out, &v(&[-1.0, 0.5, 0.5, 0.5]), &lo, &hi).0,
        0.0
    );
    assert_eq!(
        longest_step(&[3], &out, &v(&[2.0]), &lo, &hi),
        (0.0, Some((3, Bound::Upper)))
    );
    // Other boxes per variable: [−1, 3] and [2, 5].
    let (lo2, hi2) = ([-1.0, 2.0], [3.0, 5.0]);
    let x2 = v(&[1.0, 4.0]);
    let (a, b) = longest_step(&[0, 1], &x2, &v(&[-3.0, 4.5]), &lo2, &hi2);
    assert_eq!((a, b), (0.5, Some((0, Bound::Lower))));
    let (a, b) = longest_step(&[0, 1], &x2, &v(&[2.0, 7.0]), &lo2, &hi2);
    assert_eq!((a, b), (1.0 / 3.0, Some((1, Bound::Upper))));
}

/// Runs the method on one problem, holding it to its invariants after every inner step: x lies
/// in the box, ½‖A·x − b‖² has not risen (each step moves toward the least-squares point of
/// the free variables, along which the objective falls), and every free variable lies strictly
/// inside its box (the step fixes any variable it leaves on a bound). Returns the inner steps.
fn checked_path(name: &str, a: &[Vec<f64>], b: &[f64], lo: &[f64], hi: &[f64]) -> usize {
    let l = lo.len();
    let objective = |x: &DVector<f64>| {
        a.iter()
            .zip(b)
            .map(|(row, b)| (row.iter().zip(x.iter()).map(|(a, x)| a * x).sum::<f64>() - b).powi(2))
            .sum::<f64>()
            / 2.0
    };
    let mut last = objective(&DVector::from_fn(l, |i, _| start_value(lo[i], hi[i])));
    let slack = 1e-12 * (1.0 + b.iter().map(|v| v * v).sum::<f64>());
    let mut steps = 0;
    let r = bvls_bounds(a, b, lo, hi, &mut |x, state| {
        steps += 1;
        for i in 0..l {
            let (x, lo, hi) = (x[i], lo[i], hi[i]);
            assert!(
                lo <= x && x <= hi,
                "{name}: x[{i}] = {x} outside [{lo}, {hi}]"
            );
            if state[i] == Bound::Free {
                assert!(
                    lo < x && x < hi,
                    "{name}: free x[{i}] = {x} on a bound of [{lo}, {hi}]"
                );
            }
        }
        let f = objective(x);
        assert!(
            f <= last + slack,
            "{name}: the objective rose from {last} to {f}"
        );
        last = f;
    });
    assert!(r.optimal, "{name}: {r:?}");
    steps
}

/// [`checked_path`] on random problems of mixed sign under every kind of box, some with twin
/// columns sharing a box.
#[test]
fn every_step_stays_in_the_box_and_never_rises() {
    let mut seed = 0x5eed_u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let inf = f64::INFINITY;
    let mut steps = 0;
    for k in 0..240 {
        let (n, l) = (1 + k % 3, 3 + k % 10);
        let mut a: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..l).map(|_| uniform(-1.0, 1.0)).collect())
            .collect();
        let b: Vec<f64> = (0..n).map(|_| uniform(-3.0, 3.0)).collect();
        let (mut lo, mut hi): (Vec<f64>, Vec<f64>) = (0..l)
            .map(|i| match (k + i) % 5 {
                0 => (0.0, inf),
                1 => (0.0, 1.0),
                2 => (-0.5, uniform(0.0, 0.5)),
                3 => (-inf, 0.2),
                _ => (-inf, inf),
            })
            .unzip();
        if k % 4 == 0 {
            for row in &mut a {
                row[1] = row[0];
            }
            (lo[1], hi[1]) = (lo[0], hi[0]);
        }
        steps += checked_path(&format!("random {k}"), &a, &b, &lo, &hi);
    }
    assert!(steps > 500, "{steps} inner steps observed");
}

/// A step on which two variables reach their bound together, worked by hand. Columns
/// e₀, e₁ and s·(1, 1, 1) with s = 1/8, b = (1, 1, 3), S ≥ 0: x₀ and x₁ are freed first
/// (w = (1, 1, 5/8)) and reach (1, 1); then x₂ (w₂ = 3/8) makes the free solution
/// (−2, −2, 24), and from (1, 1, 0) both x₀ and x₁ reach 0 at α = 1/3. The first blocks; the
/// second must be fixed too, though no ratio named it. The same problem moved to the box
/// [½, ∞) (b + A·½) checks that "at a bound" is measured from that bound, not from 0; mirrored,
/// the pair reaches an upper bound.
#[test]
fn two_variables_reaching_a_bound_together_are_both_fixed() {
    let s = 0.125;
    let a = vec![vec![1.0, 0.0, s], vec![0.0, 1.0, s], vec![0.0, 0.0, s]];
    let b = [1.0, 1.0, 3.0];
    let inf = f64::INFINITY;
    checked_path("tie at 0", &a, &b, &[0.0; 3], &[inf; 3]);
    let shifted: Vec<f64> = b
        .iter()
        .zip(&a)
        .map(|(b, row)| b + 0.5 * row.iter().sum::<f64>())
        .collect();
    checked_path("tie at ½", &a, &shifted, &[0.5; 3], &[inf; 3]);
    // Far from 0 the rounding of "at the bound" grows with the bound (4ε·max(|bound|, |x|, 1)),
    // on other slopes and targets of the same shape too (whose steps do not land exactly).
    for (shift, s, b2) in [
        (8.0, s, 3.0),
        (1000.0, s, 3.0),
        (1000.0, 0.1, 2.9),
        (8.0, 0.3, 3.3),
    ] {
        let a = vec![vec![1.0, 0.0, s], vec![0.0, 1.0, s], vec![0.0, 0.0, s]];
        let far: Vec<f64> = [1.0, 1.0, b2]
            .iter()
            .zip(&a)
            .map(|(b, row)| b + shift * row.iter().sum::<f64>())
            .collect();
        checked_path(
            &format!("tie at {shift}, s = {s}"),
            &a,
            &far,
            &[shift; 3],
            &[inf; 3],
        );
    }
    // The mirror image: y = −x in (−∞, 0] with −A, so the two reach their upper bound together.
    let neg: Vec<Vec<f64>> = a
        .iter()
        .map(|row| row.iter().map(|v| -v).collect())
        .collect();
    checked_path("tie at 0 from below", &neg, &b, &[-inf; 3], &[0.0; 3]);
    let r = bvls(&a, &b, 0.0, inf);
    assert!(r.optimal);
    // The optimum: x₀ = x₁ = 0 and s·x₂ = 5/3 (the minimum of 2(1 − s·x₂)² + (3 − s·x₂)²).
    assert!((r.x[2] - 40.0 / 3.0).abs() < 1e-12, "{r:?}");
    assert_eq!((r.x[0], r.x[1]), (0.0, 0.0));
}

#[test]
fn an_upper_bound_caps_the_colour() {
    // One channel summing two samples in [0, 1]: at most 2 is reachable.
    let a = vec![vec![1.0, 1.0]];
    let r = bvls(&a, &[3.0], 0.0, 1.0);
    assert!(r.optimal);
    assert_eq!(r.x, vec![1.0, 1.0]);
    assert!((r.distance - 1.0).abs() < 1e-12);
}

/// Each arm of the KKT test at its boundary: at a lower bound w must not exceed tol, at an upper
/// bound not fall below −tol, and an unbounded variable (held at 0) violates on either side; a
/// free variable never does. The violation is the distance past 0, in the direction that would
/// improve the fit.
#[test]
fn each_bound_violates_on_its_own_side() {
    let tol = 0.25;
    for (state, unbounded, w, want) in [
        (Bound::Lower, false, 0.5, Some(0.5)),
        (Bound::Lower, false, 0.25, None),
        (Bound::Lower, false, -3.0, None),
        (Bound::Upper, false, -0.5, Some(0.5)),
        (Bound::Upper, false, -0.25, None),
        (Bound::Upper, false, 3.0, None),
        (Bound::Lower, true, -0.5, Some(0.5)),
        (Bound::Lower, true, 0.5, Some(0.5)),
        (Bound::Lower, true, -0.25, None),
        (Bound::Lower, true, 0.25, None),
        (Bound::Free, false, 9.0, None),
        (Bound::Free, true, -9.0, None),
    ] {
        assert_eq!(
            violation(state, unbounded, w, tol),
            want,
            "{state:?}, unbounded {unbounded}, w = {w}"
        );
    }
}

/// The next variable to free is the most violating one (an upper-bound violation counts by its
/// size, like a lower one), never the one just sent back; of equals the last; none when nothing
/// else violates.
#[test]
fn the_most_violating_variable_is_freed_next() {
    let v = [None, Some(0.5), Some(2.0), None, Some(1.0)];
    let at = |i: usize| v[i];
    assert_eq!(most_violating(5, at, None), Some(2));
    assert_eq!(most_violating(5, at, Some(2)), Some(4));
    assert_eq!(most_violating(2, at, None), Some(1));
    assert_eq!(most_violating(5, |_| None, None), None);
    assert_eq!(
        most_violating(3, |i| [None, None, Some(1.0)][i], Some(2)),
        None
    );
    assert_eq!(most_violating(3, |_| Some(1.0), None), Some(2));
    // Through `violation`: an upper-bound variable with w = −3 outranks a lower one with w = 2.
    let w = [2.0, -3.0, 1.0];
    let states = [Bound::Lower, Bound::Upper, Bound::Lower];
    let pick = most_violating(3, |i| violation(states[i], false, w[i], 1e-9), None);
    assert_eq!(pick, Some(1));
}

#[test]
fn a_value_on_a_bound_is_not_inside() {
    assert!(strictly_inside(0.5, 0.0, 1.0));
    assert!(!strictly_inside(0.0, 0.0, 1.0));
    assert!(!strictly_inside(1.0, 0.0, 1.0));
    assert!(!strictly_inside(-0.1, 0.0, 1.0));
    assert!(!strictly_inside(1.1, 0.0, 1.0));
    assert!(strictly_inside(-1e300, f64::NEG_INFINITY, f64::INFINITY));
}
