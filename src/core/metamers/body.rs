//! The metamer mismatch body: every colour that the spectra matching a target under one viewing
//! (or several) take under another, computed exactly, facet by facet.
//!
//! With E·S = t the fixed colours (viewing 1's response A₁ and target t₁, stacked with any further
//! viewing's A and target), the constraint's bounds l ≤ S ≤ u and slope limit D (none: D = ∞)
//! and A₂ the 3×L response of the viewing the body is seen in, the body is the image
//!
//! ```text
//!     B = { A₂·S :  E·S = t,  l ≤ S ≤ u,  |Sᵢ₊₁ − Sᵢ| ≤ D }  ⊂ ℝ³,
//! ```
//!
//! a convex polytope (a linear image of one). Its support in a direction d is a linear programme,
//! h(d) = max { dᵀA₂·S : … } ([`super::support`]), whose optimum is a vertex with at most m samples
//! strictly between their bounds (under a slope limit: at most m steps strictly inside ±D). The body is found from the outside in:
//!
//! 1. the supports in 26 directions (the cube's faces, edges and corners) give points of B;
//! 2. their hull P ⊆ B (every point is the colour of an allowed spectrum, so P is inside);
//! 3. for each facet of P with outward normal n and plane n·x = b, h(n) ≥ b; if h(n) − b ≤ τ the
//!    facet is final, else the optimum is a new point outside that facet: add it, go to 2.
//!
//! When every facet is final, B lies within ∩ₙ { n·x ≤ h(n) } ⊆ { n·x ≤ b + τ }: P is B to within
//! τ along every facet normal, and P's vertices are colours of the spectra reported with them.
//! τ is the tolerance times the body's size (its largest width along the axes). Each facet's
//! programme starts from the optimal basis of one of the facet's own vertices, a neighbouring
//! direction's answer, so it needs a few pivots.
//!
//! A body can be flat: the same viewing twice gives a single point, a viewing 2 whose curves are
//! combinations of viewing 1's gives a point, a line or a plane. Its affine dimension k is read
//! from the points' spread and then proved: for each direction n orthogonal to the points' span,
//! h(n) and h(−n) must both equal n·p; where not, the optimum is a new point off the span and the
//! dimension grows. The refinement then runs in the span's k coordinates (k = 2: a polygon of
//! edges; k = 1: the segment between the two supports; k = 0: the point).

use crate::core::error::{Error, Result};
use crate::core::metamers::body_geometry::{
    first_directions, gap_bound, reach, shared_normals, spread, transitions,
};
use crate::core::metamers::hull::{volume, Polytope};
use crate::core::metamers::support::{Feasibility, Support, SupportLp};
use crate::core::solve::constraint::LinearRegion;
use crate::core::solve::control::Control;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::HashMap;
use std::time::{Duration, Instant};

/// The default relative tolerance τ / size on each facet.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;
/// Spreads below this fraction of the colours' magnitude are rounding, not width.
const ROUNDING: f64 = 1e-9;
/// A coarse body's tolerance: tens of directions, a few milliseconds (what the explorer shows
/// first after a pick, before the exact body).
pub const COARSE_TOLERANCE: f64 = 1e-2;
/// The default cap on support programmes.
pub const DEFAULT_DIRECTIONS: usize = 50_000;

/// The body's problem as matrices (the CLI and the app build it from settings: [`super::body_setup`]).
#[derive(Debug, Clone)]
pub struct BodyProblem {
    /// E: the rows of the fixed colours' responses (A·Δλ), m of them.
    pub fixed_rows: Vec<Vec<f64>>,
    /// t: the fixed colours, stacked like the rows.
    pub fixed_target: Vec<f64>,
    /// A₂: the 3 rows of the viewing the body is seen in.
    pub seen_rows: Vec<Vec<f64>>,
    /// The constraint's bounds and slope limit.
    pub region: LinearRegion,
    /// What the settings' solver concludes about reaching viewing 1's target, where it can prove
    /// it (a body of one viewing under uniform bounds); `None`: the first phase alone decides.
    pub verdict: Option<Verdict>,
}

