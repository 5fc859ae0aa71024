//! An [`Evaluation`] written out (`metamer evaluate --out DIR`, `metamer report --image CUBE`):
//!
//! | file | what it holds |
//! |------|---------------|
//! | `evaluate.json` | `{"pixels", "wavelengths_nm", "settings", "methods": [{"name", "rmse", "mrae", "sam_deg", "de2000", "de2000_second_light", "statuses", "us_per_pixel"}], "maps"}`, each metric `{"mean", "median", "p95", "max", "undefined"}` |
//! | `evaluate.csv` | the same rows: `method`, then `<metric>_<stat>` for each metric and statistic, `us_per_pixel`, `statuses` |
//! | `error_map_<method>_<metric>.png` | the metric per pixel, viridis from 0 to the scale in `maps` (values above it saturate), pixels with no value hatched grey |
//! | `error_vs_time.svg` | mean RMSE against µs per pixel, one point per method, each with its numbers |
//!
//! `wavelengths_nm` are the scored grid samples. A statistic with no finite value at all (every
//! pixel invalid) is `null` in the JSON and empty in the CSV; `undefined` counts the pixels it
//! left out. A map's scale is shared by every method, the largest of their 95th percentiles of
//! that metric, so that maps of one metric compare at a glance. Each file goes through a
//! temporary and is renamed into place, so none is half-written.

