//! `metamer report`: the stress tables and the methods' CSV, Markdown and plots agree.

use super::common::*;

#[test]
fn report_writes_the_stress_tables() {
    let dir = std::env::temp_dir().join(format!("metamer-report-{}", std::process::id()));
    let o = metamer(&[
        "report",
        "--suite",
        "stress",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !dir.join("report.csv").exists(),
        "only the stress suite was asked for"
    );
    // The progress is one line, redrawn in place, ended once when every case has run.
    let e = stderr(&o);
    let progress: Vec<&str> = e.lines().filter(|l| l.contains("stress suite:")).collect();
    assert_eq!(progress.len(), 1, "{e}");
    let last = progress[0].rsplit('\r').next().unwrap();
    let (done, total) = last
        .trim_start_matches("stress suite: ")
        .trim_end_matches(" cases")
        .split_once('/')
        .unwrap();
    assert_eq!(done, total, "{last}");
    let csv = std::fs::read_to_string(dir.join("stress.csv")).unwrap();
    let md = std::fs::read_to_string(dir.join("stress.md")).unwrap();
    assert!(csv.starts_with("group,case,solver,status,spectrum_from,steps,relative_residual"));
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows.len() > 1000, "{} rows", rows.len());
    // The last column names a broken promise; there must be none.
    assert!(
        rows.iter().all(|r| r.ends_with(',')),
        "a broken promise: {:?}",
        rows.iter().find(|r| !r.ends_with(','))
    );
    assert!(
        md.contains("| monochromatic | newton | 379 | 379 |"),
        "{md}"
    );
    assert!(md.contains("## Refused inputs") && !md.contains("ACCEPTED"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The CSV rows of `report.csv` as maps from column to cell.
fn report_rows(csv: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = ::csv::Reader::from_reader(csv.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|row| {
            let row = row.unwrap();
            header
                .iter()
                .cloned()
                .zip(row.iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn report_of_methods_agrees_between_csv_markdown_and_plot() {
    let dir = std::env::temp_dir().join(format!("metamer-methods-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A small image of 16 distinct colours for the optional `image` set.
    let png = dir.join("in.png");
    image::RgbImage::from_fn(4, 4, |x, y| {
        image::Rgb([(x * 60) as u8, (y * 60) as u8, 128])
    })
    .save(&png)
    .unwrap();
    let out = dir.join("out");
    let o = metamer(&[
        "report",
        "--suite",
        "methods",
        "--methods",
        "paper,glassner1989,mallett2019",
        "--image",
        png.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("report.csv")).unwrap();
    assert!(csv.starts_with(
        "method,settings,test_set,n,de2000_mean,de2000_max,rmse_mean,rmse_max,\
         time_per_colour_median_s,time_per_colour_p95_s,n_negative,n_above_one,n_not_converged\n"
    ));
    let rows = report_rows(&csv);
    let sets = [
        "colorchecker",
        "monochromatic",
        "random-srgb",
        "scene",
        "image",
    ];
    // The paper's method along its ladder (9 rungs), the two closed forms once, on 5 sets.
    assert_eq!(rows.len(), (9 + 1 + 1) * sets.len());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("Made by `metamer report --suite methods --methods paper,glassner1989,mallett2019 --image"),
        "the command line is recorded"
    );
    for set in sets {
        let plot = std::fs::read_to_string(out.join(format!("error_vs_time_{set}.svg"))).unwrap();
        for row in rows.iter().filter(|r| r["test_set"] == set) {
            let truth = matches!(set, "colorchecker" | "monochromatic");
            assert_eq!(row["rmse_mean"].is_empty(), !truth, "{row:?}");
            if set == "image" {
                assert_eq!(row["n"], "16");
            }
            // The plot has this row's point with the CSV's own numbers.
            // (The SVG writer orders a marker's attributes by name.)
            let point = format!(
                "data-error=\"{}\" data-method=\"{}\" data-settings=\"{}\" data-time=\"{}\"",
                row["de2000_mean"], row["method"], row["settings"], row["time_per_colour_median_s"]
            );
            assert!(plot.contains(&point), "{set}: no point {point}");
            // The markdown has the whole row, every number of the CSV rounded for reading.
            use metamer::core::report::method_report::{micros, short};
            let num = |k: &str| row[k].parse::<f64>().unwrap();
            let opt = |k: &str| {
                if row[k].is_empty() {
                    "—".to_string()
                } else {
                    short(num(k))
                }
            };
            let settings = if row["settings"].is_empty() {
                "—"
            } else {
                &row["settings"]
            };
            let line = format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row["method"],
                settings,
                row["n"],
                short(num("de2000_mean")),
                short(num("de2000_max")),
                opt("rmse_mean"),
                opt("rmse_max"),
                micros(num("time_per_colour_median_s")),
                micros(num("time_per_colour_p95_s")),
                row["n_negative"],
                row["n_above_one"],
                row["n_not_converged"]
            );
            assert!(md.contains(&line), "{set}: no line {line}");
        }
    }
    // The paper's ladder tightens: its error at ε = 1e-8 is below its error at ε = 1e-1.
    let de = |settings: &str| -> f64 {
        rows.iter()
            .find(|r| {
                r["test_set"] == "colorchecker"
                    && r["method"] == "paper"
                    && r["settings"].contains(settings)
            })
            .unwrap()["de2000_mean"]
            .parse()
            .unwrap()
    };
    assert!(de("rel_eps=1e-8 ") < de("rel_eps=1e-1 ") / 100.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn report_refuses_bad_methods_and_images_before_writing() {
    let dir = std::env::temp_dir().join(format!("metamer-badreport-{}", std::process::id()));
    let o = metamer(&[
        "report",
        "--methods",
        "paper,meng2015",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(e.contains("meng2015") && e.contains("smits1999"), "{e}");
    let o = metamer(&[
        "report",
        "--image",
        "/nonexistent.png",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o).trim().lines().count(), 1);
    assert!(!dir.exists(), "nothing may be written for a refused report");
}

#[test]
fn the_method_report_reads_the_jakob_table_from_the_users_cache_folder() {
    use metamer::core::methods::JAKOB_TABLE_RESOLUTION;
    // A planted table of flat 0.5 spectra at the explorer's resolution (the report's ladder makes
    // the smaller ones): the report must score that table, far from every colour, not a table of
    // its own making.
    let dir = std::env::temp_dir().join(format!("metamer-report-jakob-{}", std::process::id()));
    plant_flat_jakob_table(&dir.join("cache"));
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_metamer"))
        .args([
            "report",
            "--suite",
            "methods",
            "--methods",
            "jakob2019-table",
            "--out",
        ])
        .arg(&out)
        .env("METAMER_CACHE_DIR", dir.join("cache"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = report_rows(&std::fs::read_to_string(out.join("report.csv")).unwrap());
    let colorchecker = rows
        .iter()
        .find(|r| {
            r["method"] == "jakob2019-table"
                && r["settings"] == format!("resolution={JAKOB_TABLE_RESOLUTION}")
                && r["test_set"] == "colorchecker"
        })
        .expect("a ColorChecker row of the planted resolution");
    let mean: f64 = colorchecker["de2000_mean"].parse().unwrap();
    assert!(mean > 5.0, "ΔE00 {mean}: not the planted table");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scene_writes_the_core_s_spectra_layout_and_image() {
    use metamer::core::image::scene::{generate_patches, render, to_csv};
    let dir = std::env::temp_dir().join(format!("metamer-scene-{}", std::process::id()));
    let o = metamer(&["scene", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let patches = generate_patches();
    let (spectra, layout) = to_csv(&patches);
    assert_eq!(
        std::fs::read_to_string(dir.join("spectra.csv")).unwrap(),
        spectra
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("layout.csv")).unwrap(),
        layout
    );
    let want = render(&patches).unwrap();
    let got = image::open(dir.join("chart.exr")).unwrap().to_rgb32f();
    assert_eq!(
        (got.width() as usize, got.height() as usize),
        (want.width, want.height)
    );
    let flat: Vec<f32> = want.linear_pixels().flatten().collect();
    assert_eq!(got.as_raw(), &flat);
    assert!(
        stderr(&o).contains(&format!("wrote {} patches", patches.len())),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
