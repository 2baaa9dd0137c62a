//! Error statistics over result rows: MAE, median, p90, RMSE, RMSE/CRB, coverage, and the
//! calibration of the methods' own uncertainty (2σ coverage, median |error|/σ, bias).

use crate::results::ResultRow;

/// Statistics of one method over one group of frames.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub(crate) struct ErrorStats {
    /// Frames in the group.
    pub frames: usize,
    /// Frames with an estimate.
    pub estimated: usize,
    /// Mean absolute error (m/s) over estimated frames.
    pub mae_m_s: Option<f64>,
    /// Median absolute error (m/s).
    pub median_m_s: Option<f64>,
    /// 90th percentile of the absolute error (m/s).
    pub p90_m_s: Option<f64>,
    /// Root-mean-square error (m/s).
    pub rmse_m_s: Option<f64>,
    /// RMSE over the estimated frames that have a Cramér–Rao bound, divided by the RMS of
    /// their bounds (≥ 1 for an unbiased estimator, in expectation).
    pub rmse_over_crb: Option<f64>,
    /// Estimated frames that carry the method's own σ (`sigma_speed_m_s`).
    pub with_sigma: usize,
    /// Fraction of those with |error| ≤ 2σ, the error taken against what the method estimated
    /// ([`ResultRow::estimand_abs_error_m_s`]); 95.4 % for a Gaussian error and a right σ.
    pub coverage_2sigma: Option<f64>,
    /// Median of |error|/σ over those frames (0.674 for a Gaussian error and a right σ).
    pub median_error_over_sigma: Option<f64>,
    /// Mean signed error (m/s) over the estimated frames, against the estimand.
    pub mean_error_m_s: Option<f64>,
    /// Whether the mean error exceeds 0.1 × the RMS bound *and* 3 standard errors of the mean:
    /// such a method can beat the CRB (which bounds unbiased estimators only).
    pub biased: Option<bool>,
}

impl ErrorStats {
    /// Fraction of frames with an estimate.
    pub(crate) fn coverage(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.estimated as f64 / self.frames as f64
        }
    }
}

/// Percentile by linear interpolation between order statistics (`q` in 0..=1) of sorted data.
pub(crate) fn percentile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    let f = pos - lo as f64;
    if lo == hi {
        // Exact order statistic: no `x·0` term, which is NaN for an infinite x.
        return Some(sorted[lo]);
    }
    Some(sorted[lo] * (1.0 - f) + sorted[hi] * f)
}

