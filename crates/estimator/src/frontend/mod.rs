//! The DSP front end: windowed range FFT, Doppler FFT, TDM-MIMO Doppler compensation, CFAR,
//! angle estimation and the point cloud, computed once per frame and shared by every method.
//!
//! No static clutter removal by default: subtracting the mean over chirps erases static returns
//! as the ego speed goes to zero (docs/PHYSICS.md §6), and static returns are the signal here.
//!
//! FFT plans, windows and scratch live in [`FrontEnd`] (built once per configuration); the
//! per-frame result is a [`FrontEndProduct`] holding the range cube in slow-time-contiguous
//! order, the range–Doppler power map, noise floors and the [`Point`] cloud.

mod angle;
mod cfar;
mod points;
mod window;

pub(crate) use angle::estimate_angle;
pub use angle::{AngleEstimate, ArrayLayout, RowChannel};
pub use cfar::{CfarKind, CfarParams, RangeTest};
pub use points::Refined;
pub use window::Window;

use crate::estimate::NoEstimate;
use crate::freq::TimedSample;
use egoradar_radar::{AdcFrame, ArrayGeometry, Complex32, FrameShape, RadarConfig};
use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// Front-end settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontEndConfig {
    /// Fast-time window of the range FFT.
    pub range_window: Window,
    /// Slow-time window of the Doppler FFT used for detection (the range–Doppler map).
    pub doppler_window: Window,
    /// CFAR detector.
    pub cfar: CfarParams,
    /// Nearest range searched (m); the IF high-pass filter and TX→RX leakage live below.
    pub min_range_m: f64,
    /// Farthest range searched (m).
    pub max_range_m: f64,
    /// At most this many points, strongest first.
    pub max_points: usize,
    /// Subtract the slow-time mean per channel and range bin (off: see the module docs).
    pub static_clutter_removal: bool,
    /// Test the TDM-MIMO Doppler-fold hypotheses n ∈ {−1, 0, +1} per point.
    pub fold_test: bool,
}

impl Default for FrontEndConfig {
    fn default() -> Self {
        FrontEndConfig {
            range_window: Window::Hann,
            doppler_window: Window::Hann,
            cfar: CfarParams::default(),
            min_range_m: 0.25,
            max_range_m: f64::INFINITY,
            max_points: 32,
            static_clutter_removal: false,
            fold_test: true,
        }
    }
}

/// One detection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point {
    /// Range bin of the detection cell.
    pub range_bin: usize,
    /// Signed Doppler bin of the detection cell (−L/2 ≤ d < L/2).
    pub doppler_bin: i32,
    /// Range (m), interpolated between bins.
    pub range_m: f64,
    /// Azimuth θ (rad, from boresight toward +x).
    pub azimuth_rad: f64,
    /// Elevation φ (rad).
    pub elevation_rad: f64,
    /// Radial velocity (m/s, > 0 receding) from the Aboutanios–Mulgrew-refined slow-time
    /// frequency of the beamformed series, within ±λ_eff/(4T) (see `doppler_fold`).
    pub radial_velocity_m_s: f64,
    /// Detection-cell SNR over the range bin's noise floor (dB).
    pub snr_db: f64,
    /// SNR of one chirp on one virtual channel after the range FFT (dB): the cell's amplitude
    /// over the range bin's noise floor (median over Doppler), the SNR of every bound
    /// (`docs/CRB.md` eq. 2).
    pub chirp_snr_db: f64,
    /// TDM-MIMO fold hypothesis that fits best: 0 unambiguous, ±1 folded by ±1/T.
    pub doppler_fold: i8,
    /// Azimuth-row coherence at the angle estimate (1 = one plane wave).
    pub coherence: f64,
}

/// Timing and scale figures of a configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    /// Same-TX repetition time T (s).
    pub loop_period_s: f64,
    /// Ramp start of each chirp slot of a loop after slot 0's (s).
    pub chirp_offset_s: Vec<f64>,
    /// Loops per frame.
    pub n_loops: usize,
    /// λ_eff = c/f_eff (m).
    pub wavelength_m: f64,
    /// Range per bin (m).
    pub range_bin_m: f64,
    /// Doppler bin width `λ_eff/(2·L·T)` (m/s).
    pub velocity_bin_m_s: f64,
    /// Unambiguous radial velocity `λ_eff/(4T)` (m/s).
    pub max_velocity_m_s: f64,
}

