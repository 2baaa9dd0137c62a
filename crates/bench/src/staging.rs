//! A whole output directory written under a staging name and moved into place only when every
//! file in it is complete (`bench` reports, `bench merge`, sweep outputs): a full disk, a
//! failing writer or an interruption leaves no partial report.
//!
//! The staging directory is a hidden sibling of the target, `.NAME.partial-PID`, so that the
//! final move is a `rename` on one file system. When the target does not exist it is renamed
//! as a whole (atomic); when it exists (a previous report), each staged file is renamed over
//! its namesake (each rename atomic) and files the new report does not write are left alone.

use crate::cleanup::{Registration, staged_tree};
use std::path::{Path, PathBuf};

/// The staging name of an output called `name`: `.NAME.partial-PID` (a hidden sibling, unique
/// to this process, so the final move is a rename on one file system).
pub(crate) fn staging_name(name: &str) -> String {
    format!(".{name}.partial-{}", std::process::id())
}

/// An output directory being written; see the module doc.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    stage: PathBuf,
    _reg: Option<Registration>,
    committed: bool,
}

fn io_at(p: &Path, e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{}: {e}", p.display()))
}

impl StagedDir {
    /// Create the staging directory for `target` (its parent is created if needed).
    pub fn new(target: &Path) -> std::io::Result<Self> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .filter(|n| n != "." && n != "..")
            .ok_or_else(|| {
                std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!("{}: not a directory name", target.display()),
                )
            })?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| io_at(&parent, e))?;
        let stage = parent.join(staging_name(&name));
        if stage.exists() {
            std::fs::remove_dir_all(&stage).map_err(|e| io_at(&stage, e))?;
        }
        let ((), reg) =
            staged_tree(&stage, || std::fs::create_dir(&stage)).map_err(|e| io_at(&stage, e))?;
        Ok(StagedDir {
            target: target.to_path_buf(),
            stage,
            _reg: Some(reg),
            committed: false,
        })
    }

    /// Where to write the files.
    pub fn path(&self) -> &Path {
        &self.stage
    }

    /// The final directory.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Move the staged files into place.
    pub fn commit(mut self) -> std::io::Result<()> {
        match std::fs::symlink_metadata(&self.target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::rename(&self.stage, &self.target).map_err(|e| io_at(&self.target, e))?;
            }
            Err(e) => return Err(io_at(&self.target, e)),
            Ok(m) if !m.is_dir() => {
                return Err(io_at(
                    &self.target,
                    std::io::Error::new(
                        std::io::ErrorKind::AlreadyExists,
                        "exists and is not a directory",
                    ),
                ));
            }
            Ok(_) => {
                merge_into(&self.stage, &self.target)?;
                std::fs::remove_dir_all(&self.stage).map_err(|e| io_at(&self.stage, e))?;
            }
        }
        self.committed = true;
        Ok(())
    }
}

/// Rename every entry of `from` into `to` (directories merged recursively).
fn merge_into(from: &Path, to: &Path) -> std::io::Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(from)
        .map_err(|e| io_at(from, e))?
        .collect::<Result<_, _>>()
        .map_err(|e| io_at(from, e))?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let (src, dst) = (e.path(), to.join(e.file_name()));
        let is_dir = e.file_type().map_err(|e| io_at(&src, e))?.is_dir();
        if is_dir && dst.is_dir() {
            merge_into(&src, &dst)?;
        } else {
            std::fs::rename(&src, &dst).map_err(|e| io_at(&dst, e))?;
        }
    }
    Ok(())
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn commit_renames_a_new_folder_into_place() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("report");
        let st = StagedDir::new(&target).unwrap();
        std::fs::write(st.path().join("a.txt"), "a").unwrap();
        assert!(!target.exists());
        st.commit().unwrap();
        assert_eq!(names(&target), ["a.txt"]);
        assert_eq!(names(d.path()), ["report"]);
    }

    #[test]
    fn commit_over_an_existing_folder_replaces_files_and_keeps_others() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("report");
        std::fs::create_dir_all(target.join("fig")).unwrap();
        std::fs::write(target.join("a.txt"), "old").unwrap();
        std::fs::write(target.join("mine.txt"), "user").unwrap();
        let st = StagedDir::new(&target).unwrap();
        std::fs::create_dir_all(st.path().join("fig")).unwrap();
        std::fs::write(st.path().join("a.txt"), "new").unwrap();
        std::fs::write(st.path().join("fig/p.svg"), "svg").unwrap();
        st.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(target.join("a.txt")).unwrap(),
            "new"
        );
        assert_eq!(
            std::fs::read_to_string(target.join("mine.txt")).unwrap(),
            "user"
        );
        assert!(target.join("fig/p.svg").exists());
        assert_eq!(names(d.path()), ["report"]);
    }

    #[test]
    fn a_failed_writer_leaves_nothing() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("report");
        {
            let st = StagedDir::new(&target).unwrap();
            std::fs::write(st.path().join("results.json"), "{ \"trunc").unwrap();
            // The writer fails here: the stage is dropped uncommitted.
        }
        assert!(names(d.path()).is_empty(), "{:?}", names(d.path()));
    }
}
