//! Robust statistics: median, MAD, percentile, and a true mode by Gaussian KDE (binned
//! density for the start, mean-shift on the raw samples for the end).

use crate::estimate::Histogram;

/// Median of finite values (`None` if empty). Reorders a copy.
pub(crate) fn median(x: &[f64]) -> Option<f64> {
    percentile(x, 50.0)
}

/// The `q`-th percentile (0–100) of finite values, linear interpolation between order
/// statistics (`None` if empty).
pub(crate) fn percentile(x: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = x.iter().copied().filter(|a| a.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let pos = (q.clamp(0.0, 100.0) / 100.0) * (v.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(v.len() - 1);
    Some(v[i] + (v[j] - v[i]) * (pos - i as f64))
}

/// The `q`-th percentile of an ascending, finite, non-empty slice (linear interpolation).
pub(crate) fn sorted_percentile(v: &[f64], q: f64) -> f64 {
    let pos = (q.clamp(0.0, 100.0) / 100.0) * (v.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(v.len() - 1);
    v[i] + (v[j] - v[i]) * (pos - i as f64)
}

/// Median absolute deviation about `centre`, scaled by 1.4826 (σ of a Gaussian).
pub(crate) fn mad_sigma(x: &[f64], centre: f64) -> Option<f64> {
    let d: Vec<f64> = x.iter().map(|a| (a - centre).abs()).collect();
    median(&d).map(|m| 1.4826 * m)
}

/// Silverman's rule `h = 0.9·min(σ, IQR/1.34)·n^(−1/5)`, floored at `h_min`.
pub(crate) fn silverman_bandwidth(x: &[f64], h_min: f64) -> f64 {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    let sd = (x.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / n).sqrt();
    let mut v: Vec<f64> = x.iter().copied().filter(|a| a.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let iqr = if v.is_empty() {
        0.0
    } else {
        sorted_percentile(&v, 75.0) - sorted_percentile(&v, 25.0)
    };
    let s = if iqr > 0.0 { sd.min(iqr / 1.34) } else { sd };
    (0.9 * s * n.powf(-0.2)).max(h_min)
}

/// The mode of the Gaussian kernel density `Σ w_i·N(x; x_i, h²)`: the densest bin of a
/// binned KDE (bin h/4 over the 1st–99th percentile range, at most 4096 bins), then
/// mean-shift on the raw samples to convergence. Returns `None` for no finite sample.
pub(crate) fn kde_mode(x: &[f64], w: Option<&[f64]>, h: f64) -> Option<f64> {
    let pairs: Vec<(f64, f64)> = x
        .iter()
        .enumerate()
        .map(|(i, &a)| (a, w.map_or(1.0, |w| w[i])))
        .filter(|(a, wi)| a.is_finite() && wi.is_finite() && *wi > 0.0)
        .collect();
    if pairs.is_empty() || !(h > 0.0) {
        return None;
    }
    let mut xs: Vec<f64> = pairs.iter().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    let lo = sorted_percentile(&xs, 1.0);
    let hi = sorted_percentile(&xs, 99.0);
    let width = (h / 4.0).max((hi - lo) / 4096.0).max(f64::MIN_POSITIVE);
    let nb = (((hi - lo) / width).ceil() as usize + 1).min(4097);
    let mut hist = vec![0.0; nb];
    for &(a, wi) in &pairs {
        if a >= lo && a <= hi {
            let b = (((a - lo) / width) as usize).min(nb - 1);
            hist[b] += wi;
        }
    }
    // Smooth with the Gaussian kernel (±3h).
    let reach = ((3.0 * h / width).ceil() as usize).min(nb);
    let kern: Vec<f64> = (0..=reach)
        .map(|i| (-0.5 * (i as f64 * width / h).powi(2)).exp())
        .collect();
    let mut best = (0usize, -1.0);
    for b in 0..nb {
        if hist[b] == 0.0 && reach == 0 {
            continue;
        }
        let mut dsum = 0.0;
        let a = b.saturating_sub(reach);
        let e = (b + reach).min(nb - 1);
        for (j, &hj) in hist.iter().enumerate().take(e + 1).skip(a) {
            dsum += hj * kern[j.abs_diff(b)];
        }
        if dsum > best.1 {
            best = (b, dsum);
        }
    }
    let mut m = lo + (best.0 as f64 + 0.5) * width;
    // Mean-shift over the samples within ±4h of the current estimate (sorted once), to
    // 1e-6·h or 30 steps (the binned start is already within h/8).
    let mut sorted = pairs;
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for _ in 0..30 {
        let a = sorted.partition_point(|p| p.0 < m - 4.0 * h);
        let b = sorted.partition_point(|p| p.0 <= m + 4.0 * h);
        let (mut num, mut den) = (0.0, 0.0);
        for &(x, wi) in &sorted[a..b] {
            let u = (x - m) / h;
            let k = wi * (-0.5 * u * u).exp();
            num += k * x;
            den += k;
        }
        if !(den > 0.0) {
            break;
        }
        let next = num / den;
        let done = (next - m).abs() < 1e-6 * h;
        m = next;
        if done {
            break;
        }
    }
    m.is_finite().then_some(m)
}

/// Histogram of `x` with `n` bins over `[lo, hi)` (values outside are dropped).
pub(crate) fn histogram(x: &[f64], lo: f64, hi: f64, n: usize) -> Histogram {
    let n = n.max(1);
    let width = ((hi - lo) / n as f64).max(f64::MIN_POSITIVE);
    let mut counts = vec![0.0; n];
    for &a in x {
        if a.is_finite() && a >= lo && a < hi {
            counts[(((a - lo) / width) as usize).min(n - 1)] += 1.0;
        }
    }
    Histogram {
        start: lo,
        bin_width: width,
        counts,
    }
}

/// Circular mode of angles (rad) by a von-Mises-like kernel of width `h` (rad), evaluated at
/// each sample then refined by circular mean-shift. Returns an angle in (−π, π].
pub(crate) fn circular_mode(a: &[f64], w: &[f64], h: f64) -> Option<f64> {
    if a.is_empty() || !(h > 0.0) {
        return None;
    }
    let kern = |d: f64| (((d.cos()) - 1.0) / (h * h)).exp();
    let dens = |m: f64| {
        a.iter()
            .zip(w)
            .map(|(&x, &wi)| wi * kern(x - m))
            .sum::<f64>()
    };
    let mut best = (a[0], f64::NEG_INFINITY);
    for &x in a {
        let d = dens(x);
        if d > best.1 {
            best = (x, d);
        }
    }
    let mut m = best.0;
    for _ in 0..100 {
        let (mut s, mut c) = (0.0, 0.0);
        for (&x, &wi) in a.iter().zip(w) {
            let k = wi * kern(x - m);
            s += k * x.sin();
            c += k * x.cos();
        }
        if s == 0.0 && c == 0.0 {
            break;
        }
        let next = s.atan2(c);
        let diff = (next - m).sin().abs();
        m = next;
        if diff < 1e-14 {
            break;
        }
    }
    m.is_finite().then_some(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_ignores_outliers_and_finds_the_densest_cluster() {
        let mut x: Vec<f64> = (0..50)
            .map(|i| 1.0 + 1e-4 * ((i as f64) * 0.37).sin())
            .collect();
        x.extend((0..30).map(|i| 2.0 + 0.3 * i as f64));
        let m = kde_mode(&x, None, 1e-3).unwrap();
        assert!((m - 1.0).abs() < 1e-4, "{m}");
        assert!((median(&[3.0, 1.0, 2.0]).unwrap() - 2.0).abs() < 1e-15);
        assert!((percentile(&[0.0, 10.0], 95.0).unwrap() - 9.5).abs() < 1e-12);
    }

    #[test]
    fn circular_mode_wraps() {
        let a = [3.1, -3.1, 3.12, 0.5];
        let m = circular_mode(&a, &[1.0; 4], 0.05).unwrap();
        assert!(m.cos() < -0.999, "{m}");
    }
}
