//! `phase-track`: each static scatterer's carrier phase tracked from frame to frame, its
//! line-of-sight displacement known to micrometres, and the velocity from that displacement
//! over a sliding window — the observable the phase gives that a Doppler fit within one frame
//! does not: coherence across frames, so the velocity over a window of T seconds has the
//! error of two phase readings over T (`λ_eff·√2·σ_φ/(4π·T)`, falling as 1/T), where a mean of
//! per-frame Doppler fits falls only as T^(−1/2) and keeps their bias.
//!
//! Per frame (static points from the temporal segmentation, each refined as in `doppler-lsq`,
//! [`super::doppler_lsq::measure_point`]):
//! 1. **Phase** at the frame's centre, `φ = arg y + π·k` (beamformed, demodulated phasor at
//!    range bin k; `PointMeasurement::centre_phase_rad`), and slow-time frequency `f`, with
//!    `v_r = λ_eff·f/2` and so the radial displacement `d = λ_eff·Φ/(4π)` of the unwrapped
//!    phase Φ (the same sign as `doppler-lsq`'s v_r).
//! 2. **Association** with the tracks of the previous frame: the nearest point within two
//!    range bins of the predicted range `r + v_r·Δt` and 3° of azimuth.
//! 3. **Bridge** the gap Δt between the two frame centres (a whole frame period: the chirps
//!    cover only part of it) by the predicted phase `2π·Δt·(f₀ + f₁)/2`; its σ,
//!    `σ_p = 2π·Δt·√(σ_f₀² + σ_f₁²)/2` (σ_f = 2σ_vr/λ) in quadrature with the trapezoid's
//!    error under a jerk j, `(4π/λ)·j·Δt³/12` (j = 1 m/s³, chosen), must stay below π/8 —
//!    well below π, so that the integer number of cycles is not in doubt — else the track
//!    **loses lock** ("cannot bridge"). The measured phase then fixes the rest:
//!    `Φ₁ = Φ₀ + Δφ_pred + wrap(φ₁ − φ₀ − Δφ_pred)`; a residual beyond `4·√(σ_p² + 2σ_φ²)`
//!    (σ_φ = 1/√(2·SNR) of the beamformed phasor, floored at 0.05 rad) is a phase jump — a
//!    mover crossing the bin, a new scatterer taking it — and the track loses lock too. A
//!    track whose point is not found (occlusion, no detection, no longer static) loses lock.
//!    A point without a track starts one: the method **recovers** as soon as it has tracks of
//!    three frames again. A frame the segmentation refuses (no detection, a zero-filled
//!    frame) leaves the tracks as they are: the next frame bridges the longer gap, or they
//!    lose lock there.
//! 4. **Velocity**: per track, the displacement between the first and last samples of the
//!    last `window_s` (2 s; at least the previous sample after a bridged gap) over their time
//!    apart, at the track's mean direction over the window ([`window_velocity`]); then the
//!    velocity vector by the same robust fit as `doppler-lsq` ([`crate::fit`], dof ≥ 1 unless
//!    the history is the check). The estimand is the mean velocity over the window, not the
//!    frame mean: on a vibrating platform the two differ by the vibration.
//!
//! Each estimate's diagnostics hold every track's line-of-sight displacement since it locked
//! (`Diagnostics::los_tracks`): radar odometry along each line of sight. No track of three
//! frames: [`NoEstimate::PhaseNotLocked`], with how many lost lock on this frame.

use super::FrontEndCache;
use super::Segmenter;
use super::doppler_lsq::{DopplerLsqParams, PointMeasurement, measure_point, robust_velocity};
use crate::crb::PointSigma;
use crate::estimate::{Estimate, FrameInput, LosTrack, NoEstimate, SpeedEstimator};
use crate::fit::choose_model;
use crate::frontend::FrontEndConfig;
use std::collections::VecDeque;
use std::f64::consts::PI;

