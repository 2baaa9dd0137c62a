//! SIGINT, SIGTERM and SIGHUP: stop cleanly. The signals are received with `signal-hook`'s
//! iterator on an ordinary thread (chosen over `ctrlc` because it tells the signals apart, so
//! the exit code can be 128 + the signal number — 130 for SIGINT, 143 for SIGTERM, 129 for
//! SIGHUP — and because the handling then runs outside the signal handler, where killing
//! process groups and removing directories is allowed). That thread calls
//! `egoradar_bench::interrupt_externals` — which kills every external's process group and its
//! strays, removes every staged `.partial` file, staging directory, temporary capture directory,
//! unfinished recording and output directory this run created empty — and exits.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use std::io::Write;

fn name(sig: i32) -> &'static str {
    match sig {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// Start the signal thread.
pub fn install() -> anyhow::Result<()> {
    let mut signals = Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("egoradar-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let undone = egoradar_bench::interrupt_externals();
                let _ = writeln!(
                    std::io::stderr(),
                    "egoradar: interrupted by {}: stopped, {undone} partial outputs and external processes cleaned up",
                    name(sig)
                );
                std::process::exit(128 + sig);
            }
        })?;
    Ok(())
}
