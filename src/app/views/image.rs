//! The image view: zoom and pan, a pixel readout, click to pick, drag to select a region, and the
//! selection and the region's unconverged pixels drawn over the image.
//!
//! Coordinate spaces are named: `pos_in_image` is in image pixels (x right, y down, (0, 0) the
//! top-left corner of the first pixel), `pos_in_ui` in egui points; [`Transform`] maps between them.

use crate::app::state::command::Command;
use crate::app::state::session::{Selection, Session};
use crate::core::image::pixel::PixelRect;
use egui::{Color32, ColorImage, Pos2, Rect, Sense, Stroke, StrokeKind, TextureHandle, Vec2};

/// Image pixels ↔ UI points: `pos_in_ui = origin + scale · pos_in_image`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Where image (0, 0) is, in UI points.
    pub origin: Pos2,
    /// UI points per image pixel.
    pub scale: f32,
}

impl Transform {
    /// The UI point of an image position.
    pub fn ui_from_image(&self, pos_in_image: Vec2) -> Pos2 {
        self.origin + pos_in_image * self.scale
    }

    /// The image position under a UI point.
    pub fn image_from_ui(&self, pos_in_ui: Pos2) -> Vec2 {
        (pos_in_ui - self.origin) / self.scale
    }
}

/// A texture made from data of a given generation; remade only when the generation changes.
#[derive(Default)]
pub struct CachedTexture {
    key: Option<u64>,
    handle: Option<TextureHandle>,
}

impl CachedTexture {
    /// The texture for `key`, made by `make` if the cached one is for another key.
    pub fn get(
        &mut self,
        ctx: &egui::Context,
        name: &str,
        key: u64,
        make: impl FnOnce() -> egui::ImageData,
    ) -> &TextureHandle {
        if self.key != Some(key) || self.handle.is_none() {
            self.handle = Some(ctx.load_texture(name, make(), egui::TextureOptions::NEAREST));
            self.key = Some(key);
        }
        self.handle.as_ref().expect("just set")
    }
}

/// Zoom, pan and the textures of the image view.
#[derive(Default)]
pub struct ImageView {
    /// UI points per pixel chosen by the user; `None` fits the image to the view.
    zoom: Option<f32>,
    /// The image position shown at the view's centre, when zoomed.
    centre_in_image: Vec2,
    drag_from_in_image: Option<Vec2>,
    texture: CachedTexture,
    failures: CachedTexture,
    /// The transform of the last frame (tests use it to click on a pixel).
    pub last_transform: Option<Transform>,
}

impl ImageView {
    /// Back to "fit", e.g. for a new image.
    pub fn reset(&mut self) {
        self.zoom = None;
        self.drag_from_in_image = None;
    }

    /// Draws the image alone (no interaction) into `rect`, fitted; for the slices view.
    pub fn paint_fitted(&mut self, ui: &egui::Ui, session: &Session, rect: Rect) {
        let image = &session.image;
        let tex = self.texture_for(ui.ctx(), session);
        let scale = (rect.width() / image.width as f32).min(rect.height() / image.height as f32);
        let size = Vec2::new(image.width as f32, image.height as f32) * scale;
        let r = Rect::from_center_size(rect.center(), size);
        ui.painter().image(
            tex.id(),
            r,
            Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
            Color32::WHITE,
        );
    }

    fn texture_for(&mut self, ctx: &egui::Context, session: &Session) -> TextureHandle {
        // The display image was made off the UI thread; here it is only uploaded, once.
        // (Shared, not copied: the session's display image is the texture's data.)
        let display = session.display.clone();
        self.texture
            .get(ctx, "image", session.image_generation, || display.into())
            .clone()
    }

