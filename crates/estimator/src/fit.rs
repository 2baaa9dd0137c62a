//! The velocity fit every radar method ends in: least squares of `v_r,i = −û_i·v` over the
//! static points, with each point's effective variance (radial velocity *and* angle noise,
//! [`crate::crb::PointSigma::effective_variance`]), a redundancy requirement, a residual test,
//! and the covariance of the estimate (`docs/CRB.md` §4–§6).
//!
//! - Unknowns: the speed along a heading prior, else (v_x, v_y), or (v_x, v_y, v_z) when the
//!   points' elevations spread at least `min_elevation_spread_rad` ([`choose_model`]); with the
//!   points in one plane v_z is not observed and is reported absent.
//! - Estimate: weighted LS (`w_i = 1/s_i²`, optionally Huber-reweighted), or unweighted LS for
//!   methods defined that way (REVE); the effective variances are re-evaluated at the current
//!   velocity, a few iterations.
//! - Redundancy: dof = n − p ≥ 1, else [`NoEstimate::Underdetermined`].
//! - Residual test: `χ² = Σ r_i²/(s_i² + σ_sys²)` against the `1 − p_fa` quantile of χ²(dof)
//!   (Wilson–Hilferty); σ_sys (default 1 mm/s) stands for model error the noise does not cover
//!   (range migration, intra-frame geometry change), so a noiseless frame is not refused.
//! - Covariance: `(HᵀWH)⁻¹` (weighted) or the sandwich `(HᵀH)⁻¹HᵀSH(HᵀH)⁻¹`, `S = diag(s_i²)`
//!   (unweighted), scaled by the Birge ratio `max(1, χ²_s/E[χ²_s])` with `χ²_s = Σ r_i²/s_i²`
//!   and `E[χ²_s] = tr(S⁻¹MSMᵀ)` its expectation under the noise model (M the residual-maker;
//!   = dof for weighted LS, ≥ dof for unweighted LS with unequal s_i), so residuals larger than
//!   the noise explains widen it (never narrow it).
//! - Exactly determined (dof = 0, only with [`FitOptions::allow_exact`]): no residual test and
//!   no Birge ratio; the covariance uses `s_i² + σ_sys²`, the model error the residual test
//!   would have allowed, since no residual can show it.
//! - Pooled over frames ([`ResidualPool`], `docs/CRB.md` §5, eq. 11): one frame of a handful of
//!   points has one or two residual degrees of freedom, too few to see a model error (floor
//!   multipath blending two Doppler shifts in one cell, an unobserved v_z leaking through the
//!   points' elevations) that the next frames share. A method keeps the last
//!   [`POOL_FRAMES`] frames' (χ²_s, E[χ²_s]); when their sum rejects the noise model at
//!   [`POOL_FALSE_ALARM`], the covariance takes the pooled ratio `Σχ²_s/ΣE[χ²_s]` where it
//!   exceeds the frame's own. An exactly determined fit, which already charges each point
//!   `s_i² + σ_sys²`, takes `max(R·s_i², s_i² + σ_sys²)` per point instead of `R·(s_i² +
//!   σ_sys²)`: the pooled ratio is measured against `s_i²`, and scaling the allowance by it
//!   counted the model error twice (in the ideal world, where `s_i` is a few µm/s and R ~ 10⁵,
//!   a 2-point fit's σ became 2.9 m/s).
//! - A speed past λ_eff/(4T) is [`NoEstimate::Aliased`].
//! - Without v_z in the model, the fit gives `∂v/∂v_z` ([`VelocityFit::vz_gradient`]): how far
//!   a true v_z, taken as 0, moves it through the points' elevations (`docs/CRB.md` §8, eq. 12).

use crate::crb::{PointSigma, VelocityModel};
use crate::estimate::{NoEstimate, Velocity};
use nalgebra::{DMatrix, DVector};
use std::collections::VecDeque;

/// Frames a [`ResidualPool`] holds: one second at the paper's 10 frames/s, short against the
/// seconds over which a platform's multipath geometry and vertical motion change.
pub(crate) const POOL_FRAMES: usize = 10;

/// False-alarm probability of the pooled residual test (as radartrack's consistency test).
pub(crate) const POOL_FALSE_ALARM: f64 = 0.01;

