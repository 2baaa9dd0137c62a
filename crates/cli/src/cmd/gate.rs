//! The gating flags shared by `bench` and `bench compare` (`--limits`, `--junit`, the
//! regression tolerance) and what they do with a run: check, compare, write `verdict.json`,
//! the JUnit file and the failures on stderr.

use crate::fail::bad_input;
use anyhow::Context;
use clap::Args;
use egoradar_bench::{
    BaselineVerdict, Known, Latencies, Limits, ResultRow, RowTruth, RunMeta, SceneTag, Tolerance,
    Verdict, evaluate_limits, read_csv, standard_tables,
};
use std::path::{Path, PathBuf};

/// `--limits`, `--junit` and the regression tolerance.
#[derive(Args, Clone, Debug)]
pub struct GateArgs {
    /// Limits file (TOML; docs/LIMITS.md): bounds per method and scene/category/group on MAE,
    /// p90, coverage, 2σ coverage and latency. The run exits 1 when one fails; report.md
    /// opens with the verdict table; verdict.json is written beside it.
    #[arg(long, value_name = "FILE.toml")]
    pub limits: Option<PathBuf>,
    /// Also write the verdict as JUnit XML (one test case per bound and per baseline
    /// comparison; failures carry the numbers).
    #[arg(long, value_name = "FILE.xml")]
    pub junit: Option<PathBuf>,
    /// Regression tolerance, absolute (mm/s): a regression is a ΔMAE whose whole 95 %
    /// interval lies above max(this, --tolerance-pct of the baseline's MAE).
    #[arg(long, value_name = "MM_S", default_value_t = 0.1)]
    pub tolerance_mm_s: f64,
    /// Regression tolerance, relative to the baseline's MAE over the paired frames (%).
    #[arg(long, value_name = "PCT", default_value_t = 5.0)]
    pub tolerance_pct: f64,
}

impl GateArgs {
    /// The tolerance, validated.
    pub fn tolerance(&self) -> anyhow::Result<Tolerance> {
        for (flag, v) in [
            ("--tolerance-mm-s", self.tolerance_mm_s),
            ("--tolerance-pct", self.tolerance_pct),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad_input(format!(
                    "{flag}: expected a finite number ≥ 0, got {v}"
                )));
            }
        }
        Ok(Tolerance {
            abs_m_s: self.tolerance_mm_s * 1e-3,
            rel: self.tolerance_pct / 100.0,
        })
    }
}

/// What a limits file may name, from the scenes about to run (`(scene, category, label,
/// platform)`), the run's methods and metadata.
pub fn known(
    scenes: &[(String, String, String, String)],
    methods: &[String],
    meta: &RunMeta,
) -> Known {
    // One truthless row per scene is enough for the table structure (groups depend on the
    // scene's identity, not on values).
    let rows: Vec<ResultRow> = scenes
        .iter()
        .map(|(s, c, l, p)| {
            let tag = SceneTag {
                scene: s,
                category: c,
                label: l,
                platform: p,
            };
            ResultRow::pending(
                tag,
                0,
                0.0,
                RowTruth::from_velocity([0.0, 0.0, 0.0]),
                "",
                None,
            )
        })
        .collect();
    let mut categories: Vec<String> = scenes.iter().map(|s| s.1.clone()).collect();
    categories.sort();
    categories.dedup();
    Known {
        methods: methods.to_vec(),
        scenes: scenes.iter().map(|s| s.0.clone()).collect(),
        categories,
        groups: Known::groups_of(&standard_tables(&rows, meta)),
    }
}

/// Parse the limits file, as bad input when it is wrong.
pub fn load_limits(path: &Path, known: &Known) -> anyhow::Result<Limits> {
    Ok(Limits::from_file(path, known)?)
}

/// A previous run's rows and metadata (`results.csv`, `run.json`).
pub fn load_run(dir: &Path) -> anyhow::Result<(Vec<ResultRow>, RunMeta)> {
    let p = dir.join("run.json");
    let text =
        std::fs::read_to_string(&p).map_err(|e| bad_input(format!("{}: {e}", p.display())))?;
    let meta: RunMeta =
        serde_json::from_str(&text).map_err(|e| bad_input(format!("{}: {e}", p.display())))?;
    let p = dir.join("results.csv");
    let f = std::fs::File::open(&p).map_err(|e| bad_input(format!("{}: {e}", p.display())))?;
    let rows = read_csv(f, &p.display().to_string()).map_err(bad_input)?;
    Ok((rows, meta))
}

/// The verdict of `rows`: limits checked, baseline compared.
pub fn verdict(
    limits: Option<&Limits>,
    baseline: Option<(&str, &[ResultRow])>,
    rows: &[ResultRow],
    meta: &RunMeta,
    latency: Option<&Latencies>,
    tol: Tolerance,
) -> Verdict {
    let tables = standard_tables(rows, meta);
    Verdict {
        limits_file: limits.map(|l| l.file.clone()),
        checks: limits.map_or_else(Vec::new, |l| evaluate_limits(l, rows, &tables, latency)),
        baseline: baseline.map(|(dir, base)| BaselineVerdict {
            dir: dir.to_string(),
            tolerance: tol,
            confidence: egoradar_bench::COMPARE_CONFIDENCE,
            resamples: egoradar_bench::DEFAULT_RESAMPLES,
            seed: egoradar_bench::COMPARE_SEED,
            comparisons: egoradar_bench::compare_runs(base, rows, &tables, tol),
        }),
    }
}

/// Write `text` to `path` whole or not at all (`.NAME.partial` beside it, renamed into place).
pub fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file name", path.display()))?;
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).with_context(|| d.display().to_string())?;
    }
    let tmp = path.with_file_name(format!(".{}.partial", name.to_string_lossy()));
    std::fs::write(&tmp, text).with_context(|| tmp.display().to_string())?;
    std::fs::rename(&tmp, path).with_context(|| path.display().to_string())?;
    Ok(())
}

/// Print the verdict's failures (and not-evaluated checks) on stderr, write the JUnit file;
/// an error naming the failures when the verdict fails.
pub fn conclude(v: &Verdict, junit: Option<&Path>) -> anyhow::Result<()> {
    if let Some(p) = junit {
        write_atomic(p, &egoradar_bench::render_junit(v))?;
    }
    for l in v.stderr_lines() {
        eprintln!("egoradar: {l}");
    }
    if v.pass() {
        return Ok(());
    }
    let failed: Vec<String> = v.failed().map(|c| c.bound.id()).collect();
    let reg: Vec<String> = v
        .regressions()
        .map(|c| format!("{} · {}", c.method, c.group))
        .collect();
    let mut parts = Vec::new();
    if !failed.is_empty() {
        parts.push(format!(
            "{} limit(s) failed: {}",
            failed.len(),
            failed.join("; ")
        ));
    }
    if !reg.is_empty() {
        parts.push(format!("{} regression(s): {}", reg.len(), reg.join("; ")));
    }
    anyhow::bail!("verdict FAIL — {}", parts.join(" — "))
}
