//! `metamer reconstruct`: one colour (`--rgb`) or a file of them (`--rgb-file`), by the solver or by
//! a reference method (`--method`), printed as the JSON lines or the CSV of the command-line contract.

use super::args::{Format, ReconstructArgs, RgbSpace, SolverFlags};
use super::output::{spectra_csv, write_stdout};
use metamer::core::error::Error;
use metamer::core::methods::{Frame, Method, Preparation};
use metamer::core::solve::cycle::Solution;
use metamer::core::solve::reconstruct::{reconstruct, Settings, Setup};
use metamer::core::spectra::space::Target;
use metamer::core::spectra::srgb::{EncodedSrgb, LinearSrgb};
use rayon::prelude::*;
use serde_json::json;
use std::path::PathBuf;

pub(super) fn run_reconstruct(args: &ReconstructArgs) -> Result<(), Error> {
    if let Some(name) = &args.method {
        return run_method(args, name);
    }
    let settings = settings_from(&args.solve)?;
    let setup = settings.prepare()?;
    let targets: Vec<Target> = match (&args.rgb, &args.rgb_file) {
        (Some(rgb), _) => vec![parse_target(rgb, &setup, args.rgb_space, None)?],
        (None, Some(path)) => read_targets(path, &setup, args.rgb_space)?,
        (None, None) => return Err(Error::BadArgument("give --rgb or --rgb-file".into())),
    };
    // All rows are solved before anything is printed, so a failure leaves no partial output.
    let solutions = targets
        .par_iter()
        .map(|t| reconstruct(t, &setup))
        .collect::<Result<Vec<_>, _>>()?;
    let text = match args.format {
        Format::Json => solutions
            .iter()
            .map(|s| solution_json(s, &setup).to_string() + "\n")
            .collect::<String>(),
        Format::Csv => {
            let spectra: Vec<&[f64]> = solutions.iter().map(|s| s.values.as_slice()).collect();
            spectra_csv(&spectra, &setup.settings.grid)
        }
    };
    write_stdout(&text)
}

/// `reconstruct --method NAME`: a reference method on the targets, in its frame.
fn run_method(args: &ReconstructArgs, name: &str) -> Result<(), Error> {
    use metamer::core::methods::frame::{MODE, RESPONSE};
    let mut method = Method::parse(name)?;
    if let (Some(rel), Some(acc)) = (args.solve.rel_eps, method.accuracy()) {
        method = method.with_accuracy(metamer::core::methods::Accuracy::new(
            rel,
            acc.max_iterations,
        )?);
    }
    // The frame's response space, for reading the targets as the solver's path does.
    let setup = Settings {
        response: RESPONSE.into(),
        mode: MODE.into(),
        ..Settings::default()
    }
    .prepare()?;
    let targets: Vec<Target> = match (&args.rgb, &args.rgb_file) {
        (Some(rgb), _) => vec![parse_target(rgb, &setup, args.rgb_space, None)?],
        (None, Some(path)) => read_targets(path, &setup, args.rgb_space)?,
        (None, None) => return Err(Error::BadArgument("give --rgb or --rgb-file".into())),
    };
    // The same space the targets were read in.
    let frame = Frame {
        space: setup.space.clone(),
    };
    let prepared = method.prepare(
        &frame,
        &Preparation {
            cache_dir: Preparation::default_cache_dir(),
            ..Preparation::default()
        },
    )?;
    let results = targets
        .par_iter()
        .map(|t| {
            let started = std::time::Instant::now();
            let r = prepared.recover(t)?;
            Ok((t, r, started.elapsed().as_secs_f64()))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let text = match args.format {
        Format::Json => results
            .iter()
            .map(|(t, r, secs)| {
                let achieved = frame.colour_of(&r.values);
                json!({
                    "method": method.name(),
                    "settings": method.settings(),
                    "frame": format!("{MODE}, {RESPONSE}"),
                    "wavelengths_nm": frame.grid().wavelengths_nm(),
                    "values": r.values,
                    "target": t.0,
                    "achieved": achieved.0,
                    "residual": t.distance(&metamer::core::spectra::space::Achieved(achieved.0.clone())),
                    "de2000": frame.delta_e(t, &r.values),
                    "iterations": r.iterations,
                    "converged": r.converged,
                    "elapsed_s": secs,
                })
                .to_string()
                    + "\n"
            })
            .collect::<String>(),
        Format::Csv => {
            let spectra: Vec<&[f64]> = results
                .iter()
                .map(|(_, r, _)| r.values.as_slice())
                .collect();
            spectra_csv(&spectra, frame.grid())
        }
    };
    write_stdout(&text)
}

/// The core settings named by the flags.
pub(super) fn settings_from(args: &SolverFlags) -> Result<Settings, Error> {
    let rel_eps = match (args.eps, args.rel_eps) {
        (None, None) => Settings::default().rel_eps,
        (_, rel) => rel,
    };
    Ok(Settings {
        response: args.response.clone(),
        basis: args.basis.clone(),
        constraints: args.constraints.clone(),
        mode: args.mode.clone(),
        eps: args.eps,
        rel_eps,
        max_steps: args.max_steps,
        order: args.order.name().to_string(),
        solver: args.solver.name().to_string(),
        grid: args.grid,
    })
}

/// A target from `a,b,c`: finite numbers, one per channel (or three for an sRGB pixel, then mapped).
pub(super) fn parse_target(
    text: &str,
    setup: &Setup,
    space: RgbSpace,
    line: Option<usize>,
) -> Result<Target, Error> {
    let channels = match space {
        RgbSpace::Target => setup.space.channels(),
        RgbSpace::LinearSrgb | RgbSpace::Srgb => 3,
    };
    let at = line.map_or(String::new(), |l| format!("line {l}: "));
    let values: Vec<f64> = text
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .map_err(|_| Error::BadArgument(format!("{at}`{}` is not a number", p.trim())))
        })
        .collect::<Result<_, _>>()?;
    if values.len() != channels {
        return Err(Error::Mismatch {
            what: format!("{at}target components (one per response channel)"),
            expected: channels,
            found: values.len(),
        });
    }
    let given = Target(values);
    given
        .validate()
        .map_err(|e| Error::BadArgument(format!("{at}{e}")))?;
    let rgb = |v: &[f64]| [v[0], v[1], v[2]];
    Ok(match space {
        RgbSpace::Target => given,
        RgbSpace::LinearSrgb => setup
            .space
            .target_from_linear_srgb(LinearSrgb(rgb(&given.0))),
        RgbSpace::Srgb => setup
            .space
            .target_from_linear_srgb(EncodedSrgb(rgb(&given.0)).to_linear()),
    })
}

