//! `metamer reconstruct`: one colour (`--rgb`) or a file of them (`--rgb-file`), by the solver or by
//! a reference method (`--method`), printed as the JSON lines or the CSV of the command-line contract.

use super::args::{Format, ReconstructArgs, RgbSpace, SolverFlags};
use super::output::{spectra_csv, write_stdout};
use metamer::core::error::Error;
use metamer::core::export::batch_npz::{
    method_arrays, solution_arrays, spectra_array, write_npy, write_npz, NamedArray,
};
use metamer::core::methods::record::MethodRecord;
use metamer::core::methods::{Frame, Method, Preparation};
use metamer::core::names::Choice;
use metamer::core::solve::record::BatchScale;
use metamer::core::solve::SolutionRecord;
use metamer::core::solve::{reconstruct_many, Finish, Settings, Setup, Solution, Status};
use metamer::core::spectra::colour_npy::colour_array_shaped;
use metamer::core::spectra::colour_rows::{colour_rows, numbers};
use metamer::core::spectra::space::Achieved;
use metamer::core::spectra::Target;
use rayon::prelude::*;
use std::path::PathBuf;

/// Colours per parallel chunk of a batch file.
const BATCH_CHUNK: usize = 256;

pub(super) fn run_reconstruct(args: &ReconstructArgs) -> Result<(), Error> {
    if let Some(name) = &args.method {
        return run_method(args, name);
    }
    if let Some(second) = &args.second_rgb {
        return run_two_viewings(args, second);
    }
    let sink = Sink::of(args)?;
    let settings = settings_from(&args.solve, FOR_TARGETS)?;
    let setup = settings.prepare()?;
    let batch = match (&args.rgb, &args.rgb_file) {
        (Some(rgb), _) => Batch {
            rows: vec![Ok(parse_target(rgb, &setup, args.rgb_space, None)?)],
            at: vec![String::new()],
            lead: vec![1],
        },
        (None, Some(path)) => read_targets(path, &setup, args.rgb_space)?,
        (None, None) => return Err(Error::BadArgument("give --rgb or --rgb-file".into())),
    };
    // All rows are solved before anything is printed, so a failure leaves no partial output.
    // (In chunks, each solved several colours at a time: `reconstruct_many`.) A row whose numbers
    // are no target is `invalid`, with its reason, and the others are solved: the Python
    // package's rule.
    let valid: Vec<Target> = batch
        .rows
        .iter()
        .filter_map(|r| r.as_ref().ok())
        .cloned()
        .collect();
    let mut solved = valid
        .par_chunks(BATCH_CHUNK)
        .flat_map_iter(|chunk| reconstruct_many(chunk, &setup))
        .collect::<Vec<_>>()
        .into_iter();
    let (channels, samples) = (setup.space.channels(), setup.settings.grid.len());
    // A row the solver refuses (e.g. a spectrum beyond f64 once scaled back) is that row's
    // `invalid` too, as in Python.
    let mut invalid: Vec<Option<String>> = Vec::with_capacity(batch.rows.len());
    let mut solutions: Vec<Solution> = Vec::with_capacity(batch.rows.len());
    for (row, at) in batch.rows.iter().zip(&batch.at) {
        let outcome = match row {
            Ok(_) => solved
                .next()
                .expect("one solution per valid row")
                .map_err(|e| format!("{at}{e}")),
            Err(why) => Err(why.clone()),
        };
        match outcome {
            Ok(s) => {
                solutions.push(s);
                invalid.push(None);
            }
            Err(why) => {
                solutions.push(no_solution(channels, samples));
                invalid.push(Some(why));
            }
        }
    }
    if args.rgb.is_some() {
        // (One colour given on the command line: its refusal is the command's error.)
        if let Some(Some(why)) = invalid.first() {
            return Err(Error::BadArgument(why.clone()));
        }
    }
    // A batch wholly out of reach on another scale (0–100 XYZ) is said once, as Python says it.
    let scale = solutions
        .iter()
        .zip(&invalid)
        .filter(|(_, bad)| bad.is_none())
        .fold(BatchScale::default(), |mut b, (s, _)| {
            b.add(s);
            b
        });
    if let (Some(note), false) = (scale.note(), super::output::quiet()) {
        eprintln!("metamer: {note}");
    }
    let bad = invalid.iter().flatten().count();
    if bad > 0 && !super::output::quiet() {
        eprintln!(
            "metamer: {bad} of {} rows are no colour (NaN, infinite or out of range): status \
             `invalid`, with the reason in `error`",
            invalid.len()
        );
    }
    let spectra: Vec<&[f64]> = solutions.iter().map(|s| s.values.as_slice()).collect();
    // How the --rgb numbers were read, beside the settings they were solved with.
    let mut settings_json = serde_json::to_value(&setup.settings).expect("settings serialise");
    settings_json["rgb_space"] = rgb_space_name(args.rgb_space).into();
    let record = |(s, bad): (&Solution, &Option<String>)| -> serde_json::Value {
        let mut v = match bad {
            // (No number is written for a row that has none: no nulls, no NaNs.)
            Some(why) => serde_json::json!({ "status": "invalid", "error": why }),
            None => serde_json::to_value(SolutionRecord::of(s, &setup, args.rgb_space.input()))
                .expect("a record serialises"),
        };
        v["settings"] = settings_json.clone();
        v
    };
    match sink {
        Sink::Text(format, to) => {
            let text = match format {
                Format::Json => solutions
                    .iter()
                    .zip(&invalid)
                    .map(|row| record(row).to_string() + "\n")
                    .collect::<String>(),
                Format::Csv => spectra_csv(&spectra, &setup.settings.grid),
            };
            emit(&text, to.as_deref())
        }
        Sink::Npz(path) => {
            let mut arrays = solution_arrays(
                &solutions,
                &invalid,
                &setup,
                args.rgb_space.input(),
                &settings_json.to_string(),
            )?;
            batch.shape(&mut arrays);
            write_npz(&path, &arrays)
        }
        Sink::Npy(path) => write_npy(&path, &spectra_array(&spectra)?),
    }
}

