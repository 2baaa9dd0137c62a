//! Echo geometry: image-method multipath, occlusion, the second-order expansion, determinism.

mod common;

use common::{Fnv, scene};
use egoradar_radar::ArrayGeometry;
use egoradar_scene::SimWorld;
use egoradar_signal::{Echo, EchoSource};
use nalgebra::Vector3;

/// Radar at rest at (0, 0, 0.25), radar axes = world axes (heading 90°, reference mount).
fn wall_scene(absorber: bool, max_bounces: u8) -> String {
    let mut s = format!(
        r#"
radar_cfg = "c.cfg"
duration_s = 0.3
[platform]
kind = "ugv"
heading_deg = 90.0
[platform.mount]
position_m = [0.0, 0.0, 0.25]
[platform.ugv]
suspension_mm = 0.0
suspension_pitch_deg = 0.0
suspension_roll_deg = 0.0
[multipath]
max_bounces = {max_bounces}
[[reflectors]]
kind = "point"
position_m = [0.4, 3.0, 0.25]
rcs_dbsm = 0.0
[[reflectors]]
kind = "wall"
start_m = [3.0, 5.0]
end_m = [-3.0, 5.0]
height_m = 2.0
scatterer_spacing_m = 0.0
reflection_coeff = 0.5
"#
    );
    if absorber {
        s.push_str(
            r#"
[[reflectors]]
kind = "absorber"
position_m = [0.2, 1.5, 0.0]
size_m = [0.1, 0.05, 1.0]
"#,
        );
    }
    s
}

fn echoes_at(w: &SimWorld, t: f64) -> Vec<Echo> {
    let mut out = Vec::new();
    w.echoes(t, &mut out);
    out
}

#[test]
fn wall_gives_image_paths_with_the_exact_extra_length() {
    let w = scene(&wall_scene(false, 2)).build().unwrap();
    let t = w.radar_config().chirp_ramp_start_s(1, 5, 1);
    let e = echoes_at(&w, t);
    let geo = ArrayGeometry::iwr1843boost();
    let origin = Vector3::new(0.0, 0.0, 0.25);
    let q = Vector3::new(0.4, 3.0, 0.25);
    let q_img = Vector3::new(0.4, 7.0, 0.25); // mirror across y = 5
    let of = |n: u8| {
        e.iter()
            .filter(|x| x.scatterer_id == 0 && x.bounces == n)
            .collect::<Vec<_>>()
    };
    assert_eq!(of(0).len(), 1);
    assert_eq!(of(1).len(), 2, "tx-via-wall and rx-via-wall");
    assert_eq!(of(2).len(), 1);
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..4 {
            let (ptx, prx) = (origin + geo.tx_m[i], origin + geo.rx_m[j]);
            let direct = (q - ptx).norm() + (q - prx).norm();
            let via_tx = (q_img - ptx).norm() + (q - prx).norm();
            let via_rx = (q - ptx).norm() + (q_img - prx).norm();
            let both = (q_img - ptx).norm() + (q_img - prx).norm();
            worst = worst.max((of(0)[0].path[i][j].length_m - direct).abs());
            let one: Vec<f64> = of(1).iter().map(|x| x.path[i][j].length_m).collect();
            let d1 = (one[0] - via_tx).abs().min((one[0] - via_rx).abs());
            let d2 = (one[1] - via_tx).abs().min((one[1] - via_rx).abs());
            worst = worst.max(d1).max(d2);
            worst = worst.max((of(2)[0].path[i][j].length_m - both).abs());
            // The mirror return of the radar itself: |M(p_tx) − p_rx|.
            let m = e
                .iter()
                .find(|x| x.scatterer_id == 1 && x.bounces == 1)
                .unwrap();
            let img_tx = Vector3::new(ptx.x, 10.0 - ptx.y, ptx.z);
            worst = worst.max((m.path[i][j].length_m - (img_tx - prx).norm()).abs());
        }
    }
    assert!(worst < 1e-9, "worst length error {worst:e} m");
    // Extra length of the one-bounce path over the direct one, TX1/RX1: |q' − o| − |q − o|.
    let extra = of(1)[0].path[0][0].length_m - of(0)[0].path[0][0].length_m;
    let expect = (q_img - origin).norm() - (q - origin).norm();
    assert!((extra - expect).abs() < 1e-9);
    assert!((of(1)[0].reflection_gain - 0.5).abs() < 1e-15);
    assert!((of(2)[0].reflection_gain - 0.25).abs() < 1e-15);
    // A static radar and static scene: no path changes length (the fitted rate's rounding
    // floor is ≈ 8·ε·L/T ≈ 3e-10 m/s for L ≈ 10 m, T = 53 µs).
    assert!(e.iter().all(|x| x.path[0][0].rate_m_s.abs() < 1e-9));
}

