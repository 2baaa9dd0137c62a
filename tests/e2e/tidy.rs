//! Tidy checks of the workspace (issue #10), in the spirit of rust-analyzer's
//! `xtask/src/tidy.rs`: tests that read the repository itself rather than run its code.
//!
//! - The crate graph (`cargo metadata --format-version 1 --no-deps`) against the code map of
//!   `docs/ARCHITECTURE.md`: every crate is in the table; each crate's workspace dependencies
//!   are exactly the ones its row lists; a row lists only rows above it (one way: nothing
//!   depends on a crate below it, so there is no cycle), and dev- and build-dependencies point
//!   up the table too.
//! - Third-party crates only one crate may use ([`EXCLUSIVE`]): rerun (`re_*`, `rerun`) only
//!   in `viz`, rapier3d/parry3d only in `scene`, `anyhow` only in `cli`.
//! - `std::process` only in `cli` and in test code (tests, benches, examples, `#[cfg(test)]`
//!   items), except the files of [`PROCESS_ALLOWED`]; `process::exit` nowhere else at all.
//! - No unused dependency: every dependency a crate declares is named as a path root
//!   (`name::`, `use name`, `extern crate name`; `-` read as `_`) in its code — comments and
//!   string literals do not count — except the ones of [`UNUSED_ALLOWED`]; a `[dependencies]`
//!   entry used only by test code belongs in `[dev-dependencies]`; a dev-dependency that
//!   repeats a normal one adds nothing; every `[workspace.dependencies]` entry is used.
//! - A curated API: a library's `pub mod`s are exactly the "public modules" of its code-map row
//!   (every other module is private and the crate root re-exports what callers use), and its
//!   `lib.rs` turns on `unreachable_pub`, so `pub` inside a private module means "re-exported
//!   at the root" — `cargo doc` then shows what the root exports and those modules, nothing
//!   else.
//!
//! The checker runs on the real workspace and on hand-written metadata fixtures, each breaking
//! one invariant, which it must report.
use serde_json::{Value, json};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Third-party dependencies (of any kind) that only one workspace crate may declare: the
/// pattern (`*` at the end: a prefix), the crate, and the rule of `docs/ARCHITECTURE.md`.
const EXCLUSIVE: &[(&str, &str, &str)] = &[
    ("re_*", "egoradar-viz", "only `viz` imports rerun"),
    ("rerun", "egoradar-viz", "only `viz` imports rerun"),
    (
        "rapier3d*",
        "egoradar-scene",
        "rapier stays inside `scene` (`signal` knows nothing of rapier)",
    ),
    (
        "parry3d*",
        "egoradar-scene",
        "rapier stays inside `scene` (`signal` knows nothing of rapier)",
    ),
    ("anyhow", "egoradar", "`anyhow` lives in `cli` only"),
];

/// Declared dependencies that no code names, on purpose: (crate, dependency, why).
const UNUSED_ALLOWED: &[(&str, &str, &str)] = &[
    // crates/cli/Cargo.toml, "Feature unification only": proptest (a dev-dependency) turns
    // these features on in `cargo test --workspace`; declaring them in the binary's crate too
    // gives `cargo run -p egoradar` the same feature set, so the test build after it rebuilds
    // nothing (docs/PERFORMANCE.md, "Build").
    (
        "egoradar",
        "getrandom",
        "feature unification with the test build",
    ),
    (
        "egoradar",
        "regex-syntax",
        "feature unification with the test build",
    ),
    (
        "egoradar",
        "rand",
        "feature unification with the test build",
    ),
    // crates/python/Cargo.toml: the same three, so that maturin's build of the extension
    // module alone reuses the binary's artifacts.
    (
        "egoradar-python",
        "getrandom",
        "feature unification with the binary's build",
    ),
    (
        "egoradar-python",
        "regex-syntax",
        "feature unification with the binary's build",
    ),
    (
        "egoradar-python",
        "rand",
        "feature unification with the binary's build",
    ),
];

/// Library files outside `cli` that may use `std::process` (never `process::exit`): (crate,
/// path in the crate, why).
const PROCESS_ALLOWED: &[(&str, &str, &str)] = &[
    (
        "egoradar-bench",
        "src/external.rs",
        "runs external estimators as child process groups (docs/ARCHITECTURE.md, `bench`)",
    ),
    (
        "egoradar-bench",
        "src/cleanup.rs",
        "kills those process groups on an interruption and names files by the PID",
    ),
    (
        "egoradar-bench",
        "src/staging.rs",
        "the PID names a staging directory (`.NAME.partial-PID`)",
    ),
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Normal,
    Dev,
    Build,
}

impl Kind {
    fn table(self) -> &'static str {
        match self {
            Kind::Normal => "[dependencies]",
            Kind::Dev => "[dev-dependencies]",
            Kind::Build => "[build-dependencies]",
        }
    }
}

#[derive(Debug)]
struct Dep {
    /// The package depended on.
    package: String,
    /// The name in the manifest (the rename, else the package).
    key: String,
    kind: Kind,
    /// Features turned on, and whether the default ones are.
    features: (Vec<String>, bool),
}

impl Dep {
    /// The name code uses.
    fn code_name(&self) -> String {
        self.key.replace('-', "_")
    }
}

/// What a source file is to its crate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// A library or binary target.
    Lib,
    /// A test, bench or example target.
    Test,
    /// The build script.
    Build,
}

