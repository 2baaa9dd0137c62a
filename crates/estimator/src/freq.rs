//! Single-tone frequency estimators on slow-time series: the DTFT, Quinn's second estimator,
//! Aboutanios–Mulgrew, and a Newton-refined ML fit of a tone with linear frequency drift
//! observed at arbitrary (TDM) sample times.
//!
//! Frequencies of uniform series are in cycles/sample; `ml_chirp_fit` works in Hz and seconds.

use num_complex::Complex64;
use std::f64::consts::PI;

/// `X(f) = Σ_n y_n·e^{−j2πfn}` (f in cycles/sample), by a phasor recurrence.
pub(crate) fn dtft(y: &[Complex64], f: f64) -> Complex64 {
    let step = Complex64::from_polar(1.0, -2.0 * PI * f);
    let mut e = Complex64::new(1.0, 0.0);
    let mut acc = Complex64::default();
    for (n, &v) in y.iter().enumerate() {
        if n % 64 == 0 {
            e = Complex64::from_polar(1.0, -2.0 * PI * f * n as f64);
        }
        acc += v * e;
        e *= step;
    }
    acc
}

/// Quinn's `τ(x) = ¼·ln(3x² + 6x + 1) − (√6/24)·ln((x + 1 − √(2/3))/(x + 1 + √(2/3)))`.
fn quinn_tau(x: f64) -> f64 {
    let r = (2.0f64 / 3.0).sqrt();
    0.25 * (3.0 * x * x + 6.0 * x + 1.0).ln()
        - (6.0f64.sqrt() / 24.0) * ((x + 1.0 - r) / (x + 1.0 + r)).ln()
}

