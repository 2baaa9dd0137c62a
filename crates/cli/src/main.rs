//! The `egoradar` command-line tool: argument parsing, files, progress and exit codes.
//!
//! Exit codes: 0 success (also when stdout is a pipe closed early, e.g. by `head`); 2 bad
//! input (a malformed scene, cfg or `.bin`, a bad argument, a resource limit exceeded); 1 any
//! other failure (a full disk, `> /dev/full`); 128 + N when stopped by signal N (130 SIGINT,
//! 143 SIGTERM, 129 SIGHUP) after removing partial outputs. Errors are one line on stderr.

mod cmd;
mod fail;
mod interrupt;
mod out;
mod progress;

use clap::{Parser, Subcommand};

/// Simulate an IWR1843 + DCA1000 on a moving platform and bench ego-speed estimators.
#[derive(Parser)]
#[command(name = "egoradar", version, about)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    #[command(flatten)]
    limits: LimitArgs,
}

/// Resource limits, checked when a scene or cfg is validated (before anything is allocated for
/// it); see `docs/RELIABILITY.md`.
#[derive(clap::Args)]
struct LimitArgs {
    /// Most point scatterers a scene may make (those of walls' and floors' grids included).
    #[arg(long, global = true, value_name = "N",
          default_value_t = egoradar_scene::Limits::DEFAULT.max_scatterers)]
    max_scatterers: u64,
    /// Most propagation paths per chirp a scene may allow (upper bound from scatterers,
    /// planes and max_bounces).
    #[arg(long, global = true, value_name = "N",
          default_value_t = egoradar_scene::Limits::DEFAULT.max_paths_per_chirp)]
    max_paths_per_chirp: u64,
    /// Most frames a scene may last (duration × frame rate).
    #[arg(long, global = true, value_name = "N",
          default_value_t = egoradar_scene::Limits::DEFAULT.max_frames)]
    max_scene_frames: u64,
    /// Most rigid-body steps of a UAV or handheld platform (duration / physics_dt_s).
    #[arg(long, global = true, value_name = "N",
          default_value_t = egoradar_scene::Limits::DEFAULT.max_physics_steps)]
    max_physics_steps: u64,
    /// Largest frame a radar cfg may ask for (bytes of adc_data.bin per frame).
    #[arg(long, global = true, value_name = "BYTES",
          default_value_t = egoradar_radar::limits::DEFAULT_MAX_FRAME_BYTES)]
    max_frame_bytes: u64,
}

impl LimitArgs {
    fn apply(&self) {
        egoradar_scene::set_limits(egoradar_scene::Limits {
            max_scatterers: self.max_scatterers,
            max_paths_per_chirp: self.max_paths_per_chirp,
            max_frames: self.max_scene_frames,
            max_physics_steps: self.max_physics_steps,
        });
        egoradar_radar::limits::set_max_frame_bytes(self.max_frame_bytes);
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Inspect a TI mmWave `.cfg`.
    #[command(subcommand)]
    Config(cmd::config::ConfigCmd),
    /// Run speed estimators on a capture (adc_data.bin + radar.cfg, or DCA1000 packets).
    Estimate(cmd::estimate::EstimateArgs),
    /// Reassemble a DCA1000 pcap/pcapng, mmWave Studio Raw_0 or UDP datagram folder into a
    /// capture directory.
    Convert(cmd::convert::ConvertArgs),
    /// Simulate a scene and write a DCA1000 capture directory.
    Simulate(cmd::simulate::SimulateArgs),
    /// Run a suite of scenes with every estimator and write the report (default: the paper suite).
    Bench(cmd::bench::BenchArgs),
    /// Vary parameters of a scene template and plot error against each.
    Sweep(cmd::sweep::SweepArgs),
    /// Find where a method breaks: bisect one scene parameter until a limit is crossed.
    Stress(cmd::stress::StressArgs),
    /// Simulate a scene, run every estimator and write a rerun recording.
    View(cmd::view::ViewArgs),
    /// Validate and summarise scene files.
    #[command(subcommand)]
    Scene(cmd::scene::SceneCmd),
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            note!("egoradar: {}", fail::clap_line(&e));
            std::process::exit(2);
        }
        Err(e) => {
            // --help, --version: on stdout; a closed pipe is not an error.
            let _ = out::print(&e.render().to_string());
            std::process::exit(0);
        }
    };
    if let Err(e) = interrupt::install() {
        note!("egoradar: cannot install the signal handler: {e}");
        std::process::exit(1);
    }
    cli.limits.apply();
    let result = match cli.cmd {
        Cmd::Config(c) => cmd::config::run(c),
        Cmd::Estimate(a) => cmd::estimate::run(a),
        Cmd::Convert(a) => cmd::convert::run(a),
        Cmd::Simulate(a) => cmd::simulate::run(a),
        Cmd::Bench(a) => cmd::bench::run(a),
        Cmd::Sweep(a) => cmd::sweep::run(a),
        Cmd::Stress(a) => cmd::stress::run(a),
        Cmd::View(a) => cmd::view::run(a),
        Cmd::Scene(c) => cmd::scene::run(c),
    };
    if let Err(e) = result {
        if e.chain().any(|c| c.is::<out::StdoutClosed>()) {
            std::process::exit(0);
        }
        note!("egoradar: {}", fail::one_line(&e));
        std::process::exit(fail::exit_code(&e));
    }
}