/// Fit settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Weighted (`true`, `w = 1/s²`) or plain least squares.
    pub weighted: bool,
    /// Huber threshold on normalised residuals (`None`: no reweighting).
    pub huber_k: Option<f64>,
    /// Largest accepted condition number of the unweighted normal matrix `HᵀH`.
    pub max_cond: f64,
    /// False-alarm probability of the residual test.
    pub false_alarm: f64,
    /// Model-error allowance added to every point's σ in the residual test (m/s).
    pub systematic_m_s: f64,
    /// Scale the covariance by the Birge ratio `max(1, χ²/E[χ²])` (module docs); off where the points' σ is
    /// the exact error variance (argmax quantisation), which the residuals would count twice.
    pub birge: bool,
    /// Accept an exactly determined fit (dof = 0: no residual test, no Birge ratio) — only
    /// where something else is the redundant observation (the temporal segmentation's
    /// confirmation, `Segmentation::history_redundant` in `segment.rs`).
    pub allow_exact: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            weighted: true,
            huber_k: None,
            max_cond: 1e4,
            false_alarm: 1e-3,
            systematic_m_s: 1e-3,
            birge: true,
            allow_exact: false,
        }
    }
}

/// A velocity fit.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityFit {
    /// The model fitted.
    pub model: VelocityModel,
    /// The velocity (m/s, radar frame; v_z = 0 unless the model is `Full`).
    pub velocity_m_s: [f64; 3],
    /// Covariance of the model's unknowns (Birge-scaled).
    pub param_cov: DMatrix<f64>,
    /// `χ²_s/dof` of the residuals against the effective σ (the Birge ratio before the max for
    /// weighted LS; unweighted LS divides by `E[χ²_s] ≥ dof` instead, module docs).
    pub chi2_per_dof: f64,
    /// Degrees of freedom n − p.
    pub dof: usize,
    /// Residuals over effective σ.
    pub normalised_residuals: Vec<f64>,
    /// `χ²_s = Σ r_i²/s_i²` (module docs).
    pub chi2_s: f64,
    /// Its expectation under the noise model, `tr(S⁻¹MSMᵀ)` (module docs).
    pub expected_chi2: f64,
    /// The factor applied to the covariance (≥ 1; 1 without the Birge ratio). For an exact
    /// fit widened by the pooled residuals over frames, the pooled ratio R, applied per point as
    /// `max(R·s_i², s_i² + σ_sys²)` (module docs), not as one factor.
    pub covariance_scale: f64,
    /// `∂v/∂v_z` of the fitted velocity (radar frame) for a model that does not estimate
    /// v_z ([`crate::estimate::Velocity::vz_gradient`]; `docs/CRB.md` §8, eq. 12); `None` for
    /// `Full`, or where the normal matrix does not invert or the result is not finite.
    pub vz_gradient: Option<[f64; 3]>,
    /// For an exactly determined fit: `(H⁻¹, s_i², σ_sys²)`, from which [`ResidualPool::widen`]
    /// recomputes the covariance with widened per-point variances (module docs).
    pub(crate) exact_parts: Option<(DMatrix<f64>, Vec<f64>, f64)>,
}

/// The residual χ² of a method's last [`POOL_FRAMES`] accepted fits (module docs; `docs/CRB.md`
/// eq. 11). A fresh pool per capture: the bench and `estimate` make one estimator per scene.
#[derive(Debug, Clone, Default)]
pub(crate) struct ResidualPool {
    recent: VecDeque<(f64, f64)>,
}

impl ResidualPool {
    /// Add `fit`'s (χ²_s, E[χ²_s]) and widen its covariance by the pooled ratio
    /// `R = Σχ²_s/ΣE[χ²_s]` when `Σχ²_s` exceeds the `1 − POOL_FALSE_ALARM` quantile of
    /// χ²(round ΣE) and `R` exceeds the fit's own scale. Never narrows. An exactly
    /// determined fit, whose covariance already holds `s_i² + σ_sys²`, takes
    /// `max(R·s_i², s_i² + σ_sys²)` per point instead (module docs).
    pub(crate) fn widen(&mut self, fit: &mut VelocityFit) {
        let ratio = self.pooled_ratio(fit.chi2_s, fit.expected_chi2);
        if let Some((h_inv, s2, sys2)) = &fit.exact_parts {
            // An exact fit's covariance already charges each point s_i² + σ_sys²; the pooled
            // ratio R is measured against s_i² alone, so a point's variance becomes
            // max(R·s_i², s_i² + σ_sys²), not R·(s_i² + σ_sys²). With n = p the covariance is
            // H⁻¹·diag(v_i)·H⁻ᵀ whatever the weights.
            if ratio > 1.0 {
                let v: Vec<f64> = s2.iter().map(|s| (ratio * s).max(s + sys2)).collect();
                let d = DMatrix::from_diagonal(&DVector::from_row_slice(&v));
                fit.param_cov = h_inv * d * h_inv.transpose();
                fit.covariance_scale = ratio;
            }
            return;
        }
        if ratio > fit.covariance_scale {
            fit.param_cov *= ratio / fit.covariance_scale;
            fit.covariance_scale = ratio;
        }
    }

