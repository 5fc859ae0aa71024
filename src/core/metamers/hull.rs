//! Convex hulls of a body's support points: a 3-D polytope grown one point at a time (the
//! "beneath–beyond" method), and a 2-D polygon for flat bodies.
//!
//! Why not a hull crate: the refinement ([`super::body`]) adds a point *known* to lie beyond one
//! facet by at least τ (the facet whose normal it answered), so the facets it sees are found by a
//! walk from that facet and only they change: O(facets seen) per point. A general hull recomputed
//! each round costs O(points × facets) (`chull`'s rebuild, measured at seconds for a body of
//! 2 000 vertices, and its float mode failed as "concave" on the near-coplanar support points);
//! qhull's Rust binding needs libclang at build time, which a new user's machine lacks.
//!
//! Insertion of p beyond facet f: the visible set V is every facet reachable from f across edges
//! whose plane p is above by more than [`VISIBLE`] (relative to the polytope's size); the horizon
//! is each directed edge a→b of a facet in V whose twin b→a belongs to a facet outside V; V is
//! removed and each horizon edge a→b gets the new facet (a, b, p), which keeps the outward,
//! counter-clockwise order. A point within [`VISIBLE`] of a plane does not see it: the result is
//! convex to that margin, which is far below the refinement's τ.

use std::collections::HashMap;

/// A point sees a facet when it lies above its plane by more than this fraction of the size.
pub const VISIBLE: f64 = 1e-12;

/// One triangle of the polytope.
#[derive(Debug, Clone)]
pub struct Facet {
    /// Point indices, counter-clockwise seen from outside.
    pub corners: [usize; 3],
    /// The outward unit normal.
    pub normal: [f64; 3],
    /// The plane's offset: normal · x = offset on the facet.
    pub offset: f64,
    /// Still part of the polytope.
    pub alive: bool,
    /// Its support was checked and found within the tolerance (set by the refinement).
    pub verified: bool,
}

/// A convex polytope in 3-D over a shared list of points (module doc).
#[derive(Debug, Clone, Default)]
pub struct Polytope {
    /// Every facet ever made; the dead ones are skipped.
    pub facets: Vec<Facet>,
    /// Directed edge a→b → the facet that has it.
    edges: HashMap<(usize, usize), usize>,
    /// The visibility margin, absolute.
    margin: f64,
    /// For a dead facet, the range of facets made by the insertion that removed it: they cover
    /// its place, so a point that saw it sees one of them or is inside.
    replaced_by: Vec<Option<(usize, usize)>>,
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Polytope {
    /// The tetrahedron of the four points `corners` (affinely independent), then every other
    /// point of `points` inserted; `size` sets the visibility margin.
    pub fn new(points: &[[f64; 3]], size: f64) -> Option<Self> {
        let margin = VISIBLE * size;
        let [a, b, c, d] = tetrahedron(points, margin)?;
        let mut p = Polytope {
            facets: Vec::new(),
            edges: HashMap::new(),
            margin,
            replaced_by: Vec::new(),
        };
        // Orient (a, b, c) so that d is below it, then the other three faces follow.
        let n = cross(&sub(&points[b], &points[a]), &sub(&points[c], &points[a]));
        let (a, b) = if dot(&n, &sub(&points[d], &points[a])) > 0.0 {
            (b, a)
        } else {
            (a, b)
        };
        for corners in [[a, b, c], [a, d, b], [b, d, c], [c, d, a]] {
            p.add_facet(points, corners);
        }
        for i in 0..points.len() {
            if ![a, b, c, d].contains(&i) {
                p.insert(points, i, None);
            }
        }
        Some(p)
    }

    fn add_facet(&mut self, points: &[[f64; 3]], corners: [usize; 3]) -> usize {
        let [a, b, c] = corners.map(|i| points[i]);
        let n = cross(&sub(&b, &a), &sub(&c, &a));
        let length = dot(&n, &n).sqrt();
        let normal = if length > 0.0 {
            n.map(|v| v / length)
        } else {
            [0.0; 3]
        };
        let index = self.facets.len();
        self.replaced_by.push(None);
        self.facets.push(Facet {
            corners,
            normal,
            offset: dot(&normal, &a),
            alive: true,
            verified: false,
        });
        for k in 0..3 {
            self.edges.insert((corners[k], corners[(k + 1) % 3]), index);
        }
        index
    }

    /// How far point `p` lies above facet `f`'s plane.
    fn height(&self, f: usize, p: &[f64; 3]) -> f64 {
        dot(&self.facets[f].normal, p) - self.facets[f].offset
    }

    /// Inserts point `i`, starting the walk from `seed` (or what replaced it) if visible; with no
    /// seed, from the facet it is highest above. Returns the new facets (none: `i` is inside,
    /// within the margin, or not above the seed's replacements).
    pub fn insert(&mut self, points: &[[f64; 3]], i: usize, seed: Option<usize>) -> Vec<usize> {
        let p = points[i];
        let seen = |f: usize, this: &Self| this.facets[f].alive && this.height(f, &p) > this.margin;
        // A dead seed: follow what replaced it, always to the facet p is highest above.
        let mut seed = seed;
        while let Some(f) = seed.filter(|&f| !self.facets[f].alive) {
            seed = self.replaced_by[f].and_then(|(a, b)| {
                (a..b).max_by(|&x, &y| self.height(x, &p).total_cmp(&self.height(y, &p)))
            });
        }
        let start = match seed {
            Some(f) if seen(f, self) => f,
            // Not above the facets that now cover the one it answered: inside, or beyond some
            // facet elsewhere whose own query will find it again (the refinement checks every
            // final facet, so a skipped point costs a query, never a wrong body).
            Some(_) => return Vec::new(),
            None => {
                let best = (0..self.facets.len())
                    .filter(|&f| self.facets[f].alive)
                    .max_by(|&x, &y| self.height(x, &p).total_cmp(&self.height(y, &p)));
                match best {
                    Some(f) if seen(f, self) => f,
                    _ => return Vec::new(),
                }
            }
        };
        // The visible set, by a walk across edges.
        let mut visible = vec![start];
        let mut is_visible: HashMap<usize, bool> = HashMap::from([(start, true)]);
        let mut k = 0;
        while k < visible.len() {
            let f = visible[k];
            k += 1;
            let c = self.facets[f].corners;
            for e in 0..3 {
                let Some(&g) = self.edges.get(&(c[(e + 1) % 3], c[e])) else {
                    continue;
                };
                if let std::collections::hash_map::Entry::Vacant(slot) = is_visible.entry(g) {
                    let v = seen(g, self);
                    slot.insert(v);
                    if v {
                        visible.push(g);
                    }
                }
            }
        }
        // The horizon: edges of visible facets whose twin is not visible.
        let mut horizon = Vec::new();
        for &f in &visible {
            let c = self.facets[f].corners;
            for e in 0..3 {
                let (a, b) = (c[e], c[(e + 1) % 3]);
                let twin = self.edges.get(&(b, a)).copied();
                if twin.is_none_or(|g| !is_visible.get(&g).copied().unwrap_or(false)) {
                    horizon.push((a, b));
                }
            }
        }
        for &f in &visible {
            self.facets[f].alive = false;
            let c = self.facets[f].corners;
            for e in 0..3 {
                self.edges.remove(&(c[e], c[(e + 1) % 3]));
            }
        }
        let first = self.facets.len();
        let made: Vec<usize> = horizon
            .into_iter()
            .map(|(a, b)| self.add_facet(points, [a, b, i]))
            .collect();
        for &f in &visible {
            self.replaced_by[f] = Some((first, self.facets.len()));
        }
        made
    }

    /// The live facets' indices.
    pub fn alive(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.facets.len()).filter(|&f| self.facets[f].alive)
    }
}

