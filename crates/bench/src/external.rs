//! External estimators: a user program run once per scene on the scene's DCA1000 capture,
//! whose CSV on stdout becomes result rows beside the built-in methods'.
//!
//! The contract (user documentation: `examples/01_external_estimator/README.md`):
//!
//! - `NAME=COMMAND`. For every scene the bench writes the scene's capture into a fresh
//!   temporary directory DIR holding only `adc_data.bin`, `radar.cfg` and `imu.csv` (the truth
//!   files and `meta.json` are removed before the program starts; the files are read-only), then
//!   runs `/bin/sh -c 'COMMAND "$1"' NAME DIR` — the shell splits and expands COMMAND as usual and
//!   DIR is appended as its last argument — with `EGORADAR_CAPTURE_DIR=DIR` in the environment,
//!   stdin empty, the bench's working directory, in a process group of its own. DIR is removed
//!   afterwards.
//! - The program prints CSV on stdout: a header `frame,speed_m_s` or
//!   `frame,speed_m_s,vx_m_s,vy_m_s,vz_m_s`, then one row per frame it estimated (0-based frame
//!   index, speed ≥ 0 in m/s, optionally the velocity in the radar frame — all three fields or
//!   none). Blank lines are skipped, fields are trimmed, CRLF is accepted. A frame it does not
//!   report gets the status `external: no estimate for this frame`.
//! - Failures are findings of the program, not of the bench: a non-zero exit (status
//!   `external failed: exit 3: <last stderr line>`), a run longer than the timeout (the whole
//!   process group is killed: `external timed out after 120 s (process group killed)`) or
//!   malformed output (`external malformed output: stdout line 3, column speed_m_s: …`: an
//!   unknown header, a wrong field count, a frame index that is not an integer, is beyond the
//!   scene's frames or repeats, a speed that is not a finite number ≥ 0, a non-finite velocity)
//!   gives that status to every frame of the scene; the bench goes on.
//!
//! - Everything the program started goes with it: after it ends (or times out, or the bench is
//!   interrupted) its process group is killed, and so is every process still carrying its
//!   `EGORADAR_EXTERNAL_TOKEN` in the environment (a `setsid` child left the group but kept
//!   the environment). A crash is reported as `signal N`, also when the shell around the
//!   program reports it as exit status 128 + N.
//!
//! Architecture invariant: the program sees what a real DCA1000 session gives, never the truth.
//! Externals of a scene run sequentially after its built-in methods, on one capture.

use crate::results::{ResultRow, sort_rows};
use crate::run::{self, Progress, RunOptions, SceneFailure, SceneRun};
use crate::suite::SuiteEntry;
use egoradar_estimator::{METHOD_NAMES, frame_mid_time_s};
use egoradar_scene::{Scene, SimWorld};
use std::collections::BTreeMap;
use std::io::Read;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Default time an external may run on one scene (s).
pub const DEFAULT_TIMEOUT_S: f64 = 120.0;
/// Header of a speed-only output.
pub(crate) const HEADER_SPEED: &str = "frame,speed_m_s";
/// Header of an output with the velocity vector.
pub(crate) const HEADER_VELOCITY: &str = "frame,speed_m_s,vx_m_s,vy_m_s,vz_m_s";
/// Optional last column of either header: the external's own σ of its speed (m/s).
pub(crate) const SIGMA_COLUMN: &str = "sigma_speed_m_s";
/// Status of a frame the external did not report.
pub(crate) const NO_ESTIMATE: &str = "external: no estimate for this frame";
/// The environment variable holding the capture directory.
pub(crate) const CAPTURE_DIR_ENV: &str = "EGORADAR_CAPTURE_DIR";
/// Stdout beyond this many bytes is an error (a runaway program must not exhaust memory).
const MAX_STDOUT_BYTES: usize = 64 << 20;
/// Bytes of stderr kept (its tail) for the status line.
const STDERR_TAIL_BYTES: usize = 16 << 10;
/// Characters of the last stderr line kept in a status.
const MAX_STDERR_LINE_CHARS: usize = 200;
/// How long the pipes may stay open after the program ended (a detached child holding them).
const PIPE_GRACE: Duration = Duration::from_secs(2);
/// Longest timeout accepted (s): about 115 days.
const MAX_TIMEOUT_S: f64 = 1e7;

