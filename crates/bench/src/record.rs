//! Recording runs for the rerun viewer: converts scene truth, the front end's product and the
//! estimates into `egoradar_viz`'s plain-data views, one `.rrd` per scene.
//!
//! The world parts are optional so that a real capture (no world, no truth) records the same way.

use egoradar_estimator::{Estimate, FrontEndProduct, NoEstimate, PointLabel as EstLabel};
use egoradar_radar::RadarConfig;
use egoradar_scene::{FrameTruth, SimWorld, StaticShape};
use egoradar_viz::model::{
    BoxView, Heatmap, MethodEstimate, PhaseTrack, PointLabel, PointView, Pose, RadarView, RayView,
    ScattererView, SeriesView, WorldFrame, WorldStatic,
};
use egoradar_viz::{Recorder, VizError};
use nalgebra::{Isometry3, Matrix3, Rotation3, UnitQuaternion};
use num_complex::Complex64;
use std::path::{Path, PathBuf};

/// Azimuth cells of the range–azimuth heatmap (sin θ uniformly in [−1, 1]).
pub(crate) const AZIMUTH_CELLS: usize = 64;

fn quat_xyzw(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}

fn pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    Pose {
        translation_m: [t.x, t.y, t.z],
        rotation_xyzw: quat_xyzw(&iso.rotation),
    }
}

/// The static world of a scene as boxes: boxes as they are, specular planes as 1 cm slabs;
/// planes facing up (|n_z| > 0.9) are floors, the others walls.
pub(crate) fn world_static(world: &SimWorld) -> WorldStatic {
    let mut out = WorldStatic::default();
    for s in world.static_geometry() {
        match s {
            StaticShape::Box {
                half_extents_m,
                pose: p,
                source,
                absorber,
            } => {
                let t = p.translation.vector;
                let b = BoxView {
                    centre_m: [t.x, t.y, t.z],
                    half_size_m: [half_extents_m.x, half_extents_m.y, half_extents_m.z],
                    rotation_xyzw: quat_xyzw(&p.rotation),
                    label: if absorber {
                        format!("{source} (absorber)")
                    } else {
                        source.clone()
                    },
                };
                if source.contains("wall") {
                    out.walls.push(b);
                } else {
                    out.reflectors.push(b);
                }
            }
            StaticShape::Plane {
                center_m,
                normal,
                u,
                half_u_m,
                v,
                half_v_m,
                source,
                ..
            } => {
                // A plane's (u, v, normal) may be left-handed (a reflection, det −1), which
                // `Rotation3::from_matrix` never converges on: flip v (the box is symmetric)
                // and bound the iterations.
                let v = if u.cross(&v).dot(&normal) < 0.0 {
                    -v
                } else {
                    v
                };
                let m = Matrix3::from_columns(&[u, v, normal]);
                let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_eps(
                    &m,
                    f64::EPSILON,
                    64,
                    Rotation3::identity(),
                ));
                let b = BoxView {
                    centre_m: [center_m.x, center_m.y, center_m.z],
                    half_size_m: [half_u_m, half_v_m, 0.005],
                    rotation_xyzw: quat_xyzw(&rot),
                    label: source,
                };
                if normal.z.abs() > 0.9 {
                    out.floor.push(b);
                } else {
                    out.walls.push(b);
                }
            }
        }
    }
    out
}

/// Range–Doppler map in dB, rows = range bins, columns = Doppler bins centred (fftshift).
pub(crate) fn range_doppler_db(p: &FrontEndProduct) -> Heatmap {
    let l = p.n_loops();
    let mut v = Vec::with_capacity(p.n_bins * l);
    for k in 0..p.n_bins {
        for c in 0..l {
            let d = (c + l / 2) % l;
            v.push(10.0 * p.rd_power[k * l + d].max(0.0).log10());
        }
    }
    Heatmap {
        rows: p.n_bins,
        cols: l,
        values_db: v,
    }
}

/// Range–azimuth map in dB: per range bin, the azimuth ULA beamformed at that bin's strongest
/// Doppler (TDM-compensated channel phasors), `sin θ` uniformly over [−1, 1).
pub(crate) fn range_azimuth_db(p: &FrontEndProduct) -> Heatmap {
    let l = p.n_loops();
    let mut z = vec![Complex64::new(0.0, 0.0); p.n_virtual()];
    let mut v = Vec::with_capacity(p.n_bins * AZIMUTH_CELLS);
    for k in 0..p.n_bins {
        let row = &p.rd_power[k * l..(k + 1) * l];
        let d = (0..l)
            .max_by(|&a, &b| row[a].total_cmp(&row[b]))
            .unwrap_or(0);
        let f = p.signed_doppler(d) as f64 / l as f64;
        p.channel_phasors(k, f, None, &mut z);
        for a in 0..AZIMUTH_CELLS {
            let u = -1.0 + 2.0 * a as f64 / AZIMUTH_CELLS as f64;
            let s: Complex64 = p
                .layout
                .azimuth
                .iter()
                .map(|ch| z[ch.v] * p.layout.steering(ch, u, 0.0).conj())
                .sum();
            v.push(10.0 * (s.norm_sqr().max(0.0) as f32).log10());
        }
    }
    Heatmap {
        rows: p.n_bins,
        cols: AZIMUTH_CELLS,
        values_db: v,
    }
}

