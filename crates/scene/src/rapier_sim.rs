//! The rapier3d-f64 simulations: the UAV (a dynamic body under a thrust/attitude controller,
//! with seeded gusts) and the handheld stick (a dynamic body on a motor-driven revolute joint at
//! a kinematic hand). Each run is recorded into a [`Trajectory`] at the fixed step
//! (positions and orientations; the table's C² B-spline gives velocity and acceleration).
//!
//! Conversion to and from rapier's glam types happens only in this file.

use crate::kin::{BodyState, Oscillator, StepSample, Trajectory};
use crate::path::PathMotion;
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_distr::Distribution;
use rand_xoshiro::Xoshiro256PlusPlus;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::{
    ColliderBuilder, JointAxis, PhysicsWorld, RevoluteJointBuilder, RigidBodyBuilder,
};

/// Standard gravity (m/s²), world −z.
pub(crate) const G_M_S2: f64 = 9.80665;

fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}
fn to_rp(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}
fn q_to_na(q: &Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
}
fn q_to_rp(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize()
}

fn new_world(dt_s: f64) -> PhysicsWorld {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::new(0.0, 0.0, -G_M_S2);
    w.integration_parameters.dt = dt_s;
    w
}

/// UAV settings resolved to SI.
#[derive(Debug, Clone)]
pub(crate) struct UavParams {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Reference vertical bob (m), added to the path altitude.
    pub bob: Oscillator,
    /// Roll and pitch wobble set-points (rad).
    pub wobble: [Oscillator; 2],
    /// RMS gust acceleration (m/s²).
    pub gust_m_s2: f64,
    /// Gust correlation time (s).
    pub gust_tau_s: f64,
}

/// Fly the UAV along `path` (altitude = the path's z) and record its body trajectory.
///
/// Controller (geometric thrust-vector control, cf. Lee, Leok & McClamroch, CDC 2010, eqs. 11–12):
/// `a_des = a_ref + ω_p²·(r − p) + 2ζω_p·(v_ref − v)`, thrust vector `F = m·(a_des + g·ẑ)`,
/// desired body z = F/|F| with yaw from the path, then roll/pitch wobble; attitude PD torque
/// `τ = J·(ω_a²·e_R − 2ζω_a·ω_body)` with `e_R` the rotation vector of `R⁻¹R_d`; thrust
/// `F·z_body` along the actual body z. Gusts: Gauss–Markov acceleration per axis.
pub(crate) fn simulate_uav(
    path: &PathMotion,
    p: &UavParams,
    dt_s: f64,
    t_end_s: f64,
    seed: u64,
) -> Result<Trajectory, String> {
    let mut world = new_world(dt_s);
    let (hx, hy, hz) = (0.15, 0.15, 0.04);
    let j = Vector3::new(
        p.mass_kg * (hy * hy + hz * hz) / 3.0,
        p.mass_kg * (hx * hx + hz * hz) / 3.0,
        p.mass_kg * (hx * hx + hy * hy) / 3.0,
    );
    let reference = |t: f64| {
        let s = path.state(t);
        let (b, bd, bdd) = p.bob.eval(t);
        (
            s,
            Vector3::new(0.0, 0.0, b),
            Vector3::new(0.0, 0.0, bd),
            Vector3::new(0.0, 0.0, bdd),
        )
    };
    let (s0, b0, bd0, _) = reference(0.0);
    let body = RigidBodyBuilder::dynamic()
        .pose(Pose::from_parts(to_rp(&(s0.pos + b0)), q_to_rp(&s0.rot)))
        .linvel(to_rp(&(s0.vel + bd0)))
        .can_sleep(false)
        .build();
    let h = world.insert_body(body);
    world.insert_collider(
        ColliderBuilder::cuboid(hx, hy, hz).mass(p.mass_kg).build(),
        Some(h),
    );

    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let phi = (-dt_s / p.gust_tau_s).exp();
    let kick = p.gust_m_s2 * (1.0 - phi * phi).sqrt();
    let mut gust = Vector3::zeros();
    let normal = rand_distr::StandardNormal;
    if p.gust_m_s2 > 0.0 {
        for g in gust.iter_mut() {
            let z: f64 = normal.sample(&mut rng);
            *g = p.gust_m_s2 * z;
        }
    }
    let (wp, zp) = (std::f64::consts::TAU * 1.5, 0.8);
    let (wa, za) = (std::f64::consts::TAU * 6.0, 0.8);
    let n = (t_end_s / dt_s).ceil() as usize + 2;
    let mut samples = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * dt_s;
        let rb = &world.bodies[h];
        let pos = to_na(rb.translation());
        let vel = to_na(rb.linvel());
        let rot = q_to_na(rb.rotation());
        let omega = to_na(rb.angvel());
        samples.push(StepSample { pos, rot });
        if k + 1 == n {
            break;
        }
        let (s, b, bd, bdd) = reference(t);
        let r = s.pos + b;
        if (r - pos).norm() > 1.0 || !pos.iter().all(|x| x.is_finite()) {
            return Err(format!("uav controller diverged at t = {t:.3} s"));
        }
        let a_des = s.acc + bdd + (r - pos) * (wp * wp) + (s.vel + bd - vel) * (2.0 * zp * wp);
        let f_des = (a_des + Vector3::new(0.0, 0.0, G_M_S2)) * p.mass_kg;
        let z_d = f_des.normalize();
        let yaw = s.rot.euler_angles().2;
        let x_c = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
        let y_d = z_d.cross(&x_c).normalize();
        let x_d = y_d.cross(&z_d);
        let r_d = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            Matrix3::from_columns(&[x_d, y_d, z_d]),
        ));
        let (roll, _, _) = p.wobble[0].eval(t);
        let (pitch, _, _) = p.wobble[1].eval(t);
        let r_d = r_d * UnitQuaternion::from_euler_angles(roll, pitch, 0.0);
        let e = (rot.inverse() * r_d).scaled_axis();
        let w_body = rot.inverse() * omega;
        let tau_body = (e * (wa * wa) - w_body * (2.0 * za * wa)).component_mul(&j);
        let z_body = rot * Vector3::z();
        let thrust = f_des.dot(&z_body).max(0.0);
        let force = z_body * thrust + gust * p.mass_kg;
        if p.gust_m_s2 > 0.0 {
            for g in gust.iter_mut() {
                let z: f64 = normal.sample(&mut rng);
                *g = *g * phi + kick * z;
            }
        }
        let rb = &mut world.bodies[h];
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force(to_rp(&force), true);
        rb.add_torque(to_rp(&(rot * tau_body)), true);
        world.step();
    }
    Ok(Trajectory::new(0.0, dt_s, samples))
}

