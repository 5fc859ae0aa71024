//! `metamer evaluate`: a spectral image as truth, every pixel recovered and scored by each method
//! (the core's [`metamer::core::report::evaluate`]), written as [`write_evaluation`] lays out.

use super::args::EvaluateArgs;
use super::images::with_progress;
use super::output::quiet;
use super::reconstruct::{settings_from, Defaults, FOR_IMAGES, FOR_TARGETS};
use metamer::core::error::Error;
use metamer::core::image::cube_truth::CubeTruth;
use metamer::core::image::spectral_cube::{SpectralCube, SpectrumKind};
use metamer::core::methods::{Method, Preparation};
use metamer::core::report::evaluate::{
    check_kind, evaluate, reference, Evaluation, Recoverer, METRICS,
};
use metamer::core::report::evaluate_files::write_evaluation;
use std::path::{Path, PathBuf};

/// The resampling rule as the JSON states it ([`CubeTruth`]'s module doc).
pub const RESAMPLING: &str = "linear interpolation between the cube's bands; grid samples outside \
     the cube's bands hold the nearest band's value and are not scored";

/// Reads the cube at `path`, with the band wavelengths given for a folder of band images.
pub(super) fn read_cube(path: &Path, bands: Option<&[f64]>) -> Result<SpectralCube, Error> {
    match bands {
        Some(nm) if path.is_dir() => SpectralCube::read_band_folder(path, Some(nm)),
        Some(_) => Err(Error::BadArgument(format!(
            "{}: --band-wavelengths and --band-grid name the bands of a folder of band images; \
             this file states its own",
            path.display()
        ))),
        None => SpectralCube::open(path),
    }
}

/// `metamer evaluate`.
pub(super) fn run_evaluate(args: &EvaluateArgs) -> Result<(), Error> {
    let methods = args
        .methods
        .iter()
        .map(|n| Method::parse(n))
        .collect::<Result<Vec<_>, _>>()?;
    let bands = match (&args.band_wavelengths, &args.band_grid) {
        (Some(nm), _) => Some(nm.clone()),
        (None, Some(grid)) => Some(grid.wavelengths_nm()),
        (None, None) => None,
    };
    let started = std::time::Instant::now();
    let cube = std::sync::Arc::new(read_cube(&args.image, bands.as_deref())?);
    let evaluation = evaluate_cube(
        cube,
        &args.image,
        &methods,
        &args.second_light,
        &args.solve,
        &args.out,
    )?;
    if !quiet() {
        eprintln!(
            "{} pixels, {} method(s) in {:.2} s",
            evaluation.pixels,
            evaluation.evaluation.methods.len(),
            started.elapsed().as_secs_f64()
        );
        for line in summary_lines(&evaluation.evaluation) {
            eprintln!("{line}");
        }
    }
    for f in &evaluation.files {
        println!("{}", f.display());
    }
    Ok(())
}

/// An evaluation done and written.
pub(super) struct Written {
    pub pixels: usize,
    pub evaluation: Evaluation,
    pub files: Vec<PathBuf>,
}

/// The defaults of a cube of `kind`: a reflectance cube as a photo's surfaces (reflectance:d65,
/// box:0,1), an emission cube as lights (emission, nonneg).
fn defaults_for(kind: SpectrumKind) -> Defaults {
    match kind {
        SpectrumKind::Reflectance => FOR_IMAGES,
        SpectrumKind::Emission => FOR_TARGETS,
    }
}

/// Evaluates `cube` (read from `source`) with the paper's method under `flags` and each of
/// `methods`, writing into `out`.
pub(super) fn evaluate_cube(
    cube: std::sync::Arc<SpectralCube>,
    source: &Path,
    methods: &[Method],
    second_light: &str,
    flags: &super::args::SolverFlags,
    out: &Path,
) -> Result<Written, Error> {
    let setup = settings_from(flags, defaults_for(cube.kind))?.prepare()?;
    let (kind, width, height) = (cube.kind, cube.width, cube.height);
    let cube_nm = cube.wavelengths_nm.clone();
    let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
    check_kind(kind, &names)?;
    let truth = CubeTruth::new(cube, &setup.settings.grid)?;
    let how = Preparation {
        cache_dir: Preparation::default_cache_dir(),
        ..Preparation::default()
    };
    let mut recoverers = vec![Recoverer::Paper(&setup)];
    // (`paper` itself is always scored, under the user's settings.)
    for m in methods.iter().filter(|m| m.name() != "paper") {
        recoverers.push(reference(m, &setup.settings.grid, &how)?);
    }
    let evaluation = with_progress(quiet(), "evaluate", |control| {
        evaluate(&truth, &recoverers, second_light, control)
    })?;
    let scored = truth.scored_wavelengths();
    let frames: Vec<serde_json::Value> = methods
        .iter()
        .filter(|m| m.name() != "paper")
        .map(|m| {
            serde_json::json!({
                "name": m.name(),
                "settings": m.settings(),
                "frame": "reflectance:d65, srgb",
            })
        })
        .collect();
    let settings = serde_json::json!({
        "cube": source.display().to_string(),
        "kind": kind.name(),
        "width": width,
        "height": height,
        "cube_wavelengths_nm": cube_nm,
        "paper": setup.settings,
        "reference_methods": frames,
        "first_light": evaluation.first_light,
        "second_light": second_light,
        "second_viewing": evaluation.second_viewing,
        "resampling": RESAMPLING,
        "timing": "us_per_pixel: the mean time of one recovery (target in, spectrum out), each \
                   pixel timed alone on its thread while pixels run in parallel",
        "notes": truth.notes,
    });
    let files = write_evaluation(out, &evaluation, width, height, &scored, settings)?;
    if !quiet() {
        for note in &truth.notes {
            eprintln!("metamer: {note}");
        }
    }
    Ok(Written {
        pixels: width * height,
        evaluation,
        files,
    })
}

/// One line per method: its mean errors, statuses and time.
pub(super) fn summary_lines(evaluation: &Evaluation) -> Vec<String> {
    evaluation
        .methods
        .iter()
        .map(|m| {
            let stats: Vec<String> = METRICS
                .iter()
                .zip(&m.stats)
                .take(3)
                .map(|((key, _, _), s)| format!("{key} {:.4}", s.mean))
                .collect();
            let statuses: Vec<String> =
                m.statuses.iter().map(|(k, v)| format!("{v} {k}")).collect();
            format!(
                "{}: mean {}, {:.2} µs per pixel; {}",
                m.name,
                stats.join(", "),
                m.us_per_pixel,
                statuses.join(", ")
            )
        })
        .collect()
}

/// The evaluation as a Markdown table: one row per method, the means and the time.
pub(super) fn markdown_table(evaluation: &Evaluation) -> String {
    let mut md = String::from("| method |");
    for (_, label, unit) in METRICS {
        md.push_str(&format!(
            " mean {label}{} |",
            if unit.is_empty() {
                String::new()
            } else {
                format!(" ({unit})")
            }
        ));
    }
    md.push_str(" µs per pixel | statuses |\n|---|");
    md.push_str(&"---:|".repeat(METRICS.len() + 1));
    md.push_str("---|\n");
    for m in &evaluation.methods {
        md.push_str(&format!("| {} |", m.name));
        for s in &m.stats {
            md.push_str(&format!(" {:.4} |", s.mean));
        }
        let statuses: Vec<String> = m.statuses.iter().map(|(k, v)| format!("{v} {k}")).collect();
        md.push_str(&format!(
            " {:.2} | {} |\n",
            m.us_per_pixel,
            statuses.join(", ")
        ));
    }
    md
}
