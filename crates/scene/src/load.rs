//! Loading a scene: TOML → spans → serde → validation, every error located by line, column and
//! field path. The radar `.cfg` is resolved through a caller-supplied function so that scene
//! files and cfg texts can be embedded in a binary.

use crate::error::{SceneError, SceneErrorKind, line_col};
use crate::realism::{Realism, RealismProfile};
use crate::spec::SceneSpec;
use egoradar_radar::RadarConfig;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// Largest scene file read (bytes). A scene lists objects (walls and floors generate their
/// scatterers), so real files are a few kB; parsing costs ≈ 100× the file size in memory, and
/// this bound keeps that well under 1 GiB.
pub const MAX_SCENE_FILE_BYTES: u64 = 4 << 20;

/// Read a scene file as UTF-8 text, at most [`MAX_SCENE_FILE_BYTES`]: a read failure names the
/// file, invalid UTF-8 its line, column and byte offset.
pub fn read_scene_file(path: &Path) -> Result<String, SceneError> {
    use std::io::Read;
    let name = path.display().to_string();
    let err = |line: usize, column: usize, kind: SceneErrorKind| SceneError {
        file: name.clone(),
        line,
        column,
        field: String::new(),
        kind,
    };
    let io = |e: std::io::Error| err(0, 0, SceneErrorKind::Io(e.to_string()));
    let f = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    f.take(MAX_SCENE_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_SCENE_FILE_BYTES {
        return Err(err(
            0,
            0,
            SceneErrorKind::Io(format!(
                "larger than {MAX_SCENE_FILE_BYTES} bytes, the most a scene file may hold"
            )),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let off = e.utf8_error().valid_up_to();
        let bad = e.as_bytes()[off];
        let prefix = std::str::from_utf8(&e.as_bytes()[..off]).unwrap_or("");
        let (line, column) = line_col(prefix, prefix.len());
        err(
            line,
            column,
            SceneErrorKind::Syntax(format!(
                "not UTF-8 text: byte 0x{bad:02X} at byte offset {off}"
            )),
        )
    })
}

/// A loaded and validated scene: the file's settings and its radar configuration.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Name used in errors (the file path as given, or the caller's name).
    pub name: String,
    /// The file's contents, typed.
    pub spec: SceneSpec,
    /// The radar configuration named by `radar_cfg`.
    pub radar: RadarConfig,
    /// The realism the world is built with: the file's `[realism]` resolved
    /// ([`crate::realism::RealismSpec::resolve`]), or what [`Scene::set_realism_profile`] /
    /// [`Scene::set_realism`] made of it.
    pub realism: Realism,
    source: String,
}

/// One step of a field path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// Render a path as `a.b[2].c`.
pub(crate) fn render_path(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Parse `a.b[2].c` back into segments.
pub(crate) fn parse_path(p: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in p.split('.') {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(Seg::Key(rest[..i].to_string()));
            }
            rest = &rest[i..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let end = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(n) = stripped[..end].parse() {
                    out.push(Seg::Index(n));
                }
                rest = stripped.get(end + 1..).unwrap_or("");
            }
        } else if !rest.is_empty() {
            out.push(Seg::Key(rest.to_string()));
        }
    }
    out
}

fn contains(span: &std::ops::Range<usize>, pos: usize) -> bool {
    span.start <= pos && pos < span.end.max(span.start + 1)
}

/// The deepest field path whose key or value span contains byte `pos`.
fn path_at_value(v: &Spanned<DeValue<'_>>, pos: usize, path: &mut Vec<Seg>) -> bool {
    match v.get_ref() {
        DeValue::Table(t) => path_at_table(t, pos, path),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                if path_at_value(e, pos, path) || contains(&e.span(), pos) {
                    return true;
                }
                path.pop();
            }
            false
        }
        _ => false,
    }
}

fn path_at_table(t: &DeTable<'_>, pos: usize, path: &mut Vec<Seg>) -> bool {
    for (k, v) in t.iter() {
        path.push(Seg::Key(k.get_ref().to_string()));
        if contains(&k.span(), pos) || path_at_value(v, pos, path) {
            return true;
        }
        if contains(&v.span(), pos) {
            return true;
        }
        path.pop();
    }
    false
}

