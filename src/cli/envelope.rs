//! `metamer envelope`: the bounds of the metamer set of one colour, as JSON or CSV.

use super::args::{EnvelopeArgs, Format};
use super::output::write_stdout;
use super::reconstruct::{parse_target, settings_from};
use metamer::core::error::Error;
use metamer::core::metamers::envelope::{envelope, Envelope, EnvelopeStatus};
use metamer::core::solve::reconstruct::Setup;
use metamer::core::spectra::space::Target;
use serde_json::json;

/// `envelope`: the bounds of the metamer set, printed whole once computed.
pub(super) fn run_envelope(args: &EnvelopeArgs) -> Result<(), Error> {
    let setup = settings_from(&args.solve)?.prepare()?;
    let target = parse_target(&args.rgb, &setup, args.rgb_space, None)?;
    let e = envelope(&setup.system, &target, args.band)?;
    let text = match args.format {
        Format::Json => envelope_json(&e, &target, &setup).to_string() + "\n",
        Format::Csv => {
            let cell = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
            // Infeasible: the header alone (an empty cell means unbounded, not "no spectrum").
            let mut out = String::from("wavelength_nm,lower,upper\n");
            let rows = if e.status == EnvelopeStatus::Infeasible {
                0
            } else {
                e.wavelengths_nm.len()
            };
            for (i, nm) in e.wavelengths_nm.iter().take(rows).enumerate() {
                let (lo, hi) = (e.lower.get(i).copied(), e.upper.get(i).copied());
                out += &format!("{nm},{},{}\n", cell(lo.flatten()), cell(hi.flatten()));
            }
            out
        }
    };
    if e.status == EnvelopeStatus::Infeasible {
        eprintln!("{}", infeasible_reason(&e, &setup));
    }
    write_stdout(&text)
}

/// Why there are no bounds, in one line.
fn infeasible_reason(e: &Envelope, setup: &Setup) -> String {
    match e.region.empty_at() {
        Some(i) => format!(
            "infeasible: the constraints {} leave no value at {} nm",
            setup.system.constraint.specs().join(" "),
            e.wavelengths_nm[i]
        ),
        None => format!(
            "infeasible: no spectrum under {} has this colour",
            setup.system.constraint.specs().join(" ")
        ),
    }
}

/// The envelope as the JSON of the command-line contract; no bounds at all when infeasible.
fn envelope_json(e: &Envelope, target: &Target, setup: &Setup) -> serde_json::Value {
    let infeasible = e.status == EnvelopeStatus::Infeasible;
    json!({
        "wavelengths_nm": e.wavelengths_nm,
        "lower": (!infeasible).then_some(&e.lower),
        "upper": (!infeasible).then_some(&e.upper),
        "status": e.status.name(),
        "reason": infeasible.then(|| infeasible_reason(e, setup)),
        "window_nm": e.window_nm,
        "samples_at_constraint_limits": (!infeasible).then(|| e.at_region_limits()),
        "programmes_at_reduced_accuracy": e.reduced_accuracy,
        "target": target.0,
        "elapsed_s": e.elapsed.as_secs_f64(),
        "settings": {
            "response": setup.settings.response,
            "constraints": setup.system.constraint.specs(),
            "mode": setup.settings.mode,
            "grid": setup.settings.grid,
        },
    })
}
