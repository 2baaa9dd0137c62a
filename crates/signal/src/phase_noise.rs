//! LO phase noise of the one synthesiser shared by all TX and RX.
//!
//! The beat signal of a path of delay τ carries `φ(t) − φ(t − τ)` (the LO phase at transmit
//! time cancels against the LO at receive time, except for what changed during τ). With
//! `ω(t) = dφ/dt` (rad/s) this is `∫_{t−τ}^{t} ω ≈ τ·ω(t)`, exact for τ ≪ 1/fs: the response
//! `|1 − e^{−j2πfτ}|` differs from `2πfτ` by `1 − sinc(fτ)`, < 1.5 % for f ≤ fs/2 and τ ≤ 40 ns
//! (6 m), 6 % at 73 ns (the paper cfg's 11 m maximum range). So each chirp gets one real
//! sequence `ω_n` common to all receivers and paths, and a path adds `φ_pn = τ·ω_n` — short
//! ranges see almost none (range correlation).
//!
//! `ω_n` is Gaussian with two-sided PSD `S_ω(f) = (2πf)²·L(|f|)` for `|f| < fs/2`, where `L` is
//! the SSB PSD of the settings (linear, rad²/Hz; `L(f) = S_φ,two-sided(f)`, IEEE 1139). It is
//! drawn per chirp by spectral synthesis on an M-point grid (`Δf = fs/M`, M the chirp's sample
//! count rounded up to a multiple of 16): a Hermitian spectrum `X_k = conj(X_{M−k})`, complex
//! Gaussian for `0 < k < M/2` with `E|X_k|² = S_ω(f_k)·Δf`, real at `k = M/2`, zero at DC;
//! `ω_n = Σ_k X_k e^{j2πkn/M}` (rustfft, inverse) is then real with
//! `Var ω_n = Σ_k S_ω(f_k)·Δf ≈ ∫S_ω df`.
//! Offsets above fs/2 are not modelled, nor correlation between chirps (both only matter as
//! `(2πfτ)²·L(f)` at offsets below 1/chirp ≈ 20 kHz, where it is negligible).

use crate::gauss::fill_normals;
use num_complex::Complex64;
use rand::Rng;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// The SSB phase-noise PSD `L(f)` (linear, rad²/Hz) from a `[offset_hz, dbc_per_hz]` table:
/// linear in dB over log10 f, flat below the first point, −20 dB/decade beyond the last.
pub(crate) fn psd_lin(table: &[[f64; 2]], f_hz: f64) -> f64 {
    let f = f_hz.abs();
    let db = match table {
        [] => return 0.0,
        [first, ..] if f <= first[0] => first[1],
        _ => {
            let last = table[table.len() - 1];
            if f >= last[0] {
                last[1] - 20.0 * (f / last[0]).log10()
            } else {
                let i = table.partition_point(|p| p[0] <= f);
                let (a, b) = (table[i - 1], table[i]);
                let x = (f.log10() - a[0].log10()) / (b[0].log10() - a[0].log10());
                a[1] + x * (b[1] - a[1])
            }
        }
    };
    10f64.powf(db / 10.0)
}

/// Per-chirp generator of the LO frequency-noise sequence `ω_n` (rad/s).
#[derive(Clone)]
pub(crate) struct PhaseNoise {
    /// `sqrt(S_ω(f_k)·Δf)` (rad/s) for `k = 0..M`: `E|X_k|²` is its square.
    sigma: Vec<f64>,
    fft: Arc<dyn Fft<f64>>,
    /// Samples needed per chirp.
    len: usize,
}

impl std::fmt::Debug for PhaseNoise {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhaseNoise")
            .field("fft_len", &self.sigma.len())
            .field("len", &self.len)
            .finish()
    }
}

impl PhaseNoise {
    /// Plan for chirps of `len` samples at `fs_hz`.
    pub(crate) fn new(table: &[[f64; 2]], fs_hz: f64, len: usize) -> Self {
        let m = len.max(2).next_multiple_of(16);
        let df = fs_hz / m as f64;
        let sigma = (0..m)
            .map(|k| {
                let kk = if k < m / 2 {
                    k as f64
                } else {
                    k as f64 - m as f64
                };
                let f = kk * df;
                let w = 2.0 * std::f64::consts::PI * f;
                (w * w * psd_lin(table, f) * df).sqrt()
            })
            .collect();
        let fft = FftPlanner::new().plan_fft_inverse(m);
        PhaseNoise { sigma, fft, len }
    }

