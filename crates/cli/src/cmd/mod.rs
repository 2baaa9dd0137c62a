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

use egoradar_estimator::{CfarParams, FrontEndConfig};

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
    /// Cell-averaging CFAR along both axes.
    Ca,
    /// Ordered-statistic CFAR, rank 0.75 of the training cells: robust to strong neighbours
    /// (e.g. a reflector's own multipath images in a corridor), at the price of more detections.
    Os,
    /// Cell averaging along Doppler, smallest-of-two-sides along range: the TI mmWave SDK
    /// demo's pair of `cfarCfg` modes.
    Caso,
    /// Cell averaging along Doppler, and along range only the range bin's noise floor (the
    /// median over Doppler): no range window for the static world's other scatterers to mask
    /// (the default).
    #[default]
    Doppler,
}

impl Cfar {
    /// The default front end with this detector.
    pub fn front_end(self) -> FrontEndConfig {
        // The value's command-line name is the detector's name (`CfarParams::NAMES`).
        let v = clap::ValueEnum::to_possible_value(&self).expect("no --cfar value is skipped");
        FrontEndConfig {
            cfar: CfarParams::named(v.get_name()).expect("every --cfar value is a detector name"),
            ..FrontEndConfig::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn every_cfar_value_is_a_detector_by_its_name() {
        let names: Vec<String> = Cfar::value_variants()
            .iter()
            .map(|c| c.to_possible_value().unwrap().get_name().to_string())
            .collect();
        assert_eq!(names, CfarParams::NAMES);
        for c in Cfar::value_variants() {
            let name = c.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(Some(c.front_end().cfar), CfarParams::named(&name));
        }
    }
}
