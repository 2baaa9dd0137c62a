//! Per-frame latency of every estimator on one paper-config frame (546 chirps × 4 RX × 256
//! samples; `scenes/radar/iwr1843_radartrack.cfg`), one core: the front end alone, each method
//! end to end (its own front end included), and each method on a shared front-end product.
//!
//! Frame: radar at 0.5 m/s, heading 10°, three static reflectors and one mover, 20 dB per-chirp
//! SNR, seeded. Run: `cargo bench -p egoradar-estimator --bench latency`.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{Criterion, criterion_group, criterion_main};
use egoradar_estimator::{FrameInput, FrontEnd, FrontEndConfig, METHOD_NAMES, make_estimator};
use egoradar_radar::ImuSample;
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let cfg = paper_cfg();
    let mut targets = vec![
        Target::static_at(2.5, -30.0, 100.0),
        Target::static_at(3.5, 5.0, 100.0),
        Target::static_at(5.0, 35.0, 100.0),
    ];
    targets.push(Target {
        v: Vector3::new(0.7, -0.7, 0.0),
        ..Target::static_at(4.2, -10.0, 100.0)
    });
    let mut scene = Scene::moving(0.5, 10.0, targets);
    scene.noise_power = noise_for_chirp_snr(&cfg, 100.0, 20.0);
    let frame = synth_frame(&cfg, &scene, 0, 42);
    // One frame period of 1 kHz IMU samples at rest (gravity only), for `imu`.
    let imu: Vec<ImuSample> = (0..100)
        .map(|i| ImuSample {
            t_s: i as f64 * 1e-3,
            accel_m_s2: [0.0, 0.0, 9.81],
            gyro_rad_s: [0.0; 3],
        })
        .collect();
    // `radar-inertial` starts once its record spans 0.2 s: the same samples from t = −0.3 s,
    // so that each call runs its start and one full update.
    let imu_ri: Vec<ImuSample> = (0..400)
        .map(|i| ImuSample {
            t_s: i as f64 * 1e-3 - 0.3,
            accel_m_s2: [0.0, 0.0, 9.81],
            gyro_rad_s: [0.0; 3],
        })
        .collect();
    let imu_for = |m: &str| -> &[ImuSample] { if m == "radar-inertial" { &imu_ri } else { &imu } };
    let mut fe = FrontEnd::new(&cfg, FrontEndConfig::default()).unwrap();
    let mut prod = fe.empty_product();
    c.bench_function("front_end", |b| {
        b.iter(|| fe.process_into(black_box(&frame), &mut prod).unwrap())
    });
    fe.process_into(&frame, &mut prod).unwrap();
    for &m in METHOD_NAMES {
        let mut est = make_estimator(m, 1).unwrap();
        c.bench_function(&format!("end_to_end/{m}"), |b| {
            b.iter(|| {
                if m == "imu" || m == "radar-inertial" {
                    est = make_estimator(m, 1).unwrap();
                }
                let input = FrameInput::new(black_box(&frame), &cfg).with_imu(imu_for(m));
                black_box(est.estimate(&input).ok())
            })
        });
        let mut est = make_estimator(m, 1).unwrap();
        c.bench_function(&format!("shared_front_end/{m}"), |b| {
            b.iter(|| {
                if m == "imu" || m == "radar-inertial" {
                    est = make_estimator(m, 1).unwrap();
                }
                let input = FrameInput::new(black_box(&frame), &cfg)
                    .with_front_end(&prod)
                    .with_imu(imu_for(m));
                black_box(est.estimate(&input).ok())
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
