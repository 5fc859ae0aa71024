//! Writes a noisy 8-bit sRGB PNG (every pixel a pseudo-random colour), a worst case for solving a
//! region: almost every pixel is a distinct colour. Used by `scripts/measure_ui.sh`.
//!
//! `cargo run --release --example noise_image -- OUT.png [SIZE]`

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(out) = args.next() else {
        eprintln!("usage: noise_image OUT.png [SIZE]");
        std::process::exit(2);
    };
    let size: u32 = args.next().and_then(|s| s.parse().ok()).unwrap_or(512);
    let mut seed = 0x1234_5678u32;
    let mut next = move || {
        // A linear congruential generator (Numerical Recipes' constants): deterministic, no crate.
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (seed >> 24) as u8
    };
    let img = image::RgbImage::from_fn(size, size, |_, _| image::Rgb([next(), next(), next()]));
    if let Err(e) = img.save(&out) {
        eprintln!("noise_image: cannot write {out}: {e}");
        std::process::exit(1);
    }
}