/// The reachability verdict `reconstruct` gives the same target ([`crate::core::solve::system::Reachability`]),
/// so that one colour gets one status in every command: the body is `infeasible` exactly when
/// `reconstruct` proves the target out of reach (the separating-plane bound exceeds the
/// tolerance), and a target within the tolerance of a reachable colour but not on one (which
/// `reconstruct` reports converged) gets the body of that nearest reachable colour, with the
/// distance it moved.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The nearest colour the constraint allows.
    pub nearest: Vec<f64>,
    /// ‖t − nearest‖.
    pub distance: f64,
    /// The proven lower bound on that distance.
    pub lower_bound: f64,
    /// The settings' tolerance for the target, ‖·‖ ≤ threshold being converged.
    pub threshold: f64,
}

/// How finely and how long to refine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyOptions {
    /// τ / size: the gap at which a facet is final.
    pub tolerance: f64,
    /// The most support programmes to solve.
    pub max_directions: usize,
}

impl Default for BodyOptions {
    fn default() -> Self {
        Self {
            tolerance: DEFAULT_TOLERANCE,
            max_directions: DEFAULT_DIRECTIONS,
        }
    }
}

/// What the body turned out to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyStatus {
    /// A bounded body (possibly flat).
    Ok,
    /// No spectrum within the constraints has the fixed colours: the body is empty.
    Infeasible,
    /// Some direction has no bound (e.g. emission with samples viewing 1 does not see).
    Unbounded,
}

/// The metamer mismatch body (module doc).
#[derive(Debug, Clone)]
pub struct MismatchBody {
    /// Ok, infeasible or unbounded.
    pub status: BodyStatus,
    /// The vertices, colours in the seen viewing's space.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles of vertex indices, counter-clockwise from outside (a flat polygon: a fan, once).
    pub faces: Vec<[usize; 3]>,
    /// Per vertex, the spectrum that has that colour (an optimum of its support programme).
    pub spectra: Vec<Vec<f64>>,
    /// Per vertex, how often its spectrum changes between "at the lower bound", "at the upper
    /// bound" and "in between" along the grid.
    pub transitions: Vec<usize>,
    /// The volume (0 for a flat body).
    pub volume: f64,
    /// The affine dimension k (0 to 3).
    pub dimension: usize,
    /// The largest width along the seen viewing's axes.
    pub size: f64,
    /// Support programmes solved.
    pub directions: usize,
    /// Facets whose gap was not yet checked against τ when the cap on programmes stopped the
    /// refinement (0: every facet is final).
    pub unverified_facets: usize,
    /// The largest facet gap h(n) − b found among the final facets, relative to the size.
    pub largest_gap: f64,
    /// For an infeasible body: the ‖t − E·S‖₁ the first phase could not remove (`None` when the
    /// verdict decided it before any phase).
    pub infeasible_residual: Option<f64>,
    /// For an infeasible body with a verdict: the proven lower bound on the distance to the
    /// nearest reachable colour, and that distance.
    pub infeasible_distance: Option<(f64, f64)>,
    /// How far the fixed colour was moved to the nearest reachable one (0: not moved; see
    /// [`Verdict`]).
    pub target_moved_by: f64,
    /// Wall-clock time.
    pub elapsed: Duration,
}

impl MismatchBody {
    fn empty(status: BodyStatus, residual: Option<f64>, started: Instant) -> Self {
        Self {
            status,
            vertices: Vec::new(),
            faces: Vec::new(),
            spectra: Vec::new(),
            transitions: Vec::new(),
            volume: 0.0,
            dimension: 0,
            size: 0.0,
            directions: 0,
            unverified_facets: 0,
            largest_gap: 0.0,
            infeasible_residual: residual,
            infeasible_distance: None,
            target_moved_by: 0.0,
            elapsed: started.elapsed(),
        }
    }

    /// Every facet was checked and found final: the body is exact to the tolerance.
    pub fn refined(&self) -> bool {
        self.unverified_facets == 0
    }
}

/// A point of the body with the spectrum and the programme state that found it.
#[derive(Clone)]
pub(crate) struct Found {
    pub(crate) colour: [f64; 3],
    pub(crate) spectrum: Vec<f64>,
    pub(crate) lp: SupportLp,
}