impl Timing {
    /// From a configuration.
    pub fn new(cfg: &RadarConfig) -> Self {
        let t0 = cfg.chirp_ramp_start_s(0, 0, 0);
        // The one Doppler axis of the workspace (λ_eff, bin width, v_max).
        let axis = cfg.velocity_axis();
        Timing {
            loop_period_s: axis.loop_period_s,
            chirp_offset_s: (0..cfg.chirps_per_loop())
                .map(|c| cfg.chirp_ramp_start_s(0, 0, c) - t0)
                .collect(),
            n_loops: axis.num_loops,
            wavelength_m: axis.wavelength_m,
            range_bin_m: cfg.sample_rate_hz() * egoradar_radar::SPEED_OF_LIGHT_M_S
                / (2.0 * cfg.slope_hz_per_s().abs() * cfg.num_adc_samples() as f64),
            velocity_bin_m_s: axis.bin_m_s,
            max_velocity_m_s: axis.max_m_s,
        }
    }

    /// Radial velocity of a slow-time frequency in cycles per loop: `v_r = f/T·λ_eff/2`.
    pub fn velocity_of_cycles(&self, f_cycles_per_loop: f64) -> f64 {
        f_cycles_per_loop / self.loop_period_s * self.wavelength_m / 2.0
    }

    /// Time of loop `l`, slot `c`, from the frame's centre `(L−1)/2·T` (s).
    #[inline]
    pub fn centred_time_s(&self, l: usize, c: usize) -> f64 {
        (l as f64 - (self.n_loops as f64 - 1.0) / 2.0) * self.loop_period_s + self.chirp_offset_s[c]
    }
}

/// The per-frame front-end result shared by all methods.
#[derive(Debug, Clone)]
pub struct FrontEndProduct {
    /// Frame index.
    pub frame_index: u64,
    /// Chirp slots per loop.
    pub n_chirps: usize,
    /// Enabled receivers.
    pub n_rx: usize,
    /// Range bins kept (N for complex sampling, N/2 for real).
    pub n_bins: usize,
    /// First and one-past-last range bin searched.
    pub bin_range: (usize, usize),
    /// Range cube, `[(v·n_bins + k)·L + l]`, v = chirp·n_rx + rx_slot (range-FFT output).
    cube: Vec<Complex32>,
    /// Range–Doppler power, `[k·L + d]`, d unshifted (0..L), summed over virtual channels.
    pub rd_power: Vec<f32>,
    /// Mean |X|² per range bin over loops and channels.
    pub range_profile: Vec<f32>,
    /// Noise floor of `rd_power` per range bin (median over Doppler, χ²-corrected).
    pub noise_floor: Vec<f32>,
    /// Noise floor of `range_profile` per range bin.
    pub profile_noise: Vec<f32>,
    /// Detections, strongest first.
    pub points: Vec<Point>,
    /// Angle geometry.
    pub layout: ArrayLayout,
    /// Timing and scales.
    pub timing: Timing,
    /// Doppler window coefficients (length L).
    pub doppler_window: Vec<f32>,
}

impl FrontEndProduct {
    /// Loops per frame.
    pub fn n_loops(&self) -> usize {
        self.timing.n_loops
    }
    /// Virtual channels (chirp slots × receivers).
    pub fn n_virtual(&self) -> usize {
        self.n_chirps * self.n_rx
    }
    /// Range-FFT output of virtual channel `v`, range bin `k`, over loops.
    pub fn slow_time(&self, v: usize, k: usize) -> &[Complex32] {
        let l = self.n_loops();
        let i = (v * self.n_bins + k) * l;
        &self.cube[i..i + l]
    }
    /// Signed Doppler bin of unshifted index `d`.
    pub fn signed_doppler(&self, d: usize) -> i32 {
        let l = self.n_loops();
        if d >= l.div_ceil(2) {
            d as i32 - l as i32
        } else {
            d as i32
        }
    }
    /// Unshifted index of signed Doppler bin `ds`.
    pub fn unsigned_doppler(&self, ds: i32) -> usize {
        ds.rem_euclid(self.n_loops() as i32) as usize
    }
    /// Range-profile SNR of bin `k` (linear, ≥ 0).
    pub fn profile_snr(&self, k: usize) -> f64 {
        let n = self.profile_noise[k].max(f32::MIN_POSITIVE) as f64;
        ((self.range_profile[k] as f64 - n) / n).max(0.0)
    }

