//! The geometry a mismatch body's refinement needs: its first directions, the span of a set of
//! colours, coordinates in that span, the transitions of a boundary spectrum, and the facets that
//! can share one question.

use crate::core::solve::constraint::LinearRegion;
use nalgebra::{DMatrix, SymmetricEigen};
use std::collections::HashMap;

/// For each unit normal, the index of the first one that agrees with it to about 1e-9 in each
/// component (itself if none does): the coplanar triangles of one face of the hull, whose support
/// programmes would all give the same answer, ask one between them. (Normals that agree but fall
/// on two sides of a rounding step are simply asked twice.)
pub fn shared_normals(normals: &[[f64; 3]]) -> Vec<usize> {
    let mut first: HashMap<[i64; 3], usize> = HashMap::new();
    normals
        .iter()
        .enumerate()
        .map(|(i, n)| {
            *first
                .entry(n.map(|v| (v * 1e9).round() as i64))
                .or_insert(i)
        })
        .collect()
}

/// A bound on h(n) − b for a facet (unit normal n, offset b) from the support point p in a
/// nearby direction m (h(m) = m·p): h(n) = max n·x ≤ max m·x + max (n − m)·x ≤ m·p + ‖n − m‖·R,
/// with R ≥ ‖x‖ over the body (`reach`). For n = m it is n·p − b, exactly the facet's gap.
pub fn gap_bound(n: &[f64; 3], b: f64, m: &[f64; 3], p: &[f64; 3], reach: f64) -> f64 {
    let dot = m.iter().zip(p).map(|(m, p)| m * p).sum::<f64>();
    let apart = n
        .iter()
        .zip(m)
        .map(|(n, m)| (n - m) * (n - m))
        .sum::<f64>()
        .sqrt();
    if apart == 0.0 {
        dot - b
    } else {
        dot + apart * reach - b
    }
}

/// R ≥ ‖x‖ for every colour x of the body, from points that include its supports along ± each
/// axis (the first round's): the farthest corner of their bounding box.
pub fn reach(points: &[[f64; 3]]) -> f64 {
    (0..3)
        .map(|k| {
            points
                .iter()
                .fold(0.0_f64, |a, p| a.max(p[k].abs()))
                .powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

/// The 26 directions of the first round: the cube's 6 faces, 12 edges and 8 corners.
pub fn first_directions() -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    let v = [f64::from(x), f64::from(y), f64::from(z)];
                    let n = v.iter().map(|a| a * a).sum::<f64>().sqrt();
                    out.push(v.map(|a| a / n));
                }
            }
        }
    }
    out
}

/// The points' mean, an orthonormal basis of their span (directions with spread above τ) and one
/// of its orthogonal complement, from the eigenvectors of their scatter matrix.
pub fn spread(points: &[[f64; 3]], tau: f64) -> ([f64; 3], Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let n = points.len() as f64;
    let centre = [0, 1, 2].map(|k| points.iter().map(|p| p[k]).sum::<f64>() / n);
    let scatter = DMatrix::from_fn(3, 3, |a, b| {
        points
            .iter()
            .map(|p| (p[a] - centre[a]) * (p[b] - centre[b]))
            .sum::<f64>()
    });
    let eigen = SymmetricEigen::new(scatter);
    let (mut span, mut complement) = (Vec::new(), Vec::new());
    let mut order: Vec<usize> = (0..3).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    for i in order {
        let v = eigen.eigenvectors.column(i);
        let axis = [v[0], v[1], v[2]];
        // The largest distance of a point from the centre along this axis.
        let reach = points
            .iter()
            .map(|p| {
                (0..3)
                    .map(|k| axis[k] * (p[k] - centre[k]))
                    .sum::<f64>()
                    .abs()
            })
            .fold(0.0_f64, f64::max);
        if reach > tau {
            span.push(axis);
        } else {
            complement.push(axis);
        }
    }
    (centre, span, complement)
}

/// A colour's coordinates in the span's basis, about the centre.
pub fn coordinates(colour: &[f64; 3], centre: &[f64; 3], basis: &[[f64; 3]]) -> Vec<f64> {
    basis
        .iter()
        .map(|b| (0..3).map(|k| b[k] * (colour[k] - centre[k])).sum())
        .collect()
}

/// A direction in the span's coordinates as a unit direction of the colour space.
pub fn lift(local: &[f64], basis: &[[f64; 3]]) -> Vec<f64> {
    let d: Vec<f64> = (0..3)
        .map(|k| local.iter().zip(basis).map(|(v, b)| v * b[k]).sum())
        .collect();
    let n = d.iter().map(|v| v * v).sum::<f64>().sqrt();
    d.iter().map(|v| v / n).collect()
}

/// How often a spectrum changes state along the grid: at its lower bound, at its upper bound, or
/// strictly between (to 1e-9 of the range, or absolutely where the range is infinite).
pub fn transitions(spectrum: &[f64], region: &LinearRegion) -> usize {
    let state = |i: usize| {
        let (lo, hi) = (region.lower[i], region.upper[i]);
        let span = if (hi - lo).is_finite() { hi - lo } else { 1.0 };
        let tol = 1e-9 * span.max(f64::MIN_POSITIVE);
        if lo.is_finite() && spectrum[i] - lo <= tol {
            0
        } else if hi.is_finite() && hi - spectrum[i] <= tol {
            2
        } else {
            1
        }
    };
    (1..spectrum.len())
        .filter(|&i| state(i) != state(i - 1))
        .count()
}
