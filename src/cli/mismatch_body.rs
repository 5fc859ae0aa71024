//! `metamer mismatch-body`: the metamer mismatch body of one colour (or the object-colour solid of
//! the second viewing) as JSON, PLY or OBJ.

use super::args::{MeshFormat, MismatchBodyArgs};
use super::output::write_stdout;
use super::reconstruct::{parse_target, settings_from, FOR_TARGETS};
use metamer::core::error::Error;
use metamer::core::metamers::body::{mismatch_body, BodyOptions, BodyStatus};
use metamer::core::metamers::body_record::{obj, ply, reason, BodyRecord};
use metamer::core::metamers::body_setup::{body_problem, solid_problem, OtherViewing};
use metamer::core::solve::control::Control;
use metamer::core::solve::Setup;
use metamer::core::spectra::colour_rows::numbers;
use metamer::core::spectra::space::{ResponseSpace, Target};
use std::sync::atomic::AtomicBool;

/// `mismatch-body`: computed whole, then printed. An empty or unbounded body is a JSON record with
/// its reason (also on stderr) and exit 0; as a mesh it is an error, since there is no mesh.
pub(super) fn run_mismatch_body(args: &MismatchBodyArgs) -> Result<(), Error> {
    let setup = settings_from(&args.solve, FOR_TARGETS)?.prepare()?;
    let target = parse_target(&args.rgb, &setup, args.rgb_space, None)?;
    if args.second_illuminant.is_none() && args.second_response.is_none() && !args.solid {
        return Err(Error::BadArgument(
            "mismatch-body needs a second viewing: --second-illuminant NAME|FILE.csv and/or --second-response NAME|FILE.csv".into(),
        ));
    }
    let second = OtherViewing {
        illuminant: args.second_illuminant.clone(),
        response: args.second_response.clone(),
    };
    let seen = second.space(&setup)?;
    let (also, also_labels) = further_viewings(args, &setup)?;
    if args.solid && !also.is_empty() {
        return Err(Error::BadArgument(
            "--solid fixes no colour: it takes no --also-rgb".into(),
        ));
    }
    let problem = if args.solid {
        solid_problem(&setup, &seen)?
    } else {
        body_problem(&setup, &target, &seen, &also)?
    };
    let options = BodyOptions {
        tolerance: args.tolerance,
        max_directions: args.directions,
    };
    let never = AtomicBool::new(false);
    let control = Control {
        cancel: &never,
        progress: &|_| {},
    };
    let body = mismatch_body(&problem, options, &control)?;
    let why = reason(&body, &setup);
    let text = match args.format {
        MeshFormat::Json => {
            let record = BodyRecord::of(
                &body,
                &target,
                &setup,
                args.tolerance,
                second.label(&setup),
                also_labels,
            );
            serde_json::to_string(&record).expect("a record serialises") + "\n"
        }
        MeshFormat::Ply | MeshFormat::Obj if body.status != BodyStatus::Ok => {
            return Err(Error::BadArgument(format!(
                "no mesh to write: {}",
                why.unwrap_or_default()
            )));
        }
        MeshFormat::Ply => ply(&body),
        MeshFormat::Obj => obj(&body),
    };
    if let Some(why) = why {
        eprintln!("{why}");
    }
    write_stdout(&text)
}

/// A further viewing and the colour fixed under it.
type FixedViewing = (ResponseSpace, Target);

/// The further fixed viewings: the k-th `--also-rgb` under the k-th `--also-illuminant` and/or
/// `--also-response` (each list as long as `--also-rgb`, or empty), with their labels.
fn further_viewings(
    args: &MismatchBodyArgs,
    setup: &Setup,
) -> Result<(Vec<FixedViewing>, Vec<String>), Error> {
    let n = args.also_rgb.len();
    for (flag, list) in [
        ("--also-illuminant", &args.also_illuminant),
        ("--also-response", &args.also_response),
    ] {
        if !list.is_empty() && list.len() != n {
            return Err(Error::BadArgument(format!(
                "{flag} was given {} times for {n} --also-rgb: give one per further colour (or none)",
                list.len()
            )));
        }
    }
    if n > 0 && args.also_illuminant.is_empty() && args.also_response.is_empty() {
        return Err(Error::BadArgument(
            "--also-rgb needs its viewing: --also-illuminant NAME|FILE.csv and/or --also-response NAME|FILE.csv".into(),
        ));
    }
    let mut viewings = Vec::with_capacity(n);
    let mut labels = Vec::with_capacity(n);
    for (k, rgb) in args.also_rgb.iter().enumerate() {
        let viewing = OtherViewing {
            illuminant: args.also_illuminant.get(k).cloned(),
            response: args.also_response.get(k).cloned(),
        };
        let space = viewing.space(setup)?;
        let colour = Target(numbers(rgb.split(','), &format!("--also-rgb {rgb}: "))?);
        labels.push(viewing.label(setup));
        viewings.push((space, colour));
    }
    Ok((viewings, labels))
}
