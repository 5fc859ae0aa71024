//! Writes the benchmark images: `cargo run --release --example bench_images -- DIR`
//! gives DIR/photo_4096x2048.png (8-bit) and DIR/photo_4096x2048.exr (float), the inputs of the
//! `/usr/bin/time -v` commands of docs/images.md, and prints their distinct-colour counts.

use metamer::core::image::distinct::{Palette, View};
use metamer::core::image::synthetic::{photo_like, photo_like_codes, photo_like_float};

fn main() {
    let dir = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/bench-images".into()),
    );
    std::fs::create_dir_all(&dir).expect("create the folder");
    let (w, h) = (4096, 2048);
    let png = dir.join("photo_4096x2048.png");
    image::RgbImage::from_raw(w as u32, h as u32, photo_like_codes(w, h, 6, 2019))
        .expect("sized")
        .save(&png)
        .expect("write the PNG");
    let img = photo_like(w, h, 6, 2019);
    let distinct = Palette::of(&img, View::whole(&img), false).len();
    println!(
        "{}: {} pixels, {} distinct colours",
        png.display(),
        w * h,
        distinct
    );
    let float = photo_like_float(w, h, 2019);
    let exr = dir.join("photo_4096x2048.exr");
    let flat: Vec<f32> = float.linear_pixels().flatten().collect();
    image::Rgb32FImage::from_raw(w as u32, h as u32, flat)
        .expect("sized")
        .save(&exr)
        .expect("write the EXR");
    println!("{}: {} pixels (float)", exr.display(), w * h);
}
