//! Session files (`--session FILE.json`, the explorer's *Session → Open*): any bytes end in a
//! session or an error, never a panic. Build with `--features session` (it needs the explorer).
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::app::state::session_file::parse;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // The loader reads the file as UTF-8 text and refuses anything else before parsing.
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = parse(text, Path::new("fuzz/session.json"));
});
