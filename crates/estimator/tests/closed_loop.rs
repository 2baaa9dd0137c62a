//! Noise-free closed loops on the paper's configuration: `radartrack`, `doppler-lsq` and
//! `doppler-argmax` on scenes synthesised by `egoradar-signal` (noiseless) and, as an
//! independent oracle, by the tests' own analytic generator (`common::synth_frame`); and
//! radartrack's mean error near zero speed (the signed per-chirp samples).

mod common;

use common::*;
use egoradar_estimator::{FrameInput, FrontEnd, FrontEndConfig, make_estimator};

const SPEEDS: [f64; 5] = [0.015, 0.1, 0.5, 1.0, 3.0];

/// Both generators.
fn frames(cfg: &egoradar_radar::RadarConfig, scene: &Scene) -> [egoradar_radar::AdcFrame; 2] {
    [signal_frame(cfg, scene, 0), synth_frame(cfg, scene, 0, 1)]
}

fn one_point_errors(method: &str, az_deg: f64) -> Vec<(f64, f64)> {
    let cfg = paper_cfg();
    let mut fe = FrontEnd::new(&cfg, FrontEndConfig::default()).unwrap();
    let mut est = make_estimator(method, 7).unwrap();
    let mut out = Vec::new();
    for &v in &SPEEDS {
        // Radar moves along boresight (heading 0) toward a static point 3 m away at az_deg,
        // with a second one for the redundancy every fit needs (dof ≥ 1).
        let scene = Scene::moving(
            v,
            0.0,
            vec![
                Target::static_at(3.0, az_deg, 100.0),
                Target::static_at(4.2, az_deg - 25.0, 100.0),
            ],
        );
        for frame in frames(&cfg, &scene) {
            let prod = fe.process(&frame).unwrap();
            let input = FrameInput::new(&frame, &cfg)
                .with_front_end(&prod)
                .with_heading_prior(Some(0.0));
            let e = est
                .estimate(&input)
                .unwrap_or_else(|e| panic!("{method} {v} m/s az {az_deg}: {e}"));
            out.push((v, e.speed_m_s - v));
        }
    }
    out
}

#[test]
fn radartrack_two_points_known_heading_within_1mm_s() {
    for az in [0.0, 30.0] {
        for (v, err) in one_point_errors("radartrack", az) {
            assert!(
                err.abs() < 1e-3,
                "radartrack az {az}° v {v}: error {err:+.2e} m/s"
            );
        }
    }
}

fn three_point_scene(v: f64) -> Scene {
    Scene::moving(
        v,
        30.0,
        vec![
            Target::static_at(2.2, -25.0, 100.0),
            Target::static_at(3.0, 10.0, 100.0),
            Target::static_at(4.1, 45.0, 100.0),
        ],
    )
}

#[test]
fn radartrack_three_points_30deg_heading_within_1mm_s() {
    let cfg = paper_cfg();
    let mut est = make_estimator("radartrack", 7).unwrap();
    for &v in &SPEEDS {
        for frame in frames(&cfg, &three_point_scene(v)) {
            let e = est
                .estimate(&FrameInput::new(&frame, &cfg))
                .unwrap_or_else(|e| panic!("{v}: {e}"));
            assert!(
                (e.speed_m_s - v).abs() < 1e-3,
                "v {v}: {} (heading {:?})",
                e.speed_m_s,
                e.heading_rad.map(f64::to_degrees)
            );
            assert_eq!(e.n_static, 3);
        }
    }
}

#[test]
fn doppler_lsq_two_points_known_heading_within_1mm_s() {
    for az in [0.0, 30.0] {
        for (v, err) in one_point_errors("doppler-lsq", az) {
            assert!(
                err.abs() < 1e-3,
                "doppler-lsq az {az}° v {v}: error {err:+.2e} m/s"
            );
        }
    }
}

#[test]
fn doppler_lsq_three_points_speed_and_heading() {
    let cfg = paper_cfg();
    let mut est = make_estimator("doppler-lsq", 7).unwrap();
    for &v in &SPEEDS {
        for frame in frames(&cfg, &three_point_scene(v)) {
            let e = est
                .estimate(&FrameInput::new(&frame, &cfg))
                .unwrap_or_else(|e| panic!("{v}: {e}"));
            let h = e.heading_rad.unwrap().to_degrees();
            assert!((e.speed_m_s - v).abs() < 1e-3, "v {v}: {}", e.speed_m_s);
            assert!((h - 30.0).abs() < 0.5, "v {v}: heading {h}°");
        }
    }
}

