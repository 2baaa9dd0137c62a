//! Breaking points (`egoradar stress SCENE --method NAME --vary P --until 'mae > 5 mm/s'`): a
//! seeded bisection over one scene parameter for the value where a method crosses a limit.
//!
//! Scene variation is [`crate::sweep::apply`] (the sweep's parameters); a probe runs the varied
//! scene through [`crate::external::run_scene_with_externals`], so externals work as in
//! `bench`. Every probe uses the same seed: the noise is common to all probes, so the metric
//! changes with the parameter, not with the draw.
//!
//! **Decision rule of a probe.** Each condition is a mean of a per-frame quantity against a
//! constant: MAE → |e| vs the threshold; RMSE → e² vs its square; p90 (median) → the fraction
//! of estimated frames with |e| above the threshold vs 0.1 (0.5) — `p_q > x ⇔ P(|e| > x) >
//! 1 − q`; coverage → the fraction of frames estimated. A probe runs `min_frames` frames; when
//! the 95 % paired bootstrap interval ([`crate::bootstrap::paired_mean_diff`], 2000 resamples)
//! of that mean minus the constant contains 0, it is rerun with twice the frames, up to
//! `max_frames` (or the scene's length). A probe still undecided there is classified by its
//! point estimate and marked undecided, and the crossing's uncertainty is widened to include it.
//! Error metrics are over the estimated frames, so a method that estimates only a lucky few
//! frames would look good: for an error metric a probe where fewer than [`MIN_COVERAGE`] of the
//! frames are estimated counts as broken (decided, whatever the errors).
//!
//! **Search.** Both ends of the range are probed; they must disagree (else: no crossing in the
//! range). Then the bracket [holds, breaks] is halved until it is no wider than the resolution
//! (integers: adjacent). The estimate interpolates the metric linearly between the bracket's
//! ends where the metric crosses the threshold between them, else (the broken end broken by
//! coverage alone, or undecided) it is the bracket's middle; its uncertainty is the bracket
//! joined with every undecided probe.

use crate::bootstrap::{DEFAULT_RESAMPLES, paired_mean_diff};
use crate::external::{ExternalOptions, run_scene_with_externals};
use crate::metrics::stats;
use crate::results::ResultRow;
use crate::run::{Progress, RunOptions};
use crate::suite::SuiteEntry;
use crate::sweep::{SnrBase, SweepParam, apply};
use serde::Serialize;

/// Confidence of a probe's decision interval.
pub(crate) const CONFIDENCE: f64 = 0.95;
/// For an error metric, a probe estimating fewer than this fraction of its frames is broken.
pub const MIN_COVERAGE: f64 = 0.5;

/// What a stress search fails on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StressError {
    /// A bad `--until`, `--range`, `--vary` or rule.
    #[error("{flag}: {msg}")]
    Spec {
        /// The flag.
        flag: String,
        /// What is wrong.
        msg: String,
    },
    /// A probe's scene could not be made or run.
    #[error("probe {param}={value}: {msg}")]
    Probe {
        /// Parameter.
        param: String,
        /// Value.
        value: f64,
        /// Why.
        msg: String,
    },
}

fn spec(flag: &str, msg: impl Into<String>) -> StressError {
    StressError::Spec {
        flag: flag.into(),
        msg: msg.into(),
    }
}

/// The quantity of a `--until` condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StressMetric {
    /// Mean absolute error (m/s).
    Mae,
    /// Median absolute error (m/s).
    Median,
    /// 90th percentile of the absolute error (m/s).
    P90,
    /// Root-mean-square error (m/s).
    Rmse,
    /// Fraction of frames estimated.
    Coverage,
}

impl StressMetric {
    fn name(self) -> &'static str {
        match self {
            StressMetric::Mae => "mae",
            StressMetric::Median => "median",
            StressMetric::P90 => "p90",
            StressMetric::Rmse => "rmse",
            StressMetric::Coverage => "coverage",
        }
    }
    /// True for the error metrics (m/s).
    pub fn is_error(self) -> bool {
        self != StressMetric::Coverage
    }
}

