//! `radar-inertial`: a Kalman filter that fuses the IMU (gyro and accelerometer, every sample)
//! with a radar method's frame velocity and its covariance, as radar-inertial odometry does
//! (REVE: A. Kramer et al., "Radar-Inertial Ego-Velocity Estimation for Visually Degraded
//! Environments", ICRA 2020; 4D iRIOM: Y. Zhuang et al., IEEE RA-L 8(6), 2023).
//!
//! **State** (body = radar axes at the IMU, which the simulator co-locates with the array's
//! phase centre): `x = (v, γ, b, h)`, the body-frame velocity v (m/s), gravity expressed in
//! the body frame γ (m/s², |γ| = g, pointing down), the accelerometer bias b (m/s²) and the
//! downward displacement since the start h (m). With the gyro's rate ω taken as known input,
//! the accelerometer's specific force `f_m = f + b + n` and `f = R⁻¹(a − g_w)` (`v̇_w = a`),
//! the kinematics are
//!
//! `v̇ = −ω × v + γ − b + f_m`, `γ̇ = −ω × γ`, `ḃ = −b/τ_b + w_b`, `ḣ = γ̂·v`              (1)
//!
//! (differentiate `v = R⁻¹v_w` and `γ = R⁻¹g_w` with `Ṙ = R[ω]×`; e.g. J. Farrell, *Aided
//! Navigation*, 2008, ch. 11), linear in x but for `ḣ`, whose γ̂ is held at the estimate
//! over each step.
//!
//! **Propagation**, one IMU interval `dt` with the mid-point rate `ω̄` and
//! `R = exp(−[ω̄]× dt)` (trapezoid for the force):
//! `v₁ = R v₀ + dt·R γ₀ − ½dt(R + I) b₀ + ½dt(R f₀ + f₁)`, `γ₁ = R γ₀`, `b₁ = e^(−dt/τ_b) b₀`,
//! `h₁ = h₀ + ½dt·γ̂ᵀ(v₀ + v₁)`.                                                          (2)
//! Process noise per step: `λ·q_a·dt` on v (q_a = the accelerometer's noise density squared,
//! m²/s³; λ below), `g²·(q_g + σ_bg²·1 s)·dt` on γ across gravity (q_g the gyro's noise
//! density squared; the gyro bias is not estimated: its effect over a one-second horizon is
//! charged instead), `σ_ba²(1 − e^(−2dt/τ_b))` on b (first-order Gauss–Markov bias). Defaults
//! are the MPU-6000/6050 figures (InvenSense product specification rev 3.4: 400 µg/√Hz,
//! 0.005 °/s/√Hz) and the bias instabilities of the simulated IMU (0.1 mg, 20 °/h, τ = 100 s).
//!
//! **Start.** Once the IMU record spans `align_s` (0.2 s) and a radar fix comes: γ is −f̄,
//! the mean specific force over the record gyro-rotated into the last reading's axes,
//! negated and scaled to g;
//! v is set by that fix (v_z, which a planar fix does not see, starts at 0 ± 0.5 m/s); h = 0.
//!
//! **Measurement.** A radar method's velocity is the mean over the frame's active chirps
//! (the estimand). The filter carries its state at the last IMU sample before the frame; the
//! IMU samples of the frame (which a capture holds once the frame is done) give every state
//! inside the frame as an affine map of it, `x(t) = Φ(t)x + u(t)` by (2), so the frame mean is
//! `x̄ = Φ̄x + ū` (time-weighted trapezoid over the frame's span, the ends interpolated) and the
//! radar fix `z = H_v x̄ + e` is a linear measurement of the state, `H = H_vΦ̄`:
//! `K = PHᵀ(HPHᵀ + R)⁻¹`, Joseph form for the covariance. `R` is the fix's covariance plus a
//! model allowance of (1 mm/s)² per axis and the process noise inside the frame. Every fix is
//! taken planar (a 3-D fit's v_z reads the floor-bounce paths: the reasons in `estimate`): it
//! measures v_x, v_y only and leaves v_z and h as consider states ([`update`]). After every update γ is projected back onto |γ| = g ([`project_gravity`]).
//! Then the height-hold prior: the frame mean of h is 0 ± `height_sigma_m` (0.1 m) — the
//! platform holds its height (a hovering UAV, a hand-held device, a UGV on its floor); with
//! the IMU's integration this fixes v_z, which no planar radar fix observes, with an error
//! that falls as the record grows.
//!
//! **Process-noise scale λ** by covariance matching of the fixes' innovations
//! ([`RadarInertial::match_covariance`]): the datasheet's noise does not hold an IMU sampled
//! without its low-pass filter on a rotor-vibrating UAV (the simulator's IMU: 150 Hz
//! vibration aliased at 200 Hz), whose innovations were 2× their predicted σ; with λ = 1 the
//! filter refused good fixes as outliers and restarted.
//!
//! **Robustness.** A fix whose normalised innovation exceeds the χ² quantile at 1 − 10⁻⁴
//! (dof = rows) is not used; at the third in a row the prediction, not the fixes, is taken
//! to have drifted: the velocity's covariance is widened by the innovation and the fix is
//! used (gravity, bias and height keep what they know). Only an update that cannot be made
//! at all restarts the filter from the current fix. A fallback method's fix is not used
//! where an earlier method's segmentation found no static group (all points dynamic, or a
//! tie): `kellner`'s single-frame consensus is then a mover's ([`first_fix`]). A frame without
//! a fix (the radar method gave none, the frame was zero-filled or dropped) is the
//! prediction, with its grown covariance. Before the start there is no estimate (`imu aligning`). A new capture (time
//! going back, another first IMU sample) starts afresh.
//!
//! **Output**: the frame-mean velocity `Φ̄_v x + ū_v` (plus `ω̄ × r` for a lever arm r) with
//! covariance `Φ̄_v P Φ̄_vᵀ` plus the frame's own process noise, v_z always estimated.

use crate::estimate::{Estimate, FrameInput, NoEstimate, SpeedEstimator, Velocity};
use crate::methods::imu::{ALIGN_SLACK_S, STANDARD_GRAVITY_M_S2, frame_active_span_s};
use egoradar_radar::ImuSample;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, SMatrix, SVector, Vector3};

