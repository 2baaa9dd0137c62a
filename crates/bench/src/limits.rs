//! Limits files (`bench --limits FILE.toml`): bounds per method and scope on MAE, p90,
//! coverage, 2σ coverage and latency, checked on a run's rows. User documentation:
//! `docs/LIMITS.md`.
//!
//! A file is a list of `[[limit]]` tables; each names one method, at most one scope (`scene`,
//! `category` or `group` = `"<table>/<group>"` of report.md; none = every frame of the run)
//! and one or more bounds. Every bound is one [`Check`]: pass, fail, or not evaluated with the
//! reason (2σ coverage while rows carry no σ, latency where none was measured, a scope with no
//! frames in this shard). Only failures fail a run.

use crate::metrics::stats;
use crate::report::Table;
use crate::results::ResultRow;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A limits file that cannot be used, located: `file:line:column: field: message`.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitsError {
    /// The limits file.
    pub file: String,
    /// 1-based line (0 when the file could not be read).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// The key at fault (`limit[2].mae_max_mm_s`), empty when none.
    pub field: String,
    /// What is wrong.
    pub msg: String,
}

impl std::fmt::Display for LimitsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}: ", self.file, self.line, self.column)?;
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        f.write_str(&self.msg)
    }
}

impl std::error::Error for LimitsError {}

/// The quantity a bound is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Mean absolute speed error over estimated frames (bound in mm/s, an upper bound).
    Mae,
    /// 90th percentile of the absolute speed error (mm/s, upper bound).
    P90,
    /// Fraction of frames with an estimate (lower bound).
    Coverage,
    /// Fraction of estimated frames whose |error| ≤ 2σ of the estimate's own σ (lower bound).
    Coverage2Sigma,
    /// Median per-frame latency (ms, upper bound): wall time, never in results.csv/report.md.
    Latency,
}

impl Metric {
    /// The key of the bound in a limits file.
    pub fn key(self) -> &'static str {
        match self {
            Metric::Mae => "mae_max_mm_s",
            Metric::P90 => "p90_max_mm_s",
            Metric::Coverage => "coverage_min",
            Metric::Coverage2Sigma => "coverage_2sigma_min",
            Metric::Latency => "latency_max_ms",
        }
    }
    /// Short human name.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Mae => "MAE",
            Metric::P90 => "p90",
            Metric::Coverage => "coverage",
            Metric::Coverage2Sigma => "2σ coverage",
            Metric::Latency => "latency",
        }
    }
    /// Unit of the bound and the measured value.
    pub fn unit(self) -> &'static str {
        match self {
            Metric::Mae | Metric::P90 => "mm/s",
            Metric::Coverage | Metric::Coverage2Sigma => "",
            Metric::Latency => "ms",
        }
    }
    /// True for an upper bound (measured ≤ bound passes), false for a lower bound.
    pub fn is_upper(self) -> bool {
        matches!(self, Metric::Mae | Metric::P90 | Metric::Latency)
    }
    /// `≤` or `≥`.
    pub fn op(self) -> &'static str {
        if self.is_upper() { "≤" } else { "≥" }
    }
    /// Whether the value depends on wall time (then it is kept out of report.md).
    pub fn is_timing(self) -> bool {
        self == Metric::Latency
    }
}

/// Which frames a limit is on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", content = "name", rename_all = "snake_case")]
pub enum Scope {
    /// Every frame of the run.
    All,
    /// One scene (file stem).
    Scene(String),
    /// One category (`speed`, `platform`, `reflectors`, `stress`, or a user's own).
    Category(String),
    /// One group of report.md, `"<table title>/<group name>"` (e.g. `Speed bands/Low`).
    Group(String),
}

impl std::fmt::Display for Scope {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Scope::All => f.write_str("all frames"),
            Scope::Scene(s) => write!(f, "scene {s}"),
            Scope::Category(s) => write!(f, "category {s}"),
            Scope::Group(s) => write!(f, "group {s}"),
        }
    }
}

/// One bound of one limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// Method it is on.
    pub method: String,
    /// Frames it is on.
    pub scope: Scope,
    /// Quantity.
    pub metric: Metric,
    /// The bound, in the metric's unit (mm/s, a fraction or ms).
    pub value: f64,
    /// Where it was written (1-based line).
    pub line: usize,
}

impl Bound {
    /// A stable identifier: `method · scope · key`.
    pub fn id(&self) -> String {
        format!("{} · {} · {}", self.method, self.scope, self.metric.key())
    }
    /// `MAE ≤ 20 mm/s`.
    pub fn describe(&self) -> String {
        format!(
            "{} {} {}",
            self.metric.label(),
            self.metric.op(),
            fmt_value(self.metric, self.value)
        )
    }
}