/// The colours of a batch, each a target or the reason it is none, and the shape of their
/// leading axes in the input (`[N]` for a table, `[H, W]` for an image's `.npy`).
struct Batch {
    rows: Vec<Result<Target, String>>,
    /// Where each row is, to start its messages: `FILE: line 3: `, `FILE: row 2: `.
    at: Vec<String>,
    lead: Vec<usize>,
}

impl Batch {
    /// Gives the per-colour arrays of `arrays` the input's leading shape (an image's (H, W)
    /// instead of H·W rows), when it has more than one axis.
    fn shape(&self, arrays: &mut [NamedArray<'_>]) {
        let n = self.rows.len() as u64;
        if self.lead.len() < 2 {
            return;
        }
        for a in arrays.iter_mut() {
            if a.name != "wavelengths_nm" && a.shape.first() == Some(&n) {
                let rest = a.shape[1..].to_vec();
                a.shape = self.lead.iter().map(|&d| d as u64).chain(rest).collect();
            }
        }
    }
}

/// The numbers of a row that has no solution: NaN spectrum, colours and residual, no steps.
/// (Its status and reason are the batch's `invalid` entry; this only fills the columns.)
fn no_solution(channels: usize, samples: usize) -> Solution {
    Solution {
        values: vec![f64::NAN; samples],
        target: Target(vec![f64::NAN; channels]),
        achieved: Achieved(vec![f64::NAN; channels]),
        residual: f64::NAN,
        threshold: f64::NAN,
        steps: 0,
        status: Status::Infeasible,
        elapsed: std::time::Duration::ZERO,
        reachability: None,
        finish: Finish::Solver,
    }
}

/// Where `reconstruct` writes its results: text (JSON lines or CSV) to standard output or to a
/// file, or NumPy arrays, chosen by `--out`'s extension.
enum Sink {
    Text(Format, Option<PathBuf>),
    Npz(PathBuf),
    Npy(PathBuf),
}

impl Sink {
    /// The sink `args` ask for; a `--out` extension that names no format is refused before any
    /// work is done.
    fn of(args: &ReconstructArgs) -> Result<Self, Error> {
        let Some(path) = &args.out else {
            return Ok(Sink::Text(args.format, None));
        };
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        Ok(match extension.as_deref() {
            Some("npz") => Sink::Npz(path.clone()),
            Some("npy") => Sink::Npy(path.clone()),
            Some("json" | "jsonl") => Sink::Text(Format::Json, Some(path.clone())),
            Some("csv") => Sink::Text(Format::Csv, Some(path.clone())),
            _ => {
                return Err(Error::BadArgument(format!(
                    "{}: --out names its format by extension: .npz (NumPy arrays of every \
                     field), .npy (the spectra), .json or .jsonl (JSON lines), .csv",
                    path.display()
                )))
            }
        })
    }
}

/// `text` to standard output, or to `file` whole or not at all.
fn emit(text: &str, file: Option<&std::path::Path>) -> Result<(), Error> {
    match file {
        None => write_stdout(text),
        Some(path) => metamer::core::partial_file::write_bytes(path, text.as_bytes()),
    }
}

/// `reconstruct --method NAME`: a reference method on the targets, in its frame.
fn run_method(args: &ReconstructArgs, name: &str) -> Result<(), Error> {
    use metamer::core::methods::frame::{MODE, RESPONSE};
    let sink = Sink::of(args)?;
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
    // (Methods have no status to give a row that is no target: such a row fails the call.)
    let targets: Vec<Target> = match (&args.rgb, &args.rgb_file) {
        (Some(rgb), _) => vec![parse_target(rgb, &setup, args.rgb_space, None)?],
        (None, Some(path)) => read_targets(path, &setup, args.rgb_space)?
            .rows
            .into_iter()
            .collect::<Result<_, String>>()
            .map_err(Error::BadArgument)?,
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
    let records = || {
        results
            .iter()
            .map(|(t, r, secs)| MethodRecord::of(&method, &frame, t, r, *secs))
    };
    let spectra: Vec<&[f64]> = results
        .iter()
        .map(|(_, r, _)| r.values.as_slice())
        .collect();
    match sink {
        Sink::Text(format, to) => {
            let text = match format {
                Format::Json => records()
                    .map(|r| serde_json::to_string(&r).expect("a record serialises") + "\n")
                    .collect::<String>(),
                Format::Csv => spectra_csv(&spectra, frame.grid()),
            };
            emit(&text, to.as_deref())
        }
        Sink::Npz(path) => write_npz(&path, &method_arrays(&records().collect::<Vec<_>>())?),
        Sink::Npy(path) => write_npy(&path, &spectra_array(&spectra)?),
    }
}

/// The spelling of an `--rgb-space` value.
fn rgb_space_name(space: RgbSpace) -> String {
    use clap::ValueEnum;
    space
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_string())
}

/// What a command assumes when `--mode` and `--constraint` are not given.
#[derive(Debug, Clone, Copy)]
pub(super) struct Defaults {
    /// The mode's spelling.
    pub mode: &'static str,
    /// The constraint chain's spellings.
    pub constraints: &'static [&'static str],
}

