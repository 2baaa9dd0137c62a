//! Running a suite: for each scene, build the world, synthesise every frame, run the front end
//! once and every estimator on it, and compare with the truth afterwards.
//!
//! Architecture invariant: estimators get the `AdcFrame`, the `RadarConfig`, the frame time and
//! IMU samples — never the truth; truth enters only when rows are made.

use crate::results::SceneTag;
use crate::results::{ResultRow, sort_rows};
use crate::suite::SuiteEntry;
use egoradar_estimator::frame_crb;
use egoradar_estimator::{
    FramePipeline, FrontEndConfig, MethodSettings, MotionPrior, NoEstimate, UnknownMethod,
    make_estimator_with,
};
use egoradar_radar::{AdcFrame, FrameShape, ImuSample, RadarConfig};
use egoradar_scene::spec::PlatformKind;
use egoradar_scene::{Scene, SceneError, SimWorld};
use egoradar_signal::{SignalError, Synthesizer};
use egoradar_viz::VizError;
use rayon::prelude::*;
use std::sync::Arc;

/// What to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Estimator names (see `egoradar_estimator::METHOD_NAMES`).
    pub methods: Vec<String>,
    /// Seed overriding every scene's own (`None`: each scene's `seed`).
    pub seed: Option<u64>,
    /// At most this many frames per scene (`None`: the scene's duration).
    pub max_frames: Option<u64>,
    /// Write one rerun recording per scene into this folder (`<scene>.rrd`).
    pub rerun_dir: Option<std::path::PathBuf>,
    /// Front-end settings shared by every method (detector, windows, …).
    pub front_end: FrontEndConfig,
    /// Methods supplied by an embedding program, run after the built-ins on every frame.
    pub in_process: Vec<InProcess>,
    /// Give each UGV scene's methods the platform's axis prior ([`platform_prior`]).
    pub platform_prior: bool,
    /// `radartrack` segments each frame alone, as the paper does (`--paper-segmentation`).
    pub paper_segmentation: bool,
}

/// The words for [`RunOptions::paper_segmentation`] in the report and `run.json`.
pub const PAPER_SEGMENTATION_TEXT: &str = "paper (radartrack segments each frame alone, as the paper does; \
     the other methods use the temporal segmentation)";

/// The words for [`RunOptions::platform_prior`] in the report and `run.json`.
pub const PLATFORM_PRIOR_TEXT: &str = "platform (a UGV's travel lies along its body x axis, forward or reversing: \
     the axis at the mount's yaw in the radar frame; UAV and handheld: none)";

/// What a user knows of a scene's platform, never its motion: a UGV (wheeled, no side slip)
/// travels along its body x axis, which the radar sees at azimuth α = the mount's yaw (the
/// boresight turned toward the platform's left by ψ puts the body's forward axis at +ψ, toward
/// +x). `None` for other platforms, and for a mount pitched or rolled (the axis then leaves
/// the radar's x–y plane, where the known-heading model lives).
pub fn platform_prior(scene: &Scene) -> Option<MotionPrior> {
    let p = &scene.spec.platform;
    let m = &p.mount;
    (p.kind == PlatformKind::Ugv && m.pitch_deg == 0.0 && m.roll_deg == 0.0)
        .then(|| MotionPrior::Axis(m.yaw_deg.to_radians()))
}

/// A speed estimator outside the registry that runs in-process beside the built-ins: the
/// Python package's callables (`egoradar.bench(python_estimators=…)`). Like an external it
/// sees only what a capture holds — the frame and its radar config — never the truth, and
/// its answer has the external contract's fields ([`crate::external::ExternalEstimate`]).
pub trait InProcessMethod: Send + Sync {
    /// The method's name in rows and reports.
    fn name(&self) -> &str;
    /// One frame's estimate: `Ok(None)` when the method gives none for this frame, `Err` with
    /// a one-line message when it failed on it (the frame's status; the run goes on).
    fn estimate(
        &self,
        frame: &AdcFrame,
        cfg: &RadarConfig,
    ) -> Result<Option<crate::external::ExternalEstimate>, String>;
}

/// A shared [`InProcessMethod`] (cloneable with the options; `Debug` prints its name).
#[derive(Clone)]
pub struct InProcess(pub Arc<dyn InProcessMethod>);