struct Source {
    /// Path in the crate (or in the workspace, for files outside the crate's directory).
    path: String,
    role: Role,
    text: String,
}

struct Crate {
    name: String,
    /// Directory relative to the workspace root (`crates/radar`).
    dir: String,
    deps: Vec<Dep>,
}

/// The workspace's packages from `cargo metadata` JSON (only the fields used here).
fn crates(meta: &Value, root: &Path) -> Vec<Crate> {
    let members: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .expect("workspace_members")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let mut out = Vec::new();
    for p in meta["packages"].as_array().expect("packages") {
        if !members.contains(p["id"].as_str().unwrap_or("")) {
            continue;
        }
        let manifest = Path::new(p["manifest_path"].as_str().expect("manifest_path"));
        let dir = manifest.parent().unwrap();
        let dir = dir.strip_prefix(root).unwrap_or(dir);
        let deps = p["dependencies"]
            .as_array()
            .expect("dependencies")
            .iter()
            .map(|d| {
                let package = d["name"].as_str().expect("name").to_string();
                Dep {
                    key: d["rename"].as_str().unwrap_or(&package).to_string(),
                    package,
                    kind: match d["kind"].as_str() {
                        None => Kind::Normal,
                        Some("dev") => Kind::Dev,
                        Some("build") => Kind::Build,
                        Some(k) => panic!("dependency kind {k}"),
                    },
                    features: (
                        d["features"]
                            .as_array()
                            .map(|f| {
                                f.iter()
                                    .filter_map(|x| x.as_str().map(String::from))
                                    .collect()
                            })
                            .unwrap_or_default(),
                        d["uses_default_features"].as_bool().unwrap_or(true),
                    ),
                }
            })
            .collect();
        out.push(Crate {
            name: p["name"].as_str().expect("name").to_string(),
            dir: dir.to_string_lossy().into_owned(),
            deps,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

/// Every `.rs` file of each package's targets, read from disk: a target's whole directory
/// (the directory of its root file, recursively), the build script alone.
fn read_sources(meta: &Value, root: &Path) -> BTreeMap<String, Vec<Source>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                out.push(p);
            }
        }
    }
    let mut all = BTreeMap::new();
    for p in meta["packages"].as_array().unwrap() {
        let crate_dir = Path::new(p["manifest_path"].as_str().unwrap())
            .parent()
            .unwrap()
            .to_path_buf();
        let mut targets: Vec<(Role, PathBuf)> = p["targets"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                let kinds: Vec<&str> = t["kind"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .filter_map(Value::as_str)
                    .collect();
                let role = if kinds.contains(&"custom-build") {
                    Role::Build
                } else if kinds
                    .iter()
                    .any(|k| ["test", "bench", "example"].contains(k))
                {
                    Role::Test
                } else {
                    Role::Lib
                };
                (role, PathBuf::from(t["src_path"].as_str().unwrap()))
            })
            .collect();
        // Library files first: a file reached from two targets keeps its first role.
        targets.sort_by_key(|(r, _)| *r != Role::Lib);
        let mut seen = BTreeSet::new();
        let mut files: Vec<(PathBuf, Source)> = Vec::new();
        for (role, src) in targets {
            let mut paths = Vec::new();
            if role == Role::Build {
                paths.push(src);
            } else {
                walk(src.parent().unwrap(), &mut paths);
            }
            for f in paths {
                if !seen.insert(f.clone()) {
                    continue;
                }
                let shown = f
                    .strip_prefix(&crate_dir)
                    .or_else(|_| f.strip_prefix(root))
                    .unwrap_or(&f)
                    .to_string_lossy()
                    .into_owned();
                let text = std::fs::read_to_string(&f).unwrap();
                files.push((
                    f,
                    Source {
                        path: shown,
                        role,
                        text,
                    },
                ));
            }
        }
        // A library file's `#[cfg(test)] mod name;` is test code, with its submodules.
        let mut test_dirs = Vec::new();
        for (f, src) in &files {
            if src.role != Role::Lib {
                continue;
            }
            let base = match f.file_stem().and_then(|s| s.to_str()) {
                Some("mod" | "lib" | "main") => f.parent().unwrap().to_path_buf(),
                _ => f.with_extension(""),
            };
            for name in test_modules(&code_only(&src.text)) {
                test_dirs.push(base.join(&name));
                test_dirs.push(base.join(format!("{name}.rs")));
            }
        }
        for (f, src) in &mut files {
            if src.role == Role::Lib && test_dirs.iter().any(|d| f.starts_with(d)) {
                src.role = Role::Test;
            }
        }
        all.insert(
            p["name"].as_str().unwrap().to_string(),
            files.into_iter().map(|(_, s)| s).collect(),
        );
    }
    all
}

/// One row of the code map: the crate's directory and package, and the packages it may
/// depend on.
#[derive(Debug)]
struct Row {
    dir: String,
    package: String,
    depends_on: BTreeSet<String>,
    /// The crate's public modules (`pub mod` in `lib.rs`): the fourth cell, `—` for none.
    pub_mods: BTreeSet<String>,
}

