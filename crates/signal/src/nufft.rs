//! Gridding for the many-echo path: a type-1 non-uniform FFT from tone frequencies to the
//! uniform ADC sample grid, with an exponential-of-semicircle (ES) spreading kernel.
//!
//! **Problem.** `s(m) = Σ_p w_p·e^{j2π f_p m}` for integer `m` in `[−n_c, N − 1 − n_c]`, with
//! `f_p` in cycles per sample (any real; only `f_p mod 1` matters since `m` is an integer) and
//! complex weights `w_p`. Direct evaluation costs `P·N`; gridding costs `P·W + Ng·log Ng`.
//!
//! **Method** (Dutt & Rokhlin 1993; Barnett, Magland & af Klinteberg, SIAM J. Sci. Comput. 41
//! (2019) C479, "FINUFFT", whose ES kernel and parameter rules are used here):
//! 1. Fine grid of `Ng ≥ 2N` points on the frequency circle; point `p` sits at
//!    `x_p = Ng·frac(f_p)` (grid units). Spread `b_l = Σ_p w_p·ψ(l − x_p)` over the `W = 8`
//!    grid points nearest `x_p` (periodically), with `ψ(t) = exp(β(√(1 − (2t/W)²) − 1))` for
//!    `|t| ≤ W/2`, `β = 2.30·W` (FINUFFT's choice for upsampling 2).
//! 2. `B(m) = Σ_l b_l·e^{+j2π l m/Ng}` by one inverse FFT of size `Ng` (rustfft, f32).
//! 3. By Poisson summation `Σ_{l∈ℤ} ψ(l − x)·e^{j2π l m/Ng} = Σ_k e^{j2π x (m/Ng − k)}·Ψ̂(m/Ng − k)`,
//!    `Ψ̂(ξ) = ∫ψ(t)·e^{j2π t ξ}dt` (real, even). The `k = 0` term is `e^{j2π f_p m}·Ψ̂(m/Ng)`, so
//!    `s(m) ≈ B(m)/Ψ̂(m/Ng)`; the `k ≠ 0` terms are the aliasing error, ≈ `10^{−(W−1)}` = 1e-7
//!    relative to `Σ|w_p|` for `|m| ≤ Ng/4` (the FINUFFT paper's error rule for ES at σ = 2).
//!    `Ψ̂` is tabulated at construction by composite Simpson quadrature (512 panels).
//!
//! **Kernel evaluation.** Per point the 8 tap weights `ψ(i − W/2 + 1 − δ)`, `δ = frac(x_p)`,
//! come from one degree-[`DEG`] polynomial per tap in `s = 2δ − 1` (Chebyshev interpolation of
//! ψ computed at construction, converted to monomials), evaluated by Estrin's scheme across the
//! 8 taps in one `f32x8`. The unit test bounds the fit error (< 2e-7 of ψ's peak over a fine δ grid).

use crate::fast::round_ne;
use num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::PI;
use std::sync::Arc;
use wide::f32x8;

/// Kernel width (taps), one `f32x8`.
pub(crate) const W: usize = 8;
/// Polynomial degree of each tap's weight in the fractional offset.
pub(crate) const DEG: usize = 7;
/// ES shape parameter `β = 2.30·W` (FINUFFT, upsampling factor 2).
const BETA: f64 = 2.30 * W as f64;

/// The ES kernel `ψ(t)` for `t` in grid units (0 outside `|t| ≤ W/2`).
fn es(t: f64) -> f64 {
    let z = 2.0 * t / W as f64;
    if z.abs() >= 1.0 {
        if z.abs() == 1.0 { (-BETA).exp() } else { 0.0 }
    } else {
        (BETA * ((1.0 - z * z).sqrt() - 1.0)).exp()
    }
}