/// One `--external NAME=COMMAND`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExternalSpec {
    /// Method name of its rows.
    pub name: String,
    /// Shell command; the capture directory is appended as `"$1"`.
    pub command: String,
}

/// Bad `--external`/`--external-timeout` arguments.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExternalSpecError {
    /// No `=`.
    #[error("--external: expected NAME=COMMAND, got '{0}'")]
    NoEquals(String),
    /// A name with other characters, empty or too long.
    #[error("--external: name '{0}' must be 1–32 characters of A–Z, a–z, 0–9, '-', '_' or '.'")]
    BadName(String),
    /// A name of a built-in method.
    #[error("--external: name '{0}' is a built-in method ({known})", known = METHOD_NAMES.join(", "))]
    BuiltIn(String),
    /// Two externals with one name.
    #[error("--external: name '{0}' is given twice")]
    Duplicate(String),
    /// Nothing after `=`.
    #[error("--external {0}: the command is empty")]
    EmptyCommand(String),
    /// Not a positive number of seconds.
    #[error("--external-timeout: expected seconds in (0, 1e7], got {0}")]
    BadTimeout(f64),
}

/// The externals of a run and their timeout.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalOptions {
    /// In the order given.
    pub externals: Vec<ExternalSpec>,
    /// Time limit per external per scene (s).
    pub timeout_s: f64,
}

impl ExternalOptions {
    /// Parse `NAME=COMMAND` arguments: names unique, not built-in; commands non-empty.
    pub fn parse(args: &[String], timeout_s: f64) -> Result<Self, ExternalSpecError> {
        if !(timeout_s.is_finite() && timeout_s > 0.0 && timeout_s <= MAX_TIMEOUT_S) {
            return Err(ExternalSpecError::BadTimeout(timeout_s));
        }
        let mut externals: Vec<ExternalSpec> = Vec::new();
        for a in args {
            let (name, command) = a
                .split_once('=')
                .ok_or_else(|| ExternalSpecError::NoEquals(a.clone()))?;
            check_added_name(name)?;
            if externals.iter().any(|e| e.name == name) {
                return Err(ExternalSpecError::Duplicate(name.into()));
            }
            if command.trim().is_empty() {
                return Err(ExternalSpecError::EmptyCommand(name.into()));
            }
            externals.push(ExternalSpec {
                name: name.into(),
                command: command.into(),
            });
        }
        Ok(ExternalOptions {
            externals,
            timeout_s,
        })
    }

    /// The method names, in order.
    pub fn names(&self) -> Vec<String> {
        self.externals.iter().map(|e| e.name.clone()).collect()
    }
}

/// Whether `name` may name a method added to a run (an external, an in-process method):
/// 1–32 characters of `[A-Za-z0-9._-]` ([`ExternalSpecError::BadName`]), not a built-in
/// method's name ([`ExternalSpecError::BuiltIn`]).
pub fn check_added_name(name: &str) -> Result<(), ExternalSpecError> {
    let ok_char = |c: char| c.is_ascii_alphanumeric() || "-_.".contains(c);
    if name.is_empty() || name.len() > 32 || !name.chars().all(ok_char) {
        return Err(ExternalSpecError::BadName(name.into()));
    }
    if METHOD_NAMES.contains(&name) {
        return Err(ExternalSpecError::BuiltIn(name.into()));
    }
    Ok(())
}

/// One frame's estimate from an external.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalEstimate {
    /// Speed (m/s), finite, ≥ 0.
    pub speed_m_s: f64,
    /// Velocity in the radar frame (m/s), when given.
    pub velocity_m_s: Option<[f64; 3]>,
    /// The external's standard deviation of its speed (m/s), when given.
    pub sigma_speed_m_s: Option<f64>,
}

