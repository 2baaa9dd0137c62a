//! Suites: the embedded default suite (the paper's experiments) or any folder of scene files.

use egoradar_scene::RealismProfile;
use std::path::{Component, Path, PathBuf};

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/embedded.rs"));
}

/// Where a scene's text and its radar `.cfg` come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// Built into the binary; `.cfg` paths resolve among the embedded configurations.
    Embedded,
    /// A file on disk; `.cfg` paths resolve relative to its folder.
    File(PathBuf),
}

/// One scene of a suite, not yet parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SuiteEntry {
    /// Scene name (file stem), unique within the suite.
    pub name: String,
    /// TOML text.
    pub text: String,
    /// Where it came from.
    pub origin: Origin,
    /// A realism profile replacing the file's `[realism] profile` when the entry is loaded
    /// (`--realism`); `None` keeps the file's.
    pub realism: Option<RealismProfile>,
}

impl SuiteEntry {
    /// The entry of the scene file `path` holding `text`, named by its file stem.
    pub fn from_file(path: &Path, text: String) -> SuiteEntry {
        SuiteEntry {
            name: path
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .to_string(),
            text,
            origin: Origin::File(path.to_path_buf()),
            realism: None,
        }
    }

    /// The name to use in error messages (`scenes/paper/x.toml (embedded)` or the path).
    pub fn display_name(&self) -> String {
        match &self.origin {
            Origin::Embedded => format!("scenes/paper/{}.toml (embedded)", self.name),
            Origin::File(p) => p.display().to_string(),
        }
    }

    /// Resolve a `.cfg` path written in the scene file to its text.
    pub fn resolve_cfg(&self, rel: &str) -> Result<String, std::io::Error> {
        match &self.origin {
            Origin::File(p) => {
                let base = p.parent().unwrap_or(Path::new("."));
                std::fs::read_to_string(base.join(rel))
            }
            Origin::Embedded => {
                let key = normalize(&Path::new("paper").join(rel));
                embedded::EMBEDDED_CFGS
                    .iter()
                    .find(|(k, _)| Path::new(k) == key)
                    .map(|(_, t)| t.to_string())
                    .ok_or_else(|| {
                        std::io::Error::new(
                            std::io::ErrorKind::NotFound,
                            format!(
                                "no embedded radar configuration at scenes/{}",
                                key.display()
                            ),
                        )
                    })
            }
        }
    }
}

fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// The realism profile in which `egoradar bench` and the Python package's `bench` run the
/// embedded paper suite when the user names none (`--realism`, `realism=`): the lab world,
/// "the default of the paper suite" (issue #12; docs/REALISM.md). The scene files keep their
/// own `[realism]` (ideal), so [`embedded_suite`] alone, a folder copy of the suite and the
/// library's tests run them as written; `--realism ideal` gives the ideal world's suite.
pub const PAPER_SUITE_REALISM: egoradar_scene::RealismProfile = egoradar_scene::RealismProfile::Lab;

/// The realism a bench run builds its scenes with: the user's (`--realism`, `realism=`), else
/// [`PAPER_SUITE_REALISM`] for the embedded suite, else each file's own (`None`).
pub fn suite_realism(
    named: Option<egoradar_scene::RealismProfile>,
    embedded: bool,
) -> Option<egoradar_scene::RealismProfile> {
    named.or_else(|| embedded.then_some(PAPER_SUITE_REALISM))
}

/// The embedded default suite, sorted by name.
pub fn embedded_suite() -> Vec<SuiteEntry> {
    let mut v: Vec<SuiteEntry> = embedded::EMBEDDED_SCENES
        .iter()
        .map(|(file, text)| SuiteEntry {
            name: file.trim_end_matches(".toml").to_string(),
            text: text.to_string(),
            origin: Origin::Embedded,
            realism: None,
        })
        .collect();
    v.sort_by(|a, b| a.name.cmp(&b.name));
    v
}

/// A suite error: the folder cannot be read or holds no scene.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    /// The folder or a file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// A scene file that is too big or not UTF-8 (the error names line, column and byte offset).
    #[error(transparent)]
    Scene(#[from] egoradar_scene::SceneError),
    /// No `*.toml` in the folder.
    #[error("{0}: no scene files (*.toml) found")]
    Empty(String),
    /// Two files share a stem.
    #[error("{0}: two scene files share the name '{1}'")]
    Duplicate(String, String),
}

/// Every `*.toml` directly in `dir` (sorted by name).
pub fn folder_suite(dir: &Path) -> Result<Vec<SuiteEntry>, SuiteError> {
    let io = |path: &Path, source| SuiteError::Io {
        path: path.display().to_string(),
        source,
    };
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|e| io(dir, e))? {
        let p = e.map_err(|e| io(dir, e))?.path();
        if p.extension().is_some_and(|x| x == "toml") {
            let text = egoradar_scene::read_scene_file(&p)?;
            v.push(SuiteEntry::from_file(&p, text));
        }
    }
    if v.is_empty() {
        return Err(SuiteError::Empty(dir.display().to_string()));
    }
    v.sort_by(|a, b| a.name.cmp(&b.name));
    for w in v.windows(2) {
        if w[0].name == w[1].name {
            return Err(SuiteError::Duplicate(
                dir.display().to_string(),
                w[0].name.clone(),
            ));
        }
    }
    Ok(v)
}

/// A deterministic shard of a suite: entries whose index (in name order) ≡ i mod n.
pub fn shard(entries: Vec<SuiteEntry>, i: usize, n: usize) -> Vec<SuiteEntry> {
    entries
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % n == i)
        .map(|(_, e)| e)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_cfg_resolves_like_the_file_tree() {
        let e = SuiteEntry {
            name: "x".into(),
            text: String::new(),
            origin: Origin::Embedded,
            realism: None,
        };
        let t = e.resolve_cfg("../radar/iwr1843_radartrack.cfg").unwrap();
        assert!(t.contains("profileCfg"));
        assert!(e.resolve_cfg("../radar/nope.cfg").is_err());
    }

    #[test]
    fn shards_partition_the_suite() {
        let mk = |n: &str| SuiteEntry {
            name: n.into(),
            text: String::new(),
            origin: Origin::Embedded,
            realism: None,
        };
        let all: Vec<_> = ["a", "b", "c", "d", "e"].iter().map(|n| mk(n)).collect();
        let mut names: Vec<String> = (0..3)
            .flat_map(|i| shard(all.clone(), i, 3))
            .map(|e| e.name)
            .collect();
        names.sort();
        assert_eq!(names, ["a", "b", "c", "d", "e"]);
    }
}
