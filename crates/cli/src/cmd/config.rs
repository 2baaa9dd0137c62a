//! `egoradar config show FILE.cfg [--json]`: the derived figures of a TI `.cfg`.

use clap::Subcommand;
use egoradar_radar::RadarConfig;
use std::path::PathBuf;

/// `config` subcommands.
#[derive(Subcommand)]
pub enum ConfigCmd {
    /// Print the derived figures of a `.cfg` (SI units, λ from the start frequency).
    Show {
        /// The TI mmWave SDK `.cfg` file.
        file: PathBuf,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// Run a `config` subcommand.
pub fn run(cmd: ConfigCmd) -> anyhow::Result<()> {
    match cmd {
        ConfigCmd::Show { file, json } => {
            let cfg = RadarConfig::from_file(&file)?;
            let figs = cfg.derived_figures();
            let mut text = String::new();
            if json {
                let obj: serde_json::Map<String, serde_json::Value> = figs
                    .into_iter()
                    .map(|(k, v, _)| (k.to_string(), v))
                    .collect();
                text.push_str(&format!("{}\n", serde_json::Value::Object(obj)));
            } else {
                text.push_str(&format!("{}\n", file.display()));
                for (k, v, unit) in figs {
                    let v = match v {
                        serde_json::Value::String(s) => s,
                        serde_json::Value::Number(n) => match n.as_f64() {
                            Some(f) if n.is_f64() => format!("{f:.6e}"),
                            _ => n.to_string(),
                        },
                        other => other.to_string(),
                    };
                    text.push_str(&format!("  {k:<26} {v:>16} {unit}\n"));
                }
            }
            crate::out::print(&text)?;
            Ok(())
        }
    }
}