    /// TDM-compensated channel phasors of range bin `k` at slow-time frequency `f` (cycles per
    /// loop): `z_v = Σ_l w_l·x_v[l]·e^{−j2πf(l + Δt_c/T)}` (window `w` or rectangular).
    pub fn channel_phasors(&self, k: usize, f: f64, window: Option<&[f32]>, out: &mut [Complex64]) {
        let l_n = self.n_loops();
        let step = Complex64::from_polar(1.0, -2.0 * PI * f);
        for c in 0..self.n_chirps {
            let delta = self.timing.chirp_offset_s[c] / self.timing.loop_period_s;
            let comp = Complex64::from_polar(1.0, -2.0 * PI * f * delta);
            for r in 0..self.n_rx {
                let v = c * self.n_rx + r;
                let x = self.slow_time(v, k);
                let mut e = Complex64::new(1.0, 0.0);
                let mut acc = Complex64::default();
                for l in 0..l_n {
                    if l % 64 == 0 {
                        e = Complex64::from_polar(1.0, -2.0 * PI * f * l as f64);
                    }
                    let w = window.map_or(1.0, |w| w[l] as f64);
                    acc += Complex64::new(x[l].re as f64, x[l].im as f64) * e * w;
                    e *= step;
                }
                out[v] = acc * comp;
            }
        }
    }

    /// Beamform range bin `k` toward `(u_x, u_z)` per chirp slot over `channels` (a subset of
    /// `layout.all`), appending one [`TimedSample`] per (loop, slot) with the centred time of
    /// that chirp: `y_c[l] = Σ_{v∈c} conj(a_v)·x_v[l]`.
    pub fn beamform_slots(
        &self,
        k: usize,
        u_x: f64,
        u_z: f64,
        channels: &[RowChannel],
        out: &mut Vec<TimedSample>,
    ) {
        out.clear();
        let l_n = self.n_loops();
        for c in 0..self.n_chirps {
            let chs: Vec<(usize, Complex64)> = channels
                .iter()
                .filter(|ch| ch.v / self.n_rx == c)
                .map(|ch| (ch.v, self.layout.steering(ch, u_x, u_z).conj()))
                .collect();
            if chs.is_empty() {
                continue;
            }
            for l in 0..l_n {
                let mut y = Complex64::default();
                for &(v, a) in &chs {
                    let x = self.slow_time(v, k)[l];
                    y += a * Complex64::new(x.re as f64, x.im as f64);
                }
                out.push(TimedSample {
                    t_s: self.timing.centred_time_s(l, c),
                    y,
                });
            }
        }
    }
}

/// FFT plans, windows and scratch for one configuration.
pub struct FrontEnd {
    cfg: RadarConfig,
    settings: FrontEndConfig,
    shape: FrameShape,
    n_bins: usize,
    bin_range: (usize, usize),
    range_fft: Arc<dyn Fft<f32>>,
    doppler_fft: Arc<dyn Fft<f32>>,
    range_win: Vec<f32>,
    doppler_win: Vec<f32>,
    /// The range window's sidelobe bound by bin distance (`Window::sidelobe_bound`).
    range_sidelobes: Vec<f32>,
    layout: ArrayLayout,
    timing: Timing,
    buf: Vec<rustfft::num_complex::Complex<f32>>,
    scratch: Vec<rustfft::num_complex::Complex<f32>>,
    cfar_scratch: Vec<f32>,
    cells: Vec<(usize, usize)>,
}

impl std::fmt::Debug for FrontEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrontEnd")
            .field("shape", &self.shape)
            .field("settings", &self.settings)
            .finish()
    }
}

impl FrontEnd {
    /// Plan the FFTs for a configuration.
    pub fn new(cfg: &RadarConfig, settings: FrontEndConfig) -> Result<Self, NoEstimate> {
        let shape = FrameShape::from(cfg);
        if shape.loops < 4 || shape.samples < 8 || shape.rx == 0 || shape.chirps == 0 {
            return Err(NoEstimate::Unsupported(format!(
                "need ≥ 4 loops and ≥ 8 samples per chirp, got {} loops × {} samples",
                shape.loops, shape.samples
            )));
        }
        let n_bins = if cfg.adc().format.is_complex() {
            shape.samples
        } else {
            shape.samples / 2
        };
        let timing = Timing::new(cfg);
        let k_lo =
            ((settings.min_range_m / timing.range_bin_m).ceil().max(1.0) as usize).min(n_bins);
        let k_hi = if settings.max_range_m.is_finite() {
            ((settings.max_range_m / timing.range_bin_m).floor() as usize + 1)
                .min(n_bins.saturating_sub(1))
        } else {
            n_bins.saturating_sub(1)
        };
        let mut planner = FftPlanner::<f32>::new();
        let range_fft = planner.plan_fft_forward(shape.samples);
        let doppler_fft = planner.plan_fft_forward(shape.loops);
        let scratch_len = range_fft
            .get_inplace_scratch_len()
            .max(doppler_fft.get_inplace_scratch_len());
        Ok(FrontEnd {
            cfg: cfg.clone(),
            range_win: settings.range_window.coefficients(shape.samples),
            doppler_win: settings.doppler_window.coefficients(shape.loops),
            range_sidelobes: settings.range_window.sidelobe_bound(shape.samples),
            settings,
            shape,
            n_bins,
            bin_range: (k_lo, k_hi.max(k_lo)),
            range_fft,
            doppler_fft,
            layout: ArrayLayout::new(cfg, &ArrayGeometry::for_cfg(cfg)),
            timing,
            buf: vec![Default::default(); (8 * shape.rx * shape.samples).max(shape.loops)],
            scratch: vec![Default::default(); scratch_len],
            cfar_scratch: Vec::new(),
            cells: Vec::new(),
        })
    }

