//! The receiver chain: radar equation, IWR1843BOOST patch-antenna pattern, watts → ADC counts,
//! and the thermal-noise power in counts².
//!
//! ## Radar equation (bistatic form; Skolnik, *Radar Handbook* 3rd ed., eq. 1.1 / §23 bistatic)
//!
//! `P_r = P_t · G_t(û_t) · G_r(û_r) · λ² · σ · Γ² / ((4π)³ · R_t² · R_r²)`  (W)
//!
//! with `P_t = 10^((tx_power_dbm − txOutPower − 30)/10)` W per TX, `G_t`, `G_r` the one-way
//! power gains of the TX and RX patches toward the path's departure / arrival directions, `λ` the
//! wavelength at the centre of the sampled sweep (`RadarConfig::effective_wavelength_m`), `σ` the
//! RCS (m²), `Γ` the product of the specular bounces' amplitude reflection coefficients, `R_t`,
//! `R_r` the unfolded TX-side and RX-side legs (m).
//!
//! ## Antenna pattern (model, not a measured table)
//!
//! One-way power gain `G(û) = G0 · max(cos^qa(az) · cos^qe(el), floor)`, `az = atan2(x, y)`,
//! `el = asin(z)` in the radar frame (x right, y boresight, z up); `cos(az) ≤ 0` (behind the
//! board) gives the floor. `qa = ln ½ / ln cos(HPBW_az/2)` and likewise `qe`, so the pattern is
//! −3 dB at ±HPBW/2. Defaults: `G0` = 10.5 dBi (TI IWR1843BOOST user's guide), HPBW 66° azimuth
//! and 30° elevation (approximate readings of that guide's radiation plots; consistent with the
//! peak gain through `G ≈ 27 000/(θ_az·θ_el)` ≈ 11.4 dBi), floor −30 dB. All antennas share the
//! pattern.
//!
//! ## Watts → counts
//!
//! The cfg's `rxGain` (dB, power) takes the antenna-port power to the ADC input; a complex tone
//! of power `P_fs = 10^((adc_full_scale_dbm − 30)/10)` W there has the full-scale amplitude
//! `FS = 2^(bits−1)` counts. So a path's complex amplitude is
//!
//! `A = FS · sqrt(P_r · G_rx / P_fs)`  (counts),
//!
//! and the thermal noise (white, complex, over the complex sampling band fs) has
//!
//! `E|n|² = k·T0·NF·fs · G_rx / P_fs · FS²`  (counts²),  k = 1.380649e-23 J/K, T0 = 290 K
//! (as RadarSimPy's `P_n = kT0 + G + NF + 10·log10(fs)` in dB).
//!
//! ## SNR of a 10 dBsm corner reflector at 3 m on boresight (defaults, paper cfg)
//!
//! P_t = 12 dBm, G_t = G_r = 10.5 dBi, λ_eff = 3.7858 mm (f_eff = 79.1886 GHz):
//! `P_r = −57.50 dBm`; noise `kT0·NF·fs` = −173.98 + 15 + 67.40 = −91.57 dBm, so the
//! **per-sample SNR is 34.07 dB**; after the 256-point range FFT (rectangular window, coherent
//! gain N) **58.16 dB**; after the 182-loop Doppler FFT **80.76 dB**. At the ADC (rxGain 30 dB):
//! amplitude ≈ 437 counts (1.3 % of the 16-bit full scale), noise ≈ 8.65 counts rms (complex).
//! `tests/snr.rs` asserts these figures.

use crate::echo::Echo;
use crate::error::SignalError;
use crate::settings::SignalSettings;
use egoradar_radar::RadarConfig;
use nalgebra::Vector3;

/// Boltzmann constant (J/K), exact SI value.
pub(crate) const BOLTZMANN_J_PER_K: f64 = 1.380649e-23;
/// Standard noise temperature T0 (K).
pub(crate) const T0_K: f64 = 290.0;

/// The patch-antenna power pattern (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntennaPattern {
    /// Peak one-way power gain (linear).
    pub peak_gain: f64,
    /// Exponent of `cos(az)`.
    pub q_az: f64,
    /// Exponent of `cos(el)`.
    pub q_el: f64,
    /// Floor relative to the peak (linear power).
    pub floor: f64,
}

impl AntennaPattern {
    /// Build from the settings' peak gain, beamwidths and floor.
    pub fn from_settings(s: &SignalSettings) -> Self {
        let q = |hpbw_deg: f64| 0.5f64.ln() / (0.5 * hpbw_deg).to_radians().cos().ln();
        AntennaPattern {
            peak_gain: db_to_lin(s.antenna_gain_dbi),
            q_az: q(s.antenna_azimuth_beamwidth_deg),
            q_el: q(s.antenna_elevation_beamwidth_deg),
            floor: db_to_lin(s.antenna_floor_db),
        }
    }

