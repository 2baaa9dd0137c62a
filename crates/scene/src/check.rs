//! `Scene::check`: build the world and summarise it, rejecting radial speeds above `v_max`.

use crate::error::{SceneError, SceneErrorKind};
use crate::load::Scene;
use crate::prop::PathSpec;
use crate::world::SimWorld;
use egoradar_signal::Echo;

/// What `egoradar scene check` prints.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SceneSummary {
    /// Scene duration (s).
    pub duration_s: f64,
    /// Frames in the duration.
    pub frames: u64,
    /// Point scatterers (static + dynamic).
    pub scatterers: usize,
    /// Of which on movers.
    pub dynamic_scatterers: usize,
    /// Largest number of echoes in one chirp (middle chirp of each frame).
    pub max_paths_per_chirp: usize,
    /// Smallest and largest radar speed over the frames' truth times (m/s).
    pub min_speed_m_s: f64,
    /// Largest radar speed (m/s).
    pub max_speed_m_s: f64,
    /// Largest |radial speed| of any direct path, over the frames (m/s).
    pub max_radial_speed_m_s: f64,
    /// `RadarConfig::max_velocity_m_s` (m/s).
    pub radar_max_velocity_m_s: f64,
}

/// Why a run cannot make the frames asked of a world ([`Scene::frames_to_run`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameCountError {
    /// Zero frames asked.
    #[error("must be at least 1")]
    Zero,
    /// More frames asked than the scene's duration holds.
    #[error("{asked} frames asked, but {scene} lasts {available} frames ({duration_s} s)")]
    TooMany {
        /// Frames asked.
        asked: u64,
        /// The scene's name (its file, as loaded).
        scene: String,
        /// Frames the world holds.
        available: u64,
        /// The scene's duration (s).
        duration_s: f64,
    },
}

impl Scene {
    /// The frames a run makes of `w` when `asked` frames are asked (`None`: every frame of the
    /// world): the run must make at least one, and no more than the scene lasts — a count is
    /// never cut silently. Callers name the argument in the message (`--frames: …`).
    pub fn frames_to_run(&self, w: &SimWorld, asked: Option<u64>) -> Result<u64, FrameCountError> {
        let available = w.num_frames();
        match asked {
            Some(0) => Err(FrameCountError::Zero),
            Some(n) if n > available => Err(FrameCountError::TooMany {
                asked: n,
                scene: self.name.clone(),
                available,
                duration_s: self.spec.duration_s,
            }),
            Some(n) => Ok(n),
            None => Ok(available),
        }
    }

    /// Build and summarise; a direct path whose radial speed `L̇/2` exceeds the radar's max
    /// velocity is an error naming the speed field of its mover (or of the platform).
    pub fn check(&self) -> Result<SceneSummary, SceneError> {
        let w = self.build()?;
        self.check_world(&w)
    }

    /// The checks of [`Scene::check`] on a world already built from this scene (with any seed):
    /// the one validation `scene check`, `simulate`, `bench`, `sweep` and `view` all run before
    /// they write anything. Refuses a world of no frame and any direct path faster than
    /// `v_max`. Cost: the path set of every frame (cached for synthesis) and one chirp's echoes
    /// per frame.
    pub fn check_world(&self, w: &SimWorld) -> Result<SceneSummary, SceneError> {
        if w.num_frames() == 0 {
            return Err(self.error_at(
                "duration_s",
                SceneErrorKind::Invalid(format!(
                    "{} s is shorter than one frame: the scene has 0 frames",
                    self.spec.duration_s
                )),
            ));
        }
        let vmax = self.radar.max_velocity_m_s();
        let mut s = SceneSummary {
            duration_s: self.spec.duration_s,
            frames: w.num_frames(),
            scatterers: w.num_scatterers(),
            dynamic_scatterers: w
                .objs
                .scatterers
                .iter()
                .filter(|s| s.mover.is_some())
                .count(),
            max_paths_per_chirp: 0,
            min_speed_m_s: f64::INFINITY,
            max_speed_m_s: 0.0,
            max_radial_speed_m_s: 0.0,
            radar_max_velocity_m_s: vmax,
        };
        let mut echoes: Vec<Echo> = Vec::new();
        for f in 0..w.num_frames() {
            let t = w.frame_time_s(f);
            let tr = w.truth_at(t);
            s.min_speed_m_s = s.min_speed_m_s.min(tr.speed_m_s);
            s.max_speed_m_s = s.max_speed_m_s.max(tr.speed_m_s);
            echoes.clear();
            let paths = w.frame_paths(f);
            w.echoes_for(paths, t, 0b111, &mut echoes);
            s.max_paths_per_chirp = s.max_paths_per_chirp.max(echoes.len());
            for e in echoes.iter().filter(|e| e.bounces == 0) {
                let vr = (e.path[0][0].rate_m_s / 2.0).abs();
                s.max_radial_speed_m_s = s.max_radial_speed_m_s.max(vr);
                if vr > vmax {
                    let sc = &w.objs.scatterers[e.scatterer_id as usize];
                    let field = match sc.mover {
                        Some(m) => w.objs.movers[m].speed_field.clone(),
                        None => self.platform_speed_field(),
                    };
                    return Err(self.error_at(
                        &field,
                        SceneErrorKind::SpeedAboveMax {
                            speed_m_s: vr,
                            max_m_s: vmax,
                        },
                    ));
                }
            }
            let _ = paths
                .iter()
                .filter(|p| matches!(p, PathSpec::Mirror { .. }))
                .count();
        }
        if s.frames == 0 {
            s.min_speed_m_s = 0.0;
        }
        Ok(s)
    }

    fn platform_speed_field(&self) -> String {
        if self.spec.platform.speed_profile.is_some() {
            "platform.speed_profile".into()
        } else {
            "platform.speed_m_s".into()
        }
    }
}
