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
    let problem = if args.solid {
        solid_problem(&setup, &seen)?
    } else {
        body_problem(&setup, &target, &seen, &[])?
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
                Vec::new(),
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
