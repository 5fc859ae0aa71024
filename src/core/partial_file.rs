//! A file written under a temporary name beside its target and renamed over it only when
//! complete, so that no reader ever sees it half-written: every file Metamer writes (slices,
//! cubes, CSV, plots, sessions, the report, the built-in scene, the Jakob table cache) goes through
//! here.
//!
//! The temporary is `.<file name>.partial` in the target's own folder (so the rename stays on one
//! file system); a file that several processes may write at once (a shared cache) takes a name of
//! its own, `.<file name>.<process>-<n>.partial` ([`PartialFile::create_unique`]). It is removed when the [`PartialFile`] is dropped unplaced: on any error, a
//! cancel, or a panic that unwinds. A target that is a folder, or in a folder that does not exist,
//! is refused when the temporary is created, before any work.

use crate::core::error::{Error, Result};
use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A write failure, as one line naming the file.
pub fn write_error(file: &Path, why: impl std::fmt::Display) -> Error {
    Error::Write {
        file: file.display().to_string(),
        why: why.to_string(),
    }
}

/// A temporary file beside its target, removed when dropped unless it was put in place.
pub struct PartialFile {
    target: PathBuf,
    temp: PathBuf,
    placed: bool,
}

impl PartialFile {
    /// Checks that `target` can be replaced and creates (or truncates) its temporary.
    pub fn create(target: &Path) -> Result<(PartialFile, File)> {
        Self::create_named(target, false)
    }

    /// [`PartialFile::create`] with a temporary no other writer uses (process id and a counter in
    /// its name), for a file that several processes may write at the same moment.
    pub fn create_unique(target: &Path) -> Result<(PartialFile, File)> {
        Self::create_named(target, true)
    }

    fn create_named(target: &Path, unique: bool) -> Result<(PartialFile, File)> {
        let name = target
            .file_name()
            .ok_or_else(|| write_error(target, "the path does not end in a file name"))?;
        let folder = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !folder.is_dir() {
            return Err(write_error(
                target,
                format!("`{}` is not an existing folder", folder.display()),
            ));
        }
        if target.is_dir() {
            return Err(write_error(target, "it is a folder"));
        }
        let temp = match unique {
            false => folder.join(format!(".{}.partial", name.to_string_lossy())),
            true => {
                static COUNTER: AtomicUsize = AtomicUsize::new(0);
                let n = COUNTER.fetch_add(1, Ordering::Relaxed);
                let pid = std::process::id();
                folder.join(format!(".{}.{pid}-{n}.partial", name.to_string_lossy()))
            }
        };
        let file = File::create(&temp).map_err(|e| write_error(target, e))?;
        Ok((
            PartialFile {
                target: target.to_path_buf(),
                temp,
                placed: false,
            },
            file,
        ))
    }

    /// Syncs the finished temporary and renames it over the target.
    pub fn place(self, file: File) -> Result<()> {
        file.sync_all().map_err(|e| write_error(&self.target, e))?;
        drop(file);
        self.place_closed()
    }

    /// Renames the temporary over the target, for a file its writer has already flushed, synced
    /// and closed (the PNG encoder owns its file to the end).
    pub fn place_closed(mut self) -> Result<()> {
        fs::rename(&self.temp, &self.target).map_err(|e| write_error(&self.target, e))?;
        self.placed = true;
        Ok(())
    }
}

/// Writes `bytes` to `target` whole, through a [`PartialFile`]: after an error there is no file
/// at `target` (nor a temporary beside it).
pub fn write_bytes(target: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let (partial, mut file) = PartialFile::create(target)?;
    file.write_all(bytes).map_err(|e| write_error(target, e))?;
    partial.place(file)
}

impl Drop for PartialFile {
    fn drop(&mut self) {
        if !self.placed {
            // Best effort: the error being returned says what went wrong; a temporary that
            // cannot be removed either is left with its `.partial` name.
            let _ = fs::remove_file(&self.temp);
        }
    }
}
