//! File dialogs, and the typed path that stands in when there is none.
//!
//! The native dialogs come from rfd, which on Linux asks the XDG desktop portal and falls back to
//! zenity. Without either (a bare window manager, a container, a remote X session) rfd returns
//! "nothing chosen", exactly as if the user had cancelled, and says why only in its log. So a
//! small logger ([`install_logger`]) keeps the last error rfd logs on this thread: a dialog that
//! returns nothing after such an error is [`Answer::Unavailable`], and the explorer then says so in
//! the status bar and offers a text field for the path ([`PathPrompt`]), which goes through the
//! same command, so the same checks, as a chosen path (the explorer's `apply` maps a purpose and
//! a path to that command).

use crate::app::state::features::ExportKind;
use crate::core::figure::data::Figure;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What a path is asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum PathPurpose {
    /// An image to open.
    OpenImage,
    /// A session file to open.
    OpenSession,
    /// Where to save the session.
    SaveSession,
    /// Where to export (a file, or a folder for slice PNGs).
    Export(ExportKind),
    /// Where to save a plot, as `svg` or `png`.
    SavePlot(Box<Figure>, &'static str),
}

impl PathPurpose {
    /// What the prompt asks, e.g. "Image to open".
    pub fn title(&self) -> String {
        match self {
            Self::OpenImage => "Image to open".into(),
            Self::OpenSession => "Session file to open".into(),
            Self::SaveSession => "Save the session as".into(),
            Self::Export(ExportKind::SlicesPng { .. }) => "Folder for the slice PNGs".into(),
            Self::Export(kind) => format!("Export to ({})", kind.default_name()),
            Self::SavePlot(_, format) => format!("Save the plot as ({format})"),
        }
    }

    /// The file name a dialog suggests, and the extension a saved file must have.
    fn save_as(&self) -> Option<(&str, String)> {
        match self {
            Self::SaveSession => Some(("json", "session.json".into())),
            Self::Export(ExportKind::SlicesPng { .. }) => None,
            Self::Export(kind) => {
                let name = kind.default_name();
                let ext = Path::new(name).extension()?.to_str()?;
                Some((ext, name.to_string()))
            }
            Self::SavePlot(figure, format) => {
                Some((format, format!("{}.{format}", file_stem(&figure.title))))
            }
            Self::OpenImage | Self::OpenSession => None,
        }
    }

    /// Checks a typed path as far as can be known before the command runs: a file to open must
    /// exist, a folder to export into must be one, a file to save must have an existing folder.
    /// The command then checks the rest (the image decodes, the session parses) as for a chosen
    /// path.
    pub fn check(&self, path: &Path) -> Result<(), String> {
        let shown = path.display();
        match self {
            // (A folder of band images is a spectral image.)
            Self::OpenImage if !path.is_file() && !path.is_dir() => {
                Err(format!("{shown} is not a file or a folder of band images"))
            }
            Self::OpenSession if !path.is_file() => Err(format!("{shown} is not a file")),
            Self::Export(ExportKind::SlicesPng { .. }) if !path.is_dir() => {
                Err(format!("{shown} is not a folder"))
            }
            Self::OpenImage | Self::OpenSession | Self::Export(ExportKind::SlicesPng { .. }) => {
                Ok(())
            }
            _ => {
                let folder = match path.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p,
                    _ => Path::new("."),
                };
                if path.file_name().is_none() || path.is_dir() {
                    Err(format!("{shown} is not a file name"))
                } else if !folder.is_dir() {
                    Err(format!("the folder {} does not exist", folder.display()))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// `path` as the purpose uses it: a file to save without its format's extension gets it.
    pub fn completed(&self, path: PathBuf) -> PathBuf {
        match self.save_as() {
            Some((ext, _)) => with_extension(path, ext),
            None => path,
        }
    }
}

/// `path`, with `.ext` added unless it already ends so (case-insensitive).
pub fn with_extension(path: PathBuf, ext: &str) -> PathBuf {
    let has = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if has {
        path
    } else {
        let mut name = path.into_os_string();
        name.push(format!(".{ext}"));
        PathBuf::from(name)
    }
}

/// A lowercase file stem from a plot title ("Metamers of the pick" → "metamers_of_the_pick").
pub fn file_stem(title: &str) -> String {
    let s: String = title
        .chars()
        .map(|c| {
            if c.is_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    s.trim_matches('_').to_string()
}

/// The typed path the explorer asks for when no dialog could open.
#[derive(Debug, Clone, PartialEq)]
pub struct PathPrompt {
    /// What the path is for.
    pub purpose: PathPurpose,
    /// What has been typed.
    pub text: String,
    /// Why the last typed path was refused, if it was.
    pub problem: Option<String>,
}

/// How a dialog ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// A path was chosen.
    Chosen(PathBuf),
    /// The user closed the dialog.
    Cancelled,
    /// No dialog could be shown; why.
    Unavailable(String),
}

thread_local! {
    /// The last error rfd logged on this thread (dialogs run on the calling thread).
    static LAST_RFD_ERROR: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Keeps rfd's errors for [`ask`]; everything else is dropped, as with no logger at all.
struct RfdErrors;

impl log::Log for RfdErrors {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::Level::Error && metadata.target().starts_with("rfd")
    }

    fn log(&self, record: &log::Record) {
        if self.enabled(record.metadata()) {
            LAST_RFD_ERROR.with(|e| *e.borrow_mut() = Some(record.args().to_string()));
        }
    }

    fn flush(&self) {}
}

/// Installs the logger that tells a failed dialog from a cancelled one. Without it (another logger
/// was installed first) a failed dialog reads as cancelled, and the typed path is still offered
/// by [`disable_native`].
pub fn install_logger() {
    static LOGGER: RfdErrors = RfdErrors;
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Error);
    }
}

/// Why native dialogs are off in this process, if they are ([`disable_native`]).
static DISABLED: Mutex<Option<String>> = Mutex::new(None);

/// Turns the native dialogs off for this process: every [`ask`] answers
/// [`Answer::Unavailable`] with `why`. The UI tests use it, so that a click never blocks on a
/// real dialog.
pub fn disable_native(why: &str) {
    *DISABLED.lock().unwrap_or_else(|e| e.into_inner()) = Some(why.to_string());
}

/// Shows one native dialog and tells how it ended: a path, a cancel, or, when rfd logged an error
/// while returning nothing (or native dialogs are off), why none could be shown.
fn run_dialog(show: impl FnOnce(rfd::FileDialog) -> Option<PathBuf>) -> Answer {
    if let Some(why) = DISABLED.lock().unwrap_or_else(|e| e.into_inner()).clone() {
        return Answer::Unavailable(why);
    }
    LAST_RFD_ERROR.with(|e| e.borrow_mut().take());
    match show(rfd::FileDialog::new()) {
        Some(path) => Answer::Chosen(path),
        None => match LAST_RFD_ERROR.with(|e| e.borrow_mut().take()) {
            Some(why) => Answer::Unavailable(why),
            None => Answer::Cancelled,
        },
    }
}

/// Asks for a path for `purpose` with the native dialog.
pub fn ask(purpose: &PathPurpose) -> Answer {
    run_dialog(|dialog| match (purpose, purpose.save_as()) {
        (PathPurpose::OpenImage, _) => dialog
            .add_filter(
                "images",
                &["png", "jpg", "jpeg", "tif", "tiff", "exr", "hdr"],
            )
            .pick_file(),
        (PathPurpose::OpenSession, _) => {
            dialog.add_filter("Metamer session", &["json"]).pick_file()
        }
        (PathPurpose::Export(kind @ ExportKind::SlicesPng { .. }), _) => {
            dialog.set_file_name(kind.default_name()).pick_folder()
        }
        (_, Some((ext, name))) => dialog
            .set_file_name(name)
            .add_filter(ext.to_uppercase(), &[ext])
            .save_file(),
        // (Every other purpose saves a file with an extension.)
        (_, None) => dialog.save_file(),
    })
}

/// Asks for a CSV file to read (the curve fields' "…" buttons).
pub fn ask_csv() -> Answer {
    run_dialog(|dialog| dialog.add_filter("CSV", &["csv"]).pick_file())
}

/// Where a panel without access to the session leaves why a dialog could not open, for the
/// status bar to say ([`take_unavailable`]).
const UNAVAILABLE_ID: &str = "metamer: a file dialog could not open";

/// Leaves `why` for the status bar and asks for the frame that shows it.
pub fn report_unavailable(ctx: &egui::Context, why: String) {
    ctx.data_mut(|d| d.insert_temp(egui::Id::new(UNAVAILABLE_ID), why));
    ctx.request_repaint();
}

/// What [`report_unavailable`] left, once.
pub fn take_unavailable(ctx: &egui::Context) -> Option<String> {
    ctx.data_mut(|d| d.remove_temp::<String>(egui::Id::new(UNAVAILABLE_ID)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_file_gets_its_extension_and_a_typed_path_is_checked() {
        let p = PathPurpose::SaveSession.completed(PathBuf::from("/tmp/mine"));
        assert_eq!(p, PathBuf::from("/tmp/mine.json"));
        let p = PathPurpose::SaveSession.completed(PathBuf::from("/tmp/mine.JSON"));
        assert_eq!(p, PathBuf::from("/tmp/mine.JSON"));
        let dir = std::env::temp_dir();
        assert!(PathPurpose::OpenImage
            .check(&dir.join("no such image.png"))
            .is_err());
        assert!(PathPurpose::SaveSession.check(&dir.join("s.json")).is_ok());
        let e = PathPurpose::SaveSession
            .check(&dir.join("no such folder").join("s.json"))
            .unwrap_err();
        assert!(e.contains("does not exist"), "{e}");
        assert!(PathPurpose::Export(ExportKind::CubeExr)
            .check(&dir)
            .is_err());
    }

    /// rfd's errors, and only those, are kept for the dialog that follows them.
    #[test]
    fn the_logger_keeps_rfd_errors_only() {
        use log::Log;
        let logger = RfdErrors;
        let record = |target: &'static str, level: log::Level| {
            logger.log(
                &log::Record::builder()
                    .target(target)
                    .level(level)
                    .args(format_args!("Failed to pick file with zenity: not found"))
                    .build(),
            )
        };
        LAST_RFD_ERROR.with(|e| e.borrow_mut().take());
        record("eframe", log::Level::Error);
        record("rfd::backend", log::Level::Warn);
        assert_eq!(LAST_RFD_ERROR.with(|e| e.borrow().clone()), None);
        record("rfd::backend::xdg_desktop_portal", log::Level::Error);
        assert_eq!(
            LAST_RFD_ERROR.with(|e| e.borrow().clone()).as_deref(),
            Some("Failed to pick file with zenity: not found")
        );
    }
}