/// States: v (0–2), γ (3–5), b (6–8), h (9).
const NS: usize = 10;
/// Index of h, the downward displacement since the start.
const H: usize = 9;
type MS = SMatrix<f64, NS, NS>;
type VS = SVector<f64, NS>;

/// χ² quantiles at 1 − 10⁻⁴ for 1, 2 and 3 degrees of freedom (the innovation gate).
const GATE_CHI2: [f64; 3] = [15.137, 18.421, 21.108];

/// Model allowance added to each radar fix's variance per axis (m/s): the same 1 mm/s the
/// velocity fits charge for model error they cannot see (`docs/CRB.md`).
const RADAR_ALLOWANCE_M_S: f64 = 1e-3;

/// Fixes per covariance-matching window ([`RadarInertial::match_covariance`]).
const NIS_WINDOW: usize = 5;

/// Largest process-noise scale λ: 10⁶ on the variance is 10³ on the noise density, 4 m/s²/√Hz
/// for the MPU-6050 — past that the IMU is not worth fusing, and λ stops growing.
const MAX_Q_SCALE: f64 = 1e6;

/// The χ²(k) quantile at the standard normal quantile `z` (Wilson–Hilferty:
/// `k(1 − 2/(9k) + z√(2/(9k)))³`, within 1 % for k ≥ 10).
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Settings of the filter; defaults in the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadarInertialParams {
    /// Accelerometer white-noise density (m/s²/√Hz).
    pub accel_noise_m_s2_rt_hz: f64,
    /// Gyro white-noise density (rad/s/√Hz).
    pub gyro_noise_rad_s_rt_hz: f64,
    /// Accelerometer bias instability (m/s²), the stationary σ of its Gauss–Markov process.
    pub accel_bias_m_s2: f64,
    /// Correlation time of the accelerometer bias (s).
    pub accel_bias_tau_s: f64,
    /// Gyro bias instability (rad/s), not estimated (module docs).
    pub gyro_bias_rad_s: f64,
    /// Local gravity (m/s²).
    pub gravity_m_s2: f64,
    /// Initial σ of each component of γ (m/s²), around `−f̄` of the first frame: the
    /// platform's own acceleration then (a hand-held swing reaches a few m/s²). Chosen.
    pub initial_gravity_sigma_m_s2: f64,
    /// Initial σ of an unobserved v_z (m/s). Chosen.
    pub initial_vz_sigma_m_s: f64,
    /// σ of the height-hold pseudo-measurement (m): the platform's vertical displacement since
    /// the start, h, is 0 ± this in every frame; `None` turns it off (a platform that climbs).
    /// Chosen: a hovering UAV holds its height within centimetres, a hand-held stick's tip
    /// swings within ≈ L(1 − cos θ) ≈ 0.13 m at L = 0.95 m, θ = 30°; a UGV stays on its floor.
    pub height_sigma_m: Option<f64>,
    /// IMU record needed before the filter starts (s): γ starts as the mean specific force over
    /// it, gyro-rotated into the last reading's axes. Chosen: 0.2 s of a rotor-vibrating
    /// UAV's accelerometer (σ ≈ 20 m/s² per sample) leaves ≈ 2° of tilt, 0.04 s ≈ 14°.
    pub align_s: f64,
    /// Fixes refused in a row at which the velocity's covariance is widened and the fix taken.
    pub max_refusals: usize,
    /// Position of the radar's reference point relative to the IMU, body frame (m): the
    /// lever arm `ω × r` between the two velocities. Zero where they are co-located (the
    /// simulator's IMU).
    pub lever_arm_m: [f64; 3],
}

impl Default for RadarInertialParams {
    fn default() -> Self {
        let g = STANDARD_GRAVITY_M_S2;
        RadarInertialParams {
            accel_noise_m_s2_rt_hz: 400e-6 * g,
            gyro_noise_rad_s_rt_hz: 0.005f64.to_radians(),
            accel_bias_m_s2: 0.1e-3 * g,
            accel_bias_tau_s: 100.0,
            gyro_bias_rad_s: (20.0f64 / 3600.0).to_radians(),
            gravity_m_s2: g,
            initial_gravity_sigma_m_s2: 3.0,
            initial_vz_sigma_m_s: 0.5,
            height_sigma_m: Some(0.1),
            align_s: 0.2,
            max_refusals: 3,
            lever_arm_m: [0.0; 3],
        }
    }
}

/// An affine map from the filter's state to a later one, with the process noise gathered on
/// the way: `x(t) = phi·x + u + w`, `cov(w) = q`.
#[derive(Debug, Clone, Copy)]
struct Affine {
    phi: MS,
    u: VS,
    q: MS,
}

impl Affine {
    fn identity() -> Self {
        Affine {
            phi: MS::identity(),
            u: VS::zeros(),
            q: MS::zeros(),
        }
    }
}

/// One IMU reading as the filter uses it.
#[derive(Debug, Clone, Copy)]
struct Reading {
    t_s: f64,
    f: Vector3<f64>,
    w: Vector3<f64>,
}

impl Reading {
    fn of(s: &ImuSample) -> Option<Reading> {
        let r = Reading {
            t_s: s.t_s,
            f: Vector3::from(s.accel_m_s2),
            w: Vector3::from(s.gyro_rad_s),
        };
        (r.t_s.is_finite() && r.f.iter().chain(r.w.iter()).all(|x| x.is_finite())).then_some(r)
    }
    /// The reading at `t_s` between `self` and `next` (linear), or `self` held without one.
    fn at(&self, next: Option<&Reading>, t_s: f64) -> Reading {
        match next {
            Some(n) if n.t_s > self.t_s => {
                let a = ((t_s - self.t_s) / (n.t_s - self.t_s)).clamp(0.0, 1.0);
                Reading {
                    t_s,
                    f: self.f + (n.f - self.f) * a,
                    w: self.w + (n.w - self.w) * a,
                }
            }
            _ => Reading { t_s, ..*self },
        }
    }
}

/// The filter's committed state: x and P at the time of the IMU reading `at`.
#[derive(Debug, Clone, Copy)]
struct State {
    at: Reading,
    x: VS,
    p: MS,
}