/// A value in its metric's unit, for messages: `20.00 mm/s`, `0.900`, `3.1 ms`.
pub(crate) fn fmt_value(metric: Metric, v: f64) -> String {
    match metric {
        Metric::Mae | Metric::P90 => format!("{v:.2} mm/s"),
        Metric::Coverage | Metric::Coverage2Sigma => format!("{v:.3}"),
        Metric::Latency => format!("{v:.2} ms"),
    }
}

/// A parsed limits file.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// The file, as given.
    pub file: String,
    /// Every bound, in file order (within a limit, in [`Metric`] order).
    pub bounds: Vec<Bound>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    #[serde(default)]
    limit: Vec<toml::Spanned<LimitSpec>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitSpec {
    method: String,
    scene: Option<String>,
    category: Option<String>,
    group: Option<String>,
    mae_max_mm_s: Option<f64>,
    p90_max_mm_s: Option<f64>,
    coverage_min: Option<f64>,
    coverage_2sigma_min: Option<f64>,
    latency_max_ms: Option<f64>,
}

/// 1-based (line, column) of a byte offset.
fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = &text[..pos];
    let line = 1 + before.matches('\n').count();
    let col = 1 + before
        .rfind('\n')
        .map_or(before.chars().count(), |i| before[i + 1..].chars().count());
    (line, col)
}

/// The names a limits file may refer to (from the suite about to run).
#[derive(Debug, Clone, Default)]
pub struct Known {
    /// Methods of the run, external ones included.
    pub methods: Vec<String>,
    /// Scene names.
    pub scenes: Vec<String>,
    /// Categories.
    pub categories: Vec<String>,
    /// Groups, `"<table>/<group>"`.
    pub groups: Vec<String>,
}

impl Known {
    /// The groups of report.md's tables as `"<table>/<group>"`.
    pub fn groups_of(tables: &[Table]) -> Vec<String> {
        tables
            .iter()
            .flat_map(|t| {
                t.groups
                    .iter()
                    .map(move |g| format!("{}/{}", t.title, g.name))
            })
            .collect()
    }
}

fn one_of(what: &str, name: &str, known: &[String]) -> Result<(), String> {
    if known.iter().any(|k| k == name) {
        return Ok(());
    }
    let mut list: Vec<&str> = known.iter().map(String::as_str).collect();
    list.sort_unstable();
    list.dedup();
    Err(format!(
        "unknown {what} '{name}' (this run has: {})",
        list.join(", ")
    ))
}

impl Limits {
    /// Parse and validate a limits file against the names of the run.
    pub fn parse(text: &str, file: &str, known: &Known) -> Result<Limits, LimitsError> {
        let err = |pos: usize, field: String, msg: String| {
            let (line, column) = line_col(text, pos);
            LimitsError {
                file: file.to_string(),
                line,
                column,
                field,
                msg,
            }
        };
        let spec: FileSpec = toml::from_str(text).map_err(|e| {
            let pos = e.span().map_or(0, |s| s.start);
            err(pos, String::new(), e.message().replace('\n', " "))
        })?;
        let mut bounds = Vec::new();
        for (i, sp) in spec.limit.iter().enumerate() {
            let pos = sp.span().start;
            let (line, _) = line_col(text, pos);
            let l = sp.get_ref();
            let field = |k: &str| format!("limit[{i}].{k}");
            one_of("method", &l.method, &known.methods)
                .map_err(|m| err(pos, field("method"), m))?;
            let scopes: Vec<(&str, &String)> = [
                ("scene", &l.scene),
                ("category", &l.category),
                ("group", &l.group),
            ]
            .into_iter()
            .filter_map(|(k, v)| v.as_ref().map(|v| (k, v)))
            .collect();
            let scope = match scopes.as_slice() {
                [] => Scope::All,
                [("scene", s)] => {
                    one_of("scene", s, &known.scenes).map_err(|m| err(pos, field("scene"), m))?;
                    Scope::Scene((*s).clone())
                }
                [("category", s)] => {
                    one_of("category", s, &known.categories)
                        .map_err(|m| err(pos, field("category"), m))?;
                    Scope::Category((*s).clone())
                }
                [(_, s)] => {
                    one_of("group", s, &known.groups).map_err(|m| err(pos, field("group"), m))?;
                    Scope::Group((*s).clone())
                }
                _ => {
                    return Err(err(
                        pos,
                        field(scopes[1].0),
                        "give at most one of scene, category, group".into(),
                    ));
                }
            };
            let given = [
                (Metric::Mae, l.mae_max_mm_s),
                (Metric::P90, l.p90_max_mm_s),
                (Metric::Coverage, l.coverage_min),
                (Metric::Coverage2Sigma, l.coverage_2sigma_min),
                (Metric::Latency, l.latency_max_ms),
            ];
            let mut any = false;
            for (metric, v) in given {
                let Some(v) = v else { continue };
                any = true;
                let ok = match metric {
                    Metric::Coverage | Metric::Coverage2Sigma => (0.0..=1.0).contains(&v),
                    _ => v.is_finite() && v > 0.0,
                };
                if !ok {
                    let want = match metric {
                        Metric::Coverage | Metric::Coverage2Sigma => "a fraction in [0, 1]",
                        _ => "a finite number > 0",
                    };
                    return Err(err(pos, field(metric.key()), format!("{v} is not {want}")));
                }
                bounds.push(Bound {
                    method: l.method.clone(),
                    scope: scope.clone(),
                    metric,
                    value: v,
                    line,
                });
            }
            if !any {
                return Err(err(
                    pos,
                    format!("limit[{i}]"),
                    "no bound (give mae_max_mm_s, p90_max_mm_s, coverage_min, coverage_2sigma_min or latency_max_ms)".into(),
                ));
            }
        }
        if bounds.is_empty() {
            return Err(err(0, String::new(), "no [[limit]] table".into()));
        }
        Ok(Limits {
            file: file.to_string(),
            bounds,
        })
    }

