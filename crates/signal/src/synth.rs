//! `Synthesizer`: one frame of I/Q from an [`EchoSource`], chirp by chirp in parallel.
//!
//! Per chirp `(l, c)` of frame `f` (docs/PHYSICS.md §3):
//! 1. `t_k = cfg.chirp_ramp_start_s(f, l, c)`; `source.echoes_firing(t_k, tx_mask, &mut buf)`
//!    (path lengths for the chirp's firing TX only).
//! 2. Each echo is checked (finite, positive legs, …) and given its amplitude `A` (counts) by the
//!    radar equation ([`crate::chain`]; its per-configuration constants computed once, when
//!    the synthesiser is built).
//! 3. For every TX the chirp fires and every enabled RX, the beat signal
//!    `A·exp(j(2π(f0·τ + S·τ·u − S·τ²/2) + phase_rad + τ·ω_n))`, `τ = L_{tx,rx}(u)/c`, is summed
//!    on the ADC grid `u = adcStart + n/fs` (plus the HPF pre-roll), by the exact kernel
//!    ([`crate::fast`]), the gridded many-echo path ([`crate::many`]; `[signal] synthesis`,
//!    [`Synthesis`]) or the reference ([`crate::reference`]).
//!    With [`SignalSettings::impairments`] on ([`crate::impair`]), the chirp's start frequency
//!    carries its jitter `δf` (a per-chirp copy of its timing), the rows are multiplied by the
//!    chirp's phase jitter `e^{jφ_c}` and the channel errors `10^(g_r/20)·e^{j(ψ_r + ψ_t)}`
//!    (summed per TX when a chirp fires several TX of different phases), and the TX→RX coupling
//!    is added as a stationary echo per (TX, RX) pair, summed by the same kernel.
//! 4. IF high-pass (per RX row, fast time), thermal noise, IQ imbalance, DC offset, ADC rounding
//!    and clipping, in that order.
//!
//! Each chirp draws from its own generator ([`crate::rng`]), so frames are bit-identical at any
//! thread count.

use crate::chain::{RadarEquation, ReceiverChain, lin_to_db};
use crate::echo::{Echo, EchoSource, PathLength};
use crate::error::SignalError;
use crate::fast;
use crate::gauss::fill_normals;
use crate::hpf::IfHighPass;
use crate::impair::{ChannelErrors, ChannelFactors, ChirpJitter, Impairments, retime};
use crate::many;
use crate::nufft::Gridder;
use crate::phase_noise::PhaseNoise;
use crate::reference;
use crate::rng::chirp_rng;
use crate::settings::{SignalSettings, Synthesis};
use egoradar_radar::{AdcFrame, Complex32, FrameShape, RadarConfig};
use num_complex::Complex64;
use rayon::prelude::*;
use std::sync::Arc;

/// `synthesis = "auto"` grids a chirp when it has at least this many (echo, TX) jobs; below,
/// the exact kernel is faster. Set from the measured crossover (`benches/synth.rs`,
/// `1thr_exact` against `1thr_fast` at 5–100 echoes, one core, paper frame, one TX per chirp):
/// the ratio fast/exact of the criterion medians crosses 1 between 9 and 32 echoes (linear
/// interpolation, default and noiseless settings, four runs on a shared 2-vCPU machine), and at
/// 20 it is 0.89–1.08 in all of them; see docs/PERFORMANCE.md.
pub const AUTO_MIN_JOBS: usize = 20;

/// Environment variable that overrides `[signal] synthesis` (`exact`, `fast` or `auto`), e.g.
/// to run a test suite on the fast path.
pub const SYNTHESIS_ENV: &str = "EGORADAR_SYNTHESIS";