/// The radar methods whose fixes `radar-inertial` fuses and the `imu` baseline aligns with, in
/// order (the first that gives a velocity on a frame): `doppler-lsq`, else `doppler-interp`,
/// else `kellner` seeded with `seed`. `doppler-interp` is second since Stop 21: in the lab world
/// with the default detector `doppler-lsq` refuses most frames (its residuals beyond its σ
/// among the extended objects' points), and `kellner`'s fixes in the sub-Doppler band are
/// bin-quantised (15–28 mm/s off at 15–28 mm/s); measured, lab world, `radar-inertial` MAE:
/// 15 mm/s run 7.26 → 0.32 mm/s, UAV 12.47 → 9.61, "3 static" 0.50 → 0.32 (19 → 25 of 30
/// frames); the ideal world's within 0.35 mm/s of before.
pub(crate) fn fix_chain(seed: u64) -> Vec<Box<dyn SpeedEstimator>> {
    vec![
        Box::new(crate::methods::doppler_lsq::DopplerLsq::default()),
        Box::new(crate::methods::doppler::DopplerBaseline::new(
            crate::methods::doppler::DopplerKind::Quinn2,
        )),
        Box::new(crate::methods::kellner::Kellner::new(seed)),
    ]
}

/// A frame's radar fix from `chain` ([`fix_chain`]), as `radar-inertial` fuses it and the `imu`
/// baseline aligns with it: (velocity, static points).
///
/// Every method sees every frame (each keeps a temporal history that the frames it missed
/// would leave cold), and the first velocity is taken — but not a later method's where an
/// earlier one's segmentation found no static group (all points dynamic, or two groups that
/// tie): there `kellner` takes its largest single-frame consensus, a mover's (on one corner and
/// a car, 1.24 m/s for 0.25 m/s, which as `radar-inertial`'s start the IMU carried for 25
/// frames). With `planar` the fix is planar, v_z left to the IMU (and the height hold), as
/// `radar-inertial` takes it: a 3-D fit's v_z
/// reads the floor-bounce paths of the static points as points of the world (with the default
/// detector, on the UAV and hand-held scenes, `doppler-lsq`'s v_z is 20 and 35 mm/s high in
/// every frame, ≈ 0.1 of the horizontal speed, at a σ of 1–8 mm/s; docs/SCENES.md), and
/// `kellner`'s v_z on the hand-held scene is 45–60 mm/s off at a σ of 6–24 mm/s (its RANSAC fit
/// over a few points at nearly one elevation); neither can be gated early on. (The `imu`
/// baseline takes the fits' v_z as they come: measured with planar fixes it is 8.07 mm/s on the
/// hand-held stick instead of 14.89, over frames from 0.5 s on, where `radar-inertial`'s MAE
/// holds its first frames at a σ of 0.16–0.44 m/s; not adopted in Stop 21.)
pub(crate) fn first_fix(
    chain: &mut [Box<dyn SpeedEstimator>],
    input: &FrameInput<'_>,
    planar: bool,
) -> Option<(Velocity, usize)> {
    let (mut fix, mut veto) = (None, false);
    for m in chain.iter_mut() {
        match m.estimate(input) {
            Ok(e) => {
                if fix.is_none() && !veto {
                    fix = e.velocity.map(|mut v| {
                        if planar && v.z_m_s.is_some() {
                            v.z_m_s = None;
                            for k in 0..3 {
                                v.covariance_m2_s2[2][k] = 0.0;
                                v.covariance_m2_s2[k][2] = 0.0;
                            }
                        }
                        (v, e.n_static)
                    });
                }
            }
            Err(err) => {
                veto |= fix.is_none()
                    && matches!(
                        err,
                        NoEstimate::AllDynamic { .. } | NoEstimate::Ambiguous { .. }
                    );
            }
        }
    }
    fix
}

/// The radar-inertial filter.
pub struct RadarInertial {
    /// Its settings.
    pub params: RadarInertialParams,
    radar: Vec<Box<dyn SpeedEstimator>>,
    state: Option<State>,
    first_imu_t_s: f64,
    last_frame_t_s: f64,
    refusals: usize,
    /// λ, the scale of the velocity process noise found by covariance matching.
    q_scale: f64,
    /// NIS/dof of the fixes since λ last changed.
    nis_window: Vec<(f64, usize)>,
}

impl std::fmt::Debug for RadarInertial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.radar.iter().map(|e| e.name()).collect();
        f.debug_struct("RadarInertial")
            .field("params", &self.params)
            .field("radar", &names)
            .field("initialised", &self.state.is_some())
            .finish()
    }
}

impl RadarInertial {
    /// With the fixes of `doppler-lsq`, else `doppler-interp`, else `kellner` (`fix_chain`; the
    /// methods the `imu` baseline aligns with), and the default settings.
    pub fn new(seed: u64) -> Self {
        Self::with_radar(fix_chain(seed), RadarInertialParams::default())
    }

    /// With these radar methods (the first that gives a velocity on a frame is used) and
    /// settings.
    pub fn with_radar(radar: Vec<Box<dyn SpeedEstimator>>, params: RadarInertialParams) -> Self {
        RadarInertial {
            params,
            radar,
            state: None,
            first_imu_t_s: f64::NAN,
            last_frame_t_s: f64::NEG_INFINITY,
            refusals: 0,
            q_scale: 1.0,
            nis_window: Vec::new(),
        }
    }