/// Quinn's second estimator (B. G. Quinn, IEEE Trans. Signal Processing 45(3), 1997; docs/PHYSICS.md §6) from rectangular-window DFT bins
/// `X−1, X0, X+1` around the peak: `α± = Re(X±1/X0)`, `δ+ = −α+/(1 − α+)`,
/// `δ− = α−/(1 − α−)`, `δ = (δ+ + δ−)/2 + τ(δ+²) − τ(δ−²)`. Returns δ in bins, clamped to ±½.
pub(crate) fn quinn2(xm1: Complex64, x0: Complex64, xp1: Complex64) -> f64 {
    if !(x0.norm_sqr() > 0.0) {
        return 0.0;
    }
    let ap = (xp1 / x0).re;
    let am = (xm1 / x0).re;
    let dp = -ap / (1.0 - ap);
    let dm = am / (1.0 - am);
    let d = (dp + dm) / 2.0 + quinn_tau(dp * dp) - quinn_tau(dm * dm);
    if d.is_finite() {
        d.clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// Divide a slow-time series by its smooth amplitude envelope, in place: the least-squares
/// quadratic `â(n) = c₀ + c₁x + c₂x²` (x = 2n/(N−1) − 1) fitted to `|y_n|`, `y_n ← y_n·ā/â(n)`
/// (ā the mean of â, so the scale is kept). Range migration moves a point across its range
/// bin during a frame (v_r·L·T ≈ 0.5 bin at 0.5 m/s in the paper configuration), so the
/// windowed range cell's amplitude changes along slow time; a DFT-ratio interpolator that
/// assumes a constant-amplitude tone (Quinn-2) is then biased to first order in the envelope
/// slope (a linear ±15 % ramp: up to 4·10⁻³ bin at N = 182,
/// `tests::flattening_removes_the_envelope_bias`),
/// while a tone with the envelope divided out is a pure tone again (phase untouched). The noise
/// is scaled by ā/â(n): its mean variance grows by `mean(ā²/â²) ≈ 1 + 3·var(â)/ā²` (second
/// order in the envelope's relative variation; +2 % at a linear ±15 % ramp).
/// Returns `false`, leaving `y` unchanged, when the fit is not positive over the frame
/// (noise-dominated series): there is no envelope to divide out.
pub(crate) fn flatten_envelope(y: &mut [Complex64]) -> bool {
    let n = y.len();
    if n < 3 {
        return false;
    }
    let x = |i: usize| 2.0 * i as f64 / (n - 1) as f64 - 1.0;
    // Normal equations of the quadratic LS fit (3 × 3, symmetric).
    let (mut s, mut b) = ([0.0f64; 5], [0.0f64; 3]);
    for (i, v) in y.iter().enumerate() {
        let (xi, a) = (x(i), v.norm());
        let mut p = 1.0;
        for sk in s.iter_mut() {
            *sk += p;
            p *= xi;
        }
        b[0] += a;
        b[1] += a * xi;
        b[2] += a * xi * xi;
    }
    let m = nalgebra::Matrix3::new(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
    let Some(c) = m.try_inverse().map(|inv| inv * nalgebra::Vector3::from(b)) else {
        return false;
    };
    let env: Vec<f64> = (0..n)
        .map(|i| c[0] + c[1] * x(i) + c[2] * x(i) * x(i))
        .collect();
    let mean = env.iter().sum::<f64>() / n as f64;
    if !(mean > 0.0) || env.iter().any(|e| !(*e > 0.1 * mean)) {
        return false;
    }
    for (v, e) in y.iter_mut().zip(&env) {
        *v *= mean / e;
    }
    true
}

/// Aboutanios–Mulgrew (2005) interpolation about integer bin `k` of an `N`-point series:
/// `δ ← δ + ½·Re[(X(k+δ+½) + X(k+δ−½))/(X(k+δ+½) − X(k+δ−½))]`, `iterations` times.
/// Returns the frequency `(k + δ)/N` in cycles/sample.
pub(crate) fn aboutanios_mulgrew(y: &[Complex64], k: f64, iterations: usize) -> f64 {
    let n = y.len() as f64;
    if n < 2.0 {
        return k / n.max(1.0);
    }
    let mut delta = 0.0;
    for _ in 0..iterations {
        let xp = dtft(y, (k + delta + 0.5) / n);
        let xm = dtft(y, (k + delta - 0.5) / n);
        let den = xp - xm;
        if !(den.norm_sqr() > 0.0) {
            break;
        }
        let h = 0.5 * ((xp + xm) / den).re;
        if !h.is_finite() {
            break;
        }
        delta = (delta + h).clamp(-1.0, 1.0);
    }
    (k + delta) / n
}

/// One sample of a slow-time series at time `t_s` (centred on the frame, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedSample {
    /// Sample time (s), preferably centred so that Σt ≈ 0.
    pub t_s: f64,
    /// Complex value.
    pub y: Complex64,
}

/// Result of [`ml_chirp_fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChirpFit {
    /// Frequency at t = 0 (Hz).
    pub freq_hz: f64,
    /// Frequency drift (Hz/s): the instantaneous frequency is `freq_hz + drift·t`.
    pub drift_hz_per_s: f64,
    /// Complex amplitude `S/n` at the optimum.
    pub amplitude: Complex64,
    /// Mean residual power `Σ|y − A·e^{jψ}|²/n` (noise power estimate).
    pub residual_power: f64,
}

#[inline]
fn chirp_sums(s: &[TimedSample], f: f64, b: f64) -> [Complex64; 6] {
    // S, S_f, S_b, S_ff, S_fb, S_bb for ψ(t) = 2π(f·t + ½·b·t²), e = y·e^{−jψ}.
    let mut acc = [Complex64::default(); 6];
    for p in s {
        let t = p.t_s;
        let e = p.y * Complex64::from_polar(1.0, -2.0 * PI * (f * t + 0.5 * b * t * t));
        let a = -2.0 * PI * t; // ∂(−ψ)/∂f
        let c = -PI * t * t; // ∂(−ψ)/∂b
        let j = Complex64::new(0.0, 1.0);
        acc[0] += e;
        acc[1] += j * a * e;
        acc[2] += j * c * e;
        acc[3] -= a * a * e;
        acc[4] -= a * c * e;
        acc[5] -= c * c * e;
    }
    acc
}

/// ML fit of `y(t) = A·e^{j2π(f·t + ½·b·t²)}` + white noise: maximise the periodogram
/// `P(f, b) = |Σ y_n e^{−jψ(t_n)}|²` by Newton steps from `(f0_hz, 0)`, with
/// `∂P = 2Re(S'S*)`, `∂²P = 2Re(S''S*) + 2Re(S'_a S'_b*)`. With `fit_drift = false`, b = 0
/// (the plain periodogram maximum). Steps are limited to `max_step_hz` in f.
pub(crate) fn ml_chirp_fit(
    s: &[TimedSample],
    f0_hz: f64,
    max_step_hz: f64,
    fit_drift: bool,
) -> ChirpFit {
    let (mut f, mut b) = (f0_hz, 0.0);
    let span = s.iter().map(|p| p.t_s.abs()).fold(0.0, f64::max).max(1e-12);
    for _ in 0..20 {
        let a = chirp_sums(s, f, b);
        let s0c = a[0].conj();
        let gf = 2.0 * (a[1] * s0c).re;
        let gb = 2.0 * (a[2] * s0c).re;
        let hff = 2.0 * (a[3] * s0c).re + 2.0 * a[1].norm_sqr();
        let hfb = 2.0 * (a[4] * s0c).re + 2.0 * (a[1] * a[2].conj()).re;
        let hbb = 2.0 * (a[5] * s0c).re + 2.0 * a[2].norm_sqr();
        let (df, db) = if fit_drift {
            let det = hff * hbb - hfb * hfb;
            if hff < 0.0 && det > 0.0 {
                ((-gf * hbb + gb * hfb) / det, (-hff * gb + hfb * gf) / det)
            } else if hff < 0.0 {
                (-gf / hff, 0.0)
            } else {
                (gf.signum() * max_step_hz * 0.25, 0.0)
            }
        } else if hff < 0.0 {
            (-gf / hff, 0.0)
        } else {
            (gf.signum() * max_step_hz * 0.25, 0.0)
        };
        if !df.is_finite() || !db.is_finite() {
            break;
        }
        let mut df = df.clamp(-max_step_hz, max_step_hz);
        let mut db = db.clamp(-max_step_hz / span, max_step_hz / span);
        // Backtracking: accept a step only if the periodogram does not decrease.
        let p0 = a[0].norm_sqr();
        let mut accepted = false;
        for _ in 0..30 {
            if chirp_sums(s, f + df, b + db)[0].norm_sqr() >= p0 {
                accepted = true;
                break;
            }
            df *= 0.5;
            db *= 0.5;
        }
        if !accepted {
            break;
        }
        f += df;
        b += db;
        if df.abs() * span < 1e-10 && (db * span * span).abs() < 1e-10 {
            break;
        }
    }
    let n = s.len().max(1) as f64;
    let amp = chirp_sums(s, f, b)[0] / n;
    let mut res = 0.0;
    for p in s {
        let t = p.t_s;
        let m = amp * Complex64::from_polar(1.0, 2.0 * PI * (f * t + 0.5 * b * t * t));
        res += (p.y - m).norm_sqr();
    }
    ChirpFit {
        freq_hz: f,
        drift_hz_per_s: b,
        amplitude: amp,
        residual_power: res / n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn tone(n: usize, f: f64, phase: f64) -> Vec<Complex64> {
        (0..n)
            .map(|i| Complex64::from_polar(1.0, 2.0 * PI * f * i as f64 + phase))
            .collect()
    }

    fn bins(y: &[Complex64], k: i64) -> (Complex64, Complex64, Complex64) {
        let n = y.len() as f64;
        (
            dtft(y, (k - 1) as f64 / n),
            dtft(y, k as f64 / n),
            dtft(y, (k + 1) as f64 / n),
        )
    }

    proptest! {
        /// Noise-free, both interpolators recover the fractional bin of one tone.
        #[test]
        fn interpolators_recover_a_tone(delta in -0.49f64..0.49, k in 5i64..170, ph in 0.0f64..std::f64::consts::TAU) {
            let n = 182;
            let y = tone(n, (k as f64 + delta) / n as f64, ph);
            let (a, b, c) = bins(&y, k);
            let dq = quinn2(a, b, c);
            prop_assert!((dq - delta).abs() < 2e-3, "quinn {} vs {}", dq, delta);
            let fam = aboutanios_mulgrew(&y, k as f64, 2) * n as f64 - k as f64;
            prop_assert!((fam - delta).abs() < 1e-6, "A&M {} vs {}", fam, delta);
        }
    }

    /// Quinn-2's RMSE over the single-tone CRB, fractional bin uniform in (−½, ½), N = 182,
    /// 10 dB per sample, 4000 seeded trials: the figure `doppler::QUINN_EFFICIENCY` uses.
    #[test]
    fn quinn2_efficiency() {
        use rand::{RngExt, SeedableRng};
        use rand_distr::{Distribution, StandardNormal};
        let (n, rho) = (182usize, 10.0f64);
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        let sd = (0.5 / rho).sqrt();
        let (mut se, trials) = (0.0, 4000);
        for _ in 0..trials {
            let delta: f64 = rng.random_range(-0.5..0.5);
            let k = 40i64;
            let f = (k as f64 + delta) / n as f64;
            let mut y = tone(n, f, rng.random_range(0.0..std::f64::consts::TAU));
            for v in y.iter_mut() {
                let a: f64 = StandardNormal.sample(&mut rng);
                let b: f64 = StandardNormal.sample(&mut rng);
                *v += Complex64::new(sd * a, sd * b);
            }
            // As `quinn_radial_velocity`: move to the local maximum, then interpolate.
            let mut kk = k;
            let (a, b, c) = bins(&y, kk);
            if a.norm_sqr() > b.norm_sqr() && a.norm_sqr() >= c.norm_sqr() {
                kk -= 1;
            } else if c.norm_sqr() > b.norm_sqr() {
                kk += 1;
            }
            let (a, b, c) = bins(&y, kk);
            let est = (kk as f64 + quinn2(a, b, c)) / n as f64;
            se += (est - f).powi(2);
        }
        let nn = n as f64;
        let crb = (6.0 / ((2.0 * PI).powi(2) * rho * nn * (nn * nn - 1.0))).sqrt();
        let ratio = (se / trials as f64).sqrt() / crb;
        eprintln!("Quinn-2 RMSE/CRB = {ratio:.3}");
        // 4000 trials: the ratio's sampling error is ≈ 1/√(2·4000) ≈ 1.1 %.
        assert!(
            (ratio - crate::methods::doppler::QUINN_EFFICIENCY).abs() < 0.06,
            "{ratio}"
        );
    }

    /// A tone with a linear ±15 % amplitude ramp (range migration): Quinn-2 is off by up to
    /// 4·10⁻³ bin (first order in the slope); after `flatten_envelope` it is off by what it is
    /// on the constant-amplitude tone (Quinn-2's own noiseless error, ≤ 4·10⁻⁵ bin), to 10⁻⁹.
    #[test]
    fn flattening_removes_the_envelope_bias() {
        let n = 182;
        let mut worst = (0.0f64, 0.0f64);
        for i in 0..21 {
            let delta = -0.5 + i as f64 / 20.0;
            let k = 20i64;
            let f = (k as f64 + delta) / n as f64;
            let mut y: Vec<Complex64> = tone(n, f, 0.4)
                .into_iter()
                .enumerate()
                .map(|(j, v)| v * (1.0 + 0.3 * (j as f64 / n as f64 - 0.5)))
                .collect();
            let est = |y: &[Complex64]| {
                let mut kk = k;
                let (a, b, c) = bins(y, kk);
                if a.norm_sqr() > b.norm_sqr() && a.norm_sqr() >= c.norm_sqr() {
                    kk -= 1;
                } else if c.norm_sqr() > b.norm_sqr() {
                    kk += 1;
                }
                let (a, b, c) = bins(y, kk);
                kk as f64 + quinn2(a, b, c) - (k as f64 + delta)
            };
            let raw = est(&y);
            assert!(flatten_envelope(&mut y));
            let pure = est(&tone(n, f, 0.4));
            worst = (worst.0.max(raw.abs()), worst.1.max((est(&y) - pure).abs()));
        }
        assert!(worst.0 > 2e-3, "{worst:?}");
        assert!(worst.1 < 1e-9, "{worst:?}");
    }

    #[test]
    fn chirp_fit_recovers_frequency_and_drift_at_tdm_times() {
        // Three interleaved slots per 216 µs loop, 182 loops, centred times.
        let t_loop = 216e-6;
        let (f_true, b_true) = (-1234.5, 400.0); // ≈ 16 Hz of drift over the frame
        let mut s = Vec::new();
        for l in 0..182 {
            for c in 0..3 {
                let t = (l as f64 - 90.5) * t_loop + c as f64 * 72e-6;
                let amp = 1.0 + 0.3 * (l as f64 / 182.0); // amplitude modulation does not bias ML
                s.push(TimedSample {
                    t_s: t,
                    y: Complex64::from_polar(
                        amp,
                        2.0 * PI * (f_true * t + 0.5 * b_true * t * t) + 0.3,
                    ),
                });
            }
        }
        let fit = ml_chirp_fit(&s, f_true + 8.0, 12.0, true); // within the mainlobe (bin = 25.4 Hz)
        assert!((fit.freq_hz - f_true).abs() < 1e-6, "{}", fit.freq_hz);
        assert!((fit.freq_hz - f_true).abs() < 1e-6, "{}", fit.freq_hz);
        assert!(
            (fit.drift_hz_per_s - b_true).abs() < 1e-3,
            "{}",
            fit.drift_hz_per_s
        );
    }
}
