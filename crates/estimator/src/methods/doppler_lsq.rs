//! `doppler-lsq` (ours): per static point, the ML slow-time frequency after coherent combination of
//! every virtual channel, then a robust weighted least-squares fit of the velocity vector.
//!
//! Per point (start: the front end's angle and A&M frequency):
//! 1. beamform all single-TX virtual channels toward the angle, keeping each TDM slot at its own
//!    chirp times; fit `y(t) = A·e^{j2π(f·t + ½·b·t²)}` by Newton on the periodogram
//!    ([`crate::freq::ml_chirp_fit`]; b absorbs the geometry's slow drift of v_r within a frame);
//! 2. demodulate every channel by the fitted phase and re-estimate the angle (ML, azimuth row +
//!    elevation row); repeat 1–2 twice. The angle then refers to `t̄ = Σ|y_n|t_n/Σ|y_n|` and the
//!    radial velocity is taken at the same instant: `v_r = λ_eff/2·(f + b·t̄)`;
//! 3. weights: the effective variance `s_i² = σ_vr,i² + a_x²σ_ux,i² + a_z²σ_uz,i²`
//!    (`docs/CRB.md` eq. 5) with σ_vr, σ_ux, σ_uz the bounds at the point's noise-floor SNR
//!    ([`crate::crb`]), the direction-cosine σ floored at `angle_sigma_floor_rad` (calibration);
//! 4. velocity: [`crate::fit`] with Huber IRLS (k = 1.345) of `v_r,i = −û_i·v` over the
//!    segmentation's static set; unknowns: speed along a heading prior, else (v_x, v_y), or
//!    (v_x, v_y, v_z) when the points' elevations spread by `min_elevation_spread_rad` (v_z is
//!    reported absent otherwise); dof ≥ 1 and the residual test, covariance from the Fisher
//!    information scaled by the residuals; a speed past v_max is refused.
//! 5. tangential check ([`crate::tangential`]): the fitted velocity must move the static points'
//!    azimuths as the previous frame shows (up to a common turn); a spread of the residuals
//!    above `tangential_gate_rad` refuses the fit (`NoEstimate::TangentialMismatch`). Radial
//!    velocities cannot verify an exactly determined fit; azimuth drift partly can.
//!
//! The name says the observable: each point's slow-time (Doppler) frequency within one frame,
//! refined far below a bin — not its phase tracked from frame to frame. It was called
//! `phase-lsq` until stop 13 (the old name is refused with the new one, `RENAMED_METHODS`).

use super::{FrontEndCache, direction};
use crate::crb::{PointSigma, VelocityModel, point_bound};
use crate::estimate::{Estimate, FrameInput, NoEstimate, SpeedEstimator};
use crate::fit::{FitOptions, ResidualPool, VelocityFit, choose_model, fit_velocity};
use crate::freq::{TimedSample, ml_chirp_fit};
use crate::frontend::{FrontEndConfig, FrontEndProduct, Point, estimate_angle};
use crate::segment::SegmentParams;
use crate::tangential::{PreviousPoints, azimuth_residuals, residual_spread};
use num_complex::Complex64;
use std::f64::consts::PI;

/// doppler-lsq parameters.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DopplerLsqParams {
    /// Segmentation.
    pub segment: SegmentParams,
    /// Huber threshold on normalised residuals.
    pub huber_k: f64,
    /// Floor of the angle standard deviation (rad; default 0.05°: calibration).
    pub angle_sigma_floor_rad: f64,
    /// Largest accepted condition number of the (unweighted) normal matrix.
    pub max_cond: f64,
    /// Elevation spread above which v_z is estimated too (rad; default 10°).
    pub min_elevation_spread_rad: f64,
    /// Largest spread of the static points' azimuth residuals against the previous frame
    /// ([`crate::tangential`]) before the fit is refused (rad; default 0.2° ≈ 3·√2 × the 0.05°
    /// angle-calibration floor); `None` turns the check off.
    pub tangential_gate_rad: Option<f64>,
    /// The check needs the previous call's frame earlier than this one by at most this (s;
    /// default 0.25); otherwise (first frame, a gap, frames out of order) it is skipped.
    pub tangential_max_dt_s: f64,
}

impl Default for DopplerLsqParams {
    fn default() -> Self {
        DopplerLsqParams {
            segment: SegmentParams::default(),
            huber_k: 1.345,
            angle_sigma_floor_rad: 0.05f64.to_radians(),
            max_cond: 1e4,
            min_elevation_spread_rad: 10f64.to_radians(),
            tangential_gate_rad: Some(0.2f64.to_radians()),
            tangential_max_dt_s: 0.25,
        }
    }
}

