//! What solving many pixels shares (`core::image::pixel`), each against its definition: a
//! rectangle against the set of pixels it names, the status codes against their legend, the
//! counts against the pixels counted one by one.

use metamer::core::image::pixel::{
    status_legend, PixelOutcome, PixelRect, StatusCounts, UniqueColours, STATUS_CODES,
};
use metamer::core::image::{pixel_target, Scene};
use metamer::core::solve::cycle::{Finish, Status};
use metamer::core::solve::{reconstruct, Settings};
use std::collections::BTreeSet;

/// The pixels a rectangle names, written out: columns x .. x + width, rows y .. y + height.
fn pixels(r: &PixelRect) -> BTreeSet<(usize, usize)> {
    (r.x..r.x + r.width)
        .flat_map(|x| (r.y..r.y + r.height).map(move |y| (x, y)))
        .collect()
}

/// Every rectangle inside a 7 × 6 field, empty ones included.
fn rects() -> Vec<PixelRect> {
    let mut all = Vec::new();
    for x in 0..5 {
        for y in 0..4 {
            for width in 0..4 {
                for height in 0..3 {
                    all.push(PixelRect::new(x, y, width, height));
                }
            }
        }
    }
    all
}

/// `contains`, `area`, `contains_rect`, `overlaps` and `clipped` are the set operations on the
/// pixels named, for every pair of small rectangles (so every edge case of `<` against `<=` and of
/// each side is among them).
#[test]
fn a_rectangle_is_the_set_of_its_pixels() {
    let all = rects();
    for a in &all {
        let pa = pixels(a);
        assert_eq!(a.area(), pa.len(), "{a:?}");
        for x in 0..9 {
            for y in 0..8 {
                assert_eq!(a.contains(x, y), pa.contains(&(x, y)), "{a:?} ∋ ({x}, {y})");
            }
        }
        for b in &all {
            let pb = pixels(b);
            assert_eq!(a.overlaps(b), !pa.is_disjoint(&pb), "{a:?} ∩ {b:?}");
            if !pb.is_empty() {
                assert_eq!(a.contains_rect(b), pb.is_subset(&pa), "{b:?} ⊂ {a:?}");
            }
        }
        for (w, h) in [(3usize, 2usize), (4, 4), (9, 8), (0, 5)] {
            let inside: BTreeSet<_> = pa.iter().filter(|(x, y)| *x < w && *y < h).collect();
            match a.clipped(w, h) {
                Some(c) => {
                    assert_eq!(
                        pixels(&c).iter().collect::<BTreeSet<_>>(),
                        inside,
                        "{a:?} in {w}×{h}"
                    );
                    assert!(!inside.is_empty());
                }
                None => assert!(inside.is_empty(), "{a:?} in {w}×{h}: {inside:?}"),
            }
        }
    }
    // A rectangle reaching past usize::MAX is clipped, not wrapped.
    let huge = PixelRect::new(2, 1, usize::MAX, usize::MAX);
    assert_eq!(huge.clipped(5, 4), Some(PixelRect::new(2, 1, 3, 3)));
}

fn outcome(status: Option<Status>, finish: Finish) -> PixelOutcome {
    PixelOutcome {
        status,
        steps: 0,
        relative_residual: 0.0,
        finish,
    }
}

/// Every (status, finish) pair's code is the row of the legend that describes it, and only a
/// converged pixel is not `failed`.
#[test]
fn each_code_is_the_legend_row_for_its_outcome() {
    let statuses = [
        None,
        Some(Status::Converged),
        Some(Status::StepCap),
        Some(Status::Stalled),
        Some(Status::Diverged),
        Some(Status::Infeasible),
    ];
    for (i, (code, _)) in STATUS_CODES.iter().enumerate() {
        assert_eq!(*code as usize, i);
    }
    for status in statuses {
        for finish in [
            Finish::Solver,
            Finish::ExactFallback,
            Finish::NearestReachable,
        ] {
            let o = outcome(status, finish);
            let code = o.code();
            let meaning = STATUS_CODES[code as usize].1;
            let name = status.map_or("invalid", |s| s.name());
            assert!(
                meaning.starts_with(name),
                "{status:?}/{finish:?}: code {code} means {meaning:?}"
            );
            // The finish shows in the code exactly where the legend has a row for it.
            let by_fallback = meaning.contains("exact fallback");
            let nearest = meaning.contains("nearest reachable spectrum is written");
            assert_eq!(
                by_fallback,
                status == Some(Status::Converged) && finish == Finish::ExactFallback,
                "{status:?}/{finish:?}"
            );
            assert_eq!(
                nearest,
                status == Some(Status::Infeasible) && finish == Finish::NearestReachable,
                "{status:?}/{finish:?}"
            );
            if status == Some(Status::Infeasible) && finish != Finish::NearestReachable {
                assert_eq!(code, 7);
            }
            assert_eq!(o.failed(), status != Some(Status::Converged));
        }
    }
    let legend = status_legend();
    assert!(legend.starts_with("0 = invalid: "), "{legend}");
    assert!(
        legend.contains("; 1 = converged; 2 = converged by"),
        "{legend}"
    );
    assert!(legend.ends_with("(fallback off)"), "{legend}");
    assert_eq!(legend.matches("; ").count(), 7, "{legend}");
}

