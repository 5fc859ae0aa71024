//! Drawing the mismatch body: the space it is drawn in, the turn and frame of the view, the
//! polytope's faces, the object-colour solid's outline, the axes, and the markers.
//!
//! Spaces. In the second viewing's response space a colour c is drawn as (x, y, z) = (c₀, c₁, c₂)
//! (R, G, B for an RGB set). In CIELAB it is drawn as (a*, L*, b*), L* up, with
//! Lab = CIELAB(XYZ(c); the viewing's white) and XYZ(c) = M⁺·c, the same map the Mismatch view's
//! ΔE uses; a screen point is taken back by Lab → XYZ → M·XYZ.
//!
//! Projection: the drawn points are centred, turned by yaw about the vertical axis and pitch
//! about the horizontal, and projected orthographically. Faces are filled far to near (the
//! painter's order of their centroids' depth); in the response space the body is convex, so the
//! faces turned away are skipped. Each face is filled with its own colour (its centroid's linear
//! sRGB, clipped and encoded), shaded by how squarely it faces the viewer.

use crate::app::state::body_state::BodySpace;
use crate::core::metamers::body::MismatchBody;
use crate::core::spectra::colorimetry::{Lab, Xyz};
use crate::core::spectra::space::ResponseSpace;
use crate::core::spectra::srgb::srgb_encode;
use egui::{Color32, Painter, Pos2, Rect, Shape, Stroke, Vec2};

/// The turn of the view: yaw about the vertical axis, then pitch about the horizontal.
#[derive(Debug, Clone, Copy)]
pub struct Turn {
    /// Radians.
    pub yaw: f32,
    /// Radians.
    pub pitch: f32,
}

impl Turn {
    /// A direction or offset of the drawn space in view coordinates (x right, y up, z towards
    /// the viewer).
    pub fn apply(&self, v: [f64; 3]) -> [f64; 3] {
        let (sy, cy) = (f64::from(self.yaw).sin(), f64::from(self.yaw).cos());
        let (sp, cp) = (f64::from(self.pitch).sin(), f64::from(self.pitch).cos());
        let x = cy * v[0] + sy * v[2];
        let z = -sy * v[0] + cy * v[2];
        [x, cp * v[1] - sp * z, sp * v[1] + cp * z]
    }

    /// The inverse of [`Turn::apply`].
    pub fn undo(&self, v: [f64; 3]) -> [f64; 3] {
        let (sy, cy) = (f64::from(self.yaw).sin(), f64::from(self.yaw).cos());
        let (sp, cp) = (f64::from(self.pitch).sin(), f64::from(self.pitch).cos());
        let y = cp * v[1] + sp * v[2];
        let z = -sp * v[1] + cp * v[2];
        [cy * v[0] - sy * z, y, sy * v[0] + cy * z]
    }
}

/// How colours of the second viewing are placed in the drawing, and back.
#[derive(Clone, Copy)]
pub struct Placing<'a> {
    /// The space drawn in.
    pub space: BodySpace,
    /// The second viewing.
    pub seen: &'a ResponseSpace,
}

impl Placing<'_> {
    /// The drawn point of colour `c` (module doc).
    pub fn place(&self, c: &[f64; 3]) -> [f64; 3] {
        match self.space {
            BodySpace::Response => *c,
            BodySpace::Lab => {
                let [l, a, b] = self.seen.xyz_of(c).to_lab(self.seen.white).0;
                [a, l, b]
            }
        }
    }

    /// The colour drawn at `p`: the inverse of [`Placing::place`].
    pub fn colour_at(&self, p: [f64; 3]) -> [f64; 3] {
        match self.space {
            BodySpace::Response => p,
            BodySpace::Lab => {
                let xyz: Xyz = Lab([p[1], p[0], p[2]]).to_xyz(self.seen.white);
                let c = self.seen.colour_of_xyz(xyz);
                [c[0], c[1], c[2]]
            }
        }
    }

    /// The fill of colour `c`, shaded by `shade` ∈ [0, 1].
    pub fn fill(&self, c: &[f64; 3], shade: f64) -> Color32 {
        display(self.seen.linear_srgb_of(c).0, shade)
    }

    /// The axes' names, in drawing order x, y, z.
    pub fn axis_names(&self) -> [String; 3] {
        match self.space {
            BodySpace::Response => {
                let labels = &self.seen.effective.labels;
                [0, 1, 2].map(|k| labels.get(k).cloned().unwrap_or_default())
            }
            BodySpace::Lab => ["a*".into(), "L*".into(), "b*".into()],
        }
    }
}

/// A linear-sRGB colour encoded for the screen, shaded and clipped.
pub fn display(c: [f64; 3], shade: f64) -> Color32 {
    let [r, g, b] = c.map(|v| (srgb_encode((v * shade).clamp(0.0, 1.0)) * 255.0).round() as u8);
    Color32::from_rgb(r, g, b)
}

/// Where the drawing sits on screen: its centre, scale and turn.
pub struct Frame {
    centre: [f64; 3],
    scale: f64,
    middle: Pos2,
    turn: Turn,
}