/// Where an external's output breaks the contract (1-based line of stdout).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}{}: {msg}", column.as_ref().map_or(String::new(), |c| format!(", column {c}")))]
pub(crate) struct Malformed {
    /// 1-based line.
    pub line: usize,
    /// Column name, when one field is at fault.
    pub column: Option<String>,
    /// What is wrong.
    pub msg: String,
}

/// Why an external gave nothing for a scene (the status of each of its frames).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum ExternalFailure {
    /// The capture could not be written.
    #[error("external capture failed: {0}")]
    Capture(String),
    /// `sh` could not be started, or waiting on it failed.
    #[error("external failed: {0}")]
    Os(String),
    /// Non-zero exit status or a signal.
    #[error("external failed: {how}{}", last_stderr.as_ref().map_or(" (stderr empty)".to_string(), |l| format!(": {l}")))]
    Exit {
        /// `exit N` or `signal N`.
        how: String,
        /// Last non-blank stderr line, shortened.
        last_stderr: Option<String>,
    },
    /// Ran longer than the timeout.
    #[error("external timed out after {timeout_s} s (process group killed)")]
    Timeout {
        /// The limit (s).
        timeout_s: f64,
    },
    /// Stdout breaks the CSV contract.
    #[error("external malformed output: stdout {0}")]
    Malformed(Malformed),
    /// Stdout is longer than any sensible CSV.
    #[error("external malformed output: stdout exceeds {0} bytes")]
    TooLong(usize),
}

fn bad(line: usize, column: Option<&str>, msg: String) -> Malformed {
    Malformed {
        line,
        column: column.map(str::to_string),
        msg,
    }
}

/// Parse an external's stdout for a scene of `frames` frames (contract in the module doc).
pub(crate) fn parse_output(
    text: &str,
    frames: u64,
) -> Result<BTreeMap<u64, ExternalEstimate>, Malformed> {
    let mut lines = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((hline, header)) = lines.next() else {
        return Err(bad(
            1,
            None,
            format!("no header line (expected `{HEADER_SPEED}` or `{HEADER_VELOCITY}`)"),
        ));
    };
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let with_sigma = columns.last() == Some(&SIGMA_COLUMN) && columns.len() > 2;
    let base = columns[..columns.len() - usize::from(with_sigma)].join(",");
    let with_velocity = match base.as_str() {
        HEADER_SPEED => false,
        HEADER_VELOCITY => true,
        _ => {
            return Err(bad(
                hline,
                None,
                format!(
                    "header `{}` is neither `{HEADER_SPEED}` nor `{HEADER_VELOCITY}` (either may end in `,{SIGMA_COLUMN}`)",
                    shorten(header)
                ),
            ));
        }
    };
    let mut out = BTreeMap::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != columns.len() {
            return Err(bad(
                n,
                None,
                format!(
                    "{} fields, the header has {} (`{}`)",
                    fields.len(),
                    columns.len(),
                    shorten(line)
                ),
            ));
        }
        let frame: u64 = fields[0].parse().map_err(|_| {
            bad(
                n,
                Some("frame"),
                format!("'{}' is not a frame index", shorten(fields[0])),
            )
        })?;
        if frame >= frames {
            return Err(bad(
                n,
                Some("frame"),
                format!("frame {frame} is beyond the scene's {frames} frames"),
            ));
        }
        let speed = fields[1]
            .parse::<f64>()
            .ok()
            .filter(|s| s.is_finite() && *s >= 0.0)
            .ok_or_else(|| {
                bad(
                    n,
                    Some("speed_m_s"),
                    format!("'{}' is not a finite speed ≥ 0", shorten(fields[1])),
                )
            })?;
        let sigma = if with_sigma {
            let f = fields[fields.len() - 1];
            if f.is_empty() {
                None
            } else {
                Some(
                    f.parse::<f64>()
                        .ok()
                        .filter(|s| s.is_finite() && *s >= 0.0)
                        .ok_or_else(|| {
                            bad(
                                n,
                                Some(SIGMA_COLUMN),
                                format!("'{}' is not a finite σ ≥ 0", shorten(f)),
                            )
                        })?,
                )
            }
        } else {
            None
        };
        let vel_fields = &fields[2..fields.len() - usize::from(with_sigma)];
        let velocity = if with_velocity && vel_fields.iter().any(|f| !f.is_empty()) {
            let mut v = [0.0; 3];
            for (k, name) in ["vx_m_s", "vy_m_s", "vz_m_s"].iter().enumerate() {
                v[k] = fields[2 + k]
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        bad(
                            n,
                            Some(name),
                            format!(
                                "'{}' is not a finite velocity (give all three or none)",
                                shorten(fields[2 + k])
                            ),
                        )
                    })?;
            }
            Some(v)
        } else {
            None
        };
        let est = ExternalEstimate {
            speed_m_s: speed,
            velocity_m_s: velocity,
            sigma_speed_m_s: sigma,
        };
        if out.insert(frame, est).is_some() {
            return Err(bad(
                n,
                Some("frame"),
                format!("frame {frame} is given twice"),
            ));
        }
    }
    Ok(out)
}