    /// One step of (2) from reading `a` to reading `b`, applied to `m`.
    fn step(&self, m: &mut Affine, a: &Reading, b: &Reading, gamma_dir: &Vector3<f64>) {
        let dt = b.t_s - a.t_s;
        if !(dt > 0.0) {
            return;
        }
        let p = &self.params;
        let w_mid = (a.w + b.w) * 0.5;
        let r = *Rotation3::from_scaled_axis(-w_mid * dt).matrix();
        let eye = Matrix3::identity();
        let decay = (-dt / p.accel_bias_tau_s).exp();
        let mut s = MS::identity();
        s.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        s.fixed_view_mut::<3, 3>(0, 3).copy_from(&(r * dt));
        s.fixed_view_mut::<3, 3>(0, 6)
            .copy_from(&(-(r + eye) * (0.5 * dt)));
        s.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        s.fixed_view_mut::<3, 3>(6, 6).copy_from(&(eye * decay));
        let mut c = VS::zeros();
        c.fixed_rows_mut::<3>(0)
            .copy_from(&((r * a.f + b.f) * (0.5 * dt)));
        let mut qd = MS::zeros();
        let qa = p.accel_noise_m_s2_rt_hz.powi(2) * dt * self.q_scale;
        let g2 = p.gravity_m_s2.powi(2);
        let qg = g2 * (p.gyro_noise_rad_s_rt_hz.powi(2) + p.gyro_bias_rad_s.powi(2)) * dt;
        let across = eye - gamma_dir * gamma_dir.transpose();
        let qb = p.accel_bias_m_s2.powi(2) * (1.0 - decay * decay);
        qd.fixed_view_mut::<3, 3>(0, 0).copy_from(&(eye * qa));
        qd.fixed_view_mut::<3, 3>(3, 3).copy_from(&(across * qg));
        qd.fixed_view_mut::<3, 3>(6, 6).copy_from(&(eye * qb));
        // h₁ = h₀ + ½dt·d̂ᵀ(v₀ + v₁), d̂ = γ̂ held over the step (its error × v × dt is
        // second order).
        let sv = s.fixed_rows::<3>(0).into_owned();
        let mut vsum = sv;
        for i in 0..3 {
            vsum[(i, i)] += 1.0;
        }
        let hrow = gamma_dir.transpose() * vsum * (0.5 * dt);
        for j in 0..NS {
            s[(H, j)] += hrow[j];
        }
        c[H] = (gamma_dir.transpose() * c.fixed_rows::<3>(0))[(0, 0)] * 0.5 * dt;
        m.phi = s * m.phi;
        m.u = s * m.u + c;
        m.q = s * m.q * s.transpose() + qd;
    }

    /// The readings of `imu` after `after_s` up to `until_s`, refusing non-finite ones.
    fn readings(imu: &[ImuSample], after_s: f64, until_s: f64) -> Result<Vec<Reading>, NoEstimate> {
        let from = imu.partition_point(|s| s.t_s <= after_s);
        let to = imu.partition_point(|s| s.t_s <= until_s);
        imu[from..to.max(from)]
            .iter()
            .map(|s| Reading::of(s).ok_or(NoEstimate::NonFiniteInput { count: 1 }))
            .collect()
    }

    /// Covariance matching of the velocity process noise (A. H. Mohamed and K. P. Schwarz,
    /// "Adaptive Kalman filtering for INS/GPS", J. Geodesy 73, 1999): over windows of
    /// `NIS_WINDOW` fixes (taken or refused), a mean NIS/dof outside the central 98 % of its
    /// χ² law under the model scales λ by that mean (λ ≥ 1: never below the datasheet), and
    /// the window starts again under the new λ. The window's NIS sum is χ² with the sum of
    /// its fixes' rows as dof (planar and 3-D fixes mix).
    fn match_covariance(&mut self, nis: f64, dof: usize) {
        if !nis.is_finite() {
            return;
        }
        self.nis_window.push((nis, dof));
        if self.nis_window.len() < NIS_WINDOW {
            return;
        }
        let k = self.nis_window.iter().map(|w| w.1).sum::<usize>() as f64;
        let mean = self.nis_window.iter().map(|w| w.0).sum::<f64>() / k;
        self.nis_window.clear();
        let (lo, hi) = (chi2_quantile(k, -2.326) / k, chi2_quantile(k, 2.326) / k);
        if mean > hi || mean < lo {
            self.q_scale = (self.q_scale * mean).clamp(1.0, MAX_Q_SCALE);
        }
    }

    /// Propagate `state` through `readings` by (2) and move it to the last one.
    fn commit(&self, state: &mut State, readings: &[Reading]) {
        let mut m = Affine::identity();
        let mut last = state.at;
        let dir = Self::gamma_dir(&state.x);
        for r in readings {
            self.step(&mut m, &last, r, &dir);
            last = *r;
        }
        state.x = m.phi * state.x + m.u;
        state.p = m.phi * state.p * m.phi.transpose() + m.q;
        state.at = last;
    }

    /// The direction of γ in the state (for the noise across gravity).
    fn gamma_dir(x: &VS) -> Vector3<f64> {
        let g = Vector3::new(x[3], x[4], x[5]);
        let n = g.norm();
        if n > 0.0 { g / n } else { -Vector3::z() }
    }

    /// A fresh state at reading `at`: velocity 0 with a wide prior (the first fix's update sets
    /// it; v_z keeps the initial σ when that fix is planar), γ = −f̄ scaled to g over the
    /// `readings` so far, with the σ of that mean (`s_f/√n`, s_f the readings' scatter: a
    /// vibrating platform's mean is poor) in quadrature with the platform's own acceleration
    /// allowance, no bias.
    fn initial(&self, at: Reading, readings: Vec<Reading>) -> State {
        let p = &self.params;
        let mut rs = if readings.is_empty() {
            vec![at]
        } else {
            readings
        };
        // Each reading's force in the body axes of the last one: rotate back along the gyro
        // (mid-point rate), newest first.
        let mut to_last = Matrix3::identity();
        for i in (0..rs.len()).rev() {
            if i + 1 < rs.len() {
                let (a, b) = (rs[i], rs[i + 1]);
                let step = Rotation3::from_scaled_axis((a.w + b.w) * 0.5 * (b.t_s - a.t_s));
                to_last *= step.matrix().transpose();
            }
            rs[i].f = to_last * rs[i].f;
        }
        let k = rs.len() as f64;
        let f_mean = rs.iter().fold(Vector3::zeros(), |a, r| a + r.f) / k;
        let scatter = if rs.len() > 1 {
            rs.iter()
                .map(|r| (r.f - f_mean).norm_squared())
                .sum::<f64>()
                / (3.0 * (k - 1.0))
        } else {
            0.0
        };
        let gamma_var =
            (p.initial_gravity_sigma_m_s2.powi(2) + scatter / k).min(p.gravity_m_s2.powi(2));
        let n = f_mean.norm();
        let gamma = if n > 0.0 {
            -f_mean * (p.gravity_m_s2 / n)
        } else {
            Vector3::new(0.0, 0.0, -p.gravity_m_s2)
        };
        let mut x = VS::zeros();
        x.fixed_rows_mut::<3>(3).copy_from(&gamma);
        let mut cov = MS::zeros();
        for i in 0..3 {
            // v_x, v_y are set by the first fix's update; their prior only has to be wide
            // (10 m/s, past any v_max). v_z keeps its own σ when the fix is planar.
            cov[(i, i)] = if i < 2 {
                100.0
            } else {
                p.initial_vz_sigma_m_s.powi(2)
            };
            cov[(3 + i, 3 + i)] = gamma_var;
            cov[(6 + i, 6 + i)] = p.accel_bias_m_s2.powi(2);
        }
        State { at, x, p: cov }
    }
}

