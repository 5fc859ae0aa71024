//! Files of colours (`reconstruct --rgb-file`): any bytes end in rows or an error, never a panic;
//! each accepted row then goes through the target checks and the linear-sRGB mapping the command
//! applies.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::core::solve::Settings;
use metamer::core::spectra::colour_rows::colour_rows;
use metamer::core::spectra::{LinearSrgb, Target};
use std::sync::OnceLock;

fuzz_target!(|data: &[u8]| {
    static SETUP: OnceLock<metamer::core::solve::Setup> = OnceLock::new();
    let setup = SETUP.get_or_init(|| Settings::default().prepare().expect("the defaults build"));
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(rows) = colour_rows(text) else {
        return;
    };
    for row in rows {
        assert!(row.line >= 1);
        let target = Target(row.values);
        if target.validate().is_ok() && target.0.len() == 3 {
            let rgb = LinearSrgb([target.0[0], target.0[1], target.0[2]]);
            let t = setup.space.target_from_linear_srgb(rgb);
            assert_eq!(t.0.len(), setup.space.channels());
        }
    }
});
