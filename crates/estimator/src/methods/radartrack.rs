//! `radartrack`: the RadarTrack pipeline with its published errors corrected (docs/PHYSICS.md §5).
//!
//! 1–2. Segmentation and heading: [`crate::segment`] (mode of v̂ within k·σ, pair formula → tan α).
//! 3. Range bins within ±`bin_window` of static points whose range-profile SNR is above the
//!    `snr_percentile`-th percentile, kept only if one phasor dominates their Doppler spectrum
//!    (strongest peak over the next one outside ±2 bins ≥ `dominance_ratio_db`) and — with
//!    the temporal segmentation — that phasor's Doppler is a static point's at its angle
//!    (within the segmentation's 3σ gate; a mover passing within the bin window otherwise
//!    lends its phase to the ego speed).
//! 4. Phase of each bin: the 8-channel azimuth row beamformed toward the bin's angle, TX3's slot
//!    brought to TX1's time with the bin's Doppler; unwrapped **two-sided** (each step wrapped
//!    into (−π, π]) across same-TX chirps; Θ_l by central differences over the loop period T.
//! 5–6. Per loop, the corrected quartic in v (see [`crate::quartic`]) with t from the bin's
//!    reference instant, keeping the real root nearest `v0 = −r0·cΘ/K` — **signed**: the sign
//!    of the motion comes from the heading of the segmentation's mode, and a noisy sample that
//!    says v < 0 is kept (dropping it truncates the noise and biases the mode up near 0).
//!    The reference instant and angle are made consistent: channels are demodulated by the
//!    measured phase history, so the angle refers to `t_ref = Σ|y_l|·t_l/Σ|y_l|` (the
//!    amplitude-weighted time of the bin), and t is counted from there. r0 is the static point's
//!    interpolated range when the bin is its mainlobe, the bin centre otherwise.
//! 7. Aggregation: a true mode (Gaussian KDE, bandwidth by Silverman's rule on the samples,
//!    floored at `min_bandwidth_m_s`) over points × chirps.
//! 8. Uncertainty ([`mode_sigma`]; docs/CRB.md §5, eqs. 7–9): the mode solves `Σ ψ(s_i − m) = 0`,
//!    `ψ(r) = r·e^{−r²/2h²}` (mean shift), so to first order `var(m) = Var(Σψ)/E[Σψ']²`
//!    (M-estimator sandwich). Rate samples of one bin two loops apart share one phase (central
//!    differences), and the bins of one static point share its noise (the range window
//!    correlates adjacent bins), so `Var(Σψ) = Σ_p Σ_l (Ψ_p,l² + 2Ψ_p,l·Ψ_p,l+2)`,
//!    `Ψ_p,l = Σ_{bins of p} ψ_l` (exact up to lag 2; nothing is shared further apart). The slope
//!    is the *expected* one, `E[ψ'(s_i − m)] = (1 + σ_i²/h²)^{−3/2}` for `s_i ~ N(m, σ_i²)`,
//!    σ_i from the bin's MAD and the loop's observed amplitude (phase variance σ²/(2|y_l|²)):
//!    at Silverman's bandwidth `n·(h/σ)⁵ ≈ 0.6` whatever n, so the observed `Σψ'` is as noisy
//!    as it is large, and the mode sits where it is high (≈ 1.5× its expectation, measured) —
//!    with it the sandwich was 30–40 % low. Each point's angle error moves all its samples
//!    alike: `δs = s·(ĥ·δû)/(ĥ·û)`, added per point at the direction-cosine bounds. When the
//!    points' own modes disagree beyond their noise (χ² test, [`consistency_scale`], eq. 10),
//!    the variance takes the Birge ratio. σ is never
//!    below the speed's CRB. The heading's own error enters through step 9 (on a clean scene
//!    it hardly matters: with the true heading as a prior the RMSE and the coverage did not
//!    change, clean 10 dB: 16.9 vs 17.1 mm/s, 85.5 % both, before this σ; among few static
//!    points on a hand-held stick it is 5–28°).
//! 9. Direction and vertical velocity from the Doppler (not in the paper, whose platform is
//!    planar and whose heading is the segmentation's): the LS fit of `v_r,i = −û_i·v` over the
//!    static points with their interpolated Doppler — the fit `doppler-interp` makes, its residual
//!    test included ([`crate::fit::fit_velocity`], `docs/CRB.md` §4–§6) — 3-D where their
//!    elevations spread ≥ 10° ([`crate::fit::choose_model`]), planar otherwise, gives the heading
//!    α = atan2(v_x, v_y) and, where observed, v_z. Each bin's range rate is cleared of the
//!    vertical motion's share before the quartic (`ṙ_h = c·Θ + u_z·v_z`, first order over the
//!    frame's milliseconds, `u_z = sin φ` of the bin), and step 3's static-Doppler test expects
//!    it. The estimate is `v = (s sin α, s cos α, v_z)`, s the mode; its covariance is
//!    `A·Σ_src·Aᵀ` over the independent sources (the phase noise of s, σ_h; the fit's heading
//!    and v_z, `J·Σ_fit·Jᵀ`), `A` their first-order map onto v through the mode's mean
//!    sensitivities `∂s/∂v_z = −u_z/cos v` and `∂s/∂α = −s·tan(θ − α)` ([`compose_velocity`]).
//!    The 3-D fit is taken only where it holds v_z within `MAX_SIGMA_BINS` Doppler bins, else
//!    the planar one. Where the weighted fit fails its residual test, the segmentation's own
//!    refit (unweighted planar LS, Birge-scaled sandwich covariance, no test) gives the heading
//!    and its error. Under a heading prior (the prior's heading is exact) and with
//!    `--paper-segmentation` (the paper's pipeline), the segmentation's heading is kept, its
//!    error is not propagated, and the estimate is planar; a planar estimate reports its
//!    `∂v/∂v_z` (what a true v_z, taken as 0, does to it). Measured, embedded suite (lab world),
//!    `radartrack`: UAV 37.7 → 29.0 mm/s, hand-held 41.2 → 40.9, implausible rows 15 → 1, 2σ
//!    coverage UAV 40 → 61 %, hand-held 8 → 68 %; the same fit without its residual test gave
//!    lower MAE but 5.8 → 9.3 mm/s among the movers of `stress_movers_outnumber` (headings
//!    9–18° off from a fit the test refuses), so the test stays (docs/PHYSICS.md §5).

