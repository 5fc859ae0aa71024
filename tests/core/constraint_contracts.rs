//! Each constraint does exactly what its spelling promises, on inputs worked out by hand.
//!
//! `constraints.rs` checks that a chain's output satisfies its links. That alone lets a wrong
//! operator through (a box that sets every sample to LO satisfies the box), so here every set
//! is checked as the map it is: what it leaves alone, where it puts what it moves, how far its
//! violation says a spectrum is outside, and how it scales.

use metamer::core::solve::constraint::{
    parse_constraint, Band, BoxBound, Constraint, LinearRegion, NonNegative, SlopeLimit, Smooth,
};
use metamer::core::solve::Chain;
use metamer::core::spectra::WavelengthGrid;

fn grid() -> WavelengthGrid {
    WavelengthGrid::default()
}

/// `c` applied to a copy of `values`.
fn applied(c: &dyn Constraint, values: &[f64], grid: &WavelengthGrid) -> Vec<f64> {
    let mut out = values.to_vec();
    c.apply(&mut out, grid);
    out
}

#[test]
fn the_box_moves_only_what_is_outside_and_to_the_nearest_bound() {
    let g = WavelengthGrid::new(400.0, 10.0, 6).unwrap();
    let b = BoxBound::new(-0.25, 0.75).unwrap();
    let input = [-1.0, -0.25, 0.1, 0.75, 2.0, 0.5];
    assert_eq!(
        applied(&b, &input, &g),
        [-0.25, -0.25, 0.1, 0.75, 0.75, 0.5]
    );
    // The violation is the largest distance outside: 2.0 − 0.75 above beats −0.25 − (−1.0) below.
    assert_eq!(b.violation(&input, &g), 1.25);
    assert_eq!(b.violation(&[-1.0, 0.0], &g), 0.75);
    assert_eq!(b.violation(&[-0.25, 0.75, 0.0], &g), 0.0);
    assert_eq!(b.bounds(), Some((-0.25, 0.75)));
    assert_eq!((b.lo(), b.hi()), (-0.25, 0.75));
}

#[test]
fn non_negative_zeroes_negatives_and_keeps_the_rest() {
    let g = WavelengthGrid::new(400.0, 10.0, 5).unwrap();
    let input = [-3.0, 0.0, 2.5, -0.5, 1e-300];
    assert_eq!(
        applied(&NonNegative, &input, &g),
        [0.0, 0.0, 2.5, 0.0, 1e-300]
    );
    assert_eq!(NonNegative.violation(&input, &g), 3.0);
    assert_eq!(NonNegative.violation(&[0.0, 4.0], &g), 0.0);
    assert_eq!(NonNegative.bounds(), Some((0.0, f64::INFINITY)));
}

#[test]
fn a_band_zeroes_outside_its_edges_and_keeps_the_edges_themselves() {
    // Samples at 400, 410, …, 450 nm; the band 410–430 nm includes its edge samples.
    let g = WavelengthGrid::new(400.0, 10.0, 6).unwrap();
    let band = Band::new(410.0, 430.0).unwrap();
    let input = [1.0, 2.0, 3.0, 4.0, -5.0, 6.0];
    assert_eq!(applied(&band, &input, &g), [0.0, 2.0, 3.0, 4.0, 0.0, 0.0]);
    // The violation is the largest |S| outside the band (|−5| at 440 nm), whatever lies inside.
    assert_eq!(band.violation(&input, &g), 6.0);
    assert_eq!(band.violation(&[0.5, 9.0, 9.0, 9.0, -2.0, 0.0], &g), 2.0);
    assert_eq!(band.violation(&[0.0, 9.0, -9.0, 9.0, 0.0, 0.0], &g), 0.0);
    assert_eq!(band.bounds(), None);

    let mut region = LinearRegion::everything(6);
    assert!(band.narrow(&mut region, &g));
    let inf = f64::INFINITY;
    assert_eq!(region.lower, [0.0, -inf, -inf, -inf, 0.0, 0.0]);
    assert_eq!(region.upper, [0.0, inf, inf, inf, 0.0, 0.0]);
    assert_eq!(region.max_step, inf);
}