/// The labels to colour the point cloud by: RadarTrack's, else doppler-lsq's, else the first
/// method that segmented.
fn pick_labels(results: &[(String, Result<Estimate, NoEstimate>)]) -> Option<&[EstLabel]> {
    let by = |name: &str| {
        results
            .iter()
            .find(|(m, r)| m == name && r.as_ref().is_ok_and(|e| !e.diagnostics.labels.is_empty()))
            .and_then(|(_, r)| r.as_ref().ok().map(|e| e.diagnostics.labels.as_slice()))
    };
    by("radartrack").or_else(|| by("doppler-lsq")).or_else(|| {
        results
            .iter()
            .filter_map(|(_, r)| r.as_ref().ok())
            .find(|e| !e.diagnostics.labels.is_empty())
            .map(|e| e.diagnostics.labels.as_slice())
    })
}

/// What the radar saw in a frame, coloured by the estimators' labels.
pub(crate) fn radar_view(
    cfg: &RadarConfig,
    frame: u64,
    p: &FrontEndProduct,
    results: &[(String, Result<Estimate, NoEstimate>)],
) -> RadarView {
    let labels = pick_labels(results);
    let points = p
        .points
        .iter()
        .enumerate()
        .map(|(i, q)| PointView {
            range_m: q.range_m,
            azimuth_rad: q.azimuth_rad,
            elevation_rad: q.elevation_rad,
            radial_velocity_m_s: q.radial_velocity_m_s,
            snr_db: q.snr_db,
            label: match labels.and_then(|l| l.get(i)) {
                Some(EstLabel::Static) => PointLabel::Static,
                Some(EstLabel::Dynamic) => PointLabel::Dynamic,
                _ => PointLabel::Unlabeled,
            },
        })
        .collect();
    let phases = results
        .iter()
        .find(|(m, _)| m == "radartrack")
        .and_then(|(_, r)| r.as_ref().ok())
        .map(|e| {
            e.diagnostics
                .unwrapped_phases
                .iter()
                .map(|b| PhaseTrack {
                    range_bin: b.range_bin,
                    phase_rad: b.phase_rad.clone(),
                })
                .collect()
        })
        .unwrap_or_default();
    RadarView {
        points,
        range_doppler_db: Some(range_doppler_db(p)),
        range_azimuth_db: Some(range_azimuth_db(p)),
        phase_t0_s: cfg.chirp_ramp_start_s(frame, 0, 0),
        phase_dt_s: cfg.loop_period_s(),
        unwrapped_phase: phases,
    }
}

/// A capture has no world: poses at the identity, no scatterers, no rays.
fn capture_world() -> WorldFrame {
    WorldFrame {
        platform: Pose::IDENTITY,
        radar: Pose::IDENTITY,
        scatterers: Vec::new(),
        rays: Vec::new(),
    }
}

/// The propagation legs of the echoes at `t_s` as rays, each leg once: radar → bounce
/// points → scatterer, coloured by the leg's own bounces (a path going out direct and coming back
/// off the floor shows as a green and a yellow leg; a pair of legs is a path when their bounces
/// sum to at most the scene's order).
pub(crate) fn rays_at(world: &SimWorld, t_s: f64) -> Vec<RayView> {
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for p in world.propagation_paths(t_s) {
        for leg in [p.tx, p.rx] {
            let key: Vec<[u64; 3]> = leg
                .vertices_m
                .iter()
                .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
                .collect();
            if seen.insert(key) {
                out.push(RayView {
                    points_m: leg.vertices_m.iter().map(|v| [v.x, v.y, v.z]).collect(),
                    bounces: u32::from(leg.bounces),
                });
            }
        }
    }
    out
}