/// A parsed `--until` condition: the method is "broken" where it holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Until {
    /// Quantity.
    pub metric: StressMetric,
    /// True for `>`/`>=` (broken above the threshold), false for `<`/`<=`.
    pub above: bool,
    /// Threshold in SI (m/s) or as a fraction.
    pub threshold: f64,
    /// The condition as written.
    pub text: String,
}

/// Parse `METRIC OP VALUE [UNIT]`: metric `mae|median|p90|rmse|coverage`, op `>`, `>=`, `<`,
/// `<=`, unit `m/s`, `cm/s`, `mm/s`, `um/s` for errors (required), none or `%` for coverage.
pub fn parse_until(s: &str) -> Result<Until, StressError> {
    let flag = "--until";
    let t = s.trim();
    let ops = [">=", "<=", ">", "<"];
    let (pos, op) = ops
        .iter()
        .filter_map(|op| t.find(op).map(|p| (p, *op)))
        .min_by_key(|(p, op)| (*p, std::cmp::Reverse(op.len())))
        .ok_or_else(|| {
            spec(
                flag,
                format!("'{s}': expected METRIC OP VALUE [UNIT], e.g. 'mae > 5 mm/s'"),
            )
        })?;
    let name = t[..pos].trim();
    let rest = t[pos + op.len()..].trim();
    let metric = match name {
        "mae" => StressMetric::Mae,
        "median" => StressMetric::Median,
        "p90" => StressMetric::P90,
        "rmse" => StressMetric::Rmse,
        "coverage" => StressMetric::Coverage,
        _ => {
            return Err(spec(
                flag,
                format!("'{name}': metric must be mae, median, p90, rmse or coverage"),
            ));
        }
    };
    let split = rest
        .find(|c: char| !(c.is_ascii_digit() || ".eE+-".contains(c)))
        .unwrap_or(rest.len());
    let (num, unit) = (rest[..split].trim(), rest[split..].trim());
    let v: f64 = num
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| spec(flag, format!("'{num}' is not a finite number")))?;
    let threshold = if metric.is_error() {
        let scale = match unit {
            "m/s" => 1.0,
            "cm/s" => 1e-2,
            "mm/s" => 1e-3,
            "um/s" | "µm/s" => 1e-6,
            _ => {
                return Err(spec(
                    flag,
                    format!("'{unit}': an error threshold needs a unit: m/s, cm/s, mm/s or um/s"),
                ));
            }
        };
        if v <= 0.0 {
            return Err(spec(flag, "an error threshold must be > 0"));
        }
        v * scale
    } else {
        let f = match unit {
            "" => v,
            "%" => v / 100.0,
            _ => return Err(spec(flag, format!("'{unit}': coverage takes no unit or %"))),
        };
        if !(0.0..=1.0).contains(&f) {
            return Err(spec(flag, format!("coverage {f} is not in [0, 1]")));
        }
        f
    };
    Ok(Until {
        metric,
        above: op.starts_with('>'),
        threshold,
        text: t.to_string(),
    })
}

/// A probe's classification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Decision {
    /// The condition holds beyond chance: the method is broken here.
    Broken,
    /// The condition fails beyond chance: the method holds here.
    Holds,
    /// The interval straddles the threshold.
    Undecided,
}

/// What one run of a probe's frames says.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbeStats {
    /// Frames of the method.
    pub frames: usize,
    /// Of which estimated.
    pub estimated: usize,
    /// The metric (m/s, or a fraction).
    pub metric: Option<f64>,
    /// 95 % interval of the metric itself, where it follows from the decision interval (MAE,
    /// RMSE).
    pub metric_ci: Option<(f64, f64)>,
    /// Classification.
    pub decision: Decision,
    /// Whether the point estimate says broken (used when undecided).
    pub broken_by_estimate: bool,
}

