//! Truth self-consistency and motion statistics of every platform kind.

mod common;

use common::scene;
use egoradar_scene::SimWorld;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

const UGV: &str = r#"
radar_cfg = "c.cfg"
duration_s = 2.0
seed = 5
[platform]
kind = "ugv"
heading_deg = 30.0
speed_profile = [[0.0, 0.2], [0.8, 0.9], [2.0, -0.3]]
path = [{ straight_m = 0.3 }, { turn_deg = 60.0, radius_m = 0.8 }, { straight_m = 1.0 }]
[platform.mount]
position_m = [0.2, -0.1, 0.3]
yaw_deg = 20.0
pitch_deg = 5.0
roll_deg = 3.0
[platform.ugv]
suspension_mm = 1.0
suspension_pitch_deg = 0.2
suspension_roll_deg = 0.2
"#;

const UAV: &str = r#"
radar_cfg = "c.cfg"
duration_s = 3.0
seed = 9
[platform]
kind = "uav"
start_m = [0.0, 0.0, 1.2]
heading_deg = 90.0
speed_m_s = 0.21
[platform.mount]
position_m = [0.12, 0.0, -0.05]
[platform.uav]
vibration_um = 20.0
vibration_hz = 150.0
bob_cm = 1.5
bob_hz = 2.0
wobble_deg = 2.0
gust_m_s2 = 0.1
"#;

const HANDHELD: &str = r#"
radar_cfg = "c.cfg"
duration_s = 3.0
seed = 11
[platform]
kind = "handheld"
start_m = [0.0, -0.5, 0.0]
heading_deg = 90.0
speed_m_s = 0.35
[platform.handheld]
gait_hz = 1.9
bounce_cm = 2.0
stick_m = 0.95
swing_deg = 4.0
swing_hz = 0.5
"#;

/// Five-point central difference `(−p(t+2h) + 8p(t+h) − 8p(t−h) + p(t−2h))/(12h)`
/// (truncation O(h⁴)), taken inside one physics step so no knot is straddled.
fn check_velocity(w: &SimWorld, seed: u64) {
    let mut r = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let dt = 1e-3;
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let k: f64 = (r.random_range(0.1..w.duration_s() - 0.1) / dt).floor();
        let t = (k + r.random_range(0.1..0.9)) * dt;
        let p = |x: f64| w.truth_at(x).position_m;
        let fd = (-p(t + 2.0 * h) + p(t + h) * 8.0 - p(t - h) * 8.0 + p(t - 2.0 * h)) / (12.0 * h);
        let v = w.truth_at(t).velocity_world_m_s;
        worst = worst.max((fd - v).norm());
    }
    assert!(worst < 1e-8, "worst |fd − v| = {worst:e} m/s");
}

#[test]
fn truth_velocity_is_the_derivative_of_the_position_for_every_platform() {
    for (i, text) in [UGV, UAV, HANDHELD].iter().enumerate() {
        let w = scene(text).build().unwrap();
        check_velocity(&w, i as u64);
    }
}

#[test]
fn truth_fields_agree() {
    let w = scene(UGV).build().unwrap();
    let t = w.truth_at(0.77);
    let vr = t.world_from_radar.rotation.inverse() * t.velocity_world_m_s;
    assert!((vr - t.velocity_radar_m_s).norm() < 1e-15);
    assert!((t.speed_m_s - t.velocity_world_m_s.norm()).abs() < 1e-15);
    assert!((t.heading_rad - vr.x.atan2(vr.y)).abs() < 1e-15);
}

const CONST_UGV: &str = r#"
radar_cfg = "c.cfg"
duration_s = 1.0
[platform]
kind = "ugv"
heading_deg = 123.0
speed_m_s = 0.37
[platform.mount]
position_m = [0.1, 0.05, 0.3]
yaw_deg = 30.0
[platform.ugv]
suspension_mm = 0.0
suspension_pitch_deg = 0.0
suspension_roll_deg = 0.0
"#;

#[test]
fn constant_speed_ugv_reports_that_speed_at_every_chirp() {
    let w = scene(CONST_UGV).build().unwrap();
    let cfg = w.radar_config().clone();
    let mut worst: f64 = 0.0;
    for f in 0..w.num_frames() {
        for l in 0..cfg.num_loops() {
            for c in 0..cfg.chirps_per_loop() {
                let t = w.chirp_truth(f, l, c);
                worst = worst.max((t.speed_m_s - 0.37).abs());
                // Radar yawed 30° left of travel: the velocity sits 30° toward +x.
                assert!((t.heading_rad - 30f64.to_radians()).abs() < 1e-12);
            }
        }
    }
    assert!(worst < 1e-12, "worst speed error {worst:e} m/s");
}