/// A measurement `z = h + H·(x − x₀) + e`, `cov(e) = r`, of the state (rows 1–3).
struct Measurement {
    h: DMatrix<f64>,
    resid: DVector<f64>,
    r: DMatrix<f64>,
}

/// The Kalman update of (x, P) with `m`, gated when `gate` is set: `Ok(NIS)` when taken,
/// `Err(NIS)` when refused (NaN when the innovation covariance is singular). The states in
/// `consider` keep their values (a Schmidt–Kalman "consider" update: S. F. Schmidt,
/// "Application of state-space methods to navigation problems", Adv. Control Syst. 3, 1966):
/// a planar fix says nothing of v_z and h, and a gain into them would come only from
/// cross-covariances that a poorly known v_z (σ of decimetres per second at the start)
/// amplifies from linearisation error into jumps of v_z.
fn update(
    x: &mut VS,
    p: &mut MS,
    m: &Measurement,
    gate: bool,
    consider: &[usize],
) -> Result<f64, f64> {
    let k_rows = m.h.nrows();
    let pd = DMatrix::from_column_slice(NS, NS, p.as_slice());
    let s = &m.h * &pd * m.h.transpose() + &m.r;
    let Some(s_inv) = s.clone().try_inverse() else {
        return Err(f64::NAN);
    };
    let nis = (m.resid.transpose() * &s_inv * &m.resid)[(0, 0)];
    if !nis.is_finite() || (gate && nis > GATE_CHI2[k_rows.clamp(1, 3) - 1]) {
        return Err(nis);
    }
    let mut k = &pd * m.h.transpose() * &s_inv;
    // Consider states (Schmidt): not updated; the Joseph form below keeps P right for any gain.
    for &i in consider {
        k.row_mut(i).fill(0.0);
    }
    let dx = &k * &m.resid;
    for i in 0..NS {
        x[i] += dx[i];
    }
    // Joseph form: P = (I − KH)P(I − KH)ᵀ + KRKᵀ.
    let ikh = DMatrix::<f64>::identity(NS, NS) - &k * &m.h;
    let pn = &ikh * &pd * ikh.transpose() + &k * &m.r * k.transpose();
    let pn = (&pn + pn.transpose()) * 0.5;
    p.copy_from_slice(pn.as_slice());
    Ok(nis)
}

/// What one frame of the filter came to.
enum Outcome {
    /// The frame's estimate (the state is committed).
    Done(Box<Estimate>),
    /// The fix was refused once too often in a row: nothing committed.
    Diverged,
}