/// Classify the rows of one method at one probe (rule in the module doc).
pub(crate) fn decide(rows: &[&ResultRow], until: &Until, seed: u64) -> ProbeStats {
    let st = stats(rows.iter().copied());
    let errs: Vec<f64> = rows.iter().filter_map(|r| r.abs_error_m_s()).collect();
    let thr = until.threshold;
    let metric = match until.metric {
        StressMetric::Mae => st.mae_m_s,
        StressMetric::Median => st.median_m_s,
        StressMetric::P90 => st.p90_m_s,
        StressMetric::Rmse => st.rmse_m_s,
        StressMetric::Coverage => Some(st.coverage()),
    };
    // The per-frame quantity x_i and the constant its mean is compared with.
    let (x, c): (Vec<f64>, f64) = match until.metric {
        StressMetric::Mae => (errs.clone(), thr),
        StressMetric::Rmse => (errs.iter().map(|e| e * e).collect(), thr * thr),
        StressMetric::P90 | StressMetric::Median => {
            let q = if until.metric == StressMetric::P90 {
                0.9
            } else {
                0.5
            };
            (
                errs.iter().map(|&e| f64::from(u8::from(e > thr))).collect(),
                1.0 - q,
            )
        }
        StressMetric::Coverage => (
            rows.iter()
                .map(|r| f64::from(u8::from(r.speed_m_s.is_some())))
                .collect(),
            thr,
        ),
    };
    let broken_by_estimate = match metric {
        Some(m) => {
            if until.above {
                m > thr
            } else {
                m < thr
            }
        }
        // No estimate at all: an error metric is "infinite".
        None => until.above,
    };
    let consts = vec![c; x.len()];
    let ci = paired_mean_diff(&x, &consts, DEFAULT_RESAMPLES, CONFIDENCE, seed);
    let starved = until.metric.is_error() && st.coverage() < MIN_COVERAGE;
    let broken_by_estimate = broken_by_estimate || (starved && until.above);
    let decision = match ci {
        _ if starved => {
            if until.above {
                Decision::Broken
            } else {
                Decision::Holds
            }
        }
        None => {
            if metric.is_none() && until.metric.is_error() {
                if until.above {
                    Decision::Broken
                } else {
                    Decision::Holds
                }
            } else {
                Decision::Undecided
            }
        }
        Some(ci) => {
            let (above_c, below_c) = (ci.lo > 0.0, ci.hi < 0.0);
            match (until.above, above_c, below_c) {
                (true, true, _) | (false, _, true) => Decision::Broken,
                (true, _, true) | (false, true, _) => Decision::Holds,
                _ => Decision::Undecided,
            }
        }
    };
    let metric_ci = ci.and_then(|ci| match until.metric {
        StressMetric::Mae => Some((thr + ci.lo, thr + ci.hi)),
        StressMetric::Rmse => Some((
            (thr * thr + ci.lo).max(0.0).sqrt(),
            (thr * thr + ci.hi).max(0.0).sqrt(),
        )),
        _ => None,
    });
    ProbeStats {
        frames: st.frames,
        estimated: st.estimated,
        metric,
        metric_ci,
        decision,
        broken_by_estimate,
    }
}

/// Frames per probe: start with `min`, double while undecided, stop at `max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FrameRule {
    /// Frames of a probe's first run.
    pub min: u64,
    /// Most frames of a probe.
    pub max: u64,
}

/// One probe of the search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Probe {
    /// 1-based order in the search.
    pub order: usize,
    /// Parameter value.
    pub value: f64,
    /// Runs made (1 + doublings).
    pub runs: usize,
    /// Frames simulated over all its runs.
    pub frames_simulated: u64,
    /// The last run's statistics.
    pub stats: ProbeStats,
    /// Broken (after the undecided fallback).
    pub broken: bool,
}

/// Where the search ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Crossing {
    /// The method crosses the limit inside the range.
    Found {
        /// The probe nearest the crossing where it still holds.
        holds_at: f64,
        /// The probe nearest the crossing where it is broken.
        breaks_at: f64,
        /// Linear interpolation of the metric between them.
        estimate: f64,
        /// Bracket joined with every undecided probe: [lo, hi].
        uncertainty: (f64, f64),
    },
    /// Both ends agree.
    NoCrossing {
        /// Whether the method is broken at both ends (else it holds at both).
        broken_at_both_ends: bool,
    },
}

/// A search range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// One end.
    pub lo: f64,
    /// The other.
    pub hi: f64,
    /// Stop when the bracket is no wider.
    pub resolution: f64,
    /// Integer parameter (`movers`): probe integers only.
    pub integer: bool,
}

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StressOutcome {
    /// Every probe, in order.
    pub probes: Vec<Probe>,
    /// The answer.
    pub crossing: Crossing,
}