/// The doppler-lsq estimator.
#[derive(Debug)]
pub(crate) struct DopplerLsq {
    /// Parameters.
    pub params: DopplerLsqParams,
    cache: FrontEndCache,
    prev: Option<PreviousPoints>,
    pool: ResidualPool,
    segmenter: super::Segmenter,
}

impl Default for DopplerLsq {
    fn default() -> Self {
        DopplerLsq {
            params: DopplerLsqParams::default(),
            cache: FrontEndCache::new(FrontEndConfig::default()),
            prev: None,
            pool: ResidualPool::default(),
            segmenter: super::Segmenter::default(),
        }
    }
}

/// One point's refined measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointMeasurement {
    /// Radial velocity at the angle's instant (m/s).
    pub radial_velocity_m_s: f64,
    /// Azimuth (rad).
    pub azimuth_rad: f64,
    /// Elevation (rad).
    pub elevation_rad: f64,
    /// σ of v_r from the CRB at the point's noise-floor SNR (m/s).
    pub sigma_vr_m_s: f64,
    /// σ of the direction cosine u_x (floored).
    pub sigma_ux: f64,
    /// σ of the direction cosine u_z (floored).
    pub sigma_uz: f64,
    /// The slow-time frequency at the frame's centre, `f + b·t̄`'s `f` (Hz).
    pub freq_hz: f64,
    /// Phase of the point at the frame's centre (t = 0 of `Timing::centred_time_s`), beamformed
    /// toward its angle and referred to the centre of the ADC window: `arg y + π·k` with
    /// `y = Σ_v z_v·conj(a_v(u))` and k the range bin. For the periodic Hann range window,
    /// symmetric about sample N/2, a tone at bin k + δ has `arg X[k] = φ(N/2) − π(k + δ) + πδ`,
    /// so `arg X[k] + πk` is the tone's phase at the window's centre whatever δ, and stays
    /// continuous when the point moves to the next bin: `4π·R/λ_eff` up to a constant (rad).
    pub centre_phase_rad: f64,
}

impl PointMeasurement {
    /// As a fit input.
    pub(crate) fn sigma(&self) -> PointSigma {
        PointSigma {
            direction: direction(self.azimuth_rad, self.elevation_rad),
            radial_velocity_m_s: self.radial_velocity_m_s,
            sigma_vr_m_s: self.sigma_vr_m_s,
            sigma_ux: self.sigma_ux,
            sigma_uz: self.sigma_uz,
        }
    }
}

/// Refine one front-end point (steps 1–3 of the module docs).
pub(crate) fn measure_point(
    p: &FrontEndProduct,
    pt: &Point,
    angle_floor_rad: f64,
) -> Option<PointMeasurement> {
    let t_loop = p.timing.loop_period_s;
    let l_n = p.n_loops();
    let lambda = p.timing.wavelength_m;
    let half_bin_hz = 0.5 / (l_n as f64 * t_loop);
    let mut ux = pt.azimuth_rad.sin() * pt.elevation_rad.cos();
    let mut uz = pt.elevation_rad.sin();
    let mut f = 2.0 * pt.radial_velocity_m_s / lambda;
    let mut samples: Vec<TimedSample> = Vec::with_capacity(l_n * p.n_chirps);
    let mut z = vec![Complex64::default(); p.n_virtual()];
    let mut fit = None;
    let mut ang = None;
    for _ in 0..2 {
        p.beamform_slots(pt.range_bin, ux, uz, &p.layout.all, &mut samples);
        let fr = ml_chirp_fit(&samples, f, half_bin_hz, true);
        // e^{−jψ(t)} per slot, shared by the slot's receivers.
        let demod: Vec<Vec<Complex64>> = (0..p.n_chirps)
            .map(|c| {
                (0..l_n)
                    .map(|l| {
                        let t = p.timing.centred_time_s(l, c);
                        let ph = 2.0 * PI * (fr.freq_hz * t + 0.5 * fr.drift_hz_per_s * t * t);
                        Complex64::from_polar(1.0, -ph)
                    })
                    .collect()
            })
            .collect();
        for ch in &p.layout.all {
            let d = &demod[ch.v / p.n_rx];
            let x = p.slow_time(ch.v, pt.range_bin);
            let mut acc = Complex64::default();
            for (xl, dl) in x.iter().zip(d) {
                acc += Complex64::new(xl.re as f64, xl.im as f64) * dl;
            }
            z[ch.v] = acc;
        }
        let a = estimate_angle(&z, &p.layout)?;
        ux = a.u_x;
        uz = a.u_z;
        f = fr.freq_hz;
        fit = Some(fr);
        ang = Some(a);
    }
    let (fr, a) = (fit?, ang?);
    let mut y = Complex64::default();
    for ch in &p.layout.all {
        y += z[ch.v] * p.layout.steering(ch, a.u_x, a.u_z).conj();
    }
    let wsum: f64 = samples.iter().map(|s| s.y.norm()).sum();
    if !(wsum > 0.0) {
        return None;
    }
    let t_bar = samples.iter().map(|s| s.y.norm() * s.t_s).sum::<f64>() / wsum;
    let vr = lambda / 2.0 * (fr.freq_hz + fr.drift_hz_per_s * t_bar);
    // Bounds at the point's noise-floor SNR (crate::crb), angles floored by calibration.
    let b = point_bound(p, pt);
    vr.is_finite().then_some(PointMeasurement {
        radial_velocity_m_s: vr,
        azimuth_rad: a.azimuth_rad,
        elevation_rad: a.elevation_rad,
        sigma_vr_m_s: b.sigma_vr_m_s.max(1e-7),
        sigma_ux: b.sigma_ux.hypot(angle_floor_rad),
        sigma_uz: b.sigma_uz.hypot(angle_floor_rad),
        freq_hz: fr.freq_hz,
        centre_phase_rad: y.arg() + PI * pt.range_bin as f64,
    })
}