    /// The view: toolbar, image, overlays and readout.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session, out: &mut Vec<Command>) {
        let image = &session.image;
        ui.horizontal(|ui| {
            ui.strong("Image");
            if ui
                .button("Fit")
                .on_hover_text("Fit the whole image into the view")
                .clicked()
            {
                self.reset();
            }
            if ui
                .button("1:1")
                .on_hover_text("One screen pixel per image pixel")
                .clicked()
            {
                self.zoom = Some(1.0);
                self.centre_in_image = Vec2::new(image.width as f32, image.height as f32) / 2.0;
            }
            ui.weak("click: pick · drag: region · scroll: zoom · right-drag: pan");
        });
        let readout_h = 3.0 * ui.text_style_height(&egui::TextStyle::Body);
        let size = Vec2::new(
            ui.available_width(),
            (ui.available_height() - readout_h).max(120.0),
        );
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        response
            .widget_info(|| egui::WidgetInfo::labeled(egui::WidgetType::Image, true, "image view"));
        let img_size = Vec2::new(image.width as f32, image.height as f32);
        let fit = (rect.width() / img_size.x).min(rect.height() / img_size.y);
        let scale = self.zoom.unwrap_or(fit);
        let centre = if self.zoom.is_some() {
            self.centre_in_image
        } else {
            img_size / 2.0
        };
        let t = Transform {
            origin: rect.center() - centre * scale,
            scale,
        };

        // Zoom about the pointer, pan with the secondary or middle button.
        if let Some(pointer) = response.hover_pos() {
            let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let factor = pinch * (scroll * 0.002).exp();
            if (factor - 1.0).abs() > 1e-4 {
                let under = t.image_from_ui(pointer);
                let new_scale = (scale * factor).clamp(fit.min(1.0) * 0.5, 64.0);
                self.zoom = Some(new_scale);
                // Keep the pixel under the pointer where it is.
                self.centre_in_image = under - (pointer - rect.center()) / new_scale;
            }
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            self.zoom = Some(scale);
            self.centre_in_image = centre - response.drag_delta() / scale;
        }

        let pixel_at = |pos_in_ui: Pos2| -> Option<(usize, usize)> {
            let p = t.image_from_ui(pos_in_ui);
            (p.x >= 0.0 && p.y >= 0.0 && p.x < img_size.x && p.y < img_size.y)
                .then_some((p.x as usize, p.y as usize))
        };
        if response.drag_started_by(egui::PointerButton::Primary) {
            // From where the button went down, not where the drag was recognised.
            self.drag_from_in_image = ui
                .input(|i| i.pointer.press_origin())
                .or(response.interact_pointer_pos())
                .map(|p| t.image_from_ui(p));
        }
        if response.drag_stopped_by(egui::PointerButton::Primary) {
            if let (Some(a), Some(b)) = (
                self.drag_from_in_image.take(),
                response.interact_pointer_pos().map(|p| t.image_from_ui(p)),
            ) {
                if let Some(r) = rect_between(a, b, img_size) {
                    if r.width >= 2 || r.height >= 2 {
                        out.push(Command::SelectRegion(r));
                    } else {
                        out.push(Command::Pick { x: r.x, y: r.y });
                    }
                }
            }
        } else if response.clicked() {
            if let Some((x, y)) = response.interact_pointer_pos().and_then(pixel_at) {
                out.push(Command::Pick { x, y });
            }
        }

        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(24));
        let tex = self.texture_for(ui.ctx(), session);
        let image_rect = Rect::from_min_max(t.ui_from_image(Vec2::ZERO), t.ui_from_image(img_size));
        let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
        painter.image(tex.id(), image_rect, uv, Color32::WHITE);

        // The region's unconverged pixels, in magenta.
        if let (Selection::Region(_), Some(region)) = (session.selection, &session.region) {
            if region.outcomes.iter().any(|o| o.failed()) {
                let region = region.clone();
                let fail_tex = self
                    .failures
                    .get(ui.ctx(), "failures", session.region_generation, || {
                        let px: Vec<Color32> = region
                            .outcomes
                            .iter()
                            .map(|o| {
                                if o.failed() {
                                    Color32::from_rgba_unmultiplied(255, 0, 255, 150)
                                } else {
                                    Color32::TRANSPARENT
                                }
                            })
                            .collect();
                        ColorImage::new([region.rect.width, region.rect.height], px).into()
                    })
                    .clone();
                let r = session.region.as_ref().expect("checked").rect;
                let fr = Rect::from_min_max(
                    t.ui_from_image(Vec2::new(r.x as f32, r.y as f32)),
                    t.ui_from_image(Vec2::new((r.x + r.width) as f32, (r.y + r.height) as f32)),
                );
                painter.image(fail_tex.id(), fr, uv, Color32::WHITE);
            }
        }

        let sel = Stroke::new(2.0, Color32::from_rgb(255, 230, 0));
        match session.selection {
            Selection::Pixel { x, y } => {
                let c = t.ui_from_image(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
                painter.circle_stroke(c, 7.0, Stroke::new(3.0, Color32::BLACK));
                painter.circle_stroke(c, 7.0, sel);
                painter.line_segment([c - Vec2::X * 12.0, c - Vec2::X * 4.0], sel);
                painter.line_segment([c + Vec2::X * 4.0, c + Vec2::X * 12.0], sel);
            }
            Selection::Region(r) => {
                let rr = Rect::from_min_max(
                    t.ui_from_image(Vec2::new(r.x as f32, r.y as f32)),
                    t.ui_from_image(Vec2::new((r.x + r.width) as f32, (r.y + r.height) as f32)),
                );
                painter.rect_stroke(rr, 0.0, sel, StrokeKind::Outside);
            }
            Selection::None => {}
        }
        if let (Some(a), true) = (
            self.drag_from_in_image,
            response.dragged_by(egui::PointerButton::Primary),
        ) {
            if let Some(p) = response.interact_pointer_pos() {
                let rr = Rect::from_two_pos(t.ui_from_image(a), p);
                painter.rect_stroke(
                    rr,
                    0.0,
                    Stroke::new(1.0, Color32::WHITE),
                    StrokeKind::Middle,
                );
            }
        }
        self.last_transform = Some(t);

        // The readout of the pixel under the pointer.
        let hovered = response.hover_pos().and_then(pixel_at);
        readout_ui(ui, session, hovered);
    }
}

