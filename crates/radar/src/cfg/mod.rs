//! The TI mmWave SDK `.cfg`: parsing, device validation, derived figures and writing back.
//!
//! Formulas (TI, "Introduction to mmWave sensing: FMCW radars", and docs/PHYSICS.md §2), SI units:
//! - bandwidth `B = S·N/fs` (Hz); range resolution `Δr = c/(2B)` (m);
//! - max range `R_max = fs·c/(2S)` for complex sampling (IF band `[0, fs)`), `fs·c/(4S)` for real;
//! - chirp repetition `Tc = idle + rampEnd` (s); loop period `T = Σ Tc` over the chirps of one
//!   loop, i.e. the same-TX repetition time (s);
//! - the frequency the slow-time phase sees: `f_eff = f0 + S·(adcStart + (N−1)/(2·fs))` (Hz),
//!   and its wavelength `λ_eff = c/f_eff`;
//! - the Doppler axis, [`RadarConfig::velocity_axis`], the one place v_max and the bin width
//!   are computed: velocity bin `Δv = λ_eff/(2·n_loops·T)`, max velocity `v_max = λ_eff/(4T)`
//!   (m/s). The start-frequency wavelength `c/f0` would put v_max 2.8 % high for the paper cfg
//!   (4.506 instead of 4.381 m/s).

// `CfgError` carries the file, line, command and field by value so that every message is
// complete; it is only built on the error path, so its size (> 128 bytes) costs nothing.
#![allow(clippy::result_large_err)]

mod detect;
mod error;
mod figures;
mod parse;
mod types;
mod write;

pub use error::{CfgError, CfgErrorKind};
pub use parse::{MAX_LINE_BYTES, MAX_TOKENS};
pub use types::*;

use crate::device::{BOARDS, Board, DeviceEvidence, DeviceInfo};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Speed of light in vacuum (m/s).
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

/// The Doppler (slow-time velocity) axis of a frame, from the effective wavelength
/// (TI, "Introduction to mmWave sensing: FMCW radars", velocity resolution and maximum velocity,
/// with `λ` at the sampled-sweep centre; see the module formulas). Radial velocity of Doppler
/// bin `k` is `k·bin_m_s`; the axis spans `[−max_m_s, max_m_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VelocityAxis {
    /// Effective wavelength `λ_eff = c/f_eff` (m).
    pub wavelength_m: f64,
    /// Same-TX repetition time T (s).
    pub loop_period_s: f64,
    /// Loops per frame (the Doppler FFT length before padding).
    pub num_loops: usize,
    /// Doppler bin width `λ_eff/(2·n_loops·T)` (m/s).
    pub bin_m_s: f64,
    /// Maximum unambiguous radial velocity `λ_eff/(4T)` (m/s).
    pub max_m_s: f64,
}

/// Device limits of the IWR1843 used by [`RadarConfig::validate`].
pub mod limits {
    /// Lowest RF frequency (Hz).
    pub const RF_MIN_HZ: f64 = 76e9;
    /// Highest RF frequency (Hz).
    pub const RF_MAX_HZ: f64 = 81e9;
    /// Largest ramp bandwidth (Hz).
    pub const MAX_RAMP_BANDWIDTH_HZ: f64 = 4e9;
    /// Largest complex ADC sample rate (samples/s).
    pub const MAX_COMPLEX_SAMPLE_RATE_HZ: f64 = 12.5e6;
    /// Largest real ADC sample rate (samples/s).
    pub const MAX_REAL_SAMPLE_RATE_HZ: f64 = 25e6;
    /// Receivers on the chip.
    pub const NUM_RX: usize = 4;
    /// Transmitters on the chip.
    pub const NUM_TX: usize = 3;

    use std::sync::atomic::{AtomicU64, Ordering};

    /// Default largest frame (bytes) a configuration may ask for (`--max-frame-bytes`): 64 MiB,
    /// far above any IWR1843 capture (the paper's frame is 2.2 MB) yet small enough that
    /// `simulate` (≈ 3× a frame in memory) and `estimate` (≈ 5×) stay well inside 1 GiB.
    pub const DEFAULT_MAX_FRAME_BYTES: u64 = 64 << 20;