    /// Add one frame's χ² statistic and its expectation; the pooled ratio `Σχ²/ΣE` when the
    /// pooled test rejects (module docs), else 1. A non-finite or empty statistic is not added.
    pub(crate) fn pooled_ratio(&mut self, chi2: f64, expected: f64) -> f64 {
        if chi2.is_finite() && chi2 >= 0.0 && expected.is_finite() && expected > 0.0 {
            if self.recent.len() == POOL_FRAMES {
                self.recent.pop_front();
            }
            self.recent.push_back((chi2, expected));
        }
        let chi2: f64 = self.recent.iter().map(|x| x.0).sum();
        let expected: f64 = self.recent.iter().map(|x| x.1).sum();
        if !(expected > 0.0) {
            return 1.0;
        }
        let dof = expected.round().max(1.0) as usize;
        if chi2 > chi2_quantile(dof, POOL_FALSE_ALARM) {
            chi2 / expected
        } else {
            1.0
        }
    }
}

impl VelocityFit {
    /// The fitted velocity with its 3 × 3 covariance (`Σ_v = A Σ_θ Aᵀ`, A = ∂v/∂θ); v_z is
    /// absent unless the model estimated it.
    pub fn velocity(&self) -> Velocity {
        let a = self.model.jacobian();
        let c = &a * &self.param_cov * a.transpose();
        let mut cov = [[0.0; 3]; 3];
        for (i, row) in cov.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = c[(i, j)];
            }
        }
        let v = self.velocity_m_s;
        Velocity {
            x_m_s: v[0],
            y_m_s: v[1],
            z_m_s: matches!(self.model, VelocityModel::Full).then_some(v[2]),
            covariance_m2_s2: cov,
            vz_gradient: self.vz_gradient,
        }
    }
}

/// Upper `1 − p` quantile of χ²(ν) by Wilson–Hilferty: `ν·(1 − 2/(9ν) + z·√(2/(9ν)))³`, z the
/// standard normal quantile (10.8 → 11.2 for ν = 1, p = 1e-3; within 2 % for ν ≥ 3).
pub(crate) fn chi2_quantile(dof: usize, p: f64) -> f64 {
    let nu = dof.max(1) as f64;
    let z = normal_upper_quantile(p);
    let c = 2.0 / (9.0 * nu);
    nu * (1.0 - c + z * c.sqrt()).max(0.0).powi(3)
}

/// z with `P(Z > z) = p`, Abramowitz & Stegun 26.2.23 (|error| < 4.5e-4), p in (0, ½].
pub(crate) fn normal_upper_quantile(p: f64) -> f64 {
    let p = p.clamp(1e-300, 0.5);
    let t = (-2.0 * p.ln()).sqrt();
    t - (2.515517 + 0.802853 * t + 0.010328 * t * t)
        / (1.0 + 1.432788 * t + 0.189269 * t * t + 0.001308 * t * t * t)
}

/// The unknowns the points can determine: the prior's speed; 3-D when at least four points
/// (dof ≥ 1) spread in elevation by `min_elevation_spread_rad`; else planar.
pub(crate) fn choose_model(
    points: &[PointSigma],
    prior_heading_rad: Option<f64>,
    min_elevation_spread_rad: f64,
) -> VelocityModel {
    if let Some(a) = prior_heading_rad {
        return VelocityModel::KnownHeading(a);
    }
    let el = |p: &PointSigma| p.direction[2].clamp(-1.0, 1.0).asin();
    let hi = points.iter().map(el).fold(f64::NEG_INFINITY, f64::max);
    let lo = points.iter().map(el).fold(f64::INFINITY, f64::min);
    if points.len() >= 4 && hi - lo >= min_elevation_spread_rad {
        VelocityModel::Full
    } else {
        VelocityModel::Planar
    }
}

