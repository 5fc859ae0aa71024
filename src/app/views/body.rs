//! The Mismatch body view: the pick's metamer mismatch body as a polytope you can turn, a click
//! inside it for the metamer that lands there (solved by the paper's cycle with the 6-channel
//! target), and a spectroscope strip of the pick's spectrum and that metamer.
//!
//! Drawing: the body's vertices (colours under the second viewing, read as linear RGB: x = R,
//! y = G, z = B) are centred, turned by yaw about the vertical axis and pitch about the
//! horizontal, and projected orthographically. The body is convex, so the faces turned towards
//! the viewer (rotated normal with z > 0) never overlap and need no depth sort; each is filled
//! with its own colour (its centroid's RGB, clipped and sRGB-encoded), shaded by how squarely it
//! faces the viewer. A click is read as the point of the screen plane through the body's centre.

use crate::app::state::command::Command;
use crate::app::state::session::Session;
use crate::core::image::slices::wavelength_colour;
use crate::core::metamers::body::{BodyStatus, MismatchBody};
use crate::core::spectra::srgb::srgb_encode;
use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Vec2};
use egui_plot::{Legend, Line, Plot, PlotPoints};

/// The turn of the view: yaw about the vertical axis, then pitch about the horizontal.
#[derive(Debug, Clone, Copy)]
pub struct Turn {
    /// Radians.
    pub yaw: f32,
    /// Radians.
    pub pitch: f32,
}

impl Turn {
    /// A direction or offset of the colour space in view coordinates (x right, y up, z towards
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

/// Where the body sits on screen: its centre, scale and turn.
pub struct Frame {
    centre: [f64; 3],
    scale: f64,
    middle: Pos2,
    turn: Turn,
}

impl Frame {
    /// Fits `body` into `rect`.
    pub fn of(body: &MismatchBody, rect: Rect, turn: Turn) -> Option<Frame> {
        let n = body.vertices.len();
        if n == 0 {
            return None;
        }
        let centre = [0, 1, 2].map(|k| body.vertices.iter().map(|v| v[k]).sum::<f64>() / n as f64);
        let reach = body
            .vertices
            .iter()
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
            scale: 0.45 * f64::from(rect.width().min(rect.height())) / reach,
            middle: rect.center(),
            turn,
        })
    }

    /// A colour's place on screen and its depth.
    pub fn project(&self, c: &[f64; 3]) -> (Pos2, f64) {
        let v = self.turn.apply([0, 1, 2].map(|k| c[k] - self.centre[k]));
        (
            self.middle + Vec2::new((v[0] * self.scale) as f32, (-v[1] * self.scale) as f32),
            v[2],
        )
    }

    /// The colour under a screen point, on the plane through the centre facing the viewer.
    pub fn unproject(&self, p: Pos2) -> [f64; 3] {
        let d = p - self.middle;
        let v = self.turn.undo([
            f64::from(d.x) / self.scale,
            -f64::from(d.y) / self.scale,
            0.0,
        ]);
        [0, 1, 2].map(|k| v[k] + self.centre[k])
    }
}

fn display(c: [f64; 3], shade: f64) -> Color32 {
    let [r, g, b] = c.map(|v| (srgb_encode((v * shade).clamp(0.0, 1.0)) * 255.0).round() as u8);
    Color32::from_rgb(r, g, b)
}