/// A target in the response space: emitted light, S ≥ 0 (the paper's constraint).
pub(super) const FOR_TARGETS: Defaults = Defaults {
    mode: "emission",
    constraints: &["nonneg"],
};

/// A photograph: its pixels are surfaces under daylight, reflectances in [0, 1] (the explorer's
/// defaults too, so "default" slices of a photo are the same in both).
pub(super) const FOR_IMAGES: Defaults = Defaults {
    mode: "reflectance:d65",
    constraints: &["box:0,1"],
};

/// The core settings named by the flags, with `defaults` where `--mode` or `--constraint` is not given.
pub(super) fn settings_from(args: &SolverFlags, defaults: Defaults) -> Result<Settings, Error> {
    let rel_eps = match (args.eps, args.rel_eps) {
        (None, None) => Settings::default().rel_eps,
        (_, rel) => rel,
    };
    Ok(Settings {
        response: args.response.clone(),
        basis: args.basis.clone(),
        constraints: if args.constraints.is_empty() {
            defaults.constraints.iter().map(|c| c.to_string()).collect()
        } else {
            args.constraints.clone()
        },
        mode: args.mode.clone().unwrap_or_else(|| defaults.mode.into()),
        eps: args.eps,
        rel_eps,
        max_steps: args.max_steps,
        order: args.order.name().to_string(),
        solver: args.solver.name().to_string(),
        grid: args.grid,
        dual_basis: args.dual_basis,
        fallback: !args.no_fallback,
        luminance: args.luminance.clone(),
    })
}

/// A target from `a,b,c`: finite numbers, one per channel (or three for an sRGB pixel, then mapped).
pub(super) fn parse_target(
    text: &str,
    setup: &Setup,
    space: RgbSpace,
    line: Option<usize>,
) -> Result<Target, Error> {
    let at = line.map_or(String::new(), |l| format!("line {l}: "));
    let values = numbers(text.split(','), &at)?;
    target_of_values(values, setup, space, &at)
}

/// A target from its numbers (see [`parse_target`]); `at` starts any error.
fn target_of_values(
    values: Vec<f64>,
    setup: &Setup,
    space: RgbSpace,
    at: &str,
) -> Result<Target, Error> {
    space.input().target(values, &setup.space, at)
}