/// The body of `problem` (module doc), with progress and cancel between rounds.
///
/// ```
/// use metamer::core::metamers::body::{mismatch_body, BodyOptions, BodyStatus};
/// use metamer::core::metamers::body_setup::{body_problem, OtherViewing};
/// use metamer::core::solve::{Control, Settings};
/// use metamer::core::spectra::Target;
/// use std::sync::atomic::AtomicBool;
///
/// // Every colour under F11 of the reflectances that give (0.3, 0.2, 0.1) under D65.
/// let setup = Settings {
///     mode: "reflectance:d65".into(),
///     constraints: vec!["box:0,1".into()],
///     ..Settings::default()
/// }
/// .prepare()?;
/// let f11 = OtherViewing { illuminant: Some("f11".into()), response: None }.space(&setup)?;
/// let problem = body_problem(&setup, &Target(vec![0.3, 0.2, 0.1]), &f11, &[])?;
/// let never = AtomicBool::new(false);
/// let control = Control { cancel: &never, progress: &|_| {} };
/// let body = mismatch_body(&problem, BodyOptions::default(), &control)?;
///
/// assert_eq!(body.status, BodyStatus::Ok);
/// assert!(body.volume > 0.0 && body.vertices.len() >= 4);
/// assert_eq!(body.spectra.len(), body.vertices.len()); // a metamer behind every vertex
/// # Ok::<(), metamer::core::error::Error>(())
/// ```
pub fn mismatch_body(
    problem: &BodyProblem,
    options: BodyOptions,
    control: &Control,
) -> Result<MismatchBody> {
    let started = Instant::now();
    check(problem, options)?;
    let region = &problem.region;
    if let Some(v) = problem
        .verdict
        .as_ref()
        .filter(|v| v.lower_bound > v.threshold)
    {
        // Proven out of reach, as `reconstruct` proves it: no phase needed.
        let mut empty = MismatchBody::empty(BodyStatus::Infeasible, None, started);
        empty.infeasible_distance = Some((v.lower_bound, v.distance));
        return Ok(empty);
    }
    let start = |t: &[f64]| {
        SupportLp::start_with_slope(
            &problem.fixed_rows,
            t,
            &region.lower,
            &region.upper,
            region.max_step,
        )
    };
    let mut moved = 0.0;
    let lp = match start(&problem.fixed_target)? {
        Feasibility::Feasible(lp) => lp,
        Feasibility::Infeasible { residual } => {
            // Within the tolerance of a reachable colour: the body of that colour (Verdict).
            let near = problem.verdict.as_ref().filter(|v| {
                v.distance <= v.threshold && v.nearest.len() == problem.fixed_target.len()
            });
            match near.map(|v| (v, start(&v.nearest))) {
                Some((v, Ok(Feasibility::Feasible(lp)))) => {
                    moved = v.distance;
                    lp
                }
                _ => {
                    return Ok(MismatchBody::empty(
                        BodyStatus::Infeasible,
                        Some(residual),
                        started,
                    ))
                }
            }
        }
    };
    let mut body = Refinement {
        problem,
        points: Vec::new(),
        directions: 0,
    };
    // Round 1: the 26 directions from the first vertex.
    let first: Vec<(Vec<f64>, SupportLp)> = first_directions()
        .into_iter()
        .map(|d| (d.to_vec(), lp.clone()))
        .collect();
    let answers = body.query(first, control)?;
    if !body.add(answers) {
        return Ok(MismatchBody::empty(BodyStatus::Unbounded, None, started));
    }
    let size = (0..3)
        .map(|k| {
            let (lo, hi) = body
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.colour[k]), hi.max(p.colour[k]))
                });
            hi - lo
        })
        .fold(0.0_f64, f64::max);
    // A spread below rounding of the colours' own magnitude is no spread: the body is a point
    // (the same viewing twice gives supports that differ by 1e-16 only).
    let magnitude = body
        .points
        .iter()
        .flat_map(|p| p.colour)
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    let size = size.max(ROUNDING * magnitude);
    let tau = options.tolerance * size.max(f64::MIN_POSITIVE);
    // The span, proved (module doc). Each round that finds a point off the span raises its
    // dimension, so three rounds settle it; more means the spread test and the proof disagree.
    let mut rounds = 0;
    let (centre, basis) = loop {
        rounds += 1;
        if rounds > 4 {
            return Err(Error::BadArgument(
                "mismatch body: its dimension did not settle (points keep appearing off the span found)".into(),
            ));
        }
        let (centre, span, complement) = spread(
            &body.points.iter().map(|p| p.colour).collect::<Vec<_>>(),
            tau,
        );
        let mut queries = Vec::new();
        for n in &complement {
            for sign in [1.0, -1.0] {
                queries.push((
                    n.iter().map(|v| v * sign).collect(),
                    body.points[0].lp.clone(),
                ));
            }
        }
        let answers = body.query(queries, control)?;
        let off = |a: &(Vec<f64>, Option<Found>)| {
            a.1.as_ref().is_none_or(|f| {
                let along: f64 = (0..3).map(|k| a.0[k] * (f.colour[k] - centre[k])).sum();
                along > tau
            })
        };
        let new: Vec<_> = answers.into_iter().filter(off).collect();
        if new.is_empty() {
            break (centre, span);
        }
        if !body.add(new) {
            return Ok(MismatchBody::empty(BodyStatus::Unbounded, None, started));
        }
    };
    let k = basis.len();
    let refined = match k {
        3 => body.refine_solid(size, tau, options, control)?,
        2 => body.refine_flat(&centre, &basis, tau, options, control)?,
        _ => Some(body.shape_line(&centre, &basis)),
    };
    let Some(refined) = refined else {
        return Ok(MismatchBody::empty(BodyStatus::Unbounded, None, started));
    };
    let (vertices, faces) = (refined.vertices, refined.faces);
    let colours: Vec<[f64; 3]> = vertices.iter().map(|&i| body.points[i].colour).collect();
    let volume = if k == 3 {
        volume(&colours, &faces)
    } else {
        0.0
    };
    Ok(MismatchBody {
        status: BodyStatus::Ok,
        vertices: colours,
        faces,
        spectra: vertices
            .iter()
            .map(|&i| body.points[i].spectrum.clone())
            .collect(),
        transitions: vertices
            .iter()
            .map(|&i| transitions(&body.points[i].spectrum, region))
            .collect(),
        volume,
        dimension: k,
        size,
        directions: body.directions,
        unverified_facets: refined.unverified,
        largest_gap: refined.largest_gap / size.max(f64::MIN_POSITIVE),
        infeasible_residual: None,
        infeasible_distance: None,
        target_moved_by: moved,
        elapsed: started.elapsed(),
    })
}