/// Every target of a CSV file, with the file and line named in any error.
fn read_targets(path: &PathBuf, setup: &Setup, space: RgbSpace) -> Result<Vec<Target>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::read(path, e))?;
    let mut targets = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let is_header = line_no == 1
            && trimmed
                .split(',')
                .all(|c| c.trim().chars().next().is_some_and(char::is_alphabetic));
        if is_header {
            continue;
        }
        let t = parse_target(trimmed, setup, space, Some(line_no))
            .map_err(|e| Error::BadArgument(format!("{}: {e}", path.display())))?;
        targets.push(t);
    }
    if targets.is_empty() {
        return Err(Error::BadArgument(format!(
            "{}: no target rows",
            path.display()
        )));
    }
    Ok(targets)
}

/// The JSON object of DESIGN.md's contract for one solution.
fn solution_json(s: &Solution, setup: &Setup) -> serde_json::Value {
    let space = &setup.space;
    let norm = s.target.norm();
    let de = (space.channels() == 3).then(|| space.delta_e(&s.target.0, &s.achieved.0));
    json!({
        "wavelengths_nm": setup.settings.grid.wavelengths_nm(),
        "values": s.values,
        "target": s.target.0,
        "achieved": s.achieved.0,
        "residual": s.residual,
        "relative_residual": if norm > 0.0 { s.residual / norm } else { s.residual },
        "de2000": de,
        "steps": s.steps,
        "status": s.status.name(),
        "nearest_reachable": s.reachability.as_ref().map(|r| r.nearest.clone()),
        "distance_to_reachable": s.reachability.as_ref().map(|r| r.distance),
        "distance_lower_bound": s.reachability.as_ref().map(|r| r.distance_lower_bound),
        "elapsed_s": s.elapsed.as_secs_f64(),
        "settings": setup.settings,
        "notes": notes(setup),
    })
}

/// What the user should know about how the settings were read (e.g. curves resampled).
fn notes(setup: &Setup) -> Vec<String> {
    let grid = &setup.settings.grid;
    let mut notes = Vec::new();
    for (what, curves) in [
        ("response curves", &setup.space.raw),
        ("basis", &setup.system.basis),
    ] {
        if curves.resampled {
            notes.push(format!(
                "{what} `{}` resampled onto {}–{} nm at {} nm (linear, zero outside their range)",
                curves.name,
                grid.start_nm(),
                grid.end_nm(),
                grid.step_nm()
            ));
        }
    }
    if !setup.space.mapping.is_exact() {
        notes.push(format!(
            "pixels map into `{}` by least squares (fit residual {:.1e})",
            setup.settings.response, setup.space.mapping.fit_residual
        ));
    }
    notes
}