use super::{FrontEndCache, direction, heading_unit};
use crate::crb::direction_cosine_crb;
use crate::estimate::{
    BinPhase, Diagnostics, Estimate, FrameInput, NoEstimate, SpeedEstimator, Velocity,
};
use crate::fit::{ResidualPool, check_aliasing};
use crate::frontend::{FrontEndConfig, FrontEndProduct, estimate_angle};
use crate::quartic::speed_from_sample;
use crate::segment::SegmentParams;
use crate::stats::{histogram, kde_mode, percentile, silverman_bandwidth};
use num_complex::Complex64;
use std::f64::consts::PI;

/// RadarTrack parameters (paper defaults where the paper gives them).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RadarTrackParams {
    /// Segmentation (k = 1).
    pub segment: SegmentParams,
    /// Bins on each side of a static point searched for phases (paper: 3).
    pub bin_window: usize,
    /// Range-profile SNR percentile a bin must exceed (paper: 95).
    pub snr_percentile: f64,
    /// One-phasor dominance: strongest Doppler peak over the next (dB). The paper states the
    /// test but no number; 12 dB keeps the phase error from a second tone below 0.25 rad.
    pub dominance_ratio_db: f64,
    /// Lower bound of the KDE bandwidth (m/s).
    pub min_bandwidth_m_s: f64,
    /// Segment each frame alone, as the paper does (`--paper-segmentation`), instead of the
    /// temporal segmentation ([`crate::temporal`]).
    pub paper_segmentation: bool,
}

impl Default for RadarTrackParams {
    fn default() -> Self {
        RadarTrackParams {
            segment: SegmentParams::default(),
            bin_window: 3,
            snr_percentile: 95.0,
            dominance_ratio_db: 12.0,
            min_bandwidth_m_s: 1e-4,
            paper_segmentation: false,
        }
    }
}

/// The RadarTrack estimator.
#[derive(Debug)]
pub(crate) struct RadarTrack {
    /// Parameters.
    pub params: RadarTrackParams,
    cache: FrontEndCache,
    pool: ResidualPool,
    /// The residual pool of the Doppler direction fit ([`doppler_direction`]).
    vz_pool: ResidualPool,
    segmenter: super::Segmenter,
}

impl Default for RadarTrack {
    fn default() -> Self {
        RadarTrack::new(RadarTrackParams::default())
    }
}

impl RadarTrack {
    /// RadarTrack with `params`; the segmentation is the paper's single-frame one when
    /// `params.paper_segmentation`, else the temporal one.
    pub(crate) fn new(params: RadarTrackParams) -> Self {
        let segmenter = if params.paper_segmentation {
            super::Segmenter::SingleFrame
        } else {
            super::Segmenter::default()
        };
        RadarTrack {
            params,
            cache: FrontEndCache::new(FrontEndConfig::default()),
            pool: ResidualPool::default(),
            vz_pool: ResidualPool::default(),
            segmenter,
        }
    }
}

/// Unwrap phases two-sided: `Φ_l = Φ_{l−1} + wrap(arg y_l − arg y_{l−1})`, wrap into (−π, π].
pub(crate) fn unwrap_two_sided(y: &[Complex64], out: &mut Vec<f64>) {
    out.clear();
    let mut prev = 0.0;
    for (i, z) in y.iter().enumerate() {
        let a = z.arg();
        if i == 0 {
            out.push(a);
        } else {
            let mut d = a - prev;
            d -= 2.0 * PI * ((d + PI) / (2.0 * PI)).floor();
            if d <= -PI {
                d += 2.0 * PI;
            }
            let last = *out.last().expect("non-empty");
            out.push(last + d);
        }
        prev = a;
    }
}

