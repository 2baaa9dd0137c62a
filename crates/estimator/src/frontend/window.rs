//! Window functions for the range and Doppler FFTs, and the magnitude interpolators that
//! belong to them.

use serde::{Deserialize, Serialize};

/// A real, symmetric FFT window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Window {
    /// All ones (the ML periodogram; −13 dB sidelobes).
    Rectangular,
    /// Periodic Hann `w[n] = ½(1 − cos(2πn/N))` (−31 dB sidelobes, mainlobe ±2 bins).
    Hann,
}

impl Window {
    /// Fill `out` with the window's coefficients.
    pub fn fill(self, out: &mut [f32]) {
        let n = out.len() as f64;
        for (i, w) in out.iter_mut().enumerate() {
            *w = match self {
                Window::Rectangular => 1.0,
                Window::Hann => {
                    (0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n).cos()) as f32
                }
            };
        }
    }

    /// The coefficients as a new vector.
    pub fn coefficients(self, n: usize) -> Vec<f32> {
        let mut v = vec![0.0; n];
        self.fill(&mut v);
        v
    }

    /// Fractional-bin offset of a single tone from magnitudes `m_lo, m0, m_hi` at bins
    /// k−1, k, k+1 (k the local maximum), in bins, in [−0.5, 0.5].
    ///
    /// Rectangular: `δ = ±α/(1+α)`; Hann (Grandke 1983): `δ = ±(2α − 1)/(α + 1)`, with α the
    /// ratio of the larger neighbour to the peak (exact for one tone, far from other tones).
    pub fn interpolate_peak(self, m_lo: f64, m0: f64, m_hi: f64) -> f64 {
        if !(m0 > 0.0) || !m_lo.is_finite() || !m_hi.is_finite() {
            return 0.0;
        }
        let (sign, a) = if m_hi >= m_lo {
            (1.0, m_hi / m0)
        } else {
            (-1.0, m_lo / m0)
        };
        let d = match self {
            Window::Rectangular => a / (1.0 + a),
            Window::Hann => (2.0 * a - 1.0) / (a + 1.0),
        };
        (sign * d).clamp(-0.5, 0.5)
    }

    /// The window's range-sidelobe bound by bin distance, for an `n`-point DFT: entry `m`
    /// (0 ≤ m < n, circular) bounds the power a single tone puts into a cell `m` bins from
    /// its strongest cell, relative to that cell's power — 0 where the cell can be in the
    /// tone's mainlobe (within the first null, ±2 bins for Hann, ±1 for rectangular).
    ///
    /// A tone at fractional offset δ (|δ| ≤ ½) from its strongest cell puts `|W(δ)|²` there
    /// and `|W(m − δ)|²` at distance m, with `W` the window's DTFT (F. J. Harris, "On the use
    /// of windows for harmonic analysis with the discrete Fourier transform", Proc. IEEE
    /// 66(1), 1978: Hann sidelobes −31.5 dB at 2.5 bins, falling 18 dB per octave). So the
    /// bound is `max_{|δ|≤½} |W(m − δ)|² / |W(½)|²` (the worst offset over the scalloping
    /// minimum), evaluated here on a 16× zero-padded DFT of the coefficients.
    pub fn sidelobe_bound(self, n: usize) -> Vec<f32> {
        const OVER: usize = 16;
        if n == 0 {
            return Vec::new();
        }
        let w = self.coefficients(n);
        let m_len = OVER * n;
        // |W(f)|² at f = i/OVER bins, i in 0..m_len (the DTFT is n-periodic in bins).
        let mut planner = rustfft::FftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(m_len);
        let mut buf: Vec<rustfft::num_complex::Complex<f64>> = (0..m_len)
            .map(|i| rustfft::num_complex::Complex::new(if i < n { w[i] as f64 } else { 0.0 }, 0.0))
            .collect();
        fft.process(&mut buf);
        let pw: Vec<f64> = buf.iter().map(|c| c.norm_sqr()).collect();
        if !(pw[0] > 0.0) {
            return vec![0.0; n];
        }
        // The first null: the first local minimum of |W(f)|² from f = 0.
        let half = m_len / 2;
        let null = (1..half)
            .find(|&i| pw[i] <= pw[i - 1] && pw[i] <= pw[i + 1])
            .unwrap_or(half);
        let scallop = pw[OVER / 2];
        (0..n)
            .map(|m| {
                // Circular distance, and the offsets f = m − δ, |δ| ≤ ½, in oversampled steps.
                let m = m.min(n - m) as isize * OVER as isize;
                let (lo, hi) = (m - OVER as isize / 2, m + OVER as isize / 2);
                if lo < null as isize {
                    return 0.0;
                }
                let peak = (lo..=hi)
                    .map(|i| pw[i.rem_euclid(m_len as isize) as usize])
                    .fold(0.0f64, f64::max);
                (peak / scallop) as f32
            })
            .collect()
    }

    /// Coherent power gain relative to noise gain, `(Σw)²/(N·Σw²)` (1 for rectangular,
    /// 2/3 for Hann): the fraction of the ideal `N` SNR gain a windowed DFT keeps.
    pub fn processing_gain(self, n: usize) -> f64 {
        let w = self.coefficients(n);
        let s: f64 = w.iter().map(|&x| x as f64).sum();
        let s2: f64 = w.iter().map(|&x| (x as f64) * (x as f64)).sum();
        if s2 > 0.0 {
            s * s / (n as f64 * s2)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    fn dft_mag(x: &[Complex64], w: &[f32], k: f64) -> f64 {
        let n = x.len() as f64;
        x.iter()
            .zip(w)
            .enumerate()
            .map(|(i, (s, &wi))| {
                s * wi as f64
                    * Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * k * i as f64 / n)
            })
            .sum::<Complex64>()
            .norm()
    }

    /// `n` samples of a unit tone at `f` cycles per `n` samples.
    fn tone(n: usize, f: f64) -> Vec<Complex64> {
        (0..n)
            .map(|i| {
                Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * f * i as f64 / n as f64)
            })
            .collect()
    }

    #[test]
    fn interpolators_recover_fractional_bins() {
        let n = 256;
        for win in [Window::Rectangular, Window::Hann] {
            let w = win.coefficients(n);
            for &delta in &[-0.45, -0.2, 0.0, 0.13, 0.37] {
                let x = tone(n, 40.0 + delta);
                let m = |k: f64| dft_mag(&x, &w, k);
                let est = win.interpolate_peak(m(39.0), m(40.0), m(41.0));
                // Grandke's Hann formula is exact in the large-N limit; residual O(1/N²).
                assert!((est - delta).abs() < 2e-3, "{win:?} δ={delta} est={est}");
            }
        }
    }

    #[test]
    fn the_sidelobe_bound_holds_every_tone_and_is_the_hann_envelope() {
        let n = 64;
        let b = Window::Hann.sidelobe_bound(n);
        // The mainlobe (±2 bins) is not sidelobe; the first sidelobe is ≈ −31.5 dB (+ the
        // 1.42 dB scalloping normalisation) and the bound falls ≈ 18 dB per octave.
        assert_eq!(&b[..3], &[0.0, 0.0, 0.0]);
        assert_eq!(b[n - 1], 0.0);
        let db = |x: f32| 10.0 * (x as f64).log10();
        assert!((db(b[3]) + 30.1).abs() < 1.0, "{}", db(b[3]));
        let octave = db(b[8]) - db(b[16]);
        assert!((octave - 18.0).abs() < 2.0, "{octave}");
        // Every tone's cells stay within the bound, relative to the tone's strongest cell.
        let w = Window::Hann.coefficients(n);
        for &f0 in &[10.0, 10.2, 10.5, 17.77, 30.49] {
            let x = tone(n, f0);
            let p: Vec<f64> = (0..n).map(|k| dft_mag(&x, &w, k as f64).powi(2)).collect();
            let kmax = (0..n).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
            for k in 0..n {
                let m = (k + n - kmax) % n;
                if b[m] > 0.0 {
                    assert!(
                        p[k] <= b[m] as f64 * p[kmax] * (1.0 + 1e-4),
                        "tone {f0}, bin {k}: {} > {}",
                        p[k] / p[kmax],
                        b[m]
                    );
                }
            }
        }
        // Rectangular: mainlobe ±1 bin, first sidelobe ≈ −13.3 dB + 3.9 dB scalloping.
        let r = Window::Rectangular.sidelobe_bound(n);
        assert_eq!(&r[..2], &[0.0, 0.0]);
        assert!((db(r[2]) + 9.4).abs() < 1.0, "{}", db(r[2]));
    }

    #[test]
    fn hann_processing_gain_is_two_thirds() {
        assert!((Window::Hann.processing_gain(256) - 2.0 / 3.0).abs() < 1e-3);
        assert!((Window::Rectangular.processing_gain(7) - 1.0).abs() < 1e-12);
    }
}
