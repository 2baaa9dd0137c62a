//! The estimator seam: [`SpeedEstimator`], its input [`FrameInput`], its output [`Estimate`]
//! with its [`Velocity`] and uncertainty, and the reasons for no estimate, [`NoEstimate`].
//!
//! Architecture invariant: an estimator sees only what a real capture gives — the `AdcFrame`,
//! the `RadarConfig`, the frame's time and (for `imu`) IMU samples. Nothing here reads truth.

use crate::frontend::FrontEndProduct;
use egoradar_radar::{AdcFrame, FrameShape, ImuSample, RadarConfig};
use serde::Serialize;

/// Everything one estimator call may use.
#[derive(Debug, Clone, Copy)]
pub struct FrameInput<'a> {
    /// The frame's I/Q cube.
    pub frame: &'a AdcFrame,
    /// The configuration that produced it.
    pub cfg: &'a RadarConfig,
    /// Time of the frame's middle chirp on the capture clock (s).
    pub t_s: f64,
    /// IMU samples with `t_s` up to the end of this frame's active chirps, oldest first (for
    /// `imu`; may be empty) — what a capture holds once the frame is done.
    pub imu: &'a [ImuSample],
    /// The shared front-end product of this frame (computed once for all methods). When
    /// `None`, a method runs its own front end.
    pub front: Option<&'a FrontEndProduct>,
    /// What is known of the radar velocity's direction, when the platform's travel is known
    /// (e.g. a UGV driving straight, or along its wheel axis either way). One static point
    /// cannot give a heading; with a prior it gives the speed.
    pub prior: Option<MotionPrior>,
}

/// What a user knows of the direction of the radar's velocity (radar frame, rad from boresight
/// toward +x), from the platform, never from truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionPrior {
    /// The velocity points along α (a platform known to move forward along it).
    Heading(f64),
    /// The velocity lies along α or α + π: a non-holonomic platform (wheeled, no side slip)
    /// whose body x axis is at α in the radar frame (the mount's yaw), forward or reversing.
    Axis(f64),
}

impl MotionPrior {
    /// The prior's angle α (rad).
    pub fn angle_rad(&self) -> f64 {
        match *self {
            MotionPrior::Heading(a) | MotionPrior::Axis(a) => a,
        }
    }
}

impl<'a> FrameInput<'a> {
    /// An input with the frame's middle-chirp time, no IMU, no shared front end, no prior.
    pub fn new(frame: &'a AdcFrame, cfg: &'a RadarConfig) -> Self {
        FrameInput {
            frame,
            cfg,
            t_s: frame_mid_time_s(cfg, frame.index),
            imu: &[],
            front: None,
            prior: None,
        }
    }
    /// With a shared front-end product.
    pub fn with_front_end(mut self, front: &'a FrontEndProduct) -> Self {
        self.front = Some(front);
        self
    }
    /// With IMU samples up to this frame.
    pub fn with_imu(mut self, imu: &'a [ImuSample]) -> Self {
        self.imu = imu;
        self
    }
    /// With a known heading (rad).
    pub fn with_heading_prior(self, heading_rad: Option<f64>) -> Self {
        self.with_motion_prior(heading_rad.map(MotionPrior::Heading))
    }
    /// With a motion prior (a heading, or an axis travelled either way), or none.
    pub fn with_motion_prior(mut self, prior: Option<MotionPrior>) -> Self {
        self.prior = prior;
        self
    }
    /// The prior's angle α (rad, from boresight toward +x), heading or axis alike.
    pub fn heading_prior_rad(&self) -> Option<f64> {
        self.prior.map(|p| p.angle_rad())
    }
}

/// Ramp start of the middle chirp of frame `index`, `chirp_ramp_start_s(index, ⌊L/2⌋, 0)` (s).
pub fn frame_mid_time_s(cfg: &RadarConfig, index: u64) -> f64 {
    cfg.chirp_ramp_start_s(index, cfg.num_loops() / 2, 0)
}

