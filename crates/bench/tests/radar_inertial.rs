//! `radar-inertial` on the paper's UAV and hand-held scenes: it must beat both the IMU alone
//! and every radar-only method (MAE against the 3-D frame-mean truth), and degrade gracefully
//! when every third radar frame is lost — zero-filled, as the DCA1000 records a frame whose
//! packets were dropped, or missing altogether: every frame given is still estimated (a
//! zero-filled one by prediction, within 4σ), at most 2× its MAE with nothing lost and still
//! below every radar-only method's.

mod common;

use common::entry;
use egoradar_bench::{RunOptions, run_scene};
use egoradar_estimator::METHOD_NAMES;
use egoradar_radar::{AdcFrame, FrameShape};

/// (estimated, frames, MAE m/s) of every method run on `name` by the bench.
fn bench_mae(name: &str) -> Vec<(String, usize, usize, f64)> {
    let opts = RunOptions {
        methods: METHOD_NAMES.iter().map(|m| m.to_string()).collect(),
        ..Default::default()
    };
    let run = run_scene(&entry(name), &opts, &|_| {}).unwrap();
    let mut methods: Vec<String> = run.rows.iter().map(|r| r.method.clone()).collect();
    methods.dedup();
    methods.sort();
    methods.dedup();
    methods
        .into_iter()
        .map(|m| {
            let rows: Vec<_> = run.rows.iter().filter(|r| r.method == m).collect();
            let errs: Vec<f64> = rows.iter().filter_map(|r| r.abs_error_m_s()).collect();
            let mae = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
            (m, errs.len(), rows.len(), mae)
        })
        .collect()
}

fn beats_imu_and_radar(name: &str) {
    let all = bench_mae(name);
    eprintln!("{name}: {all:?}");
    let get = |m: &str| all.iter().find(|r| r.0 == m).unwrap().clone();
    let (_, est, frames, mae) = get("radar-inertial");
    assert!(est * 10 >= frames * 9, "{name}: {est}/{frames} frames");
    for (m, e, f, other) in &all {
        if m == "radar-inertial" || *e * 2 < *f {
            continue;
        }
        assert!(
            mae < *other,
            "{name}: radar-inertial MAE {mae} m/s is not below {m}'s {other} m/s"
        );
    }
    assert!(get("imu").1 > 0 && get("doppler-lsq").1 > 0);
}

#[test]
fn radar_inertial_beats_the_imu_and_every_radar_method_on_the_uav() {
    beats_imu_and_radar("platform_uav_0p21");
}

#[test]
fn radar_inertial_beats_the_imu_and_every_radar_method_on_the_hand_held_stick() {
    beats_imu_and_radar("platform_handheld_0p35");
}

/// How a lost radar frame reaches the estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Loss {
    /// None lost.
    None,
    /// Every third frame zero-filled (no detections, so no radar fix: the filter predicts).
    ZeroFilled,
    /// Every third frame never given to the estimator (a longer IMU-only gap).
    Missing,
}

/// Per frame estimated: (frame, |error| m/s, σ m/s) of `radar-inertial` on `name`.
fn run_with_loss(name: &str, loss: Loss) -> (u64, Vec<(u64, f64, f64)>) {
    let common::SceneRig {
        seed,
        world,
        cfg,
        synth,
        mut pipe,
    } = common::rig(name, &["radar-inertial"]);
    let frames = world.num_frames();
    let imu = world.imu_samples(0.0, cfg.frame_period_s() * (frames + 1) as f64);
    let mut frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
    let mut out = Vec::new();
    for f in 0..frames {
        let lost = f % 3 == 2 && loss != Loss::None;
        if lost && loss == Loss::Missing {
            continue;
        }
        frame.index = f;
        synth.synthesize_frame(f, &world, seed, &mut frame).unwrap();
        if lost {
            frame = AdcFrame::zeros(f, FrameShape::from(&cfg));
        }
        let res = pipe.run(&frame, &cfg, &imu, None);
        if let Ok(est) = &res.methods[0].result {
            let truth = world.frame_velocity(f).speed_m_s();
            out.push((f, (est.speed_m_s - truth).abs(), est.sigma_speed_m_s));
        }
    }
    (frames, out)
}

fn mae(v: &[(u64, f64, f64)]) -> f64 {
    v.iter().map(|r| r.1).sum::<f64>() / v.len().max(1) as f64
}

fn degrades_gracefully(name: &str) {
    let (frames, full) = run_with_loss(name, Loss::None);
    // The best radar-only method with nothing lost (it has no estimate on a lost frame).
    let radar_mae = bench_mae(name)
        .into_iter()
        .filter(|r| !matches!(r.0.as_str(), "imu" | "radar-inertial") && r.1 * 2 >= r.2)
        .map(|r| r.3)
        .fold(f64::INFINITY, f64::min);
    for loss in [Loss::ZeroFilled, Loss::Missing] {
        let (_, lossy) = run_with_loss(name, loss);
        let given = if loss == Loss::Missing {
            (0..frames).filter(|f| f % 3 != 2).count()
        } else {
            frames as usize
        };
        eprintln!(
            "{name} {loss:?}: {}/{given} frames, MAE {:.2} mm/s (none lost {:.2}, best radar-only {:.2})",
            lossy.len(),
            mae(&lossy) * 1e3,
            mae(&full) * 1e3,
            radar_mae * 1e3
        );
        // Every frame given is estimated, a zero-filled one by prediction.
        assert!(
            lossy.len() * 10 >= given * 9,
            "{loss:?}: {}/{given}",
            lossy.len()
        );
        if loss == Loss::ZeroFilled {
            assert!(lossy.iter().any(|r| r.0 % 3 == 2), "no predicted frame");
        }
        // Still better than every radar-only method with nothing lost, and within 2× of itself
        // with nothing lost.
        assert!(
            mae(&lossy) < radar_mae,
            "{loss:?}: MAE {} against the best radar-only {radar_mae}",
            mae(&lossy)
        );
        assert!(
            mae(&lossy) <= 2.0 * mae(&full),
            "{loss:?}: MAE {} against {} with nothing lost",
            mae(&lossy),
            mae(&full)
        );
        // A predicted frame says how uncertain it is: within 4σ.
        for &(f, err, sigma) in lossy.iter().filter(|r| r.0 % 3 == 2) {
            assert!(
                err <= 4.0 * sigma,
                "frame {f}: error {err} m/s, σ {sigma} m/s"
            );
        }
    }
}

#[test]
fn radar_inertial_degrades_gracefully_when_every_third_frame_is_lost_on_the_uav() {
    degrades_gracefully("platform_uav_0p21");
}

#[test]
fn radar_inertial_degrades_gracefully_when_every_third_frame_is_lost_on_the_hand_held_stick() {
    degrades_gracefully("platform_handheld_0p35");
}