#[test]
fn the_slope_limit_is_the_mean_of_its_two_clamping_passes() {
    let g = WavelengthGrid::new(400.0, 10.0, 4).unwrap();
    let slope = SlopeLimit::new(0.5).unwrap();
    // A ramp of step 1 under D = 0.5. Forward from the first sample: 0, 0.5, 1, 1.5. Backward from
    // the last: 1.5, 2, 2.5, 3. Their mean: 0.75, 1.25, 1.75, 2.25 (all exact in binary).
    let ramp = [0.0, 1.0, 2.0, 3.0];
    assert_eq!(applied(&slope, &ramp, &g), [0.75, 1.25, 1.75, 2.25]);
    // The violation is the largest |ΔS| − D: 1 − 0.5 on the ramp, 0 within the limit.
    assert_eq!(slope.violation(&ramp, &g), 0.5);
    assert_eq!(slope.violation(&[0.0, 0.5, 0.0, -0.5], &g), 0.0);
    assert_eq!(slope.violation(&[0.0, 0.25, -0.5, -0.5], &g), 0.25);
    // A spectrum within the limit is a fixed point; a single sample has no neighbour to limit.
    let within = [0.2, 0.6, 0.3, 0.1];
    assert_eq!(applied(&slope, &within, &g), within);
    assert_eq!(applied(&slope, &[7.0], &g), [7.0]);
    // Two samples are the shortest spectrum with a step: F = (0, 0.5), B = (0.5, 1).
    assert_eq!(applied(&slope, &[0.0, 1.0], &g), [0.25, 0.75]);
    assert_eq!(slope.bounds(), None);
}

#[test]
fn the_slope_limit_treats_both_ends_alike_and_stays_in_range() {
    let g = grid();
    let slope = SlopeLimit::new(0.03).unwrap();
    // A spectrum with a step near each end and noise between (deterministic, not symmetric).
    let s: Vec<f64> = (0..81)
        .map(|i| {
            let x = i as f64;
            (x * 0.37).sin() * 0.4 + if i < 10 { 0.9 } else { 0.1 } + 0.001 * x
        })
        .collect();
    let out = applied(&slope, &s, &g);
    let mut reversed: Vec<f64> = s.iter().rev().copied().collect();
    slope.apply(&mut reversed, &g);
    reversed.reverse();
    for (a, b) in out.iter().zip(&reversed) {
        assert!((a - b).abs() <= 1e-15, "{a} vs {b}");
    }
    assert!(slope.violation(&out, &g) <= 1e-15);
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    assert!(out.iter().all(|&v| (lo..=hi).contains(&v)));

    let mut region = LinearRegion::everything(81);
    assert!(slope.narrow(&mut region, &g));
    assert_eq!(region.max_step, 0.03);
    assert!(region.lower.iter().all(|&l| l == f64::NEG_INFINITY));
    assert!(region.upper.iter().all(|&u| u == f64::INFINITY));
    // The tighter of two limits wins, in either order.
    SlopeLimit::new(0.5).unwrap().narrow(&mut region, &g);
    assert_eq!(region.max_step, 0.03);
    SlopeLimit::new(0.01).unwrap().narrow(&mut region, &g);
    assert_eq!(region.max_step, 0.01);
}

/// Σ exp(−d²/(2σ²)) over d in `range` (σ in samples): the blur's normaliser.
fn weight_sum(range: std::ops::RangeInclusive<i32>, sigma: f64) -> f64 {
    range
        .map(|d| (-(d as f64).powi(2) / (2.0 * sigma * sigma)).exp())
        .sum()
}