/// The span of the value at `path`, or of the deepest existing ancestor.
fn span_of(root: &Spanned<DeTable<'_>>, path: &[Seg]) -> std::ops::Range<usize> {
    let mut best = 0..0;
    let mut cur: Option<&Spanned<DeValue<'_>>> = None;
    for (i, seg) in path.iter().enumerate() {
        let next = match (seg, cur) {
            (Seg::Key(k), None) => root.get_ref().get(k.as_str()),
            (Seg::Key(k), Some(v)) => v.get_ref().as_table().and_then(|t| t.get(k.as_str())),
            (Seg::Index(n), Some(v)) => v.get_ref().as_array().and_then(|a| a.get(*n)),
            (Seg::Index(_), None) => None,
        };
        match next {
            Some(v) => {
                // For a key of a table, point at the key itself when the value is a table.
                best = v.span();
                if i == 0 || !best.is_empty() {
                    cur = Some(v);
                }
            }
            None => break,
        }
    }
    best
}

/// Non-finite floats anywhere in the document (toml allows `nan` and `inf`).
fn find_non_finite(v: &Spanned<DeValue<'_>>, path: &mut Vec<Seg>) -> Option<(String, String)> {
    match v.get_ref() {
        DeValue::Float(f) => {
            let txt = f.as_str().replace('_', "");
            let finite = txt.parse::<f64>().map(|x| x.is_finite()).unwrap_or(false);
            (!finite).then(|| (render_path(path), f.as_str().to_string()))
        }
        DeValue::Table(t) => {
            for (k, e) in t.iter() {
                path.push(Seg::Key(k.get_ref().to_string()));
                if let Some(r) = find_non_finite(e, path) {
                    return Some(r);
                }
                path.pop();
            }
            None
        }
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                if let Some(r) = find_non_finite(e, path) {
                    return Some(r);
                }
                path.pop();
            }
            None
        }
        _ => None,
    }
}

/// Builds located errors for one source text.
pub(crate) struct Locator<'a> {
    pub name: &'a str,
    pub text: &'a str,
    pub root: Option<Spanned<DeTable<'a>>>,
}

impl<'a> Locator<'a> {
    pub(crate) fn new(name: &'a str, text: &'a str) -> Self {
        Locator {
            name,
            text,
            root: DeTable::parse(text).ok(),
        }
    }

    /// An error at the field `path` (rendered `a.b[2].c`).
    pub(crate) fn at(&self, path: &str, kind: SceneErrorKind) -> SceneError {
        let span = match &self.root {
            Some(r) => span_of(r, &parse_path(path)),
            None => 0..0,
        };
        let (line, column) = line_col(self.text, span.start);
        SceneError {
            file: self.name.to_string(),
            line,
            column,
            field: path.to_string(),
            kind,
        }
    }

    fn at_pos(&self, pos: usize, field: String, kind: SceneErrorKind) -> SceneError {
        let (line, column) = line_col(self.text, pos);
        SceneError {
            file: self.name.to_string(),
            line,
            column,
            field,
            kind,
        }
    }
}