/// Run the bisection. `run(value, frames)` gives the method's rows at `value` over the first
/// `frames` frames (fewer when the scene is shorter).
pub fn search<E>(
    range: Range,
    until: &Until,
    rule: FrameRule,
    seed: u64,
    run: &mut dyn FnMut(f64, u64) -> Result<Vec<ResultRow>, E>,
) -> Result<StressOutcome, E> {
    let mut probes: Vec<Probe> = Vec::new();
    let mut probe = |value: f64, probes: &mut Vec<Probe>| -> Result<bool, E> {
        let mut n = rule.min.max(1);
        let (mut runs, mut simulated) = (0, 0);
        let st = loop {
            let rows = run(value, n)?;
            runs += 1;
            let refs: Vec<&ResultRow> = rows.iter().collect();
            let st = decide(&refs, until, seed);
            simulated += st.frames as u64;
            let short = (st.frames as u64) < n;
            if st.decision != Decision::Undecided || n >= rule.max || short {
                break st;
            }
            n = (2 * n).min(rule.max);
        };
        let broken = match st.decision {
            Decision::Broken => true,
            Decision::Holds => false,
            Decision::Undecided => st.broken_by_estimate,
        };
        probes.push(Probe {
            order: probes.len() + 1,
            value,
            runs,
            frames_simulated: simulated,
            stats: st,
            broken,
        });
        Ok(broken)
    };
    let (lo, hi) = if range.integer {
        (range.lo.round(), range.hi.round())
    } else {
        (range.lo, range.hi)
    };
    let b_lo = probe(lo, &mut probes)?;
    let b_hi = probe(hi, &mut probes)?;
    if b_lo == b_hi {
        return Ok(StressOutcome {
            probes,
            crossing: Crossing::NoCrossing {
                broken_at_both_ends: b_lo,
            },
        });
    }
    let (mut good, mut bad) = if b_lo { (hi, lo) } else { (lo, hi) };
    loop {
        let width = (bad - good).abs();
        let done = if range.integer {
            width <= 1.0
        } else {
            width <= range.resolution
        };
        if done {
            break;
        }
        let mut mid = 0.5 * (good + bad);
        if range.integer {
            mid = mid.floor();
            if mid == good.min(bad) {
                mid += 1.0;
            }
        }
        if probe(mid, &mut probes)? {
            bad = mid;
        } else {
            good = mid;
        }
    }
    let at = |v: f64| probes.iter().rev().find(|p| p.value == v);
    let (pg, pb) = (at(good), at(bad));
    // Interpolate only where the metric itself crosses the threshold between the ends; a bad
    // end broken by coverage alone (its few estimates may be fine) gives no slope: midway.
    let beyond = |m: f64| {
        if until.above {
            m > until.threshold
        } else {
            m < until.threshold
        }
    };
    let estimate = match (
        pg.and_then(|p| p.stats.metric),
        pb.and_then(|p| p.stats.metric),
    ) {
        (Some(mg), Some(mb)) if beyond(mb) && !beyond(mg) && !range.integer => {
            let f = ((until.threshold - mg) / (mb - mg)).clamp(0.0, 1.0);
            good + f * (bad - good)
        }
        _ => 0.5 * (good + bad),
    };
    let mut u = (good.min(bad), good.max(bad));
    for p in probes
        .iter()
        .filter(|p| p.stats.decision == Decision::Undecided)
    {
        u = (u.0.min(p.value), u.1.max(p.value));
    }
    Ok(StressOutcome {
        probes,
        crossing: Crossing::Found {
            holds_at: good,
            breaks_at: bad,
            estimate,
            uncertainty: u,
        },
    })
}

/// `--vary` names: the sweep's parameters (`movers` = `dynamic`).
pub fn parse_param(s: &str) -> Result<SweepParam, StressError> {
    Ok(match s {
        "snr_db" | "snr-db" => SweepParam::SnrDb,
        "speed_m_s" | "speed" => SweepParam::Speed,
        "heading_deg" | "heading-deg" => SweepParam::HeadingDeg,
        "movers" | "dynamic" => SweepParam::Dynamic,
        _ => {
            return Err(spec(
                "--vary",
                format!("'{s}': expected snr_db, speed_m_s, heading_deg or movers"),
            ));
        }
    })
}

