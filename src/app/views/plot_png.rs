//! PNG export of a plot: its SVG ([`crate::core::figure::svg_file::to_svg`]) rasterised by resvg.
//!
//! The text is set in egui's own built-in fonts, handed to resvg's font database, so the PNG
//! needs no system fonts and looks the same on every machine. Written through
//! [`PartialFile`](crate::core::partial_file::PartialFile): a failure leaves nothing behind.

use crate::core::error::{Error, Result};
use crate::core::figure::data::Figure;
use crate::core::figure::svg_file::{to_svg, DEFAULT_HEIGHT_PX, DEFAULT_WIDTH_PX};
use crate::core::partial_file::write_bytes;
use std::path::Path;
use std::sync::Arc;

/// Pixels per SVG pixel in the PNG (2: sharp on a high-density screen or a projector).
pub const SCALE: f32 = 2.0;

/// A font database of egui's built-in fonts, with its proportional font as "sans-serif".
fn fonts() -> Arc<resvg::usvg::fontdb::Database> {
    let mut db = resvg::usvg::fontdb::Database::new();
    let defs = egui::FontDefinitions::default();
    for data in defs.font_data.values() {
        db.load_font_data(data.font.to_vec());
    }
    let family = db
        .faces()
        .find_map(|f| f.families.first().map(|(name, _)| name.clone()));
    if let Some(family) = family {
        db.set_sans_serif_family(family);
    }
    Arc::new(db)
}

/// The PNG bytes of `figure` at [`SCALE`] × the SVG's default size.
pub fn render_png(figure: &Figure) -> Result<Vec<u8>> {
    let svg = to_svg(figure, DEFAULT_WIDTH_PX, DEFAULT_HEIGHT_PX);
    let options = resvg::usvg::Options {
        fontdb: fonts(),
        font_family: "sans-serif".into(),
        ..Default::default()
    };
    let bad = |why: String| Error::BadArgument(format!("cannot render the plot: {why}"));
    let tree = resvg::usvg::Tree::from_str(&svg, &options).map_err(|e| bad(e.to_string()))?;
    let (w, h) = (
        (DEFAULT_WIDTH_PX as f32 * SCALE) as u32,
        (DEFAULT_HEIGHT_PX as f32 * SCALE) as u32,
    );
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h)
        .ok_or_else(|| bad("no memory for the picture".into()))?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(SCALE, SCALE),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| bad(e.to_string()))
}

/// Writes `figure` as a PNG file.
pub fn write_png(figure: &Figure, path: &Path) -> Result<()> {
    write_bytes(path, &render_png(figure)?)
}