/// `Ψ̂(ξ) = 2∫_0^{W/2} ψ(t)·cos(2πtξ) dt` by composite Simpson quadrature.
fn es_hat(xi: f64) -> f64 {
    const PANELS: usize = 512;
    let h = 0.5 * W as f64 / PANELS as f64;
    let f = |t: f64| es(t) * (2.0 * PI * t * xi).cos();
    let mut s = f(0.0) + f(0.5 * W as f64);
    for i in 1..PANELS {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    2.0 * s * h / 3.0
}

/// Smallest `n ≥ min` whose only prime factors are 2, 3 and 5 (fast FFT sizes).
pub(crate) fn smooth_size(min: usize) -> usize {
    let mut n = min.max(1);
    loop {
        let mut k = n;
        for p in [2, 3, 5] {
            while k.is_multiple_of(p) {
                k /= p;
            }
        }
        if k == 1 {
            return n;
        }
        n += 1;
    }
}

/// Gridding plan for one output length (one chirp's `n_pre + n_adc` samples).
#[derive(Clone)]
pub(crate) struct Gridder {
    /// Output samples N.
    pub n_out: usize,
    /// Centre sample `n_c = N/2`: output `n` is `m = n − n_c`.
    pub centre: usize,
    /// Fine-grid size `Ng` (smooth, ≥ 2N).
    pub ng: usize,
    /// Polynomial coefficients, highest degree first: `coef[k]` holds the 8 taps' coefficient of
    /// `s^{DEG−k}`.
    coef: [f32x8; DEG + 1],
    /// `1/Ψ̂((n − n_c)/Ng)` for `n` in `0..N`.
    pub deconv: Vec<f32>,
    fft: Arc<dyn Fft<f32>>,
}

impl std::fmt::Debug for Gridder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gridder")
            .field("n_out", &self.n_out)
            .field("ng", &self.ng)
            .finish()
    }
}

impl Gridder {
    /// Plan for `n_out` output samples.
    pub(crate) fn new(n_out: usize) -> Gridder {
        let ng = smooth_size((2 * n_out).max(2 * W));
        let centre = n_out / 2;
        let deconv = (0..n_out)
            .map(|n| (1.0 / es_hat((n as f64 - centre as f64) / ng as f64)) as f32)
            .collect();
        // Chebyshev interpolation of each tap on s ∈ [−1, 1] (δ = (s + 1)/2), then conversion
        // of the Chebyshev series to monomials in s.
        let nodes: Vec<f64> = (0..=DEG)
            .map(|k| (PI * (2 * k + 1) as f64 / (2 * (DEG + 1)) as f64).cos())
            .collect();
        let mut mono = [[0.0f64; W]; DEG + 1]; // mono[j][tap]: coefficient of s^j
        for tap in 0..W {
            let vals: Vec<f64> = nodes
                .iter()
                .map(|&s| es(tap as f64 - (W / 2) as f64 + 1.0 - 0.5 * (s + 1.0)))
                .collect();
            // Chebyshev coefficients a_j = (2/(D+1)) Σ_k f(s_k) T_j(s_k) (a_0 halved).
            let mut cheb = [0.0f64; DEG + 1];
            for (j, a) in cheb.iter_mut().enumerate() {
                let sum: f64 = (0..=DEG)
                    .map(|k| {
                        vals[k] * (PI * (j * (2 * k + 1)) as f64 / (2 * (DEG + 1)) as f64).cos()
                    })
                    .sum();
                *a = sum * 2.0 / (DEG + 1) as f64 * if j == 0 { 0.5 } else { 1.0 };
            }
            // T_j as monomials by T_{j+1} = 2s·T_j − T_{j−1}.
            let mut t_prev = [0.0f64; DEG + 1];
            let mut t_cur = [0.0f64; DEG + 1];
            t_prev[0] = 1.0; // T_0
            t_cur[1] = 1.0; // T_1
            for (i, m) in mono.iter_mut().enumerate() {
                m[tap] += cheb[0] * t_prev[i];
            }
            for (j, &a) in cheb.iter().enumerate().skip(1) {
                for (i, m) in mono.iter_mut().enumerate() {
                    m[tap] += a * t_cur[i];
                }
                if j < DEG {
                    let mut next = [0.0f64; DEG + 1];
                    for i in 0..=DEG {
                        next[i] = -t_prev[i] + if i > 0 { 2.0 * t_cur[i - 1] } else { 0.0 };
                    }
                    t_prev = t_cur;
                    t_cur = next;
                }
            }
        }
        let coef = std::array::from_fn(|k| {
            let j = DEG - k;
            f32x8::new(std::array::from_fn(|tap| mono[j][tap] as f32))
        });
        let fft = FftPlanner::new().plan_fft_inverse(ng);
        Gridder {
            n_out,
            centre,
            ng,
            coef,
            deconv,
            fft,
        }
    }

    /// Scratch length the FFT needs.
    pub(crate) fn fft_scratch_len(&self) -> usize {
        self.fft.get_inplace_scratch_len()
    }

    /// Length of a padded spreading buffer: grid index `l` is stored at `l + W/2 − 1`.
    pub(crate) fn padded_len(&self) -> usize {
        self.ng + W - 1
    }