/// The view.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    ui.heading("Metamer mismatch body");
    let reflectance = session.setup.as_ref().is_ok_and(|s| {
        matches!(
            s.space.mode,
            crate::core::spectra::space::Mode::Reflectance { .. }
        )
    });
    ui.horizontal(|ui| {
        let view = &mut session.saved.view;
        if reflectance {
            ui.label("seen under")
                .on_hover_text("the second viewing: the same observer under this illuminant (shared with the Mismatch view)");
            egui::ComboBox::from_id_salt("body_illuminant")
                .selected_text(view.mismatch_illuminant.clone())
                .show_ui(ui, |ui| {
                    for name in ["f11", "a", "f2", "f7", "e", "d65"] {
                        ui.selectable_value(&mut view.mismatch_illuminant, name.to_string(), name);
                    }
                });
        } else {
            ui.label("seen by")
                .on_hover_text("the second viewing: lights are seen by this observer or camera (shared with the Mismatch view)");
            egui::ComboBox::from_id_salt("body_observer")
                .selected_text(view.mismatch_observer.clone())
                .show_ui(ui, |ui| {
                    for name in ["sigma-sd-merrill", "lms", "cie1931-rgb", "srgb"] {
                        ui.selectable_value(&mut view.mismatch_observer, name.to_string(), name);
                    }
                });
        }
    });
    let b = &session.body;
    if let Some(e) = &b.error {
        ui.colored_label(Color32::from_rgb(200, 60, 60), format!("no body: {e}"));
    }
    let Some((body, coarse)) = b.shown.clone() else {
        if b.busy() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("computing the mismatch body…");
            });
        } else if b.error.is_none() {
            ui.label("Pick a pixel to see the colours its metamers take under the second viewing.");
        }
        return;
    };
    if body.status != BodyStatus::Ok {
        // The CLI's own sentence for the same body.
        if let Ok(setup) = &session.setup {
            let why = crate::core::metamers::body_record::reason(&body, setup).unwrap_or_default();
            ui.label(format!("mismatch body: {why}"));
        }
        return;
    }
    ui.label(format!(
        "mismatch body: {} vertices, volume {:.4e}, {} support programmes, {:.0} ms{}",
        body.vertices.len(),
        body.volume,
        body.directions,
        body.elapsed.as_secs_f64() * 1e3,
        if coarse {
            " (coarse; refining…)".to_string()
        } else if body.refined() {
            format!(", exact to {:.0e} of its size", crate::core::metamers::body::DEFAULT_TOLERANCE)
        } else {
            format!(", {} facets unchecked", body.unverified_facets)
        }
    ))
    .on_hover_text("every colour the metamers of the pick take under the second viewing: drag to turn it, click inside for the metamer that lands there");
    let side = ui.available_width().min(420.0);
    let (rect, response) = ui.allocate_exact_size(Vec2::splat(side), Sense::click_and_drag());
    let turn = Turn {
        yaw: session.body.yaw,
        pitch: session.body.pitch,
    };
    if response.dragged() {
        let d = response.drag_delta();
        session.body.yaw += d.x * 0.01;
        session.body.pitch = (session.body.pitch + d.y * 0.01).clamp(-1.5, 1.5);
        ui.ctx().request_repaint();
    }
    let Some(frame) = Frame::of(&body, rect, turn) else {
        return;
    };
    if response.clicked() {
        if let Some(p) = response.interact_pointer_pos() {
            out.push(Command::BodyPoint(frame.unproject(p)));
        }
    }
    session.body.drawn_at = Some(rect);
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, Color32::from_gray(30));
    let projected: Vec<(Pos2, f64)> = body.vertices.iter().map(|v| frame.project(v)).collect();
    // One mesh of the front faces (no per-polygon anti-aliasing: its mitred edges spike on the
    // many thin triangles of a smooth body).
    let mut mesh = egui::Mesh::default();
    for f in &body.faces {
        let [a, b, c] = f.map(|i| projected[i].0);
        // The rotated normal's z from the screen-space winding (y points down on screen).
        let facing = f64::from((b - a).x * (c - a).y - (b - a).y * (c - a).x);
        if facing >= 0.0 && body.dimension == 3 {
            continue;
        }
        let centroid = [0, 1, 2].map(|k| f.iter().map(|&i| body.vertices[i][k]).sum::<f64>() / 3.0);
        let area = f64::from((b - a).length() * (c - a).length()).max(1e-9);
        let shade = 0.55 + 0.45 * (facing.abs() / area).min(1.0);
        let colour = display(centroid, shade);
        let base = mesh.vertices.len() as u32;
        for p in [a, b, c] {
            mesh.colored_vertex(p, colour);
        }
        mesh.add_triangle(base, base + 1, base + 2);
    }
    painter.add(Shape::mesh(mesh));
    if body.dimension < 3 {
        for p in &projected {
            painter.circle_filled(p.0, 3.0, Color32::WHITE);
        }
    }
    let marker = |c: &[f64; 3], colour: Color32| {
        let (p, _) = frame.project(c);
        painter.circle_stroke(p, 6.0, Stroke::new(2.0, colour));
    };
    if let Some(c) = crate::app::jobs::body::pick_colour(session) {
        marker(&c, Color32::WHITE);
    }
    if let Some(c) = session.body.point {
        marker(&c, Color32::from_rgb(255, 200, 0));
    }
    ui.label(
        "white ring: the pick's own reconstruction (once converged); yellow: the point clicked",
    );
    metamer_panel(ui, session);
}

