//! Stress sweeps: vary one parameter of a scene template at a time (speed, heading, SNR,
//! number of dynamic objects), run every method, and tabulate and plot error against it with
//! the Cramér–Rao bound and the Doppler bin width drawn in.

use crate::metrics::stats;
use crate::results::ResultRow;
use crate::run::{Progress, RunOptions, SceneFailure};
use crate::suite::{Origin, SuiteEntry};
use egoradar_scene::Scene;
use rayon::prelude::*;
use std::path::Path;

/// A parameter a sweep can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepParam {
    /// `platform.speed_m_s` (m/s); any `speed_profile` is removed.
    Speed,
    /// Heading α of the radar velocity from boresight (deg), set through `platform.mount.yaw_deg`
    /// (the mount turns the boresight left by yaw, so a forward-moving platform has α = yaw).
    HeadingDeg,
    /// Per-sample SNR of the strongest echo (dB), set by shifting `signal.noise_figure_db`
    /// from the template's value: `NF' = NF + SNR_template − SNR_target`.
    SnrDb,
    /// Number of walking people added (`[[movers]] kind = "person"`), crossing in front.
    Dynamic,
}

impl SweepParam {
    /// The name used in files and plots.
    pub fn name(self) -> &'static str {
        match self {
            SweepParam::Speed => "speed_m_s",
            SweepParam::HeadingDeg => "heading_deg",
            SweepParam::SnrDb => "snr_db",
            SweepParam::Dynamic => "dynamic",
        }
    }

    /// The axis label of the parameter, with its unit.
    pub fn axis_label(self) -> &'static str {
        match self {
            SweepParam::Speed => "platform speed (m/s)",
            SweepParam::HeadingDeg => "heading α of the velocity from boresight (deg)",
            SweepParam::SnrDb => "per-sample SNR of the strongest echo (dB)",
            SweepParam::Dynamic => "walking people crossing (count)",
        }
    }
}

/// A bad sweep specification or template.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A value list that cannot be parsed.
    #[error("--{param}: {msg}")]
    Spec {
        /// Parameter flag.
        param: String,
        /// What is wrong.
        msg: String,
    },
    /// A point of the sweep is bad input (a speed past v_max, a value out of its key's
    /// range): refused before anything runs or is written.
    #[error("{path}: sweep point {point}: {msg}")]
    Point {
        /// Template file.
        path: String,
        /// The point, `param=value`.
        point: String,
        /// The scene validation's message (field and reason; its line would be of the
        /// generated scene, not the template's).
        msg: String,
    },
    /// The template is not a TOML table or lacks a key the sweep sets.
    #[error("{path}: {msg}")]
    Template {
        /// Template file.
        path: String,
        /// What is wrong.
        msg: String,
    },
}

/// Most values one sweep parameter takes (each is a scene run of `--frames` frames).
pub(crate) const MAX_SWEEP_POINTS: usize = 10_000;

/// Parse `start:stop:logN`, `start:stop:linN` or a comma list `a,b,c` (at most 10,000
/// values).
pub fn parse_values(flag: &str, s: &str) -> Result<Vec<f64>, SweepError> {
    let err = |msg: String| SweepError::Spec {
        param: flag.to_string(),
        msg,
    };
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| err(format!("'{t}' is not a finite number")))
    };
    let parts: Vec<&str> = s.split(':').collect();
    let v = match parts.as_slice() {
        [a, b, mode] => {
            let (a, b) = (num(a)?, num(b)?);
            let (log, n) = if let Some(n) = mode.strip_prefix("log") {
                (true, n)
            } else if let Some(n) = mode.strip_prefix("lin") {
                (false, n)
            } else {
                return Err(err(format!("'{mode}': expected logN or linN")));
            };
            let n: usize = n
                .parse()
                .map_err(|_| err(format!("'{mode}': N is not a count")))?;
            if n < 2 {
                return Err(err("at least 2 points".into()));
            }
            if n > MAX_SWEEP_POINTS {
                return Err(err(format!(
                    "{n} points: at most {MAX_SWEEP_POINTS} per parameter"
                )));
            }
            if log && (a <= 0.0 || b <= 0.0) {
                return Err(err("a log sweep needs positive ends".into()));
            }
            (0..n)
                .map(|i| {
                    let f = i as f64 / (n - 1) as f64;
                    if log {
                        (a.ln() + f * (b.ln() - a.ln())).exp()
                    } else {
                        a + f * (b - a)
                    }
                })
                .collect()
        }
        [_] => s.split(',').map(num).collect::<Result<Vec<_>, _>>()?,
        _ => {
            return Err(err(format!(
                "'{s}': expected start:stop:logN, start:stop:linN or a,b,c"
            )));
        }
    };
    if v.is_empty() {
        return Err(err("no values".into()));
    }
    if v.len() > MAX_SWEEP_POINTS {
        return Err(err(format!(
            "{} points: at most {MAX_SWEEP_POINTS} per parameter",
            v.len()
        )));
    }
    Ok(v)
}