#[test]
fn doppler_argmax_two_points_quantisation() {
    let cfg = paper_cfg();
    let bin = cfg.effective_wavelength_m() / (2.0 * cfg.num_loops() as f64 * cfg.loop_period_s());
    for az in [0.0f64, 30.0] {
        let errs = one_point_errors("doppler-argmax", az);
        // Speed = v_r/cos θ: half a bin of v_r becomes half a bin / cos θ of speed, at worst
        // at the point farther off the heading (the fit weighs the two points by cos²).
        let worst = az.abs().max((az - 25.0).abs());
        let lim = bin / 2.0 / worst.to_radians().cos() + 2e-3;
        assert!(
            errs.iter().all(|(_, e)| e.abs() <= lim),
            "{errs:?} (half bin {})",
            bin / 2.0
        );
        assert!(errs.iter().any(|(_, e)| e.abs() > 0.1 * bin), "{errs:?}");
    }
}

/// radartrack near zero speed: per-chirp samples keep their sign (dropping v0 ≤ 0 truncated the
/// noise and biased the mode upward below ≈ 2 mm/s). Noiseless closed loop, and the same with
/// seeded noise at 50 dB per chirp (per-chirp speed samples then scatter by ≈ 0.8 mm/s, so a
/// truncation would bias a 0.5 mm/s mode by tens of per cent): mean over 8 frames within 10 %.
#[test]
fn radartrack_mean_error_within_10_percent_at_sub_mm_s() {
    let cfg = paper_cfg();
    let mut fe = FrontEnd::new(&cfg, FrontEndConfig::default()).unwrap();
    let targets = |_: f64| {
        vec![
            Target::static_at(2.5, -20.0, 100.0),
            Target::static_at(3.2, 5.0, 100.0),
            Target::static_at(4.0, 30.0, 100.0),
        ]
    };
    for &v in &[0.5e-3, 1e-3, 2e-3] {
        for noisy in [false, true] {
            let mut scene = Scene::moving(v, 0.0, targets(v));
            if noisy {
                scene.noise_power = noise_for_chirp_snr(&cfg, 100.0, 50.0);
            }
            let mut est = make_estimator("radartrack", 7).unwrap();
            let frames = 8;
            let mut sum = 0.0;
            for f in 0..frames {
                let frame = synth_frame(&cfg, &scene, f, 40 + f);
                let prod = fe.process(&frame).unwrap();
                let input = FrameInput::new(&frame, &cfg)
                    .with_front_end(&prod)
                    .with_heading_prior(Some(0.0));
                let e = est
                    .estimate(&input)
                    .unwrap_or_else(|e| panic!("{v} m/s frame {f}: {e}"));
                sum += e.speed_m_s;
            }
            let mean = sum / frames as f64;
            eprintln!("radartrack {v:.1e} m/s noisy={noisy}: mean {mean:.4e}");
            assert!(
                (mean - v).abs() <= 0.1 * v,
                "radartrack at {v} m/s (noise {noisy}): mean {mean:.4e} m/s"
            );
        }
    }
}

/// `kellner` below its zero-velocity gate (REVE: |v_r| quantile < 0.05 m/s) reports 0, and its
/// σ then covers the speed it set to zero: σ² = tr(Σ + v̂v̂ᵀ) ≥ |v̂|², so a 15 mm/s radar
/// reads 0 with 2σ ≥ 15 mm/s, not "0 ± 0.03 mm/s".
#[test]
fn kellner_zero_velocity_gate_reports_its_bias_in_sigma() {
    let cfg = paper_cfg();
    let mut fe = FrontEnd::new(&cfg, FrontEndConfig::default()).unwrap();
    let mut est = make_estimator("kellner", 7).unwrap();
    let scene = Scene::moving(
        0.015,
        10.0,
        vec![
            Target::static_at(2.2, -35.0, 100.0),
            Target::static_at(2.9, -12.0, 100.0),
            Target::static_at(3.6, 8.0, 100.0),
            Target::static_at(4.3, 27.0, 100.0),
            Target::static_at(5.0, 44.0, 100.0),
        ],
    );
    let frame = synth_frame(&cfg, &scene, 0, 1);
    let product = fe.process(&frame).unwrap();
    let e = est
        .estimate(&FrameInput::new(&frame, &cfg).with_front_end(&product))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(e.speed_m_s, 0.0, "the gate fires below 0.05 m/s");
    assert!(
        2.0 * e.sigma_speed_m_s >= 0.015,
        "2σ = {} m/s does not reach the true 15 mm/s",
        2.0 * e.sigma_speed_m_s
    );
}
