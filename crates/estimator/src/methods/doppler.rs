//! Doppler baselines on the shared point cloud: `doppler-argmax` (the paper's Doppler-FFT
//! peak, with the correct bin width `λ_eff/(2·L·T)` and the cos correction) and
//! `doppler-interp` (Quinn-2 sub-bin frequency of the beamformed slow-time series, its
//! amplitude envelope divided out first: [`crate::freq::flatten_envelope`]).
//!
//! Both segment the cloud (shared [`crate::segment`]) and fit the velocity to the static
//! points' radial velocities with the shared weighted least squares ([`crate::fit`]: 3-D when
//! the points spread in elevation, dof ≥ 1, residual test, covariance). The paper's baseline
//! averages `s_i = −v_r,i/(cos φ_i·cos(θ_i − α))` instead; that mean has no 3-D form and no
//! covariance, and with equal σ along a known heading the WLS is the same combination up to
//! the weights `cos²(θ_i − α)`.
//!
//! Per-point σ: argmax, the quantisation `bin/√12` (uniform error over a bin) with the noise
//! bound added; Quinn-2, [`QUINN_EFFICIENCY`] × the radial-velocity CRB; both with the angle
//! bounds of [`crate::crb::point_bound`].

use super::FrontEndCache;
use crate::crb::{PointSigma, point_bound};
use crate::estimate::{Estimate, FrameInput, NoEstimate, SpeedEstimator};
use crate::fit::{FitOptions, ResidualPool, choose_model, fit_velocity};
use crate::freq::{dtft, flatten_envelope, quinn2};
use crate::frontend::{FrontEndConfig, FrontEndProduct, Point};
use crate::segment::SegmentParams;

/// How a Doppler baseline measures each point's radial velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum DopplerKind {
    /// Integer bin of the range–Doppler peak.
    Argmax,
    /// Quinn's second estimator on the beamformed series.
    Quinn2,
}

/// `doppler-argmax` / `doppler-interp`.
#[derive(Debug)]
pub(crate) struct DopplerBaseline {
    kind: DopplerKind,
    /// Segmentation parameters.
    pub segment: SegmentParams,
    cache: FrontEndCache,
    pool: ResidualPool,
    segmenter: super::Segmenter,
}

impl DopplerBaseline {
    /// A baseline of this kind with default settings.
    pub(crate) fn new(kind: DopplerKind) -> Self {
        DopplerBaseline {
            kind,
            segment: SegmentParams::default(),
            cache: FrontEndCache::new(FrontEndConfig::default()),
            pool: ResidualPool::default(),
            segmenter: super::Segmenter::default(),
        }
    }
}

/// Quinn-2 radial velocity of a point (m/s): beamform at its angle, combine TDM slots, divide
/// out the series' smooth amplitude envelope (range migration: the point crosses ≈ ½ range bin
/// per frame, and Quinn-2's DFT ratios assume a constant amplitude — before this step its
/// error was a deterministic ±7·10⁻⁵ m/s pattern in the fractional bin, RMSE/CRB 2.07 at 20 dB
/// in `tests/calibration.rs`), take the rectangular DFT bins around the cell's Doppler bin
/// (moved to the local maximum).
pub(crate) fn quinn_radial_velocity(p: &FrontEndProduct, pt: &Point) -> f64 {
    let l_n = p.n_loops();
    let mut samples = Vec::new();
    let (ux, uz) = (
        pt.azimuth_rad.sin() * pt.elevation_rad.cos(),
        pt.elevation_rad.sin(),
    );
    p.beamform_slots(pt.range_bin, ux, uz, &p.layout.all, &mut samples);
    let mut y = p.combine_slots(&samples, pt.doppler_bin as f64 / l_n as f64);
    // Range migration modulates the amplitude; Quinn-2 assumes a constant one.
    flatten_envelope(&mut y);
    let bin = |k: i64| dtft(&y, k as f64 / l_n as f64);
    let mut k = pt.doppler_bin as i64;
    for _ in 0..2 {
        let (a, b, c) = (
            bin(k - 1).norm_sqr(),
            bin(k).norm_sqr(),
            bin(k + 1).norm_sqr(),
        );
        if a > b && a >= c {
            k -= 1;
        } else if c > b && c > a {
            k += 1;
        } else {
            break;
        }
    }
    let delta = quinn2(bin(k - 1), bin(k), bin(k + 1));
    p.timing.velocity_of_cycles((k as f64 + delta) / l_n as f64)
}

/// RMSE of Quinn's second estimator over the CRB of one tone (rectangular window, fractional
/// bin uniform): measured by `freq::tests::quinn2_efficiency` (Monte Carlo, N = 182).
pub(crate) const QUINN_EFFICIENCY: f64 = 1.15;

/// A point's measurement as `doppler-interp` fits it: its bound ([`point_bound`]) with the
/// Quinn-2 radial velocity and [`QUINN_EFFICIENCY`] × the radial-velocity CRB (module docs).
/// `radartrack`'s direction fit (its step 9) uses the same.
pub(crate) fn quinn_point(p: &FrontEndProduct, pt: &Point) -> PointSigma {
    let mut b = point_bound(p, pt);
    b.radial_velocity_m_s = quinn_radial_velocity(p, pt);
    b.sigma_vr_m_s *= QUINN_EFFICIENCY;
    b
}

impl SpeedEstimator for DopplerBaseline {
    fn name(&self) -> &'static str {
        match self.kind {
            DopplerKind::Argmax => "doppler-argmax",
            DopplerKind::Quinn2 => "doppler-interp",
        }
    }

    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
        let kind = self.kind;
        let params = self.segment.clone();
        let p = self.cache.product(input)?;
        let seg = self.segmenter.segment(p, input.t_s, input.prior, &params)?;
        let bin = p.timing.velocity_bin_m_s;
        let pts: Vec<PointSigma> = seg
            .static_idx
            .iter()
            .map(|&i| {
                let pt = &p.points[i];
                match kind {
                    DopplerKind::Argmax => {
                        let mut b = point_bound(p, pt);
                        b.radial_velocity_m_s = pt.doppler_bin as f64 * bin;
                        b.sigma_vr_m_s = (bin * bin / 12.0 + b.sigma_vr_m_s.powi(2)).sqrt();
                        b
                    }
                    DopplerKind::Quinn2 => quinn_point(p, pt),
                }
            })
            .collect();
        let model = choose_model(&pts, input.heading_prior_rad(), MIN_ELEVATION_SPREAD_RAD);
        let opts = FitOptions {
            // Argmax: σ is the exact quantisation variance; residuals would count it twice.
            birge: kind != DopplerKind::Argmax,
            allow_exact: seg.history_redundant,
            ..FitOptions::default()
        };
        let mut fit = fit_velocity(&pts, model, &opts)?;
        if opts.birge {
            self.pool.widen(&mut fit);
        }
        super::estimate_of_fit(
            &fit,
            input.prior,
            &p.timing,
            seg.static_idx.len(),
            seg.labels,
        )
    }
}

/// Elevation spread from which v_z is fitted (rad; 10°, as `doppler-lsq` and `kellner`).
pub(crate) const MIN_ELEVATION_SPREAD_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;