    /// Pattern relative to the peak (linear power, in `[floor, 1]`) toward `dir` (radar frame,
    /// any non-zero length).
    pub fn relative(&self, dir: &Vector3<f64>) -> f64 {
        let horiz = dir.x.hypot(dir.y);
        let norm = horiz.hypot(dir.z);
        if dir.y <= 0.0 || norm == 0.0 {
            return self.floor;
        }
        let cos_az = dir.y / horiz;
        let cos_el = horiz / norm;
        let p = (self.q_az * cos_az.ln() + self.q_el * cos_el.ln()).exp();
        p.max(self.floor)
    }

    /// One-way power gain toward `dir` (linear).
    pub fn gain(&self, dir: &Vector3<f64>) -> f64 {
        self.peak_gain * self.relative(dir)
    }
}

/// The receiver chain of one configuration: everything between the radar equation and counts.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverChain {
    /// TX power per transmitter after the cfg's back-off (W).
    pub tx_power_w: f64,
    /// `rxGain` of the cfg as a linear power ratio.
    pub rx_gain: f64,
    /// Full-scale complex amplitude `2^(bits−1)` (counts).
    pub full_scale_counts: f64,
    /// ADC-input power of a full-scale complex tone (W).
    pub full_scale_w: f64,
    /// Wavelength used in the radar equation, `c/f_eff` (m).
    pub wavelength_m: f64,
    /// Complex sample rate fs (Hz), the noise bandwidth.
    pub sample_rate_hz: f64,
    /// Noise figure (linear).
    pub noise_factor: f64,
    /// Antenna pattern shared by all TX and RX.
    pub pattern: AntennaPattern,
}

/// `10^(db/10)`.
pub(crate) fn db_to_lin(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// `10·log10(x)`.
pub(crate) fn lin_to_db(x: f64) -> f64 {
    10.0 * x.log10()
}

impl ReceiverChain {
    /// Build from the configuration and settings. `rxGain` values above 63 carry TI's flag bits
    /// (b6–b7: RF gain target); only the low six bits are the gain in dB.
    pub fn new(cfg: &RadarConfig, s: &SignalSettings) -> Result<Self, SignalError> {
        let p = cfg.frame_profile();
        let mut rx_gain_db = p.rx_gain_db;
        if rx_gain_db > 63.0 && rx_gain_db.fract() == 0.0 && rx_gain_db <= 255.0 {
            rx_gain_db = ((rx_gain_db as u32) & 0x3f) as f64;
        }
        if !(0.0..=63.0).contains(&rx_gain_db) {
            return Err(SignalError::UnsupportedConfig(format!(
                "profileCfg rxGain {} dB outside 0–63 dB",
                p.rx_gain_db
            )));
        }
        if !(0.0..=63.0).contains(&p.tx_out_power_backoff_db) {
            return Err(SignalError::UnsupportedConfig(format!(
                "profileCfg txOutPower back-off {} dB outside 0–63 dB",
                p.tx_out_power_backoff_db
            )));
        }
        Ok(ReceiverChain {
            tx_power_w: db_to_lin(s.tx_power_dbm - p.tx_out_power_backoff_db - 30.0),
            rx_gain: db_to_lin(rx_gain_db),
            full_scale_counts: (1u64 << (cfg.adc().bits.bits() - 1)) as f64,
            full_scale_w: db_to_lin(s.adc_full_scale_dbm - 30.0),
            wavelength_m: cfg.effective_wavelength_m(),
            sample_rate_hz: cfg.sample_rate_hz(),
            noise_factor: db_to_lin(s.noise_figure_db),
            pattern: AntennaPattern::from_settings(s),
        })
    }

    /// Received power of one echo per (TX, RX) pair at the antenna port (W), the bistatic radar
    /// equation of the module docs.
    pub fn received_power_w(&self, e: &Echo) -> f64 {
        let g_t = self.pattern.gain(&e.departure_dir);
        let g_r = if e.arrival_dir == e.departure_dir {
            g_t
        } else {
            self.pattern.gain(&e.arrival_dir)
        };
        let four_pi = 4.0 * std::f64::consts::PI;
        self.tx_power_w
            * g_t
            * g_r
            * self.wavelength_m
            * self.wavelength_m
            * e.rcs_m2
            * e.reflection_gain
            * e.reflection_gain
            / (four_pi * four_pi * four_pi * e.tx_leg_m * e.tx_leg_m * e.rx_leg_m * e.rx_leg_m)
    }

    /// Counts per √W at the antenna port: `FS·sqrt(G_rx/P_fs)`.
    pub fn counts_per_sqrt_w(&self) -> f64 {
        self.full_scale_counts * (self.rx_gain / self.full_scale_w).sqrt()
    }

    /// Complex amplitude of one echo per (TX, RX) pair (counts).
    pub fn amplitude_counts(&self, e: &Echo) -> f64 {
        self.received_power_w(e).sqrt() * self.counts_per_sqrt_w()
    }

    /// Input-referred thermal-noise power over the complex band, `k·T0·NF·fs` (W).
    pub fn noise_power_w(&self) -> f64 {
        BOLTZMANN_J_PER_K * T0_K * self.noise_factor * self.sample_rate_hz
    }

    /// Thermal-noise power per complex sample at the ADC (counts²).
    pub fn noise_power_counts2(&self) -> f64 {
        let k = self.counts_per_sqrt_w();
        self.noise_power_w() * k * k
    }
}