/// Whether one phasor dominates the Doppler spectrum of bin `k`: returns the dominant signed
/// Doppler bin if the strongest peak exceeds the next peak (outside ±2 bins) by `ratio_db`.
pub(crate) fn dominant_doppler(p: &FrontEndProduct, k: usize, ratio_db: f64) -> Option<i32> {
    let l_n = p.n_loops();
    let row = &p.rd_power[k * l_n..(k + 1) * l_n];
    let (d0, &p0) = row.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    if !(p0 > 0.0) {
        return None;
    }
    let mut second = 0.0f32;
    for d in 0..l_n {
        let dist = (d as i64 - d0 as i64)
            .rem_euclid(l_n as i64)
            .min((d0 as i64 - d as i64).rem_euclid(l_n as i64));
        if dist > 2 {
            let prev = row[(d + l_n - 1) % l_n];
            let next = row[(d + 1) % l_n];
            if row[d] >= prev && row[d] >= next {
                second = second.max(row[d]);
            }
        }
    }
    let ratio = 10f64.powf(ratio_db / 10.0) as f32;
    (p0 >= ratio * second).then(|| p.signed_doppler(d0))
}

impl SpeedEstimator for RadarTrack {
    fn name(&self) -> &'static str {
        "radartrack"
    }

    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
        let prm = self.params.clone();
        let p = self.cache.product(input)?;
        let seg = self
            .segmenter
            .segment(p, input.t_s, input.prior, &prm.segment)?;
        // Step 9: the direction (and v_z, where observed) from the static points' Doppler.
        let dd = if prm.paper_segmentation {
            None
        } else {
            doppler_direction(p, &seg, input, &mut self.vz_pool)
        };
        let alpha = dd.as_ref().map_or(seg.heading_rad, heading_of);
        let vz_m_s = dd.as_ref().and_then(|d| d.z_m_s).unwrap_or(0.0);
        let (k_lo, k_hi) = p.bin_range;
        // 3. Candidate bins.
        let snrs: Vec<f64> = (k_lo..k_hi).map(|k| p.profile_snr(k)).collect();
        let thresh = percentile(&snrs, prm.snr_percentile).unwrap_or(0.0);
        let mut bins: Vec<(usize, usize)> = Vec::new(); // (bin, static point index)
        for &i in &seg.static_idx {
            let kp = p.points[i].range_bin;
            let lo = kp.saturating_sub(prm.bin_window).max(k_lo);
            let hi = (kp + prm.bin_window).min(k_hi.saturating_sub(1));
            for k in lo..=hi {
                if p.profile_snr(k) >= thresh && !bins.iter().any(|b| b.0 == k) {
                    bins.push((k, i));
                }
            }
        }
        bins.sort();
        let c_phase = p.timing.wavelength_m / (4.0 * PI);
        let t_loop = p.timing.loop_period_s;
        let l_n = p.n_loops();
        let mut samples: Vec<f64> = Vec::new();
        // (static point, loop) of every sample, and per bin (point, first sample, angle term).
        let mut tags: Vec<(usize, usize)> = Vec::new();
        let mut scales: Vec<f64> = Vec::new();
        let mut bin_terms: Vec<(usize, usize, usize, f64)> = Vec::new();
        let mut diag = Diagnostics {
            labels: seg.labels.clone(),
            ..Default::default()
        };
        let mut ts = Vec::new();
        let mut phase = Vec::new();
        // Per sample: ∂s/∂v_z and tan(θ − α) (∂s/∂α = −s·tan(θ − α)), step 9.
        let mut vz_sens: Vec<f64> = Vec::new();
        let mut tan_off: Vec<f64> = Vec::new();
        let mut z = vec![Complex64::default(); p.n_virtual()];
        for &(k, pi) in &bins {
            let Some(ds) = dominant_doppler(p, k, prm.dominance_ratio_db) else {
                continue;
            };
            let Some(r) = p.refine_cell(k, ds, true) else {
                continue;
            };
            if r.fold != 0 {
                continue;
            }
            // With the temporal segmentation, a bin near a static point whose dominant
            // phasor is not static (a mover that came within the bin window in range) is left
            // out: its Doppler must be the static points' at its angle, within the
            // segmentation's 3σ gate. The paper's pipeline has no such test.
            if !prm.paper_segmentation {
                let (el, az) = (r.angle.elevation_rad, r.angle.azimuth_rad);
                let v = dd
                    .as_ref()
                    .map_or(seg.velocity_xy_m_s, |d| [d.x_m_s, d.y_m_s]);
                let expected = -el.cos() * (az.sin() * v[0] + az.cos() * v[1]) - el.sin() * vz_m_s;
                let measured = p.timing.velocity_of_cycles(r.f_cycles);
                if !((measured - expected).abs() <= 3.0 * seg.sigma_m_s) {
                    continue;
                }
            }
            let f_ref = r.f_cycles;
            // 4. Beamformed same-TX series of the azimuth row, unwrapped two-sided.
            p.beamform_slots(k, r.angle.u_x, r.angle.u_z, &p.layout.azimuth, &mut ts);
            let y = p.combine_slots(&ts, f_ref);
            unwrap_two_sided(&y, &mut phase);
            let rate: Vec<f64> = (0..l_n)
                .map(|l| {
                    let (a, b) = (l.saturating_sub(1), (l + 1).min(l_n - 1));
                    (phase[b] - phase[a]) / ((b - a) as f64 * t_loop)
                })
                .collect();
            // Reference angle and instant, consistent with the phase history.
            // e^{−jΦ(t_c,l)} per slot (shared by its receivers), Φ extended by Θ·Δt_c.
            let demod: Vec<Vec<Complex64>> = (0..p.n_chirps)
                .map(|c| {
                    let dt = p.timing.chirp_offset_s[c];
                    (0..l_n)
                        .map(|l| Complex64::from_polar(1.0, -(phase[l] + rate[l] * dt)))
                        .collect()
                })
                .collect();
            for ch in &p.layout.all {
                let d = &demod[ch.v / p.n_rx];
                let x = p.slow_time(ch.v, k);
                let mut acc = Complex64::default();
                for (xl, dl) in x.iter().zip(d) {
                    acc += Complex64::new(xl.re as f64, xl.im as f64) * dl;
                }
                z[ch.v] = acc;
            }
            let Some(ang) = estimate_angle(&z, &p.layout) else {
                continue;
            };
            let wsum: f64 = y.iter().map(|v| v.norm()).sum();
            if !(wsum > 0.0) {
                continue;
            }
            let t_ref = (0..l_n)
                .map(|l| y[l].norm() * p.timing.centred_time_s(l, 0))
                .sum::<f64>()
                / wsum;
            let pt = &p.points[pi];
            let r0 = if k.abs_diff(pt.range_bin) <= 1 && (ds - pt.doppler_bin).abs() <= 1 {
                pt.range_m
            } else {
                k as f64 * p.timing.range_bin_m
            };
            let cosv = ang.elevation_rad.cos() * (ang.azimuth_rad - alpha).cos();
            if cosv.abs() < prm.segment.min_cos {
                continue;
            }
            let kk = r0 * cosv;
            // The bin's range rate less the vertical motion's share `−u_z·v_z` (step 9).
            let vz_rate = ang.elevation_rad.sin() * vz_m_s;
            // 5–6. One root per loop, with its relative noise scale (step 8): given the
            // observed y_l, the phase of loop l has variance σ²/(2|y_l|²) (observed
            // information), so the rate from loops a, b has a standard deviation
            // ∝ √(1/|y_a|² + 1/|y_b|²)/(b − a).
            let before = samples.len();
            for (l, &rate_l) in rate.iter().enumerate().take(l_n) {
                let t = p.timing.centred_time_s(l, 0) - t_ref;
                if let Some(v) = speed_from_sample(t, kk, r0, c_phase * rate_l + vz_rate) {
                    let (a, b) = (l.saturating_sub(1), (l + 1).min(l_n - 1));
                    let w = (1.0 / y[a].norm_sqr() + 1.0 / y[b].norm_sqr()).sqrt() / (b - a) as f64;
                    samples.push(v);
                    tags.push((pi, l));
                    scales.push(w);
                }
            }
            if samples.len() > before {
                // Angle term per unit speed: |ĥ·δû|/|ĥ·û| at the direction-cosine bounds.
                let u = direction(ang.azimuth_rad, ang.elevation_rad);
                let (sux, suz) = direction_cosine_crb(r.chirp_snr, l_n, &p.layout);
                let uy = u[1].abs().max(1e-3).copysign(u[1]);
                let (sa, ca) = alpha.sin_cos();
                let gx = sa - ca * u[0] / uy;
                let gz = -ca * u[2] / uy;
                let ang_term =
                    ((gx * sux).powi(2) + if gz == 0.0 { 0.0 } else { (gz * suz).powi(2) }).sqrt()
                        / cosv.abs();
                bin_terms.push((pi, before, samples.len(), ang_term));
                // ∂s/∂v_z of this bin's samples: `s ≈ −ṙ/cos v`, `ṙ ∋ −u_z·v_z`.
                let dsdvz = -ang.elevation_rad.sin() / cosv;
                vz_sens.extend(std::iter::repeat_n(dsdvz, samples.len() - before));
                let t_off = (ang.azimuth_rad - alpha).tan();
                tan_off.extend(std::iter::repeat_n(t_off, samples.len() - before));
                diag.selected_bins.push(k);
                diag.unwrapped_phases.push(BinPhase {
                    range_bin: k,
                    phase_rad: phase.iter().map(|&x| x as f32).collect(),
                });
            }
        }
        if samples.is_empty() {
            return Err(NoEstimate::NoUsableBins);
        }
        // 7. True mode.
        let h = silverman_bandwidth(&samples, prm.min_bandwidth_m_s);
        let mode = kde_mode(&samples, None, h).ok_or(NoEstimate::NoUsableBins)?;
        let lo = percentile(&samples, 1.0).unwrap_or(mode) - 4.0 * h;
        let hi = percentile(&samples, 99.0).unwrap_or(mode) + 4.0 * h;
        diag.roots_histogram = Some(histogram(&samples, lo, hi, 64));
        diag.mode_bandwidth_m_s = Some(h);
        let alpha0 = alpha;
        let (speed_h, alpha) = super::resolve_signed(mode, alpha0, input.prior, &p.timing)?;
        check_aliasing(speed_h, p.timing.max_velocity_m_s)?;
        // 8. Uncertainty, never below the CRB of the speed along the heading.
        let crb = {
            let pts: Vec<_> = seg
                .static_idx
                .iter()
                .map(|&i| crate::crb::point_bound(p, &p.points[i]))
                .collect();
            let hu = heading_unit(alpha);
            let v = [speed_h * hu[0], speed_h * hu[1], 0.0];
            crate::crb::speed_crb_m_s(&pts, v, crate::crb::VelocityModel::KnownHeading(alpha))
                .unwrap_or(0.0)
        };
        let sigma_h = mode_sigma(
            &samples,
            &tags,
            &scales,
            &bin_terms,
            mode,
            h,
            &mut self.pool,
        )
        .max(crb);
        // An exactly determined static set (confirmed by the history) has no redundancy to
        // show model error: charge the fit's allowance σ_sys, as `fit_velocity` does.
        let sigma_h = if seg.history_redundant {
            sigma_h.hypot(crate::fit::FitOptions::default().systematic_m_s)
        } else {
            sigma_h
        };
        // Step 9: a shift common to the samples moves the mode by their mean sensitivity.
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len().max(1) as f64;
        let g_z = mean(&vz_sens);
        let g_a = -mode * mean(&tan_off);
        let vel = compose_velocity(mode, alpha0, sigma_h, g_z, g_a, dd.as_ref());
        let speed = vel.vector_m_s().iter().map(|x| x * x).sum::<f64>().sqrt();
        check_aliasing(speed, p.timing.max_velocity_m_s)?;
        let sigma = vel.sigma_speed_m_s().max(crb);
        super::check_precision(sigma, &p.timing)?;
        Ok(Estimate {
            speed_m_s: speed,
            sigma_speed_m_s: sigma,
            velocity: Some(vel),
            heading_rad: Some(alpha),
            n_static: seg.static_idx.len(),
            diagnostics: diag,
        })
    }
}