impl std::fmt::Debug for InProcess {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "InProcess({:?})", self.0.name())
    }
}

/// The status of a frame on which an in-process method gave no estimate.
pub(crate) const IN_PROCESS_NO_ESTIMATE: &str = "in-process: no estimate for this frame";

/// A short name of a CFAR detector for reports: `CA-CFAR`, `OS-CFAR (rank 0.75)`,
/// `CA-CFAR (smallest-of along range)` or `CA-CFAR along Doppler (noise floor and range sidelobes along range)`.
pub fn detector_name(p: &egoradar_estimator::CfarParams) -> String {
    use egoradar_estimator::RangeTest;
    let kind = match p.kind {
        egoradar_estimator::CfarKind::CellAveraging => "CA-CFAR".to_string(),
        egoradar_estimator::CfarKind::OrderedStatistic { rank_fraction } => {
            format!("OS-CFAR (rank {rank_fraction})")
        }
    };
    match p.range_test {
        RangeTest::Both => kind,
        // Smallest-of averages each side, whatever the Doppler test's kind.
        RangeTest::SmallestOf if p.kind == egoradar_estimator::CfarKind::CellAveraging => {
            format!("{kind} (smallest-of along range)")
        }
        RangeTest::SmallestOf => format!("{kind} along Doppler, CA smallest-of along range"),
        RangeTest::Off => {
            format!("{kind} along Doppler (noise floor and range sidelobes along range)")
        }
    }
}

/// A scene that could not be run: its name and the typed cause (one line when displayed).
#[derive(Debug, Clone, thiserror::Error)]
#[error("{scene}: {cause}")]
pub struct SceneFailure {
    /// Scene name.
    pub scene: String,
    /// What went wrong.
    #[source]
    pub cause: FailureCause,
}

impl SceneFailure {
    pub(crate) fn new(scene: &str, cause: FailureCause) -> Self {
        SceneFailure {
            scene: scene.to_string(),
            cause,
        }
    }

    /// The cause's one-line message (without the scene name).
    pub fn msg(&self) -> String {
        self.cause.to_string()
    }

    /// True when the failure is the user's input — the scene file, its cfg, or a world that
    /// fails the run's validation (a path past v_max, no frame) — rather than a failure of a
    /// run: the CLI's exit code 2 against 1.
    pub fn is_bad_input(&self) -> bool {
        self.cause.is_bad_input()
    }
}

impl FailureCause {
    /// True for the user's input (the scene file, its cfg, a world that fails validation):
    /// see [`SceneFailure::is_bad_input`].
    pub fn is_bad_input(&self) -> bool {
        matches!(self, FailureCause::Load(_) | FailureCause::Check(_))
    }
}

/// Why a scene could not be run. Sources are shared (`Arc`) so that results can be cloned.
#[derive(Debug, Clone, thiserror::Error)]
pub enum FailureCause {
    /// The scene file or its cfg: parse, schema, limits.
    #[error("{0}")]
    Load(Arc<SceneError>),
    /// The built world fails the run's validation with the run's seed.
    #[error("{0}")]
    Check(Arc<SceneError>),
    /// Setting up the synthesiser.
    #[error("{0}")]
    Signal(Arc<SignalError>),
    /// Synthesising one frame.
    #[error("frame {frame}: {source}")]
    Frame {
        /// Frame index.
        frame: u64,
        /// The synthesiser's error.
        #[source]
        source: Arc<SignalError>,
    },
    /// Setting up the front end for this radar.
    #[error("{0}")]
    FrontEnd(NoEstimate),
    /// An estimator name the registry does not know.
    #[error("{0}")]
    Method(Arc<UnknownMethod>),
    /// Creating the recordings folder.
    #[error("{path}: {source}")]
    Io {
        /// The folder.
        path: String,
        /// The error.
        #[source]
        source: Arc<std::io::Error>,
    },
    /// Writing the scene's recording (`frame` when it failed on one).
    #[error("{}recording: {source}", .frame.map_or(String::new(), |f| format!("frame {f}: ")))]
    Record {
        /// Frame index, when the failure was on a frame.
        frame: Option<u64>,
        /// The recorder's error.
        #[source]
        source: Arc<VizError>,
    },
}