/// The true world of a frame: the platform body and the radar at its mount (distinct poses:
/// the handheld's radar is at the stick tip, 0.95 m from the hand), the visible scatterers and
/// the rays, all at the frame's truth instant (its middle loop).
pub(crate) fn world_frame(world: &SimWorld, ft: &FrameTruth) -> WorldFrame {
    let visible: std::collections::BTreeSet<u32> = ft.visible_ids.iter().copied().collect();
    WorldFrame {
        platform: pose(&world.world_from_platform_at(ft.truth.t_s)),
        radar: pose(&ft.truth.world_from_radar),
        scatterers: ft
            .scatterers
            .iter()
            .filter(|s| visible.contains(&s.id))
            .map(|s| ScattererView {
                position_m: [s.position_m.x, s.position_m.y, s.position_m.z],
                is_static: s.is_static,
                id: s.id as u64,
            })
            .collect(),
        rays: rays_at(world, ft.truth.t_s),
    }
}

/// One recording: a scene (with its world) or a real capture (without). It is written under
/// a staging name beside its target, `.NAME.partial-PID`, and moved into place by
/// [`RunRecorder::finish`]; dropped unfinished (the command failed), the staged file is
/// removed, so a failed run leaves no recording behind.
pub struct RunRecorder {
    /// `None` once finished or dropped.
    rec: Option<Recorder>,
    stage: PathBuf,
    target: PathBuf,
    /// An interruption (SIGINT/SIGTERM) removes the unfinished file ([`crate::cleanup`]).
    _unfinished: crate::cleanup::Registration,
}

impl RunRecorder {
    /// Create the recording for `path`; with a world, log its static geometry once.
    pub fn create(path: &Path, world: Option<&SimWorld>) -> Result<Self, VizError> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let stage = path.with_file_name(crate::staging::staging_name(&name));
        let (rec, reg) =
            crate::cleanup::staged_file(&stage, || Recorder::create(&stage, "egoradar")).map_err(
                |e| {
                    // The recorder may have made the file before it failed.
                    let _ = std::fs::remove_file(&stage);
                    named(e, path)
                },
            )?;
        let mut r = RunRecorder {
            rec: Some(rec),
            stage,
            target: path.to_path_buf(),
            _unfinished: reg,
        };
        if let Some(w) = world {
            r.recorder()?.log_static_world(&world_static(w))?;
        }
        Ok(r)
    }

    fn recorder(&mut self) -> Result<&mut Recorder, VizError> {
        self.rec.as_mut().ok_or_else(|| VizError::Finished {
            path: self.target.clone(),
        })
    }

    /// Log one frame: the true world (when there is one), the radar's view and the estimates.
    pub fn log_frame(
        &mut self,
        cfg: &RadarConfig,
        frame: u64,
        t_s: f64,
        world: Option<&SimWorld>,
        product: Option<&FrontEndProduct>,
        results: &[(String, Result<Estimate, NoEstimate>)],
    ) -> Result<(), VizError> {
        let (wf, truth) = match world {
            Some(w) => {
                let ft = w.frame_truth(frame);
                (world_frame(w, &ft), Some(ft.mean.speed_m_s()))
            }
            None => (capture_world(), None),
        };
        self.log(cfg, frame, t_s, &wf, truth, product, results)
    }

    /// Log one frame of a capture (no world): the radar's view, the estimates and, when the
    /// capture has it (`truth.csv`), the true speed, from which the error series follow.
    pub fn log_capture_frame(
        &mut self,
        cfg: &RadarConfig,
        frame: u64,
        t_s: f64,
        truth_speed_m_s: Option<f64>,
        product: Option<&FrontEndProduct>,
        results: &[(String, Result<Estimate, NoEstimate>)],
    ) -> Result<(), VizError> {
        let wf = capture_world();
        self.log(cfg, frame, t_s, &wf, truth_speed_m_s, product, results)
    }

    #[allow(clippy::too_many_arguments)]
    fn log(
        &mut self,
        cfg: &RadarConfig,
        frame: u64,
        t_s: f64,
        wf: &WorldFrame,
        truth: Option<f64>,
        product: Option<&FrontEndProduct>,
        results: &[(String, Result<Estimate, NoEstimate>)],
    ) -> Result<(), VizError> {
        let rv = product.map(|p| radar_view(cfg, frame, p, results));
        let snr_db = product.and_then(|p| {
            let mut s: Vec<f64> = p.points.iter().map(|q| q.snr_db).collect();
            s.sort_by(f64::total_cmp);
            crate::metrics::percentile_sorted(&s, 0.5)
        });
        let series = SeriesView {
            truth_speed_m_s: truth,
            estimates: results
                .iter()
                .map(|(m, r)| MethodEstimate {
                    method: m.clone(),
                    speed_m_s: r.as_ref().ok().map(|e| e.speed_m_s),
                    n_static: r.as_ref().map_or(0, |e| e.n_static),
                    no_estimate_reason: r.as_ref().err().map(|e| e.to_string()),
                })
                .collect(),
            snr_db,
        };
        self.recorder()?
            .log_frame(frame, t_s, wf, rv.as_ref(), &series)
    }

    /// Log a warning on the text log.
    pub fn warn(&mut self, frame: u64, text: &str) -> Result<(), VizError> {
        self.recorder()?.log_warning(frame, text)
    }

    /// Finalise the file and move it into place.
    pub fn finish(mut self) -> Result<(), VizError> {
        let Some(rec) = self.rec.take() else {
            return Err(VizError::Finished {
                path: self.target.clone(),
            });
        };
        let moved = rec
            .finish()
            .map_err(|e| named(e, &self.target))
            .and_then(|()| {
                std::fs::rename(&self.stage, &self.target).map_err(|e| VizError::NotWritten {
                    path: self.target.clone(),
                    reason: format!("moving {} into place: {e}", self.stage.display()),
                })
            });
        if moved.is_err() {
            let _ = std::fs::remove_file(&self.stage);
        }
        moved
    }
}

