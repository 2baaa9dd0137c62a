//! Benchmark suites, runs, metrics, reports and plots for ego-speed estimators.
//!
//! The modules are private; this root is the crate's API, grouped by what a caller does with
//! it. Names that would be ambiguous at the root are re-exported under a longer one
//! (`run::load` is [`load_scene`], `output::merge` is [`merge_shards`], …).
#![warn(unreachable_pub, unnameable_types)]

mod bootstrap;
mod budget;
mod capture;
mod cleanup;
mod compare;
mod estimand;
mod external;
mod findings;
mod junit;
mod limits;
mod metrics;
mod output;
mod plots;
mod prose;
mod record;
mod report;
mod results;
mod run;
mod session;
mod staging;
mod stress;
mod stress_plot;
mod suite;
mod sweep;
mod trends;
mod truth_csv;
mod verdict;

// Suites and scenes.
pub use suite::{
    Origin, PAPER_SUITE_REALISM, SuiteEntry, SuiteError, embedded_suite, folder_suite,
    shard as shard_suite, suite_realism,
};

// Running a suite: validation up front, one scene at a time, in-process methods.
pub use run::{
    FailureCause, InProcess, InProcessMethod, PAPER_SEGMENTATION_TEXT, PLATFORM_PRIOR_TEXT,
    Progress, RunOptions, SceneFailure, SceneRun, build_checked, detector_name, load as load_scene,
    planned_frames, platform_prior, run_scene,
};
pub use session::{RunPlan, SuiteCheck, SuiteRun, check_suite};

// External methods (the subprocess protocol) and their cleanup on interrupt.
pub use cleanup::interrupt as interrupt_externals;
pub use external::{
    DEFAULT_TIMEOUT_S as EXTERNAL_DEFAULT_TIMEOUT_S, ExternalEstimate, ExternalOptions,
    ExternalSpec, ExternalSpecError, check_added_name, run_suite_with_externals,
};

// Captures (the DCA1000 `.bin`, `.cfg`, truth and IMU files) and their truth reader.
pub use capture::{
    CaptureError, CaptureMeta, MAX_SIDECAR_BYTES, Staged as StagedCapture, write_capture,
};
pub use truth_csv::{
    TRUTH_CHIRPS_CSV_HEADER, TRUTH_CSV_HEADER, TruthCsvError, TruthRow, chirp_row_values,
    frame_row_values, read_truth_csv,
};

// Results, outputs and the report.
pub use bootstrap::{DEFAULT_RESAMPLES, PairedInterval};
pub use budget::{
    BUDGET_SCENES, BudgetWorld, budget_scene_name, budget_worlds, render_budget, run_budget,
    write_budget,
};
pub use output::{
    Extras, OutputError, RunMeta, SceneAxis, merge as merge_shards, standard_tables, summary_table,
    write_outputs, write_outputs_with,
};
pub use plots::PlotError;
pub use report::{Group as ReportGroup, Table as ReportTable};
pub use results::{ResultRow, ResultsError, RowStatus, RowTruth, SceneTag, read_csv};
pub use staging::StagedDir;

// Gating: limits, baseline comparison, JUnit.
pub use compare::{
    COMPARE_SEED, CONFIDENCE as COMPARE_CONFIDENCE, Change, CompareError, Comparison, Tolerance,
    check_compatible, compare as compare_runs,
};
pub use junit::render as render_junit;
pub use limits::{
    Bound as LimitBound, Check as LimitCheck, Known, Latencies, Limits, LimitsError,
    Metric as LimitMetric, Scope as LimitScope, Status as LimitStatus, evaluate as evaluate_limits,
};
pub use verdict::{BaselineVerdict, Verdict};

// Sweeps and stress searches.
pub use stress::{
    Crossing, Decision as StressDecision, FrameRule, MIN_COVERAGE as STRESS_MIN_COVERAGE, Probe,
    ProbeStats, Range as StressRange, StressError, StressMetric, StressOutcome, Until,
    default_range, parse_param, parse_until, probe_entry, probes_csv, run_probe,
    search as stress_search, summary as stress_summary,
};
pub use stress_plot::stress_plot;
pub use sweep::{
    SnrBase, SweepError, SweepParam, SweepPoint, parse_values, run_sweep, snr_base,
    write_sweep_outputs,
};

// Recordings.
pub use record::RunRecorder;
