//! Sessions as JSON files: the image (by path), the settings, the view options, the selection and
//! A, so that a session can be saved, mailed and reopened as it was.
//!
//! ```json
//! {"format": "metamer-session", "version": 1, "image": "photo.png" | null (the built-in scene),
//!  "choices": {…}, "settings": {…}, "view": {…},
//!  "selection": {"kind": "pixel", "x": 10, "y": 20} | {"kind": "region", …} | {"kind": "none"},
//!  "pinned": {"x": 10, "y": 20, "choices": {…}} | null}
//! ```
//!
//! A session keeps inputs, not results: the picks and their settings. On loading, the pick is
//! solved again and so is A (in the background), exactly as when they were made. `settings` is
//! what the choices build, written for people and scripts reading the file; loading uses
//! `choices`. Missing `choices` or `view` fields take their defaults, so a hand-written session
//! need only say what differs. A file is written through [`PartialFile`](crate::core::partial_file::PartialFile) (never half-written) and checked in
//! full before anything of the running session changes.

use crate::app::state::choices::Choices;
use crate::app::state::session::{Selection, Session, ViewOptions};
use crate::core::image::pixel::PixelRect;
use crate::core::partial_file::write_bytes;
use crate::core::solve::reconstruct::Settings;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The value of `format`.
pub const FORMAT: &str = "metamer-session";
/// The version this program writes and reads.
pub const VERSION: u32 = 1;

/// The selection as saved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SavedSelection {
    /// Nothing selected.
    None,
    /// One pixel.
    Pixel {
        /// The pixel's column.
        x: usize,
        /// The pixel's row.
        y: usize,
    },
    /// A rectangle (its fields beside the tag: `{"kind": "region", "x": …, "y": …, "width": …,
    /// "height": …}`).
    Region(PixelRect),
}

/// A pick with its own settings: spectrum A of the A/B view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedPick {
    /// Column.
    pub x: usize,
    /// Row.
    pub y: usize,
    /// The settings it was solved with.
    pub choices: Choices,
}

/// A saved session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The image file; `None` for the built-in scene.
    pub image: Option<PathBuf>,
    /// The settings panel's choices.
    pub choices: Choices,
    /// The core settings the choices build (informative).
    #[serde(default)]
    pub settings: Option<Settings>,
    /// The view options.
    #[serde(default)]
    pub view: ViewOptions,
    /// The selection.
    pub selection: SavedSelection,
    /// A of the A/B view.
    #[serde(default)]
    pub pinned: Option<SavedPick>,
}

impl SessionFile {
    /// The session as it is now.
    pub fn of(session: &Session) -> Self {
        Self {
            format: FORMAT.into(),
            version: VERSION,
            image: session.image_path.clone(),
            choices: session.saved.choices.clone(),
            settings: session.setup.as_ref().ok().map(|s| s.settings.clone()),
            view: session.saved.view.clone(),
            selection: match session.selection {
                Selection::None => SavedSelection::None,
                Selection::Pixel { x, y } => SavedSelection::Pixel { x, y },
                Selection::Region(r) => SavedSelection::Region(r),
            },
            pinned: session.pinned.as_ref().map(|a| SavedPick {
                x: a.pixel.0,
                y: a.pixel.1,
                choices: a.choices.clone(),
            }),
        }
    }
}

/// Writes `file` as pretty JSON at `path`, with its image path as [`stored_image_path`] gives it.
pub fn save(file: &SessionFile, path: &Path) -> Result<(), String> {
    let mut file = file.clone();
    file.image = file.image.map(|image| stored_image_path(&image, path));
    let text = serde_json::to_string_pretty(&file).map_err(|e| e.to_string())?;
    write_bytes(path, text.as_bytes()).map_err(|e| e.to_string())
}

/// The image path as a session file at `session` stores it, so that [`load`] (which reads a
/// relative path from the session file's folder) finds the same file: relative to that folder
/// when the image is inside it (the two can move together), absolute otherwise. The image path
/// as the explorer holds it may be relative to the working directory, which the file knows
/// nothing of.
pub fn stored_image_path(image: &Path, session: &Path) -> PathBuf {
    let absolute = |p: &Path| {
        std::fs::canonicalize(p)
            .or_else(|_| std::path::absolute(p))
            .unwrap_or_else(|_| p.to_path_buf())
    };
    let image = absolute(image);
    let folder = absolute(session.parent().unwrap_or(Path::new(".")));
    match image.strip_prefix(&folder) {
        Ok(inside) => inside.to_path_buf(),
        Err(_) => image,
    }
}

/// Reads and checks a session file: one line saying what is wrong, naming the file.
pub fn load(path: &Path) -> Result<SessionFile, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    parse(&text, path)
}