/// Four affinely independent points of `points` spread as far apart as they go (None: flat).
fn tetrahedron(points: &[[f64; 3]], margin: f64) -> Option<[usize; 4]> {
    let far = |from: &dyn Fn(&[f64; 3]) -> f64| {
        (0..points.len()).max_by(|&x, &y| from(&points[x]).total_cmp(&from(&points[y])))
    };
    let a = far(&|p| p[0])?;
    let b = far(&|p| {
        let d = sub(p, &points[a]);
        dot(&d, &d)
    })?;
    let ab = sub(&points[b], &points[a]);
    let c = far(&|p| {
        let n = cross(&ab, &sub(p, &points[a]));
        dot(&n, &n)
    })?;
    let n = cross(&ab, &sub(&points[c], &points[a]));
    let length = dot(&n, &n).sqrt();
    if length == 0.0 {
        return None;
    }
    let d = far(&|p| (dot(&n, &sub(p, &points[a])) / length).abs())?;
    let height = (dot(&n, &sub(&points[d], &points[a])) / length).abs();
    (height > margin).then_some([a, b, c, d])
}

/// The convex polygon of 2-D points, counter-clockwise, by Andrew's monotone chain; points within
/// `margin` of an edge's line are left out.
pub fn polygon(points: &[[f64; 2]], margin: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        points[a][0]
            .total_cmp(&points[b][0])
            .then(points[a][1].total_cmp(&points[b][1]))
    });
    order.dedup_by(|a, b| points[*a] == points[*b]);
    if order.len() < 3 {
        return order;
    }
    // Twice the signed area of (o, a, b) over |a − o|: the height of b above the line o→a.
    let turn = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (points[o], points[a], points[b]);
        let (ux, uy) = (a[0] - o[0], a[1] - o[1]);
        let cross = ux * (b[1] - o[1]) - uy * (b[0] - o[0]);
        cross / (ux * ux + uy * uy).sqrt().max(f64::MIN_POSITIVE)
    };
    let mut chain: Vec<usize> = Vec::new();
    for pass in [order.clone(), order.iter().rev().copied().collect()] {
        let base = chain.len();
        for &i in &pass {
            while chain.len() >= base + 2
                && turn(chain[chain.len() - 2], chain[chain.len() - 1], i) <= margin
            {
                chain.pop();
            }
            chain.push(i);
        }
        chain.pop();
    }
    chain
}

/// The volume of a closed surface of outward triangles: Σ a·(b × c) / 6, about the first vertex
/// (so that the terms are of the body's size, not of its distance from the origin).
pub fn volume(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> f64 {
    let Some(o) = triangles.first().map(|t| points[t[0]]) else {
        return 0.0;
    };
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| sub(&points[i], &o));
            dot(&a, &cross(&b, &c))
        })
        .sum::<f64>()
        / 6.0
}
