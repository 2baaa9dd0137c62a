//! `egoradar stress SCENE --method NAME --vary snr_db|speed_m_s|heading_deg|movers --until
//! 'mae > 5 mm/s'`: a seeded bisection for the parameter value where a method (built-in or
//! `--external`) crosses a limit; `stress.csv`, `stress.json` and a plot of the probes.

use crate::fail::bad_input;
use clap::Args;
use egoradar_bench::SuiteEntry;
use egoradar_bench::{EXTERNAL_DEFAULT_TIMEOUT_S, ExternalOptions};
use egoradar_bench::{
    FrameRule, default_range, parse_param, parse_until, probe_entry, probes_csv, run_probe,
    stress_search, stress_summary,
};
use egoradar_bench::{Progress, RunOptions};
use egoradar_bench::{SweepParam, snr_base};
use egoradar_estimator::METHOD_NAMES;
use egoradar_scene::Scene;
use std::path::PathBuf;

/// Arguments of `stress`.
#[derive(Args)]
pub struct StressArgs {
    /// The scene (TOML) to vary.
    pub scene: PathBuf,
    /// The method: a built-in name, or the NAME of an `--external`.
    #[arg(long)]
    pub method: String,
    /// The parameter: snr_db (per-sample SNR of the strongest echo, through the noise figure),
    /// speed_m_s, heading_deg (mount yaw) or movers (walking people added).
    #[arg(long)]
    pub vary: String,
    /// The limit that "breaks" the method: `METRIC OP VALUE [UNIT]` with METRIC mae, median,
    /// p90, rmse or coverage, OP > >= < <=, e.g. 'mae > 5 mm/s' or 'coverage < 0.9'.
    #[arg(long)]
    pub until: String,
    /// Search range `LO:HI` (default per parameter: snr_db -30:40, speed_m_s 0.005:2,
    /// heading_deg 0:80, movers 0:10).
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Stop when the bracket is no wider than this (default: 0.25 dB, 0.002 m/s, 0.5°, 1 mover).
    #[arg(long)]
    pub resolution: Option<f64>,
    /// Frames of a probe's first run; an undecided probe is rerun with twice the frames.
    #[arg(long, default_value_t = 10)]
    pub frames: u64,
    /// Most frames of a probe (also capped by the scene's length).
    #[arg(long, default_value_t = 40)]
    pub max_frames: u64,
    /// Seed overriding the scene's (every probe uses the same one).
    #[arg(long)]
    pub seed: Option<u64>,
    /// External estimator `NAME=COMMAND` (as in `bench`); `--method NAME` selects it.
    #[arg(long = "external", value_name = "NAME=COMMAND")]
    pub externals: Vec<String>,
    /// Seconds an external may run on one probe.
    #[arg(long, value_name = "SECS", default_value_t = EXTERNAL_DEFAULT_TIMEOUT_S)]
    pub external_timeout: f64,
    /// Worker threads, 1–1024 (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=crate::cmd::MAX_JOBS))]
    pub jobs: Option<usize>,
    /// The front end's CFAR detector.
    #[arg(long, value_enum, default_value_t = super::Cfar::Doppler)]
    pub cfar: super::Cfar,
    /// Output folder.
    #[arg(long, default_value = "egoradar-stress")]
    pub out: PathBuf,
}

fn parse_range(s: &str, param: SweepParam) -> anyhow::Result<(f64, f64)> {
    let bad = || {
        bad_input(format!(
            "--range: expected LO:HI with finite LO ≠ HI, got '{s}'"
        ))
    };
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite()) || a == b {
        return Err(bad());
    }
    if param == SweepParam::Dynamic && a.min(b) < 0.0 {
        return Err(bad_input("--range: movers cannot be negative"));
    }
    Ok((a, b))
}

