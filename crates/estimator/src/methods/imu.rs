//! `imu`: strap-down integration of the accelerometer and gyro, initialised the way a user
//! initialises an IMU on a platform that is already moving — a stated initial velocity and a
//! gravity alignment that does not need rest. After the initialisation it never looks at the
//! radar again: its error is the IMU's drift, which is the point of the baseline.
//!
//! **Mechanisation** (strap-down, in the frame B0 of the body at the first IMU sample t0; e.g.
//! Titterton & Weston, *Strapdown Inertial Navigation Technology*, 2nd ed., 2004, ch. 3):
//! `ΔṘ = ΔR·[ω_b]×` with `ΔR(t0) = I` (body attitude relative to B0, from the gyro, rad/s), and
//! `F(t) = ∫_{t0}^{t} ΔR·f_b dt` (specific force rotated into B0, m/s). Then, exactly,
//!
//! `u(t) ≡ ΔR(t)·v_b(t) = v0 + γ·(t − t0) + F(t)`                                         (1)
//!
//! — `v̇_w = R·f_b + g_w` rotated by the constant `R(t0)ᵀ` — where `v_b` is the velocity in the
//! body (= radar) frame, `v0 = v_b(t0)` and `γ` is gravity expressed in B0, `|γ| = g`. Speed
//! is `|v_b| = |u|`; the world's yaw never enters. Attitude steps `ΔR ← ΔR·exp(ω̄·dt)` with the
//! mid-point rate, F by the trapezoid rule. The IMU is co-located with and aligned to the radar
//! (as the simulator models it; a real rig needs its extrinsics first).
//!
//! **Initialisation** (the unknowns are v0 and the tilt of γ; g is the known local gravity,
//! default 9.80665 m/s²):
//! * [`ImuInit::Radar`] (default, what the bench runs): velocity fixes `v̂_k` from a radar method
//!   (`doppler-lsq`, else `doppler-interp`, else `kellner`) on the first frames give `u_k = ΔR(t_k)·v̂_k − F̄_k = v0 + γ·τ_k`
//!   by (1); least squares per horizontal axis of B0 (intercept v0, slope γ) — in-motion
//!   alignment by velocity matching. `γ_z = −√(g² − γ_x² − γ_y²)` and `v0_z` follows from the z
//!   components with that slope (the radar's planar fits say v_z = 0: right for a UGV, the mean
//!   over a bobbing UAV's window). Tilt error ≈ σ(slope)/g with σ(slope) ≈ σ_v·√12/(√N·T) for
//!   N fixes over T s. The fit waits for ≥ `min_fixes` fixes spanning ≥ `align_s` (default 3 over
//!   0.5 s), then is frozen; frames before that are [`NoEstimate::ImuAligning`].
//! * [`ImuInit::Known`]: `v0` given (radar frame at t0 — a known start, e.g. a UGV launched at a
//!   set speed). γ from the gyro-compensated mean specific force over the first `align_s`:
//!   `γ_xy = −F_xy(t0 + T)/T`, which assumes `u` is the same at both ends of the window
//!   (constant velocity in B0 — a platform holding its speed, rotating or not), not rest; its
//!   error is tilt ≈ |Δu_xy|/(g·T).
//!
//! **Error growth** after alignment: tilt δ → g·δ·t; accelerometer bias b_a → b_a·t; gyro
//! bias b_g → ½·g·b_g·t² (all m/s). The estimate of a frame is the mean of `v_b` over the IMU
//! samples inside the frame's active chirps (the estimand: the frame-mean velocity), or at the
//! last sample before the frame's middle when none falls inside.

use crate::estimate::{Estimate, FrameInput, NoEstimate, SpeedEstimator, Velocity};
use egoradar_radar::{ImuSample, RadarConfig};
use nalgebra::{UnitQuaternion, Vector3};

/// Standard gravity (m/s²), the default local gravity.
pub(crate) const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

