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
}

/// How a cell is tested against its neighbours along range (the Doppler test is always
/// [`CfarParams::kind`] over both sides, circular).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RangeTest {
    /// [`CfarParams::kind`] over the training cells of both sides (the default until Stop 21).
    Both,
    /// The smaller of the two sides' training-cell means — cell averaging on each side,
    /// whatever [`CfarParams::kind`] ("smallest of", SO/CASO-CFAR:
    /// G. V. Trunk, "Range resolution of targets using automatic detectors", IEEE Trans. AES
    /// 14(5), 1978): a target on one side does not mask its neighbour. Mode 2 of the TI mmWave
    /// SDK demo's range-direction `cfarCfg`, the mode of every public IWR1843 configuration we
    /// have (`docs/REALISM.md`, "The point cloud").
    SmallestOf,
    /// No range window: the cell must exceed the threshold over its range bin's noise floor
    /// (the median over Doppler, [`crate::FrontEndProduct::noise_floor`]) and over the range
    /// sidelobes of its Doppler column's other cells (docs/PHYSICS.md §6), and pass the
    /// Doppler test. A moving radar's static world fills a narrow band of Doppler bins at every
    /// range, so a range window at the same Doppler holds other static scatterers, which mask each
    /// other; the Doppler training cells beside that band hold noise as long as the band is
    /// narrower than the guard and training cells (the band's width is `v·(1 − cos θ_max)` over
    /// the bin width: 3 bins at 0.25 m/s and ±60° for the paper's configuration; at higher speeds
    /// or wider fields the Doppler test masks part of the band too) (`docs/REALISM.md`).
    /// The default (Stop 21), so that a serialised [`CfarParams`] without the field reads as
    /// [`CfarParams::default`] does.
    #[default]
    Off,
}

/// CFAR parameters (cells on each side of the cell under test).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CfarParams {
    /// CA or OS.
    pub kind: CfarKind,
    /// The range-direction test.
    #[serde(default)]
    pub range_test: RangeTest,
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
            range_test: RangeTest::Off,
            guard_range: 2,
            train_range: 8,
            guard_doppler: 2,
            train_doppler: 8,
            threshold_db: 12.0,
        }
    }
}

