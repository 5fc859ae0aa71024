//! The entry of the binary: a bad command line in one line of its own (not clap's page), a word
//! that is neither a subcommand nor a file, and what no subcommand does with and without the
//! explorer built in.

use super::common::*;

#[test]
fn a_bad_flag_is_one_line_without_clap_usage_page() {
    let o = metamer(&["reconstruct", "--rgb", "0.1,0.2,0.3", "--nosuch"]);
    assert_eq!(o.status.code(), Some(2));
    assert_one_line_error(&o, "--nosuch");
    let e = stderr(&o);
    // clap's text goes on with a tip, the usage and a pointer to --help: only its first
    // paragraph, what is wrong, is the line.
    assert!(
        !e.contains("Usage") && !e.contains("--help") && !e.contains("tip:"),
        "{e}"
    );
}

#[test]
fn an_existing_file_is_taken_as_an_image_not_a_mistyped_subcommand() {
    let d = fresh_dir("entry");
    let image = d.join("not-an-image.png");
    std::fs::write(&image, "these bytes are not a PNG").unwrap();
    let shot = d.join("shot.png");
    let o = metamer(&[
        image.to_str().unwrap(),
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(!e.contains("neither a subcommand"), "{e}");
    // With the explorer: the image is read before any window opens, and its error fails the
    // command (a screenshot run has no one to read a notice). Without it: the build says so.
    #[cfg(feature = "gui")]
    assert_one_line_error(&o, "not-an-image.png");
    #[cfg(not(feature = "gui"))]
    assert_one_line_error(&o, "built without the `gui` feature");
    assert!(!shot.exists(), "a picture was saved for a failed run");
    // A word that names no file is a mistyped subcommand.
    let o = metamer(&["reconstrct"]);
    assert_one_line_error(&o, "`reconstrct` is neither a subcommand");
}

#[cfg(feature = "gui")]
#[test]
fn a_screenshot_of_a_broken_session_fails_before_any_window() {
    let d = fresh_dir("entry-session");
    let session = d.join("broken.json");
    std::fs::write(&session, "{ not json").unwrap();
    let shot = d.join("shot.png");
    let o = metamer(&[
        "--session",
        session.to_str().unwrap(),
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "broken.json");
    assert!(!shot.exists());
}

#[cfg(not(feature = "gui"))]
#[test]
fn without_the_explorer_no_subcommand_prints_the_help_and_explorer_flags_are_refused() {
    let o = metamer(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let help = stdout(&o);
    assert!(
        help.contains("Usage: metamer") && help.contains("reconstruct"),
        "{help}"
    );
    for args in [
        vec!["--screenshot", "shot.png"],
        vec!["--session", "s.json"],
    ] {
        let o = metamer(&args);
        assert_one_line_error(&o, "built without the `gui` feature");
    }
}

#[test]
fn a_global_flag_goes_before_or_after_the_subcommand_and_explorer_flags_go_without_one() {
    for args in [vec!["--quiet", "curves"], vec!["curves", "--quiet"]] {
        let o = metamer(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(o.stderr.is_empty(), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).contains("srgb"), "{args:?}");
    }
    let o = metamer(&["--quiet", "reconstruct", "--rgb", "0.2,0.3,0.1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = metamer(&["--pick", "1,2", "curves"]);
    assert_eq!(o.status.code(), Some(2));
    assert_one_line_error(&o, "--pick open the explorer and go without a subcommand");
}