/// The clicked point's metamer: its status, the two spectra and the spectroscope strip.
fn metamer_panel(ui: &mut egui::Ui, session: &Session) {
    let b = &session.body;
    if b.metamer_job.is_some() {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("solving for the metamer at the point…");
        });
        return;
    }
    let Some(result) = &b.metamer else {
        return;
    };
    let solution = match result {
        Ok(s) => s,
        Err(e) => {
            ui.label(format!("no metamer at the point: {e}"));
            return;
        }
    };
    let status = solution.status;
    ui.label(match status {
        crate::core::solve::Status::Converged => format!(
            "converged in {} steps: one spectrum has the pick's colour and the point's (residual {:.2e})",
            solution.steps, solution.residual
        ),
        crate::core::solve::Status::Infeasible => format!(
            "infeasible: no allowed spectrum has both colours — the point is outside the body (distance {:.3e})",
            solution.reachability.as_ref().map_or(f64::NAN, |r| r.distance)
        ),
        s => format!("{}: residual {:.2e} after {} steps", s.name(), solution.residual, solution.steps),
    });
    let Some(live) = &session.live else {
        return;
    };
    let Ok(setup) = &session.setup else {
        return;
    };
    let grid = setup.settings.grid;
    let line = |values: &[f64]| -> PlotPoints<'static> {
        values
            .iter()
            .enumerate()
            .map(|(i, v)| [grid.wavelength_nm(i), *v])
            .collect()
    };
    Plot::new("body_metamer")
        .height(160.0)
        .legend(Legend::default())
        .x_axis_label("wavelength, nm")
        .show(ui, |p| {
            p.line(Line::new("the pick's spectrum", line(&live.state.values)));
            p.line(Line::new(
                "the metamer at the point",
                line(&solution.values),
            ));
        });
    ui.label("spectroscope: each spectrum dispersed as a prism shows it")
        .on_hover_text("each wavelength in its own colour, as bright as the spectrum is there: the same colour, different light");
    for values in [&live.state.values, &solution.values] {
        strip(ui, values, &grid);
    }
}

/// One spectrum dispersed: a band per sample in its wavelength's colour, scaled by its value.
fn strip(ui: &mut egui::Ui, values: &[f64], grid: &crate::core::spectra::WavelengthGrid) {
    let (rect, _) = ui.allocate_exact_size(
        Vec2::new(ui.available_width().min(420.0), 18.0),
        Sense::hover(),
    );
    let peak = values.iter().copied().fold(0.0_f64, f64::max).max(1e-12);
    let w = rect.width() / values.len().max(1) as f32;
    let painter = ui.painter_at(rect);
    for (i, v) in values.iter().enumerate() {
        let c = wavelength_colour(grid.wavelength_nm(i)).map(f64::from);
        let band = Rect::from_min_size(
            rect.min + Vec2::new(i as f32 * w, 0.0),
            Vec2::new(w + 0.5, rect.height()),
        );
        painter.rect_filled(band, 0.0, display(c, (v / peak).max(0.0)));
    }
}