/// No redundant point: `points` informative points for `unknowns` unknowns.
fn too_few(points: usize, unknowns: usize) -> NoEstimate {
    NoEstimate::Underdetermined {
        points,
        unknowns,
        chi2_per_dof: None,
        limit_per_dof: None,
    }
}

fn ill(cond: f64, limit: f64) -> NoEstimate {
    NoEstimate::IllConditioned { cond, limit }
}

/// Fit the velocity of `model` to `points` (module docs). Never panics; every `Ok` has dof ≥ 1 (or 0 with
/// [`FitOptions::allow_exact`]),
/// passed the residual test and is finite.
pub fn fit_velocity(
    points: &[PointSigma],
    model: VelocityModel,
    opts: &FitOptions,
) -> Result<VelocityFit, NoEstimate> {
    let np = model.unknowns();
    let n = points.len();
    if n < np || (n == np && !opts.allow_exact) {
        return Err(too_few(n, np));
    }
    if points
        .iter()
        .any(|p| !(p.radial_velocity_m_s.is_finite() && p.direction.iter().all(|x| x.is_finite())))
    {
        return Err(NoEstimate::NonFiniteInput { count: 1 });
    }
    let h = DMatrix::from_fn(n, np, |i, j| model.row(points[i].direction)[j]);
    let y = DVector::from_iterator(n, points.iter().map(|p| p.radial_velocity_m_s));
    let hth = h.transpose() * &h;
    let sv = hth.singular_values();
    let cond = sv.max() / sv.min().max(f64::MIN_POSITIVE);
    if !(cond < opts.max_cond) {
        return Err(ill(cond, opts.max_cond));
    }
    let solve = |w: &[f64]| -> Option<(DVector<f64>, DMatrix<f64>)> {
        let wm = DMatrix::from_diagonal(&DVector::from_row_slice(w));
        let inv = (h.transpose() * &wm * &h).try_inverse()?;
        let th = &inv * h.transpose() * &wm * &y;
        th.iter().all(|x| x.is_finite()).then_some((th, inv))
    };
    let (mut th, _) = solve(&vec![1.0; n]).ok_or_else(|| ill(cond, opts.max_cond))?;
    // Effective variances at the current velocity (floored: a noiseless point still has a σ).
    let s2_at = |th: &DVector<f64>| -> Vec<f64> {
        let v = model.velocity(th.as_slice());
        points
            .iter()
            .map(|p| {
                let s2 = p.effective_variance(v);
                if s2.is_finite() {
                    s2.max(1e-18)
                } else {
                    f64::MAX
                }
            })
            .collect()
    };
    let mut s2 = s2_at(&th);
    let mut huber = vec![1.0; n];
    // The weights of the last solve, which made `th` (for the v_z gradient).
    let mut w_final = vec![1.0; n];
    let iters = if opts.weighted { 20 } else { 3 };
    for _ in 0..iters {
        if !opts.weighted {
            s2 = s2_at(&th);
            continue;
        }
        let w: Vec<f64> = (0..n).map(|i| huber[i] / s2[i]).collect();
        let Some((next, _)) = solve(&w) else { break };
        let moved = (&next - &th).norm();
        th = next;
        w_final = w;
        s2 = s2_at(&th);
        if let Some(k) = opts.huber_k {
            for i in 0..n {
                let r = (y[i] - (h.row(i) * &th)[(0, 0)]) / s2[i].sqrt();
                huber[i] = if r.abs() <= k { 1.0 } else { k / r.abs() };
            }
        }
        if moved < 1e-13 {
            break;
        }
    }
    let resid: Vec<f64> = (0..n).map(|i| y[i] - (h.row(i) * &th)[(0, 0)]).collect();
    // A point whose effective variance is infinite at the fitted velocity (an elevated point
    // when the array measures no elevation, say) carries no information: it is not redundancy.
    let informative = s2.iter().filter(|s| **s < f64::MAX).count();
    if informative < np || (informative == np && !opts.allow_exact) {
        return Err(too_few(informative, np));
    }
    let dof = informative - np;
    let chi2_s: f64 = resid.iter().zip(&s2).map(|(r, s)| r * r / s).sum();
    let chi2_test: f64 = resid
        .iter()
        .zip(&s2)
        .map(|(r, s)| r * r / (s + opts.systematic_m_s.powi(2)))
        .sum();
    let limit = chi2_quantile(dof, opts.false_alarm);
    if dof > 0 && !(chi2_test <= limit) {
        return Err(NoEstimate::Underdetermined {
            points: n,
            unknowns: np,
            chi2_per_dof: Some(chi2_test / dof as f64),
            limit_per_dof: Some(limit / dof as f64),
        });
    }
    // An exactly determined fit has no residual to show model error, so its covariance
    // charges the allowance the residual test would have granted: s_i² + σ_sys².
    let s2_cov: Vec<f64> = if dof == 0 {
        s2.iter()
            .map(|s| {
                if *s < f64::MAX {
                    s + opts.systematic_m_s.powi(2)
                } else {
                    *s
                }
            })
            .collect()
    } else {
        s2.clone()
    };
    let cov = if opts.weighted {
        let w: Vec<f64> = s2_cov.iter().map(|s| 1.0 / s).collect();
        let wm = DMatrix::from_diagonal(&DVector::from_row_slice(&w));
        (h.transpose() * &wm * &h).try_inverse()
    } else {
        hth.clone().try_inverse().map(|inv| {
            let sm = DMatrix::from_diagonal(&DVector::from_row_slice(&s2_cov));
            &inv * h.transpose() * sm * &h * &inv
        })
    }
    .ok_or_else(|| ill(cond, opts.max_cond))?;
    // The Birge ratio is χ²_s over its expectation under the noise model S = diag(s_i²). With
    // the residuals r = M·y, E[χ²_s] = Σ_i (M S Mᵀ)_ii/s_i² = tr(S⁻¹ M S Mᵀ): for weighted LS
    // (M = I − H(HᵀWH)⁻¹HᵀW, W = S⁻¹) exactly n − p = dof; for unweighted LS (M = I −
    // H(HᵀH)⁻¹Hᵀ, idempotent and symmetric) it is ≥ n − p, with equality only for equal s_i
    // (tr(AᵀA) ≥ tr(A)²/rank A for A = S^{-½}MS^{½}), so dividing by dof there would read the
    // unequal weights as excess scatter and widen a right σ.
    let expected_chi2 = if opts.weighted {
        dof as f64
    } else {
        hth.clone()
            .try_inverse()
            .map(|inv| {
                let m = DMatrix::<f64>::identity(n, n) - &h * inv * h.transpose();
                (0..n)
                    .filter(|&i| s2[i] < f64::MAX)
                    .map(|i| {
                        (0..n)
                            .filter(|&j| s2[j] < f64::MAX)
                            .map(|j| m[(i, j)] * m[(i, j)] * s2[j])
                            .sum::<f64>()
                            / s2[i]
                    })
                    .sum::<f64>()
            })
            .filter(|e| e.is_finite() && *e > 0.0)
            .unwrap_or(dof as f64)
    };
    let birge = if opts.birge && dof > 0 {
        (chi2_s / expected_chi2).max(1.0)
    } else {
        1.0
    };
    let cov = cov * birge;
    let vz_gradient = vz_gradient(&h, points, model, opts.weighted.then_some(&w_final[..]));
    let v = model.velocity(th.as_slice());
    if v.iter().chain(cov.iter()).any(|x| !x.is_finite()) {
        return Err(ill(f64::INFINITY, opts.max_cond));
    }
    let fit = VelocityFit {
        model,
        velocity_m_s: v,
        param_cov: cov,
        chi2_per_dof: if dof > 0 { chi2_s / dof as f64 } else { 0.0 },
        dof,
        normalised_residuals: resid.iter().zip(&s2).map(|(r, s)| r / s.sqrt()).collect(),
        chi2_s,
        expected_chi2,
        covariance_scale: birge,
        vz_gradient,
        exact_parts: (dof == 0 && n == np)
            .then(|| h.clone().try_inverse())
            .flatten()
            .map(|h_inv| (h_inv, s2.clone(), opts.systematic_m_s.powi(2))),
    };
    // The speed's σ (gᵀΣg) can still overflow where Σ is finite but huge.
    if !fit.velocity().sigma_speed_m_s().is_finite() {
        return Err(ill(f64::INFINITY, opts.max_cond));
    }
    Ok(fit)
}