/// Heading `atan2(v_x, v_y)` of a velocity (rad, from boresight toward +x).
fn heading_of(v: &Velocity) -> f64 {
    v.x_m_s.atan2(v.y_m_s)
}

/// `∂α/∂v` (1/(m/s)) of [`heading_of`]: `(v_y, −v_x, 0)/(v_x² + v_y²)`.
fn heading_jacobian(v: &Velocity) -> [f64; 3] {
    let (x, y) = (v.x_m_s, v.y_m_s);
    let r2 = x * x + y * y;
    if r2 > 0.0 {
        [y / r2, -x / r2, 0.0]
    } else {
        [0.0; 3]
    }
}

/// The static points' Doppler velocity fit of the frame (step 9; [`crate::fit::fit_velocity`]
/// over their interpolated Doppler, as `doppler-interp` makes it, pooled over frames): the
/// weighted fit (3-D where it holds v_z within
/// `MAX_SIGMA_BINS` bins, else planar), else, where its residual test refuses it, the
/// segmentation's unweighted refit. `None` under a heading prior (the heading is then the
/// prior's, exactly) or when even the refit fails (radartrack then keeps the segmentation's
/// heading, whose error it does not propagate, and is planar).
fn doppler_direction(
    p: &FrontEndProduct,
    seg: &crate::segment::Segmentation,
    input: &FrameInput<'_>,
    pool: &mut ResidualPool,
) -> Option<Velocity> {
    use super::doppler::{MIN_ELEVATION_SPREAD_RAD, quinn_point};
    let pts: Vec<crate::crb::PointSigma> = seg
        .static_idx
        .iter()
        .map(|&i| quinn_point(p, &p.points[i]))
        .collect();
    let model = crate::fit::choose_model(&pts, input.heading_prior_rad(), MIN_ELEVATION_SPREAD_RAD);
    if matches!(model, crate::crb::VelocityModel::KnownHeading(_)) {
        return None;
    }
    let opts = crate::fit::FitOptions {
        allow_exact: seg.history_redundant,
        ..crate::fit::FitOptions::default()
    };
    // v_z is observed where the 3-D fit holds it within the precision limit every estimate
    // must meet (`MAX_SIGMA_BINS` Doppler bins, `check_precision`): an elevation spread just
    // past 10° can leave it at ±0.6 m/s, which would refuse the whole estimate; the planar
    // fit is taken then, and the estimate reports its v_z gradient instead.
    let limit = super::MAX_SIGMA_BINS * p.timing.velocity_bin_m_s;
    let full = matches!(model, crate::crb::VelocityModel::Full)
        .then(|| crate::fit::fit_velocity(&pts, model, &opts).ok())
        .flatten()
        .filter(|f| f.velocity().covariance_m2_s2[2][2].sqrt() <= limit);
    let planar = || crate::fit::fit_velocity(&pts, crate::crb::VelocityModel::Planar, &opts);
    let mut fit = match full.map_or_else(planar, Ok) {
        Ok(f) => f,
        Err(_) => {
            // Refused: the segmentation's own estimate — unweighted planar LS of the points'
            // radial velocities over the static set, the refit of `temporal.rs` — with its
            // sandwich covariance scaled by the Birge ratio and no residual test: its heading
            // is the one the phase then uses, and the residuals that failed the test widen
            // its σ instead of leaving the heading's error out.
            let own: Vec<crate::crb::PointSigma> = seg
                .static_idx
                .iter()
                .map(|&i| crate::crb::point_bound(p, &p.points[i]))
                .collect();
            let opts = crate::fit::FitOptions {
                weighted: false,
                false_alarm: 0.0,
                allow_exact: seg.history_redundant,
                ..crate::fit::FitOptions::default()
            };
            crate::fit::fit_velocity(&own, crate::crb::VelocityModel::Planar, &opts).ok()?
        }
    };
    pool.widen(&mut fit);
    let vel = fit.velocity();
    (vel.vector_m_s().iter().all(|x| x.is_finite())
        && vel.covariance_m2_s2.iter().flatten().all(|x| x.is_finite())
        && heading_of(&vel).is_finite())
    .then_some(vel)
}