/// The "Code map" table of `docs/ARCHITECTURE.md`: rows `` | `crates/X` (`package`) | owns |
/// depends on | `` where "depends on" is `—`, a list of `` `X` `` (the directory's last part),
/// "all above" (every row above) or "all" (every other row); an optional fourth cell lists the
/// crate's public modules (`` `m` `` each, `—` or absent for none).
fn code_map(md: &str) -> Result<Vec<Row>, String> {
    let section = md
        .split("\n## ")
        .find(|s| s.starts_with("Code map"))
        .ok_or("no \"## Code map\" section")?;
    let ticked = |cell: &str| -> Vec<String> {
        cell.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect()
    };
    let mut raw = Vec::new();
    for line in section.lines().filter(|l| l.starts_with("| `crates/")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let [_, name, _, deps, ..] = cells[..] else {
            return Err(format!("a row without three cells: {line}"));
        };
        let [dir, package] = &ticked(name)[..] else {
            return Err(format!("not `` `crates/X` (`package`) ``: {name}"));
        };
        let pub_mods: BTreeSet<String> = cells
            .get(4)
            .map_or_else(BTreeSet::new, |c| ticked(c).into_iter().collect());
        raw.push((dir.clone(), package.clone(), deps.to_string(), pub_mods));
    }
    if raw.is_empty() {
        return Err("no crate rows in the code map".into());
    }
    let short = |dir: &str| dir.rsplit('/').next().unwrap().to_string();
    let by_short: BTreeMap<String, String> =
        raw.iter().map(|(d, p, ..)| (short(d), p.clone())).collect();
    let mut rows = Vec::new();
    for (i, (dir, package, deps, pub_mods)) in raw.iter().enumerate() {
        let depends_on = match deps.as_str() {
            "—" => BTreeSet::new(),
            "all above" => raw[..i].iter().map(|r| r.1.clone()).collect(),
            "all" => raw
                .iter()
                .filter(|r| &r.1 != package)
                .map(|r| r.1.clone())
                .collect(),
            _ => ticked(deps)
                .iter()
                .map(|s| {
                    by_short
                        .get(s)
                        .cloned()
                        .ok_or_else(|| format!("{package}: depends on unknown `{s}`"))
                })
                .collect::<Result<_, _>>()?,
        };
        rows.push(Row {
            dir: dir.clone(),
            package: package.clone(),
            depends_on,
            pub_mods: pub_mods.clone(),
        });
    }
    Ok(rows)
}

/// The curated-API rule for one library root (`code`: `lib.rs` without comments and strings):
/// its `pub mod`s are the code map's public modules, and it turns on `unreachable_pub`.
fn curated_api(krate: &str, code: &str, listed: &BTreeSet<String>) -> Vec<String> {
    let mut v = Vec::new();
    let declared: BTreeSet<String> = code
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|rest| {
            rest.chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect::<String>()
        })
        .collect();
    for m in declared.difference(listed) {
        v.push(format!(
            "{krate}: `pub mod {m}` is not a public module of its docs/ARCHITECTURE.md row (make it private and re-export what callers use, or list it)"
        ));
    }
    for m in listed.difference(&declared) {
        v.push(format!(
            "{krate}: docs/ARCHITECTURE.md lists public module `{m}`, which lib.rs does not declare `pub mod`"
        ));
    }
    let lint_on = code.split("#![").skip(1).any(|a| {
        (a.starts_with("warn(") || a.starts_with("deny(") || a.starts_with("forbid("))
            && a.split(')')
                .next()
                .is_some_and(|l| l.contains("unreachable_pub"))
    });
    if !lint_on {
        v.push(format!(
            "{krate}: src/lib.rs does not turn on `unreachable_pub` (`#![warn(unreachable_pub)]`)"
        ));
    }
    v
}

fn matches(pattern: &str, name: &str) -> bool {
    match pattern.strip_suffix('*') {
        Some(prefix) => name.starts_with(prefix),
        None => name == pattern,
    }
}