/// At most 60 characters of untrusted text, for messages.
fn shorten(s: &str) -> String {
    let mut t: String = s.chars().take(60).collect();
    if t.len() < s.len() {
        t.push('…');
    }
    t
}

/// What a finished program left.
struct Finished {
    status: ExitStatus,
    stdout: Vec<u8>,
    stderr_tail: Vec<u8>,
}

/// Kill the process group `pgid` (the program and everything it started that stayed in its
/// group) and every process that still carries its `token` (see [`crate::cleanup`]).
fn kill_group(pgid: u32, token: &str) -> bool {
    crate::cleanup::kill_external(pgid, token)
}

/// Read a pipe to its end on a thread; the receiver gets (bytes, overflowed).
fn drain<R: Read + Send + 'static>(
    mut r: R,
    cap: usize,
    keep_tail: bool,
) -> mpsc::Receiver<(Vec<u8>, bool)> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        let mut chunk = [0u8; 8192];
        let mut overflow = false;
        loop {
            match r.read(&mut chunk) {
                Ok(0) => break,
                Ok(k) => {
                    if buf.len() + k > cap {
                        overflow = true;
                        if keep_tail {
                            buf.extend_from_slice(&chunk[..k]);
                            let cut = buf.len().saturating_sub(cap);
                            buf.drain(..cut);
                        }
                    } else {
                        buf.extend_from_slice(&chunk[..k]);
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(_) => break,
            }
        }
        let _ = tx.send((buf, overflow));
    });
    rx
}

/// Wait for `child` up to `timeout`; on timeout kill its group and reap it (`None`).
fn wait_or_kill(
    child: &mut Child,
    token: &str,
    timeout: Duration,
) -> Result<Option<ExitStatus>, String> {
    let start = Instant::now();
    let mut nap = Duration::from_millis(1);
    loop {
        if let Some(st) = child
            .try_wait()
            .map_err(|e| format!("waiting for sh: {e}"))?
        {
            return Ok(Some(st));
        }
        let elapsed = start.elapsed();
        if elapsed >= timeout {
            if !kill_group(child.id(), token) {
                let _ = child.kill();
            }
            child.wait().map_err(|e| format!("reaping sh: {e}"))?;
            return Ok(None);
        }
        std::thread::sleep(nap.min(timeout - elapsed));
        nap = (nap * 2).min(Duration::from_millis(20));
    }
}