#[test]
fn smoothing_a_spike_gives_the_gaussian_renormalised_over_each_window() {
    // σ = 10 nm on a 5 nm grid is 2 samples, so the kernel reaches ⌈3·2⌉ = 6 samples either side.
    let g = grid();
    let blur = Smooth::new(10.0).unwrap();
    let mut spike = vec![0.0; 81];
    spike[40] = 1.0;
    let out = applied(&blur, &spike, &g);
    let full = weight_sum(-6..=6, 2.0);
    for (j, &v) in out.iter().enumerate() {
        let d = j as f64 - 40.0;
        let want = if d.abs() <= 6.0 {
            (-d * d / 8.0).exp() / full
        } else {
            0.0
        };
        assert!((v - want).abs() <= 1e-15, "sample {j}: {v} vs {want}");
    }

    // At the first sample the window is cut to 0..=6, and the weights are renormalised over it.
    let mut edge = vec![0.0; 81];
    edge[0] = 1.0;
    let out = applied(&blur, &edge, &g);
    assert!((out[0] - 1.0 / weight_sum(0..=6, 2.0)).abs() <= 1e-15);
    // Sample 3 sees samples 0..=9: its normaliser runs from d = −3 to 6.
    assert!((out[3] - (-9.0f64 / 8.0).exp() / weight_sum(-3..=6, 2.0)).abs() <= 1e-15);
    assert_eq!(out[7], 0.0);
    // The same at the last sample, mirrored.
    let mut end = vec![0.0; 81];
    end[80] = 1.0;
    let out = applied(&blur, &end, &g);
    assert!((out[80] - 1.0 / weight_sum(0..=6, 2.0)).abs() <= 1e-15);
    assert!((out[77] - (-9.0f64 / 8.0).exp() / weight_sum(-3..=6, 2.0)).abs() <= 1e-15);

    // An operator, not a set: no violation, no bounds, no linear region.
    assert_eq!(blur.violation(&spike, &g), 0.0);
    assert_eq!(blur.bounds(), None);
    assert!(!blur.narrow(&mut LinearRegion::everything(81), &g));
}

#[test]
fn a_blur_wider_than_the_spectrum_averages_it_with_gaussian_weights() {
    // Three samples 100 nm apart under σ = 1000 nm: the kernel is cut to the spectrum, and each
    // output is the weighted mean of all three inputs.
    let g = WavelengthGrid::new(400.0, 100.0, 3).unwrap();
    let blur = Smooth::new(1000.0).unwrap();
    let out = applied(&blur, &[0.0, 0.0, 3.0], &g);
    let w = |d: f64| (-d * d / (2.0 * 100.0)).exp();
    let want = [
        3.0 * w(2.0) / (w(0.0) + w(1.0) + w(2.0)),
        3.0 * w(1.0) / (w(1.0) + w(0.0) + w(1.0)),
        3.0 * w(0.0) / (w(2.0) + w(1.0) + w(0.0)),
    ];
    for (v, w) in out.iter().zip(want) {
        assert!((v - w).abs() <= 1e-15, "{out:?} vs {want:?}");
    }
}

