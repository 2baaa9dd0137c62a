//! `egoradar bench [SUITE_DIR]`, `egoradar bench merge DIR…` and `egoradar bench compare A B`:
//! run a suite of scenes with every estimator and write the report (gated by `--limits` and
//! `--baseline`); merge shard outputs; compare two outputs.

use crate::fail::bad_input;
use clap::{Args, Subcommand};
use egoradar_bench::{
    ExternalOptions, Extras, Progress, RunOptions, RunPlan, StagedDir, SuiteEntry, SuiteRun,
    check_suite, embedded_suite, folder_suite, merge_shards, run_suite_with_externals, shard_suite,
    write_outputs, write_outputs_with,
};
use std::path::PathBuf;

/// Arguments of `bench`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub cmd: Option<BenchCmd>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `bench` subcommands.
#[derive(Subcommand)]
pub enum BenchCmd {
    /// Merge shard output folders into one report, identical to a single run.
    Merge {
        /// Shard output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder of the merged report.
        #[arg(long, default_value = "egoradar-report")]
        out: PathBuf,
    },
    /// Compare a candidate output folder with a baseline one (ΔMAE per method × group with a
    /// paired bootstrap interval) without running anything; exit 1 on a regression or a
    /// failed limit.
    Compare {
        /// The baseline's output folder.
        baseline: PathBuf,
        /// The candidate's output folder.
        candidate: PathBuf,
        #[command(flatten)]
        gate: super::gate::GateArgs,
    },
}

/// `--prior`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PriorArg {
    /// No prior.
    None,
    /// The platform's axis prior (UGV).
    Platform,
}

/// Arguments of a bench run.
#[derive(Args)]
pub struct RunArgs {
    /// Folder of scene files (default: the embedded paper suite).
    pub suite_dir: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "egoradar-report")]
    pub out: PathBuf,
    /// Methods, comma-separated, or `all`.
    #[arg(long, default_value = "all")]
    pub methods: String,
    /// Worker threads, 1–1024 (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=crate::cmd::MAX_JOBS))]
    pub jobs: Option<usize>,
    /// Seed overriding every scene's own.
    #[arg(long)]
    pub seed: Option<u64>,
    /// At most this many frames per scene.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Run only shard i of n (`i/n`, 0-based), a deterministic subset of the scenes.
    #[arg(long)]
    pub shard: Option<String>,
    /// What the methods are told of the platform: `none` (the paper's setting), or `platform`
    /// (a UGV's travel lies along its body x axis, forward or reversing, at the mount's yaw in
    /// the radar frame; UAV and handheld scenes get no prior).
    #[arg(long, value_enum, default_value_t = PriorArg::None)]
    pub prior: PriorArg,
    /// `radartrack` segments each frame alone, as the paper does, instead of with the temporal
    /// segmentation (static points confirmed by their drift over the last frames) that it and
    /// the other segmenting methods use by default.
    #[arg(long)]
    pub paper_segmentation: bool,
    /// External estimator `NAME=COMMAND` (repeatable). Run once per scene as
    /// `sh -c 'COMMAND "$1"' NAME DIR` on a capture directory DIR holding only adc_data.bin,
    /// radar.cfg and imu.csv (also in $EGORADAR_CAPTURE_DIR); it prints CSV
    /// `frame,speed_m_s[,vx_m_s,vy_m_s,vz_m_s]` on stdout. Its failures are reported per
    /// scene and do not fail the bench. See examples/01_external_estimator/README.md.
    #[arg(long = "external", value_name = "NAME=COMMAND")]
    pub externals: Vec<String>,
    /// Seconds an external may run on one scene before its process group is killed.
    #[arg(long, value_name = "SECS", default_value_t = egoradar_bench::EXTERNAL_DEFAULT_TIMEOUT_S)]
    pub external_timeout: f64,
    /// Write one rerun recording per scene into this folder (`<scene>.rrd`).
    #[arg(long)]
    pub rerun: Option<PathBuf>,
    /// The front end's CFAR detector for every method (recorded in report.md and run.json;
    /// shards must agree to merge).
    #[arg(long, value_enum, default_value_t = super::Cfar::Doppler)]
    pub cfar: super::Cfar,
    /// Realism profile replacing every scene's `[realism] profile` (docs/REALISM.md); the
    /// embedded paper suite runs in `lab` unless this says otherwise.
    #[arg(long, value_enum)]
    pub realism: Option<super::RealismArg>,
    /// Run the lab realism's error budget instead of the suite: the UGV "3 static" scene and
    /// the sub-Doppler run in the ideal and lab worlds, with each effect group alone on and
    /// alone off, and with each assumed magnitude at either end of its range; writes
    /// budget.md, results.csv and one bar plot per scene into --out.
    #[arg(long, conflicts_with_all = ["realism", "shard", "externals", "rerun", "baseline"])]
    pub budget: bool,
    /// A previous run's output folder: compare with it (ΔMAE per method × group with a paired
    /// bootstrap interval over frames) and exit 1 on a regression. Needs the same seed, frame
    /// limit, detector and realism.
    #[arg(long, value_name = "DIR")]
    pub baseline: Option<PathBuf>,
    #[command(flatten)]
    pub gate: super::gate::GateArgs,
}

