//! CFAR detection on a range–Doppler power map: cell-averaging (CA) and ordered-statistic (OS)
//! thresholds, applied along range and along Doppler (circular), on local maxima only.
//!
//! Kernels are pure functions over slices; the caller owns every buffer.

use serde::{Deserialize, Serialize};

/// Which CFAR noise estimate to use.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum CfarKind {
    /// Mean of the training cells (Finn & Johnson 1968).
    CellAveraging,
    /// The `rank_fraction`-quantile of the training cells (Rohling 1983; 0.75 is customary).
    OrderedStatistic {
        /// Rank of the order statistic as a fraction of the training cells, in (0, 1].
        rank_fraction: f64,
    },
}

impl CfarKind {
    /// OS-CFAR at rank 0.75 of the training cells, the customary rank (Rohling 1983): the
    /// detector users select as `os` (`--cfar os`, the Python package's `cfar="os"`).
    pub const OS_DEFAULT: CfarKind = CfarKind::OrderedStatistic {
        rank_fraction: 0.75,
    };

    /// The detector by the name users give it: `ca` or `os` ([`Self::OS_DEFAULT`]).
    pub fn from_name(name: &str) -> Option<CfarKind> {
        match name {
            "ca" => Some(CfarKind::CellAveraging),
            "os" => Some(CfarKind::OS_DEFAULT),
            _ => None,
        }
    }
}

/// CFAR parameters (cells on each side of the cell under test).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CfarParams {
    /// CA or OS.
    pub kind: CfarKind,
    /// Guard cells along range.
    pub guard_range: usize,
    /// Training cells along range.
    pub train_range: usize,
    /// Guard cells along Doppler.
    pub guard_doppler: usize,
    /// Training cells along Doppler.
    pub train_doppler: usize,
    /// Threshold over the noise estimate (dB), both axes.
    pub threshold_db: f64,
}

impl Default for CfarParams {
    fn default() -> Self {
        CfarParams {
            kind: CfarKind::CellAveraging,
            guard_range: 2,
            train_range: 8,
            guard_doppler: 2,
            train_doppler: 8,
            threshold_db: 12.0,
        }
    }
}

/// Noise estimate from training cells: CA mean, or OS `rank_fraction` quantile (reorders `cells`).
pub(crate) fn noise_estimate(kind: CfarKind, cells: &mut [f32]) -> f32 {
    if cells.is_empty() {
        return 0.0;
    }
    match kind {
        CfarKind::CellAveraging => {
            (cells.iter().map(|&c| c as f64).sum::<f64>() / cells.len() as f64) as f32
        }
        CfarKind::OrderedStatistic { rank_fraction } => {
            let r = ((rank_fraction.clamp(0.0, 1.0) * cells.len() as f64).ceil() as usize)
                .clamp(1, cells.len());
            let (_, v, _) = cells.select_nth_unstable_by(r - 1, |a, b| a.total_cmp(b));
            *v
        }
    }
}

/// Whether cell `(k, d)` of a `n_bins × n_dop` map (`map[k·n_dop + d]`) is a strict local
/// maximum of its 8-neighbourhood (Doppler circular; ties broken toward the lower index).
#[inline]
pub(crate) fn is_local_max(map: &[f32], n_bins: usize, n_dop: usize, k: usize, d: usize) -> bool {
    let p = map[k * n_dop + d];
    for dk in -1i64..=1 {
        let kk = k as i64 + dk;
        if kk < 0 || kk >= n_bins as i64 {
            continue;
        }
        for dd in -1i64..=1 {
            if dk == 0 && dd == 0 {
                continue;
            }
            let d2 = (d as i64 + dd).rem_euclid(n_dop as i64) as usize;
            let q = map[kk as usize * n_dop + d2];
            let earlier = (dk, dd) < (0, 0);
            if q > p || (earlier && q == p) {
                return false;
            }
        }
    }
    true
}

/// Detect cells of `map` (`n_bins × n_dop`, range-major) in range bins `k_lo..k_hi` that are
/// local maxima and exceed the CFAR threshold along both axes. Appends `(k, d)` to `out`;
/// `scratch` holds training cells. `floor` (per range bin, optional) pre-screens: cells below
/// half the threshold over the bin's noise floor are not tested (saves the neighbourhood test
/// on noise; a CFAR noise estimate below half the floor is a rare fluctuation).
#[allow(clippy::too_many_arguments)]
pub(crate) fn detect(
    map: &[f32],
    n_bins: usize,
    n_dop: usize,
    k_lo: usize,
    k_hi: usize,
    p: &CfarParams,
    floor: Option<&[f32]>,
    scratch: &mut Vec<f32>,
    out: &mut Vec<(usize, usize)>,
) {
    let alpha = 10f64.powf(p.threshold_db / 10.0) as f32;
    let k_hi = k_hi.min(n_bins);
    for k in k_lo..k_hi {
        let pre = floor.map_or(0.0, |f| 0.5 * alpha * f[k]);
        for d in 0..n_dop {
            let cut = map[k * n_dop + d];
            if !(cut > 0.0) || cut < pre || !is_local_max(map, n_bins, n_dop, k, d) {
                continue;
            }
            // Range training cells (one-sided at the edges).
            scratch.clear();
            for off in (p.guard_range + 1)..=(p.guard_range + p.train_range) {
                if k >= off {
                    scratch.push(map[(k - off) * n_dop + d]);
                }
                if k + off < n_bins {
                    scratch.push(map[(k + off) * n_dop + d]);
                }
            }
            if !scratch.is_empty() && cut <= alpha * noise_estimate(p.kind, scratch) {
                continue;
            }
            // Doppler training cells (circular), only if the Doppler axis is long enough.
            if n_dop > 2 * (p.guard_doppler + p.train_doppler) {
                scratch.clear();
                for off in (p.guard_doppler + 1)..=(p.guard_doppler + p.train_doppler) {
                    scratch.push(map[k * n_dop + (d + off) % n_dop]);
                    scratch.push(map[k * n_dop + (d + n_dop - off % n_dop) % n_dop]);
                }
                if cut <= alpha * noise_estimate(p.kind, scratch) {
                    continue;
                }
            }
            out.push((k, d));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn os_picks_the_quantile_and_ca_the_mean() {
        let mut c = vec![5.0, 1.0, 4.0, 2.0, 3.0, 100.0, 6.0, 7.0];
        assert_eq!(
            noise_estimate(
                CfarKind::OrderedStatistic {
                    rank_fraction: 0.75
                },
                &mut c
            ),
            6.0
        );
        let mut c = vec![1.0, 3.0];
        assert!((noise_estimate(CfarKind::CellAveraging, &mut c) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn detects_an_isolated_peak_and_not_noise() {
        let (nb, nd) = (64, 32);
        let mut map = vec![1.0f32; nb * nd];
        // Deterministic mild ripple so that local maxima exist everywhere.
        for (i, m) in map.iter_mut().enumerate() {
            *m += 0.5 * ((i * 7919) % 13) as f32 / 13.0;
        }
        map[30 * nd + 5] = 500.0;
        let mut out = Vec::new();
        for kind in [
            CfarKind::CellAveraging,
            CfarKind::OrderedStatistic {
                rank_fraction: 0.75,
            },
        ] {
            out.clear();
            let p = CfarParams {
                kind,
                ..Default::default()
            };
            detect(&map, nb, nd, 0, nb, &p, None, &mut Vec::new(), &mut out);
            assert_eq!(out, vec![(30, 5)], "{kind:?}");
        }
    }
}
