//! Writes the batch benchmark's input: `cargo run --release --example batch_colours -- DIR [N]`
//! gives DIR/colours.csv and DIR/colours.npy, the same N colours (default 20 000), the inputs of
//! `scripts/measure_batch.sh`. Seeded, so every run writes the same files: linear-sRGB-like
//! targets with each channel uniform in [0.02, 0.9), which S ≥ 0 reaches.

use metamer::core::export::batch_npz::{write_npy, ArrayData, NamedArray};
use rand::{Rng, SeedableRng};

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "target/batch".into()));
    let n: usize = args
        .next()
        .map_or(20_000, |s| s.parse().expect("N is a count"));
    std::fs::create_dir_all(&dir).expect("create the folder");
    let mut rng = rand::rngs::StdRng::seed_from_u64(2026);
    let colours: Vec<f64> = (0..n * 3)
        .map(|_| 0.02 + 0.88 * rng.random::<f64>())
        .collect();
    let csv: String = colours
        .chunks(3)
        .map(|c| format!("{},{},{}\n", c[0], c[1], c[2]))
        .collect();
    std::fs::write(dir.join("colours.csv"), csv).expect("write the CSV");
    let array = NamedArray {
        name: "colours".into(),
        shape: vec![n as u64, 3],
        data: ArrayData::F64(colours),
    };
    write_npy(&dir.join("colours.npy"), &array).expect("write the .npy");
    println!(
        "{}: {n} colours as colours.csv and colours.npy",
        dir.display()
    );
}