impl Scene {
    /// Load a scene file; its `radar_cfg` is read relative to the file's directory.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = read_scene_file(path)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let resolve = move |rel: &str| std::fs::read_to_string(dir.join(rel));
        Scene::from_toml_str(&text, &name, &resolve)
    }

    /// Load a scene from text. `name_for_errors` prefixes every error; `resolve_cfg` maps the
    /// file's `radar_cfg` string to the cfg text.
    pub fn from_toml_str(
        text: &str,
        name_for_errors: &str,
        resolve_cfg: &dyn Fn(&str) -> Result<String, std::io::Error>,
    ) -> Result<Scene, SceneError> {
        let loc = Locator::new(name_for_errors, text);
        let root = match DeTable::parse(text) {
            Ok(r) => r,
            Err(e) => {
                let pos = e.span().map(|s| s.start).unwrap_or(0);
                // The parser's "duplicate key" points at the key (or table name) but does not
                // name it: name it.
                let field = if e.message().starts_with("duplicate key") {
                    key_at(text, pos)
                } else {
                    String::new()
                };
                return Err(loc.at_pos(
                    pos,
                    field,
                    SceneErrorKind::Syntax(first_line(e.message())),
                ));
            }
        };
        let root_value = Spanned::new(root.span(), DeValue::Table(root.get_ref().clone()));
        if let Some((field, txt)) = find_non_finite(&root_value, &mut Vec::new()) {
            return Err(loc.at(&field, SceneErrorKind::NonFinite(txt)));
        }
        let spec = match SceneSpec::deserialize(toml::de::Deserializer::from(root.clone())) {
            Ok(s) => s,
            Err(e) => {
                let pos = e.span().map(|s| s.start).unwrap_or(0);
                let mut path = Vec::new();
                path_at_table(root.get_ref(), pos, &mut path);
                return Err(loc.at_pos(
                    pos,
                    render_path(&path),
                    SceneErrorKind::Schema(first_line(e.message())),
                ));
            }
        };
        let cfg_text = resolve_cfg(&spec.radar_cfg).map_err(|e| {
            loc.at(
                "radar_cfg",
                SceneErrorKind::MissingCfg {
                    path: spec.radar_cfg.clone(),
                    reason: e.to_string(),
                },
            )
        })?;
        let radar: RadarConfig = cfg_text.parse().map_err(|e: egoradar_radar::CfgError| {
            loc.at(
                "radar_cfg",
                SceneErrorKind::BadCfg {
                    path: spec.radar_cfg.clone(),
                    reason: e.to_string(),
                },
            )
        })?;
        let realism = spec
            .realism
            .resolve(None)
            .map_err(|(field, msg)| loc.at(&field, SceneErrorKind::Invalid(msg)))?;
        crate::validate::validate(&spec, &radar, &realism, &loc)?;
        Ok(Scene {
            name: name_for_errors.to_string(),
            spec,
            radar,
            realism,
            source: text.to_string(),
        })
    }

    /// Build with `profile`'s defaults instead of the file's `[realism] profile` (the
    /// `--realism` flag); the file's per-group settings still apply on top. The result is
    /// validated as a loaded file's is (the limits count the scatterers the profile makes).
    pub fn set_realism_profile(&mut self, profile: RealismProfile) -> Result<(), SceneError> {
        let loc = Locator::new(&self.name, &self.source);
        let r = self
            .spec
            .realism
            .resolve(Some(profile))
            .map_err(|(field, msg)| loc.at(&field, SceneErrorKind::Invalid(msg)))?;
        self.set_realism(r)
    }

    /// Build with exactly `realism` (the error budget switches groups this way), validated.
    pub fn set_realism(&mut self, realism: Realism) -> Result<(), SceneError> {
        let loc = Locator::new(&self.name, &self.source);
        crate::validate::validate(&self.spec, &self.radar, &realism, &loc)?;
        self.realism = realism;
        Ok(())
    }

    /// The signal settings a capture of this scene is synthesised with: the file's `[signal]`
    /// with the radar non-idealities of the realism in force.
    pub fn signal_settings(&self) -> egoradar_signal::SignalSettings {
        crate::realism::signal_settings(&self.spec.signal, &self.radar, &self.realism)
    }

    /// The scene file's text as loaded (for content hashes in capture metadata).
    pub fn source_text(&self) -> &str {
        &self.source
    }

    /// A located error for field `path` of this scene (used by build-time checks).
    pub fn error_at(&self, path: &str, kind: SceneErrorKind) -> SceneError {
        Locator::new(&self.name, &self.source).at(path, kind)
    }
}

fn first_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// The bare or dotted key (or table name) that starts at byte `pos` of `text`: up to `=`,
/// `]` or the end of the line, trimmed.
fn key_at(text: &str, pos: usize) -> String {
    let rest = text.get(pos..).unwrap_or("");
    let end = rest.find(['=', ']', '\n']).unwrap_or(rest.len());
    rest[..end].trim().trim_matches('"').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip() {
        for p in ["a", "a.b", "reflectors[2].rcs_m2", "p.speed_profile[1][0]"] {
            assert_eq!(render_path(&parse_path(p)), p);
        }
    }
}