/// Slack of the alignment-window test (s): frame and sample times are sums of periods in f64,
/// so the fixes of frames 0 and 5 of a 0.1 s frame period span 0.49999999999999994 s, not
/// 0.5 s; without it a 0.5 s window waited one frame more than it says. 1 ns is far below any
/// IMU sample interval, so it never admits a window short by a sample.
pub(crate) const ALIGN_SLACK_S: f64 = 1e-9;

/// How the integration learns its initial velocity and tilt.
pub enum ImuInit {
    /// From the velocity fixes of these radar methods (the first that gives a velocity vector
    /// on a frame is used), over the alignment window; never after it.
    Radar(Vec<Box<dyn SpeedEstimator>>),
    /// A known velocity at the first IMU sample, in the radar frame (m/s).
    Known {
        /// v_b(t0) (m/s).
        velocity_m_s: [f64; 3],
    },
}

impl std::fmt::Debug for ImuInit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ImuInit::Radar(m) => {
                let names: Vec<&str> = m.iter().map(|e| e.name()).collect();
                write!(f, "Radar({names:?})")
            }
            ImuInit::Known { velocity_m_s } => write!(f, "Known({velocity_m_s:?})"),
        }
    }
}

/// Integration state: attitude and rotated specific-force integral since t0.
#[derive(Debug, Clone, Copy)]
struct Track {
    t0_s: f64,
    t_s: f64,
    dq: UnitQuaternion<f64>,
    f_int: Vector3<f64>,
    last_f_b: Vector3<f64>,
    last_w_b: Vector3<f64>,
}

/// One IMU sample's integrated state.
#[derive(Debug, Clone, Copy)]
struct Node {
    t_s: f64,
    dq: UnitQuaternion<f64>,
    f_int: Vector3<f64>,
}

/// A radar velocity fix turned into (τ_k, u_k − F̄_k) of (1).
#[derive(Debug, Clone, Copy)]
struct Fix {
    tau_s: f64,
    y: Vector3<f64>,
}

/// The frozen initial state: v0 and γ in B0.
#[derive(Debug, Clone, Copy)]
struct Aligned {
    v0: Vector3<f64>,
    gamma: Vector3<f64>,
}

/// The IMU-integration baseline.
#[derive(Debug)]
pub struct ImuIntegration {
    /// How v0 and the tilt are found.
    pub init: ImuInit,
    /// Alignment window (s); default 0.5.
    pub align_s: f64,
    /// Radar fixes needed in the window ([`ImuInit::Radar`]); default 3.
    pub min_fixes: usize,
    /// Local gravity (m/s²); default `STANDARD_GRAVITY_M_S2`.
    pub gravity_m_s2: f64,
    track: Option<Track>,
    fixes: Vec<Fix>,
    aligned: Option<Aligned>,
    last_frame_t_s: f64,
}

impl ImuIntegration {
    /// Initialised from the radar's own first fixes (`doppler-lsq`, else `doppler-interp`, else
    /// `kellner` seeded with `seed`: [`crate::methods::radar_inertial::RadarInertial::new`]'s
    /// chain).
    pub fn radar_aided(seed: u64) -> Self {
        Self::new(ImuInit::Radar(crate::methods::radar_inertial::fix_chain(
            seed,
        )))
    }

    /// Initialised from a known velocity at the first IMU sample (radar frame, m/s).
    pub fn with_known_start(velocity_m_s: [f64; 3]) -> Self {
        Self::new(ImuInit::Known { velocity_m_s })
    }

    /// With this initialisation and the default window and gravity.
    pub fn new(init: ImuInit) -> Self {
        ImuIntegration {
            init,
            align_s: 0.5,
            min_fixes: 3,
            gravity_m_s2: STANDARD_GRAVITY_M_S2,
            track: None,
            fixes: Vec::new(),
            aligned: None,
            last_frame_t_s: f64::NEG_INFINITY,
        }
    }

    fn restart(&mut self) {
        self.track = None;
        self.fixes.clear();
        self.aligned = None;
    }