    /// Read and parse a limits file.
    pub fn from_file(path: &std::path::Path, known: &Known) -> Result<Limits, LimitsError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| LimitsError {
            file: file.clone(),
            line: 0,
            column: 0,
            field: String::new(),
            msg: e.to_string(),
        })?;
        Limits::parse(&text, &file, known)
    }
}

/// Per-frame latency of each method (s), keyed by (scene, frame, method). Wall time: it
/// differs between runs, so it enters verdict.json and the JUnit file, never results.csv or
/// report.md.
pub type Latencies = BTreeMap<(String, u64, String), f64>;

/// Outcome of one check.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Within the bound.
    Pass,
    /// Past the bound.
    Fail,
    /// Could not be evaluated (the reason is in the check's note).
    NotEvaluated,
}

/// One bound checked on a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// The bound.
    pub bound: Bound,
    /// Outcome.
    pub status: Status,
    /// Measured value in the metric's unit, when there is one.
    pub measured: Option<f64>,
    /// Frames of the method in the scope.
    pub frames: usize,
    /// Of which estimated.
    pub estimated: usize,
    /// How the value was obtained, or why it was not.
    pub note: String,
}

impl Check {
    /// One line for stderr and JUnit: `FAIL radartrack · group Platforms/UAV · mae_max_mm_s:
    /// MAE 45.12 mm/s > bound 15.00 mm/s (30 frames, 30 estimated)`.
    pub fn line(&self) -> String {
        let tag = match self.status {
            Status::Pass => "pass",
            Status::Fail => "FAIL",
            Status::NotEvaluated => "not evaluated",
        };
        let b = &self.bound;
        let measured = match self.measured {
            Some(v) => {
                let rel = match (self.status == Status::Fail, b.metric.is_upper()) {
                    (true, true) => ">",
                    (true, false) => "<",
                    (false, true) => "≤",
                    (false, false) => "≥",
                };
                format!(
                    "{} {} {rel} bound {}",
                    b.metric.label(),
                    fmt_value(b.metric, v),
                    fmt_value(b.metric, b.value)
                )
            }
            None => format!("{} (measured: none)", b.describe()),
        };
        format!(
            "{tag} {}: {measured} ({} frames, {} estimated{}{})",
            b.id(),
            self.frames,
            self.estimated,
            if self.note.is_empty() { "" } else { "; " },
            self.note
        )
    }
}

/// σ of a row's estimate (m/s), for the 2σ coverage: the method's own `sigma_speed_m_s`
/// (absent for externals that give none, where the check says so).
fn row_sigma_m_s(row: &ResultRow) -> Option<f64> {
    row.sigma_speed_m_s.filter(|s| s.is_finite() && *s > 0.0)
}

