//! The Mismatch body view: the pick's metamer mismatch body as a polytope you can turn and zoom,
//! in the second viewing's response space or in CIELAB, inside the outline of that viewing's
//! object-colour solid, with the pick's own reconstruction and the reference methods' answers
//! (from Compare) marked; a click inside, or a drag of the yellow point, gives the metamer that
//! lands there (solved by the paper's cycle with the 6-channel target, with its convergence), and
//! a spectroscope strip of the pick's spectrum and that metamer. Drawing: [`super::body_draw`];
//! the point's panel: [`super::body_metamer`].

use crate::app::state::body_state::BodySpace;
use crate::app::state::command::Command;
use crate::app::state::session::{Selection, Session};
use crate::app::views::body_draw::{axes, faces, outline, Frame, Placing, Turn};
use crate::core::metamers::body::{BodyStatus, MismatchBody};
use crate::core::spectra::space::ResponseSpace;
use egui::{Color32, Pos2, Sense, Stroke, Vec2};

/// How near (screen points) a press must be to the yellow point to drag it.
const GRAB: f32 = 10.0;

/// The view.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    ui.heading("Metamer mismatch body");
    controls(ui, session);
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
    .on_hover_text("every colour the metamers of the pick take under the second viewing (volume in the second viewing's response units): drag to turn it, scroll to zoom, click inside (or drag the yellow point) for the metamer that lands there");
    solid_line(ui, session);
    let Some(seen) = session.body.seen.clone() else {
        return;
    };
    canvas(ui, session, &body, &seen, out);
    crate::app::views::body_metamer::panel(ui, session, out);
}

/// The second viewing, the space drawn in, and whether to draw the solid.
fn controls(ui: &mut egui::Ui, session: &mut Session) {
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
                    for (name, what) in crate::core::spectra::builtin::ILLUMINANTS {
                        ui.selectable_value(&mut view.mismatch_illuminant, name.to_string(), *name)
                            .on_hover_text(*what);
                    }
                });
        } else {
            ui.label("seen by")
                .on_hover_text("the second viewing: lights are seen by this observer or camera (shared with the Mismatch view)");
            egui::ComboBox::from_id_salt("body_observer")
                .selected_text(view.mismatch_observer.clone())
                .show_ui(ui, |ui| {
                    for (name, what) in crate::core::spectra::builtin::RESPONSES {
                        ui.selectable_value(&mut view.mismatch_observer, name.to_string(), *name)
                            .on_hover_text(*what);
                    }
                });
        }
        let b = &mut session.body;
        ui.label("drawn in");
        egui::ComboBox::from_id_salt("body_space")
            .selected_text(match b.space {
                BodySpace::Response => "response space",
                BodySpace::Lab => "CIELAB",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut b.space, BodySpace::Response, "response space")
                    .on_hover_text("the second viewing's own channels (x, y, z = its three curves): the body is a convex polytope here");
                ui.selectable_value(&mut b.space, BodySpace::Lab, "CIELAB")
                    .on_hover_text("a*, L* (up), b* against the second viewing's white, through the response set's map to XYZ (exact for sets that are linear in XYZ): closer to how different the colours look");
            });
        ui.checkbox(&mut b.show_solid, "object-colour solid")
            .on_hover_text("the outline of every colour any allowed spectrum has under the second viewing (no colour fixed), and the view framed on it; scroll to zoom in on the body");
    });
}

/// The solid's own line: its volume, or why there is no outline.
fn solid_line(ui: &mut egui::Ui, session: &Session) {
    let b = &session.body;
    if !b.show_solid {
        return;
    }
    if b.solid_job.is_some() {
        ui.label("object-colour solid: computing…");
    } else if let Some(solid) = &b.solid {
        ui.label(match solid.status {
            BodyStatus::Ok => format!(
                "object-colour solid (outline): volume {:.4e}; the body fills {:.2} % of it",
                solid.volume,
                100.0 * b.shown.as_ref().map_or(0.0, |(s, _)| s.volume)
                    / solid.volume.max(f64::MIN_POSITIVE)
            ),
            BodyStatus::Unbounded => {
                "object-colour solid: unbounded (nothing bounds the spectra from above), no outline"
                    .into()
            }
            BodyStatus::Infeasible => "object-colour solid: empty".into(),
        });
    }
}