/// Summary of one synthesised frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameStats {
    /// Frame index.
    pub frame_index: u64,
    /// Complex samples with |I| or |Q| beyond the ADC range (clipped when `adc` is on; only
    /// counted when it is off).
    pub clipped_samples: u64,
    /// Echoes summed over all chirps of the frame.
    pub echo_count: u64,
    /// Most echoes in one chirp.
    pub max_echoes_per_chirp: usize,
    /// Largest `|I + jQ|` of the output (counts).
    pub peak_abs_counts: f64,
    /// Mean `|I + jQ|²` of the output (counts²).
    pub mean_power_counts2: f64,
    /// Expected thermal-noise power per complex sample (counts²; 0 when thermal noise is off).
    pub noise_power_counts2: f64,
    /// Amplitude of the strongest echo of the frame, per (TX, RX) pair (counts; 0 if none).
    pub strongest_echo_amplitude_counts: f64,
    /// Its per-sample SNR `10·log10(A²/noise)` (dB); add `10·log10(N)` for the range FFT and
    /// `10·log10(loops)` for the Doppler FFT. `+∞` without thermal noise, `−∞` without echoes.
    pub strongest_echo_snr_db: f64,
    /// Chirps summed by the gridded many-echo path (the rest by the exact kernel).
    pub gridded_chirps: u64,
    /// Amplitude of the TX→RX coupling per (TX, RX) pair before the IF high-pass and the
    /// channel errors (counts; 0 when coupling is off). The coupling is not a scene echo: it is
    /// not in `echo_count`, `max_echoes_per_chirp` or `strongest_echo_*` (it is in the output
    /// figures `clipped_samples`, `peak_abs_counts` and `mean_power_counts2`).
    pub coupling_amplitude_counts: f64,
}

/// Which echo-summing kernel to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// The phasor-recurrence kernel ([`crate::fast`]).
    Exact,
    /// The gridded path ([`crate::many`]) for every chirp.
    Gridded,
    /// Gridded from [`AUTO_MIN_JOBS`] jobs per chirp, exact below.
    Auto,
    Reference,
}

/// Timing and waveform of one chirp of the loop.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChirpTiming {
    pub f0_hz: f64,
    pub slope_hz_per_s: f64,
    /// Fast time of the first synthesised sample (s): `adcStart − n_pre/fs`.
    pub u0_s: f64,
    pub ts_s: f64,
    /// HPF pre-roll samples before the first ADC sample.
    pub n_pre: usize,
    /// ADC samples.
    pub n_adc: usize,
    /// Transmitters fired (0 = TX1).
    pub tx: Vec<usize>,
    /// The same as a mask (bit `i` = TX`i+1`), for [`EchoSource::echoes_firing`].
    pub tx_mask: u8,
}

impl ChirpTiming {
    pub(crate) fn n_total(&self) -> usize {
        self.n_pre + self.n_adc
    }
}

/// An echo ready for the kernels.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Prepared {
    pub amp_counts: f64,
    pub phase_rad: f64,
    pub path: [[PathLength; 4]; 3],
}

/// Per-thread buffers.
#[derive(Default)]
struct Scratch {
    echoes: Vec<Echo>,
    prepared: Vec<Prepared>,
    rows: Vec<Complex64>,
    omega: Vec<f64>,
    pn_buf: Vec<Complex64>,
    pn_scratch: Vec<Complex64>,
    normals: Vec<f32>,
    fast: fast::Scratch,
    many: many::Scratch,
    impair: ImpairScratch,
}

/// Per-thread buffers of the impairments.
#[derive(Default)]
struct ImpairScratch {
    /// The chirp's timing with its start-frequency jitter (and a single TX).
    timing: Option<ChirpTiming>,
    /// One TX's rows (chirps firing several TX of different phases).
    tx_rows: Vec<Complex64>,
    /// The coupling's beat signal, one row.
    coupling: Vec<Complex64>,
}

/// Which kernel sums one chirp's echoes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sum {
    Exact,
    Gridded,
    Reference,
}

#[derive(Debug, Clone, Copy, Default)]
struct ChirpStats {
    clipped: u64,
    echoes: usize,
    peak: f64,
    power_sum: f64,
    strongest_amp: f64,
    gridded: bool,
}

/// The FMCW I/Q synthesiser of one configuration (build once, reuse for every frame).
#[derive(Debug, Clone)]
pub struct Synthesizer {
    cfg: RadarConfig,
    settings: SignalSettings,
    chain: ReceiverChain,
    /// The radar equation with its per-configuration constants computed once.
    radar_eq: RadarEquation,
    shape: FrameShape,
    rx: Vec<usize>,
    timing: Vec<ChirpTiming>,
    hpf: Option<IfHighPass>,
    phase_noise: Option<PhaseNoise>,
    /// The radar impairments, `None` when all are off.
    impair: Option<Impairments>,
    /// Gridding plan per chirp of the loop (shared between chirps of equal length).
    gridders: Vec<Arc<Gridder>>,
    synthesis: Synthesis,
    noise_sigma_counts: f64,
    adc_min: f64,
    adc_max: f64,
    iq_gain: f64,
    iq_sin: f64,
    iq_cos: f64,
}