/// The whole pixels between two image positions, clipped to the image.
fn rect_between(a: Vec2, b: Vec2, size: Vec2) -> Option<PixelRect> {
    let clamp = |v: Vec2| v.clamp(Vec2::ZERO, size);
    let (a, b) = (clamp(a), clamp(b));
    let (x0, y0) = (a.x.min(b.x).floor(), a.y.min(b.y).floor());
    let (x1, y1) = (a.x.max(b.x).ceil(), a.y.max(b.y).ceil());
    let (x0, y0) = (x0.min(size.x - 1.0), y0.min(size.y - 1.0));
    Some(PixelRect {
        x: x0 as usize,
        y: y0 as usize,
        width: ((x1 - x0) as usize).max(1),
        height: ((y1 - y0) as usize).max(1),
    })
}

/// The readout under the image: the pixel under the pointer, or else the picked pixel (so the
/// pick's numbers stay in view while the pointer is elsewhere), or else the image's size.
fn readout_ui(ui: &mut egui::Ui, session: &Session, hovered: Option<(usize, usize)>) {
    let picked = match session.selection {
        crate::app::state::session::Selection::Pixel { x, y } => Some((x, y)),
        _ => None,
    };
    let text = match (hovered, picked) {
        (Some((x, y)), _) => format!("pointer {}", pixel_text(session, x, y)),
        (None, Some((x, y))) => format!("pick {}", pixel_text(session, x, y)),
        (None, None) => format!(
            "{} · {}×{} · hover for a pixel readout",
            session.image.name, session.image.width, session.image.height
        ),
    };
    ui.label(egui::RichText::new(text).monospace());
}

/// One pixel's readout: where, the scene patch, the file's value and the solver's target.
fn pixel_text(session: &Session, x: usize, y: usize) -> String {
    let image = &session.image;
    let file = image.file_value(x, y).unwrap_or([f64::NAN; 3]);
    let file = match image.encoding() {
        crate::core::image::linear::Encoding::Srgb { .. } => {
            format!("file RGB {:.0}, {:.0}, {:.0}", file[0], file[1], file[2])
        }
        crate::core::image::linear::Encoding::LinearFloat => {
            format!("file RGB {:.4}, {:.4}, {:.4}", file[0], file[1], file[2])
        }
    };
    let target = match (&session.setup, image.pixel(x, y)) {
        (Ok(setup), Some(p)) => {
            let t = setup.space.target_from_linear_srgb(p);
            format!(
                "target ({}) {}",
                setup.settings.response,
                t.0.iter()
                    .map(|v| format!("{v:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
        _ => String::new(),
    };
    let patch = session
        .scene
        .as_ref()
        .and_then(|s| s.patch_at(x, y))
        .map(|p| format!(" · {}", p.name))
        .unwrap_or_default();
    format!("({x}, {y}){patch}\n{file} · {target}")
}