/// `text` with comments and the contents of string and char literals blanked (newlines
/// kept), so that only code is searched.
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut i = 0;
    while i < c.len() {
        let prev_ident = i > 0 && ident(c[i - 1]);
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            loop {
                if i >= c.len() {
                    break;
                }
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
        } else if !prev_ident && (c[i] == 'r' || (c[i] == 'b' && c.get(i + 1) == Some(&'r'))) && {
            let s = i + if c[i] == 'b' { 2 } else { 1 };
            let h = c[s..].iter().take_while(|&&x| x == '#').count();
            c.get(s + h) == Some(&'"')
        } {
            // A raw string: r#*"…"#*.
            let s = i + if c[i] == 'b' { 2 } else { 1 };
            let hashes = c[s..].iter().take_while(|&&x| x == '#').count();
            out.extend(&c[i..s + hashes + 1]);
            i = s + hashes + 1;
            while i < c.len() {
                if c[i] == '"'
                    && c[i + 1..]
                        .iter()
                        .take(hashes)
                        .filter(|&&x| x == '#')
                        .count()
                        == hashes
                {
                    break;
                }
                out.push(blank(c[i]));
                i += 1;
            }
            out.extend(c.iter().skip(i).take(hashes + 1));
            i += hashes + 1;
        } else if c[i] == '"' {
            out.push('"');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
            out.push('"');
            i += 1;
        } else if c[i] == '\'' && (c.get(i + 1) == Some(&'\\') || c.get(i + 2) == Some(&'\'')) {
            // A char literal ('x', '\n', '\u{7}'); a lifetime ('a) is code.
            out.push('\'');
            i += 1;
            while i < c.len() && c[i] != '\'' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                out.push(' ');
                i += 1;
            }
            out.push('\'');
            i += 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// The modules `code` declares as `#[cfg(test)] mod name;` (in a file of their own).
fn test_modules(code: &str) -> Vec<String> {
    code.match_indices("#[cfg(test)]")
        .filter_map(|(at, m)| {
            let rest = code[at + m.len()..].trim_start();
            let rest = rest.strip_prefix("pub ").unwrap_or(rest).trim_start();
            let rest = rest.strip_prefix("mod ")?.trim_start();
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            rest[name.len()..]
                .trim_start()
                .starts_with(';')
                .then_some(name)
        })
        .collect()
}

/// `code` (from [`code_only`]) split into what `#[cfg(test)]` items hold and the rest.
fn split_test_items(code: &str) -> (String, String) {
    let (mut rest, mut test) = (String::new(), String::new());
    let mut s = code;
    while let Some(at) = s.find("#[cfg(test)]") {
        rest.push_str(&s[..at]);
        let item = &s[at..];
        // The item ends at its first `;` before any `{`, or at the `}` closing its first `{`.
        let mut depth = 0usize;
        let mut end = item.len();
        for (k, ch) in item.char_indices().skip("#[cfg(test)]".len()) {
            match ch {
                ';' if depth == 0 => {
                    end = k + 1;
                    break;
                }
                '{' => depth += 1,
                '}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        end = k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        test.push_str(&item[..end]);
        // Blanked in the rest, so that its line numbers stay those of the file.
        rest.extend(
            item[..end]
                .chars()
                .map(|c| if c == '\n' { '\n' } else { ' ' }),
        );
        s = &item[end..];
    }
    rest.push_str(s);
    (rest, test)
}

/// Whether `code` names crate `name` as a path root: `name::`, `use name`, `extern crate
/// name`.
fn names_crate(code: &str, name: &str) -> bool {
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    code.match_indices(name).any(|(at, _)| {
        let before = &code[..at];
        let after = &code[at + name.len()..];
        if before.chars().next_back().is_some_and(ident) || after.chars().next().is_some_and(ident)
        {
            return false;
        }
        let before = before.trim_end();
        // `name::` but not `other::name::` (a module of another path).
        let rooted = !before.ends_with("::") || before.trim_end_matches("::").is_empty();
        (after.trim_start().starts_with("::") && rooted)
            || before.ends_with("use")
            || before.ends_with("extern crate")
            || before.ends_with("use ::")
    })
}

/// Lines of `code` that use `std::process` (any `process::` path: `std::process::…`,
/// `std::os::unix::process::…`, or `process::…` after `use std::process`).
fn process_lines(code: &str) -> Vec<(usize, String)> {
    code.lines()
        .enumerate()
        .filter(|(_, l)| {
            l.match_indices("process").any(|(at, _)| {
                let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
                !l[..at].chars().next_back().is_some_and(ident)
                    && l[at + "process".len()..].trim_start().starts_with("::")
            })
        })
        .map(|(n, l)| (n + 1, l.trim().to_string()))
        .collect()
}

/// What the checker reads.
struct Workspace<'a> {
    crates: Vec<Crate>,
    sources: BTreeMap<String, Vec<Source>>,
    architecture_md: &'a str,
    /// The keys of the root manifest's `[workspace.dependencies]`.
    workspace_deps: Vec<String>,
}

/// The explicit exceptions: [`UNUSED_ALLOWED`] and [`PROCESS_ALLOWED`] for the workspace.
struct Allowed<'a> {
    unused: &'a [(&'a str, &'a str, &'a str)],
    process: &'a [(&'a str, &'a str, &'a str)],
}

const ALLOWED: Allowed = Allowed {
    unused: UNUSED_ALLOWED,
    process: PROCESS_ALLOWED,
};