#[test]
fn bounce_order_limits_the_paths() {
    let w0 = scene(&wall_scene(false, 0)).build().unwrap();
    let t = w0.radar_config().chirp_ramp_start_s(0, 0, 0);
    let e0 = echoes_at(&w0, t);
    assert!(
        e0.iter()
            .filter(|x| x.scatterer_id == 0)
            .all(|x| x.bounces == 0)
    );
    let w1 = scene(&wall_scene(false, 1)).build().unwrap();
    let e1 = echoes_at(&w1, t);
    assert_eq!(e1.iter().filter(|x| x.scatterer_id == 0).count(), 3);
}

#[test]
fn an_occluder_removes_the_direct_path() {
    let w = scene(&wall_scene(true, 2)).build().unwrap();
    let t = w.radar_config().chirp_ramp_start_s(0, 3, 0);
    let e = echoes_at(&w, t);
    let s0: Vec<&Echo> = e.iter().filter(|x| x.scatterer_id == 0).collect();
    assert!(
        s0.iter().all(|x| x.bounces == 2),
        "only the wall-wall path survives: {:?}",
        s0.iter().map(|x| x.bounces).collect::<Vec<_>>()
    );
    assert_eq!(s0.len(), 1);
}

const MOVING: &str = r#"
radar_cfg = "c.cfg"
duration_s = 0.6
seed = 42
[platform]
kind = "uav"
start_m = [0.0, 0.0, 1.0]
heading_deg = 90.0
speed_m_s = 0.5
[platform.uav]
vibration_um = 20.0
vibration_hz = 150.0
[multipath]
max_bounces = 1
[[reflectors]]
kind = "corner"
position_m = [0.5, 4.0, 1.0]
[[reflectors]]
kind = "floor"
[[movers]]
kind = "person"
waypoints_m = [[-1.0, 3.0], [1.5, 3.5]]
speed_m_s = 1.2
"#;

#[test]
fn second_order_expansion_holds_over_a_chirp() {
    let w = scene(MOVING).build().unwrap();
    let cfg = w.radar_config().clone();
    let ramp = cfg.chirp_params(0).ramp_end_time_s;
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for (f, l, c) in [(0, 0, 0), (1, 90, 1), (3, 181, 2), (4, 17, 0)] {
        let t0 = cfg.chirp_ramp_start_s(f, l, c);
        let e0 = echoes_at(&w, t0);
        for k in 1..=8 {
            let u = ramp * k as f64 / 8.0;
            let eu = echoes_at(&w, t0 + u);
            assert_eq!(e0.len(), eu.len());
            for (a, b) in e0.iter().zip(&eu) {
                assert_eq!(a.scatterer_id, b.scatterer_id);
                for i in 0..3 {
                    for j in 0..4 {
                        worst = worst.max((a.path[i][j].at(u) - b.path[i][j].length_m).abs());
                        count += 1;
                    }
                }
            }
        }
    }
    assert!(count > 1000);
    eprintln!("worst expansion error over a chirp: {worst:e} m");
    assert!(
        worst < 1e-9,
        "worst expansion error over a chirp {worst:e} m"
    );
}