impl Frame {
    /// Centred on the mean of `centred` (the body's drawn vertices), scaled so that every point
    /// of `centred` and `also` (the solid's, when it is shown) fits in `rect`, times `zoom`.
    pub fn of(
        centred: &[[f64; 3]],
        also: &[[f64; 3]],
        rect: Rect,
        turn: Turn,
        zoom: f32,
    ) -> Option<Frame> {
        let n = centred.len();
        if n == 0 {
            return None;
        }
        let centre = [0, 1, 2].map(|k| centred.iter().map(|v| v[k]).sum::<f64>() / n as f64);
        let reach = centred
            .iter()
            .chain(also)
            .map(|v| {
                (0..3)
                    .map(|k| (v[k] - centre[k]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0_f64, f64::max)
            .max(1e-12);
        Some(Frame {
            centre,
            scale: 0.45 * f64::from(rect.width().min(rect.height())) / reach * f64::from(zoom),
            middle: rect.center(),
            turn,
        })
    }

    /// A drawn point's place on screen and its depth (towards the viewer).
    pub fn project(&self, c: &[f64; 3]) -> (Pos2, f64) {
        let v = self.turn.apply([0, 1, 2].map(|k| c[k] - self.centre[k]));
        (
            self.middle + Vec2::new((v[0] * self.scale) as f32, (-v[1] * self.scale) as f32),
            v[2],
        )
    }

    /// The drawn point under screen point `p` at `depth` (0: the plane through the centre).
    pub fn unproject(&self, p: Pos2, depth: f64) -> [f64; 3] {
        let d = p - self.middle;
        let v = self.turn.undo([
            f64::from(d.x) / self.scale,
            -f64::from(d.y) / self.scale,
            depth,
        ]);
        [0, 1, 2].map(|k| v[k] + self.centre[k])
    }

    /// The turn.
    pub fn turn(&self) -> Turn {
        self.turn
    }
}

/// The body's faces, far to near (module doc); flat bodies also get their vertices as dots.
pub fn faces(
    painter: &Painter,
    body: &MismatchBody,
    drawn: &[[f64; 3]],
    frame: &Frame,
    at: &Placing,
) {
    let projected: Vec<(Pos2, f64)> = drawn.iter().map(|v| frame.project(v)).collect();
    let convex = body.dimension == 3 && at.space == BodySpace::Response;
    let mut order: Vec<(f64, usize, f64)> = Vec::with_capacity(body.faces.len());
    for (i, f) in body.faces.iter().enumerate() {
        let [a, b, c] = f.map(|i| projected[i].0);
        // The turned normal's z from the screen-space winding (y points down on screen).
        let facing = f64::from((b - a).x * (c - a).y - (b - a).y * (c - a).x);
        if convex && facing >= 0.0 {
            continue;
        }
        let depth = f.iter().map(|&v| projected[v].1).sum::<f64>() / 3.0;
        let area = f64::from((b - a).length() * (c - a).length()).max(1e-9);
        order.push((depth, i, 0.55 + 0.45 * (facing.abs() / area).min(1.0)));
    }
    order.sort_by(|x, y| x.0.total_cmp(&y.0));
    // One mesh (no per-polygon anti-aliasing: its mitred edges spike on the many thin triangles
    // of a smooth body).
    let mut mesh = egui::Mesh::default();
    for (_, i, shade) in order {
        let f = body.faces[i];
        let centroid = [0, 1, 2].map(|k| f.iter().map(|&v| body.vertices[v][k]).sum::<f64>() / 3.0);
        let colour = at.fill(&centroid, shade);
        let base = mesh.vertices.len() as u32;
        for v in f {
            mesh.colored_vertex(projected[v].0, colour);
        }
        mesh.add_triangle(base, base + 1, base + 2);
    }
    painter.add(Shape::mesh(mesh));
    if body.dimension < 3 {
        for p in &projected {
            painter.circle_filled(p.0, 3.0, Color32::WHITE);
        }
    }
}

/// The outline of the drawn points on screen: the convex hull of their projections (Andrew's
/// monotone chain), as a faint closed line. For a convex solid that is its silhouette; in CIELAB,
/// where the solid's image is not convex, it is the hull around it.
pub fn outline(painter: &Painter, drawn: &[[f64; 3]], frame: &Frame) {
    let mut p: Vec<Pos2> = drawn.iter().map(|v| frame.project(v).0).collect();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return;
    }
    let cross = |o: Pos2, a: Pos2, b: Pos2| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    let mut hull: Vec<Pos2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let points: Box<dyn Iterator<Item = &Pos2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in points {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    painter.add(Shape::closed_line(
        hull,
        Stroke::new(1.5, Color32::from_white_alpha(110)),
    ));
}

/// Three short axes in the corner of `rect`, turned with the view and named.
pub fn axes(painter: &Painter, rect: Rect, turn: Turn, names: &[String; 3]) {
    let origin = rect.left_bottom() + Vec2::new(44.0, -44.0);
    let colours = [
        Color32::from_rgb(230, 110, 110),
        Color32::from_rgb(110, 210, 110),
        Color32::from_rgb(120, 150, 240),
    ];
    for k in 0..3 {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let v = turn.apply(e);
        let tip = origin + Vec2::new(v[0] as f32, -v[1] as f32) * 32.0;
        painter.line_segment([origin, tip], Stroke::new(1.5, colours[k]));
        painter.text(
            origin + (tip - origin) * 1.3,
            egui::Align2::CENTER_CENTER,
            &names[k],
            egui::FontId::proportional(13.0),
            colours[k],
        );
    }
}