/// Run `stress`.
pub fn run(a: StressArgs) -> anyhow::Result<()> {
    let param = parse_param(&a.vary)?;
    let until = parse_until(&a.until)?;
    let mut range = default_range(param);
    if let Some(s) = &a.range {
        (range.lo, range.hi) = parse_range(s, param)?;
    }
    if let Some(r) = a.resolution {
        if !(r.is_finite() && r > 0.0) {
            return Err(bad_input(format!(
                "--resolution: expected a number > 0, got {r}"
            )));
        }
        range.resolution = r;
    }
    if a.frames == 0 || a.max_frames < a.frames {
        return Err(bad_input(format!(
            "--frames {} / --max-frames {}: need 1 ≤ frames ≤ max-frames",
            a.frames, a.max_frames
        )));
    }
    let all_ext = ExternalOptions::parse(&a.externals, a.external_timeout)?;
    let builtin = METHOD_NAMES.contains(&a.method.as_str());
    // Run only what the search needs: the one method.
    let ext = ExternalOptions {
        externals: all_ext
            .externals
            .iter()
            .filter(|e| e.name == a.method)
            .cloned()
            .collect(),
        timeout_s: all_ext.timeout_s,
    };
    if !builtin && ext.externals.is_empty() {
        return Err(bad_input(format!(
            "--method: '{}' is neither a built-in method ({}) nor the NAME of an --external",
            a.method,
            METHOD_NAMES.join(", ")
        )));
    }
    let scene = Scene::from_file(&a.scene)?;
    let seed = a.seed.unwrap_or(scene.spec.seed);
    let snr = snr_base(&scene, seed, &a.scene.display().to_string())?;
    if param == SweepParam::SnrDb && !snr.strongest_snr_db.is_finite() {
        return Err(bad_input(format!(
            "--vary snr_db: {} has no echo with a finite SNR at frame 0 (thermal noise off or no reflector in view)",
            a.scene.display()
        )));
    }
    let template = SuiteEntry::from_file(&a.scene, scene.source_text().to_string());
    // Both ends must make valid scenes (e.g. a speed past the radar's v_max is bad input).
    for v in [range.lo, range.hi] {
        let e = probe_entry(&template, param, v, snr)?;
        egoradar_bench::load_scene(&e)
            .map_err(|f| bad_input(format!("--range: at {}={v}: {}", param.name(), f.msg())))?;
    }
    let opts = RunOptions {
        methods: if builtin {
            vec![a.method.clone()]
        } else {
            vec![]
        },
        seed: Some(seed),
        max_frames: None,
        rerun_dir: None,
        front_end: a.cfar.front_end(),
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs.unwrap_or(0))
        .build()?;
    let started = std::time::Instant::now();
    let rule = FrameRule {
        min: a.frames,
        max: a.max_frames,
    };
    let quiet = |_: Progress| {};
    let outcome = pool.install(|| {
        stress_search(range, &until, rule, seed, &mut |v, n| {
            let rows = run_probe(&template, param, snr, &a.method, &opts, &ext, v, n, &quiet)?;
            eprintln!("stress: {}={v}: {} frames", param.name(), rows.len());
            Ok::<_, egoradar_bench::StressError>(rows)
        })
    })?;
    std::fs::create_dir_all(&a.out).map_err(|e| anyhow::anyhow!("{}: {e}", a.out.display()))?;
    let csv = a.out.join("stress.csv");
    super::gate::write_atomic(&csv, &probes_csv(param, &outcome))?;
    let json = serde_json::json!({
        "scene": a.scene.display().to_string(),
        "method": a.method,
        "param": param.name(),
        "until": &until,
        "range": &range,
        "frame_rule": &rule,
        "seed": seed,
        "decision_rule": "mean of a per-frame quantity vs a constant (MAE: |e| vs threshold; RMSE: e² vs threshold²; p90/median: fraction of |e| above threshold vs 0.1/0.5; coverage: fraction estimated); decided when its 95 % paired bootstrap interval (2000 resamples) excludes the constant, else rerun with twice the frames up to max; still undecided: classified by the point estimate and marked undecided",
        "probes": outcome.probes.len(),
        "frames_simulated": outcome.probes.iter().map(|p| p.frames_simulated).sum::<u64>(),
        "outcome": &outcome,
    });
    super::gate::write_atomic(
        &a.out.join("stress.json"),
        &(serde_json::to_string_pretty(&json)? + "\n"),
    )?;
    let plots = egoradar_bench::stress_plot(&a.out, param, &a.method, &until, &outcome)?;
    print!("{}", stress_summary(param, &a.method, &until, &outcome));
    eprintln!(
        "stress: {} probes in {:.1} s → {} ({} files)",
        outcome.probes.len(),
        started.elapsed().as_secs_f64(),
        a.out.display(),
        2 + plots.len()
    );
    Ok(())
}
