//! The rooms suite (`scenes/rooms/`), first 20 frames: furnished rooms with walkers and robot cars, the kind of
//! scene issue #13's held-out judgement uses (≥ 80 % of frames, MAE ≤ 50 mm/s, no "ok"
//! estimate off by more than 1 m/s). Asserted: the line that holds, in the ideal world with and
//! without the platform prior — no method's "ok" estimate is off by more than 1 m/s or above
//! v_max, and the best radar-only method (the most frames estimated, then the lower MAE) is
//! within 50 mm/s MAE.
//! Printed: frames estimated and MAE per scene and method, the figures docs/SCENES.md records
//! (the frame-count line is not met: it is a finding, and the docs say why).

use egoradar_bench::{RunOptions, folder_suite, load_scene, run_scene};
use egoradar_estimator::METHOD_NAMES;
use std::path::Path;

/// The methods that use the IMU; every other one is radar-only.
const FUSES_THE_IMU: [&str; 2] = ["imu", "radar-inertial"];

#[test]
fn no_method_returns_garbage_in_the_rooms() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/rooms");
    let suite = folder_suite(&dir).unwrap();
    assert_eq!(suite.len(), 4, "the rooms suite holds four scenes");
    for prior in [false, true] {
        let opts = RunOptions {
            methods: METHOD_NAMES.iter().map(|m| m.to_string()).collect(),
            platform_prior: prior,
            // Two thirds of each scene: every mover has come into view by then.
            max_frames: Some(20),
            ..Default::default()
        };
        for e in &suite {
            let scene = load_scene(e).unwrap();
            let cfg: egoradar_radar::RadarConfig = e
                .resolve_cfg(&scene.spec.radar_cfg)
                .unwrap()
                .parse()
                .unwrap();
            let v_max = cfg.max_velocity_m_s();
            let run = run_scene(e, &opts, &|_| {}).unwrap();
            let mut methods: Vec<&str> = run.rows.iter().map(|r| r.method.as_str()).collect();
            methods.sort_unstable();
            methods.dedup();
            assert_eq!(methods.len(), METHOD_NAMES.len(), "{}", e.name);
            let mut best: Option<(f64, &str, usize, usize)> = None;
            for m in methods {
                let rows: Vec<_> = run.rows.iter().filter(|r| r.method == m).collect();
                let errs: Vec<f64> = rows
                    .iter()
                    .filter_map(|r| r.estimand_abs_error_m_s())
                    .collect();
                let mae = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
                eprintln!(
                    "prior {prior:5} {:16} {m:15} {:2}/{:2} frames, MAE {:7.2} mm/s, worst {:7.1} mm/s",
                    e.name,
                    errs.len(),
                    rows.len(),
                    mae * 1e3,
                    errs.iter().fold(0.0f64, |a, &b| a.max(b)) * 1e3
                );
                for r in &rows {
                    if let (Some(err), Some(s)) = (r.estimand_abs_error_m_s(), r.speed_m_s) {
                        assert!(
                            err <= 1.0 && s <= v_max,
                            "{} frame {} {m}: {s:.3} m/s, {err:.3} m/s off (v_max {v_max:.3})",
                            e.name,
                            r.frame
                        );
                    }
                }
                if !FUSES_THE_IMU.contains(&m)
                    && !errs.is_empty()
                    && best
                        .is_none_or(|(b, _, k, _)| errs.len() > k || (errs.len() == k && mae < b))
                {
                    best = Some((mae, m, errs.len(), rows.len()));
                }
            }
            let (mae, m, k, n) = best.expect("some radar-only method estimates");
            eprintln!(
                "prior {prior:5} {:16} best radar-only {m}: {k}/{n}, MAE {:.2} mm/s",
                e.name,
                mae * 1e3
            );
            assert!(mae <= 0.05, "{}: {m} MAE {mae}", e.name);
        }
    }
}