    /// Integrate every sample after the track's time up to `t_end_s`; return the nodes of the
    /// samples at or after `keep_from_s`.
    fn advance(
        &mut self,
        imu: &[ImuSample],
        t_end_s: f64,
        keep_from_s: f64,
    ) -> Result<Vec<Node>, NoEstimate> {
        let first = imu.first().ok_or(NoEstimate::NoImuData { t_s: t_end_s })?;
        let st = self.track.get_or_insert_with(|| Track {
            t0_s: first.t_s,
            t_s: first.t_s,
            dq: UnitQuaternion::identity(),
            f_int: Vector3::zeros(),
            last_f_b: vec3(first.accel_m_s2),
            last_w_b: vec3(first.gyro_rad_s),
        });
        let mut nodes = Vec::new();
        if st.t_s >= keep_from_s {
            nodes.push(Node {
                t_s: st.t_s,
                dq: st.dq,
                f_int: st.f_int,
            });
        }
        let t_from = st.t_s;
        for s in imu.iter().filter(|s| s.t_s > t_from && s.t_s <= t_end_s) {
            let dt = s.t_s - st.t_s;
            let (f1, w1) = (vec3(s.accel_m_s2), vec3(s.gyro_rad_s));
            if !(f1.iter().chain(w1.iter()).all(|x| x.is_finite()) && dt.is_finite()) {
                return Err(NoEstimate::NonFiniteInput { count: 1 });
            }
            let q1 = st.dq * UnitQuaternion::from_scaled_axis((st.last_w_b + w1) * 0.5 * dt);
            st.f_int += (st.dq * st.last_f_b + q1 * f1) * 0.5 * dt;
            st.dq = q1;
            st.t_s = s.t_s;
            st.last_f_b = f1;
            st.last_w_b = w1;
            if s.t_s >= keep_from_s {
                nodes.push(Node {
                    t_s: st.t_s,
                    dq: st.dq,
                    f_int: st.f_int,
                });
            }
        }
        if nodes.is_empty() {
            nodes.push(Node {
                t_s: st.t_s,
                dq: st.dq,
                f_int: st.f_int,
            });
        }
        Ok(nodes)
    }

    /// `γ` from its horizontal part and |γ| = g.
    fn complete_gravity(&self, gx: f64, gy: f64) -> Option<Vector3<f64>> {
        let g2 = self.gravity_m_s2 * self.gravity_m_s2 - gx * gx - gy * gy;
        (g2 > 0.0).then(|| Vector3::new(gx, gy, -g2.sqrt()))
    }

    /// Least squares of (1) over the fixes (module docs).
    fn fit(&self) -> Option<Aligned> {
        let n = self.fixes.len() as f64;
        let tm = self.fixes.iter().map(|f| f.tau_s).sum::<f64>() / n;
        let ym = self.fixes.iter().fold(Vector3::zeros(), |a, f| a + f.y) / n;
        let stt: f64 = self.fixes.iter().map(|f| (f.tau_s - tm).powi(2)).sum();
        if !(stt > 0.0) {
            return None;
        }
        let sty = self
            .fixes
            .iter()
            .fold(Vector3::zeros(), |a, f| a + (f.y - ym) * (f.tau_s - tm));
        let gamma = self.complete_gravity(sty.x / stt, sty.y / stt)?;
        let v0 = ym - gamma * tm;
        Some(Aligned { v0, gamma })
    }
}

fn vec3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Start and end (s) of frame `index`'s active chirps: from the frame trigger to the end of
/// its last chirp (`RadarConfig::frame_active_time_s`).
pub(crate) fn frame_active_span_s(cfg: &RadarConfig, index: u64) -> (f64, f64) {
    let t0 = cfg.frame().trigger_delay_ms * 1e-3 + index as f64 * cfg.frame_period_s();
    (t0, t0 + cfg.frame_active_time_s())
}

/// The IMU samples a capture holds once frame `index` is done: those up to the end of its
/// last chirp (`imu` sorted by time). The bench, `estimate` and the Python package give
/// estimators this window.
pub(crate) fn imu_up_to_frame_end<'a>(
    cfg: &RadarConfig,
    index: u64,
    imu: &'a [egoradar_radar::ImuSample],
) -> &'a [egoradar_radar::ImuSample] {
    let (_, t_end) = frame_active_span_s(cfg, index);
    &imu[..imu.partition_point(|s| s.t_s <= t_end)]
}