/// Handheld settings resolved to SI.
#[derive(Debug, Clone)]
pub(crate) struct StickParams {
    /// Stick length, pivot to radar (m).
    pub length_m: f64,
    /// Swing amplitude (rad) and frequency (Hz).
    pub swing_rad: f64,
    /// Swing frequency (Hz).
    pub swing_hz: f64,
}

/// Swing the stick about the hand's vertical axis and record the stick's trajectory.
///
/// The hand is a kinematic body following `hand(t)` (world_from_hand). The stick is a dynamic
/// body (0.25 kg rod + 0.15 kg radar at the tip) whose origin is the pivot, x along the stick,
/// joined by a revolute joint (axis z) whose position motor tracks
/// `θ(t) = swing·sin(2π f t)` (acceleration-based, ω_n = 2π·4 Hz, ζ = 0.7), limits ±(swing + 15°).
pub(crate) fn simulate_stick(
    hand: &dyn Fn(f64) -> BodyState,
    p: &StickParams,
    dt_s: f64,
    t_end_s: f64,
) -> Result<Trajectory, String> {
    let mut world = new_world(dt_s);
    let h0 = hand(0.0);
    let hand_body = RigidBodyBuilder::kinematic_position_based()
        .pose(Pose::from_parts(to_rp(&h0.pos), q_to_rp(&h0.rot)))
        .build();
    let hh = world.insert_body(hand_body);
    let w_sw = std::f64::consts::TAU * p.swing_hz;
    let theta = |t: f64| {
        (
            p.swing_rad * (w_sw * t).sin(),
            p.swing_rad * w_sw * (w_sw * t).cos(),
        )
    };
    let (th0, thd0) = theta(0.0);
    let rot0 = h0.rot * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), th0);
    let omega0 = h0.omega + h0.rot * Vector3::new(0.0, 0.0, thd0);
    let stick = RigidBodyBuilder::dynamic()
        .pose(Pose::from_parts(to_rp(&h0.pos), q_to_rp(&rot0)))
        .angvel(to_rp(&omega0))
        .can_sleep(false)
        .build();
    let hs = world.insert_body(stick);
    let l = p.length_m;
    world.insert_collider(
        ColliderBuilder::cuboid(l / 2.0, 0.01, 0.01)
            .translation(Vector::new(l / 2.0, 0.0, 0.0))
            .mass(0.25)
            .build(),
        Some(hs),
    );
    world.insert_collider(
        ColliderBuilder::ball(0.03)
            .translation(Vector::new(l, 0.0, 0.0))
            .mass(0.15)
            .build(),
        Some(hs),
    );
    // Initial linear velocity of the centre of mass: v_pivot + ω × (com − pivot).
    let com = to_na(world.bodies[hs].center_of_mass());
    let v_com = h0.vel + omega0.cross(&(com - h0.pos));
    world.bodies[hs].set_linvel(to_rp(&v_com), true);
    let lim = p.swing_rad + 15f64.to_radians();
    let wn = std::f64::consts::TAU * 4.0;
    let joint = RevoluteJointBuilder::new(Vector::Z)
        .local_anchor1(Vector::ZERO)
        .local_anchor2(Vector::ZERO)
        .limits([-lim, lim])
        .motor(th0, thd0, wn * wn, 2.0 * 0.7 * wn)
        .contacts_enabled(false);
    let jh = world.insert_impulse_joint(hh, hs, joint);
    let n = (t_end_s / dt_s).ceil() as usize + 2;
    let mut samples = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * dt_s;
        let rb = &world.bodies[hs];
        let pos = to_na(rb.translation());
        let rot = q_to_na(rb.rotation());
        if !pos.iter().all(|x| x.is_finite()) || (pos - hand(t).pos).norm() > 0.05 {
            return Err(format!("handheld stick joint failed at t = {t:.3} s"));
        }
        samples.push(StepSample { pos, rot });
        if k + 1 == n {
            break;
        }
        let t1 = t + dt_s;
        let hn = hand(t1);
        world.bodies[hh]
            .set_next_kinematic_position(Pose::from_parts(to_rp(&hn.pos), q_to_rp(&hn.rot)));
        let (th, thd) = theta(t1);
        if let Some(j) = world.impulse_joints.get_mut(jh, true) {
            j.data
                .set_motor(JointAxis::AngX, th, thd, wn * wn, 2.0 * 0.7 * wn);
        }
        world.step();
    }
    Ok(Trajectory::new(0.0, dt_s, samples))
}
