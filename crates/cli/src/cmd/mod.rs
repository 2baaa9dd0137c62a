//! One module per subcommand; each owns its clap arguments and a `run` function.

pub mod bench;
pub mod config;
pub mod convert;
pub mod estimate;
pub mod gate;
pub mod scene;
pub mod simulate;
pub mod stress;
pub mod sweep;
pub mod view;

/// Most worker threads `--jobs` takes: each thread holds a synthesiser's and a front end's
/// scratch, and far more threads than cores only slow a run down (10,000 did not finish in a
/// minute on two cores); 1024 is above any one node's cores.
pub const MAX_JOBS: u64 = 1024;

use egoradar_estimator::{CfarKind, FrontEndConfig};

/// `--realism`: the realism profile every scene is built with, replacing each file's
/// `[realism] profile` (its per-group settings still apply; docs/REALISM.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RealismArg {
    /// Steady point scatterers, one specular floor, a perfect radar, exact truth.
    Ideal,
    /// Extended objects, clutter, radar and platform non-idealities, motion-capture truth.
    Lab,
}

impl RealismArg {
    /// The scene crate's profile.
    pub fn profile(self) -> egoradar_scene::RealismProfile {
        match self {
            RealismArg::Ideal => egoradar_scene::RealismProfile::Ideal,
            RealismArg::Lab => egoradar_scene::RealismProfile::Lab,
        }
    }
}

/// `--cfar`: the front end's detector, for every method alike.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Cfar {
    /// Cell-averaging CFAR (the default).
    #[default]
    Ca,
    /// Ordered-statistic CFAR, rank 0.75 of the training cells: robust to strong neighbours
    /// (e.g. a reflector's own multipath images in a corridor), at the price of more detections.
    Os,
}

impl Cfar {
    /// The default front end with this detector.
    pub fn front_end(self) -> FrontEndConfig {
        let mut fe = FrontEndConfig::default();
        fe.cfar.kind = match self {
            Cfar::Ca => CfarKind::CellAveraging,
            Cfar::Os => CfarKind::OS_DEFAULT,
        };
        fe
    }
}