use crate::core::error::Result;
use crate::core::figure::data::{Figure, Marker, PointNote, Series};
use crate::core::figure::svg_file::write_svg;
use crate::core::partial_file::{write_bytes, write_error};
use crate::core::report::error_plot::PALETTE;
use crate::core::report::evaluate::{Evaluation, METRICS};
use crate::core::report::recovery_metrics::Stats;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// A statistic as JSON: the number, or null when there is none.
fn number(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn stats_json(s: &Stats) -> Value {
    json!({
        "mean": number(s.mean),
        "median": number(s.median),
        "p95": number(s.p95),
        "max": number(s.max),
        "undefined": s.undefined,
    })
}

/// The colour of `v` on a map scaled to `max` (module doc).
pub fn map_colour(v: f32, max: f64, x: usize, y: usize) -> [u8; 3] {
    if !v.is_finite() {
        // Hatching (diagonal stripes of two greys): no colour of the scale looks like it.
        return if ((x + y) / 3).is_multiple_of(2) {
            [70, 70, 70]
        } else {
            [160, 160, 160]
        };
    }
    let t = if max > 0.0 {
        (f64::from(v) / max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = colorous::VIRIDIS.eval_continuous(t);
    [c.r, c.g, c.b]
}

/// The shared scale of each metric's maps (module doc); 0 when no method has a value.
pub fn map_scales(evaluation: &Evaluation) -> [f64; 5] {
    std::array::from_fn(|k| {
        evaluation
            .methods
            .iter()
            .map(|m| m.stats[k].p95)
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
    })
}

/// A file name part for a method: its name with anything but letters, digits, `-` and `_` as `_`.
fn file_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Writes every file of the module doc into `dir` (created if missing); returns their paths.
pub fn write_evaluation(
    dir: &Path,
    evaluation: &Evaluation,
    width: usize,
    height: usize,
    wavelengths_nm: &[f64],
    settings: Value,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| write_error(dir, e))?;
    let scales = map_scales(evaluation);
    let mut files = Vec::new();
    let mut maps = Vec::new();
    for m in &evaluation.methods {
        for (k, (metric, _, _)) in METRICS.iter().enumerate() {
            let name = format!("error_map_{}_{metric}.png", file_part(&m.name));
            let path = dir.join(&name);
            let mut rgb = Vec::with_capacity(width * height * 3);
            for (i, v) in m.maps[k].iter().enumerate() {
                rgb.extend(map_colour(*v, scales[k], i % width, i / width));
            }
            use image::ImageEncoder;
            let mut png = Vec::new();
            image::codecs::png::PngEncoder::new(&mut png)
                .write_image(
                    &rgb,
                    width as u32,
                    height as u32,
                    image::ExtendedColorType::Rgb8,
                )
                .map_err(|e| write_error(&path, e))?;
            write_bytes(&path, &png)?;
            maps.push(
                json!({"method": m.name, "metric": metric, "file": name, "scale_max": scales[k]}),
            );
            files.push(path);
        }
    }
    let methods: Vec<Value> = evaluation
        .methods
        .iter()
        .map(|m| {
            let mut row = serde_json::Map::new();
            row.insert("name".into(), json!(m.name));
            for (k, (metric, _, _)) in METRICS.iter().enumerate() {
                row.insert((*metric).into(), stats_json(&m.stats[k]));
            }
            row.insert("statuses".into(), json!(m.statuses));
            row.insert("us_per_pixel".into(), number(m.us_per_pixel));
            Value::Object(row)
        })
        .collect();
    let document = json!({
        "pixels": width * height,
        "wavelengths_nm": wavelengths_nm,
        "settings": settings,
        "methods": methods,
        "maps": maps,
    });
    let path = dir.join("evaluate.json");
    let text = serde_json::to_string_pretty(&document).expect("JSON of numbers and strings");
    write_bytes(&path, (text + "\n").as_bytes())?;
    files.push(path);

    let path = dir.join("evaluate.csv");
    write_bytes(&path, csv_text(evaluation).as_bytes())?;
    files.push(path);

    let path = dir.join("error_vs_time.svg");
    write_svg(&time_figure(evaluation), &path)?;
    files.push(path);
    Ok(files)
}

/// `evaluate.csv` (module doc).
pub fn csv_text(evaluation: &Evaluation) -> String {
    let mut out = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["method".to_string()];
    for (metric, _, _) in METRICS {
        for stat in ["mean", "median", "p95", "max", "undefined"] {
            header.push(format!("{metric}_{stat}"));
        }
    }
    header.extend(["us_per_pixel".into(), "statuses".into()]);
    out.write_record(&header).expect("a Vec takes any write");
    let cell = |v: f64| {
        if v.is_finite() {
            v.to_string()
        } else {
            String::new()
        }
    };
    for m in &evaluation.methods {
        let mut row = vec![m.name.clone()];
        for s in &m.stats {
            row.extend([
                cell(s.mean),
                cell(s.median),
                cell(s.p95),
                cell(s.max),
                s.undefined.to_string(),
            ]);
        }
        row.push(cell(m.us_per_pixel));
        row.push(
            m.statuses
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(";"),
        );
        out.write_record(&row).expect("a Vec takes any write");
    }
    String::from_utf8(out.into_inner().expect("flushed")).expect("UTF-8 in, UTF-8 out")
}

/// Mean RMSE against µs per pixel, log10 on both axes, one labelled point per method.
pub fn time_figure(evaluation: &Evaluation) -> Figure {
    let mut figure = Figure::new(
        "spectral image: error against run time",
        "µs per pixel (log10)",
        "mean spectral RMSE against the truth (log10)",
    )
    .x_log10()
    .y_log10();
    for (i, m) in evaluation.methods.iter().enumerate() {
        let (t, e) = (m.us_per_pixel, m.stats[0].mean);
        if !(t > 0.0 && e > 0.0 && t.is_finite() && e.is_finite()) {
            continue;
        }
        let note = PointNote {
            title: format!("{}: {e:.4} mean RMSE, {t:.2} µs per pixel", m.name),
            data: vec![
                ("method", m.name.clone()),
                ("time", t.to_string()),
                ("error", e.to_string()),
            ],
        };
        figure = figure.with(
            Series::points(
                m.name.clone(),
                PALETTE[i % PALETTE.len()],
                vec![[t.log10(), e.log10()]],
            )
            .marker(Marker::Circle, 5.0)
            .with_notes(vec![note]),
        );
    }
    figure
}