fn digest(w: &SimWorld) -> u64 {
    let cfg = w.radar_config().clone();
    let mut h = Fnv::new();
    for (f, l, c) in [(0, 0, 0), (0, 1, 2), (2, 91, 1), (4, 181, 2)] {
        let t = cfg.chirp_ramp_start_s(f, l, c);
        let tr = w.truth_at(t);
        for x in tr
            .position_m
            .iter()
            .chain(tr.velocity_world_m_s.iter())
            .chain(tr.angular_velocity_world_rad_s.iter())
        {
            h.f(*x);
        }
        h.f(tr.heading_rad);
        for e in echoes_at(w, t) {
            for row in &e.path {
                for p in row {
                    h.f(p.length_m);
                    h.f(p.rate_m_s);
                    h.f(p.accel_m_s2);
                }
            }
            h.f(e.rcs_m2);
            h.f(e.phase_rad);
            h.f(e.reflection_gain);
            h.f(e.tx_leg_m);
            h.f(e.rx_leg_m);
            for x in e.departure_dir.iter().chain(e.arrival_dir.iter()) {
                h.f(*x);
            }
            h.word(e.scatterer_id as u64);
            h.word(e.bounces as u64);
        }
    }
    for s in w.imu_samples(0.0, 0.2) {
        for x in s.accel_m_s2.iter().chain(s.gyro_rad_s.iter()) {
            h.f(*x);
        }
    }
    h.0
}

#[test]
fn same_scene_and_seed_give_bit_identical_truth_and_echoes() {
    let sc = scene(MOVING);
    let (a, b) = (sc.build().unwrap(), sc.build().unwrap());
    assert_eq!(digest(&a), digest(&b));
    let c = sc.build_with_seed(43).unwrap();
    assert_ne!(digest(&a), digest(&c));
}

const GOLDEN: &str = r#"
radar_cfg = "c.cfg"
duration_s = 0.6
seed = 7
[platform]
kind = "ugv"
heading_deg = 80.0
speed_m_s = 0.3
[multipath]
max_bounces = 1
[[reflectors]]
kind = "corner"
position_m = [0.3, 3.0, 0.25]
[[reflectors]]
kind = "wall"
start_m = [-2.0, 5.0]
end_m = [2.0, 5.5]
height_m = 1.0
scatterer_spacing_m = 1.0
[[movers]]
kind = "car"
waypoints_m = [[1.0, 2.0], [-1.0, 2.5], [-1.0, 4.0]]
speed_m_s = 0.4
"#;

/// Golden digest of a small analytic scene (UGV with suspension jitter, corner, wall grid and
/// its multipath, a robot car on waypoints, the IMU). A change here means the simulated
/// geometry changed: update only with a reason. Last: truth and IMU moved from RX1 to the
/// virtual array's phase centre (CHANGELOG, stop 12); the echoes did not change.
#[test]
fn golden_digest_of_a_small_scene() {
    let w = scene(GOLDEN).build().unwrap();
    let d = digest(&w);
    assert_eq!(d, GOLDEN_DIGEST, "digest {d:#018x}");
}

const GOLDEN_DIGEST: u64 = 0x9fdc_d801_0e01_7f73;

#[test]
fn the_world_is_sync_and_send() {
    fn is<T: Sync + Send>() {}
    is::<SimWorld>();
}

/// The wall scene's point and radar over a floor at z = 0 (no wall), one bounce.
const FLOOR_SCENE: &str = r#"
radar_cfg = "c.cfg"
duration_s = 0.3
[platform]
kind = "ugv"
heading_deg = 90.0
[platform.mount]
position_m = [0.0, 0.0, 0.25]
[platform.ugv]
suspension_mm = 0.0
suspension_pitch_deg = 0.0
suspension_roll_deg = 0.0
[multipath]
max_bounces = 1
[[reflectors]]
kind = "point"
position_m = [0.4, 3.0, 0.25]
rcs_dbsm = 0.0
[[reflectors]]
kind = "floor"
position_m = [0.0, 0.0, 0.0]
size_m = [20.0, 20.0]
reflection_coeff = 0.4
"#;

