//! Process-wide cleanup for interruptions (SIGINT/SIGTERM): every staged file, staging or
//! temporary directory and external process group is registered here while it exists, and
//! [`interrupt`] (called by the binary's signal handler just before it exits) kills and removes
//! them all.
//!
//! Registration and the creation it guards happen under one lock, and [`interrupt`] keeps that
//! lock until the process exits: a file or child created concurrently with an interruption is
//! either removed by it or never created, so nothing is left behind.
//!
//! Externals are also marked with a unique [`TOKEN_ENV`] in their environment: processes that
//! left the external's process group (`setsid`, a double fork into a new group) but kept the
//! environment are found by scanning `/proc/*/environ` and killed too. A process that both
//! leaves the group and clears its environment is not found (documented in `docs/RELIABILITY.md`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Environment variable carrying a unique token into every external and its descendants.
pub(crate) const TOKEN_ENV: &str = "EGORADAR_EXTERNAL_TOKEN";

/// Something to undo on interruption.
#[derive(Debug, Clone)]
enum Item {
    /// A staged file (removed).
    File(PathBuf),
    /// A staging or temporary directory (removed with its contents).
    Tree(PathBuf),
    /// A directory this run created for its outputs (removed only when empty).
    EmptyDir(PathBuf),
    /// An external's process group and the token in its environment (killed).
    Group {
        /// Process group id (= the external's `sh` pid).
        pgid: u32,
        /// Value of [`TOKEN_ENV`] given to it.
        token: String,
    },
}

struct Registry {
    next: u64,
    items: BTreeMap<u64, Item>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    next: 0,
    items: BTreeMap::new(),
});

static TOKENS: AtomicU64 = AtomicU64::new(0);

fn lock() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|p| p.into_inner())
}

/// A registration; dropping it forgets the item (its owner has committed or removed it).
#[derive(Debug)]
#[must_use = "dropping the registration forgets the item at once"]
pub(crate) struct Registration(u64);

impl Drop for Registration {
    fn drop(&mut self) {
        lock().items.remove(&self.0);
    }
}

fn register<T, E>(
    item: Item,
    create: impl FnOnce() -> Result<T, E>,
) -> Result<(T, Registration), E> {
    // After `interrupt` the lock is never released: a registration that comes too late blocks
    // here until the process exits, so it cannot create anything.
    let mut r = lock();
    let v = create()?;
    r.next += 1;
    let id = r.next;
    r.items.insert(id, item);
    Ok((v, Registration(id)))
}

/// Create an output file with `create` and register `path` for removal on interruption (a
/// staged `.partial` file, an unfinished recording).
pub(crate) fn staged_file<T, E>(
    path: &Path,
    create: impl FnOnce() -> Result<T, E>,
) -> Result<(T, Registration), E> {
    register(Item::File(path.to_path_buf()), create)
}

/// Create a staging/temporary directory with `create` and register `path` for removal (with
/// its contents) on interruption.
pub(crate) fn staged_tree<T, E>(
    path: &Path,
    create: impl FnOnce() -> Result<T, E>,
) -> Result<(T, Registration), E> {
    register(Item::Tree(path.to_path_buf()), create)
}

/// Like [`staged_tree`] for a directory whose name is known only once made (a `TempDir`):
/// `create` returns the value and the path to register.
pub(crate) fn staged_tree_with<T, E>(
    create: impl FnOnce() -> Result<(T, PathBuf), E>,
) -> Result<(T, Registration), E> {
    let mut r = lock();
    let (v, path) = create()?;
    r.next += 1;
    let id = r.next;
    r.items.insert(id, Item::Tree(path));
    Ok((v, Registration(id)))
}

/// Create an output directory with `create` (which returns whether it made it) and, when it
/// did, register it for removal on interruption if it is still empty then.
pub(crate) fn created_dir<E>(
    path: &Path,
    create: impl FnOnce() -> Result<bool, E>,
) -> Result<Option<Registration>, E> {
    let (made, reg) = register(Item::EmptyDir(path.to_path_buf()), create)?;
    Ok(made.then_some(reg))
}

/// A fresh token for an external's environment ([`TOKEN_ENV`]).
pub(crate) fn new_token() -> String {
    format!(
        "{}-{}",
        std::process::id(),
        TOKENS.fetch_add(1, Ordering::Relaxed)
    )
}

/// Spawn a child with `spawn` (which must put it in its own process group, pgid = its pid,
/// and give it `TOKEN_ENV=token`) and register the group for killing on interruption.
pub(crate) fn spawned_group(
    token: &str,
    spawn: impl FnOnce() -> std::io::Result<std::process::Child>,
) -> std::io::Result<(std::process::Child, Registration)> {
    let mut r = lock();
    let child = spawn()?;
    r.next += 1;
    let id = r.next;
    r.items.insert(
        id,
        Item::Group {
            pgid: child.id(),
            token: token.to_string(),
        },
    );
    Ok((child, Registration(id)))
}

/// Pids of live processes whose environment holds `TOKEN_ENV=token` (Linux `/proc`; empty
/// elsewhere or when unreadable).
pub(crate) fn pids_with_token(token: &str) -> Vec<u32> {
    let needle = format!("{TOKEN_ENV}={token}");
    let me = std::process::id();
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for e in dir.flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else {
            continue;
        };
        if pid == me {
            continue;
        }
        if let Ok(env) = std::fs::read(e.path().join("environ"))
            && env.split(|&b| b == 0).any(|v| v == needle.as_bytes())
        {
            out.push(pid);
        }
    }
    out
}

/// Kill process groups and single processes with SIGKILL through the shell's `kill` builtin
/// (no `unsafe` signal call needed). Returns whether `kill` reported success for all.
pub(crate) fn kill(groups: &[u32], pids: &[u32]) -> bool {
    if groups.is_empty() && pids.is_empty() {
        return true;
    }
    let mut args: Vec<String> = groups.iter().map(|g| format!("-{g}")).collect();
    args.extend(pids.iter().map(|p| p.to_string()));
    Command::new("sh")
        .arg("-c")
        .arg("kill -s KILL -- \"$@\" 2>/dev/null")
        .arg("sh")
        .args(&args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Kill the external group `pgid` and every process still carrying its `token`.
pub(crate) fn kill_external(pgid: u32, token: &str) -> bool {
    let ok = kill(&[pgid], &[]);
    let stray = pids_with_token(token);
    kill(&[], &stray);
    ok
}

/// Kill every registered external, remove every registered file and directory, and keep the
/// registry locked for good (so no new file or child appears): call it just before exiting.
/// Returns how many items were undone.
pub fn interrupt() -> usize {
    let mut r = lock();
    let items: Vec<Item> = std::mem::take(&mut r.items).into_values().collect();
    let mut groups = Vec::new();
    let mut tokens = Vec::new();
    for it in &items {
        if let Item::Group { pgid, token } = it {
            groups.push(*pgid);
            tokens.push(token.clone());
        }
    }
    kill(&groups, &[]);
    let stray: Vec<u32> = tokens.iter().flat_map(|t| pids_with_token(t)).collect();
    kill(&[], &stray);
    for it in &items {
        match it {
            Item::File(p) => {
                let _ = std::fs::remove_file(p);
            }
            Item::Tree(p) => {
                let _ = std::fs::remove_dir_all(p);
            }
            _ => {}
        }
    }
    for it in &items {
        if let Item::EmptyDir(p) = it {
            let _ = std::fs::remove_dir(p);
        }
    }
    let n = items.len();
    std::mem::forget(r);
    n
}
