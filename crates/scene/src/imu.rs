//! Simulated MPU6050-class IMU, co-located with and aligned to the radar frame.
//!
//! Specific force `f = R⁻¹(a − g)` with `g = (0, 0, −9.80665)` m/s² (at rest: f = +g·ẑ up),
//! rotated into the body (radar) frame by the truth orientation `R`, and angular rate
//! `ω_imu = R⁻¹ω`, from the same motion as the radar truth. `a` is the acceleration of the
//! radar's reference point, composed along the chain platform → mount (`kin::BodyState::
//! compose`): `a = a_body + α × r + ω × (ω × r) (+ the mount's own terms)`, with `r` the lever arm
//! from the platform body origin (UAV: the mount offset; handheld: the 0.95 m stick). The rapier
//! platforms' motion is the C² B-spline of `kin::Trajectory`, whose acceleration at a physics
//! step is the step's force-derived mean acceleration `(x_{k+1} − 2x_k + x_{k−1})/h²` and whose
//! angular acceleration α is continuous — not the second derivative of a C¹ Hermite cubic, which
//! reads up to 4× the true acceleration at a step start. Errors per axis:
//! white noise `σ = ND·√(rate/2)` (noise density ND over the Nyquist band), a bias that is a
//! first-order Gauss–Markov process with stationary σ = bias instability and correlation time
//! τ (`b ← b·e^(−Δt/τ) + σ·√(1 − e^(−2Δt/τ))·N(0,1)`, starting from N(0, σ²)), then clipping at
//! the full-scale range and quantisation to 16 bits (LSB = range/32768). Samples are
//! instantaneous (no anti-alias filter): rotor vibration above the Nyquist rate aliases, as it
//! does on an MPU6050 with its low-pass filter off.

use crate::build::{TAG_IMU, mix};
use crate::rapier_sim::G_M_S2;
use crate::spec::ImuSpec;
use crate::world::SimWorld;
use egoradar_radar::ImuSample;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The IMU series over `[0, duration]` at the configured rate.
pub(crate) fn simulate(w: &SimWorld, spec: &ImuSpec, seed: u64) -> Vec<ImuSample> {
    let dt = 1.0 / spec.rate_hz;
    let n = (w.duration_s * spec.rate_hz).floor() as usize + 1;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(mix(seed, TAG_IMU));
    let mut gauss = || -> f64 { StandardNormal.sample(&mut rng) };
    let sig_a = spec.accel_noise_ug_per_rt_hz * 1e-6 * G_M_S2 * (spec.rate_hz / 2.0).sqrt();
    let sig_g = spec.gyro_noise_dps_per_rt_hz.to_radians() * (spec.rate_hz / 2.0).sqrt();
    let bi_a = spec.accel_bias_mg * 1e-3 * G_M_S2;
    let bi_g = (spec.gyro_bias_dph / 3600.0).to_radians();
    let phi = (-dt / spec.bias_tau_s).exp();
    let kick = (1.0 - phi * phi).sqrt();
    let mut ba = Vector3::new(gauss(), gauss(), gauss()) * bi_a;
    let mut bg = Vector3::new(gauss(), gauss(), gauss()) * bi_g;
    let fs_a = spec.accel_range_g * G_M_S2;
    let fs_g = spec.gyro_range_dps.to_radians();
    let quant = |x: f64, fs: f64| {
        let lsb = fs / 32768.0;
        (x.clamp(-fs, fs - lsb) / lsb).round() * lsb
    };
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * dt;
        let s = w.reference_state(t);
        let inv = s.rot.inverse();
        let f = inv * (s.acc + Vector3::new(0.0, 0.0, G_M_S2));
        let om = inv * s.omega;
        let na = Vector3::new(gauss(), gauss(), gauss()) * sig_a;
        let ng = Vector3::new(gauss(), gauss(), gauss()) * sig_g;
        let a = f + ba + na;
        let g = om + bg + ng;
        out.push(ImuSample {
            t_s: t,
            accel_m_s2: [quant(a.x, fs_a), quant(a.y, fs_a), quant(a.z, fs_a)],
            gyro_rad_s: [quant(g.x, fs_g), quant(g.y, fs_g), quant(g.z, fs_g)],
        });
        ba = ba * phi + Vector3::new(gauss(), gauss(), gauss()) * (bi_a * kick);
        bg = bg * phi + Vector3::new(gauss(), gauss(), gauss()) * (bi_g * kick);
    }
    out
}