fn close(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() < 1e-9
}

#[test]
fn rays_are_the_echo_paths_with_mirror_law_bounce_points() {
    let w = scene(FLOOR_SCENE).build().unwrap();
    let t = w.radar_config().chirp_ramp_start_s(1, 91, 0);
    let e = echoes_at(&w, t);
    let rays = w.propagation_paths(t);
    // One ray per echo, in the same order.
    assert_eq!(rays.len(), e.len());
    assert_eq!(rays.len(), 3, "direct, tx via floor, rx via floor");
    for (r, x) in rays.iter().zip(&e) {
        assert_eq!((r.scatterer_id, r.bounces), (x.scatterer_id, x.bounces));
        assert_eq!(r.tx.bounces + r.rx.bounces, r.bounces);
    }
    // The radar frame's origin (RX1); truth's position is the array's phase centre, beside it.
    let a = w.truth_at(t).world_from_radar.translation.vector;
    assert!(close(&a, &Vector3::new(0.0, 0.0, 0.25)));
    let q = Vector3::new(0.4, 3.0, 0.25);
    let los = rays.iter().find(|r| r.bounces == 0).unwrap();
    for leg in [&los.tx, &los.rx] {
        assert_eq!(
            leg.vertices_m.len(),
            2,
            "line of sight: radar and scatterer"
        );
        assert!(close(&leg.vertices_m[0], &a) && close(&leg.vertices_m[1], &q));
    }
    let n = Vector3::z();
    let mut seen = 0;
    for r in rays.iter().filter(|r| r.bounces == 1) {
        let (bounced, direct) = if r.tx.bounces == 1 {
            (&r.tx, &r.rx)
        } else {
            (&r.rx, &r.tx)
        };
        assert_eq!(direct.vertices_m.len(), 2);
        let v = &bounced.vertices_m;
        assert_eq!(v.len(), 3, "radar, bounce point, scatterer");
        assert!(close(&v[0], &a) && close(&v[2], &q));
        let b = v[1];
        // On the plane; equal heights put it halfway along the floor: (0.2, 1.5, 0).
        assert!(b.z.abs() < 1e-12, "bounce point z = {}", b.z);
        assert!(close(&b, &Vector3::new(0.2, 1.5, 0.0)), "{b:?}");
        // Mirror law: equal angles to the normal, both rays and the normal in one plane.
        let (to_a, to_q) = ((a - b).normalize(), (q - b).normalize());
        assert!((to_a.dot(&n) - to_q.dot(&n)).abs() < 1e-12);
        assert!(n.dot(&to_a.cross(&to_q)).abs() < 1e-12);
        // Its length is the image method's |q' − a|, q' = q mirrored in z = 0.
        let l = (b - a).norm() + (q - b).norm();
        assert!((l - (Vector3::new(0.4, 3.0, -0.25) - a).norm()).abs() < 1e-12);
        seen += 1;
    }
    assert_eq!(seen, 2);
}

#[test]
fn two_bounce_and_mirror_rays_end_on_the_wall() {
    let w = scene(&wall_scene(false, 2)).build().unwrap();
    let t = w.radar_config().chirp_ramp_start_s(1, 91, 0);
    let rays = w.propagation_paths(t);
    assert_eq!(rays.len(), echoes_at(&w, t).len());
    let both = rays
        .iter()
        .find(|r| r.scatterer_id == 0 && r.bounces == 2)
        .unwrap();
    for leg in [&both.tx, &both.rx] {
        assert_eq!(leg.vertices_m.len(), 3);
        assert!(
            (leg.vertices_m[1].y - 5.0).abs() < 1e-12,
            "{:?}",
            leg.vertices_m
        );
    }
    let glint = rays.iter().find(|r| r.scatterer_id == 1).unwrap();
    assert_eq!(glint.bounces, 1);
    assert!(close(
        &glint.tx.vertices_m[1],
        &Vector3::new(0.0, 5.0, 0.25)
    ));
    assert_eq!(glint.tx, glint.rx);
}
