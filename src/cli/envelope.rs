//! `metamer envelope`: the bounds of the metamer set of one colour, as JSON or CSV.

use super::args::{EnvelopeArgs, Format};
use super::output::{csv_text, write_stdout};
use super::reconstruct::{parse_target, settings_from, FOR_TARGETS};
use metamer::core::error::Error;
use metamer::core::metamers::envelope_record::{infeasible_reason, EnvelopeRecord};
use metamer::core::metamers::{envelope, EnvelopeStatus};

/// `envelope`: the bounds of the metamer set, printed whole once computed.
pub(super) fn run_envelope(args: &EnvelopeArgs) -> Result<(), Error> {
    let setup = settings_from(&args.solve, FOR_TARGETS)?.prepare()?;
    let target = parse_target(&args.rgb, &setup, args.rgb_space, None)?;
    let e = envelope(&setup.system, &target, args.band)?;
    let text = match args.format {
        Format::Json => {
            let record = EnvelopeRecord::of(&e, &target, &setup);
            serde_json::to_string(&record).expect("a record serialises") + "\n"
        }
        Format::Csv => {
            let cell = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
            // Infeasible: the header alone (an empty cell means unbounded, not "no spectrum").
            let mut w = csv::Writer::from_writer(Vec::new());
            // Writing to a Vec cannot fail.
            w.write_record(["wavelength_nm", "lower", "upper"])
                .expect("in-memory CSV");
            if e.status != EnvelopeStatus::Infeasible {
                for (i, nm) in e.wavelengths_nm.iter().enumerate() {
                    let (lo, hi) = (e.lower.get(i).copied(), e.upper.get(i).copied());
                    w.write_record([nm.to_string(), cell(lo.flatten()), cell(hi.flatten())])
                        .expect("in-memory CSV");
                }
            }
            csv_text(w)
        }
    };
    if e.status == EnvelopeStatus::Infeasible {
        eprintln!("{}", infeasible_reason(&e, &setup.system.constraint));
    }
    write_stdout(&text)
}