/// The velocity `v = (s·sin α, s·cos α, v_z)` of the phase speed `s` (the samples' mode along
/// `alpha_rad`, signed) with its covariance (step 9): `Σ_v = A·Σ_src·Aᵀ` over the independent
/// sources — the phase noise of s (σ_h), and the Doppler fit's heading and v_z
/// (`J·Σ_fit·Jᵀ`, J their Jacobian) — with `A` the first-order map of each onto v; `g_z`, `g_a`
/// are the mode's `∂s/∂v_z` and `∂s/∂α`. Without `dd` (a heading prior,
/// `--paper-segmentation`, or no fit at all) only
/// σ_h enters. A planar result reports `∂v/∂v_z`, through s and through the fit's heading.
fn compose_velocity(
    s: f64,
    alpha_rad: f64,
    sigma_h: f64,
    g_z: f64,
    g_a: f64,
    dd: Option<&Velocity>,
) -> Velocity {
    let (sa, ca) = alpha_rad.sin_cos();
    // Columns: phase noise, heading, v_z.
    let a = [
        [sa, sa * g_a + s * ca, sa * g_z],
        [ca, ca * g_a - s * sa, ca * g_z],
        [0.0, 0.0, 1.0],
    ];
    let mut src = [[0.0; 3]; 3];
    src[0][0] = sigma_h * sigma_h;
    let vz_observed = dd.is_some_and(|d| d.z_m_s.is_some());
    if let Some(d) = dd {
        let ja = heading_jacobian(d);
        let jz = [0.0, 0.0, 1.0];
        let c = &d.covariance_m2_s2;
        let quad = |x: &[f64; 3], y: &[f64; 3]| -> f64 {
            (0..3)
                .map(|i| (0..3).map(|j| x[i] * c[i][j] * y[j]).sum::<f64>())
                .sum()
        };
        src[1][1] = quad(&ja, &ja);
        if vz_observed {
            src[1][2] = quad(&ja, &jz);
            src[2][1] = src[1][2];
            src[2][2] = quad(&jz, &jz);
        }
    }
    let mut cov = [[0.0; 3]; 3];
    for (i, row) in cov.iter_mut().enumerate() {
        for (j, c) in row.iter_mut().enumerate() {
            *c = (0..3)
                .map(|k| (0..3).map(|l| a[i][k] * src[k][l] * a[j][l]).sum::<f64>())
                .sum();
        }
    }
    let vz_gradient = (!vz_observed)
        .then(|| {
            let da = dd
                .and_then(|d| d.vz_gradient.map(|g| (heading_jacobian(d), g)))
                .map_or(0.0, |(j, g)| j[0] * g[0] + j[1] * g[1] + j[2] * g[2]);
            [a[0][1] * da + a[0][2], a[1][1] * da + a[1][2], 0.0]
        })
        .filter(|g| g.iter().all(|x| x.is_finite()));
    Velocity {
        x_m_s: s * sa,
        y_m_s: s * ca,
        z_m_s: dd.and_then(|d| d.z_m_s),
        covariance_m2_s2: cov,
        vz_gradient,
    }
}

