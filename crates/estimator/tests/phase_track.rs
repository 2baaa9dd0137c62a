//! `phase-track` closed loop (noiseless, the independent synthesiser of `common`): the
//! line-of-sight displacement of each tracked static point against the geometry, the window
//! velocity against the truth, and a lock lost to a long occlusion, said, and recovered.

mod common;

use common::*;
use egoradar_estimator::{FrameInput, NoEstimate, SpeedEstimator, make_estimator};

const SPEED: f64 = 0.015;

/// The sub-Doppler run's geometry: three static points, the radar at 15 mm/s (0.3 of a
/// Doppler bin) heading 5°.
fn scene() -> Scene {
    Scene::moving(
        SPEED,
        5.0,
        vec![
            Target::static_at(4.5, -20.0, 100.0),
            Target::static_at(5.5, 8.0, 100.0),
            Target::static_at(6.5, 30.0, 100.0),
        ],
    )
}

/// The change of the range from the radar to the target nearest `range_m` at `t1`, from
/// `t0` to `t1` (m).
fn truth_range_change(sc: &Scene, range_m: f64, t0: f64, t1: f64) -> f64 {
    let r = |tg: &Target, t: f64| (tg.p0 - (sc.radar_p0 + sc.radar_v * t)).norm();
    let tg = sc
        .targets
        .iter()
        .min_by(|a, b| {
            (r(a, t1) - range_m)
                .abs()
                .total_cmp(&(r(b, t1) - range_m).abs())
        })
        .unwrap();
    r(tg, t1) - r(tg, t0)
}

fn run(
    est: &mut dyn SpeedEstimator,
    frames: std::ops::Range<u64>,
    scene_of: impl Fn(u64) -> Option<Scene>,
) -> Vec<(u64, Result<egoradar_estimator::Estimate, NoEstimate>)> {
    let cfg = paper_cfg();
    frames
        .map(|f| {
            let frame = match scene_of(f) {
                Some(sc) => synth_frame(&cfg, &sc, f, 0),
                None => egoradar_radar::AdcFrame::zeros(f, egoradar_radar::FrameShape::from(&cfg)),
            };
            (f, est.estimate(&FrameInput::new(&frame, &cfg)))
        })
        .collect()
}

#[test]
fn phase_track_gives_the_line_of_sight_odometry_and_the_window_velocity() {
    let mut est = make_estimator("phase-track", 1).unwrap();
    let out = run(est.as_mut(), 0..25, |_| Some(scene()));
    let sc = scene();
    for (f, r) in &out {
        match r {
            // Three samples per track before a radial velocity.
            Err(NoEstimate::PhaseNotLocked { locked: 0, .. }) if *f < 2 => {}
            Ok(e) => {
                assert!(*f >= 2, "frame {f}");
                // The mean velocity over the window (0.2–2 s): noiseless and constant, so the
                // truth, to micrometres per second.
                assert!(
                    (e.speed_m_s - SPEED).abs() < 5e-6,
                    "frame {f}: {} m/s",
                    e.speed_m_s
                );
                assert_eq!(e.diagnostics.los_tracks.len(), 3, "frame {f}");
                for l in &e.diagnostics.los_tracks {
                    let truth = truth_range_change(&sc, l.range_m, l.since_s, l.at_s);
                    assert!(
                        (l.displacement_m - truth).abs() <= 1e-3 * truth.abs() + 1e-4,
                        "frame {f}: {} m against {truth} m",
                        l.displacement_m
                    );
                }
            }
            other => panic!("frame {f}: {other:?}"),
        }
    }
    // The last frame: every track locked since frame 0, ≈ 36 mm of closing at these angles,
    // within 0.1 % (+ 0.1 mm) of the geometry — in fact within micrometres.
    let Ok(e) = &out.last().unwrap().1 else {
        panic!()
    };
    for l in &e.diagnostics.los_tracks {
        let truth = truth_range_change(&sc, l.range_m, l.since_s, l.at_s);
        assert!(truth < -0.03, "{truth}");
        assert!(
            (l.displacement_m - truth).abs() < 1e-5,
            "{l:?} against {truth}"
        );
    }
}

#[test]
fn a_gap_the_prediction_cannot_bridge_loses_the_lock_says_so_and_it_recovers() {
    // Frames 8–33 see nothing (2.6 s), and the platform doubles its speed as they start:
    // the phase predicted across the gap from the frequencies on either side is off by
    // tens of radians, the residual is a phase jump, and the first frame back starts new
    // tracks. (Across a gap at constant speed the prediction holds and the tracks go on.)
    let cfg = paper_cfg();
    let t_switch = egoradar_estimator::frame_mid_time_s(&cfg, 8);
    let after = {
        let mut sc = scene();
        let v_a = sc.radar_v;
        sc.radar_v = v_a * 2.0;
        sc.radar_p0 += v_a * t_switch - sc.radar_v * t_switch;
        sc
    };
    let mut est = make_estimator("phase-track", 1).unwrap();
    let out = run(est.as_mut(), 0..40, |f| match f {
        0..8 => Some(scene()),
        8..34 => None,
        _ => Some(after.clone()),
    });
    let ids_before: Vec<u64> = match &out[7].1 {
        Ok(e) => e.diagnostics.los_tracks.iter().map(|l| l.id).collect(),
        other => panic!("frame 7: {other:?}"),
    };
    assert_eq!(ids_before.len(), 3);
    for (f, r) in &out[8..34] {
        assert!(r.is_err(), "frame {f}: {r:?}");
    }
    match &out[34].1 {
        Err(NoEstimate::PhaseNotLocked {
            locked: 0, lost, ..
        }) => assert_eq!(*lost, 3),
        other => panic!("frame 34: {other:?}"),
    }
    // Back after three frames of the new tracks, with new ids, at the new speed.
    let Ok(e) = &out[36].1 else {
        panic!("frame 36: {:?}", out[36].1)
    };
    assert!((e.speed_m_s - 2.0 * SPEED).abs() < 5e-6, "{}", e.speed_m_s);
    for l in &e.diagnostics.los_tracks {
        assert!(!ids_before.contains(&l.id), "{l:?}");
    }
}