/// Every violation of the rules in the module doc, sorted.
fn check(ws: &Workspace, allowed: &Allowed) -> Vec<String> {
    let (crates, sources) = (&ws.crates, &ws.sources);
    let mut v = Vec::new();
    let rows = match code_map(ws.architecture_md) {
        Ok(r) => r,
        Err(e) => return vec![format!("docs/ARCHITECTURE.md: {e}")],
    };
    let rank: BTreeMap<&str, usize> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| (r.package.as_str(), i))
        .collect();
    let members: BTreeSet<&str> = crates.iter().map(|c| c.name.as_str()).collect();
    for (i, r) in rows.iter().enumerate() {
        if !members.contains(r.package.as_str()) {
            v.push(format!(
                "docs/ARCHITECTURE.md: `{}` is not a workspace crate",
                r.package
            ));
        }
        for d in &r.depends_on {
            if rank.get(d.as_str()).is_some_and(|&j| j >= i) {
                v.push(format!(
                    "docs/ARCHITECTURE.md: {} depends on {d}, which is not above it in the table (dependencies go one way)",
                    r.package
                ));
            }
        }
    }
    for c in crates {
        let Some(row) = rows.iter().find(|r| r.package == c.name) else {
            v.push(format!(
                "{}: not in docs/ARCHITECTURE.md's code map",
                c.name
            ));
            continue;
        };
        if row.dir != c.dir {
            v.push(format!(
                "{}: in {}, but docs/ARCHITECTURE.md says {}",
                c.name, c.dir, row.dir
            ));
        }
        if let Some(lib) = sources
            .get(&c.name)
            .and_then(|f| f.iter().find(|f| f.path == "src/lib.rs"))
        {
            v.extend(curated_api(&c.name, &code_only(&lib.text), &row.pub_mods));
        }
        let me = rank[c.name.as_str()];
        // Workspace dependencies: exactly the row's (normal), up the table (dev, build).
        let normal: BTreeSet<String> = c
            .deps
            .iter()
            .filter(|d| d.kind == Kind::Normal && members.contains(d.package.as_str()))
            .map(|d| d.package.clone())
            .collect();
        for d in normal.difference(&row.depends_on) {
            v.push(format!(
                "{}: depends on {d}, which docs/ARCHITECTURE.md does not list",
                c.name
            ));
        }
        for d in row.depends_on.difference(&normal) {
            v.push(format!(
                "{}: docs/ARCHITECTURE.md lists {d}, which is not a dependency",
                c.name
            ));
        }
        for d in c
            .deps
            .iter()
            .filter(|d| d.kind != Kind::Normal && members.contains(d.package.as_str()))
        {
            if rank.get(d.package.as_str()).is_none_or(|&j| j >= me) {
                v.push(format!(
                    "{}: {} {}: not above it in docs/ARCHITECTURE.md (dependencies go one way)",
                    c.name,
                    d.kind.table(),
                    d.package
                ));
            }
        }
        // Third-party crates reserved for one crate.
        for d in &c.deps {
            for &(pat, owner, why) in EXCLUSIVE {
                if matches(pat, &d.package) && c.name != owner {
                    v.push(format!(
                        "{}: depends on {} ({}): {why}",
                        c.name,
                        d.package,
                        d.kind.table()
                    ));
                }
            }
        }
        // Sources: std::process, and what each dependency is used by.
        let files = sources.get(&c.name).map(Vec::as_slice).unwrap_or(&[]);
        let mut lib_code = String::new();
        let mut test_code = String::new();
        let mut build_code = String::new();
        for f in files {
            let code = code_only(&f.text);
            let (rest, tests) = split_test_items(&code);
            match f.role {
                Role::Lib => {
                    lib_code.push_str(&rest);
                    test_code.push_str(&tests);
                }
                Role::Test => test_code.push_str(&code),
                Role::Build => build_code.push_str(&code),
            }
            if c.name == "egoradar" || f.role == Role::Test {
                continue;
            }
            let allowed = allowed
                .process
                .iter()
                .any(|&(k, p, _)| k == c.name && p == f.path);
            for (n, line) in process_lines(&rest) {
                if !allowed || line.contains("process::exit") {
                    v.push(format!(
                        "{}: {}:{n}: std::process outside `cli` and test code: {line}",
                        c.name, f.path
                    ));
                }
            }
        }
        for d in &c.deps {
            let name = d.code_name();
            let used_lib = names_crate(&lib_code, &name);
            let used_test = names_crate(&test_code, &name);
            let used = match d.kind {
                Kind::Normal => used_lib || used_test,
                Kind::Dev => used_test,
                Kind::Build => names_crate(&build_code, &name),
            };
            let allowed = allowed
                .unused
                .iter()
                .any(|&(k, p, _)| k == c.name && p == d.key);
            let repeats = d.kind == Kind::Dev
                && c.deps
                    .iter()
                    .any(|n| n.kind == Kind::Normal && n.key == d.key && n.features == d.features);
            if repeats {
                v.push(format!(
                    "{}: [dev-dependencies] {}: repeats the [dependencies] entry",
                    c.name, d.key
                ));
            } else if used && allowed && d.kind == Kind::Normal {
                v.push(format!(
                    "{}: {} is used; remove it from UNUSED_ALLOWED",
                    c.name, d.key
                ));
            } else if !used && !allowed {
                v.push(format!(
                    "{}: {} {}: never used in its code",
                    c.name,
                    d.kind.table(),
                    d.key
                ));
            } else if d.kind == Kind::Normal && used && !used_lib {
                v.push(format!(
                    "{}: [dependencies] {}: used only by test code; move it to [dev-dependencies]",
                    c.name, d.key
                ));
            }
        }
    }
    for &(k, p, _) in allowed.unused {
        if crates.iter().any(|c| c.name == k)
            && !crates
                .iter()
                .any(|c| c.name == k && c.deps.iter().any(|d| d.key == p))
        {
            v.push(format!(
                "{k}: UNUSED_ALLOWED names {p}, which it does not declare"
            ));
        }
    }
    for w in &ws.workspace_deps {
        if !crates.iter().any(|c| c.deps.iter().any(|d| &d.key == w)) {
            v.push(format!(
                "Cargo.toml: [workspace.dependencies] {w}: no crate uses it"
            ));
        }
    }
    v.sort();
    v.dedup();
    v
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