    /// The configuration this front end was planned for.
    pub fn config(&self) -> &RadarConfig {
        &self.cfg
    }

    /// Settings.
    pub fn settings(&self) -> &FrontEndConfig {
        &self.settings
    }

    /// A product with buffers sized for this configuration (to pass to [`Self::process_into`]).
    pub fn empty_product(&self) -> FrontEndProduct {
        let s = self.shape;
        FrontEndProduct {
            frame_index: 0,
            n_chirps: s.chirps,
            n_rx: s.rx,
            n_bins: self.n_bins,
            bin_range: self.bin_range,
            cube: vec![Complex32::new(0.0, 0.0); s.chirps * s.rx * self.n_bins * s.loops],
            rd_power: vec![0.0; self.n_bins * s.loops],
            range_profile: vec![0.0; self.n_bins],
            noise_floor: vec![0.0; self.n_bins],
            profile_noise: vec![0.0; self.n_bins],
            points: Vec::new(),
            layout: self.layout.clone(),
            timing: self.timing.clone(),
            doppler_window: self.doppler_win.clone(),
        }
    }

    /// Process one frame into a new product.
    pub fn process(&mut self, frame: &AdcFrame) -> Result<FrontEndProduct, NoEstimate> {
        let mut p = self.empty_product();
        self.process_into(frame, &mut p)?;
        Ok(p)
    }

    /// Process one frame into `out` (buffers reused).
    pub fn process_into(
        &mut self,
        frame: &AdcFrame,
        out: &mut FrontEndProduct,
    ) -> Result<(), NoEstimate> {
        let s = self.shape;
        if frame.shape != s || frame.data.len() != s.len() {
            return Err(NoEstimate::ShapeMismatch {
                expected: s,
                got: frame.shape,
            });
        }
        let bad = count_non_finite(&frame.data);
        if bad > 0 {
            return Err(NoEstimate::NonFiniteInput { count: bad });
        }
        if out.cube.len() != s.chirps * s.rx * self.n_bins * s.loops || out.n_bins != self.n_bins {
            *out = self.empty_product();
        }
        out.frame_index = frame.index;
        self.range_ffts(frame, out);
        if self.settings.static_clutter_removal {
            remove_static_clutter(&mut out.cube, s.loops);
        }
        self.doppler_map(out);
        self.detect_points(out);
        Ok(())
    }

    /// Windowed range FFT of every chirp, written slow-time-contiguous into the cube.
    fn range_ffts(&mut self, frame: &AdcFrame, out: &mut FrontEndProduct) {
        let s = self.shape;
        let (n, nb, l_n) = (s.samples, self.n_bins, s.loops);
        // Blocks of BLOCK loops are transformed into `buf`, then written to the slow-time-major
        // cube BLOCK loops at a time (whole cache lines instead of one sample per line).
        const BLOCK: usize = 8;
        let row_len = s.rx * n;
        let buf = &mut self.buf[..BLOCK * row_len];
        for c in 0..s.chirps {
            for l0 in (0..l_n).step_by(BLOCK) {
                let nl = BLOCK.min(l_n - l0);
                for bl in 0..nl {
                    let src = frame.chirp_all_rx(l0 + bl, c);
                    let dst = &mut buf[bl * row_len..(bl + 1) * row_len];
                    for (dc, sc) in dst.chunks_exact_mut(n).zip(src.chunks_exact(n)) {
                        for ((b, x), &w) in dc.iter_mut().zip(sc).zip(&self.range_win) {
                            *b = rustfft::num_complex::Complex::new(x.re * w, x.im * w);
                        }
                    }
                }
                self.range_fft
                    .process_with_scratch(&mut buf[..nl * row_len], &mut self.scratch);
                for r in 0..s.rx {
                    let v = c * s.rx + r;
                    for k in 0..nb {
                        let base = (v * nb + k) * l_n + l0;
                        let dst = &mut out.cube[base..base + nl];
                        for (bl, d) in dst.iter_mut().enumerate() {
                            let x = buf[bl * row_len + r * n + k];
                            *d = Complex32::new(x.re, x.im);
                        }
                    }
                }
            }
        }
    }