/// Statistics of the rows given (all of one method).
pub(crate) fn stats<'a>(rows: impl IntoIterator<Item = &'a ResultRow>) -> ErrorStats {
    let mut frames = 0;
    let mut errs = Vec::new();
    // (error², CRB²) of the estimated frames that have a bound.
    let mut with_crb: Vec<(f64, f64)> = Vec::new();
    // |estimand error|/σ of the frames with a σ; signed estimand errors.
    let mut z: Vec<f64> = Vec::new();
    let mut signed: Vec<f64> = Vec::new();
    for r in rows {
        frames += 1;
        if let Some(e) = r.abs_error_m_s() {
            errs.push(e);
            if let Some(c) = r.crb_speed_m_s.filter(|c| c.is_finite() && *c > 0.0) {
                with_crb.push((e * e, c * c));
            }
        }
        if let Some(e) = r.estimand_abs_error_m_s() {
            signed.extend(signed_estimand_error(r));
            if let Some(s) = r.sigma_speed_m_s.filter(|s| s.is_finite() && *s > 0.0) {
                z.push(e / s);
            }
        }
    }
    errs.sort_by(f64::total_cmp);
    let n = errs.len();
    let mae = (n > 0).then(|| errs.iter().sum::<f64>() / n as f64);
    let rmse = (n > 0).then(|| (errs.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt());
    let rmse_over_crb = (!with_crb.is_empty()).then(|| {
        let e2: f64 = with_crb.iter().map(|p| p.0).sum();
        let c2: f64 = with_crb.iter().map(|p| p.1).sum();
        (e2 / c2).sqrt()
    });
    z.sort_by(f64::total_cmp);
    let ns = signed.len();
    let mean_error = (ns > 0).then(|| signed.iter().sum::<f64>() / ns as f64);
    let biased = mean_error.and_then(|m| {
        if ns < 2 || with_crb.is_empty() {
            return None;
        }
        let sd = (signed.iter().map(|e| (e - m).powi(2)).sum::<f64>() / (ns - 1) as f64).sqrt();
        let crb_rms = (with_crb.iter().map(|p| p.1).sum::<f64>() / with_crb.len() as f64).sqrt();
        Some(m.abs() > 0.1 * crb_rms && m.abs() > 3.0 * sd / (ns as f64).sqrt())
    });
    ErrorStats {
        frames,
        estimated: n,
        mae_m_s: mae,
        median_m_s: percentile_sorted(&errs, 0.5),
        p90_m_s: percentile_sorted(&errs, 0.9),
        rmse_m_s: rmse,
        rmse_over_crb,
        with_sigma: z.len(),
        coverage_2sigma: (!z.is_empty())
            .then(|| z.iter().filter(|&&x| x <= 2.0).count() as f64 / z.len() as f64),
        median_error_over_sigma: percentile_sorted(&z, 0.5),
        mean_error_m_s: mean_error,
        biased,
    }
}

/// Signed error (m/s) of the estimand ([`ResultRow::estimand_abs_error_m_s`]).
pub(crate) fn signed_estimand_error(r: &ResultRow) -> Option<f64> {
    let s = r.speed_m_s?;
    let planar = r.vx_m_s.is_some() && r.vz_m_s.is_none();
    let truth = if planar {
        r.truth_vx_m_s.hypot(r.truth_vy_m_s)
    } else {
        r.truth_speed_m_s
    };
    Some(s - truth)
}

/// The "ok" rows that should not be: a speed above the row's radar's v_max (`v_max_of`, when
/// known), or an estimand error beyond `10·σ` of the method's own σ.
pub(crate) fn implausible_ok<'a>(
    rows: &'a [ResultRow],
    v_max_of: &dyn Fn(&ResultRow) -> Option<f64>,
) -> Vec<&'a ResultRow> {
    rows.iter()
        .filter(|r| r.status.is_ok())
        .filter(|r| {
            let above = matches!((r.speed_m_s, v_max_of(r)), (Some(s), Some(v)) if s > v);
            let far = matches!(
                (r.estimand_abs_error_m_s(), r.sigma_speed_m_s),
                (Some(e), Some(s)) if e > 10.0 * s
            );
            above || far
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile_sorted(&v, 0.5), Some(2.0));
        assert!((percentile_sorted(&v, 0.9).unwrap() - 3.6).abs() < 1e-12);
        assert_eq!(percentile_sorted(&[], 0.5), None);
    }

    fn row(truth: f64, est: f64, sigma: f64, vz: bool) -> ResultRow {
        let mut r = ResultRow::pending(
            crate::results::SceneTag {
                scene: "s",
                category: "c",
                label: "l",
                platform: "ugv",
            },
            0,
            0.0,
            crate::results::RowTruth::from_velocity([0.0, truth, 0.1]),
            "m",
            None,
        );
        r.speed_m_s = Some(est);
        r.vx_m_s = Some(0.0);
        r.vy_m_s = Some(est);
        r.vz_m_s = vz.then_some(0.0);
        r.sigma_speed_m_s = Some(sigma);
        r.crb_speed_m_s = Some(sigma);
        r.status = crate::results::RowStatus::Ok;
        r
    }

    #[test]
    fn coverage_counts_errors_within_two_sigma_of_the_estimand() {
        // Planar estimates (no v_z) are compared with the horizontal truth 0.2.
        let rows = vec![
            row(0.2, 0.201, 0.001, false), // 1σ
            row(0.2, 0.203, 0.001, false), // 3σ
            row(0.2, 0.1995, 0.001, false),
            row(0.2, 0.2, 0.001, true), // 3-D: against |(0, 0.2, 0.1)|, far
        ];
        let s = stats(&rows);
        assert_eq!(s.with_sigma, 4);
        assert!((s.coverage_2sigma.unwrap() - 0.5).abs() < 1e-12);
        let bad = implausible_ok(&rows, &|_| Some(4.38));
        assert_eq!(bad.len(), 1);
        assert!(bad[0].vz_m_s.is_some());
        assert_eq!(implausible_ok(&rows[..3], &|_| Some(0.2)).len(), 2);
    }
}