/// A refined shape: vertex indices into the points, triangles over those vertices (by position),
/// facets left unchecked, and the largest gap of the final facets.
#[derive(Default)]
pub(crate) struct Refined {
    pub(crate) vertices: Vec<usize>,
    pub(crate) faces: Vec<[usize; 3]>,
    pub(crate) unverified: usize,
    pub(crate) largest_gap: f64,
}

/// The arguments' own checks: sizes, finite numbers, a tolerance > 0.
fn check(problem: &BodyProblem, options: BodyOptions) -> Result<()> {
    let l = problem.region.lower.len();
    if problem.seen_rows.len() != 3 {
        return Err(Error::BadArgument(format!(
            "the mismatch body is drawn in 3 channels; the second viewing has {}",
            problem.seen_rows.len()
        )));
    }
    if problem
        .fixed_rows
        .iter()
        .chain(&problem.seen_rows)
        .any(|r| r.len() != l)
        || problem.fixed_rows.len() != problem.fixed_target.len()
    {
        return Err(Error::BadArgument(
            "the mismatch body's curves and colours disagree in size".into(),
        ));
    }
    if problem
        .fixed_rows
        .iter()
        .chain(&problem.seen_rows)
        .flatten()
        .chain(&problem.fixed_target)
        .any(|v| !v.is_finite())
    {
        return Err(Error::BadArgument(
            "the mismatch body's curves and colours must be finite".into(),
        ));
    }
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(Error::BadArgument(format!(
            "--tolerance {}: the tolerance must be a finite number > 0",
            options.tolerance
        )));
    }
    if options.max_directions < 32 {
        return Err(Error::BadArgument(format!(
            "--directions {}: at least 32 support programmes are needed (26 start the body)",
            options.max_directions
        )));
    }
    Ok(())
}

/// The state of a refinement: the points found so far and the count of programmes.
pub(crate) struct Refinement<'a> {
    pub(crate) problem: &'a BodyProblem,
    pub(crate) points: Vec<Found>,
    pub(crate) directions: usize,
}