/// Settings (defaults in the module docs; chosen, not measured).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PhaseTrackParams {
    /// The segmentation, the per-point refinement and the velocity fit: `doppler-lsq`'s.
    pub refine: DopplerLsqParams,
    /// Sliding window of the displacement fit (s).
    pub window_s: f64,
    /// Samples a track needs before it gives a radial velocity.
    pub min_samples: usize,
    /// Largest σ of the bridged phase (rad).
    pub max_bridge_sigma_rad: f64,
    /// Jerk the bridge allows for (m/s³): the trapezoid `Δt·(v₀ + v₁)/2` misses
    /// `Δt³·v''/12` of displacement. Chosen: 1 m/s³ — it charges 0.27 rad to a 0.1 s bridge,
    /// inside π/8 (0.39 rad), and covers a UGV's vibration (±1.2 mm/s at 2.5 Hz is 0.3 m/s³);
    /// a hand-held swing (≈ 14 m/s³) exceeds it, and there slips can pass the gate.
    pub jerk_m_s3: f64,
    /// Phase-jump gate, in σ of the residual.
    pub jump_gate_sigma: f64,
    /// Floor of the per-frame phase σ (rad).
    pub phase_sigma_floor_rad: f64,
    /// Association gates: range (range bins) and azimuth (rad).
    pub assoc_range_bins: f64,
    pub assoc_azimuth_rad: f64,
}

impl Default for PhaseTrackParams {
    fn default() -> Self {
        PhaseTrackParams {
            refine: DopplerLsqParams::default(),
            window_s: 2.0,
            min_samples: 3,
            max_bridge_sigma_rad: PI / 8.0,
            jerk_m_s3: 1.0,
            jump_gate_sigma: 4.0,
            phase_sigma_floor_rad: 0.05,
            assoc_range_bins: 2.0,
            assoc_azimuth_rad: 3f64.to_radians(),
        }
    }
}

/// One sample of a track: frame-centre time, unwrapped phase, direction, and the frame's
/// own (Doppler) radial velocity.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t_s: f64,
    phase_rad: f64,
    direction: [f64; 3],
    doppler_vr_m_s: f64,
}

/// A locked scatterer.
#[derive(Debug, Clone)]
struct Track {
    id: u64,
    samples: VecDeque<Sample>,
    /// The phase when it locked (rad), for the displacement since.
    start_phase_rad: f64,
    start_t_s: f64,
    /// The latest wrapped phase, frequency and its σ, range and angles.
    phase_rad: f64,
    freq_hz: f64,
    sigma_f_hz: f64,
    sigma_phase_rad: f64,
    range_m: f64,
    azimuth_rad: f64,
    radial_velocity_m_s: f64,
    /// Index of this frame's measurement (None until it is updated).
    current: Option<usize>,
}

/// The phase-tracking method.
#[derive(Debug)]
pub(crate) struct PhaseTrack {
    params: PhaseTrackParams,
    cache: FrontEndCache,
    segmenter: Segmenter,
    tracks: Vec<Track>,
    last_t_s: f64,
    next_id: u64,
}

impl Default for PhaseTrack {
    fn default() -> Self {
        PhaseTrack {
            params: PhaseTrackParams::default(),
            cache: FrontEndCache::new(FrontEndConfig::default()),
            segmenter: Segmenter::default(),
            tracks: Vec::new(),
            last_t_s: f64::NEG_INFINITY,
            next_id: 0,
        }
    }
}

/// `x` wrapped to (−π, π].
fn wrap(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(2.0 * PI) - PI;
    if y == -PI { PI } else { y }
}

/// The mean radial velocity over a track's window and its σ: the displacement between the
/// window's first and last samples over their time apart, `λ_eff·(Φ₁ − Φ₀)/(4π·T)`, σ
/// `λ_eff·√2·σ_φ/(4π·T)` (falls as 1/T; the unwrapped phase carries no error from one sample
/// to the next but its own), and the mean direction of the samples (the line of sight turns
/// as the platform passes the point: `Δd = −∫û·v dt = −ū·v·T` for a constant v). The σ is
/// that of the window's mean; as an estimate of this frame's mean it adds how far the frame
/// means stray from the window's: the mean square of the samples' own Doppler v_r about it
/// (vibration, acceleration, and their Doppler noise: an upper bound).
fn window_velocity(
    samples: &[Sample],
    lambda_m: f64,
    sigma_phase_rad: f64,
) -> Option<(f64, f64, [f64; 3])> {
    let (a, b) = (samples.first()?, samples.last()?);
    let t = b.t_s - a.t_s;
    if !(t > 0.0) {
        return None;
    }
    let k = lambda_m / (4.0 * PI);
    let v = k * (b.phase_rad - a.phase_rad) / t;
    let stray = samples
        .iter()
        .map(|s| (s.doppler_vr_m_s - v).powi(2))
        .sum::<f64>()
        / samples.len() as f64;
    let sigma = (k * std::f64::consts::SQRT_2 * sigma_phase_rad / t).hypot(stray.sqrt());
    let mut u = [0.0; 3];
    for s in samples {
        for (ui, si) in u.iter_mut().zip(s.direction) {
            *ui += si;
        }
    }
    let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    (n > 0.0 && v.is_finite()).then(|| (v, sigma, [u[0] / n, u[1] / n, u[2] / n]))
}