impl RadarInertial {
    /// Filter one frame with the radar `fix` (velocity, static points), from the committed
    /// state or, without one, from the fix.
    fn filter(
        &mut self,
        input: &FrameInput<'_>,
        fix: Option<(Velocity, usize)>,
    ) -> Result<Outcome, NoEstimate> {
        let imu = input.imu;
        let (ta, tb) = frame_active_span_s(input.cfg, input.frame.index);
        let p = self.params;
        let fresh = self.state.is_none();
        let mut state = match self.state {
            Some(s) => s,
            None => {
                if fix.is_none() {
                    return Err(NoEstimate::ImuAligning {
                        fixes: 0,
                        span_s: 0.0,
                    });
                }
                let start = imu.partition_point(|s| s.t_s <= ta).max(1) - 1;
                let at = Reading::of(&imu[start]).ok_or(NoEstimate::NonFiniteInput { count: 1 })?;
                let span_s = at.t_s - imu[0].t_s;
                if span_s + ALIGN_SLACK_S < p.align_s {
                    return Err(NoEstimate::ImuAligning { fixes: 0, span_s });
                }
                self.initial(at, Self::readings(imu, f64::NEG_INFINITY, at.t_s)?)
            }
        };

        // Commit the readings up to the frame's start.
        let before = Self::readings(imu, state.at.t_s, ta)?;
        self.commit(&mut state, &before);

        // The frame's states as affine maps of the committed one, and their time mean.
        let inside = Self::readings(imu, state.at.t_s, tb)?;
        let dir = Self::gamma_dir(&state.x);
        let mut nodes: Vec<(f64, Affine, Vector3<f64>)> = Vec::new();
        let mut m = Affine::identity();
        let mut last = state.at;
        let start = last.at(inside.first(), ta.max(last.t_s));
        self.step(&mut m, &last, &start, &dir);
        last = start;
        nodes.push((last.t_s, m, last.w));
        for r in inside.iter().filter(|r| r.t_s > ta) {
            self.step(&mut m, &last, r, &dir);
            last = *r;
            nodes.push((last.t_s, m, last.w));
        }
        if last.t_s < tb {
            let end = last.at(None, tb);
            self.step(&mut m, &last, &end, &dir);
            last = end;
            nodes.push((last.t_s, m, last.w));
        }
        let (mut phi_bar, mut u_bar, mut q_bar) = (MS::zeros(), VS::zeros(), MS::zeros());
        let mut w_bar = Vector3::zeros();
        let span = nodes[nodes.len() - 1].0 - nodes[0].0;
        if span > 0.0 {
            for pair in nodes.windows(2) {
                let h = (pair[1].0 - pair[0].0) / span * 0.5;
                phi_bar += (pair[0].1.phi + pair[1].1.phi) * h;
                u_bar += (pair[0].1.u + pair[1].1.u) * h;
                q_bar += (pair[0].1.q + pair[1].1.q) * h;
                w_bar += (pair[0].2 + pair[1].2) * h;
            }
        } else {
            (phi_bar, u_bar, q_bar) = (nodes[0].1.phi, nodes[0].1.u, nodes[0].1.q);
            w_bar = nodes[0].2;
        }
        let lever = w_bar.cross(&Vector3::from(p.lever_arm_m));
        let mean_of = |x: &VS| phi_bar * x + u_bar;
        let hv = phi_bar.fixed_rows::<3>(0).into_owned();

        // The radar fix.
        let mut used = None;
        if let Some((v, n_static)) = fix {
            let rows = if v.z_m_s.is_some() { 3 } else { 2 };
            let z = Vector3::from(v.vector_m_s()) - lever;
            let xbar = mean_of(&state.x);
            let meas = Measurement {
                h: DMatrix::from_fn(rows, NS, |i, j| hv[(i, j)]),
                resid: DVector::from_fn(rows, |i, _| z[i] - xbar[i]),
                r: DMatrix::from_fn(rows, rows, |i, j| {
                    v.covariance_m2_s2[i][j]
                        + q_bar[(i, j)]
                        + if i == j {
                            RADAR_ALLOWANCE_M_S.powi(2)
                        } else {
                            0.0
                        }
                }),
            };
            let consider: &[usize] = if rows == 3 { &[] } else { &[2, H] };
            let taken = update(&mut state.x, &mut state.p, &meas, !fresh, consider);
            if !fresh {
                self.match_covariance(taken.unwrap_or_else(|n| n), rows);
            }
            if taken.is_ok() {
                self.refusals = 0;
                used = Some((n_static, rows == 3));
            } else if fresh {
                // A first fix the update cannot take (a singular covariance): no start.
                return Err(NoEstimate::ImuAligning {
                    fixes: 0,
                    span_s: 0.0,
                });
            } else {
                self.refusals += 1;
                if self.refusals >= p.max_refusals {
                    // Fixes that keep disagreeing with the prediction: the prediction drifted
                    // (an IMU error the model does not hold), not every fix. Widen the
                    // velocity's covariance by the innovation and take the fix; gravity,
                    // bias and height keep what they know.
                    for i in 0..rows {
                        state.p[(i, i)] += meas.resid[i] * meas.resid[i];
                    }
                    if update(&mut state.x, &mut state.p, &meas, false, consider).is_err() {
                        return Ok(Outcome::Diverged);
                    }
                    self.refusals = 0;
                    used = Some((n_static, rows == 3));
                }
            }
        }
        project_gravity(&mut state.x, &mut state.p, p.gravity_m_s2);
        // The platform holds its height: the frame mean of h is 0 ± σ_h.
        if let Some(sh) = p.height_sigma_m {
            let xbar = mean_of(&state.x);
            let meas = Measurement {
                h: DMatrix::from_fn(1, NS, |_, j| phi_bar[(H, j)]),
                resid: DVector::from_element(1, -xbar[H]),
                r: DMatrix::from_element(1, 1, sh * sh),
            };
            // Ungated, and it cannot fail: its R is positive.
            let _ = update(&mut state.x, &mut state.p, &meas, false, &[]);
        }

        // The frame's estimate.
        let xbar = mean_of(&state.x);
        let v_out = Vector3::new(xbar[0], xbar[1], xbar[2]) + lever;
        let cov = hv * state.p * hv.transpose() + q_bar.fixed_view::<3, 3>(0, 0);
        // Commit the frame's readings.
        self.commit(&mut state, &inside);
        if !(state.x.iter().all(|x| x.is_finite())
            && state.p.iter().all(|x| x.is_finite())
            && v_out.iter().all(|x| x.is_finite()))
        {
            self.state = None;
            return Err(NoEstimate::NonFiniteInput { count: 1 });
        }
        self.state = Some(state);

        let speed = v_out.norm();
        crate::fit::check_aliasing(speed, input.cfg.max_velocity_m_s())?;
        let mut covariance_m2_s2 = [[0.0; 3]; 3];
        for (i, row) in covariance_m2_s2.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = cov[(i, j)];
            }
        }
        let velocity = Velocity {
            x_m_s: v_out.x,
            y_m_s: v_out.y,
            z_m_s: Some(v_out.z),
            covariance_m2_s2,
            vz_gradient: None,
        };
        Ok(Outcome::Done(Box::new(Estimate {
            speed_m_s: speed,
            sigma_speed_m_s: velocity.sigma_speed_m_s(),
            velocity: Some(velocity),
            heading_rad: (speed > 0.0).then(|| v_out.x.atan2(v_out.y)),
            n_static: used.map_or(0, |(n, _)| n),
            diagnostics: Default::default(),
        })))
    }
}

/// Put γ back on |γ| = g after an update: `γ ← g·γ/|γ|` and `P ← JPJᵀ` with the Jacobian
/// `J_γ = (g/|γ|)(I − γ̂γ̂ᵀ)` of that map — the estimate projection of a Kalman filter with an
/// equality constraint (D. Simon and T. L. Chia, "Kalman filtering with state equality
/// constraints", IEEE Trans. Aerosp. Electron. Syst. 38(1), 2002). A linearised |γ| = g
/// measurement instead would divide by the near-zero variance along γ̂ and let a
/// linearisation error move v by metres per second.
fn project_gravity(x: &mut VS, p: &mut MS, g: f64) {
    let gamma = Vector3::new(x[3], x[4], x[5]);
    let n = gamma.norm();
    if !(n > 0.0 && n.is_finite()) {
        return;
    }
    let dir = gamma / n;
    x.fixed_rows_mut::<3>(3).copy_from(&(dir * g));
    let mut j = MS::identity();
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&((Matrix3::identity() - dir * dir.transpose()) * (g / n)));
    *p = j * *p * j.transpose();
}