/// `∂v/∂v_z` of a fit that does not estimate v_z (`docs/CRB.md` §8, eq. 12): the points measure
/// `y_i = hᵢᵀθ − û_z,i·v_z`, so the estimate `θ̂ = G·y`, `G = (HᵀWH)⁻¹HᵀW` (W the last solve's
/// weights; the identity for plain LS), moves by `−G·û_z` per m/s of v_z, and the velocity by
/// `A·(−G·û_z)` with `A = ∂v/∂θ` (first order: the effective variances, and so W, held
/// fixed). `None` for the `Full` model, or when the normal matrix does not invert.
fn vz_gradient(
    h: &DMatrix<f64>,
    points: &[PointSigma],
    model: VelocityModel,
    weights: Option<&[f64]>,
) -> Option<[f64; 3]> {
    if matches!(model, VelocityModel::Full) {
        return None;
    }
    let n = points.len();
    let w = DVector::from_iterator(n, (0..n).map(|i| weights.map_or(1.0, |w| w[i]).max(0.0)));
    let uz = DVector::from_iterator(n, points.iter().map(|p| p.direction[2]));
    let hw = h.transpose() * DMatrix::from_diagonal(&w);
    let g_theta = -((&hw * h).try_inverse()? * hw * uz);
    let g = model.jacobian() * g_theta;
    let out = [g[0], g[1], g[2]];
    out.iter().all(|x| x.is_finite()).then_some(out)
}