impl SpeedEstimator for PhaseTrack {
    fn name(&self) -> &'static str {
        "phase-track"
    }

    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
        let prm = self.params.clone();
        if input.t_s <= self.last_t_s {
            // Time went back: another capture.
            self.tracks.clear();
        }
        let p = self.cache.product(input)?;
        let timing = p.timing.clone();
        let lambda = timing.wavelength_m;
        let seg = self
            .segmenter
            .segment(p, input.t_s, input.prior, &prm.refine.segment)?;
        let ms: Vec<(PointMeasurement, f64, f64)> = seg
            .static_idx
            .iter()
            .filter_map(|&i| {
                let pt = &p.points[i];
                measure_point(p, pt, prm.refine.angle_sigma_floor_rad).map(|m| {
                    // Phase σ of the beamformed phasor: 1/√(2·SNR) at the point's integrated SNR.
                    let snr = 10f64.powf(pt.snr_db / 10.0);
                    let sp = (1.0 / (2.0 * snr).sqrt()).max(prm.phase_sigma_floor_rad);
                    (m, pt.range_m, sp)
                })
            })
            .collect();
        // The frame-centre time on the capture clock: t = 0 of `centred_time_s`.
        let t_c = input.t_s - timing.centred_time_s(timing.n_loops / 2, 0);
        let mut taken = vec![false; ms.len()];
        let mut lost = 0usize;
        let mut kept = Vec::with_capacity(self.tracks.len());
        for mut tr in std::mem::take(&mut self.tracks) {
            tr.current = None;
            let dt = t_c - tr.samples.back().map_or(f64::NEG_INFINITY, |s| s.t_s);
            let r_pred = tr.range_m + tr.radial_velocity_m_s * dt;
            let best = ms
                .iter()
                .enumerate()
                .filter(|(j, (m, r, _))| {
                    !taken[*j]
                        && (r - r_pred).abs() <= prm.assoc_range_bins * timing.range_bin_m
                        && wrap(m.azimuth_rad - tr.azimuth_rad).abs() <= prm.assoc_azimuth_rad
                })
                .min_by(|a, b| (a.1.1 - r_pred).abs().total_cmp(&(b.1.1 - r_pred).abs()));
            let Some((j, (m, r, sp))) = best else {
                lost += 1;
                continue;
            };
            let sigma_f = 2.0 * m.sigma_vr_m_s / lambda;
            let sigma_bridge = (2.0 * PI * dt * (tr.sigma_f_hz.powi(2) + sigma_f.powi(2)).sqrt()
                / 2.0)
                .hypot(4.0 * PI / lambda * prm.jerk_m_s3 * dt.powi(3) / 12.0);
            let pred = 2.0 * PI * dt * (tr.freq_hz + m.freq_hz) / 2.0;
            let resid = wrap(m.centre_phase_rad - tr.phase_rad - pred);
            let gate = prm.jump_gate_sigma
                * (sigma_bridge.powi(2) + tr.sigma_phase_rad.powi(2) + sp.powi(2)).sqrt();
            if !(dt > 0.0 && sigma_bridge <= prm.max_bridge_sigma_rad && resid.abs() <= gate) {
                // Lost lock: the point starts a new track below.
                lost += 1;
                continue;
            }
            taken[j] = true;
            tr.current = Some(j);
            let last = tr.samples.back().map_or(0.0, |s| s.phase_rad);
            tr.samples.push_back(Sample {
                t_s: t_c,
                phase_rad: last + pred + resid,
                direction: super::direction(m.azimuth_rad, m.elevation_rad),
                doppler_vr_m_s: m.radial_velocity_m_s,
            });
            // The window's samples, and at least the previous one (after a bridged gap the
            // velocity is the mean over the gap).
            while tr.samples.len() > 2
                && tr
                    .samples
                    .front()
                    .is_some_and(|s| s.t_s < t_c - prm.window_s - 1e-9)
            {
                tr.samples.pop_front();
            }
            tr.phase_rad = m.centre_phase_rad;
            tr.freq_hz = m.freq_hz;
            tr.sigma_f_hz = sigma_f;
            tr.sigma_phase_rad = *sp;
            tr.range_m = *r;
            tr.azimuth_rad = m.azimuth_rad;
            tr.radial_velocity_m_s = m.radial_velocity_m_s;
            kept.push(tr);
        }
        for (j, (m, r, sp)) in ms.iter().enumerate() {
            if taken[j] {
                continue;
            }
            kept.push(Track {
                id: self.next_id,
                samples: VecDeque::from([Sample {
                    t_s: t_c,
                    phase_rad: 0.0,
                    direction: super::direction(m.azimuth_rad, m.elevation_rad),
                    doppler_vr_m_s: m.radial_velocity_m_s,
                }]),
                start_phase_rad: 0.0,
                start_t_s: t_c,
                phase_rad: m.centre_phase_rad,
                freq_hz: m.freq_hz,
                sigma_f_hz: 2.0 * m.sigma_vr_m_s / lambda,
                sigma_phase_rad: *sp,
                range_m: *r,
                azimuth_rad: m.azimuth_rad,
                radial_velocity_m_s: m.radial_velocity_m_s,
                current: Some(j),
            });
            self.next_id += 1;
        }
        self.tracks = kept;
        self.last_t_s = input.t_s;

        // Radial velocities of the tracks of ≥ min_samples, at their current directions.
        let mut pts = Vec::new();
        let mut los = Vec::new();
        for tr in &self.tracks {
            let total = tr.samples.back().map_or(0.0, |s| s.phase_rad) - tr.start_phase_rad;
            los.push(LosTrack {
                id: tr.id,
                range_m: tr.range_m,
                azimuth_rad: tr.azimuth_rad,
                since_s: tr.start_t_s,
                at_s: t_c,
                frames: tr.samples.len(),
                displacement_m: lambda * total / (4.0 * PI),
            });
            if tr.samples.len() < prm.min_samples {
                continue;
            }
            let Some((m, _, _)) = tr.current.and_then(|j| ms.get(j)) else {
                continue;
            };
            let s: Vec<Sample> = tr.samples.iter().copied().collect();
            if let Some((vr, svr, u)) = window_velocity(&s, lambda, tr.sigma_phase_rad) {
                pts.push(PointSigma {
                    direction: u,
                    radial_velocity_m_s: vr,
                    sigma_vr_m_s: svr.max(1e-9),
                    ..m.sigma()
                });
            }
        }
        let model = choose_model(
            &pts,
            input.heading_prior_rad(),
            prm.refine.min_elevation_spread_rad,
        );
        let needed = model.unknowns() + usize::from(!seg.history_redundant);
        if pts.len() < needed {
            return Err(NoEstimate::PhaseNotLocked {
                locked: pts.len(),
                needed,
                lost,
            });
        }
        let fit = robust_velocity(
            &pts,
            model,
            prm.refine.huber_k,
            prm.refine.max_cond,
            seg.history_redundant,
        )?;
        let mut e = super::estimate_of_fit(&fit, input.prior, &timing, pts.len(), seg.labels)?;
        e.diagnostics.los_tracks = los;
        Ok(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_velocity_is_the_displacement_over_the_time_and_the_mean_direction() {
        let lambda = 4e-3;
        let to_phase = |d: f64| d * 4.0 * PI / lambda;
        // d = 0.01·t + 0.1·t² over 2 s: the mean velocity is 0.01 + 0.1·2 = 0.21 m/s, whatever
        // the samples between.
        let s: Vec<Sample> = (0..=20)
            .map(|i| {
                let t = i as f64 * 0.1;
                let az = 0.1 * t;
                Sample {
                    t_s: t,
                    phase_rad: to_phase(0.01 * t + 0.1 * t * t),
                    direction: [az.sin(), az.cos(), 0.0],
                    doppler_vr_m_s: 0.01 + 0.2 * t,
                }
            })
            .collect();
        let (v, sigma, u) = window_velocity(&s, lambda, 0.05).unwrap();
        assert!((v - 0.21).abs() < 1e-12, "{v}");
        // The frame means (0.01 + 0.2·t) stray from the window's 0.21 by their rms,
        // 0.2·√(Σ(t − 1)²/21) over t = 0, 0.1 … 2.
        let stray = 0.2
            * ((0..=20)
                .map(|i| (i as f64 * 0.1 - 1.0).powi(2))
                .sum::<f64>()
                / 21.0)
                .sqrt();
        let phase = lambda * 2f64.sqrt() * 0.05 / (4.0 * PI * 2.0);
        assert!((sigma - phase.hypot(stray)).abs() < 1e-12, "{sigma}");
        let az_mean = u[0].atan2(u[1]);
        assert!((az_mean - 0.1).abs() < 1e-3, "{az_mean}");
        assert!(window_velocity(&s[..1], lambda, 0.05).is_none());
    }

    #[test]
    fn wrap_is_into_minus_pi_pi() {
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
    }
}