/// σ of the KDE mode `mode` (bandwidth `h`) of `samples` (module docs, step 8; docs/CRB.md §5,
/// eqs. 7–9): `tags[i]` is the (static point, loop) of sample i, `scales[i]` its relative noise
/// scale (any unit, compared within a bin only); `bins` lists (point, first, end, angle term
/// per unit speed) of each bin's sample range; `pool` the last frames' consistency statistics
/// (`docs/CRB.md` eq. 11). Returns m/s.
pub(crate) fn mode_sigma(
    samples: &[f64],
    tags: &[(usize, usize)],
    scales: &[f64],
    bins: &[(usize, usize, usize, f64)],
    mode: f64,
    h: f64,
    pool: &mut ResidualPool,
) -> f64 {
    if samples.is_empty() || !(h > 0.0) {
        return 0.0;
    }
    let psi = |r: f64| r * (-0.5 * (r / h).powi(2)).exp();
    // Expected slope of Σψ per sample, E[ψ'(s_i − m)] = (1 + σ_i²/h²)^(−3/2) for s_i ~
    // N(m, σ_i²) (eq. 8), σ_i = σ_b·scales[i] with σ_b the MAD scale of the bin's standardised
    // residuals (s_i − m)/scales[i]. Not the observed Σψ'(s_i − m): at Silverman's bandwidth
    // its noise is as large as its mean, and the mode sits where it is high (eq. 9).
    let mut e = vec![0.0; samples.len()];
    for &(_, a, b, _) in bins {
        let ok = |i: &usize| scales[*i].is_finite() && scales[*i] > 0.0;
        let z: Vec<f64> = (a..b)
            .filter(ok)
            .map(|i| (samples[i] - mode) / scales[i])
            .collect();
        let Some(sb) = crate::stats::mad_sigma(&z, 0.0) else {
            continue;
        };
        for i in (a..b).filter(ok) {
            e[i] = (1.0 + (sb * scales[i] / h).powi(2)).powf(-1.5);
        }
    }
    let d: f64 = e.iter().sum();
    if !(d > 0.0) {
        return 0.0;
    }
    // Ψ per (point, loop).
    let mut big: std::collections::BTreeMap<(usize, usize), f64> = Default::default();
    for (s, &t) in samples.iter().zip(tags) {
        *big.entry(t).or_default() += psi(s - mode);
    }
    let mut num = 0.0;
    for (&(pt, l), &x) in &big {
        num += x * x;
        if let Some(&y) = big.get(&(pt, l + 2)) {
            num += 2.0 * x * y;
        }
    }
    // Angle terms: the bins of one point move together, weighted by their share of Σψ'.
    let mut per_point: std::collections::BTreeMap<usize, f64> = Default::default();
    for &(pt, a, b, term) in bins {
        let db: f64 = e[a..b].iter().sum();
        *per_point.entry(pt).or_default() += db * mode.abs() * term;
    }
    let ang: f64 = per_point.values().map(|x| x * x).sum();
    let var = (num.max(0.0) + ang) / (d * d);
    // The frame's own gated scale, or the last frames' pooled one where larger (eq. 11).
    let (own, stat) = consistency_scale(samples, tags, &e, &per_point, h);
    let pooled = stat.map_or(1.0, |(t, dof)| pool.pooled_ratio(t, dof as f64));
    let var = var * own.max(pooled);
    if var.is_finite() { var.sqrt() } else { 0.0 }
}