/// `e` naming the file the user asked for, `target`, not its staging name.
fn named(e: VizError, target: &Path) -> VizError {
    match e {
        VizError::Create { source, .. } => VizError::Create {
            path: target.to_path_buf(),
            source,
        },
        VizError::NotWritten { reason, .. } => VizError::NotWritten {
            path: target.to_path_buf(),
            reason,
        },
        other => other,
    }
}

impl Drop for RunRecorder {
    /// Unfinished (an error on the way): close the staged file and remove it.
    fn drop(&mut self) {
        if let Some(rec) = self.rec.take() {
            drop(rec);
            let _ = std::fs::remove_file(&self.stage);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egoradar_scene::Scene;

    fn handheld() -> SimWorld {
        let p = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/paper/platform_handheld_0p35.toml"
        );
        Scene::from_file(std::path::Path::new(p))
            .unwrap()
            .build()
            .unwrap()
    }

    fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    #[test]
    fn handheld_frame_has_a_distinct_platform_and_floor_rays() {
        let w = handheld();
        let ft = w.frame_truth(5);
        let wf = world_frame(&w, &ft);
        // The hand holds the stick; the radar is at its tip.
        let arm = dist(wf.platform.translation_m, wf.radar.translation_m);
        assert!((arm - 0.95).abs() < 1e-9, "platform–radar {arm} m");
        assert_ne!(wf.platform.rotation_xyzw, [0.0, 0.0, 0.0, 1.0]);
        // Rays: each leg once, from the radar; direct legs end on a visible scatterer, floor
        // legs bounce at z = 0.
        let rays = &wf.rays;
        assert!(rays.iter().any(|r| r.bounces == 0));
        assert!(rays.iter().any(|r| r.bounces == 1));
        for (i, r) in rays.iter().enumerate() {
            assert_eq!(r.points_m.len(), r.bounces as usize + 2);
            assert!(dist(r.points_m[0], wf.radar.translation_m) < 1e-12);
            assert!(rays[..i].iter().all(|o| o != r), "ray {i} repeated");
            let end = *r.points_m.last().unwrap();
            assert!(
                wf.scatterers
                    .iter()
                    .any(|s| dist(s.position_m, end) < 1e-12),
                "ray {i} ends off the scatterers"
            );
            if r.bounces == 1 {
                assert!(
                    r.points_m[1][2].abs() < 1e-9,
                    "bounce at z = {}",
                    r.points_m[1][2]
                );
            }
        }
    }

    #[test]
    fn left_handed_plane_axes_give_the_plane_as_a_box() {
        // stress_corridor's walls: one has (u, v, normal) left-handed; this used to hang.
        let p = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/paper/stress_corridor.toml"
        );
        let w = Scene::from_file(std::path::Path::new(p))
            .unwrap()
            .build()
            .unwrap();
        let boxes = world_static(&w);
        let (mut planes, mut left_handed) = (0, 0);
        for s in w.static_geometry() {
            let StaticShape::Plane {
                center_m,
                normal,
                u,
                v,
                ..
            } = s
            else {
                continue;
            };
            planes += 1;
            if u.cross(&v).dot(&normal) < 0.0 {
                left_handed += 1;
            }
            let b = boxes
                .walls
                .iter()
                .find(|b| b.centre_m == [center_m.x, center_m.y, center_m.z])
                .unwrap();
            assert!(b.half_size_m[2] == 0.005, "a plane is a 1 cm slab");
            let [x, y, z, w] = b.rotation_xyzw;
            let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
            // The slab's thin axis (its z) is the plane's normal, up to sign.
            let n = q * nalgebra::Vector3::z();
            assert!(
                (n.dot(&normal).abs() - 1.0).abs() < 1e-12,
                "{n:?} vs {normal:?}"
            );
        }
        assert_eq!(planes, 2, "the two walls");
        assert!(left_handed > 0, "the case under test is present");
    }
}
