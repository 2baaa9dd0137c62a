//! `egoradar sweep TEMPLATE.toml --speed 0.001:4.0:log40 [--snr-db …] [--heading-deg …]
//! [--dynamic …]`: vary parameters of a scene template one at a time and plot error against
//! each, with the Cramér–Rao bound and the Doppler bin width drawn in.

use crate::fail::bad_input;
use clap::Args;
use egoradar_bench::{
    Progress, RunOptions, SuiteEntry, SweepParam, parse_values, run_sweep, snr_base,
    write_sweep_outputs,
};
use egoradar_scene::Scene;
use std::path::PathBuf;

/// Arguments of `sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// The scene template (TOML).
    pub template: PathBuf,
    /// Platform speeds (m/s): `start:stop:logN`, `start:stop:linN` or `a,b,c`.
    #[arg(long)]
    pub speed: Option<String>,
    /// Per-sample SNR of the strongest echo (dB), set through the noise figure.
    #[arg(long = "snr-db")]
    pub snr_db: Option<String>,
    /// Heading of the radar velocity from boresight (deg), set through the mount yaw.
    #[arg(long = "heading-deg")]
    pub heading_deg: Option<String>,
    /// Numbers of walking people added.
    #[arg(long)]
    pub dynamic: Option<String>,
    /// Methods, comma-separated, or `all`.
    #[arg(long, default_value = "all")]
    pub methods: String,
    /// Frames per point.
    #[arg(long, default_value_t = 5)]
    pub frames: u64,
    /// Seed overriding the template's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads, 1–1024 (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=crate::cmd::MAX_JOBS))]
    pub jobs: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "egoradar-sweep")]
    pub out: PathBuf,
    /// Realism profile replacing the template's `[realism] profile`.
    #[arg(long, value_enum)]
    pub realism: Option<super::RealismArg>,
}

/// Run `sweep`.
pub fn run(a: SweepArgs) -> anyhow::Result<()> {
    let methods = super::bench::parse_methods(&a.methods)?;
    let mut points = Vec::new();
    for (flag, spec, param) in [
        ("speed", &a.speed, SweepParam::Speed),
        ("snr-db", &a.snr_db, SweepParam::SnrDb),
        ("heading-deg", &a.heading_deg, SweepParam::HeadingDeg),
        ("dynamic", &a.dynamic, SweepParam::Dynamic),
    ] {
        if let Some(s) = spec {
            for v in parse_values(flag, s)? {
                points.push((param, v));
            }
        }
    }
    if points.is_empty() {
        return Err(bad_input(
            "sweep: give at least one of --speed, --snr-db, --heading-deg, --dynamic",
        ));
    }
    if a.frames == 0 {
        return Err(bad_input("--frames: must be at least 1"));
    }
    let mut scene = Scene::from_file(&a.template)?;
    if let Some(r) = a.realism {
        scene.set_realism_profile(r.profile())?;
    }
    let text = scene.source_text().to_string();
    // The template's strongest per-sample SNR at frame 0, for the SNR sweep.
    let seed = a.seed.unwrap_or(scene.spec.seed);
    let world = scene.build_with_seed(seed)?;
    // The one scene validation on the template (`scene check`'s). Each point's scene file is
    // validated before any runs (a bad one is bad input: exit 2, nothing written); its built
    // world is checked when it runs, and a point that fails that is reported in the outputs.
    scene.check_world(&world)?;
    let snr = snr_base(&scene, seed, &a.template.display().to_string())?;
    if points.iter().any(|p| p.0 == SweepParam::SnrDb) && !snr.strongest_snr_db.is_finite() {
        return Err(bad_input(format!(
            "--snr-db: {} has no echo with a finite SNR at frame 0 (thermal noise off or no reflector in view)",
            a.template.display()
        )));
    }
    let mut template = SuiteEntry::from_file(&a.template, text);
    template.realism = a.realism.map(|r| r.profile());
    let opts = RunOptions {
        methods: methods.clone(),
        seed: a.seed,
        max_frames: Some(a.frames),
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs.unwrap_or(0))
        .build()?;
    let bar = crate::progress::bar(0, "sweep", "frames");
    let started = std::time::Instant::now();
    let res = pool.install(|| {
        run_sweep(&template, &points, snr, &opts, &|ev| match ev {
            Progress::SceneStarted { frames } => bar.inc_length(frames),
            Progress::FrameDone => bar.inc(1),
            Progress::CaptureFrameDone | Progress::SceneDone { .. } => {}
        })
    });
    bar.finish_and_clear();
    let res = res?;
    // Written under a staging name and moved into place when complete (no partial outputs).
    let stage = egoradar_bench::StagedDir::new(&a.out)?;
    let files = write_sweep_outputs(
        stage.path(),
        &res,
        &methods,
        scene.radar.velocity_resolution_m_s(),
    )?;
    stage.commit()?;
    let failed: Vec<String> = res
        .iter()
        .filter_map(|p| {
            p.rows
                .as_ref()
                .err()
                .map(|e| format!("{}={}: {}", p.param.name(), p.value, e.msg()))
        })
        .collect();
    for f in &failed {
        crate::note!("egoradar: sweep: {f}");
    }
    crate::note!(
        "sweep: {} points × {} frames in {:.1} s → {} ({} files)",
        res.len(),
        a.frames,
        started.elapsed().as_secs_f64(),
        a.out.display(),
        files.len()
    );
    Ok(())
}
