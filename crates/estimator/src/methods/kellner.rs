//! `kellner`: REVE-faithful RANSAC least squares (Kellner et al. 2013; Doer & Trommer's REVE),
//! seeded.
//!
//! Defaults (the open-source REVE package; docs/PHYSICS.md §6): ≥ 3 points with SNR > 5 dB, |azimuth| and |elevation| < 60°, range
//! 0.25–100 m; zero-velocity gate: if the `(1 − outlier_fraction)` quantile of |v_r| is below
//! 0.05 m/s, the velocity is 0 (its covariance the mean-square error about the fit's v̂,
//! `Σ + v̂v̂ᵀ`) and the inliers are the points under the gate; otherwise RANSAC
//! with 3-point samples, inlier band 0.15 m/s and `⌊ln(1 − 0.9999)/ln(1 − 0.6³)⌋ = 37`
//! iterations, then least squares on the best inlier set, rejected if `cond(HᵀH) ≥ 1e3`.
//! REVE's covariance `eᵀe/(n − p)·(HᵀH)⁻¹` rests on n − p residuals (one, for 3 points in 2-D),
//! so here it is the LS sandwich with each point's noise-floor bound, Birge-scaled by the
//! residuals (χ² over its expectation `tr(S⁻¹MSMᵀ)` for unweighted LS, `docs/CRB.md` eq. 6); the fit needs dof ≥ 1 and passes the residual test, and a speed past v_max is
//! refused ([`crate::fit`]).
//!
//! Differences from REVE, stated: the RNG is seeded (Xoshiro256++ from the estimator's seed,
//! mixed with the frame index, so results do not depend on processing order); points the front
//! end flags as TDM-folded are not used; the model is 2-D (v_x, v_y) when the points'
//! elevations spread less than 10° (REVE's 3-D fit is singular on a planar cloud), else 3-D.

use super::{FrontEndCache, direction};
use crate::crb::{PointSigma, VelocityModel, point_bound};
use crate::estimate::{Diagnostics, Estimate, FrameInput, NoEstimate, PointLabel, SpeedEstimator};
use crate::fit::{FitOptions, ResidualPool, check_aliasing, fit_velocity};
use crate::frontend::FrontEndConfig;
use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// REVE's parameters.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct KellnerParams {
    /// Fewest valid points.
    pub min_points: usize,
    /// SNR gate (dB, detection SNR).
    pub min_snr_db: f64,
    /// |azimuth| limit (rad).
    pub max_azimuth_rad: f64,
    /// |elevation| limit (rad).
    pub max_elevation_rad: f64,
    /// Range gate (m).
    pub min_range_m: f64,
    /// Range gate (m).
    pub max_range_m: f64,
    /// Zero-velocity gate (m/s).
    pub zero_velocity_m_s: f64,
    /// Allowed outlier fraction for the zero-velocity quantile.
    pub outlier_fraction: f64,
    /// RANSAC inlier band (m/s).
    pub inlier_band_m_s: f64,
    /// RANSAC success probability.
    pub success_probability: f64,
    /// Assumed outlier ratio for the iteration count.
    pub outlier_ratio: f64,
    /// Points per RANSAC sample.
    pub sample_size: usize,
    /// Largest accepted `cond(HᵀH)`.
    pub max_cond: f64,
    /// Elevation spread below which the fit is 2-D (rad).
    pub planar_elevation_spread_rad: f64,
}

impl Default for KellnerParams {
    fn default() -> Self {
        KellnerParams {
            min_points: 3,
            min_snr_db: 5.0,
            max_azimuth_rad: 60f64.to_radians(),
            max_elevation_rad: 60f64.to_radians(),
            min_range_m: 0.25,
            max_range_m: 100.0,
            zero_velocity_m_s: 0.05,
            outlier_fraction: 0.25,
            inlier_band_m_s: 0.15,
            success_probability: 0.9999,
            outlier_ratio: 0.4,
            sample_size: 3,
            max_cond: 1e3,
            planar_elevation_spread_rad: 10f64.to_radians(),
        }
    }
}