/// The segmentation label of one front-end point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PointLabel {
    /// Consistent with the ego-motion model of a static world.
    Static,
    /// Inconsistent with it (a mover, a ghost, an outlier).
    Dynamic,
    /// Not considered (outside the field of view, aliased Doppler, near-perpendicular).
    Excluded,
}

/// A histogram with uniform bins.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Histogram {
    /// Lower edge of the first bin.
    pub start: f64,
    /// Bin width.
    pub bin_width: f64,
    /// Counts (or summed weights) per bin.
    pub counts: Vec<f64>,
}

/// The unwrapped slow-time phase of one range bin (RadarTrack), for visualisation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BinPhase {
    /// Range bin.
    pub range_bin: usize,
    /// Unwrapped phase per loop (rad).
    pub phase_rad: Vec<f32>,
}

/// What an estimator looked at, for plots and debugging.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Diagnostics {
    /// One label per front-end point (same order as `FrontEndProduct::points`).
    pub labels: Vec<PointLabel>,
    /// Range bins whose phases were used (RadarTrack).
    pub selected_bins: Vec<usize>,
    /// Histogram of the per-chirp speed roots (RadarTrack), m/s.
    pub roots_histogram: Option<Histogram>,
    /// Unwrapped phases of the selected bins (RadarTrack).
    pub unwrapped_phases: Vec<BinPhase>,
    /// Kernel bandwidth of the final mode, when a mode was taken (m/s).
    pub mode_bandwidth_m_s: Option<f64>,
    /// χ² of the fit's residuals per degree of freedom against the points' stated σ, when the
    /// method fits a velocity (the factor its covariance was scaled up by when > 1).
    pub chi2_per_dof: Option<f64>,
    /// Every locked phase track and its line-of-sight displacement (`phase-track`).
    pub los_tracks: Vec<LosTrack>,
}

/// One static scatterer's phase track (`phase-track`): radar odometry along its line of sight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LosTrack {
    /// Track id, new at every lock.
    pub id: u64,
    /// Range (m) and azimuth (rad) on this frame.
    pub range_m: f64,
    /// Azimuth (rad).
    pub azimuth_rad: f64,
    /// Frame-centre time it locked at (s, capture clock).
    pub since_s: f64,
    /// Frame-centre time of this frame (s, capture clock): the displacement is over
    /// `[since_s, at_s]`.
    pub at_s: f64,
    /// Frames in its window (≥ 1).
    pub frames: usize,
    /// Radial displacement since it locked, `λ_eff·ΔΦ/(4π)` (m; positive = receding).
    pub displacement_m: f64,
}

/// The velocity of the radar in the radar frame (x right, y boresight, z up), with its
/// covariance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Velocity {
    /// v_x (m/s).
    pub x_m_s: f64,
    /// v_y (m/s).
    pub y_m_s: f64,
    /// v_z (m/s), when the method and the points' geometry observe it; `None` means *not
    /// estimated* (e.g. every point in one plane through the radar), not zero.
    pub z_m_s: Option<f64>,
    /// Covariance of (v_x, v_y, v_z), row-major (m²/s²), from the method's Fisher information
    /// or its residuals (`docs/CRB.md`). When `z_m_s` is `None` the z row and column are zero:
    /// v_z was not estimated and the matrix says nothing about it.
    pub covariance_m2_s2: [[f64; 3]; 3],
    /// `∂v̂/∂v_z` (m/s per m/s, radar frame; z = 0): how far the estimate moves per m/s of a
    /// true v_z that the model did not estimate (it took v_z = 0), when the method computes
    /// it — the least-squares fits of the Doppler methods (`docs/CRB.md` §8). A point at
    /// elevation φ measures `v_r = −û·v` with `û_z = sin φ`, so an unestimated v_z moves the
    /// fit by `−G·û_z·v_z`, `G` the fit's linear map from radial velocities to its unknowns;
    /// points off the azimuth plane make it non-zero, and the covariance does not contain it
    /// (v_z is not a noise). `None` when v_z is estimated or the method does not compute it.
    pub vz_gradient: Option<[f64; 3]>,
}

