//! `metamer evaluate`: the shipped cube of CIE 224:2017's samples scored by three methods, the
//! files' contract, and the refusals.

use crate::common::{assert_one_line_error, fresh_dir, metamer, stderr, stdout};
use std::path::Path;

const CUBE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/cubes/ces99.hdr");
const METRICS: [&str; 5] = ["rmse", "mrae", "sam_deg", "de2000", "de2000_second_light"];

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn evaluate_scores_every_pixel_of_the_shipped_cube_with_each_method() {
    let out = fresh_dir("evaluate");
    let o = metamer(&[
        "evaluate",
        "--image",
        CUBE,
        "--method",
        "smits1999,otsu2018",
        "--method",
        "paper-plausible",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let listed: Vec<String> = stdout(&o).lines().map(|l| l.trim().to_string()).collect();
    // 4 methods × 5 maps, the JSON, the CSV and the plot, each listed and present.
    assert_eq!(listed.len(), 4 * 5 + 3, "{listed:?}");
    assert!(listed.iter().all(|p| Path::new(p).is_file()));

    let d = json(&out.join("evaluate.json"));
    assert_eq!(d["pixels"], 66 * 54);
    // The cube spans the whole default grid: every sample is scored.
    assert_eq!(d["wavelengths_nm"].as_array().unwrap().len(), 81);
    assert_eq!(d["settings"]["kind"], "reflectance");
    assert_eq!(d["settings"]["paper"]["mode"], "reflectance:d65");
    assert_eq!(d["settings"]["second_light"], "f11");
    let methods = d["methods"].as_array().unwrap();
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["paper", "smits1999", "otsu2018", "paper-plausible"]);
    let csv = std::fs::read_to_string(out.join("evaluate.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let header = &rows[0];
    for (m, row) in methods.iter().zip(&rows[1..]) {
        // Every statistic is a number, ordered as statistics must be, and the same in the CSV.
        for metric in METRICS {
            let s = &m[metric];
            let v = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{metric} {k}: {s}"));
            assert!(
                v("median") <= v("p95") && v("p95") <= v("max"),
                "{metric}: {s}"
            );
            assert!(v("mean") >= 0.0 && v("mean") <= v("max"), "{metric}: {s}");
            assert_eq!(s["undefined"], 0, "{metric}: {s}");
            for k in ["mean", "median", "p95", "max"] {
                let col = header
                    .iter()
                    .position(|h| *h == format!("{metric}_{k}"))
                    .unwrap();
                let cell: f64 = row[col].parse().unwrap();
                assert_eq!(cell, v(k), "{metric}_{k}");
            }
        }
        let counted: u64 = m["statuses"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(counted, 66 * 54);
        assert!(m["us_per_pixel"].as_f64().unwrap() > 0.0);
    }
    // The paper's method matches each colour under D65, so its first ΔE00 is rounding; under
    // F11 its spiky spectra part from the truth, and the plausible preset's smooth ones less so.
    let mean = |i: usize, k: &str| methods[i][k]["mean"].as_f64().unwrap();
    assert!(mean(0, "de2000") < 1e-3, "{}", mean(0, "de2000"));
    assert!(mean(0, "de2000_second_light") > mean(3, "de2000_second_light"));
    assert!(mean(0, "rmse") > mean(3, "rmse"));

    // The maps: one pixel per cube pixel, and listed with their shared scale.
    let map = image::open(out.join("error_map_paper_rmse.png")).unwrap();
    assert_eq!((map.width(), map.height()), (66, 54));
    let maps = d["maps"].as_array().unwrap();
    assert_eq!(maps.len(), 20);
    let scale = |file: &str| {
        maps.iter().find(|m| m["file"] == file).unwrap()["scale_max"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(
        scale("error_map_paper_rmse.png"),
        scale("error_map_otsu2018_rmse.png")
    );
    // The plot: one point per method, carrying the JSON's numbers.
    let svg = std::fs::read_to_string(out.join("error_vs_time.svg")).unwrap();
    for m in methods {
        let name = m["name"].as_str().unwrap();
        assert!(svg.contains(&format!("data-method=\"{name}\"")), "{name}");
        let error = m["rmse"]["mean"].as_f64().unwrap();
        assert!(
            svg.contains(&format!("data-error=\"{error}\"")),
            "{name} {error}"
        );
    }
}

#[test]
fn evaluate_refuses_what_it_cannot_score_with_one_line() {
    let out = fresh_dir("evaluate-bad");
    let o = out.to_str().unwrap();
    let png = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/photos/astronaut.png");
    for (args, needle) in [
        (vec!["--image", "/nonexistent/cube.hdr"], "cube.hdr"),
        (vec!["--image", png], "not a spectral image"),
        (vec!["--image", CUBE, "--method", "nosuch"], "nosuch"),
        (
            vec!["--image", CUBE, "--band-grid", "400,700,10"],
            "folder of band images",
        ),
        (vec!["--image", CUBE, "--rel-eps", "0"], "rel-eps"),
        (vec!["--image", CUBE, "--second-light", "nosuch"], "nosuch"),
    ] {
        let mut all = vec!["evaluate"];
        all.extend(args);
        all.extend(["--out", o]);
        assert_one_line_error(&metamer(&all), needle);
    }
    assert!(
        !out.join("evaluate.json").exists(),
        "nothing written on a refusal"
    );
}

#[test]
fn an_emission_cube_is_scored_in_emission_mode_and_refuses_reference_methods() {
    use metamer::core::export::cube_file::{write_cube, CubeHeader, RowBlock, SpectrumKind};
    let d = fresh_dir("evaluate-emission");
    let path = d.join("lights.exr");
    let nm: Vec<f64> = (0..41).map(|i| 380.0 + 10.0 * i as f64).collect();
    let header = CubeHeader {
        width: 4,
        height: 3,
        wavelengths_nm: nm.clone(),
        kind: SpectrumKind::Emission,
        description: "smooth lights".into(),
    };
    write_cube(&path, &header, &mut |block: &mut RowBlock| {
        for r in 0..block.rows {
            for x in 0..4 {
                let centre = 450.0 + 60.0 * x as f64 + 20.0 * (block.y0 + r) as f64;
                for (b, v) in block.spectrum_mut(r, x).iter_mut().enumerate() {
                    *v = (-((nm[b] - centre) / 60.0).powi(2)).exp() as f32;
                }
            }
        }
        Ok(())
    })
    .unwrap();
    let out = d.join("out");
    let o = metamer(&[
        "evaluate",
        "--image",
        path.to_str().unwrap(),
        "--grid",
        "380,780,10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json(&out.join("evaluate.json"));
    assert_eq!(j["settings"]["paper"]["mode"], "emission");
    assert_eq!(j["settings"]["paper"]["constraints"][0], "nonneg");
    assert!(j["settings"]["second_viewing"]
        .as_str()
        .unwrap()
        .contains("1964"));
    assert_eq!(j["methods"][0]["statuses"]["converged"], 12);
    assert!(j["methods"][0]["de2000"]["max"].as_f64().unwrap() < 1e-3);
    let o = metamer(&[
        "evaluate",
        "--image",
        path.to_str().unwrap(),
        "--method",
        "smits1999",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "emission spectra");
}

#[test]
fn report_with_a_spectral_image_includes_the_evaluate_section() {
    let out = fresh_dir("report-cube");
    let o = metamer(&[
        "report",
        "--image",
        CUBE,
        "--suite",
        "methods",
        "--methods",
        "smits1999",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let d = json(&out.join("evaluate.json"));
    let names: Vec<&str> = d["methods"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["paper", "smits1999"]);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = md.split("## Spectral image").nth(1).expect("the section");
    let mean = d["methods"][1]["rmse"]["mean"].as_f64().unwrap();
    assert!(
        section.contains(&format!("| smits1999 | {mean:.4} |")),
        "{section}"
    );
    // The cube's picture is the report's image set.
    let csv = std::fs::read_to_string(out.join("report.csv")).unwrap();
    assert!(
        csv.lines()
            .any(|l| l.contains(",image,") || l.starts_with("image,")),
        "{csv}"
    );
}