/// The outcome of one scene.
#[derive(Debug, Clone)]
pub struct SceneRun {
    /// Scene name.
    pub scene: String,
    /// Rows (frame × method), sorted.
    pub rows: Vec<ResultRow>,
    /// Frames simulated.
    pub frames: u64,
    /// Samples clipped by the ADC over the scene.
    pub clipped_samples: u64,
    /// Per-frame latency of each method, `(method, frame, s)`: wall time of the shared front
    /// end on the frame plus the method's own estimate (externals: their run on the scene
    /// divided by its frames). Never written to results or report (it differs run to run);
    /// limits checks read it (`crate::limits::Latencies`).
    pub latency_s: Vec<(String, u64, f64)>,
}

/// Load a suite entry as a scene.
pub fn load(entry: &SuiteEntry) -> Result<Scene, SceneFailure> {
    let fail = |e| SceneFailure::new(&entry.name, FailureCause::Load(Arc::new(e)));
    let mut scene = Scene::from_toml_str(&entry.text, &entry.display_name(), &|rel| {
        entry.resolve_cfg(rel)
    })
    .map_err(fail)?;
    if let Some(p) = entry.realism {
        scene.set_realism_profile(p).map_err(fail)?;
    }
    Ok(scene)
}

/// The platform kind of a scene as it appears in result rows (`ugv`, `uav`, `handheld`).
pub(crate) fn platform_name(scene: &Scene) -> String {
    format!("{:?}", scene.spec.platform.kind).to_lowercase()
}

/// The identity and grouping every row of a scene carries; `platform` from [`platform_name`].
pub(crate) fn scene_tag<'a>(
    entry: &'a SuiteEntry,
    scene: &'a Scene,
    platform: &'a str,
) -> SceneTag<'a> {
    SceneTag {
        scene: &entry.name,
        category: &scene.spec.meta.category,
        label: &scene.spec.meta.label,
        platform,
    }
}

/// Frames of a world, limited by `max_frames`.
pub(crate) fn frame_count(world: &SimWorld, max_frames: Option<u64>) -> u64 {
    let n = world.num_frames();
    max_frames.map_or(n, |m| m.min(n))
}

/// Progress events of a run (for a progress bar).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A scene's world is built and will run this many frames.
    SceneStarted {
        /// Frames it will run.
        frames: u64,
    },
    /// One frame of some scene is done (every built-in method ran on it).
    FrameDone,
    /// One frame of a scene's capture for the external estimators is written.
    CaptureFrameDone,
    /// Scene `index` of the suite is done (`ok`: it ran; else it failed).
    SceneDone {
        /// Index in the entries given to the run.
        index: usize,
        /// Whether it ran.
        ok: bool,
    },
}

/// The frames a scene will run (as its world will count them), limited by `max_frames`,
/// without building the world — for a progress total known before the run.
pub fn planned_frames(scene: &Scene, max_frames: Option<u64>) -> u64 {
    let cfg = &scene.radar;
    let last = cfg.num_loops() - 1;
    let last_c = cfg.chirps_per_loop() - 1;
    let frame_len =
        cfg.chirp_ramp_start_s(0, last, last_c) + cfg.chirp_params(last_c).ramp_end_time_s;
    let n = if scene.spec.duration_s >= frame_len {
        ((scene.spec.duration_s - frame_len) / cfg.frame_period_s()).floor() as u64 + 1
    } else {
        0
    };
    max_frames.map_or(n, |m| m.min(n))
}

