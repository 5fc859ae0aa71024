//! The mismatch body's flat cases ([`super::body`]): a 2-D body refined edge by edge in its plane's
//! coordinates, and a 0- or 1-D body read off its supports.

use crate::core::error::{Error, Result};
use crate::core::metamers::body::{BodyOptions, Refined, Refinement};
use crate::core::metamers::body_geometry::{coordinates, lift};
use crate::core::metamers::hull::polygon;
use crate::core::solve::control::Control;
use std::collections::HashSet;

impl Refinement<'_> {
    /// Refines a flat (2-D) body edge by edge in its plane's coordinates. `None`: unbounded.
    pub(crate) fn refine_flat(
        &mut self,
        centre: &[f64; 3],
        basis: &[[f64; 3]],
        tau: f64,
        options: BodyOptions,
        control: &Control,
    ) -> Result<Option<Refined>> {
        let mut verified: HashSet<(usize, usize)> = HashSet::new();
        let mut out = Refined::default();
        loop {
            if control.cancelled() {
                return Err(Error::Cancelled);
            }
            let local: Vec<[f64; 2]> = self
                .points
                .iter()
                .map(|p| {
                    let c = coordinates(&p.colour, centre, basis);
                    [c[0], c[1]]
                })
                .collect();
            let ring = polygon(&local, tau * 1e-3);
            let edges: Vec<(usize, usize)> = (0..ring.len())
                .map(|i| (ring[i], ring[(i + 1) % ring.len()]))
                .collect();
            let pending: Vec<(usize, usize)> = edges
                .iter()
                .copied()
                .filter(|e| !verified.contains(e))
                .collect();
            out.vertices = ring.clone();
            out.faces = (1..ring.len().saturating_sub(1))
                .map(|i| [0, i, i + 1])
                .collect();
            if pending.is_empty() {
                break;
            }
            if self.directions + pending.len() > options.max_directions {
                out.unverified = pending.len();
                break;
            }
            // The outward normal of a counter-clockwise edge a→b is (Δy, −Δx).
            let normal = |(a, b): (usize, usize)| {
                let (dx, dy) = (local[b][0] - local[a][0], local[b][1] - local[a][1]);
                let n = (dx * dx + dy * dy).sqrt();
                [dy / n, -dx / n]
            };
            let queries = pending
                .iter()
                .map(|&e| (lift(&normal(e), basis), self.points[e.0].lp.clone()))
                .collect();
            let answers = self.query(queries, control)?;
            for (&e, (d, found)) in pending.iter().zip(answers) {
                let Some(found) = found else {
                    return Ok(None);
                };
                let a = &self.points[e.0].colour;
                let gap: f64 = (0..3).map(|k| d[k] * (found.colour[k] - a[k])).sum();
                if gap <= tau {
                    verified.insert(e);
                    out.largest_gap = out.largest_gap.max(gap.max(0.0));
                } else {
                    self.points.push(found);
                }
            }
        }
        Ok(Some(out))
    }

    /// A 0- or 1-D body: its point, or the two ends of its segment (no faces, nothing to refine:
    /// the supports along ±the line are its ends).
    pub(crate) fn shape_line(&self, centre: &[f64; 3], basis: &[[f64; 3]]) -> Refined {
        let vertices = if basis.is_empty() {
            vec![0]
        } else {
            let along: Vec<f64> = self
                .points
                .iter()
                .map(|p| coordinates(&p.colour, centre, basis)[0])
                .collect();
            let by = |a: &usize, b: &usize| along[*a].total_cmp(&along[*b]);
            let lo = (0..along.len()).min_by(by).unwrap_or(0);
            let hi = (0..along.len()).max_by(by).unwrap_or(0);
            if lo == hi {
                vec![lo]
            } else {
                vec![lo, hi]
            }
        };
        Refined {
            vertices,
            ..Refined::default()
        }
    }
}