/// Checks the `text` of a session file that was read from `path` (named in every error; a
/// relative image path is taken relative to its folder): [`load`] without the reading, so the
/// fuzz target can reach every check.
pub fn parse(text: &str, path: &Path) -> Result<SessionFile, String> {
    let at = path.display();
    // (An editor's "UTF-8 with BOM" starts with a byte-order mark, which JSON does not allow.)
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("{at}: not JSON: {e}"))?;
    if value.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
        return Err(format!(
            "{at}: not a Metamer session (no \"format\": \"{FORMAT}\")"
        ));
    }
    match value.get("version").and_then(|v| v.as_u64()) {
        Some(v) if v == u64::from(VERSION) => {}
        v => {
            return Err(format!(
                "{at}: session version {} is not the {VERSION} this program reads",
                v.map_or("(none)".to_string(), |v| v.to_string())
            ))
        }
    }
    let mut file: SessionFile = serde_json::from_value(value).map_err(|e| format!("{at}: {e}"))?;
    // A relative image path is relative to the session file's folder.
    if let Some(image) = file.image.as_mut().filter(|i| i.is_relative()) {
        *image = path.parent().unwrap_or(Path::new(".")).join(&*image);
    }
    // The settings must build before anything changes.
    file.choices
        .to_settings()
        .prepare()
        .map_err(|e| format!("{at}: the saved settings do not build: {e}"))?;
    if let Some(a) = &file.pinned {
        a.choices
            .to_settings()
            .prepare()
            .map_err(|e| format!("{at}: A's saved settings do not build: {e}"))?;
    }
    if let Some(image) = &file.image {
        if !image.is_file() {
            return Err(format!("{at}: its image {} is not a file", image.display()));
        }
    }
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stored path, read back as `load` reads it, names the same file wherever the session
    /// is saved; inside the session's folder it is stored relative, so the two can move.
    #[test]
    fn a_stored_image_path_finds_the_image_from_the_session_file() {
        let root =
            std::env::temp_dir().join(format!("metamer-session-paths-{}", std::process::id()));
        let sub = root.join("sessions");
        std::fs::create_dir_all(&sub).unwrap();
        let image = root.join("photo.png");
        std::fs::write(&image, b"not really a png").unwrap();
        let canonical = std::fs::canonicalize(&image).unwrap();
        for session in [root.join("s.json"), sub.join("s.json")] {
            let stored = stored_image_path(&image, &session);
            let read_back = session.parent().unwrap().join(&stored);
            assert_eq!(
                std::fs::canonicalize(read_back).unwrap(),
                canonical,
                "{stored:?}"
            );
        }
        assert_eq!(
            stored_image_path(&image, &root.join("s.json")),
            Path::new("photo.png")
        );
        assert!(stored_image_path(&image, &sub.join("s.json")).is_absolute());
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// A region is stored as its four numbers beside the tag, as sessions have always stored it.
    #[test]
    fn a_region_is_stored_flat_beside_its_tag() {
        let saved = SavedSelection::Region(PixelRect::new(1, 2, 3, 4));
        let text = serde_json::to_string(&saved).unwrap();
        assert_eq!(
            text,
            r#"{"kind":"region","x":1,"y":2,"width":3,"height":4}"#
        );
        assert_eq!(
            serde_json::from_str::<SavedSelection>(&text).unwrap(),
            saved
        );
    }

    /// The shipped sessions (the seeds of the session loader, as in `fuzz/`), each read whole.
    fn session_seeds() -> Vec<Vec<u8>> {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("screenshots/sessions");
        let mut seeds: Vec<Vec<u8>> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| std::fs::read(e.unwrap().path()).unwrap())
            .collect();
        seeds.sort();
        seeds
    }

    #[test]
    fn the_shipped_sessions_parse() {
        for seed in session_seeds() {
            let text = String::from_utf8(seed).unwrap();
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("screenshots/sessions/x.json");
            parse(&text, &path).unwrap();
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 1500,
            failure_persistence: None,
            ..proptest::prelude::ProptestConfig::default()
        })]

        /// Byte flips, inserts and cuts of a shipped session end in a session or a one-line
        /// error naming the file, never a panic: the bounded part of the session fuzz target.
        #[test]
        fn damaged_sessions_are_read_or_refused_never_a_panic(
            seed in 0usize..8,
            edits in proptest::collection::vec((0usize..4, proptest::prelude::any::<usize>(), proptest::prelude::any::<u8>()), 1..6),
        ) {
            let seeds = session_seeds();
            let mut bytes = seeds[seed % seeds.len()].clone();
            for (kind, at, byte) in edits {
                let n = bytes.len().max(1);
                match kind {
                    0 if !bytes.is_empty() => bytes[at % n] = byte,
                    1 => bytes.insert(at % (bytes.len() + 1), byte),
                    2 if !bytes.is_empty() => {
                        bytes.remove(at % n);
                    }
                    _ => bytes.truncate(at % n),
                }
            }
            let text = String::from_utf8_lossy(&bytes);
            let path = Path::new("fuzzed/session.json");
            if let Err(e) = parse(&text, path) {
                proptest::prop_assert!(e.starts_with("fuzzed/session.json: ") && !e.contains('\n'), "{}", e);
            }
        }
    }
}
