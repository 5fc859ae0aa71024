//! What the UI tests share: a harness on the real app, and input as a person makes it.
#![allow(dead_code)]

use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use metamer::app::jobs::job::Exec;
use metamer::app::state::session::Saved;
use metamer::app::{Explorer, StartOptions};

pub fn harness_with(exec: Exec, start: StartOptions) -> Harness<'static, Explorer> {
    let mut h = Harness::builder()
        .with_size([1440.0, 900.0])
        .build_eframe(move |cc| Explorer::new(&cc.egui_ctx, Saved::default(), exec, start));
    settle(&mut h);
    h
}

/// Runs frames until the UI is idle. Inline, that must happen (a repaint loop is a bug); with real
/// threads a worker may still be busy (a spinner, a progress bar), so a few frames are enough.
pub fn settle(h: &mut Harness<'_, Explorer>) {
    if h.state().exec == Exec::Inline {
        h.run();
    } else {
        let _ = h.run_ok();
    }
}

/// Steps a threaded harness until its image has loaded (at most 5 s).
pub fn wait_for_load(h: &mut Harness<'_, Explorer>) {
    for _ in 0..500 {
        if h.state().session.load_job.is_none() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
        h.step();
    }
}

pub fn harness() -> Harness<'static, Explorer> {
    harness_with(Exec::Inline, StartOptions::default())
}

/// The centre pixel of the scene patch called `name`.
pub fn patch_centre(h: &Harness<'_, Explorer>, name: &str) -> (usize, usize) {
    let scene = h.state().session.scene.clone().expect("built-in scene");
    let p = scene
        .patches
        .iter()
        .find(|p| p.name == name)
        .expect("patch");
    let (x, y, w, hh) = (p.rect.x, p.rect.y, p.rect.width, p.rect.height);
    (x + w / 2, y + hh / 2)
}

pub fn press(h: &mut Harness<'_, Explorer>, pos: Pos2, pressed: bool) {
    h.event(Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    });
}

/// A click on image pixel (x, y), as a mouse would make it.
pub fn click_pixel(h: &mut Harness<'_, Explorer>, x: usize, y: usize) {
    let pos = h
        .state()
        .ui_pos_of_pixel(x, y)
        .expect("the image was drawn");
    h.event(Event::PointerMoved(pos));
    h.step();
    press(h, pos, true);
    h.step();
    press(h, pos, false);
    settle(h);
}

/// A drag from pixel a to pixel b.
pub fn drag_pixels(h: &mut Harness<'_, Explorer>, a: (usize, usize), b: (usize, usize)) {
    let pa = h.state().ui_pos_of_pixel(a.0, a.1).unwrap();
    let pb = h.state().ui_pos_of_pixel(b.0, b.1).unwrap();
    h.event(Event::PointerMoved(pa));
    h.step();
    press(h, pa, true);
    h.step();
    for i in 1..=5 {
        h.event(Event::PointerMoved(pa + (pb - pa) * (i as f32 / 5.0)));
        h.step();
    }
    press(h, pb, false);
    settle(h);
}

pub fn out_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("metamer-ui-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A file dropped on the window, as the platform hands it over.
#[derive(Debug)]
pub struct Dropped(pub std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}