    /// Expected variance of `ω_n` ((rad/s)²); the tests' check of the PSD integral.
    #[cfg(test)]
    pub(crate) fn omega_variance(&self) -> f64 {
        self.sigma.iter().map(|s| s * s).sum()
    }

    /// FFT length M.
    pub(crate) fn fft_len(&self) -> usize {
        self.sigma.len()
    }

    /// Draw one chirp's `ω_n` into `out[..len]` (M normals: Re and Im of bins 1..M/2, then
    /// bin M/2); `buf`, `normals` and `scratch` are resized as needed.
    pub(crate) fn draw<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        buf: &mut Vec<Complex64>,
        normals: &mut Vec<f32>,
        scratch: &mut Vec<Complex64>,
        out: &mut [f64],
    ) {
        let m = self.sigma.len();
        let half = m / 2;
        normals.resize(m, 0.0);
        fill_normals(rng, normals);
        buf.clear();
        buf.resize(m, Complex64::new(0.0, 0.0));
        // Var(Re) = Var(Im) = σ²/2 so that E|X_k|² = σ².
        let h = std::f64::consts::FRAC_1_SQRT_2;
        for k in 1..half {
            let s = self.sigma[k] * h;
            let x = Complex64::new(s * normals[2 * k - 2] as f64, s * normals[2 * k - 1] as f64);
            buf[k] = x;
            buf[m - k] = x.conj();
        }
        buf[half] = Complex64::new(self.sigma[half] * normals[m - 2] as f64, 0.0);
        scratch.resize(self.fft.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
        self.fft.process_with_scratch(buf, scratch);
        for (o, x) in out.iter_mut().zip(buf.iter()).take(self.len) {
            *o = x.re;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::chirp_rng;

    #[test]
    fn psd_interpolates_in_log_frequency() {
        let t = [[1e4, -80.0], [1e6, -100.0]];
        let db = |f| 10.0 * psd_lin(&t, f).log10();
        assert!((db(1e3) + 80.0).abs() < 1e-9);
        assert!((db(1e5) + 90.0).abs() < 1e-9);
        assert!((db(1e7) + 120.0).abs() < 1e-9);
        assert!((db(-1e5) + 90.0).abs() < 1e-9);
    }

    #[test]
    fn drawn_variance_matches_psd_integral() {
        let t = [[1e5, -90.0], [1e6, -95.0]];
        let fs = 5.5e6;
        let pn = PhaseNoise::new(&t, fs, 300);
        // Numerical ∫_{−fs/2}^{fs/2} (2πf)² L(f) df on a fine grid.
        let n = 200_000;
        let mut integral = 0.0;
        for i in 0..n {
            let f = -fs / 2.0 + (i as f64 + 0.5) * fs / n as f64;
            integral += (2.0 * std::f64::consts::PI * f).powi(2) * psd_lin(&t, f) * fs / n as f64;
        }
        let rel = (pn.omega_variance() - integral).abs() / integral;
        assert!(rel < 0.01, "grid sum vs integral: {rel}");
        let (mut buf, mut scr, mut nrm) = (Vec::new(), Vec::new(), Vec::new());
        let mut out = vec![0.0; 300];
        let mut acc = 0.0;
        let mut cnt = 0usize;
        for k in 0..400 {
            let mut rng = chirp_rng(3, 0, k, 0);
            pn.draw(&mut rng, &mut buf, &mut nrm, &mut scr, &mut out);
            acc += out.iter().map(|x| x * x).sum::<f64>();
            cnt += out.len();
        }
        let measured = acc / cnt as f64;
        let rel = (measured / pn.omega_variance() - 1.0).abs();
        // 400 chirps × ~ (M/2 independent bins) ⇒ a few % standard error.
        assert!(rel < 0.05, "measured {measured} vs {}", pn.omega_variance());
    }
}