    /// Range–Doppler power map (summed over channels), range profile and noise floors.
    fn doppler_map(&mut self, out: &mut FrontEndProduct) {
        let s = self.shape;
        let (nb, l_n, nv) = (self.n_bins, s.loops, s.chirps * s.rx);
        let margin = self.settings.cfar.guard_range + self.settings.cfar.train_range + 1;
        let k_lo = self.bin_range.0.saturating_sub(margin);
        let k_hi = (self.bin_range.1 + margin + 1).min(nb);
        out.rd_power.iter_mut().for_each(|p| *p = 0.0);
        out.range_profile.iter_mut().for_each(|p| *p = 0.0);
        let buf = &mut self.buf[..l_n];
        let w2: f64 = self
            .doppler_win
            .iter()
            .map(|&w| (w as f64) * (w as f64))
            .sum();
        let mut row = vec![0.0f32; l_n];
        for k in 0..nb {
            let mut prof = 0.0f64;
            for v in 0..nv {
                let x = &out.cube[(v * nb + k) * l_n..(v * nb + k + 1) * l_n];
                prof += sum_norm_sqr(x);
                if k < k_lo || k >= k_hi {
                    continue;
                }
                for ((b, z), &w) in buf.iter_mut().zip(x).zip(&self.doppler_win) {
                    *b = rustfft::num_complex::Complex::new(z.re * w, z.im * w);
                }
                self.doppler_fft
                    .process_with_scratch(buf, &mut self.scratch);
                let rd = &mut out.rd_power[k * l_n..(k + 1) * l_n];
                for (p, b) in rd.iter_mut().zip(buf.iter()) {
                    *p += b.norm_sqr();
                }
            }
            out.range_profile[k] = (prof / (nv * l_n) as f64) as f32;
            // Noise floor: median over Doppler of a χ²(2·nv) variable is ≈ mean·(1 − 1/(9·nv))³
            // (Wilson–Hilferty), so divide the median by that factor.
            row.copy_from_slice(&out.rd_power[k * l_n..(k + 1) * l_n]);
            let mid = l_n / 2;
            let (_, med, _) = row.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
            let wh = (1.0 - 1.0 / (9.0 * nv as f64)).powi(3);
            let floor = (*med as f64 / wh) as f32;
            out.noise_floor[k] = floor;
            out.profile_noise[k] = (floor as f64 / (nv as f64 * w2.max(1e-30))) as f32;
        }
    }
}

/// `Σ|z|²` with 8 independent f32 lanes (vectorises; each lane sums ≤ L/8 terms), in f64.
fn sum_norm_sqr(x: &[Complex32]) -> f64 {
    let mut acc = [0.0f32; 8];
    let mut it = x.chunks_exact(8);
    for c in &mut it {
        for (a, z) in acc.iter_mut().zip(c) {
            *a += z.re * z.re + z.im * z.im;
        }
    }
    let tail: f32 = it.remainder().iter().map(|z| z.norm_sqr()).sum();
    acc.iter().map(|&a| a as f64).sum::<f64>() + tail as f64
}

/// Whether every sample is finite: a lane-wise f32 sum of `re + im` is finite iff no sample is
/// NaN or ±∞ (ADC-count magnitudes cannot overflow f32 in a frame), checked exactly otherwise.
fn count_non_finite(x: &[Complex32]) -> usize {
    let mut acc = [0.0f32; 8];
    let mut it = x.chunks_exact(8);
    for c in &mut it {
        for (a, z) in acc.iter_mut().zip(c) {
            *a += z.re + z.im;
        }
    }
    let rest: f32 = it.remainder().iter().map(|z| z.re + z.im).sum();
    if acc.iter().all(|a| a.is_finite()) && rest.is_finite() && acc.iter().sum::<f32>().is_finite()
    {
        return 0;
    }
    x.iter()
        .filter(|z| !(z.re.is_finite() && z.im.is_finite()))
        .count()
}

/// Subtract the slow-time mean of every (channel, range bin) series (opt-in clutter removal).
pub(crate) fn remove_static_clutter(cube: &mut [Complex32], n_loops: usize) {
    for series in cube.chunks_mut(n_loops) {
        let m = series.iter().fold(Complex32::new(0.0, 0.0), |a, &b| a + b) / n_loops as f32;
        series.iter_mut().for_each(|z| *z -= m);
    }
}