    /// Position of frequency `f_cyc` (cycles/sample): first padded index and the 8 tap weights.
    #[inline(always)]
    pub(crate) fn taps(&self, f_cyc: f64) -> (usize, f32x8) {
        // frac(f) without libm `floor` (a call on baseline x86-64): reduce to [−½, ½] by the
        // rounding trick, shift negatives by one turn, truncate (exact for x ≥ 0).
        let r = f_cyc - round_ne(f_cyc);
        let x = (if r < 0.0 { r + 1.0 } else { r }) * self.ng as f64;
        let mut i0 = x as usize;
        let delta = x - i0 as f64;
        if i0 >= self.ng {
            i0 -= self.ng;
        }
        let s = f32x8::splat((2.0 * delta - 1.0) as f32);
        // Estrin's scheme for the degree-7 polynomial (coef[k] is the s^{7−k} coefficient):
        // `(c0 + c1 s) + s²(c2 + c3 s) + s⁴((c4 + c5 s) + s²(c6 + c7 s))` — three dependent
        // multiply-add levels instead of Horner's seven (the taps are latency-bound).
        const _: () = assert!(DEG == 7);
        let c = &self.coef;
        let s2 = s * s;
        let s4 = s2 * s2;
        let p01 = c[7] + c[6] * s;
        let p23 = c[5] + c[4] * s;
        let p45 = c[3] + c[2] * s;
        let p67 = c[1] + c[0] * s;
        let p = (p01 + s2 * p23) + s4 * (p45 + s2 * p67);
        (i0, p)
    }

    /// Fold a padded buffer pair (re, im) onto the periodic grid as complex samples in `out`
    /// (`ng` long), then inverse-FFT it in place.
    pub(crate) fn fold_fft(
        &self,
        re: &[f32],
        im: &[f32],
        out: &mut [Complex32],
        scratch: &mut [Complex32],
    ) {
        let ng = self.ng;
        let lead = W / 2 - 1;
        for (l, o) in out[..ng].iter_mut().enumerate() {
            *o = Complex32::new(re[l + lead], im[l + lead]);
        }
        for j in 0..lead {
            out[ng - lead + j] += Complex32::new(re[j], im[j]);
        }
        for j in ng + lead..self.padded_len() {
            out[j - lead - ng] += Complex32::new(re[j], im[j]);
        }
        self.fft.process_with_scratch(&mut out[..ng], scratch);
    }

    /// FFT bin holding output sample `n` (`m = n − n_c` mod `Ng`; the many-echo path splits
    /// this into two ranges instead).
    #[cfg(test)]
    pub(crate) fn bin(&self, n: usize) -> usize {
        (n + self.ng - self.centre) % self.ng
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tap_polynomials_fit_the_kernel() {
        let g = Gridder::new(284);
        let mut worst = 0.0f64;
        for k in 0..=4000 {
            let delta = k as f64 / 4000.0 * 0.999_999;
            let f = (100.0 + delta) / g.ng as f64;
            let (i0, w) = g.taps(f);
            assert_eq!(i0, 100);
            for (tap, &v) in w.to_array().iter().enumerate() {
                let exact = es(tap as f64 - (W / 2) as f64 + 1.0 - delta);
                worst = worst.max((v as f64 - exact).abs());
            }
        }
        assert!(worst < 2e-7, "{worst}");
    }

    #[test]
    fn single_tones_match_direct_sum() {
        let g = Gridder::new(284);
        let lp = g.padded_len();
        let mut worst = 0.0f64;
        for (q, &f) in [0.0, 0.123_456_7, 0.5, 0.999_999_9, -0.31, 7.77]
            .iter()
            .enumerate()
        {
            let (mut re, mut im) = (vec![0.0f32; lp], vec![0.0f32; lp]);
            let (i0, w) = g.taps(f);
            let phase = 0.3 * q as f64;
            let (wr, wi) = (phase.cos() as f32, phase.sin() as f32);
            let wa = w.to_array();
            for t in 0..W {
                re[i0 + t] += wa[t] * wr;
                im[i0 + t] += wa[t] * wi;
            }
            let mut out = vec![Complex32::new(0.0, 0.0); g.ng];
            let mut scr = vec![Complex32::new(0.0, 0.0); g.fft_scratch_len()];
            g.fold_fft(&re, &im, &mut out, &mut scr);
            for n in 0..g.n_out {
                let v = out[g.bin(n)] * g.deconv[n];
                let m = n as f64 - g.centre as f64;
                let ph = 2.0 * PI * f * m + phase;
                let e =
                    ((v.re as f64 - ph.cos()).powi(2) + (v.im as f64 - ph.sin()).powi(2)).sqrt();
                worst = worst.max(e);
            }
        }
        assert!(worst < 1e-6, "{worst}");
    }
}