impl SpeedEstimator for RadarInertial {
    fn name(&self) -> &'static str {
        "radar-inertial"
    }

    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
        let Some(first) = input.imu.first().filter(|s| s.t_s <= input.t_s) else {
            return Err(NoEstimate::NoImuData { t_s: input.t_s });
        };
        if input.t_s <= self.last_frame_t_s || first.t_s != self.first_imu_t_s {
            self.state = None;
            self.refusals = 0;
            self.q_scale = 1.0;
            self.nis_window.clear();
            self.first_imu_t_s = first.t_s;
        }
        self.last_frame_t_s = input.t_s;
        let fix = first_fix(&mut self.radar, input, true);
        match self.filter(input, fix)? {
            Outcome::Done(e) => Ok(*e),
            Outcome::Diverged => {
                // The widened update could not be made either: start again from this fix.
                self.state = None;
                self.refusals = 0;
                match self.filter(input, fix)? {
                    Outcome::Done(e) => Ok(*e),
                    // Not reached: a fresh start that cannot take its fix returns
                    // `ImuAligning` before any refusal is counted.
                    Outcome::Diverged => Err(NoEstimate::ImuAligning {
                        fixes: 0,
                        span_s: 0.0,
                    }),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::Diagnostics;
    use crate::methods::imu::imu_up_to_frame_end;
    use egoradar_radar::{AdcFrame, FrameShape, RadarConfig};
    use nalgebra::Rotation3;

    const G: f64 = STANDARD_GRAVITY_M_S2;

    /// A platform moving at ≈ 0.5 m/s along world y, yawing at 0.2 rad/s, rolled 3°, with a
    /// 2 cm, 2 Hz vertical bob (its height held on average) and 0.3 m/s² along y from 1.5 s.
    fn rot(t: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), 0.2 * t)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), 0.05)
    }
    fn omega_b() -> Vector3<f64> {
        Rotation3::from_axis_angle(&Vector3::y_axis(), 0.05).inverse() * Vector3::new(0.0, 0.0, 0.2)
    }
    const W_BOB: f64 = 2.0 * std::f64::consts::PI * 2.0;
    fn vel_w(t: f64) -> Vector3<f64> {
        Vector3::new(
            0.0,
            0.5 + 0.3 * (t - 1.5).max(0.0),
            0.02 * W_BOB * (W_BOB * t).cos(),
        )
    }
    fn acc_w(t: f64) -> Vector3<f64> {
        Vector3::new(
            0.0,
            if t > 1.5 { 0.3 } else { 0.0 },
            -0.02 * W_BOB * W_BOB * (W_BOB * t).sin(),
        )
    }
    fn vel_b(t: f64) -> Vector3<f64> {
        rot(t).inverse() * vel_w(t)
    }
    fn imu(rate_hz: f64, t_end: f64) -> Vec<ImuSample> {
        (0..=(t_end * rate_hz) as usize)
            .map(|i| {
                let t = i as f64 / rate_hz;
                let f = rot(t).inverse() * (acc_w(t) + Vector3::new(0.0, 0.0, G));
                let w = omega_b();
                ImuSample {
                    t_s: t,
                    accel_m_s2: [f.x, f.y, f.z],
                    gyro_rad_s: [w.x, w.y, w.z],
                }
            })
            .collect()
    }
    fn cfg() -> RadarConfig {
        include_str!("../../../../scenes/radar/iwr1843_radartrack.cfg")
            .parse()
            .unwrap()
    }
    /// The frame-mean body velocity over frame `k`'s active chirps.
    fn frame_mean(cfg: &RadarConfig, k: u64) -> Vector3<f64> {
        let (a, b) = frame_active_span_s(cfg, k);
        let n = 200;
        (0..=n)
            .map(|i| vel_b(a + (b - a) * i as f64 / n as f64))
            .fold(Vector3::zeros(), |s, v| s + v)
            / (n + 1) as f64
    }

    /// A radar method that reports the planar frame-mean velocity with ±1 mm/s of
    /// deterministic error, no fix on the frames `skip` names, and `bad` (m/s) added on the
    /// frames `bad_at` names.
    struct PlanarOracle {
        skip: fn(u64) -> bool,
        bad_at: fn(u64) -> bool,
        bad: f64,
    }
    impl SpeedEstimator for PlanarOracle {
        fn name(&self) -> &'static str {
            "oracle"
        }
        fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
            let k = input.frame.index;
            if (self.skip)(k) {
                return Err(NoEstimate::NoDetections);
            }
            let v = frame_mean(input.cfg, k);
            let e = if k.is_multiple_of(2) { 1e-3 } else { -1e-3 };
            let extra = if (self.bad_at)(k) { self.bad } else { 0.0 };
            Ok(Estimate {
                speed_m_s: v.xy().norm(),
                sigma_speed_m_s: 1e-3,
                velocity: Some(Velocity {
                    x_m_s: v.x + e + extra,
                    y_m_s: v.y - e,
                    z_m_s: None,
                    covariance_m2_s2: [[1e-6, 0.0, 0.0], [0.0, 1e-6, 0.0], [0.0, 0.0, 0.0]],
                    vz_gradient: None,
                }),
                heading_rad: None,
                n_static: 3,
                diagnostics: Diagnostics::default(),
            })
        }
    }

    /// A radar method with one scripted answer (a 3-D velocity of 0.2 m/s along y, or a
    /// refusal) that counts its calls.
    struct Scripted {
        refusal: Option<fn() -> NoEstimate>,
        calls: std::sync::Arc<std::sync::atomic::AtomicUsize>,
    }

    impl SpeedEstimator for Scripted {
        fn name(&self) -> &'static str {
            "scripted"
        }
        fn estimate(&mut self, _: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
            self.calls
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if let Some(r) = self.refusal {
                return Err(r());
            }
            Ok(Estimate {
                speed_m_s: 0.2,
                sigma_speed_m_s: 1e-3,
                velocity: Some(Velocity {
                    x_m_s: 0.0,
                    y_m_s: 0.2,
                    z_m_s: Some(0.02),
                    covariance_m2_s2: [[1e-6, 0.0, 1e-7], [0.0, 1e-6, 0.0], [1e-7, 0.0, 1e-6]],
                    vz_gradient: None,
                }),
                heading_rad: None,
                n_static: 4,
                diagnostics: Diagnostics::default(),
            })
        }
    }

    #[test]
    fn the_first_fix_is_planar_every_method_runs_and_a_segmentation_refusal_vetoes_later_ones() {
        let cfg = cfg();
        let frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
        let input = FrameInput::new(&frame, &cfg);
        let fit = || NoEstimate::NoDetections;
        let all_dynamic = || NoEstimate::AllDynamic {
            n_points: 4,
            largest: 2,
            needed: 3,
        };
        let run = |script: &[Option<fn() -> NoEstimate>]| {
            let calls: Vec<_> = script.iter().map(|_| Default::default()).collect();
            let mut chain: Vec<Box<dyn SpeedEstimator>> = script
                .iter()
                .zip(&calls)
                .map(
                    |(&refusal, c): (_, &std::sync::Arc<std::sync::atomic::AtomicUsize>)| {
                        Box::new(Scripted {
                            refusal,
                            calls: c.clone(),
                        }) as Box<dyn SpeedEstimator>
                    },
                )
                .collect();
            let fix = first_fix(&mut chain, &input, true);
            assert!(
                calls
                    .iter()
                    .all(|c| c.load(std::sync::atomic::Ordering::Relaxed) == 1),
                "every method sees the frame"
            );
            fix
        };
        // The first velocity, planar: v_z and its covariance row and column dropped.
        let (v, n) = run(&[Some(fit), None, None]).unwrap();
        assert_eq!((v.y_m_s, v.z_m_s, n), (0.2, None, 4));
        assert_eq!(v.covariance_m2_s2[0][2], 0.0);
        assert_eq!(v.covariance_m2_s2[2][2], 0.0);
        // An earlier method's segmentation refusal — the first's or a later fallback's —
        // vetoes the methods after it; a method's own velocity before it is kept.
        assert!(run(&[Some(all_dynamic), None]).is_none());
        assert!(run(&[Some(fit), Some(all_dynamic), None]).is_none());
        assert!(run(&[None, Some(all_dynamic), None]).is_some());
    }

    /// One estimate against the frame-mean truth: the horizontal and vertical errors (m/s)
    /// and their σ.
    #[derive(Debug, Clone, Copy)]
    struct Row {
        k: u64,
        xy: f64,
        sigma_xy: f64,
        z: f64,
        sigma_z: f64,
        n_static: usize,
    }

    /// Every estimate over `frames`.
    fn run(oracle: PlanarOracle, frames: impl Iterator<Item = u64>) -> Vec<Row> {
        let cfg = cfg();
        let imu = imu(200.0, 4.2);
        let mut f =
            RadarInertial::with_radar(vec![Box::new(oracle)], RadarInertialParams::default());
        let mut out = Vec::new();
        for k in frames {
            let frame = AdcFrame::zeros(k, FrameShape::from(&cfg));
            let input = FrameInput::new(&frame, &cfg).with_imu(imu_up_to_frame_end(&cfg, k, &imu));
            if let Ok(e) = f.estimate(&input) {
                let v = e.velocity.unwrap();
                let d = Vector3::from(v.vector_m_s()) - frame_mean(&cfg, k);
                out.push(Row {
                    k,
                    xy: d.xy().norm(),
                    sigma_xy: (v.covariance_m2_s2[0][0] + v.covariance_m2_s2[1][1]).sqrt(),
                    z: d.z.abs(),
                    sigma_z: v.covariance_m2_s2[2][2].sqrt(),
                    n_static: e.n_static,
                });
            }
        }
        out
    }

    fn never(_: u64) -> bool {
        false
    }

    /// Every error within 3σ; after the first second horizontally better than the fixes
    /// (√2 mm/s off), and within 3 mm/s on a frame without one; v_z (which no
    /// planar fix sees: ±0.25 m/s of bob) after 2.5 s within 10 mm/s — its error falls as the
    /// height prior accumulates.
    fn check_tracking(est: &[Row]) {
        for r in est {
            assert!(r.z <= 3.0 * r.sigma_z && r.xy <= 3.0 * r.sigma_xy, "{r:?}");
            if r.k >= 10 {
                assert!(r.xy < if r.n_static > 0 { 1.4e-3 } else { 3e-3 }, "{r:?}");
            }
            if r.k >= 25 {
                assert!(r.z < 0.01, "{r:?}");
            }
        }
    }

    #[test]
    fn it_tracks_the_3d_velocity_a_planar_radar_cannot_see() {
        let est = run(
            PlanarOracle {
                skip: never,
                bad_at: never,
                bad: 0.0,
            },
            0..40,
        );
        // It starts once 0.2 s of IMU record is in: frame 2 (t = 0.22 s).
        assert_eq!(est.first().unwrap().k, 2, "{est:?}");
        assert_eq!(est.len(), 38);
        assert!(est.iter().all(|r| r.n_static == 3));
        check_tracking(&est);
    }

    #[test]
    fn frames_without_a_fix_are_predicted_and_a_garbage_fix_is_refused() {
        let est = run(
            PlanarOracle {
                skip: |k| k % 3 == 2,
                bad_at: |k| k == 20,
                bad: 0.5,
            },
            0..40,
        );
        assert_eq!(est.len(), 37, "{est:?}");
        let predicted: Vec<&Row> = est.iter().filter(|r| r.k % 3 == 2).collect();
        assert_eq!(predicted.len(), 12, "{predicted:?}");
        assert!(predicted.iter().all(|r| r.n_static == 0));
        // The 0.5 m/s-off fix of frame 20 is not used, and the estimate stays right.
        let f20 = est.iter().find(|r| r.k == 20).unwrap();
        assert_eq!(f20.n_static, 0, "{f20:?}");
        check_tracking(&est);
    }

    #[test]
    fn missing_frames_are_bridged_by_the_imu() {
        let est = run(
            PlanarOracle {
                skip: never,
                bad_at: never,
                bad: 0.0,
            },
            (0..40).filter(|k| k % 3 != 2),
        );
        // From frame 3 (frame 2 never came): 25 of the 27 frames given.
        assert_eq!(est.len(), 25, "{est:?}");
        check_tracking(&est);
    }

    #[test]
    fn no_imu_data_or_too_short_a_record_is_refused_with_the_reason() {
        let cfg = cfg();
        let frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
        let mut f = RadarInertial::new(1);
        assert!(matches!(
            f.estimate(&FrameInput::new(&frame, &cfg)),
            Err(NoEstimate::NoImuData { .. })
        ));
        let imu = imu(200.0, 0.5);
        let input = FrameInput::new(&frame, &cfg).with_imu(imu_up_to_frame_end(&cfg, 0, &imu));
        assert!(matches!(
            f.estimate(&input),
            Err(NoEstimate::ImuAligning { .. })
        ));
        let mut bad = imu.clone();
        bad[3].accel_m_s2[0] = f64::NAN;
        let frame5 = AdcFrame::zeros(5, FrameShape::from(&cfg));
        let mut g = RadarInertial::with_radar(
            vec![Box::new(PlanarOracle {
                skip: never,
                bad_at: never,
                bad: 0.0,
            })],
            RadarInertialParams::default(),
        );
        let input = FrameInput::new(&frame5, &cfg).with_imu(&bad);
        assert!(matches!(
            g.estimate(&input),
            Err(NoEstimate::NonFiniteInput { .. })
        ));
    }
}