impl SpeedEstimator for ImuIntegration {
    fn name(&self) -> &'static str {
        "imu"
    }

    /// Dead reckoning from the accelerometer and gyro alone: no heading or axis prior.
    fn uses_motion_prior(&self) -> bool {
        false
    }

    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
        let imu = input.imu;
        if imu.first().is_none_or(|s| s.t_s > input.t_s) {
            return Err(NoEstimate::NoImuData { t_s: input.t_s });
        }
        if input.t_s <= self.last_frame_t_s || self.track.is_some_and(|t| t.t0_s != imu[0].t_s) {
            self.restart();
        }
        self.last_frame_t_s = input.t_s;
        let (ta, tb) = frame_active_span_s(input.cfg, input.frame.index);
        let nodes = self.advance(imu, tb, ta)?;
        let t0 = self.track.expect("advanced").t0_s;
        // The node nearest the frame's middle, for the fix's attitude.
        let mid = nodes
            .iter()
            .min_by(|a, b| {
                (a.t_s - input.t_s)
                    .abs()
                    .total_cmp(&(b.t_s - input.t_s).abs())
            })
            .copied()
            .expect("advance returns a node");
        let n = nodes.len() as f64;
        let tau_mean = nodes.iter().map(|x| x.t_s - t0).sum::<f64>() / n;
        let f_mean = nodes.iter().fold(Vector3::zeros(), |a, x| a + x.f_int) / n;
        if self.aligned.is_none() {
            let known = match &self.init {
                ImuInit::Known { velocity_m_s } => Some(vec3(*velocity_m_s)),
                ImuInit::Radar(_) => None,
            };
            if let Some(v0) = known {
                let span = mid.t_s - t0;
                let aligning = NoEstimate::ImuAligning {
                    fixes: 0,
                    span_s: span,
                };
                if span + ALIGN_SLACK_S < self.align_s {
                    return Err(aligning);
                }
                let gamma = self
                    .complete_gravity(-mid.f_int.x / span, -mid.f_int.y / span)
                    .ok_or(aligning)?;
                self.aligned = Some(Aligned { v0, gamma });
            } else {
                let fix = match &mut self.init {
                    // The fix `radar-inertial` takes, with the fit's v_z (a planar fix is
                    // taken with v_z = 0).
                    ImuInit::Radar(aids) => {
                        crate::methods::radar_inertial::first_fix(aids, input, false)
                            .map(|(v, _)| v.vector_m_s())
                    }
                    ImuInit::Known { .. } => None,
                };
                if let Some(v) = fix.map(vec3).filter(|v| v.iter().all(|x| x.is_finite())) {
                    self.fixes.push(Fix {
                        tau_s: tau_mean,
                        y: mid.dq * v - f_mean,
                    });
                }
                let span = match (self.fixes.first(), self.fixes.last()) {
                    (Some(a), Some(b)) => b.tau_s - a.tau_s,
                    _ => 0.0,
                };
                let aligning = NoEstimate::ImuAligning {
                    fixes: self.fixes.len(),
                    span_s: span,
                };
                if self.fixes.len() < self.min_fixes || span + ALIGN_SLACK_S < self.align_s {
                    return Err(aligning);
                }
                self.aligned = Some(self.fit().ok_or(aligning)?);
            }
        }
        let al = self.aligned.expect("aligned above");
        let v_b = nodes.iter().fold(Vector3::zeros(), |a, x| {
            a + x.dq.inverse() * (al.v0 + al.gamma * (x.t_s - t0) + x.f_int)
        }) / n;
        let speed = v_b.norm();
        if !speed.is_finite() {
            return Err(NoEstimate::NonFiniteInput { count: 1 });
        }
        let velocity = Velocity {
            x_m_s: v_b.x,
            y_m_s: v_b.y,
            z_m_s: Some(v_b.z),
            covariance_m2_s2: random_walk_cov(input.imu, self.align_s, input.t_s),
            vz_gradient: None,
        };
        Ok(Estimate {
            speed_m_s: speed,
            sigma_speed_m_s: velocity.sigma_speed_m_s(),
            velocity: Some(velocity),
            heading_rad: (speed > 0.0).then(|| v_b.x.atan2(v_b.y)),
            n_static: 0,
            diagnostics: Default::default(),
        })
    }
}