impl Velocity {
    /// `∂|v̂|/∂v_z` (dimensionless) of the speed an estimate without v_z reports (its planar
    /// speed): `(v̂·∂v̂/∂v_z)/|v̂|` from [`Self::vz_gradient`]; `None` without it or at v̂ = 0.
    pub fn speed_vz_gradient(&self) -> Option<f64> {
        let g = self.vz_gradient?;
        let v = self.vector_m_s();
        let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        (s > 0.0).then(|| (v[0] * g[0] + v[1] * g[1] + v[2] * g[2]) / s)
    }

    /// The vector with an unestimated v_z taken as 0 (for speeds and headings only).
    pub fn vector_m_s(&self) -> [f64; 3] {
        [self.x_m_s, self.y_m_s, self.z_m_s.unwrap_or(0.0)]
    }
    /// `var(|v|) ≈ gᵀΣg + ½·tr(HΣHΣ)`, `g = v/|v|`, `H = (I − ggᵀ)/|v|` (the gradient and
    /// Hessian of |v|: second-order propagation of a Gaussian, whose extra term is the variance
    /// of the quadratic part), as a standard deviation (m/s), at most `√λ_max(Σ)`. The second
    /// term matters only where Σ is large across v: a component estimated near 0 but uncertain
    /// by decimetres per second (an IMU filter's v_z before it is known) adds to the speed's
    /// error what the gradient, 0 along it, does not see. Where σ is comparable with |v| the
    /// expansion overstates (|v| = 0.48 m/s, σ_z = 0.43 m/s: 0.27 against a Monte-Carlo
    /// 0.17 m/s) and grows as σ⁴/|v|² toward v = 0, so it is capped by the Gaussian Poincaré
    /// inequality: |v| is 1-Lipschitz, so `var(|v|) ≤ E|∇|v||²_Σ ≤ λ_max(Σ)`.
    pub fn sigma_speed_m_s(&self) -> f64 {
        let v = self.vector_m_s();
        let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(s > 0.0) {
            // At v = 0 the speed is |N(0, Σ)|: its rms is √tr Σ.
            let tr = (0..3).map(|i| self.covariance_m2_s2[i][i]).sum::<f64>();
            return tr.max(0.0).sqrt();
        }
        let g = [v[0] / s, v[1] / s, v[2] / s];
        let c = &self.covariance_m2_s2;
        let mut var = 0.0;
        for (i, gi) in g.iter().enumerate() {
            for (j, gj) in g.iter().enumerate() {
                var += gi * c[i][j] * gj;
            }
        }
        // HΣ, then ½·tr((HΣ)²).
        let mut hs = [[0.0; 3]; 3];
        for (i, row) in hs.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3)
                    .map(|k| (f64::from(u8::from(i == k)) - g[i] * g[k]) * c[k][j])
                    .sum::<f64>()
                    / s;
            }
        }
        let mut tr2 = 0.0;
        for (i, row) in hs.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                tr2 += x * hs[j][i];
            }
        }
        let cap = nalgebra::Matrix3::from_fn(|i, j| c[i][j])
            .symmetric_eigenvalues()
            .max()
            .max(0.0)
            .sqrt();
        let s2 = (var + 0.5 * tr2).max(0.0).sqrt();
        if s2.is_finite() && s2 <= cap { s2 } else { cap }
    }
}

/// One speed estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Ego speed |v| (m/s), finite and ≥ 0 (3-D when v_z is estimated, else planar).
    pub speed_m_s: f64,
    /// Standard deviation of `speed_m_s` (m/s), finite and ≥ 0: the method's own uncertainty
    /// (Fisher information of its fit, scaled up by its residuals; `docs/CRB.md`).
    pub sigma_speed_m_s: f64,
    /// Velocity of the radar in the radar frame with its covariance, when the method resolves it.
    pub velocity: Option<Velocity>,
    /// Heading α (rad, from boresight toward +x), when known or estimated.
    pub heading_rad: Option<f64>,
    /// Number of static points used.
    pub n_static: usize,
    /// What the method looked at.
    pub diagnostics: Diagnostics,
}