impl Synthesizer {
    /// Prepare for `cfg` (validated by the radar crate). The antennas are not needed here: the
    /// echo sources compute the per-pair path lengths from their own `ArrayGeometry`, and the
    /// synthesiser uses only those path lengths.
    pub fn new(cfg: &RadarConfig, settings: &SignalSettings) -> Result<Synthesizer, SignalError> {
        settings.validate()?;
        if !cfg.adc().format.is_complex() {
            return Err(SignalError::UnsupportedConfig(
                "adcCfg adcOutputFmt 0 (real sampling) is not synthesised; use 1 (complex1x) or 2 (complex2x)"
                    .into(),
            ));
        }
        let chain = ReceiverChain::new(cfg, settings)?;
        let fs = cfg.sample_rate_hz();
        let ts = 1.0 / fs;
        let n_adc = cfg.num_adc_samples();
        let p = cfg.frame_profile();
        let tx_start_s = p.tx_start_time_s();
        let timing: Vec<ChirpTiming> = (0..cfg.chirps_per_loop())
            .map(|c| {
                let cp = cfg.chirp_params(c);
                let n_pre = if settings.hpf {
                    ((cp.adc_start_time_s - tx_start_s) * fs).floor().max(0.0) as usize
                } else {
                    0
                };
                ChirpTiming {
                    f0_hz: cp.start_freq_hz,
                    slope_hz_per_s: cp.slope_hz_per_s,
                    u0_s: cp.adc_start_time_s - n_pre as f64 * ts,
                    ts_s: ts,
                    n_pre,
                    n_adc,
                    tx: (0..3)
                        .filter(|&i| crate::echo::fires(cp.tx_mask, i))
                        .collect(),
                    tx_mask: cp.tx_mask & 0b111,
                }
            })
            .collect();
        let max_total = timing.iter().map(|t| t.n_total()).max().unwrap_or(n_adc);
        let hpf = settings
            .hpf
            .then(|| IfHighPass::new(p.hpf1_corner_hz(), p.hpf2_corner_hz(), fs));
        let phase_noise = settings
            .phase_noise
            .then(|| PhaseNoise::new(&settings.phase_noise_psd, fs, max_total));
        let noise_sigma_counts = if settings.thermal_noise {
            (chain.noise_power_counts2() / 2.0).sqrt()
        } else {
            0.0
        };
        let phi = settings.iq_phase_imbalance_deg.to_radians();
        let synthesis = match std::env::var(SYNTHESIS_ENV) {
            Ok(v) => Synthesis::parse(&v).ok_or(SignalError::InvalidSetting {
                field: "synthesis",
                value: format!("{SYNTHESIS_ENV}={v}"),
                reason: "must be exact, fast or auto",
            })?,
            Err(_) => settings.synthesis,
        };
        let mut gridders: Vec<Arc<Gridder>> = Vec::with_capacity(timing.len());
        for t in &timing {
            let g = match gridders.iter().find(|g| g.n_out == t.n_total()) {
                Some(g) => g.clone(),
                None => Arc::new(Gridder::new(t.n_total())),
            };
            gridders.push(g);
        }
        Ok(Synthesizer {
            cfg: cfg.clone(),
            settings: settings.clone(),
            shape: FrameShape::from(cfg),
            rx: cfg.rx_indices(),
            timing,
            hpf,
            phase_noise,
            impair: Impairments::new(&settings.impairments, chain.full_scale_counts),
            gridders,
            synthesis,
            noise_sigma_counts,
            adc_min: cfg.adc().bits.min_count() as f64,
            adc_max: cfg.adc().bits.max_count() as f64,
            iq_gain: 10f64.powf(settings.iq_gain_imbalance_db / 20.0),
            iq_sin: phi.sin(),
            iq_cos: phi.cos(),
            radar_eq: chain.radar_equation(),
            chain,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RadarConfig {
        &self.cfg
    }

    /// The settings.
    pub fn settings(&self) -> &SignalSettings {
        &self.settings
    }

    /// The synthesis path in force: `settings.synthesis`, or [`SYNTHESIS_ENV`] when set.
    pub fn synthesis(&self) -> Synthesis {
        self.synthesis
    }

    /// The receiver chain (radar equation and counts conversion).
    pub fn chain(&self) -> &ReceiverChain {
        &self.chain
    }

    /// Shape of the frames this synthesiser writes.
    pub fn shape(&self) -> FrameShape {
        self.shape
    }

    /// HPF pre-roll samples of chirp `c` of the loop (0 when the HPF is off).
    pub fn preroll_samples(&self, c: usize) -> usize {
        self.timing[c].n_pre
    }

    /// The per-capture channel errors that capture `seed` draws (RX gain and phase, TX phase,
    /// coupling phases; [`ChannelErrors`]): the same for every frame of the capture, all 0 for
    /// the impairments that are off.
    pub fn channel_errors(&self, seed: u64) -> ChannelErrors {
        self.impair
            .as_ref()
            .map_or_else(ChannelErrors::default, |i| i.channel_errors(seed))
    }

    /// The phase and start-frequency jitter of chirp `chirp` of loop `loop_index` of frame
    /// `frame` in capture `seed` ([`ChirpJitter`]; 0 when off).
    pub fn chirp_jitter(
        &self,
        seed: u64,
        frame: u64,
        loop_index: usize,
        chirp: usize,
    ) -> ChirpJitter {
        self.impair.as_ref().map_or_else(ChirpJitter::default, |i| {
            i.chirp_jitter(seed, frame, loop_index, chirp)
        })
    }

    /// Amplitude of the TX→RX coupling per (TX, RX) pair before the IF high-pass and the
    /// channel errors, `2^(bits−1)·10^(level_dbfs/20)` (counts; 0 when off).
    pub fn coupling_amplitude_counts(&self) -> f64 {
        self.impair
            .as_ref()
            .and_then(|i| i.coupling())
            .map_or(0.0, |k| k.amp_counts)
    }

    /// Complex amplitude of `echo` per (TX, RX) pair at the ADC (counts): the radar equation,
    /// as the synthesis uses it (constants hoisted; within 1e-13 of
    /// [`ReceiverChain::amplitude_counts`]). Meaningful for a valid echo (finite fields,
    /// positive legs).
    pub fn amplitude_counts(&self, echo: &Echo) -> f64 {
        self.radar_eq.amplitude_counts(echo)
    }

    /// Thermal-noise power per complex sample at the ADC, `k·T0·NF·fs·G_rx` in counts² —
    /// whether or not thermal noise is switched on.
    pub fn noise_power_counts2(&self) -> f64 {
        self.chain.noise_power_counts2()
    }

    /// Per-sample SNR of `echo`, `10·log10(A²/noise_power_counts2)` (dB). Add
    /// [`processing_gain_db`]`(N)` for a range FFT of N samples, and again for the loops.
    pub fn snr_db(&self, echo: &Echo) -> f64 {
        let a = self.amplitude_counts(echo);
        lin_to_db(a * a / self.noise_power_counts2())
    }

    /// Synthesise frame `frame_index` into `out` (caller-owned, reused; its shape must match).
    pub fn synthesize_frame(
        &self,
        frame_index: u64,
        source: &dyn EchoSource,
        seed: u64,
        out: &mut AdcFrame,
    ) -> Result<FrameStats, SignalError> {
        self.synthesize_frame_with(frame_index, source, seed, out, self.synthesis)
    }

    /// As [`Self::synthesize_frame`] on an explicit path. Noise and impairments are identical
    /// for the same seed whatever the path.
    pub fn synthesize_frame_with(
        &self,
        frame_index: u64,
        source: &dyn EchoSource,
        seed: u64,
        out: &mut AdcFrame,
        synthesis: Synthesis,
    ) -> Result<FrameStats, SignalError> {
        let kernel = match synthesis {
            Synthesis::Exact => Kernel::Exact,
            Synthesis::Fast => Kernel::Gridded,
            Synthesis::Auto => Kernel::Auto,
        };
        self.run(frame_index, source, seed, out, kernel)
    }

    /// The same frame by direct per-sample f64 evaluation (slow; the test oracle of the fast
    /// kernel). Noise and impairments are identical for the same seed.
    #[doc(hidden)]
    pub fn synthesize_frame_reference(
        &self,
        frame_index: u64,
        source: &dyn EchoSource,
        seed: u64,
        out: &mut AdcFrame,
    ) -> Result<FrameStats, SignalError> {
        self.run(frame_index, source, seed, out, Kernel::Reference)
    }

    fn run(
        &self,
        frame: u64,
        source: &dyn EchoSource,
        seed: u64,
        out: &mut AdcFrame,
        kernel: Kernel,
    ) -> Result<FrameStats, SignalError> {
        if out.shape != self.shape || out.data.len() != self.shape.len() {
            return Err(SignalError::ShapeMismatch {
                expected: self.shape,
                found: out.shape,
            });
        }
        out.index = frame;
        let chirps = self.shape.chirps;
        let per_chirp = self.shape.rx * self.shape.samples;
        // Per-capture channel errors (the same for every frame of a seed).
        let channel = self
            .impair
            .as_ref()
            .map(|i| ChannelFactors::new(&i.channel_errors(seed), &self.rx));
        let channel = channel.as_ref();
        let results: Vec<Result<ChirpStats, SignalError>> = out
            .data
            .par_chunks_mut(per_chirp)
            .enumerate()
            .map_init(Scratch::default, |scr, (k, chunk)| {
                self.chirp(
                    frame,
                    k / chirps,
                    k % chirps,
                    source,
                    seed,
                    kernel,
                    channel,
                    scr,
                    chunk,
                )
            })
            .collect();
        let mut st = FrameStats {
            frame_index: frame,
            clipped_samples: 0,
            echo_count: 0,
            max_echoes_per_chirp: 0,
            peak_abs_counts: 0.0,
            mean_power_counts2: 0.0,
            noise_power_counts2: if self.settings.thermal_noise {
                self.noise_power_counts2()
            } else {
                0.0
            },
            strongest_echo_amplitude_counts: 0.0,
            strongest_echo_snr_db: f64::NEG_INFINITY,
            gridded_chirps: 0,
            coupling_amplitude_counts: self.coupling_amplitude_counts(),
        };
        let mut power = 0.0;
        for r in results {
            let c = r?;
            st.clipped_samples += c.clipped;
            st.gridded_chirps += c.gridded as u64;
            st.echo_count += c.echoes as u64;
            st.max_echoes_per_chirp = st.max_echoes_per_chirp.max(c.echoes);
            st.peak_abs_counts = st.peak_abs_counts.max(c.peak);
            st.strongest_echo_amplitude_counts =
                st.strongest_echo_amplitude_counts.max(c.strongest_amp);
            power += c.power_sum;
        }
        st.mean_power_counts2 = power / self.shape.len().max(1) as f64;
        if st.echo_count > 0 {
            let a = st.strongest_echo_amplitude_counts;
            st.strongest_echo_snr_db = if st.noise_power_counts2 > 0.0 {
                lin_to_db(a * a / st.noise_power_counts2)
            } else {
                f64::INFINITY
            };
        }
        Ok(st)
    }

    #[allow(clippy::too_many_arguments)]
    fn chirp(
        &self,
        frame: u64,
        l: usize,
        c: usize,
        source: &dyn EchoSource,
        seed: u64,
        kernel: Kernel,
        channel: Option<&ChannelFactors>,
        scr: &mut Scratch,
        out: &mut [Complex32],
    ) -> Result<ChirpStats, SignalError> {
        let t = &self.timing[c];
        let t_ramp_s = self.cfg.chirp_ramp_start_s(frame, l, c);
        scr.echoes.clear();
        // Path lengths of the firing transmitters only (TDM-MIMO: one per chirp); the kernels
        // read no other `path[tx]` row.
        source.echoes_firing(t_ramp_s, t.tx_mask, &mut scr.echoes);
        scr.prepared.clear();
        let mut strongest = 0.0f64;
        for (i, e) in scr.echoes.iter().enumerate() {
            check_echo(e).map_err(|(field, value, reason)| SignalError::BadEcho {
                frame,
                loop_index: l,
                chirp: c,
                echo_index: i,
                scatterer_id: e.scatterer_id,
                field,
                value,
                reason,
            })?;
            let amp = self.radar_eq.amplitude_counts(e);
            strongest = strongest.max(amp);
            scr.prepared.push(Prepared {
                amp_counts: amp,
                phase_rad: e.phase_rad,
                path: e.path,
            });
        }
        let n_rx = self.rx.len();
        let n_tot = t.n_total();
        let mut rng = chirp_rng(seed, frame, l, c);
        let omega = if let Some(pn) = &self.phase_noise {
            scr.omega.resize(n_tot.max(pn.fft_len()), 0.0);
            pn.draw(
                &mut rng,
                &mut scr.pn_buf,
                &mut scr.normals,
                &mut scr.pn_scratch,
                &mut scr.omega[..n_tot],
            );
            Some(&scr.omega[..n_tot])
        } else {
            None
        };
        scr.rows.clear();
        scr.rows.resize(n_rx * n_tot, Complex64::new(0.0, 0.0));
        let gridded = match kernel {
            Kernel::Reference | Kernel::Exact => false,
            Kernel::Gridded => true,
            Kernel::Auto => scr.prepared.len() * t.tx.len() >= AUTO_MIN_JOBS,
        };
        let how = if kernel == Kernel::Reference {
            Sum::Reference
        } else if gridded {
            Sum::Gridded
        } else {
            Sum::Exact
        };
        match (&self.impair, channel) {
            (Some(imp), Some(ch)) => {
                let jit = imp.chirp_jitter(seed, frame, l, c);
                let bufs = Bufs {
                    fast: &mut scr.fast,
                    many: &mut scr.many,
                    imp: &mut scr.impair,
                };
                self.sum_impaired(
                    how,
                    c,
                    t,
                    (imp, ch, jit),
                    &scr.prepared,
                    omega,
                    bufs,
                    &mut scr.rows,
                );
            }
            _ => self.sum(
                how,
                c,
                t,
                &self.rx,
                &scr.prepared,
                omega,
                &mut scr.fast,
                &mut scr.many,
                &mut scr.rows,
            ),
        }
        let mut st = ChirpStats {
            echoes: scr.prepared.len(),
            strongest_amp: strongest,
            gridded,
            ..Default::default()
        };
        let n = t.n_adc;
        if let Some(h) = &self.hpf {
            h.process_rows(&mut scr.rows, n_tot);
        }
        // Thermal noise: I then Q per sample, samples ascending, receivers in `.bin` order.
        let noise = if self.settings.thermal_noise {
            scr.normals.resize(2 * n * n_rx, 0.0);
            fill_normals(&mut rng, &mut scr.normals);
            Some(&scr.normals[..2 * n * n_rx])
        } else {
            None
        };
        let post = Post {
            sigma: self.noise_sigma_counts,
            iq_gain: self.iq_gain,
            iq_cos: self.iq_cos,
            iq_sin: self.iq_sin,
            dc_i: self.settings.dc_offset_i_counts,
            dc_q: self.settings.dc_offset_q_counts,
            lo: self.adc_min,
            hi: self.adc_max,
        };
        let mut peak2 = 0.0f64;
        for slot in 0..n_rx {
            let src = &scr.rows[slot * n_tot + t.n_pre..(slot + 1) * n_tot];
            let dst = &mut out[slot * n..(slot + 1) * n];
            let (clipped, power, pk, bad) = match (noise, self.settings.adc) {
                (Some(w), true) => post.row::<true, true>(src, &w[2 * slot * n..], dst),
                (Some(w), false) => post.row::<true, false>(src, &w[2 * slot * n..], dst),
                (None, true) => post.row::<false, true>(src, &[], dst),
                (None, false) => post.row::<false, false>(src, &[], dst),
            };
            if let Some((j, i, q)) = bad {
                return Err(SignalError::NonFiniteSample {
                    frame,
                    loop_index: l,
                    chirp: c,
                    rx_slot: slot,
                    sample: j,
                    value: format!("I {i}, Q {q}"),
                });
            }
            st.clipped += clipped;
            st.power_sum += power;
            peak2 = peak2.max(pk);
        }
        st.peak = peak2.sqrt();
        Ok(st)
    }
}

/// The kernels' buffers, borrowed apart from the rest of [`Scratch`].
struct Bufs<'a> {
    fast: &'a mut fast::Scratch,
    many: &'a mut many::Scratch,
    imp: &'a mut ImpairScratch,
}

impl Synthesizer {
    /// Add `echoes` for the RX slots `rx` of timing `t` to `rows` by kernel `how`.
    #[allow(clippy::too_many_arguments)]
    fn sum(
        &self,
        how: Sum,
        c: usize,
        t: &ChirpTiming,
        rx: &[usize],
        echoes: &[Prepared],
        omega: Option<&[f64]>,
        fast_scr: &mut fast::Scratch,
        many_scr: &mut many::Scratch,
        rows: &mut [Complex64],
    ) {
        match how {
            Sum::Reference => reference::accumulate(t, rx, echoes, omega, rows),
            Sum::Gridded => {
                many::accumulate(&self.gridders[c], t, rx, echoes, omega, many_scr, rows)
            }
            Sum::Exact => fast::accumulate(t, rx, echoes, omega, fast_scr, rows),
        }
    }

    /// The rows of chirp `c` (timing `t`) with the impairments ([`crate::impair`]'s model):
    /// the echoes summed at the start frequency `f0 + δf` (per TX when the chirp's TX phases
    /// differ), the coupling's beat signal by the same kernel, then per RX slot
    /// `x_r = P_r·(e^{jψ_t}·E_r + K_r·w)`, `P_r = 10^(g_r/20)·e^{j(ψ_r + φ_c)}`,
    /// `K_r = Σ_{t fired} e^{j(ψ_t + χ_{t,r})}` (the coupling amplitude is in `w`).
    #[allow(clippy::too_many_arguments)]
    fn sum_impaired(
        &self,
        how: Sum,
        c: usize,
        t: &ChirpTiming,
        (imp, ch, jit): (&Impairments, &ChannelFactors, ChirpJitter),
        echoes: &[Prepared],
        omega: Option<&[f64]>,
        scr: Bufs<'_>,
        rows: &mut [Complex64],
    ) {
        let n_rx = self.rx.len();
        let n_tot = t.n_total();
        let f0 = t.f0_hz + jit.freq_offset_hz;
        let zero = Complex64::new(0.0, 0.0);
        // TX phase factors are per echo per TX: sum each TX on its own when they differ.
        let per_tx = t.tx.len() > 1 && ch.tx_differ;
        let common = match t.tx.as_slice() {
            [tx] => ch.tx[*tx],
            _ => Complex64::new(1.0, 0.0),
        };
        if per_tx {
            for &tx in &t.tx {
                retime(&mut scr.imp.timing, t, f0, jit.start_delay_s, Some(tx));
                let ti = scr.imp.timing.as_ref().expect("set by retime");
                scr.imp.tx_rows.clear();
                scr.imp.tx_rows.resize(n_rx * n_tot, zero);
                self.sum(
                    how,
                    c,
                    ti,
                    &self.rx,
                    echoes,
                    omega,
                    scr.fast,
                    scr.many,
                    &mut scr.imp.tx_rows,
                );
                let f = ch.tx[tx];
                for (o, v) in rows.iter_mut().zip(&scr.imp.tx_rows) {
                    *o += f * v;
                }
            }
        } else {
            retime(&mut scr.imp.timing, t, f0, jit.start_delay_s, None);
            let ti = scr.imp.timing.as_ref().expect("set by retime");
            self.sum(
                how, c, ti, &self.rx, echoes, omega, scr.fast, scr.many, rows,
            );
        }
        // The coupling: the same stationary path for every pair, so one beat signal `w` (RX slot
        // 0 of one TX) serves all pairs, each with its own phase.
        let coupling = match (imp.coupling(), t.tx.first()) {
            (Some(k), Some(&tx0)) => {
                retime(&mut scr.imp.timing, t, f0, jit.start_delay_s, Some(tx0));
                let ti = scr.imp.timing.as_ref().expect("set by retime");
                scr.imp.coupling.clear();
                scr.imp.coupling.resize(n_tot, zero);
                self.sum(
                    how,
                    c,
                    ti,
                    &[0],
                    std::slice::from_ref(k),
                    omega,
                    scr.fast,
                    scr.many,
                    &mut scr.imp.coupling,
                );
                true
            }
            _ => false,
        };
        let rot = Complex64::from_polar(1.0, jit.phase_rad);
        for slot in 0..n_rx {
            let p = ch.rx[slot] * rot;
            let m = if per_tx { p } else { p * common };
            let row = &mut rows[slot * n_tot..(slot + 1) * n_tot];
            if coupling {
                let k = p * t
                    .tx
                    .iter()
                    .map(|&tx| ch.coupling[tx][slot])
                    .sum::<Complex64>();
                for (o, w) in row.iter_mut().zip(&scr.imp.coupling) {
                    *o = m * *o + k * w;
                }
            } else {
                for o in row.iter_mut() {
                    *o *= m;
                }
            }
        }
    }
}

/// The receiver back end after the HPF: thermal noise, IQ imbalance (Q branch gain g and phase
/// φ: `Q' = g·(Q·cos φ − I·sin φ)`), DC offset, then ADC rounding and clipping.
struct Post {
    sigma: f64,
    iq_gain: f64,
    iq_cos: f64,
    iq_sin: f64,
    dc_i: f64,
    dc_q: f64,
    lo: f64,
    hi: f64,
}

impl Post {
    /// One RX row; returns (samples beyond full scale, Σ|s|², max |s|², the first sample that
    /// is not finite with its I and Q, if any).
    #[inline(always)]
    fn row<const NOISE: bool, const ADC: bool>(
        &self,
        src: &[Complex64],
        noise: &[f32],
        dst: &mut [Complex32],
    ) -> (u64, f64, f64, Option<(usize, f64, f64)>) {
        let (mut clipped, mut power, mut peak2) = (0u64, 0.0f64, 0.0f64);
        let mut non_finite = None;
        for (j, (o, v)) in dst.iter_mut().zip(src).enumerate() {
            let (mut i, mut q) = (v.re, v.im);
            if NOISE {
                i += self.sigma * noise[2 * j] as f64;
                q += self.sigma * noise[2 * j + 1] as f64;
            }
            let q2 = self.iq_gain * (q * self.iq_cos - i * self.iq_sin) + self.dc_q;
            let i2 = i + self.dc_i;
            let over = (i2 > self.hi) | (i2 < self.lo) | (q2 > self.hi) | (q2 < self.lo);
            clipped += over as u64;
            if !(i2.is_finite() && q2.is_finite()) && non_finite.is_none() {
                non_finite = Some((j, i2, q2));
            }
            let (fi, fq) = if ADC {
                (
                    fast::round_ne(i2).max(self.lo).min(self.hi),
                    fast::round_ne(q2).max(self.lo).min(self.hi),
                )
            } else {
                (i2, q2)
            };
            let p = fi * fi + fq * fq;
            power += p;
            peak2 = peak2.max(p);
            *o = Complex32::new(fi as f32, fq as f32);
        }
        (clipped, power, peak2, non_finite)
    }
}

/// `10·log10(n)`: the SNR gain of an n-point coherent sum (FFT with a rectangular window).
pub fn processing_gain_db(n: usize) -> f64 {
    lin_to_db(n as f64)
}

/// A rejected echo field: its path (built only on failure), value and reason.
type EchoFault = (String, String, &'static str);

fn check_echo(e: &Echo) -> Result<(), EchoFault> {
    // Fast path: one pass of finiteness and sign checks, formatting only on failure.
    let mut ok = e.rcs_m2.is_finite()
        && e.rcs_m2 >= 0.0
        && e.tx_leg_m.is_finite()
        && e.tx_leg_m > 0.0
        && e.rx_leg_m.is_finite()
        && e.rx_leg_m > 0.0
        && e.reflection_gain.is_finite()
        && e.phase_rad.is_finite()
        && e.departure_dir.iter().all(|v| v.is_finite())
        && e.arrival_dir.iter().all(|v| v.is_finite())
        && e.departure_dir.norm_squared() > 0.0
        && e.arrival_dir.norm_squared() > 0.0;
    for row in &e.path {
        for p in row {
            ok &= p.length_m.is_finite()
                && p.length_m >= 0.0
                && p.rate_m_s.is_finite()
                && p.accel_m_s2.is_finite();
        }
    }
    if ok {
        return Ok(());
    }
    let fin = |field: String, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err((field, format!("{v}"), "is not finite"))
        }
    };
    for (tx, row) in e.path.iter().enumerate() {
        for (rx, p) in row.iter().enumerate() {
            fin(format!("path[{tx}][{rx}].length_m"), p.length_m)?;
            fin(format!("path[{tx}][{rx}].rate_m_s"), p.rate_m_s)?;
            fin(format!("path[{tx}][{rx}].accel_m_s2"), p.accel_m_s2)?;
            if p.length_m < 0.0 {
                return Err((
                    format!("path[{tx}][{rx}].length_m"),
                    format!("{}", p.length_m),
                    "must be ≥ 0",
                ));
            }
        }
    }
    fin("rcs_m2".into(), e.rcs_m2)?;
    if e.rcs_m2 < 0.0 {
        return Err(("rcs_m2".into(), format!("{}", e.rcs_m2), "must be ≥ 0"));
    }
    for (name, d) in [
        ("departure_dir", &e.departure_dir),
        ("arrival_dir", &e.arrival_dir),
    ] {
        for (k, v) in d.iter().enumerate() {
            fin(format!("{name}[{k}]"), *v)?;
        }
        if d.norm() == 0.0 {
            return Err((
                name.into(),
                "[0, 0, 0]".into(),
                "must be a non-zero direction",
            ));
        }
    }
    for (name, v) in [("tx_leg_m", e.tx_leg_m), ("rx_leg_m", e.rx_leg_m)] {
        fin(name.into(), v)?;
        if v <= 0.0 {
            return Err((name.into(), format!("{v}"), "must be > 0"));
        }
    }
    fin("reflection_gain".into(), e.reflection_gain)?;
    fin("phase_rad".into(), e.phase_rad)?;
    Ok(())
}