#[test]
fn a_scaled_constraint_allows_factor_times_what_the_original_allows() {
    let g = WavelengthGrid::new(400.0, 10.0, 5).unwrap();
    let factor = 4.0;
    let s = [-0.5, 0.2, 1.4, 0.1, 0.9];
    let scaled_s: Vec<f64> = s.iter().map(|v| v * factor).collect();
    for spec in [
        "box:0.1,0.8",
        "slope:0.3",
        "nonneg",
        "band:410,430",
        "smooth:15",
    ] {
        let c = parse_constraint(spec).unwrap().unwrap();
        let k = c.scaled(factor);
        // Applying the scaled constraint to factor·S gives factor·(the original applied to S)
        // (exact here: the factor is a power of two), and its violation scales with it.
        let want: Vec<f64> = applied(c.as_ref(), &s, &g)
            .iter()
            .map(|v| v * factor)
            .collect();
        assert_eq!(applied(k.as_ref(), &scaled_s, &g), want, "{spec}");
        assert_eq!(
            k.violation(&scaled_s, &g),
            factor * c.violation(&s, &g),
            "{spec}"
        );
    }
    let b = BoxBound::new(0.1, 0.8).unwrap().scaled(factor);
    assert_eq!(b.bounds(), Some((0.4, 3.2)));
    assert_eq!(b.spec(), "box:0.4,3.2");
    assert_eq!(
        SlopeLimit::new(0.3).unwrap().scaled(0.5).spec(),
        "slope:0.15"
    );
    assert_eq!(
        Smooth::new(15.0).unwrap().scaled(factor).spec(),
        "smooth:15"
    );
    assert_eq!(
        Band::new(410.0, 430.0).unwrap().scaled(factor).spec(),
        "band:410,430"
    );
    assert_eq!(
        NonNegative.scaled(factor).bounds(),
        Some((0.0, f64::INFINITY))
    );
}

#[test]
fn a_chain_of_bounds_is_their_intersection() {
    let inf = f64::INFINITY;
    let bounds = |specs: &[&str]| Chain::parse(specs).unwrap().bounds();
    assert_eq!(bounds(&[]), Some((-inf, inf)));
    assert_eq!(bounds(&["none"]), Some((-inf, inf)));
    assert_eq!(bounds(&["nonneg"]), Some((0.0, inf)));
    assert_eq!(bounds(&["box:-0.5,0.6", "nonneg"]), Some((0.0, 0.6)));
    assert_eq!(bounds(&["box:0.2,0.9", "box:-1,0.5"]), Some((0.2, 0.5)));
    // Boxes that only touch meet in one value; boxes that do not touch have no bounds.
    assert_eq!(bounds(&["box:0,0.5", "box:0.5,1"]), Some((0.5, 0.5)));
    assert_eq!(bounds(&["box:0,0.4", "box:0.5,1"]), None);
    // Any link that is not a plain bound makes the chain something else.
    assert_eq!(bounds(&["nonneg", "slope:0.1"]), None);
    assert_eq!(bounds(&["band:400,700", "box:0,1"]), None);
}