/// The words of [`NoEstimate::IllConditioned`]: what is wrong with the points' geometry. An
/// infinite condition number (or no limit: the solve itself failed) means the directions do not
/// fix the velocity at all; a finite one above the limit, that they fix it too weakly.
fn ill_conditioned(cond: f64, limit: f64) -> String {
    if cond.is_finite() && limit > 0.0 {
        format!(
            "the static points' directions span too narrow a cone to fix the velocity (condition number {cond:.3e} above the limit {limit:.1e}): they lie near one bearing"
        )
    } else {
        "the static points' directions do not fix the velocity: too few distinct directions (e.g. all along one line of sight), so the fit has no unique finite solution".into()
    }
}

impl Estimate {
    /// The velocity model the estimate was made under (for its Cramér–Rao bound): a known
    /// heading when `prior` is given, 3-D when v_z was estimated, else planar.
    pub fn velocity_model(&self, prior_heading_rad: Option<f64>) -> crate::crb::VelocityModel {
        use crate::crb::VelocityModel;
        match (prior_heading_rad, self.velocity.and_then(|v| v.z_m_s)) {
            (Some(a), _) => VelocityModel::KnownHeading(a),
            (None, Some(_)) => VelocityModel::Full,
            (None, None) => VelocityModel::Planar,
        }
    }
}

