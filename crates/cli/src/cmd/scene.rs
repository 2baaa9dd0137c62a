//! `egoradar scene check FILE...`: validate scene files and print a summary of each.

use crate::fail::bad_input;
use clap::Subcommand;
use egoradar_scene::Scene;
use std::path::PathBuf;

/// `scene` subcommands.
#[derive(Subcommand)]
pub enum SceneCmd {
    /// Validate scene files (schema, radar cfg, speeds vs the radar's max velocity) and print
    /// duration, frames, scatterers, platform speed range and max radial speed of each.
    Check {
        /// Scene files (`.toml`).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

/// Run a `scene` subcommand. Every file is checked before anything is printed: each bad one
/// gets its own line on stderr, and any bad file leaves stdout empty (exit 2).
pub fn run(cmd: SceneCmd) -> anyhow::Result<()> {
    match cmd {
        SceneCmd::Check { files } => {
            let mut lines = Vec::new();
            let mut bad = Vec::new();
            for f in &files {
                let checked = Scene::from_file(f)
                    .map_err(|e| e.to_string())
                    .and_then(|scene| scene.check().map_err(|e| e.to_string()));
                let s = match checked {
                    Ok(s) => s,
                    Err(e) => {
                        bad.push(e);
                        continue;
                    }
                };
                lines.push(format!(
                    "{}: ok: {:.3} s, {} frames, {} scatterers ({} dynamic), <= {} paths/chirp, \
                     platform speed {:.4}..{:.4} m/s, max radial speed {:.4} m/s (radar max {:.4} m/s)",
                    f.display(),
                    s.duration_s,
                    s.frames,
                    s.scatterers,
                    s.dynamic_scatterers,
                    s.max_paths_per_chirp,
                    s.min_speed_m_s,
                    s.max_speed_m_s,
                    s.max_radial_speed_m_s,
                    s.radar_max_velocity_m_s
                ));
            }
            match bad.as_slice() {
                [] => {}
                [one] => return Err(bad_input(one.as_str())),
                _ => {
                    for e in &bad {
                        eprintln!("egoradar: {e}");
                    }
                    return Err(bad_input(format!(
                        "scene check: {} of {} files are bad (each named above)",
                        bad.len(),
                        files.len()
                    )));
                }
            }
            let mut text = lines.join("\n");
            text.push('\n');
            // A closed pipe (`| head`) ends quietly; a full device is an error naming stdout.
            crate::out::print(&text)
        }
    }
}