/// The drawing and its interaction: turn (drag), zoom (scroll), point (click, or drag it).
fn canvas(
    ui: &mut egui::Ui,
    session: &mut Session,
    body: &MismatchBody,
    seen: &ResponseSpace,
    out: &mut Vec<Command>,
) {
    let at = Placing {
        space: session.body.space,
        seen,
    };
    let drawn: Vec<[f64; 3]> = body.vertices.iter().map(|v| at.place(v)).collect();
    let solid: Vec<[f64; 3]> = match (&session.body.solid, session.body.show_solid) {
        (Some(s), true) if s.status == BodyStatus::Ok => {
            s.vertices.iter().map(|v| at.place(v)).collect()
        }
        _ => Vec::new(),
    };
    let side = ui.available_width().min(420.0);
    let (rect, response) = ui.allocate_exact_size(Vec2::splat(side), Sense::click_and_drag());
    if response.hovered() {
        // Taken from the input, so that the panel's scroll area does not scroll as well.
        let scroll = ui.input_mut(|i| std::mem::take(&mut i.smooth_scroll_delta.y));
        if scroll != 0.0 {
            let b = &mut session.body;
            b.zoom = (b.zoom * (scroll * 0.002).exp()).clamp(0.2, 200.0);
        }
    }
    let turn = Turn {
        yaw: session.body.yaw,
        pitch: session.body.pitch,
    };
    let Some(frame) = Frame::of(&drawn, &solid, rect, turn, session.body.zoom) else {
        return;
    };
    let point = session.body.point.map(|p| frame.project(&at.place(&p)));
    if response.drag_started() {
        let press = response.interact_pointer_pos();
        session.body.dragging_point =
            matches!((press, point), (Some(q), Some((p, _))) if q.distance(p) <= GRAB);
    }
    if response.dragged() {
        if let (true, Some(q), Some((_, depth))) = (
            session.body.dragging_point,
            response.interact_pointer_pos(),
            point,
        ) {
            // The point moves in the screen plane at its own depth.
            if response.drag_delta() != Vec2::ZERO {
                out.push(Command::BodyPoint(at.colour_at(frame.unproject(q, depth))));
            }
        } else {
            let d = response.drag_delta();
            session.body.yaw += d.x * 0.01;
            session.body.pitch = (session.body.pitch + d.y * 0.01).clamp(-1.5, 1.5);
        }
        ui.ctx().request_repaint();
    }
    if response.drag_stopped() {
        session.body.dragging_point = false;
    }
    if response.clicked() {
        if let Some(p) = response.interact_pointer_pos() {
            out.push(Command::BodyPoint(at.colour_at(frame.unproject(p, 0.0))));
        }
    }
    session.body.drawn_at = Some(rect);
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, Color32::from_gray(30));
    if !solid.is_empty() {
        outline(&painter, &solid, &frame);
    }
    faces(&painter, body, &drawn, &frame, &at);
    axes(&painter, rect, frame.turn(), &at.axis_names());
    let marker = |c: &[f64; 3], colour: Color32| {
        let (p, _) = frame.project(&at.place(c));
        painter.circle_stroke(p, 6.0, Stroke::new(2.0, colour));
    };
    if let Some(c) = crate::app::jobs::body::pick_colour(session) {
        marker(&c, Color32::WHITE);
    }
    if let Some(c) = session.body.point {
        marker(&c, Color32::from_rgb(255, 200, 0));
    }
    let methods = method_points(session, seen);
    let hover = response.hover_pos();
    let mut near: Option<String> = None;
    for (name, c, note) in &methods {
        let (p, _) = frame.project(&at.place(c));
        let colour = crate::app::views::palette::method_colour(name);
        let r = 4.0;
        painter.add(egui::Shape::convex_polygon(
            vec![
                p + Vec2::new(0.0, -r),
                p + Vec2::new(r, 0.0),
                p + Vec2::new(0.0, r),
                p + Vec2::new(-r, 0.0),
            ],
            colour,
            Stroke::new(1.0, Color32::BLACK),
        ));
        if hover.is_some_and(|h: Pos2| h.distance(p) <= 6.0) {
            near = Some(format!(
                "{name}: ({:.4}, {:.4}, {:.4}) under the second viewing{note}",
                c[0], c[1], c[2]
            ));
        }
    }
    if let Some(text) = near {
        response.on_hover_text(text);
    }
    ui.label(
        "white ring: the pick's own reconstruction (once converged); yellow: the point (click inside, or drag it); grey outline: the object-colour solid",
    );
    if !methods.is_empty() {
        ui.horizontal_wrapped(|ui| {
            ui.label("◆ the reference methods (from Compare):");
            for (name, _, note) in &methods {
                ui.colored_label(
                    crate::app::views::palette::method_colour(name),
                    format!("{name}{note}"),
                );
            }
        });
    } else if session.compare.shown.is_none() {
        ui.weak("open Compare for this pick to add the reference methods' answers");
    }
}

/// The reference methods' answers for this pick under the second viewing, when Compare has them
/// for the same pixel and the same colour (Compare works in one frame: reflectance under D65,
/// linear sRGB; under other settings its spectra are not metamers of this pick and are left out).
/// Each with a note when its spectrum leaves the constraint's bounds (such a point can lie outside
/// the body).
fn method_points(session: &Session, seen: &ResponseSpace) -> Vec<(String, [f64; 3], String)> {
    let (Some(shown), Some(live), Selection::Pixel { x, y }, Ok(setup)) = (
        &session.compare.shown,
        &session.live,
        session.selection,
        &session.setup,
    ) else {
        return Vec::new();
    };
    let c = &shown.comparison;
    let same = shown.pixel == (x, y)
        && c.wavelengths_nm == setup.settings.grid.wavelengths_nm()
        && c.target.0.len() == live.state.target.0.len()
        && c.target
            .0
            .iter()
            .zip(&live.state.target.0)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * (1.0 + b.abs()));
    if !same {
        return Vec::new();
    }
    let region = setup
        .system
        .constraint
        .linear_region(setup.system.grid())
        .ok();
    c.rows
        .iter()
        .filter(|r| r.values.len() == seen.grid().len())
        .map(|r| {
            let v = seen.achieved(&r.values).0;
            let outside = region.as_ref().is_some_and(|g| {
                r.values
                    .iter()
                    .zip(g.lower.iter().zip(&g.upper))
                    .any(|(s, (lo, hi))| *s < lo - 1e-9 || *s > hi + 1e-9)
            });
            let note = if outside {
                format!(
                    " (outside the constraint: {:.3}…{:.3})",
                    r.range.0, r.range.1
                )
            } else {
                String::new()
            };
            (r.method.clone(), [v[0], v[1], v[2]], note)
        })
        .collect()
}