impl KellnerParams {
    /// RANSAC iterations `⌊ln(1 − p)/ln(1 − (1 − ε)^s)⌋` (37 with the defaults).
    pub(crate) fn iterations(&self) -> usize {
        let good = (1.0 - self.outlier_ratio).powi(self.sample_size as i32);
        ((1.0 - self.success_probability).ln() / (1.0 - good).ln())
            .floor()
            .max(1.0) as usize
    }
}

/// The Kellner/REVE estimator.
#[derive(Debug)]
pub(crate) struct Kellner {
    /// Parameters.
    pub params: KellnerParams,
    seed: u64,
    cache: FrontEndCache,
    pool: ResidualPool,
}

impl Kellner {
    /// With REVE's defaults and a seed.
    pub(crate) fn new(seed: u64) -> Self {
        Kellner {
            params: KellnerParams::default(),
            seed,
            cache: FrontEndCache::new(FrontEndConfig::default()),
            pool: ResidualPool::default(),
        }
    }
}

/// SplitMix64 finaliser, to mix the frame index into the seed.
pub(crate) fn mix_seed(seed: u64, frame: u64) -> u64 {
    let mut z = seed ^ frame.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Least squares of `y = Hθ` on rows `idx` (a RANSAC hypothesis).
fn lsq(rows: &[Vec<f64>], y: &[f64], idx: &[usize]) -> Option<DVector<f64>> {
    let np = rows.first()?.len();
    let h = DMatrix::from_fn(idx.len(), np, |i, j| rows[idx[i]][j]);
    let yy = DVector::from_iterator(idx.len(), idx.iter().map(|&i| y[i]));
    let inv = (h.transpose() * &h).try_inverse()?;
    Some(&inv * h.transpose() * yy)
}

impl SpeedEstimator for Kellner {
    fn name(&self) -> &'static str {
        "kellner"
    }

    /// REVE has no priors: `kellner` ignores a heading or axis prior.
    fn uses_motion_prior(&self) -> bool {
        false
    }

    fn estimate(&mut self, input: &FrameInput<'_>) -> Result<Estimate, NoEstimate> {
        let prm = self.params.clone();
        let seed = self.seed;
        let p = self.cache.product(input)?;
        if p.points.is_empty() {
            return Err(NoEstimate::NoDetections);
        }
        let mut labels = vec![PointLabel::Excluded; p.points.len()];
        let gate = |q: &crate::Point| {
            q.snr_db > prm.min_snr_db
                && q.azimuth_rad.abs() < prm.max_azimuth_rad
                && q.elevation_rad.abs() < prm.max_elevation_rad
                && (prm.min_range_m..=prm.max_range_m).contains(&q.range_m)
        };
        let folded = p
            .points
            .iter()
            .filter(|q| gate(q) && q.doppler_fold != 0)
            .count();
        let valid: Vec<usize> = (0..p.points.len())
            .filter(|&i| gate(&p.points[i]) && p.points[i].doppler_fold == 0)
            .collect();
        if valid.len() < prm.min_points {
            return Err(if folded > 0 {
                NoEstimate::AliasingSuspected {
                    n_points: folded,
                    v_max_m_s: p.timing.max_velocity_m_s,
                }
            } else {
                NoEstimate::TooFewStatic {
                    found: valid.len(),
                    needed: prm.min_points,
                }
            });
        }
        let el: Vec<f64> = valid.iter().map(|&i| p.points[i].elevation_rad).collect();
        let spread = el.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - el.iter().cloned().fold(f64::INFINITY, f64::min);
        let model = if spread < prm.planar_elevation_spread_rad {
            VelocityModel::Planar
        } else {
            VelocityModel::Full
        };
        let rows: Vec<Vec<f64>> = valid
            .iter()
            .map(|&i| {
                model.row(direction(
                    p.points[i].azimuth_rad,
                    p.points[i].elevation_rad,
                ))
            })
            .collect();
        let y: Vec<f64> = valid
            .iter()
            .map(|&i| p.points[i].radial_velocity_m_s)
            .collect();
        let n = valid.len();
        // Zero-velocity gate on the (1 − outlier fraction) quantile of |v_r|.
        let mut absv: Vec<f64> = y.iter().map(|v| v.abs()).collect();
        let q = ((n as f64 * (1.0 - prm.outlier_fraction)) as usize).min(n - 1);
        absv.select_nth_unstable_by(q, f64::total_cmp);
        let zero = absv[q] < prm.zero_velocity_m_s;
        let inliers: Vec<usize> = if zero {
            (0..n)
                .filter(|&i| y[i].abs() < prm.zero_velocity_m_s)
                .collect()
        } else {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(mix_seed(seed, input.frame.index));
            let mut best: Vec<usize> = Vec::new();
            for _ in 0..prm.iterations() {
                let mut s: Vec<usize> = Vec::with_capacity(prm.sample_size);
                while s.len() < prm.sample_size.min(n) {
                    let k = rng.random_range(0..n);
                    if !s.contains(&k) {
                        s.push(k);
                    }
                }
                let Some(th) = lsq(&rows, &y, &s) else {
                    continue;
                };
                let inl: Vec<usize> = (0..n)
                    .filter(|&i| {
                        let pred: f64 = rows[i].iter().zip(th.iter()).map(|(a, b)| a * b).sum();
                        (y[i] - pred).abs() < prm.inlier_band_m_s
                    })
                    .collect();
                if inl.len() > best.len() {
                    best = inl;
                }
            }
            if best.len() < prm.min_points {
                return Err(NoEstimate::AllDynamic {
                    n_points: n,
                    largest: best.len(),
                    needed: prm.min_points,
                });
            }
            best
        };
        // Least squares on the inlier set (unweighted, as REVE), its covariance the sandwich
        // with each point's noise-floor bound, dof ≥ 1 and the residual test (crate::fit).
        let pts: Vec<PointSigma> = inliers
            .iter()
            .map(|&i| point_bound(p, &p.points[valid[i]]))
            .collect();
        let mut fit = fit_velocity(
            &pts,
            model,
            &FitOptions {
                weighted: false,
                max_cond: prm.max_cond,
                ..FitOptions::default()
            },
        )?;
        self.pool.widen(&mut fit);
        for &i in &valid {
            labels[i] = PointLabel::Dynamic;
        }
        for &i in &inliers {
            labels[valid[i]] = PointLabel::Static;
        }
        let mut vel = fit.velocity();
        if zero {
            // REVE's zero-velocity gate: the velocity is reported as 0. Its covariance is the
            // mean-square error of that value about the velocity: the fit's (unbiased) v̂ has
            // covariance Σ, and reporting 0 instead adds the bias −v̂, so
            // `E[(0 − v)(0 − v)ᵀ] ≈ Σ + v̂·v̂ᵀ` (m²/s²). With Σ alone a radar creeping at
            // 15 mm/s read "0 ± 0.03 mm/s" on the embedded suite (`speed_ugv_0p015`: every
            // frame off by > 10σ).
            let vh = vel.vector_m_s();
            for (i, a) in vh.iter().enumerate() {
                for (j, b) in vh.iter().enumerate() {
                    vel.covariance_m2_s2[i][j] += a * b;
                }
            }
            vel.x_m_s = 0.0;
            vel.y_m_s = 0.0;
            vel.z_m_s = vel.z_m_s.map(|_| 0.0);
            // The reported 0 does not move with an unestimated v_z.
            vel.vz_gradient = None;
        }
        let v = vel.vector_m_s();
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !speed.is_finite() {
            return Err(NoEstimate::IllConditioned {
                cond: f64::INFINITY,
                limit: prm.max_cond,
            });
        }
        check_aliasing(speed, p.timing.max_velocity_m_s)?;
        super::check_precision(vel.sigma_speed_m_s(), &p.timing)?;
        Ok(Estimate {
            speed_m_s: speed,
            sigma_speed_m_s: vel.sigma_speed_m_s(),
            velocity: Some(vel),
            heading_rad: (speed > 0.0).then(|| v[0].atan2(v[1])),
            n_static: inliers.len(),
            diagnostics: Diagnostics {
                labels,
                chi2_per_dof: Some(fit.chi2_per_dof),
                ..Default::default()
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reve_iteration_count_is_37() {
        assert_eq!(KellnerParams::default().iterations(), 37);
    }
}