/// Run one external on a capture directory (contract in the module doc).
fn run_program(
    spec: &ExternalSpec,
    dir: &Path,
    timeout_s: f64,
) -> Result<Finished, ExternalFailure> {
    let timeout = Duration::try_from_secs_f64(timeout_s)
        .map_err(|e| ExternalFailure::Os(format!("timeout {timeout_s} s: {e}")))?;
    let token = crate::cleanup::new_token();
    let (mut child, _registration) = crate::cleanup::spawned_group(&token, || {
        Command::new("sh")
            .arg("-c")
            .arg(format!("{} \"$1\"", spec.command))
            .arg(&spec.name)
            .arg(dir)
            .env(CAPTURE_DIR_ENV, dir)
            .env(crate::cleanup::TOKEN_ENV, &token)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .process_group(0)
            .spawn()
    })
    .map_err(|e| ExternalFailure::Os(format!("cannot start sh: {e}")))?;
    let (Some(out), Some(err)) = (child.stdout.take(), child.stderr.take()) else {
        return Err(ExternalFailure::Os("no pipes to sh".into()));
    };
    let out_rx = drain(out, MAX_STDOUT_BYTES, false);
    let err_rx = drain(err, STDERR_TAIL_BYTES, true);
    let status = wait_or_kill(&mut child, &token, timeout).map_err(ExternalFailure::Os)?;
    // Anything the program left running in its group, or outside it with its token, goes with it.
    kill_group(child.id(), &token);
    let Some(status) = status else {
        return Err(ExternalFailure::Timeout { timeout_s });
    };
    let held = || {
        ExternalFailure::Os(
            "it exited but a process it started still holds stdout/stderr open".into(),
        )
    };
    let (stdout, overflow) = out_rx.recv_timeout(PIPE_GRACE).map_err(|_| held())?;
    let (stderr_tail, _) = err_rx.recv_timeout(PIPE_GRACE).map_err(|_| held())?;
    if overflow && status.success() {
        return Err(ExternalFailure::TooLong(MAX_STDOUT_BYTES));
    }
    Ok(Finished {
        status,
        stdout,
        stderr_tail,
    })
}

/// The last non-blank line of a stderr tail, shortened.
fn last_line(tail: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(tail);
    let line = text.lines().rev().map(str::trim).find(|l| !l.is_empty())?;
    let mut s: String = line.chars().take(MAX_STDERR_LINE_CHARS).collect();
    if s.len() < line.len() {
        s.push('…');
    }
    Some(s)
}

/// Run one external and interpret its output for a scene of `frames` frames.
pub(crate) fn run_external(
    spec: &ExternalSpec,
    dir: &Path,
    frames: u64,
    timeout_s: f64,
) -> Result<BTreeMap<u64, ExternalEstimate>, ExternalFailure> {
    let fin = run_program(spec, dir, timeout_s)?;
    if !fin.status.success() {
        let how = match (fin.status.code(), fin.status.signal()) {
            // `sh` reports a command killed by signal N as exit status 128 + N (POSIX 2.8.2).
            (Some(c), _) if (129..=128 + 64).contains(&c) => format!("signal {}", c - 128),
            (Some(c), _) => format!("exit {c}"),
            (None, Some(s)) => format!("signal {s}"),
            (None, None) => "abnormal end".into(),
        };
        return Err(ExternalFailure::Exit {
            how,
            last_stderr: last_line(&fin.stderr_tail),
        });
    }
    let text = std::str::from_utf8(&fin.stdout).map_err(|e| {
        let upto = &fin.stdout[..e.valid_up_to()];
        let line = 1 + upto.iter().filter(|&&b| b == b'\n').count();
        ExternalFailure::Malformed(bad(line, None, "not UTF-8 text".into()))
    })?;
    parse_output(text, frames).map_err(ExternalFailure::Malformed)
}