/// `bench --budget`: the error budget of the lab realism (egoradar_bench::run_budget).
fn budget(r: &RunArgs) -> anyhow::Result<()> {
    let methods = parse_methods(&r.methods)?;
    if let Some(0) = r.frames {
        return Err(bad_input("--frames: must be at least 1"));
    }
    if r.gate.limits.is_some() {
        return Err(bad_input(
            "--budget: --limits does not apply to the error budget",
        ));
    }
    let all = match &r.suite_dir {
        Some(d) => folder_suite(d)?,
        None => embedded_suite(),
    };
    let entries: Vec<SuiteEntry> = all
        .into_iter()
        .filter(|e| egoradar_bench::BUDGET_SCENES.contains(&e.name.as_str()))
        .collect();
    if entries.is_empty() {
        return Err(bad_input(format!(
            "--budget: the suite has none of the budget's scenes ({})",
            egoradar_bench::BUDGET_SCENES.join(", ")
        )));
    }
    let opts = RunOptions {
        methods: methods.clone(),
        seed: r.seed,
        max_frames: r.frames,
        front_end: r.cfar.front_end(),
        platform_prior: r.prior == PriorArg::Platform,
        paper_segmentation: r.paper_segmentation,
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(r.jobs.unwrap_or(0))
        .build()?;
    let worlds = egoradar_bench::budget_worlds().len() as u64;
    let mut total = 0;
    for e in &entries {
        let s = egoradar_bench::load_scene(e).map_err(|f| f.cause)?;
        total += egoradar_bench::planned_frames(&s, r.frames) * worlds;
    }
    let bar = crate::progress::bar(total, "budget", "frames");
    let started = std::time::Instant::now();
    let res = pool.install(|| {
        egoradar_bench::run_budget(&entries, &opts, &|ev| {
            if let Progress::FrameDone = ev {
                bar.inc(1)
            }
        })
    });
    bar.finish_and_clear();
    let mut rows = res.map_err(|f| anyhow::anyhow!("budget: {}: {}", f.scene, f.cause))?;
    let stage = StagedDir::new(&r.out)?;
    egoradar_bench::write_budget(stage.path(), &mut rows, &methods)?;
    stage.commit()?;
    crate::note!(
        "error budget of {} scenes × {worlds} worlds in {:.1} s: {}",
        entries.len(),
        started.elapsed().as_secs_f64(),
        r.out.join("budget.md").display()
    );
    Ok(())
}

/// Parse `all` or a comma-separated list against the registry.
pub fn parse_methods(s: &str) -> anyhow::Result<Vec<String>> {
    egoradar_estimator::parse_method_list([s])
        .map(|v| v.into_iter().map(String::from).collect())
        .map_err(|e| bad_input(format!("--methods: {e}")))
}

fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || bad_input(format!("--shard: expected i/n with 0 ≤ i < n, got '{s}'"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Run `bench`.
pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    if let Some(BenchCmd::Merge { dirs, out }) = a.cmd {
        let (mut rows, meta) = merge_shards(&dirs).map_err(bad_input)?;
        let stage = StagedDir::new(&out)?;
        write_outputs(stage.path(), &mut rows, &meta)?;
        stage.commit()?;
        crate::note!(
            "merged {} shards ({} rows) into {}",
            dirs.len(),
            rows.len(),
            out.display()
        );
        return Ok(());
    }
    if let Some(BenchCmd::Compare {
        baseline,
        candidate,
        gate,
    }) = a.cmd
    {
        return compare(&baseline, &candidate, &gate);
    }
    let r = a.run;
    if r.budget {
        return budget(&r);
    }
    let tol = r.gate.tolerance()?;
    if r.gate.junit.is_some() && r.gate.limits.is_none() && r.baseline.is_none() {
        return Err(bad_input("--junit: needs --limits or --baseline"));
    }
    let methods = parse_methods(&r.methods)?;
    let ext = ExternalOptions::parse(&r.externals, r.external_timeout)?;
    let (mut entries, suite): (Vec<SuiteEntry>, String) = match &r.suite_dir {
        Some(d) => (folder_suite(d)?, d.display().to_string()),
        None => (embedded_suite(), "embedded paper suite".into()),
    };
    // The embedded paper suite runs in the lab world unless `--realism` says otherwise.
    let realism =
        egoradar_bench::suite_realism(r.realism.map(|p| p.profile()), r.suite_dir.is_none());
    for e in &mut entries {
        e.realism = realism;
    }
    let shard_spec = r.shard.as_deref().map(parse_shard).transpose()?;
    if let Some(0) = r.frames {
        return Err(bad_input("--frames: must be at least 1"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(r.jobs.unwrap_or(0))
        .build()?;
    // A scene that fails the one scene validation (`scene check`'s: schema, limits, no frame,
    // a path past v_max — with the seed the run will use) is bad input (exit 2) and stops the
    // bench before anything is written, in every shard alike; a scene that passes but fails
    // to run is reported (exit 1). Each scene's band edges and v_max come from its own radar
    // (λ_eff, as every estimator uses).
    let check = pool
        .install(|| check_suite(&entries, r.seed))
        .map_err(|f| f.cause)?;
    let idents = check.idents.clone();
    let all_methods: Vec<String> = methods.iter().cloned().chain(ext.names()).collect();
    let plan = RunPlan {
        suite,
        seed: r.seed,
        max_frames: r.frames,
        methods: all_methods.clone(),
        detector: egoradar_bench::detector_name(&r.cfar.front_end().cfar),
        shard: shard_spec,
        prior: (r.prior == PriorArg::Platform)
            .then(|| egoradar_bench::PLATFORM_PRIOR_TEXT.to_string()),
        segmentation: r
            .paper_segmentation
            .then(|| egoradar_bench::PAPER_SEGMENTATION_TEXT.to_string()),
        realism: realism.map(|p| egoradar_scene::Realism::of_profile(p).describe()),
    };
    let pre_meta = check.meta(&plan, Vec::new(), Vec::new());
    // The limits file and the baseline are checked before anything runs.
    let limits = match &r.gate.limits {
        Some(p) => Some(super::gate::load_limits(
            p,
            &super::gate::known(&idents, &all_methods, &pre_meta),
        )?),
        None => None,
    };
    let baseline = match &r.baseline {
        Some(d) => {
            let (rows, meta) = super::gate::load_run(d)?;
            egoradar_bench::check_compatible(&d.display().to_string(), &meta, &pre_meta)?;
            Some((d.display().to_string(), rows))
        }
        None => None,
    };
    let entries = match shard_spec {
        Some((i, n)) => shard_suite(entries, i, n),
        None => entries,
    };
    let opts = RunOptions {
        methods: methods.clone(),
        seed: r.seed,
        max_frames: r.frames,
        rerun_dir: r.rerun.clone(),
        front_end: r.cfar.front_end(),
        platform_prior: r.prior == PriorArg::Platform,
        paper_segmentation: r.paper_segmentation,
        ..Default::default()
    };
    // The total is known before anything runs: every scene's frames × the built-in methods,
    // plus one capture frame per scene frame when there are externals.
    let n_methods = methods.len() as u64;
    let mut planned = Vec::with_capacity(entries.len());
    for e in &entries {
        let s = egoradar_bench::load_scene(e).map_err(|f| f.cause)?;
        planned.push(egoradar_bench::planned_frames(&s, r.frames));
    }
    // The recordings folder is made (or found) after every other input was checked and before
    // anything runs: a path that cannot be a folder is bad input, not a failure of every scene
    // in the report.
    if let Some(d) = &r.rerun {
        std::fs::create_dir_all(d)
            .map_err(|e| bad_input(format!("--rerun: {}: {e}", d.display())))?;
    }
    let per_frame = n_methods + u64::from(!ext.externals.is_empty());
    let total: u64 = planned.iter().map(|f| f * per_frame).sum();
    let progress = crate::progress::SuiteProgress::new("bench", total, entries.len());
    let started = std::time::Instant::now();
    let results = pool.install(|| {
        run_suite_with_externals(&entries, &opts, &ext, &|ev| match ev {
            Progress::SceneStarted { .. } => {}
            Progress::FrameDone => progress.inc(n_methods),
            Progress::CaptureFrameDone => progress.inc(1),
            Progress::SceneDone { index, ok } => progress.scene_done(
                &entries[index].name,
                &if ok {
                    format!("{} frames × {} methods", planned[index], n_methods)
                } else {
                    "failed".to_string()
                },
            ),
        })
    });
    progress.finish();
    let SuiteRun {
        mut rows,
        meta,
        latency,
    } = check.finish(&plan, &entries, results);
    for (scene, msg) in &meta.failures {
        crate::note!("egoradar: bench: {scene}: {msg}");
    }
    let gated = limits.is_some() || baseline.is_some();
    let verdict = gated.then(|| {
        super::gate::verdict(
            limits.as_ref(),
            baseline.as_ref().map(|(d, b)| (d.as_str(), b.as_slice())),
            &rows,
            &meta,
            Some(&latency),
            tol,
        )
    });
    let extras = match &verdict {
        Some(v) => Extras {
            report_head: Some(v.render_md()),
            files: vec![("verdict.json".into(), v.to_json())],
        },
        None => Extras::default(),
    };
    // The whole report directory is written under a staging name and moved into place when
    // complete: a full disk or an interruption leaves no partial report.
    let stage = StagedDir::new(&r.out)?;
    write_outputs_with(stage.path(), &mut rows, &meta, &extras)?;
    stage.commit()?;
    if let Err(e) = crate::out::print(&egoradar_bench::summary_table(&rows))
        && !e.is::<crate::out::StdoutClosed>()
    {
        return Err(e);
    }
    crate::note!(
        "bench: {} scenes, {} rows in {:.1} s → {}",
        meta.scenes.len(),
        rows.len(),
        started.elapsed().as_secs_f64(),
        r.out.display()
    );
    let verdict_result = match &verdict {
        Some(v) => super::gate::conclude(v, r.gate.junit.as_deref()),
        None => Ok(()),
    };
    if !meta.failures.is_empty() {
        anyhow::bail!(
            "{} of {} scenes failed (see above and report.md)",
            meta.failures.len(),
            entries.len()
        );
    }
    verdict_result
}

/// `bench compare BASELINE CANDIDATE`: the verdict of the candidate's files (baseline
/// comparison, and limits when given) on stdout, without running anything.
fn compare(
    baseline: &std::path::Path,
    candidate: &std::path::Path,
    gate: &super::gate::GateArgs,
) -> anyhow::Result<()> {
    let tol = gate.tolerance()?;
    let (base_rows, base_meta) = super::gate::load_run(baseline)?;
    let (rows, meta) = super::gate::load_run(candidate)?;
    egoradar_bench::check_compatible(&baseline.display().to_string(), &base_meta, &meta)?;
    let limits = match &gate.limits {
        Some(p) => {
            let mut idents: Vec<(String, String, String, String)> = rows
                .iter()
                .map(|r| {
                    (
                        r.scene.clone(),
                        r.category.clone(),
                        r.label.clone(),
                        r.platform.clone(),
                    )
                })
                .collect();
            idents.sort();
            idents.dedup();
            Some(super::gate::load_limits(
                p,
                &super::gate::known(&idents, &meta.methods, &meta),
            )?)
        }
        None => None,
    };
    let dir = baseline.display().to_string();
    let v = super::gate::verdict(
        limits.as_ref(),
        Some((dir.as_str(), base_rows.as_slice())),
        &rows,
        &meta,
        None,
        tol,
    );
    print!("{}", v.render_md());
    super::gate::conclude(&v, gate.junit.as_deref())
}