#[test]
fn tidy_the_workspace_follows_its_architecture() {
    let root = root();
    let out = std::process::Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(&root)
        .output()
        .expect("run cargo metadata");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).unwrap();
    let meta_root = PathBuf::from(meta["workspace_root"].as_str().unwrap());
    let crates = crates(&meta, &meta_root);
    let names: Vec<&str> = crates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names.len(), 8, "{names:?}");
    let sources = read_sources(&meta, &meta_root);
    assert!(
        sources.values().all(|f| f.len() >= 2),
        "every crate has a library and a test file"
    );
    // `#[cfg(test)] mod tests;` in a file of its own is test code.
    let bench = &sources["egoradar-bench"];
    let role = |p: &str| bench.iter().find(|f| f.path == p).map(|f| f.role);
    assert_eq!(role("src/external/tests.rs"), Some(Role::Test));
    assert_eq!(role("src/external.rs"), Some(Role::Lib));
    let md = std::fs::read_to_string(root.join("docs/ARCHITECTURE.md")).unwrap();
    let manifest: toml::Table = std::fs::read_to_string(root.join("Cargo.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let ws: Vec<String> = manifest["workspace"]["dependencies"]
        .as_table()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    let ws = Workspace {
        crates,
        sources,
        architecture_md: &md,
        workspace_deps: ws,
    };
    let v = check(&ws, &ALLOWED);
    assert!(v.is_empty(), "tidy:\n  {}", v.join("\n  "));
}

/// `(package, feature)` pairs of a `cargo tree -e features --prefix none` listing: lines
/// `name feature "f"`, with the `(*)` and `(command-line)` markers dropped.
fn feature_pairs(listing: &str) -> BTreeSet<(String, String)> {
    listing
        .lines()
        .filter_map(|l| {
            let (name, rest) = l.split_once(" feature \"")?;
            let f = rest.split('"').next()?;
            Some((name.trim().to_string(), f.to_string()))
        })
        .collect()
}

/// The packages both builds compile whose feature sets differ: each one, and everything above
/// it, is compiled twice.
fn feature_mismatches(
    run: &BTreeSet<(String, String)>,
    test: &BTreeSet<(String, String)>,
) -> Vec<String> {
    let in_run: BTreeSet<&str> = run.iter().map(|(p, _)| p.as_str()).collect();
    test.symmetric_difference(run)
        .filter(|(p, _)| in_run.contains(p.as_str()) && !p.starts_with("egoradar"))
        .map(|(p, f)| {
            let side = if run.contains(&(p.clone(), f.clone())) {
                "the run only"
            } else {
                "the test build only"
            };
            format!("{p} feature \"{f}\": {side}")
        })
        .collect()
}

/// The README's two commands compile every shared package with one feature set
/// (`docs/PERFORMANCE.md`, "Build cost"): a feature that only the test build turns on (through
/// a dev-dependency) makes `cargo test --workspace` rebuild that package and all above it after
/// `cargo run -p egoradar`. The fix is a line in the workspace or `cli` manifest.
#[test]
fn tidy_the_run_and_the_test_build_share_one_feature_set() {
    let tree = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO"))
            // The host target only: `--target all` would need every platform's crates, which
            // an offline run on a fresh machine does not have.
            .args(["tree", "--offline", "--prefix", "none"])
            .args(args)
            .current_dir(root())
            .output()
            .expect("run cargo tree");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        feature_pairs(&String::from_utf8_lossy(&out.stdout))
    };
    let run = tree(&["-p", "egoradar", "-e", "features,normal,build"]);
    let test = tree(&["--workspace", "-e", "features,normal,build,dev"]);
    assert!(run.len() > 100, "{} features in the run", run.len());
    let bad = feature_mismatches(&run, &test);
    assert!(bad.is_empty(), "features differ:\n  {}", bad.join("\n  "));
}

#[test]
fn tidy_names_a_feature_only_the_test_build_turns_on() {
    let run = feature_pairs(
        "serde feature \"std\"\nserde feature \"derive\" (*)\negoradar-radar feature \"default\"\n",
    );
    let test = feature_pairs(
        "serde feature \"std\"\nserde feature \"derive\"\nserde feature \"alloc\"\nproptest feature \"std\"\negoradar-radar feature \"default\" (command-line)\n",
    );
    assert_eq!(
        feature_mismatches(&run, &test),
        vec!["serde feature \"alloc\": the test build only".to_string()]
    );
    assert!(feature_mismatches(&run, &run).is_empty());
}

/// The code map of a three-crate fixture workspace.
const FIXTURE_MD: &str = "# Architecture\n\n## Code map\n\n\
| crate | owns | depends on | public modules |\n|---|---|---|---|\n\
| `crates/radar` (`egoradar-radar`) | formats | — | — |\n\
| `crates/viz` (`egoradar-viz`) | recordings | `radar` | `model` |\n\
| `crates/cli` (`egoradar`) | the binary | all above | — |\n\n## Invariants\n";

/// No exceptions but one unused dependency of the binary.
const FIXTURE_ALLOWED: Allowed = Allowed {
    unused: &[("egoradar", "getrandom", "feature unification")],
    process: &[],
};

