//! A mover among static reflectors is labelled dynamic, and degenerate scenes give a reason
//! (never a panic, never NaN) for every method.

mod common;

use common::*;
use egoradar_estimator::{
    FrameInput, FrontEnd, FrontEndConfig, METHOD_NAMES, NoEstimate, PointLabel, frame_mid_time_s,
    make_estimator,
};
use nalgebra::Vector3;

#[test]
fn a_crossing_mover_is_labelled_dynamic() {
    let cfg = paper_cfg();
    let statics = vec![
        Target::static_at(4.5, -30.0, 100.0),
        Target::static_at(5.5, 5.0, 100.0),
        Target::static_at(6.0, 35.0, 100.0),
    ];
    // 1 m/s, crossing the field of view diagonally (45° to the radar's line of travel).
    let mover = Target {
        p0: Vector3::new(-1.2, 3.2, 0.0),
        v: Vector3::new(
            std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
            0.0,
        ),
        amp: 100.0,
        phase: 0.1,
    };
    let mut targets = statics.clone();
    targets.push(mover);
    let scene = Scene::moving(0.5, 0.0, targets);
    let mut fe = FrontEnd::new(&cfg, FrontEndConfig::default()).unwrap();
    let mut est = make_estimator("radartrack", 3).unwrap();
    let (mut seen, mut dynamic) = (0, 0);
    let frames = 24;
    for f in 0..frames {
        let frame = synth_frame(&cfg, &scene, f, 0);
        let prod = fe.process(&frame).unwrap();
        let t = frame_mid_time_s(&cfg, f);
        let rel = mover.p0 + mover.v * t - (scene.radar_p0 + scene.radar_v * t);
        let (r, az) = (rel.norm(), rel.x.atan2(rel.y));
        let Some((i, _)) = prod
            .points
            .iter()
            .enumerate()
            .filter(|(_, p)| (p.range_m - r).abs() < 0.1 && (p.azimuth_rad - az).abs() < 0.05)
            .min_by(|a, b| (a.1.range_m - r).abs().total_cmp(&(b.1.range_m - r).abs()))
        else {
            continue;
        };
        seen += 1;
        let e = est
            .estimate(&FrameInput::new(&frame, &cfg).with_front_end(&prod))
            .unwrap_or_else(|e| panic!("frame {f}: {e}"));
        if e.diagnostics.labels[i] == PointLabel::Dynamic {
            dynamic += 1;
        }
        assert!(
            (e.speed_m_s - 0.5).abs() < 2e-3,
            "frame {f}: {}",
            e.speed_m_s
        );
    }
    assert!(
        seen >= frames * 9 / 10,
        "mover detected in {seen}/{frames} frames"
    );
    assert!(
        dynamic as f64 >= 0.95 * seen as f64,
        "mover dynamic in {dynamic}/{seen} frames"
    );
}

/// Run every method on a frame; each must give a finite estimate or a reason.
fn all_methods(
    cfg: &egoradar_radar::RadarConfig,
    scene: &Scene,
    prior: Option<f64>,
) -> Vec<(&'static str, Result<f64, NoEstimate>)> {
    let frame = synth_frame(cfg, scene, 0, 9);
    METHOD_NAMES
        .iter()
        .map(|&m| {
            let mut est = make_estimator(m, 5).unwrap();
            let r = est
                .estimate(&FrameInput::new(&frame, cfg).with_heading_prior(prior))
                .map(|e| e.speed_m_s);
            if let Ok(s) = r {
                assert!(s.is_finite() && s >= 0.0, "{m}: {s}");
            }
            (m, r)
        })
        .collect()
}

#[test]
fn degenerate_scenes_give_reasons() {
    let cfg = small_cfg();
    // Empty scene, with and without noise.
    let mut empty = Scene::moving(0.5, 0.0, vec![]);
    for noise in [0.0, 1.0] {
        empty.noise_power = noise;
        for (m, r) in all_methods(&cfg, &empty, None) {
            let e = r.expect_err(m);
            assert!(!e.to_string().is_empty());
        }
    }
    // A single static point, heading unknown: no method can resolve it, and the IMU methods
    // have no data.
    let one = Scene::moving(0.5, 0.0, vec![Target::static_at(3.0, 10.0, 100.0)]);
    for (m, r) in all_methods(&cfg, &one, None) {
        match r {
            Err(NoEstimate::TooFewStatic { found, needed }) => assert!(found < needed, "{m}"),
            Err(NoEstimate::Underdetermined {
                points, unknowns, ..
            }) => assert!(points <= unknowns, "{m}"),
            Err(NoEstimate::NoImuData { .. }) => {
                assert!(m == "imu" || m == "radar-inertial", "{m}")
            }
            other => panic!("{m}: {other:?}"),
        }
    }
    // All dynamic: the radar moves but the points move alternately ±0.8 m/s along y, so no
    // three of them fit one ego-velocity better than 0.49 m/s (checked by least squares on every
    // triple). Random movers often do fit (a 4-point, 2-unknown scene is easily ambiguous).
    let mv = |r: f64, az: f64, vy: f64| Target {
        v: Vector3::new(0.0, vy, 0.0),
        ..Target::static_at(r, az, 100.0)
    };
    let movers = vec![
        mv(2.0, -30.0, 0.8),
        mv(3.0, 0.0, -0.8),
        mv(4.0, 20.0, 0.8),
        mv(5.0, 45.0, -0.8),
    ];
    for (m, r) in all_methods(&cfg, &Scene::moving(0.3, 0.0, movers), None) {
        assert!(r.is_err(), "{m}: estimated {r:?} on an all-dynamic scene");
    }
    // Above the maximum radial velocity (small cfg: ≈ 4.4 m/s): 5.5 m/s along boresight.
    let fast = Scene::moving(
        5.5,
        0.0,
        vec![
            Target::static_at(3.0, 0.0, 100.0),
            Target::static_at(3.6, -20.0, 100.0),
            Target::static_at(4.3, 25.0, 100.0),
        ],
    );
    for prior in [None, Some(0.0)] {
        for (m, r) in all_methods(&cfg, &fast, prior) {
            assert!(
                r.is_err(),
                "{m} (prior {prior:?}): estimated {r:?} above v_max"
            );
        }
    }
}