/// Fraction of the rows with an estimate and a σ whose |error| ≤ 2σ, and how many had both.
/// The error is against what the method estimated (`ResultRow::estimand_abs_error_m_s`: the
/// horizontal speed when it reports v_z as not observed), as in the report's calibration.
pub(crate) fn coverage_2sigma<'a>(
    rows: impl IntoIterator<Item = &'a ResultRow>,
    sigma_m_s: impl Fn(&ResultRow) -> Option<f64>,
) -> (Option<f64>, usize) {
    let (mut n, mut inside) = (0usize, 0usize);
    for r in rows {
        if let (Some(e), Some(s)) = (r.estimand_abs_error_m_s(), sigma_m_s(r)) {
            n += 1;
            if e <= 2.0 * s {
                inside += 1;
            }
        }
    }
    ((n > 0).then(|| inside as f64 / n as f64), n)
}

fn in_scope<'a>(scope: &Scope, tables: &'a [Table]) -> Box<dyn Fn(&ResultRow) -> bool + 'a> {
    match scope {
        Scope::All => Box::new(|_| true),
        Scope::Scene(s) => {
            let s = s.clone();
            Box::new(move |r| r.scene == s)
        }
        Scope::Category(c) => {
            let c = c.clone();
            Box::new(move |r| r.category == c)
        }
        Scope::Group(name) => {
            let g = tables.iter().find_map(|t| {
                t.groups
                    .iter()
                    .find(|g| format!("{}/{}", t.title, g.name) == *name)
            });
            match g {
                Some(g) => Box::new(move |r| (g.filter)(r)),
                None => Box::new(|_| false),
            }
        }
    }
}

/// Check every bound on the rows (`tables`: report.md's, for group scopes; `latency`: per-frame
/// wall times, `None` when none were measured).
pub fn evaluate(
    limits: &Limits,
    rows: &[ResultRow],
    tables: &[Table],
    latency: Option<&Latencies>,
) -> Vec<Check> {
    limits
        .bounds
        .iter()
        .map(|b| {
            let keep = in_scope(&b.scope, tables);
            let mine: Vec<&ResultRow> = rows
                .iter()
                .filter(|r| r.method == b.method && keep(r))
                .collect();
            let st = stats(mine.iter().copied());
            let mut check = Check {
                bound: b.clone(),
                status: Status::NotEvaluated,
                measured: None,
                frames: st.frames,
                estimated: st.estimated,
                note: String::new(),
            };
            if st.frames == 0 {
                check.note = "no frames of this method in this scope in the run (a shard?)".into();
                return check;
            }
            let measured = match b.metric {
                Metric::Mae | Metric::P90 => {
                    let v = if b.metric == Metric::Mae {
                        st.mae_m_s
                    } else {
                        st.p90_m_s
                    };
                    if v.is_none() {
                        check.status = Status::Fail;
                        check.note = "no frame estimated".into();
                        return check;
                    }
                    v.map(|x| x * 1e3)
                }
                Metric::Coverage => Some(st.coverage()),
                Metric::Coverage2Sigma => {
                    let (v, n) = coverage_2sigma(mine.iter().copied(), row_sigma_m_s);
                    if v.is_none() {
                        check.note = if st.estimated == 0 {
                            "no frame estimated".into()
                        } else {
                            "rows carry no σ (no sigma_speed_m_s)".into()
                        };
                        return check;
                    }
                    check.note = format!("{n} estimated frames with a σ");
                    v
                }
                Metric::Latency => {
                    let Some(lat) = latency else {
                        check.note = "no latency measured (bench compare/merge read files; latency exists only in a live run)".into();
                        return check;
                    };
                    let mut v: Vec<f64> = mine
                        .iter()
                        .filter_map(|r| lat.get(&(r.scene.clone(), r.frame, r.method.clone())))
                        .map(|s| s * 1e3)
                        .collect();
                    if v.is_empty() {
                        check.note = "no latency measured for these frames".into();
                        return check;
                    }
                    v.sort_by(f64::total_cmp);
                    let p90 = crate::metrics::percentile_sorted(&v, 0.9).unwrap_or(f64::NAN);
                    check.note = format!(
                        "median of {} per-frame wall times, p90 {p90:.2} ms; machine-dependent, kept out of report.md",
                        v.len()
                    );
                    crate::metrics::percentile_sorted(&v, 0.5)
                }
            };
            check.measured = measured;
            if let Some(v) = measured {
                let pass = if b.metric.is_upper() {
                    v <= b.value
                } else {
                    v >= b.value
                };
                check.status = if pass { Status::Pass } else { Status::Fail };
            }
            check
        })
        .collect()
}

#[cfg(test)]
mod tests;