/// A clean three-crate workspace as `cargo metadata` JSON and sources: `radar` on serde (and
/// proptest in its tests), `viz` on radar and re_sdk, the binary on both, anyhow and an unused
/// getrandom (allowed); `edit` changes the metadata first.
fn fixture(edit: impl FnOnce(&mut Value)) -> Workspace<'static> {
    let dep = |name: &str, kind: Option<&str>| json!({"name": name, "rename": null, "kind": kind, "features": [], "optional": false});
    let pkg = |name: &str, dir: &str, deps: Vec<Value>| {
        json!({
            "name": name,
            "id": format!("path+file:///ws/{dir}#{name}@0.1.0"),
            "manifest_path": format!("/ws/{dir}/Cargo.toml"),
            "dependencies": deps,
            "targets": [{"kind": ["lib"], "src_path": format!("/ws/{dir}/src/lib.rs")}],
        })
    };
    let mut meta = json!({
        "packages": [
            pkg("egoradar-radar", "crates/radar", vec![dep("serde", None), dep("proptest", Some("dev"))]),
            pkg("egoradar-viz", "crates/viz", vec![dep("egoradar-radar", None), dep("re_sdk", None)]),
            pkg("egoradar", "crates/cli", vec![
                dep("egoradar-radar", None), dep("egoradar-viz", None), dep("anyhow", None),
                dep("getrandom", None)]),
        ],
        "workspace_members": [
            "path+file:///ws/crates/radar#egoradar-radar@0.1.0",
            "path+file:///ws/crates/viz#egoradar-viz@0.1.0",
            "path+file:///ws/crates/cli#egoradar@0.1.0",
        ],
        "workspace_root": "/ws",
    });
    edit(&mut meta);
    let src = |path: &str, role: Role, text: &str| Source {
        path: path.into(),
        role,
        text: text.into(),
    };
    let sources = BTreeMap::from([
        (
            "egoradar-radar".to_string(),
            vec![
                src(
                    "src/lib.rs",
                    Role::Lib,
                    "//! Formats.\n#![warn(unreachable_pub)]\n#[derive(serde::Serialize)]\npub struct Cfg;\n#[cfg(test)]\nmod tests {\n    fn pid() -> u32 { std::process::id() }\n}\n",
                ),
                src("tests/t.rs", Role::Test, "use proptest::prelude::*;\n"),
            ],
        ),
        (
            "egoradar-viz".to_string(),
            vec![src(
                "src/lib.rs",
                Role::Lib,
                "//! Never `process::exit` here.\n#![warn(missing_docs, unreachable_pub)]\npub mod model {}\nuse egoradar_radar::Cfg;\npub fn f(c: &Cfg) -> char { re_sdk::log(\"std::process::exit\", c); '\"' }\n",
            )],
        ),
        (
            "egoradar".to_string(),
            vec![src(
                "src/main.rs",
                Role::Lib,
                "fn main() -> anyhow::Result<()> {\n    egoradar_viz::f(&egoradar_radar::Cfg);\n    std::process::exit(0)\n}\n",
            )],
        ),
    ]);
    Workspace {
        crates: crates(&meta, Path::new("/ws")),
        sources,
        architecture_md: FIXTURE_MD,
        workspace_deps: vec!["serde".into(), "anyhow".into()],
    }
}

fn add_dep(meta: &mut Value, pkg: usize, name: &str, kind: Option<&str>) {
    meta["packages"][pkg]["dependencies"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": name, "rename": null, "kind": kind, "features": []}));
}

fn append(ws: &mut Workspace, krate: &str, file: usize, code: &str) {
    ws.sources.get_mut(krate).unwrap()[file].text.push_str(code);
}

#[test]
fn tidy_passes_a_clean_fixture() {
    // Also: `process` in a comment, a string or test code is not a use; neither is a name in
    // a comment or a string.
    assert_eq!(
        check(&fixture(|_| {}), &FIXTURE_ALLOWED),
        Vec::<String>::new()
    );
}

#[test]
fn tidy_finds_a_dependency_against_the_table() {
    // radar → viz: a dependency the other way (and a cycle).
    let mut ws = fixture(|m| add_dep(m, 0, "egoradar-viz", None));
    append(&mut ws, "egoradar-radar", 0, "pub use egoradar_viz::f;\n");
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        ["egoradar-radar: depends on egoradar-viz, which docs/ARCHITECTURE.md does not list"]
    );
    // A dev-dependency down the table.
    let mut ws = fixture(|m| add_dep(m, 1, "egoradar", Some("dev")));
    ws.sources.get_mut("egoradar-viz").unwrap().push(Source {
        path: "tests/t.rs".into(),
        role: Role::Test,
        text: "use egoradar::x;\n".into(),
    });
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        [
            "egoradar-viz: [dev-dependencies] egoradar: not above it in docs/ARCHITECTURE.md (dependencies go one way)"
        ]
    );
    // The table lists a dependency the crate does not have, and one below it.
    let mut ws = fixture(|_| {});
    let md = FIXTURE_MD.replace(
        "| recordings | `radar` |",
        "| recordings | `radar`, `cli` |",
    );
    ws.architecture_md = &md;
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        [
            "docs/ARCHITECTURE.md: egoradar-viz depends on egoradar, which is not above it in the table (dependencies go one way)",
            "egoradar-viz: docs/ARCHITECTURE.md lists egoradar, which is not a dependency",
        ]
    );
    // A crate missing from the table ("all above" then leaves out viz too).
    let md = FIXTURE_MD.replace(
        "| `crates/viz` (`egoradar-viz`) | recordings | `radar` | `model` |\n",
        "",
    );
    ws.architecture_md = &md;
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        [
            "egoradar-viz: not in docs/ARCHITECTURE.md's code map",
            "egoradar: depends on egoradar-viz, which docs/ARCHITECTURE.md does not list",
        ]
    );
    // A crate in another directory than the table says.
    let md = FIXTURE_MD.replace("`crates/viz`", "`crates/view`");
    ws.architecture_md = &md;
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        ["egoradar-viz: in crates/viz, but docs/ARCHITECTURE.md says crates/view"]
    );
}