/// Every target of a CSV file (the format of [`colour_rows`]: rows `r,g,b`, an optional header
/// line, blank lines and `#` comments skipped), with the file and line named in any error; or of
/// a `.npy` array ([`colour_array_shaped`]: a table (N, C), or an image (H, W, C) whose shape
/// the `.npz` keeps), with the file and the row (from 0, as numpy counts) named.
///
/// What is wrong with the file (unreadable, not a table, a word where a number belongs, a row
/// with another number of values than the space's channels) refuses it whole; a row whose numbers
/// are no target (NaN, infinite, an encoded value outside 0–1) is that row's reason.
fn read_targets(path: &PathBuf, setup: &Setup, space: RgbSpace) -> Result<Batch, Error> {
    let in_file = |e: Error| format!("{}: {e}", path.display());
    let row_of = |values: Vec<f64>, at: String| -> Result<Result<Target, String>, Error> {
        match target_of_values(values, setup, space, &at) {
            Ok(t) => Ok(Ok(t)),
            Err(e @ Error::Mismatch { .. }) => Err(Error::BadArgument(in_file(e))),
            Err(e) => Ok(Err(in_file(e))),
        }
    };
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    if is_npy {
        let bytes = std::fs::read(path).map_err(|e| Error::read(path, e))?;
        let (rows, lead) =
            colour_array_shaped(&bytes).map_err(|e| Error::BadArgument(in_file(e)))?;
        let at: Vec<String> = (0..rows.len())
            .map(|i| format!("{}: row {i}: ", path.display()))
            .collect();
        let rows = rows
            .into_iter()
            .enumerate()
            .map(|(i, row)| row_of(row, format!("row {i}: ")))
            .collect::<Result<_, _>>()?;
        return Ok(Batch { rows, at, lead });
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::read(path, e))?;
    let parsed = colour_rows(&text).map_err(|e| Error::BadArgument(in_file(e)))?;
    let at: Vec<String> = parsed
        .iter()
        .map(|row| format!("{}: line {}: ", path.display(), row.line))
        .collect();
    let rows: Vec<_> = parsed
        .into_iter()
        .map(|row| row_of(row.values, format!("line {}: ", row.line)))
        .collect::<Result<_, _>>()?;
    let lead = vec![rows.len()];
    Ok(Batch { rows, at, lead })
}

/// `reconstruct --rgb … --second-rgb …`: one spectrum with a colour under each of two viewings,
/// printed as one JSON object (the contract's fields over the stacked 6-vector, then each
/// viewing's own target and achieved colour).
fn run_two_viewings(args: &ReconstructArgs, second_rgb: &str) -> Result<(), Error> {
    use metamer::core::metamers::body_setup::OtherViewing;
    use metamer::core::metamers::two_viewings::solve_two_viewings;
    if args.second_illuminant.is_none() && args.second_response.is_none() {
        return Err(Error::BadArgument(
            "--second-rgb needs a second viewing: --second-illuminant NAME|FILE.csv and/or --second-response NAME|FILE.csv".into(),
        ));
    }
    let setup = settings_from(&args.solve, FOR_TARGETS)?.prepare()?;
    let rgb = args.rgb.as_deref().unwrap_or_default();
    let first = parse_target(rgb, &setup, args.rgb_space, None)?;
    let viewing = OtherViewing {
        illuminant: args.second_illuminant.clone(),
        response: args.second_response.clone(),
    };
    let seen = viewing.space(&setup)?;
    let values = numbers(second_rgb.split(','), "--second-rgb: ")?;
    let second = Target(values);
    let s = solve_two_viewings(&setup, &first, &seen, &second)?;
    let n = first.0.len();
    let mut settings_json = serde_json::to_value(&setup.settings).expect("settings serialise");
    settings_json["rgb_space"] = rgb_space_name(args.rgb_space).into();
    let mut v = serde_json::json!({
        "wavelengths_nm": setup.settings.grid.wavelengths_nm(),
        "values": s.values,
        "target": s.target.0,
        "achieved": s.achieved.0,
        "residual": s.residual,
        "threshold": s.threshold,
        "steps": s.steps,
        "status": s.status.name(),
        "elapsed_s": s.elapsed.as_secs_f64(),
        "first": {"target": &s.target.0[..n], "achieved": &s.achieved.0[..n]},
        "second": {
            "viewing": viewing.label(&setup),
            "target": &s.target.0[n..],
            "achieved": &s.achieved.0[n..],
        },
        "settings": settings_json,
    });
    if let Some(r) = &s.reachability {
        v["distance_to_reachable"] = r.distance.into();
        v["distance_lower_bound"] = r.distance_lower_bound.into();
    }
    emit(&(v.to_string() + "\n"), None)
}