/// Counting pixels one by one: each status in its own field (different numbers of each, so a
/// swapped field shows), the fallbacks beside them, totals, rows, the summary, and `+=`.
#[test]
fn counts_add_up_pixel_by_pixel() {
    let plan = [
        (Some(Status::Converged), Finish::Solver, 5),
        (Some(Status::Converged), Finish::ExactFallback, 2),
        (Some(Status::StepCap), Finish::Solver, 3),
        (Some(Status::Stalled), Finish::Solver, 4),
        (Some(Status::Diverged), Finish::Solver, 1),
        (Some(Status::Infeasible), Finish::NearestReachable, 6),
        (Some(Status::Infeasible), Finish::Solver, 2),
        (None, Finish::Solver, 8),
    ];
    let mut counts = StatusCounts::default();
    for (status, finish, n) in plan {
        for _ in 0..n {
            counts.add(&outcome(status, finish));
        }
    }
    let want = StatusCounts {
        converged: 7,
        step_cap: 3,
        stalled: 4,
        diverged: 1,
        infeasible: 8,
        invalid: 8,
        exact_fallback: 2,
        nearest_reachable: 6,
    };
    assert_eq!(counts, want);
    assert_eq!(counts.total(), 31);
    assert_eq!(counts.not_converged(), 24);
    assert_eq!(
        counts.rows(),
        [
            (Some(Status::Converged), 7),
            (Some(Status::StepCap), 3),
            (Some(Status::Stalled), 4),
            (Some(Status::Diverged), 1),
            (Some(Status::Infeasible), 8),
            (None, 8),
        ]
    );
    assert_eq!(
        counts.summary(),
        "7 converged (2 by exact fallback), 3 step cap, 4 stalled, 1 diverged, \
         8 infeasible (6 nearest reachable written), 8 invalid"
    );
    let plain = StatusCounts {
        converged: 1,
        ..StatusCounts::default()
    };
    assert_eq!(
        plain.summary(),
        "1 converged, 0 step cap, 0 stalled, 0 diverged, 0 infeasible, 0 invalid"
    );
    // `+=` adds field by field (values chosen so that no field's sum equals its product or
    // difference, and each field's sum differs from every other's).
    let other = StatusCounts {
        converged: 3,
        step_cap: 5,
        stalled: 1,
        diverged: 4,
        infeasible: 2,
        invalid: 6,
        exact_fallback: 7,
        nearest_reachable: 9,
    };
    let mut sum = counts;
    sum += other;
    let want = StatusCounts {
        converged: 10,
        step_cap: 8,
        stalled: 5,
        diverged: 5,
        infeasible: 10,
        invalid: 14,
        exact_fallback: 9,
        nearest_reachable: 15,
    };
    assert_eq!(sum, want);
}

/// A solved pixel's outcome carries its solve's status, steps and finish, and ‖t − achieved‖/‖t‖
/// (‖t − achieved‖ itself for black, not 0/0).
#[test]
fn an_outcome_is_its_solve() {
    let setup = Settings {
        mode: "reflectance:d65".into(),
        constraints: vec!["box:0,1".into()],
        ..Settings::default()
    }
    .prepare()
    .unwrap();
    for p in [[0.2f32, 0.4, 0.1], [0.0, 0.0, 0.0], [1.5, 0.0, 0.0]] {
        let s = reconstruct(&pixel_target(&setup.space, p), &setup).unwrap();
        let o = PixelOutcome::of(&s);
        assert_eq!(o.status, Some(s.status));
        assert_eq!(o.steps as usize, s.steps);
        assert_eq!(o.finish, s.finish);
        let norm = s.target.norm();
        let want = if norm > 0.0 {
            s.residual / norm
        } else {
            s.residual
        };
        assert_eq!(o.relative_residual, want as f32, "{p:?}: {s:?}");
        assert!(o.relative_residual.is_finite());
    }
    assert!(PixelOutcome::INVALID.relative_residual.is_nan());
    assert_eq!(PixelOutcome::INVALID.code(), 0);
}

/// Distinct colours in order of first appearance, and each pixel's index into them, on the
/// built-in scene (many pixels, 25 colours) and on a list written out.
#[test]
fn distinct_colours_keep_first_appearance() {
    let u = UniqueColours::of(
        [
            [1.0f32, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.5, 0.5, 0.5],
        ]
        .into_iter(),
    );
    assert_eq!(
        u.colours,
        vec![[1.0, 0.0, 0.0], [0.5, 0.5, 0.5], [0.0, 0.0, 1.0]]
    );
    assert_eq!(u.index, vec![0, 1, 0, 2, 1]);
    let scene = Scene::builtin();
    let px: Vec<[f32; 3]> = (0..scene.image.len())
        .map(|i| scene.image.linear(i))
        .collect();
    let u = UniqueColours::of(px.iter().copied());
    for (i, p) in px.iter().enumerate() {
        assert_eq!(u.colours[u.index[i] as usize], *p);
    }
    let firsts: Vec<usize> = u
        .colours
        .iter()
        .map(|c| px.iter().position(|p| p == c).unwrap())
        .collect();
    assert!(firsts.windows(2).all(|w| w[0] < w[1]), "{firsts:?}");
}