    /// Largest `.cfg` file read (bytes): a device line is at most 256 bytes and a real cfg a
    /// few kB; larger files are refused before they are parsed.
    pub const MAX_CFG_FILE_BYTES: u64 = 1 << 20;

    static MAX_FRAME_BYTES: AtomicU64 = AtomicU64::new(DEFAULT_MAX_FRAME_BYTES);

    /// Set the process-wide frame-size limit checked by `RadarConfig::validate`.
    pub fn set_max_frame_bytes(bytes: u64) {
        MAX_FRAME_BYTES.store(bytes, Ordering::Relaxed);
    }

    /// The process-wide frame-size limit (bytes).
    pub fn max_frame_bytes() -> u64 {
        MAX_FRAME_BYTES.load(Ordering::Relaxed)
    }
}

/// Source line of each typed command (1-based), for error messages from validation.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommandLines {
    /// `channelCfg`.
    pub channel: usize,
    /// `adcCfg`.
    pub adc: usize,
    /// `adcbufCfg`.
    pub adcbuf: usize,
    /// Each `profileCfg`, in order.
    pub profiles: Vec<usize>,
    /// Each `chirpCfg`, in order.
    pub chirps: Vec<usize>,
    /// `frameCfg`.
    pub frame: usize,
}

/// A validated radar configuration: the typed commands plus every other line, verbatim.
///
/// Always validated: the only ways to make one are parsing (`FromStr`, [`RadarConfig::from_file`],
/// [`RadarConfig::parse_for`]), which validates, so its fields are private and read through
/// accessors; it serialises (for reports) but does not deserialise, which would skip validation.
/// To change a configuration, edit its text ([`RadarConfig::to_cfg_string`]) and parse again.
///
/// Equality compares the typed commands and the other commands (not comments or line numbers),
/// which is what "re-parses to the same config" means.
#[derive(Debug, Clone, Serialize)]
pub struct RadarConfig {
    /// `channelCfg`.
    pub(crate) channel: ChannelCfg,
    /// `adcCfg`.
    pub(crate) adc: AdcCfg,
    /// `adcbufCfg`.
    pub(crate) adcbuf: AdcbufCfg,
    /// Every `profileCfg`.
    pub(crate) profiles: Vec<ProfileCfg>,
    /// Every `chirpCfg`.
    pub(crate) chirps: Vec<ChirpCfg>,
    /// `frameCfg`.
    pub(crate) frame: FrameCfg,
    /// All lines in source order (comments and commands), for a faithful rewrite.
    pub(crate) lines: Vec<CfgLine>,
    /// Where each typed command stood.
    pub(crate) line_of: CommandLines,
    /// The device family and board the configuration is read for, and why.
    pub(crate) device: DeviceInfo,
}

impl RadarConfig {
    /// `channelCfg`.
    pub fn channel(&self) -> &ChannelCfg {
        &self.channel
    }
    /// `adcCfg`.
    pub fn adc(&self) -> &AdcCfg {
        &self.adc
    }
    /// `adcbufCfg`.
    pub fn adcbuf(&self) -> &AdcbufCfg {
        &self.adcbuf
    }
    /// Every `profileCfg`, in file order.
    pub fn profiles(&self) -> &[ProfileCfg] {
        &self.profiles
    }
    /// Every `chirpCfg`, in file order.
    pub fn chirps(&self) -> &[ChirpCfg] {
        &self.chirps
    }
    /// `frameCfg`.
    pub fn frame(&self) -> &FrameCfg {
        &self.frame
    }
    /// All lines in source order (comments and commands).
    pub fn lines(&self) -> &[CfgLine] {
        &self.lines
    }
    /// Where each typed command stood (1-based lines).
    pub fn line_of(&self) -> &CommandLines {
        &self.line_of
    }
    /// The device family and board the configuration is read for, and why.
    pub fn device(&self) -> &DeviceInfo {
        &self.device
    }
}