impl Refinement<'_> {
    /// Solves the support programme of each (direction, warm start), in parallel. `None`: unbounded.
    pub(crate) fn query(
        &mut self,
        queries: Vec<(Vec<f64>, SupportLp)>,
        control: &Control,
    ) -> Result<Vec<(Vec<f64>, Option<Found>)>> {
        if control.cancelled() {
            return Err(Error::Cancelled);
        }
        self.directions += queries.len();
        let rows = &self.problem.seen_rows;
        queries
            .into_par_iter()
            .map(|(d, mut lp)| {
                // c = A₂ᵀ·d: the reading of direction d.
                let c: Vec<f64> = (0..lp.samples())
                    .map(|i| (0..3).map(|k| d[k] * rows[k][i]).sum())
                    .collect();
                Ok(match lp.maximise(&c)? {
                    Support::Unbounded => (d, None),
                    Support::At { spectrum, .. } => {
                        let colour = [0, 1, 2].map(|k| {
                            rows[k]
                                .iter()
                                .zip(&spectrum)
                                .map(|(a, s)| a * s)
                                .sum::<f64>()
                        });
                        (
                            d,
                            Some(Found {
                                colour,
                                spectrum,
                                lp,
                            }),
                        )
                    }
                })
            })
            .collect()
    }

    /// Adds the found points; `false` if any direction was unbounded.
    fn add(&mut self, answers: Vec<(Vec<f64>, Option<Found>)>) -> bool {
        let mut bounded = true;
        for (_, found) in answers {
            match found {
                Some(f) => self.points.push(f),
                None => bounded = false,
            }
        }
        bounded
    }

    /// Refines a 3-D body facet by facet (module doc). `None`: some direction is unbounded.
    fn refine_solid(
        &mut self,
        size: f64,
        tau: f64,
        options: BodyOptions,
        control: &Control,
    ) -> Result<Option<Refined>> {
        let mut colours: Vec<[f64; 3]> = self.points.iter().map(|p| p.colour).collect();
        let mut poly = Polytope::new(&colours, size).ok_or_else(|| {
            Error::BadArgument(
                "mismatch body: the support points span 3-D but no tetrahedron".into(),
            )
        })?;
        let mut out = Refined::default();
        // (Colours' bound for `gap_bound`: the points so far include the axes' supports.)
        let reach = reach(&colours);
        loop {
            let pending: Vec<usize> = poly.alive().filter(|&f| !poly.facets[f].verified).collect();
            let total = poly.alive().count().max(1);
            (control.progress)(1.0 - pending.len() as f32 / total as f32);
            if pending.is_empty() {
                break;
            }
            if self.directions + pending.len() > options.max_directions {
                out.unverified = pending.len();
                break;
            }
            // Coplanar facets ask one question between them (`shared_normals`).
            let normals: Vec<[f64; 3]> = pending.iter().map(|&f| poly.facets[f].normal).collect();
            let first = shared_normals(&normals);
            let asked: Vec<usize> = (0..pending.len()).filter(|&i| first[i] == i).collect();
            let queries = asked
                .iter()
                .map(|&i| {
                    (
                        normals[i].to_vec(),
                        self.points[poly.facets[pending[i]].corners[0]].lp.clone(),
                    )
                })
                .collect();
            // (`answers[i]`: the answer of pending facet i, for the groups' first facets.)
            let mut answers: Vec<Option<Option<Found>>> =
                (0..pending.len()).map(|_| None).collect();
            for (&i, (_, found)) in asked.iter().zip(self.query(queries, control)?) {
                answers[i] = Some(found);
            }
            // The group's first facet's answer bounds each member's gap; a gap above τ puts that
            // answer into the hull, once per group.
            let mut new = Vec::new();
            for (i, &f) in pending.iter().enumerate() {
                let Some(Some(found)) = &answers[first[i]] else {
                    return Ok(None);
                };
                let facet = &mut poly.facets[f];
                let gap = gap_bound(
                    &facet.normal,
                    facet.offset,
                    &normals[first[i]],
                    &found.colour,
                    reach,
                );
                if gap <= tau {
                    facet.verified = true;
                    out.largest_gap = out.largest_gap.max(gap.max(0.0));
                } else if first[i] == i {
                    new.push((f, i));
                }
            }
            let new: Vec<(usize, Found)> = new
                .into_iter()
                .map(|(f, i)| (f, answers[i].take().flatten().expect("answered")))
                .collect();
            for (f, found) in new {
                colours.push(found.colour);
                self.points.push(found);
                poly.insert(&colours, colours.len() - 1, Some(f));
            }
        }
        let mut used: Vec<usize> = poly.alive().flat_map(|f| poly.facets[f].corners).collect();
        used.sort_unstable();
        used.dedup();
        let position: HashMap<usize, usize> =
            used.iter().enumerate().map(|(k, &i)| (i, k)).collect();
        out.faces = poly
            .alive()
            .map(|f| poly.facets[f].corners.map(|i| position[&i]))
            .collect();
        out.vertices = used;
        Ok(Some(out))
    }
}