/// Default range and resolution of a parameter.
pub fn default_range(p: SweepParam) -> Range {
    let (lo, hi, resolution, integer) = match p {
        SweepParam::SnrDb => (-30.0, 40.0, 0.25, false),
        SweepParam::Speed => (0.005, 2.0, 0.002, false),
        SweepParam::HeadingDeg => (0.0, 80.0, 0.5, false),
        SweepParam::Dynamic => (0.0, 10.0, 1.0, true),
    };
    Range {
        lo,
        hi,
        resolution,
        integer,
    }
}

/// The scene of one probe: the template with `param = value` (named `param=value`).
pub fn probe_entry(
    template: &SuiteEntry,
    param: SweepParam,
    value: f64,
    snr: SnrBase,
) -> Result<SuiteEntry, StressError> {
    let text = apply(&template.text, &template.display_name(), param, value, snr).map_err(|e| {
        StressError::Probe {
            param: param.name().into(),
            value,
            msg: e.to_string(),
        }
    })?;
    Ok(crate::sweep::point_entry(template, param, value, text))
}

/// Run `method` (built-in, or one of `ext`) on the probe scene for `frames` frames.
#[allow(clippy::too_many_arguments)]
pub fn run_probe(
    template: &SuiteEntry,
    param: SweepParam,
    snr: SnrBase,
    method: &str,
    opts: &RunOptions,
    ext: &ExternalOptions,
    value: f64,
    frames: u64,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Result<Vec<ResultRow>, StressError> {
    let entry = probe_entry(template, param, value, snr)?;
    let opts = RunOptions {
        max_frames: Some(frames),
        ..opts.clone()
    };
    let run =
        run_scene_with_externals(&entry, &opts, ext, on_event).map_err(|f| StressError::Probe {
            param: param.name().into(),
            value,
            msg: f.msg(),
        })?;
    Ok(run
        .rows
        .into_iter()
        .filter(|r| r.method == method)
        .collect())
}

/// `stress.csv`: one line per probe.
pub fn probes_csv(param: SweepParam, out: &StressOutcome) -> String {
    let mut s = format!(
        "order,{},runs,frames_simulated,frames,estimated,metric,metric_ci_lo,metric_ci_hi,decision,broken\n",
        param.name()
    );
    let f = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for p in &out.probes {
        let st = &p.stats;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            p.order,
            p.value,
            p.runs,
            p.frames_simulated,
            st.frames,
            st.estimated,
            f(st.metric),
            f(st.metric_ci.map(|c| c.0)),
            f(st.metric_ci.map(|c| c.1)),
            match st.decision {
                Decision::Broken => "broken",
                Decision::Holds => "holds",
                Decision::Undecided => "undecided",
            },
            p.broken
        ));
    }
    s
}

/// A one-paragraph summary of the outcome for stdout.
pub fn summary(param: SweepParam, method: &str, until: &Until, out: &StressOutcome) -> String {
    let frames: u64 = out.probes.iter().map(|p| p.frames_simulated).sum();
    let head = format!(
        "{method}: '{}' over {} — {} probes, {frames} frames simulated",
        until.text,
        param.name(),
        out.probes.len()
    );
    match &out.crossing {
        Crossing::Found {
            holds_at,
            breaks_at,
            estimate,
            uncertainty,
        } => format!(
            "{head}\ncrossing at {} ≈ {estimate:.4} (holds at {holds_at}, broken at {breaks_at}; uncertainty [{:.4}, {:.4}])\n",
            param.name(),
            uncertainty.0,
            uncertainty.1
        ),
        Crossing::NoCrossing {
            broken_at_both_ends,
        } => format!(
            "{head}\nno crossing in the range: {} at both ends\n",
            if *broken_at_both_ends {
                "broken"
            } else {
                "holds"
            }
        ),
    }
}

/// Metric name for files (`mae`, …).
pub(crate) fn metric_name(u: &Until) -> &'static str {
    u.metric.name()
}

#[cfg(test)]
mod tests;
