//! `metamer report`, `metamer scene` and `metamer curves`: the measured report, the built-in
//! scene's files, and the list of everything that can be named on the command line.

use super::args::Suite;
use super::output::write_whole;
use metamer::core::error::Error;
use metamer::core::image::spectral_cube::{is_spectral_path, SpectralCube, SpectrumKind};
use metamer::core::image::LinearImage;
use metamer::core::methods::{Frame, Method, Preparation, METHODS};
use metamer::core::names::Choice;
use metamer::core::partial_file::{write_bytes, write_error};
use metamer::core::solve::constraint::CONSTRAINT_FORMS;
use metamer::core::solve::ChannelOrder;
use metamer::core::solve::SolverKind;
use metamer::core::spectra::basis::BASES;
use metamer::core::spectra::builtin::{ILLUMINANTS, REFLECTANCES, RESPONSES};
use std::sync::Arc;

/// The command line as typed, for the record in report.md: `metamer` and the arguments, each
/// quoted where it holds a space or a quote.
pub(super) fn command_line(args: &[String]) -> String {
    let quote = |a: &String| {
        if a.contains([' ', '"', '\'']) {
            format!("'{}'", a.replace('\'', "'\\''"))
        } else {
            a.clone()
        }
    };
    std::iter::once("metamer".to_string())
        .chain(args.iter().skip(1).map(quote))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `metamer report`: the methods' error against time and the stress suite, with progress on stderr.
pub(super) fn write_report(
    dir: &std::path::Path,
    image_path: Option<&std::path::Path>,
    methods: Option<&[String]>,
    suite: Suite,
    command: &str,
) -> Result<(), Error> {
    // Everything that can be refused is checked before anything runs or is written.
    let methods = match methods {
        Some(names) => names
            .iter()
            .map(|n| Method::parse(n))
            .collect::<Result<Vec<_>, _>>()?,
        None => Method::all(),
    };
    let image = image_path;
    // A spectral image is scored against its truth as `metamer evaluate` does, and its picture
    // joins the colour test sets; any other image is read for its colours.
    let cube = match image {
        Some(path) => spectral_image(path)?,
        None => None,
    };
    let image = match (&cube, image) {
        (Some(c), _) => Some(cube_picture(c)?),
        (None, Some(path)) => Some(LinearImage::load(path)?),
        (None, None) => None,
    };
    std::fs::create_dir_all(dir).map_err(|e| write_error(dir, e))?;
    if suite != Suite::Stress {
        write_method_report(dir, image.as_ref(), &methods, command)?;
        if let (Some(cube), Some(path)) = (cube, image_path) {
            write_spectral_section(dir, cube, path, &methods)?;
        }
    }
    if suite != Suite::Methods {
        write_stress_report(dir)?;
    }
    Ok(())
}

/// The spectral cube at `path` if it is one ([`is_spectral_path`]).
fn spectral_image(path: &std::path::Path) -> Result<Option<Arc<SpectralCube>>, Error> {
    if is_spectral_path(path) {
        SpectralCube::open(path).map(|c| Some(Arc::new(c)))
    } else {
        Ok(None)
    }
}

/// A cube's picture on the default grid (its colours join the report's test sets).
fn cube_picture(cube: &Arc<SpectralCube>) -> Result<LinearImage, Error> {
    use metamer::core::image::cube_truth::CubeTruth;
    use metamer::core::spectra::grid::WavelengthGrid;
    CubeTruth::new(cube.clone(), &WavelengthGrid::default())?.picture("spectral image")
}

/// `metamer evaluate`'s files for the cube, with the paper's method at the defaults and the
/// report's methods, and their table appended to report.md.
fn write_spectral_section(
    dir: &std::path::Path,
    cube: Arc<SpectralCube>,
    path: &std::path::Path,
    methods: &[Method],
) -> Result<(), Error> {
    use super::evaluate::{evaluate_cube, markdown_table};
    use clap::Parser;
    /// The solver flags at their defaults, as `metamer evaluate` has them.
    #[derive(Parser)]
    struct Defaults {
        #[command(flatten)]
        solve: super::args::SolverFlags,
    }
    let flags = Defaults::parse_from(["metamer"]).solve;
    let methods: Vec<Method> = if cube.kind == SpectrumKind::Emission {
        eprintln!("metamer: an emission cube: the spectral section scores the paper's method only");
        Vec::new()
    } else {
        methods.to_vec()
    };
    let written = evaluate_cube(cube, path, &methods, "f11", &flags, dir)?;
    let mut md = std::fs::read_to_string(dir.join("report.md")).unwrap_or_default();
    md.push_str(&format!(
        "\n## Spectral image: {}\n\n{} pixels, each rendered from its true spectrum, recovered \
         and scored (the files of `metamer evaluate`: evaluate.json, evaluate.csv, error maps, \
         error_vs_time.svg).\n\n",
        path.display(),
        written.pixels
    ));
    md.push_str(&markdown_table(&written.evaluation));
    write_whole(dir, "report.md", &md)?;
    eprintln!(
        "spectral image: {} methods in {}",
        written.evaluation.methods.len(),
        dir.join("evaluate.csv").display()
    );
    Ok(())
}

/// report.csv, report.md and the error-against-time plots.
fn write_method_report(
    dir: &std::path::Path,
    image: Option<&LinearImage>,
    methods: &[Method],
    command: &str,
) -> Result<(), Error> {
    use metamer::core::report::error_plot::{svg, ErrorAxis};
    use metamer::core::report::method_report::{run, test_sets, to_csv, to_markdown};
    let frame = Frame::new()?;
    let sets = test_sets(&frame, image)?;
    let bar = if super::output::quiet() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(0)
    }
    .with_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    // A table being generated shows its own fraction in the message.
    let table_progress =
        |f: f64| bar.set_message(format!("generating the Jakob table: {:.0} %", 100.0 * f));
    let how = Preparation {
        cache_dir: Preparation::default_cache_dir(),
        progress: &table_progress,
        ..Preparation::default()
    };
    let entries = run(&frame, &sets, methods, &how, &mut |done, total, what| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        bar.set_message(what.to_string());
    })?;
    bar.finish_and_clear();
    let command = command.to_string();
    write_whole(dir, "report.csv", &to_csv(&entries))?;
    write_whole(dir, "report.md", &to_markdown(&entries, &sets, &command))?;
    for set in &sets {
        let title = format!(
            "Error against run time: {} ({} colours)",
            set.name,
            set.targets.len()
        );
        write_whole(
            dir,
            &format!("error_vs_time_{}.svg", set.name),
            &svg(&entries, &set.name, ErrorAxis::DeltaE, &title),
        )?;
        if set.truth.is_some() {
            let title = format!("Spectral error against run time: {}", set.name);
            write_whole(
                dir,
                &format!("rmse_vs_time_{}.svg", set.name),
                &svg(&entries, &set.name, ErrorAxis::Rmse, &title),
            )?;
        }
    }
    eprintln!(
        "methods: {} rows in {}",
        entries.len(),
        dir.join("report.csv").display()
    );
    Ok(())
}