fn table_mut<'a>(
    t: &'a mut toml::Table,
    key: &str,
    path: &str,
) -> Result<&'a mut toml::Table, SweepError> {
    t.entry(key.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .ok_or_else(|| SweepError::Template {
            path: path.to_string(),
            msg: format!("`{key}` is not a table"),
        })
}

/// What the SNR sweep needs to know of the template: its noise figure and the per-sample SNR
/// of its strongest echo at frame 0 (dB).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnrBase {
    /// `signal.noise_figure_db` of the template.
    pub noise_figure_db: f64,
    /// Per-sample SNR of the strongest echo of the template (dB).
    pub strongest_snr_db: f64,
}

/// The template's [`SnrBase`]: its noise figure and the per-sample SNR of its strongest echo
/// at the first chirp of frame 0 (dB; −∞ when there is no echo or no thermal noise), from
/// the world built with `seed`. `path` names the template in errors.
pub fn snr_base(
    scene: &egoradar_scene::Scene,
    seed: u64,
    path: &str,
) -> Result<SnrBase, SweepError> {
    use egoradar_signal::EchoSource;
    let err = |msg: String| SweepError::Template {
        path: path.to_string(),
        msg,
    };
    let world = scene
        .build_with_seed(seed)
        .map_err(|e| err(e.to_string()))?;
    let synth = egoradar_signal::Synthesizer::new(&scene.radar, &scene.signal_settings())
        .map_err(|e| err(e.to_string()))?;
    let mut echoes = Vec::new();
    world.echoes(scene.radar.chirp_ramp_start_s(0, 0, 0), &mut echoes);
    let strongest_snr_db = echoes
        .iter()
        .map(|e| synth.snr_db(e))
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(SnrBase {
        noise_figure_db: scene.spec.signal.noise_figure_db,
        strongest_snr_db,
    })
}

/// The template text with `param = value` applied.
pub(crate) fn apply(
    template: &str,
    path: &str,
    param: SweepParam,
    value: f64,
    snr: SnrBase,
) -> Result<String, SweepError> {
    let mut t: toml::Table =
        template
            .parse()
            .map_err(|e: toml::de::Error| SweepError::Template {
                path: path.to_string(),
                msg: e.to_string().replace('\n', " "),
            })?;
    match param {
        SweepParam::Speed => {
            let p = table_mut(&mut t, "platform", path)?;
            p.remove("speed_profile");
            p.insert("speed_m_s".into(), toml::Value::Float(value));
        }
        SweepParam::HeadingDeg => {
            let p = table_mut(&mut t, "platform", path)?;
            let m = table_mut(p, "mount", path)?;
            m.insert("yaw_deg".into(), toml::Value::Float(value));
        }
        SweepParam::SnrDb => {
            let s = table_mut(&mut t, "signal", path)?;
            // SNR ∝ 1/NF (thermal noise k·T0·NF·fs), so NF' = NF + SNR_template − SNR_target (dB).
            let nf = snr.noise_figure_db + snr.strongest_snr_db - value;
            s.insert("noise_figure_db".into(), toml::Value::Float(nf));
        }
        SweepParam::Dynamic => {
            let n = value.round().max(0.0) as usize;
            let movers = t
                .entry("movers".to_string())
                .or_insert_with(|| toml::Value::Array(Vec::new()))
                .as_array_mut()
                .ok_or_else(|| SweepError::Template {
                    path: path.to_string(),
                    msg: "`movers` is not an array of tables".into(),
                })?;
            for i in 0..n {
                // People crossing 3–6 m ahead, alternating directions, staggered.
                let y = 3.0 + 0.7 * i as f64;
                let (x0, x1) = if i % 2 == 0 { (-2.0, 2.0) } else { (2.0, -2.0) };
                let mut m = toml::Table::new();
                m.insert("kind".into(), "person".into());
                m.insert(
                    "waypoints_m".into(),
                    toml::Value::Array(vec![
                        toml::Value::Array(vec![x0.into(), y.into()]),
                        toml::Value::Array(vec![x1.into(), (y + 0.3).into()]),
                    ]),
                );
                m.insert(
                    "speed_m_s".into(),
                    toml::Value::Float(0.8 + 0.1 * (i % 3) as f64),
                );
                movers.push(toml::Value::Table(m));
            }
        }
    }
    Ok(toml::to_string(&t).expect("a toml::Table always serialises"))
}

/// One point of a sweep: the parameter value and the rows of its run.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// Parameter.
    pub param: SweepParam,
    /// Value.
    pub value: f64,
    /// Rows (scene name `param=value`), or why the point failed.
    pub rows: Result<Vec<ResultRow>, SceneFailure>,
}