/// Refuse a speed past the unambiguous velocity `v_max_m_s` (m/s).
pub(crate) fn check_aliasing(speed_m_s: f64, v_max_m_s: f64) -> Result<(), NoEstimate> {
    if speed_m_s.is_finite() && speed_m_s <= v_max_m_s {
        Ok(())
    } else {
        Err(NoEstimate::Aliased {
            speed_m_s,
            v_max_m_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points in the azimuth plane, `(azimuth rad, radial velocity m/s)`, radial-velocity σ
    /// `sigma_vr_m_s` and exact angles.
    fn planar_points(points: &[(f64, f64)], sigma_vr_m_s: f64) -> Vec<PointSigma> {
        points
            .iter()
            .map(|&(az, vr)| PointSigma {
                direction: [az.sin(), az.cos(), 0.0],
                radial_velocity_m_s: vr,
                sigma_vr_m_s,
                sigma_ux: 0.0,
                sigma_uz: 0.0,
            })
            .collect()
    }

    /// A planar fit of points off the azimuth plane takes in the true v_z it does not
    /// estimate by exactly its reported gradient (the map is linear at fixed weights), for
    /// weighted and plain LS; the speed's gradient gives the speed error to first order.
    #[test]
    fn a_planar_fit_reports_how_much_of_the_true_vz_it_takes_in() {
        let v = [0.05, 0.3, 0.12];
        let pts: Vec<PointSigma> = [(-0.5, 0.07), (-0.1, 0.09), (0.3, 0.06), (0.6, 0.1)]
            .iter()
            .map(|&(az, el): &(f64, f64)| {
                let u = [el.cos() * az.sin(), el.cos() * az.cos(), el.sin()];
                PointSigma {
                    direction: u,
                    radial_velocity_m_s: -(u[0] * v[0] + u[1] * v[1] + u[2] * v[2]),
                    sigma_vr_m_s: 5e-3,
                    sigma_ux: 0.0,
                    sigma_uz: 0.0,
                }
            })
            .collect();
        for weighted in [true, false] {
            let opts = FitOptions {
                weighted,
                ..FitOptions::default()
            };
            let fit = fit_velocity(&pts, VelocityModel::Planar, &opts).unwrap();
            let g = fit.vz_gradient.expect("planar fits give the gradient");
            for i in 0..2 {
                let leak = fit.velocity_m_s[i] - v[i];
                assert!(
                    (leak - g[i] * v[2]).abs() < 1e-12,
                    "{weighted} {i}: {leak} vs {}",
                    g[i] * v[2]
                );
            }
            assert!(
                g[0].abs() + g[1].abs() > 0.01,
                "off-plane points leak: {g:?}"
            );
            let speed_leak = fit.velocity().speed_vz_gradient().unwrap() * v[2];
            let speed_err = fit.velocity_m_s[0].hypot(fit.velocity_m_s[1]) - v[0].hypot(v[1]);
            assert!(
                (speed_err - speed_leak).abs() < 0.02 * speed_err.abs(),
                "{speed_err} vs {speed_leak}"
            );
        }
        // In the azimuth plane nothing leaks; a 3-D fit has no gradient.
        let vr = |az: f64| (az, -(az.sin() * v[0] + az.cos() * v[1]));
        let flat = planar_points(&[vr(-0.5), vr(0.0), vr(0.4)], 1e-3);
        let g = fit_velocity(&flat, VelocityModel::Planar, &FitOptions::default())
            .unwrap()
            .vz_gradient
            .unwrap();
        assert!(g.iter().all(|x| x.abs() < 1e-15), "{g:?}");
        let full = fit_velocity(&pts, VelocityModel::Full, &FitOptions::default()).unwrap();
        assert_eq!(full.vz_gradient, None);
    }

    #[test]
    fn an_exact_fit_is_refused_unless_allowed_and_then_charges_the_model_allowance() {
        let pts = planar_points(&[(-0.4, 0.22), (0.5, 0.21)], 1e-5);
        let opts = FitOptions::default();
        assert!(matches!(
            fit_velocity(&pts, VelocityModel::Planar, &opts),
            Err(NoEstimate::Underdetermined { points: 2, .. })
        ));
        let exact = FitOptions {
            allow_exact: true,
            ..opts
        };
        let fit = fit_velocity(&pts, VelocityModel::Planar, &exact).unwrap();
        assert_eq!(fit.dof, 0);
        // Both radial velocities are reproduced exactly …
        for p in &pts {
            let u = p.direction;
            let v = fit.velocity_m_s;
            assert!((-(u[0] * v[0] + u[1] * v[1]) - p.radial_velocity_m_s).abs() < 1e-12);
        }
        // … and σ is set by the 1 mm/s allowance, not by the 0.01 mm/s noise: no residual
        // could have shown a model error.
        let s = fit.velocity().sigma_speed_m_s();
        assert!(
            s > 0.5 * opts.systematic_m_s && s < 10.0 * opts.systematic_m_s,
            "{s}"
        );
        // One point for two unknowns stays refused.
        assert!(fit_velocity(&pts[..1], VelocityModel::Planar, &exact).is_err());
    }

    #[test]
    fn the_pool_widens_on_a_shared_model_error_and_not_on_noise() {
        // Noise alone: χ² at its expectation every frame never widens.
        let mut p = ResidualPool::default();
        for _ in 0..25 {
            assert_eq!(p.pooled_ratio(1.0, 1.0), 1.0);
        }
        // A model error the frames share: three frames at χ² = 30 (dof 1), then a frame whose
        // own residual happens to be small still gets the pooled ratio (90.1/4).
        let mut p = ResidualPool::default();
        for _ in 0..3 {
            p.pooled_ratio(30.0, 1.0);
        }
        let r = p.pooled_ratio(0.1, 1.0);
        assert!((r - 90.1 / 4.0).abs() < 1e-12, "{r}");
        // The pool forgets after POOL_FRAMES frames of noise.
        let mut last = r;
        for _ in 0..POOL_FRAMES {
            last = p.pooled_ratio(1.0, 1.0);
        }
        assert_eq!(last, 1.0);
        // A non-finite statistic is not added and does not poison the pool.
        assert_eq!(p.pooled_ratio(f64::NAN, 1.0), 1.0);
        // `widen` only ever multiplies the covariance up, from the fit's own scale.
        let pts = planar_points(&[(-0.3, 0.2), (0.1, 0.25), (0.4, 0.15), (0.7, 0.3)], 1e-3);
        let fit = fit_velocity(
            &pts,
            VelocityModel::Planar,
            &FitOptions {
                systematic_m_s: 1.0,
                ..FitOptions::default()
            },
        )
        .unwrap();
        let mut pool = ResidualPool::default();
        for _ in 0..5 {
            pool.pooled_ratio(1e6, 2.0);
        }
        let mut wide = fit.clone();
        pool.widen(&mut wide);
        assert!(wide.covariance_scale > fit.covariance_scale);
        let k = wide.covariance_scale / fit.covariance_scale;
        assert!((wide.param_cov[(0, 0)] / fit.param_cov[(0, 0)] - k).abs() < 1e-9 * k);
    }
    /// An exact fit widened by the pool takes max(R·s_i², s_i² + σ_sys²) per point: its
    /// allowance stands where the pooled excess is smaller, and R·s_i² replaces it (not
    /// R·(s_i² + σ_sys²)) where larger.
    #[test]
    fn a_pooled_ratio_widens_an_exact_fit_once() {
        let opts = FitOptions {
            allow_exact: true,
            ..FitOptions::default()
        };
        let sys2 = opts.systematic_m_s.powi(2);
        for (s, expect) in [(1e-4, 1.0), (1e-3, 15.0 * 1e-6 / (1e-6 + sys2))] {
            let pts = planar_points(&[(-0.3, 0.2), (0.4, 0.15)], s);
            let fit = fit_velocity(&pts, VelocityModel::Planar, &opts).unwrap();
            assert_eq!(fit.dof, 0);
            let mut pool = ResidualPool::default();
            for _ in 0..5 {
                pool.pooled_ratio(30.0, 2.0); // R = 150/10 = 15, beyond the 1 % quantile
            }
            let mut wide = fit.clone();
            pool.widen(&mut wide);
            for i in 0..2 {
                let k = wide.param_cov[(i, i)] / fit.param_cov[(i, i)];
                assert!((k - expect).abs() < 1e-9 * expect, "s {s}: {k} vs {expect}");
            }
        }
    }
    use crate::methods::direction;

    fn pts(v: [f64; 3], angles: &[(f64, f64)], s: f64) -> Vec<PointSigma> {
        angles
            .iter()
            .map(|&(az, el)| {
                let u = direction(az.to_radians(), el.to_radians());
                PointSigma {
                    direction: u,
                    radial_velocity_m_s: -(u[0] * v[0] + u[1] * v[1] + u[2] * v[2]),
                    sigma_vr_m_s: s,
                    sigma_ux: 0.0,
                    sigma_uz: 0.0,
                }
            })
            .collect()
    }

    #[test]
    fn quantiles() {
        assert!((normal_upper_quantile(0.025) - 1.96).abs() < 1e-3);
        assert!((chi2_quantile(1, 1e-3) - 10.83).abs() < 0.5);
        assert!((chi2_quantile(10, 1e-3) - 29.59).abs() < 0.3);
    }

    #[test]
    fn exact_fits_are_underdetermined_and_movers_fail_the_residual_test() {
        let v = [0.1, 0.5, 0.0];
        let two = pts(v, &[(-20.0, 0.0), (30.0, 0.0)], 1e-4);
        assert!(matches!(
            fit_velocity(&two, VelocityModel::Planar, &FitOptions::default()),
            Err(NoEstimate::Underdetermined {
                chi2_per_dof: None,
                ..
            })
        ));
        let mut three = pts(v, &[(-20.0, 0.0), (5.0, 0.0), (30.0, 0.0)], 1e-4);
        let f = fit_velocity(&three, VelocityModel::Planar, &FitOptions::default()).unwrap();
        assert!((f.velocity_m_s[0] - 0.1).abs() < 1e-12 && (f.velocity_m_s[1] - 0.5).abs() < 1e-12);
        assert_eq!(f.velocity().z_m_s, None);
        three[1].radial_velocity_m_s += 0.05; // a mover
        assert!(matches!(
            fit_velocity(&three, VelocityModel::Planar, &FitOptions::default()),
            Err(NoEstimate::Underdetermined {
                chi2_per_dof: Some(_),
                ..
            })
        ));
    }

    #[test]
    fn spread_in_elevation_gives_vz_and_a_plane_does_not() {
        let v = [0.1, 0.5, -0.2];
        let a = [
            (-30.0, -10.0),
            (0.0, 12.0),
            (25.0, 0.0),
            (40.0, -5.0),
            (10.0, 3.0),
        ];
        let p = pts(v, &a, 1e-4);
        let m = choose_model(&p, None, 10f64.to_radians());
        assert_eq!(m, VelocityModel::Full);
        let f = fit_velocity(&p, m, &FitOptions::default()).unwrap();
        assert!((f.velocity().z_m_s.unwrap() + 0.2).abs() < 1e-12);
        let flat = pts(
            v,
            &[(-30.0, 0.0), (0.0, 1.0), (25.0, 0.0), (40.0, 0.0)],
            1e-4,
        );
        assert_eq!(
            choose_model(&flat, None, 10f64.to_radians()),
            VelocityModel::Planar
        );
    }

    #[test]
    fn weighted_covariance_is_the_inverse_fisher_information() {
        let v = [0.0, 1.0, 0.0];
        let p = pts(v, &[(-30.0, 0.0), (0.0, 0.0), (30.0, 0.0)], 1e-3);
        let f = fit_velocity(&p, VelocityModel::Planar, &FitOptions::default()).unwrap();
        let j = crate::crb::fisher_information(&p, v, VelocityModel::Planar);
        let inv = j.try_inverse().unwrap();
        assert!((&f.param_cov - inv).norm() < 1e-15);
        assert!(check_aliasing(5.0, 4.38).is_err());
        assert!(check_aliasing(f64::NAN, 4.38).is_err());
    }
}