/// Run one scene: every frame, every method.
pub fn run_scene(
    entry: &SuiteEntry,
    opts: &RunOptions,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Result<SceneRun, SceneFailure> {
    run_loaded(entry, &load(entry)?, opts, on_event)
}

/// [`run_scene`] of a scene already loaded from `entry` ([`load`]).
pub(crate) fn run_loaded(
    entry: &SuiteEntry,
    scene: &Scene,
    opts: &RunOptions,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Result<SceneRun, SceneFailure> {
    let seed = opts.seed.unwrap_or(scene.spec.seed);
    let world = build_checked(entry, scene, seed)?;
    run_world(entry, scene, &world, seed, opts, on_event)
}

/// Build a scene's world with `seed` and run the one scene validation on it
/// (`Scene::check_world`: no frame, or a direct path faster than `v_max`, is refused), as
/// `scene check` and `simulate` do.
pub fn build_checked(
    entry: &SuiteEntry,
    scene: &Scene,
    seed: u64,
) -> Result<SimWorld, SceneFailure> {
    let fail = |e: SceneError| SceneFailure::new(&entry.name, FailureCause::Check(Arc::new(e)));
    let world = scene.build_with_seed(seed).map_err(fail)?;
    scene.check_world(&world).map_err(fail)?;
    Ok(world)
}

/// Run every method on every frame of a scene's world, already built with `seed`.
pub(crate) fn run_world(
    entry: &SuiteEntry,
    scene: &Scene,
    world: &SimWorld,
    seed: u64,
    opts: &RunOptions,
    on_event: &(dyn Fn(Progress) + Sync),
) -> Result<SceneRun, SceneFailure> {
    let fail = |cause: FailureCause| SceneFailure::new(&entry.name, cause);
    let cfg = world.radar_config().clone();
    let synth = Synthesizer::new(&cfg, &scene.signal_settings())
        .map_err(|e| fail(FailureCause::Signal(Arc::new(e))))?;
    let estimators = opts
        .methods
        .iter()
        .map(|m| {
            make_estimator_with(
                m,
                seed,
                MethodSettings {
                    paper_segmentation: opts.paper_segmentation,
                },
            )
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| fail(FailureCause::Method(Arc::new(e))))?;
    let mut pipeline = FramePipeline::new(&cfg, opts.front_end.clone(), estimators)
        .map_err(|e| fail(FailureCause::FrontEnd(e)))?;
    let frames = frame_count(world, opts.max_frames);
    let mocap = world.mocap_samples();
    let prior = if opts.platform_prior {
        platform_prior(scene)
    } else {
        None
    };
    on_event(Progress::SceneStarted { frames });
    let mut recorder = match &opts.rerun_dir {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| {
                fail(FailureCause::Io {
                    path: dir.display().to_string(),
                    source: Arc::new(e),
                })
            })?;
            let path = dir.join(format!("{}.rrd", entry.name));
            Some(
                crate::record::RunRecorder::create(&path, Some(world)).map_err(|e| {
                    fail(FailureCause::Record {
                        frame: None,
                        source: Arc::new(e),
                    })
                })?,
            )
        }
        None => None,
    };
    let t_end = cfg.frame_period_s() * frames as f64 + cfg.frame().trigger_delay_ms * 1e-3;
    let imu: Vec<ImuSample> = world.imu_samples(0.0, t_end);
    let mut frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
    let platform = platform_name(scene);
    let mut rows = Vec::new();
    let mut clipped = 0;
    let mut latency_s = Vec::new();
    for f in 0..frames {
        frame.index = f;
        let stats = synth
            .synthesize_frame(f, world, seed, &mut frame)
            .map_err(|e| {
                fail(FailureCause::Frame {
                    frame: f,
                    source: Arc::new(e),
                })
            })?;
        clipped += stats.clipped_samples;
        let out = pipeline.run(&frame, &cfg, &imu, prior);
        let product = &out.product;
        // The estimand: the frame-mean velocity (scene::FrameVelocity), 3-D, radar frame.
        let truth = world.frame_velocity(f);
        // The motion-capture channel's value of it, when the realism has one.
        let mocap_speed = world
            .mocap_frame_velocity(&truth, &mocap)
            .map(|m| m.speed_m_s());
        let snr_db = product.as_ref().ok().and_then(|p| {
            let mut s: Vec<f64> = p.points.iter().map(|q| q.snr_db).collect();
            s.sort_by(f64::total_cmp);
            crate::metrics::percentile_sorted(&s, 0.5)
        });
        // Every method's row on this frame starts the same: the scene, the frame-mean truth,
        // the detection SNR; the estimate or the reason for none is filled in after.
        let t_s = out.t_s;
        let new_row = |method: &str| {
            let mut r = ResultRow::new(
                scene_tag(entry, scene, &platform),
                &truth,
                t_s,
                method,
                snr_db,
            );
            r.mocap_speed_m_s = mocap_speed;
            r
        };
        let mut outs = Vec::new();
        for m in &out.methods {
            latency_s.push((m.method.to_string(), f, out.front_s + m.latency_s));
            if recorder.is_some() {
                outs.push((m.method.to_string(), m.result.clone()));
            }
            let row = new_row(m.method);
            let row = match &m.result {
                Ok(e) => {
                    let mut row = row.with_estimate(e);
                    if let (Ok(p), false) = (product, e.diagnostics.labels.is_empty()) {
                        let v = truth.velocity_radar_m_s;
                        let vt = [v.x, v.y, v.z];
                        let model = e.velocity_model(m.heading_prior_rad);
                        row.crb_speed_m_s =
                            frame_crb(p, &e.diagnostics.labels, vt, model).speed_m_s;
                    }
                    row
                }
                Err(reason) => row.with_reason(reason),
            };
            rows.push(row);
        }
        for m in &opts.in_process {
            let t_est = std::time::Instant::now();
            let answer = m.0.estimate(&frame, &cfg);
            latency_s.push((m.0.name().to_string(), f, t_est.elapsed().as_secs_f64()));
            let row = new_row(m.0.name());
            rows.push(match answer {
                Ok(Some(e)) => row.with_external(&e),
                Ok(None) => row.with_reason(IN_PROCESS_NO_ESTIMATE),
                Err(msg) => row.with_reason(format_args!("in-process failed: {msg}")),
            });
        }
        if let Some(r) = recorder.as_mut() {
            r.log_frame(&cfg, f, out.t_s, Some(world), product.as_ref().ok(), &outs)
                .map_err(|e| {
                    fail(FailureCause::Record {
                        frame: Some(f),
                        source: Arc::new(e),
                    })
                })?;
        }
        on_event(Progress::FrameDone);
    }
    if let Some(r) = recorder {
        r.finish().map_err(|e| {
            fail(FailureCause::Record {
                frame: None,
                source: Arc::new(e),
            })
        })?;
    }
    sort_rows(&mut rows);
    Ok(SceneRun {
        scene: entry.name.clone(),
        rows,
        frames,
        clipped_samples: clipped,
        latency_s,
    })
}

/// Run `scene` on every entry in parallel on the current rayon pool, reporting each one's end;
/// results in suite order.
pub(crate) fn run_each(
    entries: &[SuiteEntry],
    on_event: &(dyn Fn(Progress) + Sync),
    scene: &(dyn Fn(&SuiteEntry) -> Result<SceneRun, SceneFailure> + Sync),
) -> Vec<Result<SceneRun, SceneFailure>> {
    entries
        .par_iter()
        .enumerate()
        .map(|(index, e)| {
            let r = scene(e);
            on_event(Progress::SceneDone {
                index,
                ok: r.is_ok(),
            });
            r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planned_frames_match_the_built_world() {
        for e in crate::suite::embedded_suite().iter().take(3) {
            let scene = load(e).unwrap();
            let world = scene.build_with_seed(scene.spec.seed).unwrap();
            assert_eq!(
                planned_frames(&scene, None),
                world.num_frames(),
                "{}",
                e.name
            );
            assert_eq!(planned_frames(&scene, Some(2)), 2);
        }
    }

    /// A broken scene file is the user's input (exit 2 in the CLI), a failing recorder is a
    /// failure of the run; both keep their typed cause as the error's source and print as
    /// `scene: message` on one line.
    #[test]
    fn failures_are_typed_and_say_whether_they_are_bad_input() {
        let mut e = crate::suite::embedded_suite().remove(0);
        e.text = e.text.replace("duration_s", "duration_typo_s");
        let f = load(&e).unwrap_err();
        assert!(f.is_bad_input());
        assert!(matches!(f.cause, FailureCause::Load(_)));
        assert_eq!(f.to_string(), format!("{}: {}", e.name, f.msg()));
        assert!(!f.to_string().contains('\n'), "{f}");
        assert!(std::error::Error::source(&f).is_some());
        let io = SceneFailure::new(
            "s",
            FailureCause::Io {
                path: "/x".into(),
                source: Arc::new(std::io::Error::other("denied")),
            },
        );
        assert!(!io.is_bad_input());
        assert_eq!(io.to_string(), "s: /x: denied");
    }
}