/// Huber IRLS of `v_r,i = −û_i·v` with angle-noise weighting (module docs, steps 3–4), through
/// [`crate::fit::fit_velocity`]. An empty or too small set is `NoEstimate::Underdetermined`;
/// an exactly determined one too, unless `allow_exact` (the history is its redundancy).
pub(crate) fn robust_velocity(
    pts: &[PointSigma],
    model: VelocityModel,
    huber_k: f64,
    max_cond: f64,
    allow_exact: bool,
) -> Result<VelocityFit, NoEstimate> {
    fit_velocity(
        pts,
        model,
        &FitOptions {
            huber_k: Some(huber_k),
            max_cond,
            allow_exact,
            ..FitOptions::default()
        },
    )
}

impl SpeedEstimator for DopplerLsq {
    fn name(&self) -> &'static str {
        "doppler-lsq"
    }

    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
        let prm = self.params.clone();
        let p = self.cache.product(input)?;
        // Keep this frame's points for the next one, whatever this frame's outcome.
        let mut keep = PreviousPoints::default();
        keep.set(input.t_s, &p.points);
        let prev = self.prev.replace(keep);
        let seg = self
            .segmenter
            .segment(p, input.t_s, input.prior, &prm.segment)?;
        let ms: Vec<PointMeasurement> = seg
            .static_idx
            .iter()
            .filter_map(|&i| measure_point(p, &p.points[i], prm.angle_sigma_floor_rad))
            .collect();
        let pts: Vec<PointSigma> = ms.iter().map(PointMeasurement::sigma).collect();
        let model = choose_model(
            &pts,
            input.heading_prior_rad(),
            prm.min_elevation_spread_rad,
        );
        let mut fit = robust_velocity(
            &pts,
            model,
            prm.huber_k,
            prm.max_cond,
            seg.history_redundant,
        )?;
        self.pool.widen(&mut fit);
        let v = fit.velocity_m_s;
        if let (Some(gate), Some(pr)) = (prm.tangential_gate_rad, &prev)
            && input.t_s > pr.t_s
            && input.t_s - pr.t_s <= prm.tangential_max_dt_s
        {
            let res = azimuth_residuals(
                &p.points,
                &seg.static_idx,
                input.t_s,
                [v[0], v[1]],
                pr,
                2.0 * p.timing.range_bin_m,
            );
            if let Some(spread) = residual_spread(&res)
                && !(spread <= gate)
            {
                return Err(NoEstimate::TangentialMismatch {
                    spread_deg: spread.to_degrees(),
                    gate_deg: gate.to_degrees(),
                });
            }
        }
        super::estimate_of_fit(&fit, input.prior, &p.timing, ms.len(), seg.labels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robust_velocity_of_nothing_is_a_reason_not_a_panic() {
        for model in [
            VelocityModel::Planar,
            VelocityModel::Full,
            VelocityModel::KnownHeading(0.1),
        ] {
            assert!(matches!(
                robust_velocity(&[], model, 1.345, 1e4, false),
                Err(NoEstimate::Underdetermined { points: 0, .. })
            ));
        }
    }
}