/// False-alarm rate of the points' consistency test in [`consistency_scale`]: the noise model
/// is rejected for 1 % of frames where it holds.
const CONSISTENCY_FALSE_ALARM: f64 = 0.01;

/// The factor on the mode's variance from the static points' agreement (docs/CRB.md §5,
/// eq. 10): each point's own KDE mode `m_p` with its own sandwich variance
/// `v_p = (Σ_l (Ψ_p,l² + 2Ψ_p,l·Ψ_p,l+2) + a_p²)/E_p²` (the terms of [`mode_sigma`] restricted
/// to the point, at `m_p`; `E_p` its expected slope, `a_p` its angle term), and
/// `T = Σ_p (m_p − m̄)²/v_p` about their inverse-variance mean m̄. Where the noise model holds,
/// `T ~ χ²(P − 1)`; when `T` exceeds its `1 − CONSISTENCY_FALSE_ALARM` quantile the points
/// disagree beyond their noise (a model error the sandwich cannot see: vibration, motion
/// within the frame, multipath), and the variance is scaled by the Birge ratio `T/(P − 1)`;
/// else 1; also returns `(T, P − 1)` for the pooled test (eq. 11). Gated rather than always
/// applied because with a handful of points the ratio has few degrees of freedom and, applied
/// always, would widen a σ that is right (measured: 2σ coverage 98.5–99.5 % on the clean
/// calibration scene).
fn consistency_scale(
    samples: &[f64],
    tags: &[(usize, usize)],
    expected_slope: &[f64],
    angle_terms: &std::collections::BTreeMap<usize, f64>,
    h: f64,
) -> (f64, Option<(f64, usize)>) {
    let psi = |r: f64| r * (-0.5 * (r / h).powi(2)).exp();
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (i, &(pt, _)) in tags.iter().enumerate() {
        groups.entry(pt).or_default().push(i);
    }
    let mut modes = Vec::new();
    for (pt, idx) in &groups {
        let g: Vec<f64> = idx.iter().map(|&i| samples[i]).collect();
        let Some(mp) = crate::stats::kde_mode(&g, None, h) else {
            continue;
        };
        let dp: f64 = idx.iter().map(|&i| expected_slope[i]).sum();
        let mut big: std::collections::BTreeMap<usize, f64> = Default::default();
        for &i in idx {
            *big.entry(tags[i].1).or_default() += psi(samples[i] - mp);
        }
        let mut num = 0.0;
        for (&l, &x) in &big {
            num += x * x + big.get(&(l + 2)).map_or(0.0, |&y| 2.0 * x * y);
        }
        let a = angle_terms.get(pt).copied().unwrap_or(0.0);
        let vp = (num.max(0.0) + a * a) / (dp * dp);
        if vp.is_finite() && vp > 0.0 {
            modes.push((mp, vp));
        }
    }
    if modes.len() < 2 {
        return (1.0, None);
    }
    let w: f64 = modes.iter().map(|&(_, v)| 1.0 / v).sum();
    let mean = modes.iter().map(|&(m, v)| m / v).sum::<f64>() / w;
    let t: f64 = modes.iter().map(|&(m, v)| (m - mean).powi(2) / v).sum();
    let dof = modes.len() - 1;
    let own = if t > crate::fit::chi2_quantile(dof, CONSISTENCY_FALSE_ALARM) {
        t / dof as f64
    } else {
        1.0
    };
    (own, Some((t, dof)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The velocity of (phase-noise error `e_h`, fitted Doppler velocity `w`) as step 9 makes
    /// it: α from w, v_z from w, s moved by its sensitivities from where they were evaluated.
    fn model(s0: f64, w0: [f64; 3], g_z: f64, g_a: f64, e_h: f64, w: [f64; 3]) -> [f64; 3] {
        let (a0, a) = (w0[0].atan2(w0[1]), w[0].atan2(w[1]));
        let s = s0 + e_h + g_a * (a - a0) + g_z * (w[2] - w0[2]);
        [s * a.sin(), s * a.cos(), w[2]]
    }

    #[test]
    fn the_composed_covariance_is_the_first_order_propagation_of_its_sources() {
        let (s0, w0, g_z, g_a, sigma_h) = (0.7, [0.14, 0.68, 0.05], -0.15, -0.21, 1.3e-3);
        let c = [[4e-6, 1e-6, -5e-7], [1e-6, 2e-6, 3e-7], [-5e-7, 3e-7, 9e-6]];
        let dd = Velocity {
            x_m_s: w0[0],
            y_m_s: w0[1],
            z_m_s: Some(w0[2]),
            covariance_m2_s2: c,
            vz_gradient: None,
        };
        let v = compose_velocity(s0, heading_of(&dd), sigma_h, g_z, g_a, Some(&dd));
        assert_eq!(v.z_m_s, Some(w0[2]));
        // Numerical Jacobian over (e_h, w_x, w_y, w_z) and Σ_src = diag(σ_h², C).
        let h = 1e-7;
        let mut jac = [[0.0; 4]; 3];
        for k in 0..4 {
            let (mut e, mut w) = (0.0, w0);
            if k == 0 {
                e = h;
            } else {
                w[k - 1] += h;
            }
            let (mut em, mut wm) = (0.0, w0);
            if k == 0 {
                em = -h;
            } else {
                wm[k - 1] -= h;
            }
            let (p, m) = (
                model(s0, w0, g_z, g_a, e, w),
                model(s0, w0, g_z, g_a, em, wm),
            );
            for i in 0..3 {
                jac[i][k] = (p[i] - m[i]) / (2.0 * h);
            }
        }
        let src = |k: usize, l: usize| -> f64 {
            match (k, l) {
                (0, 0) => sigma_h * sigma_h,
                (0, _) | (_, 0) => 0.0,
                _ => c[k - 1][l - 1],
            }
        };
        for i in 0..3 {
            for j in 0..3 {
                let want: f64 = (0..4)
                    .map(|k| {
                        (0..4)
                            .map(|l| jac[i][k] * src(k, l) * jac[j][l])
                            .sum::<f64>()
                    })
                    .sum();
                let got = v.covariance_m2_s2[i][j];
                assert!(
                    (got - want).abs() <= 1e-5 * want.abs().max(1e-12),
                    "Σ[{i}][{j}] {got:e} vs {want:e}"
                );
            }
        }
        assert!(v.vz_gradient.is_none());
    }

    #[test]
    fn a_planar_result_reports_the_leak_of_a_true_vz_through_its_speed_and_its_heading() {
        let (s0, w0, g_z, g_a) = (0.5, [0.1, 0.49, 0.0], -0.12, 0.08);
        // The planar fit's own ∂w/∂v_z (its heading moves with a true v_z).
        let gw = [0.04, -0.02, 0.0];
        let dd = Velocity {
            x_m_s: w0[0],
            y_m_s: w0[1],
            z_m_s: None,
            covariance_m2_s2: [[1e-6, 0.0, 0.0], [0.0, 1e-6, 0.0], [0.0; 3]],
            vz_gradient: Some(gw),
        };
        let v = compose_velocity(s0, heading_of(&dd), 1e-3, g_z, g_a, Some(&dd));
        assert_eq!(v.z_m_s, None);
        assert_eq!(v.covariance_m2_s2[2], [0.0; 3]);
        let g = v.vz_gradient.expect("a planar result's gradient");
        // A true v_z moves the fit by gw·v_z and the phase speed by g_z·v_z (through its range
        // rate, with the heading the fit gives).
        let at = |vz: f64| {
            let w = [w0[0] + gw[0] * vz, w0[1] + gw[1] * vz, 0.0];
            let (a0, a) = (w0[0].atan2(w0[1]), w[0].atan2(w[1]));
            let s = s0 + g_z * vz + g_a * (a - a0);
            [s * a.sin(), s * a.cos()]
        };
        let h = 1e-6;
        let (p, m) = (at(h), at(-h));
        for i in 0..2 {
            let want = (p[i] - m[i]) / (2.0 * h);
            assert!((g[i] - want).abs() < 1e-7, "∂v_{i}/∂v_z {} vs {want}", g[i]);
        }
    }
}