impl PartialEq for RadarConfig {
    fn eq(&self, other: &Self) -> bool {
        self.channel == other.channel
            && self.adc == other.adc
            && self.adcbuf == other.adcbuf
            && self.profiles == other.profiles
            && self.chirps == other.chirps
            && self.frame == other.frame
            && self.other_commands() == other.other_commands()
    }
}

/// The resolved parameters of one chirp of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChirpParams {
    /// Start frequency of this chirp (Hz), including `startFreqVar`.
    pub start_freq_hz: f64,
    /// Slope of this chirp (Hz/s), including `freqSlopeVar`.
    pub slope_hz_per_s: f64,
    /// Idle time before the ramp (s), including `idleTimeVar`.
    pub idle_time_s: f64,
    /// ADC start after the ramp start (s), including `adcStartTimeVar`.
    pub adc_start_time_s: f64,
    /// Ramp end time (s).
    pub ramp_end_time_s: f64,
    /// TX mask (b0 TX1, b1 TX2, b2 TX3).
    pub tx_mask: u8,
}

impl ChirpParams {
    /// Chirp repetition time `idle + rampEnd` (s).
    pub fn repetition_s(&self) -> f64 {
        self.idle_time_s + self.ramp_end_time_s
    }
}

impl std::str::FromStr for RadarConfig {
    type Err = CfgError;
    /// Parse and validate a `.cfg` text, for the board its lines point to.
    fn from_str(text: &str) -> Result<Self, CfgError> {
        Self::parse_for(text, None)
    }
}

impl RadarConfig {
    /// Parse and validate a `.cfg` text for `board`, or (`None`) for the board the file's own
    /// lines point to (`crate::device`).
    pub fn parse_for(text: &str, board: Option<Board>) -> Result<Self, CfgError> {
        let mut cfg = parse::parse_text(text)?;
        cfg.device = match board {
            Some(b) => DeviceInfo {
                family: b.family(),
                evidence: DeviceEvidence::Given,
            },
            None => detect::detect(&cfg),
        };
        cfg.validate()?;
        Ok(cfg)
    }