/// Write the scene's capture into a fresh temporary directory and remove everything a real
/// DCA1000 session would not give (truth, simulation metadata); the rest is made read-only.
fn truthless_capture(
    scene: &Scene,
    world: &SimWorld,
    frames: u64,
    seed: u64,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Result<TempCapture, ExternalFailure> {
    let fail = |e: String| ExternalFailure::Capture(e);
    // Registered so that an interruption removes it (a `TempDir` is only removed on drop).
    let (tmp, reg) = crate::cleanup::staged_tree_with(|| {
        tempfile::Builder::new()
            .prefix("egoradar-external-")
            .tempdir()
            .map(|t| {
                let p = t.path().to_path_buf();
                (t, p)
            })
    })
    .map_err(|e| fail(format!("temporary directory: {e}")))?;
    on_event(Progress::SceneStarted { frames });
    crate::capture::write_capture(scene, world, tmp.path(), frames, seed, &mut |_, _| {
        on_event(Progress::CaptureFrameDone)
    })
    .map_err(|e| fail(e.to_string()))?;
    for f in ["truth.csv", "truth_chirps.csv", "meta.json"] {
        let p = tmp.path().join(f);
        std::fs::remove_file(&p).map_err(|e| fail(format!("{}: {e}", p.display())))?;
    }
    for f in ["adc_data.bin", "radar.cfg", "imu.csv"] {
        let p = tmp.path().join(f);
        let set = std::fs::metadata(&p).and_then(|m| {
            let mut perm = m.permissions();
            perm.set_readonly(true);
            std::fs::set_permissions(&p, perm)
        });
        set.map_err(|e| fail(format!("{}: {e}", p.display())))?;
    }
    Ok(TempCapture {
        dir: tmp,
        _registration: reg,
    })
}

/// A truthless capture in a temporary directory, removed on drop and on interruption.
struct TempCapture {
    dir: tempfile::TempDir,
    _registration: crate::cleanup::Registration,
}

impl TempCapture {
    fn path(&self) -> &Path {
        self.dir.path()
    }
}

/// The rows of one external on one scene: the truth from the world, the estimate (or the
/// failure) from the program, the frame's SNR copied from the built-in rows.
fn rows_of(
    entry: &SuiteEntry,
    scene: &Scene,
    world: &SimWorld,
    frames: u64,
    name: &str,
    outcome: &Result<BTreeMap<u64, ExternalEstimate>, ExternalFailure>,
    builtin: &[ResultRow],
) -> Vec<ResultRow> {
    let cfg = world.radar_config();
    let platform = run::platform_name(scene);
    (0..frames)
        .map(|f| {
            let row = ResultRow::new(
                run::scene_tag(entry, scene, &platform),
                &world.frame_velocity(f),
                frame_mid_time_s(cfg, f),
                name,
                builtin.iter().find(|r| r.frame == f).and_then(|r| r.snr_db),
            );
            match outcome {
                Err(e) => row.with_reason(e),
                Ok(map) => match map.get(&f) {
                    None => row.with_reason(NO_ESTIMATE),
                    Some(e) => row.with_external(e),
                },
            }
        })
        .collect()
}

/// Run one scene: the built-in methods, then every external in order on one capture.
pub(crate) fn run_scene_with_externals(
    entry: &SuiteEntry,
    opts: &RunOptions,
    ext: &ExternalOptions,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Result<SceneRun, SceneFailure> {
    let scene = run::load(entry)?;
    let seed = opts.seed.unwrap_or(scene.spec.seed);
    let world = run::build_checked(entry, &scene, seed)?;
    let mut res = run::run_world(entry, &scene, &world, seed, opts, on_event)?;
    if ext.externals.is_empty() {
        return Ok(res);
    }
    let capture = truthless_capture(&scene, &world, res.frames, seed, on_event);
    let mut rows = Vec::new();
    for spec in &ext.externals {
        let started = Instant::now();
        let outcome = match &capture {
            Ok(dir) => run_external(spec, dir.path(), res.frames, ext.timeout_s),
            Err(e) => Err(e.clone()),
        };
        if outcome.is_ok() && res.frames > 0 {
            let per_frame_s = started.elapsed().as_secs_f64() / res.frames as f64;
            res.latency_s
                .extend((0..res.frames).map(|f| (spec.name.clone(), f, per_frame_s)));
        }
        rows.extend(rows_of(
            entry, &scene, &world, res.frames, &spec.name, &outcome, &res.rows,
        ));
    }
    drop(capture);
    res.rows.extend(rows);
    sort_rows(&mut res.rows);
    Ok(res)
}

/// Run every scene with its externals (scenes in parallel on the current rayon pool, each
/// scene's externals one after the other); results in suite order.
pub fn run_suite_with_externals(
    entries: &[SuiteEntry],
    opts: &RunOptions,
    ext: &ExternalOptions,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Vec<Result<SceneRun, SceneFailure>> {
    run::run_each(entries, on_event, &|e| {
        run_scene_with_externals(e, opts, ext, on_event)
    })
}

#[cfg(test)]
mod tests;