/// Amplitude and frequency of the strongest tone of `x` (sampled at `fs`) in `[f0, f1]`,
/// Hann-windowed DFT on a 0.02 Hz grid (amplitude = 2|X|/Σw).
fn tone(x: &[f64], fs: f64, f0: f64, f1: f64) -> (f64, f64) {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / (n - 1) as f64).cos())
        .collect();
    let sw: f64 = w.iter().sum();
    let mut best = (0.0, 0.0);
    let mut f = f0;
    while f <= f1 {
        let (mut re, mut im) = (0.0, 0.0);
        for i in 0..n {
            let ph = std::f64::consts::TAU * f * i as f64 / fs;
            re += w[i] * (x[i] - mean) * ph.cos();
            im -= w[i] * (x[i] - mean) * ph.sin();
        }
        let a = 2.0 * (re * re + im * im).sqrt() / sw;
        if a > best.0 {
            best = (a, f);
        }
        f += 0.02;
    }
    best
}

#[test]
fn uav_shows_rotor_vibration_bob_and_wobble() {
    let w = scene(UAV).build().unwrap();
    // Vibration: z acceleration around 150 Hz, 4 kHz for 1 s → displacement A = a/ω².
    let fs = 4000.0;
    let acc: Vec<f64> = (0..4000)
        .map(|i| w.truth_at(1.0 + i as f64 / fs).acceleration_world_m_s2.z)
        .collect();
    let (a, f) = tone(&acc, fs, 130.0, 170.0);
    let disp_um = a / (std::f64::consts::TAU * f).powi(2) * 1e6;
    assert!((145.0..=155.0).contains(&f), "vibration at {f} Hz");
    assert!(
        (14.0..=26.0).contains(&disp_um),
        "vibration amplitude {disp_um} µm"
    );
    // Bob: z position, 100 Hz over 2.5 s.
    let z: Vec<f64> = (0..250)
        .map(|i| w.truth_at(0.4 + i as f64 / 100.0).position_m.z)
        .collect();
    let (a, f) = tone(&z, 100.0, 1.0, 3.0);
    assert!((f - 2.0).abs() < 0.25, "bob at {f} Hz");
    assert!((0.009..=0.021).contains(&a), "bob amplitude {a} m");
    // Wobble: tilt of the body z axis, a few degrees.
    let tilt = (0..300)
        .map(|i| {
            let r = w.truth_at(0.2 + i as f64 * 0.01).world_from_radar.rotation;
            (r * Vector3::z()).z.clamp(-1.0, 1.0).acos().to_degrees()
        })
        .fold(0.0, f64::max);
    assert!((0.5..=8.0).contains(&tilt), "max tilt {tilt}°");
    // It still flies its path: mean speed near 0.21 m/s.
    let mean_v = (0..30)
        .map(|f| w.frame_truth(f).truth.velocity_world_m_s.y)
        .sum::<f64>()
        / 30.0;
    assert!((mean_v - 0.21).abs() < 0.03, "mean forward speed {mean_v}");
}

#[test]
fn handheld_shows_gait_bounce_and_swing() {
    let w = scene(HANDHELD).build().unwrap();
    let n = 260;
    let z: Vec<f64> = (0..n)
        .map(|i| w.truth_at(0.2 + i as f64 / 100.0).position_m.z)
        .collect();
    let (a, f) = tone(&z, 100.0, 1.0, 3.0);
    assert!((f - 1.9).abs() < 0.2, "bounce at {f} Hz");
    assert!((0.014..=0.026).contains(&a), "bounce amplitude {a} m");
    // Swing: the stick tip's lateral (world x) excursion ≈ 0.95·sin(4°) = 6.6 cm at 0.5 Hz.
    let x: Vec<f64> = (0..n)
        .map(|i| w.truth_at(0.2 + i as f64 / 100.0).position_m.x)
        .collect();
    let (a, f) = tone(&x, 100.0, 0.3, 0.8);
    assert!((f - 0.5).abs() < 0.15, "swing at {f} Hz");
    assert!((0.04..=0.09).contains(&a), "swing amplitude {a} m");
    // Height of the radar ≈ hand height 1.0 m.
    assert!((w.truth_at(1.0).position_m.z - 1.0).abs() < 0.06);
}