    /// Read, parse and validate a `.cfg` file; errors carry the file name.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, CfgError> {
        Self::from_file_for(path, None)
    }

    /// Read, parse and validate a `.cfg` file for `board` (`None`: the board its lines point
    /// to); errors carry the file name.
    pub fn from_file_for(path: impl AsRef<Path>, board: Option<Board>) -> Result<Self, CfgError> {
        let path = path.as_ref();
        let io = |msg: String| CfgError::new(0, "", "", CfgErrorKind::Io(msg)).with_path(path);
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| {
                use std::io::Read;
                f.take(limits::MAX_CFG_FILE_BYTES + 1)
                    .read_to_end(&mut bytes)
            })
            .map_err(|e| io(e.to_string()))?;
        if bytes.len() as u64 > limits::MAX_CFG_FILE_BYTES {
            return Err(io(format!(
                "larger than {} bytes, the most a .cfg may hold (a device line is at most {} bytes)",
                limits::MAX_CFG_FILE_BYTES,
                MAX_LINE_BYTES
            )));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            let off = e.utf8_error().valid_up_to();
            let line = e.as_bytes()[..off].iter().filter(|&&b| b == b'\n').count() + 1;
            CfgError::new(
                line,
                "",
                "",
                CfgErrorKind::Io(format!("invalid UTF-8 at byte offset {off}")),
            )
            .with_path(path)
        })?;
        Self::parse_for(&text, board).map_err(|e| e.with_path(path))
    }

    /// The board whose antenna layout and RF band apply (validation guarantees the family has
    /// one).
    pub fn board(&self) -> Board {
        self.device.board().unwrap_or_default()
    }

    /// The evidence's line, for error messages (0 when it concerns no line).
    fn device_line(&self) -> usize {
        match self.device.evidence {
            DeviceEvidence::PlatformComment { line }
            | DeviceEvidence::RangeBiasLength { line, .. } => line,
            _ => 0,
        }
    }

    /// Commands other than the typed ones, in order (tokens, name first).
    pub fn other_commands(&self) -> Vec<&[String]> {
        self.lines
            .iter()
            .filter_map(|l| match l {
                CfgLine::Command(t) if !write::is_typed(&t[0]) => Some(t.as_slice()),
                _ => None,
            })
            .collect()
    }

    /// The profile with this id.
    pub fn profile(&self, id: u8) -> Option<&ProfileCfg> {
        self.profiles.iter().find(|p| p.id == id)
    }

    /// The `chirpCfg` that defines chirp index `idx`.
    pub fn chirp_cfg(&self, idx: u16) -> Option<&ChirpCfg> {
        self.chirps
            .iter()
            .find(|c| c.start_idx <= idx && idx <= c.end_idx)
    }

    /// The profile used by the frame (validation guarantees there is exactly one).
    pub fn frame_profile(&self) -> &ProfileCfg {
        let c = self
            .chirp_cfg(self.frame.chirp_start_idx)
            .expect("validated config defines its chirps");
        self.profile(c.profile_id)
            .expect("validated config defines its profiles")
    }

    /// Chirps per loop (`chirpEndIndex − chirpStartIndex + 1` of `frameCfg`).
    pub fn chirps_per_loop(&self) -> usize {
        (self.frame.chirp_end_idx - self.frame.chirp_start_idx + 1) as usize
    }

    /// Loops per frame.
    pub fn num_loops(&self) -> usize {
        self.frame.num_loops as usize
    }

    /// Parameters of chirp `c` of the loop (0-based within the loop).
    pub fn chirp_params(&self, c: usize) -> ChirpParams {
        let idx = self.frame.chirp_start_idx + c as u16;
        let ch = self
            .chirp_cfg(idx)
            .expect("validated config defines its chirps");
        let p = self
            .profile(ch.profile_id)
            .expect("validated config defines its profiles");
        ChirpParams {
            start_freq_hz: p.start_freq_hz() + ch.start_freq_var_hz,
            slope_hz_per_s: p.slope_hz_per_s() + ch.slope_var_khz_per_us * 1e9,
            idle_time_s: p.idle_time_s() + ch.idle_time_var_us * 1e-6,
            adc_start_time_s: p.adc_start_time_s() + ch.adc_start_time_var_us * 1e-6,
            ramp_end_time_s: p.ramp_end_time_s(),
            tx_mask: ch.tx_mask,
        }
    }

    /// TX mask of chirp `c` of the loop.
    pub fn chirp_tx_mask(&self, c: usize) -> u8 {
        self.chirp_params(c).tx_mask
    }

    /// Enabled receivers, 0-based ascending (the order of the `.bin`).
    pub fn rx_indices(&self) -> Vec<usize> {
        (0..limits::NUM_RX)
            .filter(|i| self.channel.rx_mask & (1 << i) != 0)
            .collect()
    }

    /// Number of enabled receivers.
    pub fn num_rx(&self) -> usize {
        self.channel.rx_mask.count_ones() as usize
    }

    /// Number of distinct transmitters used by the frame's chirps.
    pub fn num_tx(&self) -> usize {
        let mut m = 0u8;
        for c in 0..self.chirps_per_loop() {
            m |= self.chirp_tx_mask(c);
        }
        m.count_ones() as usize
    }

    /// Complex samples per chirp.
    pub fn num_adc_samples(&self) -> usize {
        self.frame_profile().num_adc_samples as usize
    }

    /// Start frequency f0 (Hz).
    pub fn start_freq_hz(&self) -> f64 {
        self.frame_profile().start_freq_hz()
    }

    /// Slope S (Hz/s).
    pub fn slope_hz_per_s(&self) -> f64 {
        self.frame_profile().slope_hz_per_s()
    }

    /// ADC sample rate fs (Hz).
    pub fn sample_rate_hz(&self) -> f64 {
        self.frame_profile().sample_rate_hz()
    }

    /// Wavelength at the start frequency, `λ = c/f0` (m).
    pub fn wavelength_m(&self) -> f64 {
        SPEED_OF_LIGHT_M_S / self.start_freq_hz()
    }

    /// Centre of the sampled sweep, `f_eff = f0 + S·(adcStart + (N−1)/(2·fs))` (Hz): the
    /// frequency whose wavelength the slow-time phase of a range bin sees (docs/PHYSICS.md §2).
    pub fn adc_center_freq_hz(&self) -> f64 {
        let p = self.frame_profile();
        let n = p.num_adc_samples as f64;
        p.start_freq_hz()
            + p.slope_hz_per_s() * (p.adc_start_time_s() + (n - 1.0) / (2.0 * p.sample_rate_hz()))
    }

    /// Wavelength at the sampled-sweep centre, `λ_eff = c/f_eff` (m). Use this for every
    /// phase- or Doppler-derived velocity.
    pub fn effective_wavelength_m(&self) -> f64 {
        SPEED_OF_LIGHT_M_S / self.adc_center_freq_hz()
    }

    /// Sampled bandwidth `B = S·N/fs` (Hz).
    pub fn bandwidth_hz(&self) -> f64 {
        self.slope_hz_per_s().abs() * self.num_adc_samples() as f64 / self.sample_rate_hz()
    }

    /// Range resolution `c/(2B)` (m).
    pub fn range_resolution_m(&self) -> f64 {
        SPEED_OF_LIGHT_M_S / (2.0 * self.bandwidth_hz())
    }

    /// Maximum range `fs·c/(2S)` (complex) or `fs·c/(4S)` (real) (m).
    pub fn max_range_m(&self) -> f64 {
        let r = self.sample_rate_hz() * SPEED_OF_LIGHT_M_S / (2.0 * self.slope_hz_per_s().abs());
        if self.adc.format.is_complex() {
            r
        } else {
            r / 2.0
        }
    }

    /// Chirp repetition time `Tc = idle + rampEnd` of the frame's profile (s).
    pub fn chirp_repetition_s(&self) -> f64 {
        let p = self.frame_profile();
        p.idle_time_s() + p.ramp_end_time_s()
    }

    /// Loop period `T`: the sum of the chirp repetition times of one loop, i.e. the same-TX
    /// repetition time (s).
    pub fn loop_period_s(&self) -> f64 {
        (0..self.chirps_per_loop())
            .map(|c| self.chirp_params(c).repetition_s())
            .sum()
    }

    /// The slow-time (Doppler) velocity axis, from the effective wavelength `λ_eff` (the
    /// sampled-sweep centre): the one function every v_max, Doppler bin width and band edge in
    /// the workspace comes from (scene validation, estimators, bench, plots).
    pub fn velocity_axis(&self) -> VelocityAxis {
        let lambda = self.effective_wavelength_m();
        let t = self.loop_period_s();
        let loops = self.num_loops();
        VelocityAxis {
            wavelength_m: lambda,
            loop_period_s: t,
            num_loops: loops,
            bin_m_s: lambda / (2.0 * loops as f64 * t),
            max_m_s: lambda / (4.0 * t),
        }
    }

    /// Doppler bin width `λ_eff/(2·n_loops·T)` (m/s); `velocity_axis().bin_m_s`.
    pub fn velocity_resolution_m_s(&self) -> f64 {
        self.velocity_axis().bin_m_s
    }

    /// Maximum unambiguous radial velocity `λ_eff/(4T)` (m/s); `velocity_axis().max_m_s`.
    pub fn max_velocity_m_s(&self) -> f64 {
        self.velocity_axis().max_m_s
    }

    /// Frame period (s).
    pub fn frame_period_s(&self) -> f64 {
        self.frame.frame_period_ms * 1e-3
    }

    /// Active (chirping) time of a frame, `n_loops·T` (s).
    pub fn frame_active_time_s(&self) -> f64 {
        self.num_loops() as f64 * self.loop_period_s()
    }

    /// Bytes of one word-stream sample: 4 for complex (I and Q int16), 2 for real.
    pub fn bytes_per_sample(&self) -> usize {
        if self.adc.format.is_complex() { 4 } else { 2 }
    }

    /// Bytes of one frame in a DCA1000 capture: loops·chirps·n_rx·N·(4 complex | 2 real).
    pub fn bytes_per_frame(&self) -> usize {
        self.num_loops()
            * self.chirps_per_loop()
            * self.num_rx()
            * self.num_adc_samples()
            * self.bytes_per_sample()
    }

    /// Word order of complex samples in the DCA1000 stream (from `adcbufCfg` SampleSwap).
    pub fn iq_order(&self) -> IqOrder {
        if self.adcbuf.sample_swap == 0 {
            IqOrder::IQ
        } else {
            IqOrder::QI
        }
    }

    /// Time of the ramp start of chirp `c` in loop `l` of frame `f`, from the first frame's
    /// trigger (s): `trigger_delay + f·period + l·T + Σ_{c'<c} Tc(c') + idle(c)`.
    pub fn chirp_ramp_start_s(&self, frame: u64, l: usize, c: usize) -> f64 {
        let before: f64 = (0..c).map(|k| self.chirp_params(k).repetition_s()).sum();
        self.frame.trigger_delay_ms * 1e-3
            + frame as f64 * self.frame_period_s()
            + l as f64 * self.loop_period_s()
            + before
            + self.chirp_params(c).idle_time_s
    }

    /// Check the configuration against the IWR1843's limits; the error names the offending line.
    pub fn validate(&self) -> Result<(), CfgError> {
        let frame_line = self.line_of.frame;
        let Some(board) = self.device.board() else {
            let names: Vec<&str> = BOARDS.iter().map(|b| b.name()).collect();
            return Err(CfgError::new(
                self.device_line(),
                "",
                "",
                CfgErrorKind::Unsupported(format!(
                    "device family {} ({}) has no known antenna layout; supported boards: {} (if the board has one of these layouts, name it with --device)",
                    self.device.family.name(),
                    self.device.evidence,
                    names.join(", ")
                )),
            ));
        };
        if board.num_tx() < 3 && self.channel.tx_mask & 0b100 != 0 {
            return Err(CfgError::new(
                self.line_of.channel,
                "channelCfg",
                "txChannelEn",
                CfgErrorKind::OutOfRange(format!(
                    "mask {} enables TX3, which the {board} does not have ({} transmitters; board from: {})",
                    self.channel.tx_mask,
                    board.num_tx(),
                    self.device.evidence
                )),
            ));
        }
        let err = |line: usize, cmd: &str, field: &str, msg: String| {
            CfgError::new(line, cmd, field, CfgErrorKind::OutOfRange(msg))
        };
        // Every chirp index of the frame is defined exactly once, with a defined profile whose TX are enabled.
        let mut profile_id = None;
        for idx in self.frame.chirp_start_idx..=self.frame.chirp_end_idx {
            let n = self
                .chirps
                .iter()
                .filter(|c| c.start_idx <= idx && idx <= c.end_idx)
                .count();
            if n != 1 {
                return Err(err(
                    frame_line,
                    "frameCfg",
                    "chirpEndIndex",
                    format!("chirp index {idx} is defined by {n} chirpCfg lines; exactly 1 needed"),
                ));
            }
            let (ci, ch) = self
                .chirps
                .iter()
                .enumerate()
                .find(|(_, c)| c.start_idx <= idx && idx <= c.end_idx)
                .expect("counted above");
            let cl = self.line_of.chirps.get(ci).copied().unwrap_or(0);
            if self.profile(ch.profile_id).is_none() {
                return Err(err(
                    cl,
                    "chirpCfg",
                    "profileId",
                    format!("profile {} is not defined", ch.profile_id),
                ));
            }
            match profile_id {
                None => profile_id = Some(ch.profile_id),
                Some(p) if p != ch.profile_id => {
                    return Err(CfgError::new(
                        cl,
                        "chirpCfg",
                        "profileId",
                        CfgErrorKind::Unsupported(format!(
                            "chirps of one frame use profiles {p} and {}; one profile per frame is supported",
                            ch.profile_id
                        )),
                    ));
                }
                _ => {}
            }
            if ch.tx_mask == 0 {
                return Err(err(
                    cl,
                    "chirpCfg",
                    "txEnable",
                    "no transmitter enabled".into(),
                ));
            }
            if ch.tx_mask & !self.channel.tx_mask != 0 {
                return Err(err(
                    cl,
                    "chirpCfg",
                    "txEnable",
                    format!(
                        "mask {} uses a transmitter not enabled by channelCfg txChannelEn {}",
                        ch.tx_mask, self.channel.tx_mask
                    ),
                ));
            }
            if ch.slope_var_khz_per_us != 0.0 || ch.start_freq_var_hz != 0.0 {
                // Supported, but each chirp must still satisfy the RF limits below.
            }
        }
        let pi = self
            .profiles
            .iter()
            .position(|p| Some(p.id) == profile_id)
            .expect("checked above");
        let p = &self.profiles[pi];
        let pl = self.line_of.profiles.get(pi).copied().unwrap_or(0);
        let perr = |field: &str, msg: String| err(pl, "profileCfg", field, msg);
        if p.slope_mhz_per_us == 0.0 {
            return Err(perr("freqSlopeConst", "slope must not be zero".into()));
        }
        if p.sample_rate_ksps <= 0.0 {
            return Err(perr(
                "digOutSampleRate",
                "sample rate must be positive".into(),
            ));
        }
        let max_fs = if self.adc.format.is_complex() {
            limits::MAX_COMPLEX_SAMPLE_RATE_HZ
        } else {
            limits::MAX_REAL_SAMPLE_RATE_HZ
        };
        if p.sample_rate_hz() > max_fs {
            return Err(perr(
                "digOutSampleRate",
                format!(
                    "{} ksps exceeds the IWR1843 ADC limit of {} ksps for this adcCfg format",
                    p.sample_rate_ksps,
                    max_fs / 1e3
                ),
            ));
        }
        if p.idle_time_us < 0.0 {
            return Err(perr(
                "idleTime",
                format!("{} µs must not be negative", p.idle_time_us),
            ));
        }
        if p.adc_start_time_us < 0.0 {
            return Err(perr(
                "adcStartTime",
                format!("{} µs must not be negative", p.adc_start_time_us),
            ));
        }
        if p.ramp_end_time_us <= 0.0 {
            return Err(perr(
                "rampEndTime",
                format!("{} µs must be positive", p.ramp_end_time_us),
            ));
        }
        for c in 0..self.chirps_per_loop() {
            let cp = self.chirp_params(c);
            let cl = self
                .chirps
                .iter()
                .position(|ch| {
                    let idx = self.frame.chirp_start_idx as usize + c;
                    ch.start_idx as usize <= idx && idx <= ch.end_idx as usize
                })
                .and_then(|ci| self.line_of.chirps.get(ci).copied())
                .unwrap_or(0);
            if cp.idle_time_s < 0.0 {
                return Err(err(
                    cl,
                    "chirpCfg",
                    "idleTimeVar",
                    format!(
                        "idle time {:.3} µs (idleTime + idleTimeVar) is negative",
                        cp.idle_time_s * 1e6
                    ),
                ));
            }
            if cp.adc_start_time_s < 0.0 {
                return Err(err(
                    cl,
                    "chirpCfg",
                    "adcStartTimeVar",
                    format!(
                        "ADC start {:.3} µs (adcStartTime + adcStartTimeVar) is negative",
                        cp.adc_start_time_s * 1e6
                    ),
                ));
            }
            let window_end_s = cp.adc_start_time_s + p.num_adc_samples as f64 / p.sample_rate_hz();
            if window_end_s > cp.ramp_end_time_s * (1.0 + 1e-12) {
                return Err(perr(
                    "rampEndTime",
                    format!(
                        "sampling window ends at {:.3} µs (adcStartTime + numAdcSamples/digOutSampleRate), after the ramp end at {} µs",
                        window_end_s * 1e6,
                        p.ramp_end_time_us
                    ),
                ));
            }
            let ramp_bw = (cp.slope_hz_per_s * cp.ramp_end_time_s).abs();
            if ramp_bw > limits::MAX_RAMP_BANDWIDTH_HZ * (1.0 + 1e-12) {
                return Err(perr(
                    "freqSlopeConst",
                    format!(
                        "ramp bandwidth {:.4} GHz (slope × rampEndTime) exceeds the 4 GHz limit",
                        ramp_bw / 1e9
                    ),
                ));
            }
            let f_end = cp.start_freq_hz + cp.slope_hz_per_s * cp.ramp_end_time_s;
            let (lo, hi) = (cp.start_freq_hz.min(f_end), cp.start_freq_hz.max(f_end));
            let (band_lo, band_hi) = board.rf_band_hz();
            if lo < band_lo * (1.0 - 1e-12) || hi > band_hi * (1.0 + 1e-12) {
                return Err(perr(
                    "startFreq",
                    format!(
                        "sweep {}–{} GHz leaves the {board}'s {}–{} GHz band (board from: {})",
                        short_ghz(lo / 1e9),
                        short_ghz(hi / 1e9),
                        band_lo / 1e9,
                        band_hi / 1e9,
                        self.device.evidence
                    ),
                ));
            }
        }
        // The DCA1000 packs complex samples in lane pairs (A0 A1 B0 B1): an odd number of
        // samples per frame cannot be written or read (`BinLayout`).
        let samples =
            self.num_loops() * self.chirps_per_loop() * self.num_rx() * p.num_adc_samples as usize;
        if self.adc.format.is_complex() && !samples.is_multiple_of(2) {
            return Err(perr(
                "numAdcSamples",
                format!(
                    "a frame of {} loops × {} chirps × {} RX × {} samples = {samples} complex samples is odd and cannot be packed in the DCA1000's lane pairs (A0 A1 B0 B1); make one of them even",
                    self.num_loops(),
                    self.chirps_per_loop(),
                    self.num_rx(),
                    p.num_adc_samples
                ),
            ));
        }
        let bytes = samples as u64 * self.bytes_per_sample() as u64;
        let max = limits::max_frame_bytes();
        if bytes > max {
            return Err(err(
                frame_line,
                "frameCfg",
                "numLoops",
                format!(
                    "a frame is {bytes} bytes ({} loops × {} chirps × {} RX × {} samples × {} B), more than the limit of {max} bytes (--max-frame-bytes); simulating it would need about {} MB of memory, estimating about {} MB",
                    self.num_loops(),
                    self.chirps_per_loop(),
                    self.num_rx(),
                    p.num_adc_samples,
                    self.bytes_per_sample(),
                    3 * bytes / 1_000_000,
                    5 * bytes / 1_000_000
                ),
            ));
        }
        let active = self.frame_active_time_s();
        if active > self.frame_period_s() * (1.0 + 1e-12) {
            return Err(err(
                frame_line,
                "frameCfg",
                "framePeriodicity",
                format!(
                    "frame active time {:.3} ms (numLoops × loop period) exceeds the period {} ms",
                    active * 1e3,
                    self.frame.frame_period_ms
                ),
            ));
        }
        if self.adcbuf.output_fmt == 1 && self.adc.format.is_complex()
            || self.adcbuf.output_fmt == 0 && !self.adc.format.is_complex()
        {
            return Err(err(
                self.line_of.adcbuf,
                "adcbufCfg",
                "adcOutputFmt",
                format!(
                    "{} disagrees with adcCfg adcOutputFmt {} (0 = complex here, 1 = real)",
                    self.adcbuf.output_fmt,
                    self.adc.format.code()
                ),
            ));
        }
        Ok(())
    }

    /// The `.cfg` text of this configuration; it re-parses to an equal config.
    pub fn to_cfg_string(&self) -> String {
        write::write_cfg(self)
    }
}

/// A frequency in GHz for a message: four decimals, in exponent form beyond 10⁶ GHz (a value
/// such as 1e308 Hz would otherwise print 300 digits).
fn short_ghz(ghz: f64) -> String {
    if ghz.abs() < 1e6 {
        format!("{ghz:.4}")
    } else {
        format!("{ghz:.4e}")
    }
}