/// Velocity covariance of white accelerometer noise integrated from the first sample to `t_s`:
/// `σ_a,k²·Δt·(t − t0)` per axis k (random walk), σ_a,k² the variance of the specific force over
/// the alignment window (at rest) and Δt the mean sample interval (m²/s²). Bias and attitude
/// error are not in it — they make the drift this baseline shows — so it under-states the
/// error as the integration goes on.
pub(crate) fn random_walk_cov(imu: &[ImuSample], align_s: f64, t_s: f64) -> [[f64; 3]; 3] {
    let mut cov = [[0.0; 3]; 3];
    let Some(first) = imu.first() else { return cov };
    let win: Vec<&ImuSample> = imu
        .iter()
        .take_while(|s| s.t_s <= first.t_s + align_s)
        .collect();
    if win.len() < 2 {
        return cov;
    }
    let dt = (win[win.len() - 1].t_s - first.t_s) / (win.len() - 1) as f64;
    let n = win.len() as f64;
    for (k, row) in cov.iter_mut().enumerate() {
        let mean = win.iter().map(|s| s.accel_m_s2[k]).sum::<f64>() / n;
        let var = win
            .iter()
            .map(|s| (s.accel_m_s2[k] - mean).powi(2))
            .sum::<f64>()
            / (n - 1.0);
        let c = var * dt * (t_s - first.t_s).max(0.0);
        row[k] = if c.is_finite() { c } else { 0.0 };
    }
    cov
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::{Diagnostics, frame_mid_time_s};
    use egoradar_radar::{AdcFrame, FrameShape};
    use nalgebra::Rotation3;

    const G: f64 = STANDARD_GRAVITY_M_S2;

    /// A platform already moving at 4.2 m/s along world x when the IMU starts, yawing at
    /// 0.3 rad/s with the radar rolled 2° on its mount, accelerating by 0.2 m/s² from t = 1.5 s.
    struct Motion;
    impl Motion {
        const YAW_RATE: f64 = 0.3;
        const ROLL: f64 = 0.035;
        fn rot(t: f64) -> Rotation3<f64> {
            Rotation3::from_axis_angle(&Vector3::z_axis(), Self::YAW_RATE * t)
                * Rotation3::from_axis_angle(&Vector3::x_axis(), Self::ROLL)
        }
        fn acc_w(t: f64) -> Vector3<f64> {
            Vector3::new(if t > 1.5 { 0.2 } else { 0.0 }, 0.0, 0.0)
        }
        fn vel_w(t: f64) -> Vector3<f64> {
            Vector3::new(4.2 + 0.2 * (t - 1.5).max(0.0), 0.0, 0.0)
        }
        fn vel_b(t: f64) -> Vector3<f64> {
            Self::rot(t).inverse() * Self::vel_w(t)
        }
        fn samples(rate_hz: f64, t_end: f64) -> Vec<ImuSample> {
            let n = (t_end * rate_hz) as usize;
            (0..=n)
                .map(|i| {
                    let t = i as f64 / rate_hz;
                    let r = Self::rot(t);
                    let f = r.inverse() * (Self::acc_w(t) + Vector3::new(0.0, 0.0, G));
                    let w = Rotation3::from_axis_angle(&Vector3::x_axis(), Self::ROLL).inverse()
                        * Vector3::new(0.0, 0.0, Self::YAW_RATE);
                    ImuSample {
                        t_s: t,
                        accel_m_s2: [f.x, f.y, f.z],
                        gyro_rad_s: [w.x, w.y, w.z],
                    }
                })
                .collect()
        }
    }

    /// A stand-in radar method that reports the body velocity at the frame's middle.
    struct Oracle;
    impl SpeedEstimator for Oracle {
        fn name(&self) -> &'static str {
            "oracle"
        }
        fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
            let v = Motion::vel_b(input.t_s);
            Ok(Estimate {
                speed_m_s: v.norm(),
                sigma_speed_m_s: 1e-3,
                velocity: Some(Velocity {
                    x_m_s: v.x,
                    y_m_s: v.y,
                    z_m_s: Some(v.z),
                    covariance_m2_s2: [[1e-6, 0.0, 0.0], [0.0, 1e-6, 0.0], [0.0, 0.0, 1e-6]],
                    vz_gradient: None,
                }),
                heading_rad: None,
                n_static: 3,
                diagnostics: Diagnostics::default(),
            })
        }
    }

    fn cfg() -> RadarConfig {
        include_str!("../../../../scenes/radar/iwr1843_radartrack.cfg")
            .parse()
            .unwrap()
    }

    /// Run `est` over 30 frames; (frame, speed error) of every estimate.
    fn run(est: &mut ImuIntegration) -> Vec<(u64, f64)> {
        let cfg = cfg();
        let imu = Motion::samples(1000.0, 3.2);
        let mut out = Vec::new();
        for k in 0..30u64 {
            let frame = AdcFrame::zeros(k, FrameShape::from(&cfg));
            let (_, t_end) = frame_active_span_s(&cfg, k);
            let n = imu.partition_point(|s| s.t_s <= t_end);
            let input = FrameInput::new(&frame, &cfg).with_imu(&imu[..n]);
            assert_eq!(input.t_s, frame_mid_time_s(&cfg, k));
            if let Ok(e) = est.estimate(&input) {
                out.push((k, e.speed_m_s - Motion::vel_b(input.t_s).norm()));
            }
        }
        out
    }

    #[test]
    fn a_known_start_on_a_moving_platform_is_tracked_without_rest() {
        let mut est = ImuIntegration::with_known_start(Motion::vel_b(0.0).into());
        let errs = run(&mut est);
        // Frames after the 0.5 s window estimate; the error stays at the integration's own
        // level (mm/s), where an alignment "at rest" would read ≈ 0 against 4.2 m/s.
        assert!(errs.len() >= 24, "{} estimates", errs.len());
        assert!(errs.first().unwrap().0 >= 4, "{errs:?}");
        for (k, e) in &errs {
            assert!(e.abs() < 5e-3, "frame {k}: error {e} m/s");
        }
    }

    #[test]
    fn radar_fixes_align_it_in_motion_and_it_never_uses_them_after() {
        let mut est = ImuIntegration::new(ImuInit::Radar(vec![Box::new(Oracle)]));
        let errs = run(&mut est);
        assert!(errs.len() >= 24, "{} estimates", errs.len());
        for (k, e) in &errs {
            assert!(e.abs() < 5e-3, "frame {k}: error {e} m/s");
        }
        // Aligned at frame 5, whose fix is 0.5 s after frame 0's (up to rounding), then frozen:
        // the 6 fixes of frames 0..=5, not one per frame.
        assert_eq!(errs.first().unwrap().0, 5, "{errs:?}");
        assert_eq!(est.fixes.len(), 6, "{} fixes", est.fixes.len());
    }

    #[test]
    fn no_imu_data_and_frames_in_the_window_are_refused_with_the_reason() {
        let cfg = cfg();
        let frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
        let mut est = ImuIntegration::with_known_start([0.0, 1.0, 0.0]);
        let input = FrameInput::new(&frame, &cfg);
        assert!(matches!(
            est.estimate(&input),
            Err(NoEstimate::NoImuData { .. })
        ));
        let imu = Motion::samples(1000.0, 0.2);
        let input = input.with_imu(&imu);
        assert!(matches!(
            est.estimate(&input),
            Err(NoEstimate::ImuAligning { .. })
        ));
    }
}