#[test]
fn a_chain_knows_its_links_and_writes_its_set_as_inequalities() {
    let g = WavelengthGrid::new(400.0, 10.0, 5).unwrap();
    let empty = Chain::parse(&["none"]).unwrap();
    assert!(empty.is_empty());
    assert_eq!(empty.specs(), ["none"]);
    assert_eq!(
        empty.linear_region(&g).unwrap(),
        LinearRegion::everything(5)
    );
    let mut s = vec![-1.0, 2.0, 3.0, -4.0, 5.0];
    empty.apply(&mut s, &g);
    assert_eq!(s, [-1.0, 2.0, 3.0, -4.0, 5.0]);

    let chain = Chain::parse(&["band:410,430", " box:0, 1 ", "slope:0.25", "box:-1,0.75"]).unwrap();
    assert!(!chain.is_empty());
    assert_eq!(
        chain.specs(),
        ["band:410,430", "box:0,1", "slope:0.25", "box:-1,0.75"]
    );
    let region = chain.linear_region(&g).unwrap();
    assert_eq!(region.lower, [0.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(region.upper, [0.0, 0.75, 0.75, 0.75, 0.0]);
    assert_eq!(region.max_step, 0.25);
    assert_eq!(region.empty_at(), None);
    // The violation of a chain is that of its worst link.
    assert_eq!(chain.violation(&[0.0, 0.25, 0.5, 0.25, 0.0], &g), 0.0);
    // Band 0, box:0,1 0.5, slope 1 − 0.25, box:−1,0.75 1.5 − 0.75: the slope and the last box.
    assert_eq!(chain.violation(&[0.0, 0.5, 1.5, 0.5, 0.0], &g), 0.75);
    // Only the band is broken (0.1 at 400 nm).
    assert_eq!(chain.violation(&[0.1, 0.25, 0.5, 0.25, 0.0], &g), 0.1);

    // An operator has no set: the region names it.
    let blurred = Chain::parse(&["nonneg", "smooth:5", "box:0,1"]).unwrap();
    assert_eq!(blurred.linear_region(&g).unwrap_err(), "smooth:5");
}

#[test]
fn an_empty_region_names_its_first_empty_sample() {
    let g = WavelengthGrid::new(400.0, 10.0, 5).unwrap();
    let mut region = LinearRegion::everything(5);
    region.bound(0.5, 1.0, &g, |nm| nm >= 420.0);
    region.bound(0.0, 0.25, &g, |nm| nm >= 430.0);
    assert_eq!(region.lower[..2], [f64::NEG_INFINITY, f64::NEG_INFINITY]);
    assert_eq!(region.lower[2..], [0.5, 0.5, 0.5]);
    assert_eq!(region.upper[2..], [1.0, 0.25, 0.25]);
    assert_eq!(region.empty_at(), Some(3));
    // A point (lᵢ = uᵢ) is not empty.
    let mut point = LinearRegion::everything(2);
    point.bound(0.5, 0.5, &g, |_| true);
    assert_eq!(point.empty_at(), None);
}

/// The chain's passes written out: every link in order, repeated until all hold to
/// `Chain::TOLERANCE`·(1 + max |S|) or `Chain::MAX_PASSES` passes are made; returns the passes made.
fn passes_by_hand(chain: &Chain, values: &mut [f64], grid: &WavelengthGrid) -> usize {
    for pass in 1..=Chain::MAX_PASSES {
        for link in chain.links() {
            link.apply(values, grid);
        }
        let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if chain.violation(values, grid) <= Chain::TOLERANCE * (1.0 + scale) {
            return pass;
        }
    }
    Chain::MAX_PASSES
}

#[test]
fn a_chain_repeats_its_passes_until_every_link_holds_and_no_further() {
    let g = grid();
    // A band's zeros break the slope limit at its edges, so the pair needs many passes; the
    // disjoint boxes can never both hold, so that chain makes all of its passes. The tolerance is
    // relative to 1 + max |S|, so one spectrum is of order 1 and one of order 100.
    let unit: Vec<f64> = (0..81)
        .map(|i| 0.5 + 0.45 * ((i * 37 % 81) as f64 / 81.0))
        .collect();
    let large: Vec<f64> = unit.iter().map(|v| 100.0 * v).collect();
    for (specs, s, many) in [
        (vec!["slope:0.02", "band:420,680"], &unit, false),
        (vec!["band:450,600", "slope:0.01", "nonneg"], &unit, false),
        (vec!["slope:2", "band:420,680"], &large, false),
        (vec!["box:0,0.4", "box:0.5,1"], &unit, true),
    ] {
        let chain = Chain::parse(&specs).unwrap();
        let mut by_chain = s.clone();
        chain.apply(&mut by_chain, &g);
        let mut by_hand = s.clone();
        let passes = passes_by_hand(&chain, &mut by_hand, &g);
        assert_eq!(by_chain, by_hand, "{specs:?}");
        assert!(
            passes > 1,
            "{specs:?}: one pass was enough, so nothing is tested"
        );
        assert_eq!(
            passes == Chain::MAX_PASSES,
            many,
            "{specs:?}: {passes} passes"
        );
        // One pass fewer leaves the chain unsatisfied (the stopping rule is not merely loose).
        if !many {
            let mut short = s.clone();
            for _ in 0..passes - 1 {
                for link in chain.links() {
                    link.apply(&mut short, &g);
                }
            }
            assert_ne!(short, by_chain, "{specs:?}");
        }
    }
}
