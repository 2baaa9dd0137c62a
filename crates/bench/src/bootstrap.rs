//! Paired, seeded bootstrap of a difference of means: the one confidence interval the bench
//! uses to decide whether one method beats another (report findings) or whether a run is
//! worse than a baseline (regressions).
//!
//! Method: Efron & Tibshirani, *An Introduction to the Bootstrap* (1993), §13.3 (percentile
//! interval). The pairs `(a_i, b_i)` are resampled together — both errors of one frame —
//! so the frame-to-frame difficulty common to both methods cancels, which is what makes the
//! comparison paired. The generator is Xoshiro256++ seeded from `seed`: same inputs and seed,
//! same interval, on every platform.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Resamples drawn when the caller has no reason to choose otherwise (the percentile
/// interval's endpoints at 95 % are then stable to about ±2 % of their width).
pub const DEFAULT_RESAMPLES: usize = 2000;

/// A confidence interval of `mean(a − b)` over paired samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedInterval {
    /// Number of pairs.
    pub n: usize,
    /// Observed mean of `a_i − b_i`.
    pub mean_diff: f64,
    /// Lower end of the interval.
    pub lo: f64,
    /// Upper end of the interval.
    pub hi: f64,
    /// Two-sided confidence level of `[lo, hi]` (e.g. 0.95).
    pub confidence: f64,
}

impl PairedInterval {
    /// True when the whole interval lies below zero: `a` is smaller than `b` beyond chance.
    pub(crate) fn a_smaller(&self) -> bool {
        self.hi < 0.0
    }
    /// True when the whole interval lies above zero: `a` is larger than `b` beyond chance.
    #[cfg(test)]
    pub(crate) fn a_larger(&self) -> bool {
        self.lo > 0.0
    }
}

/// Percentile-bootstrap interval of `mean(a_i − b_i)`.
///
/// `a` and `b` must have the same length (pair `i` is frame `i` measured both ways); returns
/// `None` when they differ, when there are no pairs, when any value is not finite, or when
/// `confidence` is not inside (0, 1) or `resamples` is 0.
pub(crate) fn paired_mean_diff(
    a: &[f64],
    b: &[f64],
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Option<PairedInterval> {
    if a.len() != b.len() || a.is_empty() || resamples == 0 {
        return None;
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return None;
    }
    if a.iter().chain(b).any(|x| !x.is_finite()) {
        return None;
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let n = d.len();
    let mean_diff = d.iter().sum::<f64>() / n as f64;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut means = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        let mut s = 0.0;
        for _ in 0..n {
            s += d[rng.random_range(0..n)];
        }
        means.push(s / n as f64);
    }
    means.sort_by(f64::total_cmp);
    let tail = (1.0 - confidence) / 2.0;
    let lo = crate::metrics::percentile_sorted(&means, tail)?;
    let hi = crate::metrics::percentile_sorted(&means, 1.0 - tail)?;
    Some(PairedInterval {
        n,
        mean_diff,
        lo,
        hi,
        confidence,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_difference_is_significant_and_same_seed_same_interval() {
        // b is a plus a constant 1.0 plus small frame noise: the interval must exclude 0.
        let a: Vec<f64> = (0..50).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = a
            .iter()
            .enumerate()
            .map(|(i, x)| x + 1.0 + 0.1 * (i as f64 * 1.3).cos())
            .collect();
        let ci = paired_mean_diff(&a, &b, 1000, 0.95, 7).unwrap();
        assert!(ci.a_smaller(), "{ci:?}");
        assert!(ci.lo <= ci.mean_diff && ci.mean_diff <= ci.hi);
        assert_eq!(ci, paired_mean_diff(&a, &b, 1000, 0.95, 7).unwrap());
    }

    #[test]
    fn pure_noise_difference_is_not_significant() {
        // Differences symmetric about 0: the interval must contain 0.
        let a: Vec<f64> = (0..40)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let b = vec![0.0; 40];
        let ci = paired_mean_diff(&a, &b, 2000, 0.95, 1).unwrap();
        assert!(!ci.a_smaller() && !ci.a_larger(), "{ci:?}");
    }

    #[test]
    fn bad_inputs_give_none() {
        assert!(paired_mean_diff(&[1.0], &[1.0, 2.0], 10, 0.95, 0).is_none());
        assert!(paired_mean_diff(&[], &[], 10, 0.95, 0).is_none());
        assert!(paired_mean_diff(&[f64::NAN], &[1.0], 10, 0.95, 0).is_none());
        assert!(paired_mean_diff(&[1.0], &[1.0], 10, 1.0, 0).is_none());
        assert!(paired_mean_diff(&[1.0], &[1.0], 0, 0.95, 0).is_none());
    }
}