/// Why an estimator gives no estimate for a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
pub enum NoEstimate {
    /// The front end found no target.
    #[error("no detections")]
    NoDetections,
    /// Fewer usable static points than the method needs.
    #[error("too few static points: found {found}, needed {needed}")]
    TooFewStatic {
        /// Usable candidate points.
        found: usize,
        /// Points the method needs.
        needed: usize,
    },
    /// No subset of points is consistent with one ego-velocity.
    #[error(
        "all {n_points} points look dynamic: largest consistent set {largest}, needed {needed}"
    )]
    AllDynamic {
        /// Candidate points.
        n_points: usize,
        /// Size of the largest consistent set.
        largest: usize,
        /// Consensus size required.
        needed: usize,
    },
    /// Two groups of points are each consistent with one ego velocity, and their supports
    /// over the last frames cannot say which group is the static world (`crate::temporal`,
    /// step 4): disjoint groups with the same support (or, before the confirmation decides
    /// the static set, within one of it), or, before then, overlapping groups with the same
    /// support that predict radial velocities differently beyond the Doppler gate.
    #[error(
        "ambiguous: {groups} groups of points (support {} and {}, {shared} point(s) shared) agree on {:.3} m/s at heading {:.1}° and on {:.3} m/s at heading {:.1}°",
        scores[0],
        scores[1],
        speeds_m_s[0],
        headings_deg[0],
        speeds_m_s[1],
        headings_deg[1]
    )]
    Ambiguous {
        /// Groups that the support cannot tell apart.
        groups: usize,
        /// The best group's and its rival's support (temporal segmentation score).
        scores: [usize; 2],
        /// Points the two groups share.
        shared: usize,
        /// The speeds the two groups imply (m/s; ≥ 0, or signed along a prior's heading).
        speeds_m_s: [f64; 2],
        /// The headings the two groups imply (deg from boresight toward +x, radar frame; a
        /// prior's heading where one is given).
        headings_deg: [f64; 2],
    },
    /// The fitted velocity moves the static points' azimuths unlike the previous frame shows
    /// (a mover in the static set, or a fake exact fit; `crate::tangential`).
    #[error(
        "azimuth drift contradicts the fit: static points' residuals spread {spread_deg:.2}° > {gate_deg:.2}°"
    )]
    TangentialMismatch {
        /// Spread of the azimuth residuals about their mean (deg).
        spread_deg: f64,
        /// The gate (deg).
        gate_deg: f64,
    },
    /// Radial velocities beyond ±v_max fold over (TDM-MIMO hypothesis test or sign check).
    #[error("doppler aliasing suspected on {n_points} points (|v_r| beyond {v_max_m_s:.3} m/s)")]
    AliasingSuspected {
        /// Points whose Doppler looks folded.
        n_points: usize,
        /// The configuration's unambiguous radial velocity λ_eff/(4T) (m/s).
        v_max_m_s: f64,
    },
    /// With a heading prior, the static points say the radar moves the other way by more than
    /// a Doppler bin (typically radial velocities folded beyond ±v_max).
    #[error(
        "speed {speed_m_s:.4} m/s along the heading prior is negative: folded doppler or wrong prior"
    )]
    AgainstHeadingPrior {
        /// Signed speed along the prior (m/s).
        speed_m_s: f64,
    },
    /// The fit's own speed σ is wider than a few Doppler bins `λ_eff/(2·L·T)`, the velocity
    /// resolution of the frame it came from (`methods::MAX_SIGMA_BINS`): its geometry (few
    /// points over a narrow spread) magnifies each point's Doppler error beyond what the
    /// spectrum resolves, and the estimate says nothing a user could act on (measured, ideal
    /// world, default detector: exactly determined pairs of `doppler-argmax` at σ 0.76–0.96
    /// m/s, 1.5 m/s off).
    #[error(
        "the fit's speed σ {sigma_m_s:.4} m/s is wider than its limit of {limit_m_s:.4} m/s (a few Doppler bins): its points' geometry magnifies their Doppler error beyond the frame's velocity resolution"
    )]
    TooUncertain {
        /// The fit's speed σ (m/s).
        sigma_m_s: f64,
        /// The limit (m/s).
        limit_m_s: f64,
    },
    /// The points' directions do not determine the velocity (message: `ill_conditioned`).
    #[error("{}", ill_conditioned(*.cond, *.limit))]
    IllConditioned {
        /// Condition number of the normal matrix.
        cond: f64,
        /// The method's limit.
        limit: f64,
    },
    /// The fit has no redundant point (dof = n − unknowns < 1), or its residuals are larger
    /// than the points' uncertainties allow (χ² test): a mover in the static set, a ghost, or
    /// an exactly determined "fit" that radial velocities cannot check.
    #[error("{}", fit_refusal(*points, *unknowns, *chi2_per_dof, *limit_per_dof))]
    Underdetermined {
        /// Points in the fit.
        points: usize,
        /// Unknowns of the velocity model.
        unknowns: usize,
        /// χ²/dof of the residuals, when there was a redundant point.
        chi2_per_dof: Option<f64>,
        /// The test's limit on χ²/dof.
        limit_per_dof: Option<f64>,
    },
    /// The estimated speed is past the unambiguous velocity λ_eff/(4T): radial velocities fold.
    #[error("speed {speed_m_s:.4} m/s is past v_max = {v_max_m_s:.4} m/s (aliased)")]
    Aliased {
        /// The speed the method found (m/s).
        speed_m_s: f64,
        /// λ_eff/(4T) (m/s).
        v_max_m_s: f64,
    },
    /// No usable range bin survived the selection (RadarTrack).
    #[error("no usable range bins near the static points")]
    NoUsableBins,
    /// `phase-track` has too few static points locked over enough frames.
    #[error(
        "phase lock: {locked} static points tracked over 3 frames or more, {needed} needed ({lost} lost lock on this frame)"
    )]
    PhaseNotLocked {
        /// Tracks with a radial velocity.
        locked: usize,
        /// Tracks the fit needs.
        needed: usize,
        /// Tracks that lost lock on this frame (not found, a gap too long to bridge, a phase
        /// jump).
        lost: usize,
    },
    /// The `imu` method got no IMU sample up to the frame.
    #[error("no imu data up to t = {t_s:.6} s")]
    NoImuData {
        /// The frame's time (s).
        t_s: f64,
    },
    /// The `imu` method is still aligning (initial velocity and gravity direction) and gives
    /// no estimate yet.
    #[error("imu aligning: {fixes} radar fixes over {span_s:.2} s so far")]
    ImuAligning {
        /// Radar velocity fixes collected so far.
        fixes: usize,
        /// Time they span (s), or the time since the first IMU sample for a known start.
        span_s: f64,
    },
    /// The frame does not have the shape its configuration implies.
    #[error("frame shape {got:?} does not match the config's {expected:?}")]
    ShapeMismatch {
        /// From the config.
        expected: FrameShape,
        /// Of the frame.
        got: FrameShape,
    },
    /// The frame holds NaN or infinite samples.
    #[error("{count} non-finite samples in the frame")]
    NonFiniteInput {
        /// How many.
        count: usize,
    },
    /// The configuration cannot be processed (e.g. fewer than 2 loops).
    #[error("unsupported configuration: {0}")]
    Unsupported(String),
}