#[test]
fn imu_reads_gravity_and_rotation() {
    let w = scene(CONST_UGV).build().unwrap();
    let s = w.imu_samples(0.0, 1.0);
    assert_eq!(s.len(), 200);
    let mean_z = s.iter().map(|x| x.accel_m_s2[2]).sum::<f64>() / s.len() as f64;
    // Specific force at constant velocity: +g on the radar's z (up), within bias + noise.
    assert!((mean_z - 9.80665).abs() < 0.02, "mean f_z {mean_z}");
    let mean_gz = s.iter().map(|x| x.gyro_rad_s[2]).sum::<f64>() / s.len() as f64;
    assert!(mean_gz.abs() < 2e-3);
    let u = scene(UGV).build().unwrap();
    // On the arc (curvature 1/0.8 m at ≈ 0.3–0.9 m/s), the yaw rate shows on the gyro.
    let g = u.imu_samples(0.5, 1.5);
    assert!(
        g.iter()
            .any(|x| x.gyro_rad_s.iter().map(|v| v.abs()).fold(0.0, f64::max) > 0.3)
    );
}

#[test]
fn platform_pose_composed_with_the_mount_is_the_radar_pose() {
    for text in [UGV, UAV, HANDHELD] {
        let w = scene(text).build().unwrap();
        let mount = w.platform_from_radar();
        for i in 0..20 {
            let t = 0.1 + i as f64 * 0.13;
            let radar = w.truth_at(t).world_from_radar;
            let composed = w.world_from_platform_at(t) * mount;
            let dp = (composed.translation.vector - radar.translation.vector).norm();
            let da = composed.rotation.angle_to(&radar.rotation);
            assert!(dp < 1e-12 && da < 1e-12, "t = {t}: {dp:e} m, {da:e} rad");
        }
    }
    // The handheld's platform is the stick at the hand: the radar sits 0.95 m away (the stick,
    // no extra mount offset here), and the hand's pivot moves differently from the tip.
    let w = scene(HANDHELD).build().unwrap();
    let arm = |t: f64| {
        w.world_from_platform_at(t).translation.vector
            - w.truth_at(t).world_from_radar.translation.vector
    };
    assert!((arm(1.3).norm() - 0.95).abs() < 1e-9, "{}", arm(1.3).norm());
    assert!((arm(0.5) - arm(2.0)).norm() > 1e-3, "the stick swings");
    // The UGV's mount offset [0.2, -0.1, 0.3] m separates platform and radar by its length.
    let w = scene(UGV).build().unwrap();
    let d = (w.world_from_platform_at(0.7).translation.vector
        - w.truth_at(0.7).world_from_radar.translation.vector)
        .norm();
    assert!((d - (0.2f64 * 0.2 + 0.1 * 0.1 + 0.3 * 0.3).sqrt()).abs() < 1e-12);
}

/// Truth is the motion of the virtual array's phase centre c (docs/PHYSICS.md §4): its position
/// is `world_from_radar · c`, its velocity the derivative of that position, and it moves at RX1's
/// velocity plus `ω × R·c` — measurably different on the swinging handheld.
#[test]
fn truth_is_the_motion_of_the_array_phase_centre() {
    let w = scene(HANDHELD).build().unwrap();
    let c = w.reference_point_m();
    // IWR1843BOOST, TX1+TX2+TX3 × 4 RX: c = (1.75, 0, 1/6)·d, d = λ_77/2.
    let d = egoradar_radar::element_spacing_m();
    assert!(
        (c - nalgebra::Vector3::new(1.75 * d, 0.0, d / 6.0)).norm() < 1e-12,
        "{c:?}"
    );
    let mut largest_lever_m_s: f64 = 0.0;
    for i in 0..20 {
        let t = 0.2 + i as f64 * 0.11;
        let tr = w.truth_at(t);
        let p = tr.world_from_radar * nalgebra::Point3::from(c);
        assert!((p.coords - tr.position_m).norm() < 1e-12);
        let h = 1e-6;
        let fd = (w.truth_at(t + h).position_m - w.truth_at(t - h).position_m) / (2.0 * h);
        assert!((fd - tr.velocity_world_m_s).norm() < 1e-6, "t = {t}");
        // RX1's velocity by finite differences of the radar origin.
        let o = |t: f64| w.truth_at(t).world_from_radar.translation.vector;
        let v_rx1 = (o(t + h) - o(t - h)) / (2.0 * h);
        let lever = tr
            .angular_velocity_world_rad_s
            .cross(&(tr.world_from_radar.rotation * c));
        assert!(
            (tr.velocity_world_m_s - v_rx1 - lever).norm() < 1e-6,
            "t = {t}"
        );
        largest_lever_m_s = largest_lever_m_s.max(lever.norm());
    }
    assert!(
        largest_lever_m_s > 1e-4,
        "the swing turns the radar: {largest_lever_m_s}"
    );
}