impl CfarParams {
    /// The names users give the detectors (`--cfar`, the Python package's `cfar=`).
    pub const NAMES: [&'static str; 4] = ["ca", "os", "caso", "doppler"];

    /// The default parameters with the detector `name` ([`Self::NAMES`]): `ca` cell averaging
    /// along both axes (the default before Stop 21); `os` ordered statistic along both ([`CfarKind::OS_DEFAULT`]);
    /// `caso` cell averaging along Doppler and smallest-of along range
    /// ([`RangeTest::SmallestOf`], the TI mmWave SDK demo's pair); `doppler` cell averaging
    /// along Doppler and the noise floor and range sidelobes along range ([`RangeTest::Off`], the
    /// default).
    pub fn named(name: &str) -> Option<CfarParams> {
        let (kind, range_test) = match name {
            "ca" => (CfarKind::CellAveraging, RangeTest::Both),
            "os" => (CfarKind::OS_DEFAULT, RangeTest::Both),
            "caso" => (CfarKind::CellAveraging, RangeTest::SmallestOf),
            "doppler" => (CfarKind::CellAveraging, RangeTest::Off),
            _ => return None,
        };
        Some(CfarParams {
            kind,
            range_test,
            ..CfarParams::default()
        })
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
/// local maxima and exceed the CFAR threshold along both axes ([`CfarParams::range_test`]).
/// Appends `(k, d)` to `out`; `scratch` holds training cells. `floor` (per range bin, optional)
/// pre-screens: cells below half the threshold over the bin's noise floor are not tested
/// (saves the neighbourhood test on noise; a CFAR noise estimate below half the floor is a
/// rare fluctuation). With [`RangeTest::Off`] the floor is the range test, at the full
/// threshold, and is required; so is `sidelobes`, the range window's sidelobe bound by bin
/// distance ([`super::Window::sidelobe_bound`], circular over its length, at least the map's
/// range bins): a cell must also exceed the threshold over the range sidelobes its Doppler
/// column's other cells are expected to put into it, `Σ_j P(j, d)·S(k − j)` (an incoherent sum
/// of each one's worst case; for real sampling the mirror images' leakage, at least as far
/// away, is not counted). Rows of `map` outside those the front end computes (its range band
/// and the training margin) are zero and count as no source. Without a range window nothing else refuses a strong
/// echo's far sidelobes, which stand above the median over Doppler wherever the thermal noise
/// is below them (a noiseless frame: 35 dB over the floor 140 dB under the echo).
#[allow(clippy::too_many_arguments)]
pub(crate) fn detect(
    map: &[f32],
    n_bins: usize,
    n_dop: usize,
    k_lo: usize,
    k_hi: usize,
    p: &CfarParams,
    floor: Option<&[f32]>,
    sidelobes: Option<&[f32]>,
    scratch: &mut Vec<f32>,
    out: &mut Vec<(usize, usize)>,
) {
    let alpha = 10f64.powf(p.threshold_db / 10.0) as f32;
    let k_hi = k_hi.min(n_bins);
    let floor_only = p.range_test == RangeTest::Off;
    assert!(
        !floor_only || (floor.is_some() && sidelobes.is_some_and(|s| s.len() >= n_bins)),
        "RangeTest::Off tests against the noise floor and the range sidelobes (a bound over at least the map's range bins)"
    );
    let pre_scale = if floor_only { alpha } else { 0.5 * alpha };
    for k in k_lo..k_hi {
        let pre = floor.map_or(0.0, |f| pre_scale * f[k]);
        for d in 0..n_dop {
            let cut = map[k * n_dop + d];
            // (The floor test proper refuses a cell at the threshold, as the window tests do.)
            let below = if floor_only { cut <= pre } else { cut < pre };
            if !(cut > 0.0) || below || !is_local_max(map, n_bins, n_dop, k, d) {
                continue;
            }
            // Range training cells (one-sided at the edges).
            let cells = (p.guard_range + 1)..=(p.guard_range + p.train_range);
            match p.range_test {
                RangeTest::Off => {}
                RangeTest::Both => {
                    scratch.clear();
                    for off in cells {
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
                }
                RangeTest::SmallestOf => {
                    let (mut lo, mut n_lo, mut hi, mut n_hi) = (0.0f64, 0usize, 0.0f64, 0usize);
                    for off in cells {
                        if k >= off {
                            lo += map[(k - off) * n_dop + d] as f64;
                            n_lo += 1;
                        }
                        if k + off < n_bins {
                            hi += map[(k + off) * n_dop + d] as f64;
                            n_hi += 1;
                        }
                    }
                    // One-sided at the edges: the side that has cells.
                    let noise = match (n_lo, n_hi) {
                        (0, 0) => None,
                        (0, _) => Some(hi / n_hi as f64),
                        (_, 0) => Some(lo / n_lo as f64),
                        _ => Some((lo / n_lo as f64).min(hi / n_hi as f64)),
                    };
                    if noise.is_some_and(|z| cut <= alpha * z as f32) {
                        continue;
                    }
                }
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
            if let (true, Some(s)) = (floor_only, sidelobes) {
                let n_s = s.len() as isize;
                let reach: f64 = (0..n_bins)
                    .map(|j| {
                        let m = (k as isize - j as isize).rem_euclid(n_s) as usize;
                        map[j * n_dop + d] as f64 * s[m] as f64
                    })
                    .sum();
                if cut as f64 <= alpha as f64 * reach {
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
                range_test: RangeTest::Both,
                ..Default::default()
            };
            detect(
                &map,
                nb,
                nd,
                0,
                nb,
                &p,
                None,
                None,
                &mut Vec::new(),
                &mut out,
            );
            assert_eq!(out, vec![(30, 5)], "{kind:?}");
        }
    }

    #[test]
    fn a_missing_range_test_reads_as_the_default_detector() {
        let full = serde_json::to_value(CfarParams::default()).unwrap();
        let mut without = full.clone();
        without.as_object_mut().unwrap().remove("range_test");
        let read: CfarParams = serde_json::from_value(without).unwrap();
        assert_eq!(read, CfarParams::default());
        assert_eq!(RangeTest::default(), CfarParams::default().range_test);
    }

    /// `detect` over the whole map with the default parameters and `range_test` (a Hann range
    /// window's sidelobe bound).
    fn detect_with(
        map: &[f32],
        nb: usize,
        nd: usize,
        range_test: RangeTest,
        floor: Option<&[f32]>,
    ) -> Vec<(usize, usize)> {
        let p = CfarParams {
            range_test,
            ..Default::default()
        };
        let mut out = Vec::new();
        let s = super::super::Window::Hann.sidelobe_bound(nb);
        detect(
            map,
            nb,
            nd,
            0,
            nb,
            &p,
            floor,
            Some(&s),
            &mut Vec::new(),
            &mut out,
        );
        out
    }

    /// The floor test's sidelobe bound: with a floor far below a strong echo's far range
    /// sidelobes (a noiseless frame), a cell at half the Hann bound 60 bins from the echo is
    /// refused, and a weak echo 30 dB over the bound (48 bins the other way round the circle)
    /// is kept, as is the strong one.
    #[test]
    fn the_floor_test_refuses_a_strong_echo_s_far_sidelobe_and_keeps_a_weak_echo() {
        let (nb, nd) = (128, 32);
        let s = super::super::Window::Hann.sidelobe_bound(nb);
        let mut map = vec![1e-6f32; nb * nd];
        let p0 = 1e12f64;
        map[20 * nd + 5] = p0 as f32;
        let sidelobe = (0.5 * p0 * s[60] as f64) as f32;
        let weak = (1e3 * p0 * s[48] as f64) as f32;
        map[80 * nd + 5] = sidelobe;
        map[100 * nd + 5] = weak;
        // Both far over the floor (1e-6): the floor test alone would pass them.
        assert!(
            sidelobe > 1e3 * 1e-6 && weak > 1e3 * sidelobe,
            "{sidelobe} {weak}"
        );
        let floor = vec![1e-6f32; nb];
        assert_eq!(
            detect_with(&map, nb, nd, RangeTest::Off, Some(&floor)),
            vec![(20, 5), (100, 5)]
        );
    }

    /// A moving radar's static world: scatterers every 4 range bins in one Doppler column, on
    /// noise of power 1 (floor 1). Every one is 30 dB over the noise; the range window at their
    /// Doppler holds the others.
    /// (range bins, Doppler bins, map, floor, the targets' cells).
    type Ridge = (usize, usize, Vec<f32>, Vec<f32>, Vec<(usize, usize)>);

    fn static_ridge() -> Ridge {
        let (nb, nd) = (96, 32);
        let mut map = vec![1.0f32; nb * nd];
        for (i, m) in map.iter_mut().enumerate() {
            *m += 0.5 * ((i * 7919) % 13) as f32 / 13.0;
        }
        let targets: Vec<(usize, usize)> = (20..76).step_by(4).map(|k| (k, 27)).collect();
        for &(k, d) in &targets {
            map[k * nd + d] = 1000.0;
            // The window's main lobe: one bin either side in range, a quarter of the power.
            map[(k - 1) * nd + d] = 250.0;
            map[(k + 1) * nd + d] = 250.0;
        }
        (nb, nd, map, vec![1.25f32; nb], targets)
    }

    #[test]
    fn a_dense_range_ridge_masks_the_range_window_but_not_the_floor_test() {
        let (nb, nd, map, floor, targets) = static_ridge();
        let run = |range_test| detect_with(&map, nb, nd, range_test, Some(&floor));
        // An interior target's 16 training cells (3..=10 bins off) hold 12 of the ridge's cells
        // (two peaks and four lobes each side): masked.
        assert!(run(RangeTest::Both).is_empty());
        // Smallest-of sees only the ridge's two ends, whose outer side is noise.
        assert_eq!(run(RangeTest::SmallestOf), vec![(20, 27), (72, 27)]);
        assert_eq!(run(RangeTest::Off), targets);
    }

    #[test]
    fn smallest_of_sees_a_target_beside_a_stronger_one() {
        let (nb, nd) = (64, 32);
        let mut map = vec![1.0f32; nb * nd];
        map[30 * nd + 5] = 100.0;
        // A 30 dB stronger target 5 bins further, in the far side's training cells.
        map[35 * nd + 5] = 1e5;
        let run = |range_test| detect_with(&map, nb, nd, range_test, None);
        assert_eq!(run(RangeTest::Both), vec![(35, 5)]);
        assert_eq!(run(RangeTest::SmallestOf), vec![(30, 5), (35, 5)]);
    }

    #[test]
    fn the_floor_test_is_the_full_threshold_and_noise_does_not_pass_it() {
        // 15.8× the floor is the 12 dB threshold: 15 does not pass, 17 does. The map's noise
        // (0.1) is below the floor given, so the Doppler test passes both: only the floor test
        // can refuse the 15.
        let (nb, nd) = (64, 32);
        let mut map = vec![0.1f32; nb * nd];
        map[20 * nd + 5] = 15.0;
        map[40 * nd + 9] = 17.0;
        let out = detect_with(&map, nb, nd, RangeTest::Off, Some(&vec![1.0; nb]));
        assert_eq!(out, vec![(40, 9)]);
    }
}