/// Run every (param, value) point of a sweep in parallel.
pub fn run_sweep(
    template: &SuiteEntry,
    points: &[(SweepParam, f64)],
    snr: SnrBase,
    opts: &RunOptions,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Result<Vec<SweepPoint>, SweepError> {
    let path = template.display_name();
    let texts = points
        .iter()
        .map(|&(p, v)| apply(&template.text, &path, p, v, snr))
        .collect::<Result<Vec<_>, _>>()?;
    let entries: Vec<SuiteEntry> = points
        .iter()
        .zip(texts)
        .map(|(&(param, value), text)| point_entry(template, param, value, text))
        .collect();
    // Every point's scene file validation (schema, ranges, limits, the platform's and movers'
    // speeds against v_max) before anything runs: a bad point is bad input, not a row of the
    // outputs. The first bad point in the order given is reported, whatever the threads. Each
    // point runs from the scene loaded here. (A built world's checks — a direct path past
    // v_max — still fail per point, in the outputs.)
    let loaded: Vec<Result<Scene, SweepError>> = entries
        .par_iter()
        .map(|e| match crate::run::load(e) {
            Ok(s) => Ok(s),
            Err(f) => Err(SweepError::Point {
                path: path.clone(),
                point: e.name.clone(),
                msg: match &f.cause {
                    crate::run::FailureCause::Load(s) if !s.field.is_empty() => {
                        format!("{}: {}", s.field, s.kind)
                    }
                    crate::run::FailureCause::Load(s) => s.kind.to_string(),
                    other => other.to_string(),
                },
            }),
        })
        .collect();
    let scenes = loaded.into_iter().collect::<Result<Vec<Scene>, _>>()?;
    Ok(points
        .par_iter()
        .zip(entries)
        .zip(scenes)
        .map(|((&(param, value), entry), scene)| SweepPoint {
            param,
            value,
            rows: crate::run::run_loaded(&entry, &scene, opts, on_event).map(|r| r.rows),
        })
        .collect())
}

/// The scene of one point, `param=value`, from the template's text with the value set
/// (`text`, from [`apply`]): same origin (its cfg resolves the same way) and realism.
pub(crate) fn point_entry(
    template: &SuiteEntry,
    param: SweepParam,
    value: f64,
    text: String,
) -> SuiteEntry {
    SuiteEntry {
        name: format!("{}={value}", param.name()),
        text,
        origin: match &template.origin {
            Origin::File(p) => Origin::File(p.clone()),
            Origin::Embedded => Origin::Embedded,
        },
        realism: template.realism,
    }
}

/// `sweep_<param>.csv`: one row per value × method with MAE, RMSE, mean CRB and coverage.
pub(crate) fn summary_csv(points: &[SweepPoint], param: SweepParam, methods: &[String]) -> String {
    let mut out = format!(
        "{},method,frames,estimated,mae_m_s,rmse_m_s,crb_rms_m_s,status\n",
        param.name()
    );
    for p in points.iter().filter(|p| p.param == param) {
        match &p.rows {
            Ok(rows) => {
                for m in methods {
                    let mine: Vec<&ResultRow> = rows.iter().filter(|r| &r.method == m).collect();
                    let s = stats(mine.iter().copied());
                    let crb: Vec<f64> = mine.iter().filter_map(|r| r.crb_speed_m_s).collect();
                    let crb_rms = (!crb.is_empty()).then(|| {
                        (crb.iter().map(|c| c * c).sum::<f64>() / crb.len() as f64).sqrt()
                    });
                    let f = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
                    out.push_str(&format!(
                        "{},{m},{},{},{},{},{},ok\n",
                        p.value,
                        s.frames,
                        s.estimated,
                        f(s.mae_m_s),
                        f(s.rmse_m_s),
                        f(crb_rms)
                    ));
                }
            }
            Err(e) => out.push_str(&format!(
                "{},,0,0,,,,\"{}\"\n",
                p.value,
                e.msg().replace('"', "'")
            )),
        }
    }
    out
}

/// Write `sweep_<param>.csv` and its figure for every swept parameter.
pub fn write_sweep_outputs(
    dir: &Path,
    points: &[SweepPoint],
    methods: &[String],
    doppler_bin_m_s: f64,
) -> Result<Vec<std::path::PathBuf>, crate::output::OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| crate::output::OutputError::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let mut files = Vec::new();
    let mut params: Vec<SweepParam> = Vec::new();
    for p in points {
        if !params.contains(&p.param) {
            params.push(p.param);
        }
    }
    for param in params {
        let p = dir.join(format!("sweep_{}.csv", param.name()));
        std::fs::write(&p, summary_csv(points, param, methods)).map_err(|source| {
            crate::output::OutputError::Io {
                path: p.display().to_string(),
                source,
            }
        })?;
        files.push(p);
        let mine: Vec<&SweepPoint> = points.iter().filter(|p| p.param == param).collect();
        files.extend(crate::plots::sweep_plot(
            dir,
            param,
            &mine,
            methods,
            doppler_bin_m_s,
        )?);
    }
    Ok(files)
}
