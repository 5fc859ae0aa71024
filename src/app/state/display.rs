//! The display copy of an image: sRGB-encoded 8-bit, downsampled by a whole factor when it is
//! larger than a texture may be. Made once per image (in the loading job for a file; for the small
//! built-in scene, when it is switched to) and kept in the session beside the linear image the solver reads.

use crate::core::image::linear::LinearImage;
use egui::ColorImage;

/// The longest side of the displayed image. A larger image is shown downsampled by a whole factor
/// (picks still address its own pixels): a 4096×2048 photo would otherwise cost 32 MiB as a
/// ColorImage and as much again as a texture, more than its own 24 MiB of samples, for detail a
/// 1440-pixel window shows only when zoomed in.
pub const DISPLAY_MAX_SIDE: usize = 2048;

/// The display image of `image`, downsampled by a whole factor if it exceeds `max_side` (the GPU's
/// texture size) or [`DISPLAY_MAX_SIDE`]; only the pixels shown are converted.
pub fn display_image(image: &LinearImage, max_side: usize) -> ColorImage {
    let factor = image
        .width
        .max(image.height)
        .div_ceil(max_side.clamp(1, DISPLAY_MAX_SIDE))
        .max(1);
    let (w, h) = (image.width.div_ceil(factor), image.height.div_ceil(factor));
    let mut out = Vec::with_capacity(w * h * 4);
    for y in 0..h {
        for x in 0..w {
            let p = image.linear((y * factor) * image.width + x * factor);
            out.extend(crate::core::image::linear::display_srgb8(p));
            out.push(255);
        }
    }
    ColorImage::from_rgba_unmultiplied([w, h], &out)
}