/// stress.csv and stress.md, with a progress line on stderr.
fn write_stress_report(dir: &std::path::Path) -> Result<(), Error> {
    use metamer::core::report::stress_report::{run_suite, summary_markdown, to_csv};
    let progress = |done: usize, total: usize| {
        if super::output::quiet() {
            return;
        }
        eprint!("\rstress suite: {done}/{total} cases");
        if done == total {
            eprintln!();
        }
    };
    let runs = run_suite(&progress)?;
    let summary = summary_markdown(&runs);
    let md = format!(
        "# Stress suite\n\nMade by `metamer report --out DIR`; one row per case and solver in stress.csv.\n\n{summary}\n## Refused inputs\n\n{}",
        metamer::core::report::stress_report::refused_markdown()
    );
    write_whole(dir, "stress.csv", &to_csv(&runs))?;
    write_whole(dir, "stress.md", &md)?;
    print!("{summary}");
    Ok(())
}

/// `metamer scene`: the built-in scene's spectra, layout and image, each written whole or not at all.
pub(super) fn write_scene(dir: &std::path::Path) -> Result<(), Error> {
    use metamer::core::image::scene::{generate_patches, render, to_csv};
    let patches = generate_patches();
    let image = render(&patches)?;
    let (spectra, layout) = to_csv(&patches);
    std::fs::create_dir_all(dir).map_err(|e| write_error(dir, e))?;
    let flat: Vec<f32> = image.linear_pixels().flatten().collect();
    let exr_path = dir.join("chart.exr");
    let buffer = image::Rgb32FImage::from_raw(image.width as u32, image.height as u32, flat)
        .ok_or_else(|| write_error(&exr_path, "the pixels do not fill the image"))?;
    let mut exr = std::io::Cursor::new(Vec::new());
    buffer
        .write_to(&mut exr, image::ImageFormat::OpenExr)
        .map_err(|e| write_error(&exr_path, e))?;
    // Each file is written whole or not at all (core::partial_file).
    write_bytes(&dir.join("spectra.csv"), spectra.as_bytes())?;
    write_bytes(&dir.join("layout.csv"), layout.as_bytes())?;
    write_bytes(&exr_path, exr.get_ref())?;
    eprintln!(
        "wrote {} patches, {}×{} pixels, to {}",
        patches.len(),
        image.width,
        image.height,
        dir.display()
    );
    Ok(())
}

/// `metamer curves`: everything that can be named on the command line.
pub(super) fn curves() -> Result<(), Error> {
    let mut out = String::new();
    let mut section = |title: &str, rows: &[(&str, &str)]| {
        out.push_str(title);
        out.push('\n');
        for (name, what) in rows {
            out.push_str(&format!("  {name:<18} {what}\n"));
        }
        out.push('\n');
    };
    section("response curves (--response):", RESPONSES);
    section("bases (--basis):", BASES);
    let forms: Vec<(&str, &str)> = CONSTRAINT_FORMS.iter().map(|f| (f.form, f.help)).collect();
    section("constraints (--constraint, repeatable):", &forms);
    section("illuminants (--mode reflectance:NAME):", ILLUMINANTS);
    section("reflectance sets:", REFLECTANCES);
    section("solvers (--solver):", &SolverKind::rows());
    section("reference methods (metamer report --methods):", METHODS);
    section("channel orders (--order):", &ChannelOrder::rows());
    let commands = super::args::subcommand_summaries();
    let rows: Vec<(&str, &str)> = commands
        .iter()
        .map(|(n, a)| (n.as_str(), a.as_str()))
        .collect();
    section("commands (metamer COMMAND --help for its flags):", &rows);
    print!("{out}");
    Ok(())
}