#[test]
fn tidy_finds_an_uncurated_api() {
    // A public module the table does not list, and one it lists that is gone.
    let mut ws = fixture(|_| {});
    append(&mut ws, "egoradar-radar", 0, "pub mod parse;\n");
    let src = &mut ws.sources.get_mut("egoradar-viz").unwrap()[0].text;
    *src = src.replace("pub mod model {}", "mod model {}");
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        [
            "egoradar-radar: `pub mod parse` is not a public module of its docs/ARCHITECTURE.md row (make it private and re-export what callers use, or list it)",
            "egoradar-viz: docs/ARCHITECTURE.md lists public module `model`, which lib.rs does not declare `pub mod`",
        ]
    );
    // The lint off (or only in a comment).
    let mut ws = fixture(|_| {});
    let src = &mut ws.sources.get_mut("egoradar-radar").unwrap()[0].text;
    *src = src.replace("#![warn(unreachable_pub)]", "// #![warn(unreachable_pub)]");
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        [
            "egoradar-radar: src/lib.rs does not turn on `unreachable_pub` (`#![warn(unreachable_pub)]`)"
        ]
    );
}

#[test]
fn tidy_finds_reserved_crates_and_process_outside_cli() {
    let mut ws = fixture(|m| {
        add_dep(m, 0, "anyhow", None);
        add_dep(m, 0, "rapier3d-f64", Some("dev"));
        add_dep(m, 2, "re_chunk", None);
    });
    append(
        &mut ws,
        "egoradar-radar",
        0,
        "pub fn f() -> anyhow::Result<u32> {\n    Ok(std::process::id())\n}\n",
    );
    append(
        &mut ws,
        "egoradar-radar",
        1,
        "use rapier3d_f64::prelude::*;\n",
    );
    append(&mut ws, "egoradar", 0, "use re_chunk::Chunk;\n");
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        [
            "egoradar-radar: depends on anyhow ([dependencies]): `anyhow` lives in `cli` only",
            "egoradar-radar: depends on rapier3d-f64 ([dev-dependencies]): rapier stays inside `scene` (`signal` knows nothing of rapier)",
            "egoradar-radar: src/lib.rs:10: std::process outside `cli` and test code: Ok(std::process::id())",
            "egoradar: depends on re_chunk ([dependencies]): only `viz` imports rerun",
        ]
    );
    // An allowed file may use std::process, but never exit.
    let mut ws = fixture(|_| {});
    append(
        &mut ws,
        "egoradar-viz",
        0,
        "use std::process::Command;\nfn g() { std::process::exit(1) }\n",
    );
    let allowed = Allowed {
        process: &[("egoradar-viz", "src/lib.rs", "a test")],
        ..FIXTURE_ALLOWED
    };
    assert_eq!(
        check(&ws, &allowed),
        [
            "egoradar-viz: src/lib.rs:7: std::process outside `cli` and test code: fn g() { std::process::exit(1) }"
        ]
    );
}

#[test]
fn tidy_finds_unused_and_misplaced_dependencies() {
    let mut ws = fixture(|m| {
        add_dep(m, 1, "serde_json", None);
        add_dep(m, 1, "tempfile", None);
        add_dep(m, 1, "re_sdk", Some("dev"));
        add_dep(m, 0, "rand", Some("dev"));
    });
    // serde_json only in a comment and a string; tempfile only in test code; rand nowhere.
    append(
        &mut ws,
        "egoradar-viz",
        0,
        "// serde_json::to_string\nconst S: &str = \"serde_json::json!\";\n#[cfg(test)]\nmod t {\n    fn d() { tempfile::tempdir(); }\n}\n",
    );
    ws.workspace_deps.push("sha2".into());
    assert_eq!(
        check(&ws, &FIXTURE_ALLOWED),
        [
            "Cargo.toml: [workspace.dependencies] sha2: no crate uses it",
            "egoradar-radar: [dev-dependencies] rand: never used in its code",
            "egoradar-viz: [dependencies] serde_json: never used in its code",
            "egoradar-viz: [dependencies] tempfile: used only by test code; move it to [dev-dependencies]",
            "egoradar-viz: [dev-dependencies] re_sdk: repeats the [dependencies] entry",
        ]
    );
    // Without an allow-list entry the binary's getrandom is unused; an entry for a dependency
    // that is gone, or used, is stale.
    let ws = fixture(|_| {});
    assert_eq!(
        check(
            &ws,
            &Allowed {
                unused: &[],
                ..FIXTURE_ALLOWED
            }
        ),
        ["egoradar: [dependencies] getrandom: never used in its code"]
    );
    let allowed = Allowed {
        unused: &[
            ("egoradar", "getrandom", ""),
            ("egoradar", "rand", ""),
            ("egoradar", "anyhow", ""),
        ],
        ..FIXTURE_ALLOWED
    };
    assert_eq!(
        check(&ws, &allowed),
        [
            "egoradar: UNUSED_ALLOWED names rand, which it does not declare",
            "egoradar: anyhow is used; remove it from UNUSED_ALLOWED",
        ]
    );
}