/// The words of [`NoEstimate::Underdetermined`]: a fit with a redundant point whose residual
/// test failed is over-, not underdetermined, and says so.
fn fit_refusal(points: usize, unknowns: usize, chi2: Option<f64>, limit: Option<f64>) -> String {
    match (chi2, limit) {
        (Some(c), Some(l)) => format!(
            "inconsistent fit: {points} points for {unknowns} unknowns, residual χ²/dof {c:.3} > {l:.3} (the points disagree beyond their noise)"
        ),
        _ => format!(
            "underdetermined fit: {points} points for {unknowns} unknowns (no redundant point)"
        ),
    }
}

/// A speed estimator. Implementations never panic and never return NaN.
pub trait SpeedEstimator: Send {
    /// The registry name (`radartrack`, `doppler-lsq`, …).
    fn name(&self) -> &'static str;
    /// Estimate the ego speed of one frame.
    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate>;
    /// Whether the method uses [`FrameInput`]'s motion prior when one is given (`kellner`,
    /// defined without priors, and `imu`, dead reckoning, ignore it). Its estimates are then made under the
    /// prior's model, and their Cramér–Rao bound is that model's.
    fn uses_motion_prior(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vel(v: [f64; 3], diag: [f64; 3]) -> Velocity {
        Velocity {
            x_m_s: v[0],
            y_m_s: v[1],
            z_m_s: Some(v[2]),
            covariance_m2_s2: [
                [diag[0], 0.0, 0.0],
                [0.0, diag[1], 0.0],
                [0.0, 0.0, diag[2]],
            ],
            vz_gradient: None,
        }
    }

    #[test]
    fn the_speed_sigma_holds_the_variance_across_the_velocity() {
        // Along v only: the gradient term alone, σ.
        let a = vel([0.5, 0.0, 0.0], [1e-6, 0.0, 0.0]);
        assert!((a.sigma_speed_m_s() - 1e-3).abs() < 1e-12);
        // Across v only, σ_z = 0.43 m/s at |v| = 0.48 m/s: the gradient sees nothing, the
        // quadratic part's standard deviation is σ²/(√2·|v|) = 0.272 m/s.
        let b = vel([0.48, 0.0, 0.0], [0.0, 0.0, 0.43 * 0.43]);
        let want = 0.43 * 0.43 / (2f64.sqrt() * 0.48);
        assert!(
            (b.sigma_speed_m_s() - want).abs() < 1e-12,
            "{}",
            b.sigma_speed_m_s()
        );
        // σ far above |v|: capped at √λ_max(Σ) (the expansion would give ≈ 0.1 m/s).
        let d = vel([1e-3, 0.0, 0.0], [1e-4, 1e-4, 1e-4]);
        assert!(
            (d.sigma_speed_m_s() - 1e-2).abs() < 1e-12,
            "{}",
            d.sigma_speed_m_s()
        );
        // Well determined: the second-order term is (σ²/|v|)² against σ², negligible.
        let c = vel([0.0, 0.2, 0.0], [1e-8, 1e-8, 1e-8]);
        let s = c.sigma_speed_m_s();
        assert!((s - 1e-4).abs() < 1e-4 * 1e-6, "{s}");
    }
}
