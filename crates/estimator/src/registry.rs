//! The method registry: names for the CLI and the bench, and a factory.

use crate::estimate::SpeedEstimator;
use crate::methods::doppler::{DopplerBaseline, DopplerKind};

/// Every method name `make_estimator` accepts, in report order.
pub const METHOD_NAMES: &[&str] = &[
    "radartrack",
    "doppler-argmax",
    "doppler-interp",
    "kellner",
    "imu",
    "doppler-lsq",
    "radar-inertial",
    "phase-track",
];

/// Names that were methods once, with the name each goes by now (an old script gets told, not
/// just refused). `phase-lsq` fitted the sub-bin slow-time (Doppler) frequency of each point
/// within one frame; it never tracked phase across frames, so its name said the wrong
/// observable.
pub const RENAMED_METHODS: &[(&str, &str)] = &[("phase-lsq", "doppler-lsq")];

/// The name a renamed method goes by now ([`RENAMED_METHODS`]).
fn renamed(name: &str) -> Option<&'static str> {
    RENAMED_METHODS
        .iter()
        .find(|(old, _)| *old == name)
        .map(|(_, new)| *new)
}

/// ", renamed to 'new'" for a renamed name, else nothing.
fn rename_hint(name: &str) -> String {
    renamed(name).map_or_else(String::new, |n| format!("; renamed to '{n}'"))
}

/// A method name that is not in [`METHOD_NAMES`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown method '{name}'{hint} (known: {known})", hint = rename_hint(name))]
pub struct UnknownMethod {
    /// The name asked for.
    pub name: String,
    /// The known names, comma-separated.
    pub known: String,
}

/// What a user can set of the methods beyond their names (`--paper-segmentation`, the Python
/// package's `paper_segmentation`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MethodSettings {
    /// `radartrack` segments each frame alone, as the paper does, instead of with the temporal
    /// segmentation the other segmenting methods use (`docs/PHYSICS.md` §5).
    pub paper_segmentation: bool,
}

/// [`make_estimator`] with `settings`.
pub fn make_estimator_with(
    name: &str,
    seed: u64,
    settings: MethodSettings,
) -> Result<Box<dyn SpeedEstimator>, UnknownMethod> {
    if name == "radartrack" {
        let params = crate::methods::radartrack::RadarTrackParams {
            paper_segmentation: settings.paper_segmentation,
            ..Default::default()
        };
        return Ok(Box::new(crate::methods::radartrack::RadarTrack::new(
            params,
        )));
    }
    make_estimator(name, seed)
}

/// Build the estimator called `name`; `seed` feeds the randomised ones (re-seeded per frame by
/// mixing in the frame index, so results do not depend on processing order). No method needs
/// the radar configuration up front: each reads it from its [`crate::FrameInput`].
pub fn make_estimator(name: &str, seed: u64) -> Result<Box<dyn SpeedEstimator>, UnknownMethod> {
    match name {
        "radartrack" => Ok(Box::new(crate::methods::radartrack::RadarTrack::default())),
        "doppler-lsq" => Ok(Box::new(crate::methods::doppler_lsq::DopplerLsq::default())),
        "kellner" => Ok(Box::new(crate::methods::kellner::Kellner::new(seed))),
        "imu" => Ok(Box::new(crate::methods::imu::ImuIntegration::radar_aided(
            seed,
        ))),
        "phase-track" => Ok(Box::new(crate::methods::phase_track::PhaseTrack::default())),
        "radar-inertial" => Ok(Box::new(
            crate::methods::radar_inertial::RadarInertial::new(seed),
        )),
        "doppler-argmax" => Ok(Box::new(DopplerBaseline::new(DopplerKind::Argmax))),
        "doppler-interp" => Ok(Box::new(DopplerBaseline::new(DopplerKind::Quinn2))),
        _ => Err(UnknownMethod {
            name: name.to_string(),
            known: METHOD_NAMES.join(", "),
        }),
    }
}

/// A method list that names no method or an unknown one ([`parse_method_list`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MethodListError {
    /// A name that is not in [`METHOD_NAMES`].
    #[error("unknown method '{0}'{hint} (known: {known}, all)", hint = rename_hint(.0), known = METHOD_NAMES.join(", "))]
    Unknown(String),
    /// Nothing but separators.
    #[error("no method given")]
    Empty,
}

/// The methods of a list as users give it (`--method`, `--methods`, the Python package):
/// `all`, or names separated by commas (blanks around them ignored), each in
/// [`METHOD_NAMES`], in the order given, a repeated name once.
pub fn parse_method_list<'a>(
    names: impl IntoIterator<Item = &'a str>,
) -> Result<Vec<&'static str>, MethodListError> {
    let mut v: Vec<&'static str> = Vec::new();
    for item in names {
        for name in item.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            if name == "all" {
                for m in METHOD_NAMES {
                    if !v.contains(m) {
                        v.push(m);
                    }
                }
                continue;
            }
            match METHOD_NAMES.iter().find(|&&m| m == name) {
                Some(m) if !v.contains(m) => v.push(m),
                Some(_) => {}
                None => return Err(MethodListError::Unknown(name.to_string())),
            }
        }
    }
    if v.is_empty() {
        return Err(MethodListError::Empty);
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_lists() {
        assert_eq!(parse_method_list(["all"]).unwrap(), METHOD_NAMES);
        assert_eq!(
            parse_method_list([" kellner , radartrack,kellner"]).unwrap(),
            ["kellner", "radartrack"]
        );
        assert_eq!(
            parse_method_list(["imu", "radartrack,imu"]).unwrap(),
            ["imu", "radartrack"]
        );
        assert_eq!(parse_method_list([" , "]), Err(MethodListError::Empty));
        let e = parse_method_list(["radartrack,nope"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "unknown method 'nope' (known: {}, all)",
                METHOD_NAMES.join(", ")
            )
        );
        // A renamed method is refused with its new name, by the list and by the factory.
        let e = parse_method_list(["phase-lsq"]).unwrap_err().to_string();
        assert!(e.starts_with("unknown method 'phase-lsq'; renamed to 'doppler-lsq' (known: "));
        let e = make_estimator("phase-lsq", 1).err().unwrap().to_string();
        assert!(e.contains("renamed to 'doppler-lsq'"), "{e}");
        for (old, new) in RENAMED_METHODS {
            assert!(!METHOD_NAMES.contains(old) && METHOD_NAMES.contains(new));
        }
    }
}
