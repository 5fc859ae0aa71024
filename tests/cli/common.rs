//! What the command-line tests share: running the binary and reading what it printed.

use std::process::{Command, Output};

pub fn metamer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metamer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// A failure: non-zero exit, nothing on stdout, exactly one line on stderr, no panic.
pub fn assert_one_line_error(o: &Output, needle: &str) {
    let err = stderr(o);
    assert!(!o.status.success(), "exit 0 with stderr {err:?}");
    assert!(o.stdout.is_empty(), "stdout: {}", stdout(o));
    assert_eq!(err.lines().count(), 1, "stderr: {err:?}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(needle), "{err:?} lacks {needle:?}");
}

pub fn tmp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("metamer-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Plants in the cache folder `dir` a Jakob table whose coefficients are all 0, so that every
/// look-up gives the sigmoid of 0, a flat 0.5: a command that reads the user's cache folder
/// answers with it, one that looked elsewhere would generate the real table and answer with the
/// colour's own spectrum. Returns the grid's length.
pub fn plant_flat_jakob_table(dir: &std::path::Path) -> usize {
    use metamer::core::methods::jakob2019::cache;
    use metamer::core::methods::{Frame, JAKOB_TABLE_RESOLUTION};
    std::fs::create_dir_all(dir).unwrap();
    let frame = Frame::new().unwrap();
    let (res, samples) = (JAKOB_TABLE_RESOLUTION, frame.samples());
    let zeros = vec![0.0f32; 3 * res * res * res * 3];
    let bytes = cache::encode(res, samples, &cache::fingerprint(&frame), &zeros);
    cache::save(&cache::path(dir, res, samples), &bytes).unwrap();
    samples
}

/// A new, empty temporary folder for one test (`name` tells them apart; the process id, runs).
pub fn fresh_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("metamer-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
