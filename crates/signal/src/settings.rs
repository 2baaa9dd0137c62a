//! `SignalSettings`: which impairments are on and the receiver-chain figures, as a scene file's
//! `[signal]` TOML table.

use crate::error::SignalError;
use serde::{Deserialize, Serialize};

/// Settings of the synthesiser. `Default` is a realistic IWR1843BOOST (thermal and phase noise
/// on, IF high-pass on, ADC rounding and clipping on, no DC offset or IQ imbalance);
/// [`SignalSettings::noiseless`] turns every impairment off and returns exact floats.
///
/// In a scene file every field is optional (`#[serde(default)]`) and unknown fields are an
/// error, e.g.
///
/// ```toml
/// [signal]
/// noise_figure_db = 15.0
/// phase_noise = false
/// iq_phase_imbalance_deg = 1.5
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SignalSettings {
    /// Add complex white thermal noise of power `k·T0·NF·fs` (input-referred, W), times the
    /// receiver gain, at the ADC input (after the IF high-pass). Default `true`.
    pub thermal_noise: bool,
    /// Receiver noise figure NF (dB). Default 15 dB: IWR1843 data sheet, 77–81 GHz band
    /// (14 dB at 76–77 GHz).
    pub noise_figure_db: f64,
    /// Add LO phase noise (one synthesiser shared by all TX and RX, so the beat signal carries
    /// `φ(t) − φ(t − τ)`, range-correlated). Default `true`.
    pub phase_noise: bool,
    /// Single-sideband phase-noise PSD of the synthesiser at RF, as `[offset_hz, dbc_per_hz]`
    /// points with strictly increasing offsets; interpolated linearly in dB over log10
    /// frequency, flat below the first point, falling at −20 dB/decade beyond the last.
    /// Default: an assumed PLL shape (in-band plateau ≈ −85…−89 dBc/Hz, loop corner ≈ 300 kHz)
    /// anchored at the IWR1843 data sheet's −93 dBc/Hz at 1 MHz (77–81 GHz).
    #[serde(deserialize_with = "egoradar_radar::exact_array::vec_of_arrays")]
    pub phase_noise_psd: Vec<[f64; 2]>,
    /// DC offset added to I at the ADC input (ADC counts). Default 0.
    pub dc_offset_i_counts: f64,
    /// DC offset added to Q at the ADC input (ADC counts). Default 0.
    pub dc_offset_q_counts: f64,
    /// IQ gain imbalance `20·log10(g_Q/g_I)` (dB): `Q' = g·(Q·cos φ − I·sin φ)`. Default 0.
    pub iq_gain_imbalance_db: f64,
    /// IQ phase imbalance φ (degrees), same model. Default 0.
    pub iq_phase_imbalance_deg: f64,
    /// Apply the IF high-pass of `profileCfg` (`hpfCornerFreq1`, `hpfCornerFreq2`: two one-pole
    /// sections) to the echoes, per chirp in fast time. Default `true`.
    pub hpf: bool,
    /// Round to integer ADC counts and clip at the `adcCfg` bit depth. When `false` samples stay
    /// exact floats (beyond-full-scale samples are still counted). Default `true`.
    pub adc: bool,
    /// Transmit power per TX at full power (dBm), before the cfg's `txOutPower` back-off.
    /// Default 12 dBm (IWR1843 data sheet).
    pub tx_power_dbm: f64,
    /// Peak gain of each TX and RX patch antenna (dBi). Default 10.5 dBi (TI IWR1843BOOST
    /// user's guide: > 10.5 dBi over 76–81 GHz).
    pub antenna_gain_dbi: f64,
    /// One-way half-power (−3 dB) beamwidth in azimuth (degrees). Default 66° (≈ ±33°), an
    /// approximate reading of the IWR1843BOOST user's guide azimuth pattern.
    pub antenna_azimuth_beamwidth_deg: f64,
    /// One-way half-power beamwidth in elevation (degrees). Default 30° (≈ ±15°), an
    /// approximate reading of the guide's elevation pattern (series-fed patches in z).
    pub antenna_elevation_beamwidth_deg: f64,
    /// Floor of the one-way power pattern relative to the peak (dB), reached behind the board
    /// and far off boresight. Default −30 dB.
    pub antenna_floor_db: f64,
    /// Power at the ADC input of a complex tone of full-scale amplitude `|I + jQ| = 2^(bits−1)`
    /// counts (dBm), i.e. the receiver's conversion from watts to counts together with the cfg's
    /// `rxGain`. Default +10 dBm: a modelling choice that puts thermal noise at rxGain 30 dB,
    /// NF 15 dB, 5.5 Msps at ≈ 6 counts rms per I/Q component (16-bit), near the 12-bit ADC's
    /// step of 16 counts, as real DCA1000 captures show.
    pub adc_full_scale_dbm: f64,
    /// Echo-summing path: `"exact"` (the per-sample phasor-recurrence kernel), `"fast"` (the
    /// gridded non-uniform-FFT path for many echoes, within ≈ 1e-6 rms of each echo's amplitude
    /// of the exact kernel) or `"auto"` (fast from `AUTO_MIN_JOBS` echo-TX jobs per chirp, the
    /// measured crossover). Default `"exact"` (what the golden captures pin; the gridded path is
    /// faster from ≈ 20 echoes per chirp, docs/PERFORMANCE.md). The environment variable
    /// `EGORADAR_SYNTHESIS` overrides it.
    pub synthesis: Synthesis,
    /// The radar's own non-idealities beyond thermal and phase noise (chirp-to-chirp jitter,
    /// channel mismatch after calibration, TX→RX coupling); all off by default. Not a
    /// `[signal]` key: a scene sets them through its `[realism.radar]` table (the `lab`
    /// profile, `docs/REALISM.md`), so they have one source; serialised (capture metadata)
    /// only when one is on.
    #[serde(skip_deserializing, skip_serializing_if = "RadarImpairments::is_off")]
    pub impairments: RadarImpairments,
}

/// The radar non-idealities of the `lab` realism profile (`docs/REALISM.md`, "Radar"). Every
/// field at 0 (or `None`) is off, and all of them off leave the synthesised frame bit for bit
/// as without them. Random draws come from their own streams of the capture seed (never from
/// the thermal/phase-noise stream of a chirp), so switching one on leaves every other draw as
/// it was.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RadarImpairments {
    /// RMS chirp-to-chirp phase jitter of the transmitted chirp that the receive mixer does
    /// not share (deg): one Gaussian phase `φ_c ~ N(0, σ²)` per chirp (frame, loop, chirp),
    /// common to every RX and TX of it; every echo's beat sample (and the coupling's) is
    /// multiplied by `e^{jφ_c}`. `[0, 45)`.
    pub chirp_phase_jitter_deg: f64,
    /// RMS chirp-to-chirp start-frequency jitter (Hz): one Gaussian offset `δf ~ N(0, σ²)` per
    /// chirp added to the chirp's start frequency `f0` (TX and LO together, so the beat tone
    /// keeps its frequency `S·τ` and gains the phase `2π·δf·τ` rad). `[0, 10 MHz]`.
    pub chirp_freq_jitter_hz: f64,
    /// Chirp start jitter relative to the ADC sampling (s): each chirp's RF ramp starts either
    /// on time or this much late (equal odds, per (frame, loop, chirp)), so its ADC samples
    /// fall `δ_k ∈ {0, δ}` earlier in the ramp: the beat tone of an echo gains the phase
    /// `−2π·S·τ·δ_k` (its IF frequency times the delay; TI SPRACV2 describes this 0/1.1 ns
    /// bimodal jitter of the AWR1843). Applied as `u → u − δ_k` in every kernel; the path
    /// lengths keep the undelayed time, an error `|L̇|·δ_k` ≤ 4.4e-9 m at 4 m/s and 1.1 ns
    /// (1.5e-5 rad of carrier phase). `[0, 100 ns]`.
    pub chirp_start_jitter_s: f64,
    /// Residual RX gain mismatch after calibration (dB): each physical RX's gain `g_r` drawn
    /// uniformly within `±` this once per capture (the data sheets state the residual as a
    /// `±` bound); the echoes (and coupling) of RX r are scaled by `10^(g_r/20)` (thermal
    /// noise is not: the residual is the signal path's). `[0, 6]`.
    pub rx_gain_mismatch_db: f64,
    /// Residual RX phase mismatch after calibration (deg): `ψ_r` uniform within `±` this per
    /// physical RX per capture; the echoes of RX r are multiplied by `e^{jψ_r}`. `[0, 180)`.
    pub rx_phase_mismatch_deg: f64,
    /// Residual TX phase mismatch after calibration (deg): `ψ_t` uniform within `±` this per
    /// physical TX per capture; every echo through TX t is multiplied by `e^{jψ_t}` (per TX,
    /// also when a chirp fires several). `[0, 180)`.
    pub tx_phase_mismatch_deg: f64,
    /// TX→RX coupling (antenna and package leakage): `None` = off.
    pub coupling: Option<Coupling>,
}

/// TX→RX leakage: a stationary echo of fixed short path length per (firing TX, RX) pair,
/// `A_k·e^{j(2π(f0·τ_k + S·τ_k·u − S·τ_k²/2) + χ_{t,r} + τ_k·ω_n)}` with `τ_k = path_m/c`, a
/// phase `χ_{t,r}` per pair drawn uniformly per capture, the LO phase noise `τ_k·ω_n` of any
/// echo of that delay, and the chirp's jitter and channel errors. Summed by the same kernel as
/// the scene's echoes, then IF high-pass, noise and ADC (which may clip it). Not a scene echo
/// in [`crate::FrameStats`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    /// Its power per (TX, RX) pair at the ADC input before the IF high-pass (and before the
    /// channel errors), relative to a full-scale complex tone of amplitude `2^(bits−1)` counts
    /// (dBFS): `A_k = 2^(bits−1)·10^(level_dbfs/20)` counts. At most +40 dBFS: the IF
    /// high-pass takes tens of dB off the leakage's low beat frequency, so levels above full
    /// scale before it are physical; beyond 100× full scale the receiver is no longer the
    /// linear chain this model is.
    pub level_dbfs: f64,
    /// Its round-trip electrical path length `L_k` (m), in (0, 1]: beat frequency `S·L_k/c`,
    /// i.e. at the range `L_k/2`.
    pub path_m: f64,
}

/// The error of a setting `field` of `value` that breaks `reason`.
fn invalid(field: &'static str, value: f64, reason: &'static str) -> Result<(), SignalError> {
    Err(SignalError::InvalidSetting {
        field,
        value: egoradar_radar::compact_number(value),
        reason,
    })
}

impl RadarImpairments {
    /// Whether every impairment is off.
    pub fn is_off(&self) -> bool {
        *self == RadarImpairments::default()
    }
}

/// Which echo-summing path [`crate::Synthesizer`] uses (`[signal] synthesis`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Synthesis {
    /// The exact per-sample kernel for every chirp (the default).
    #[default]
    Exact,
    /// The gridded many-echo path for every chirp.
    Fast,
    /// Gridded for chirps with many echoes, exact for few.
    Auto,
}

impl Synthesis {
    /// Parse `exact`, `fast` or `auto`.
    pub fn parse(s: &str) -> Option<Synthesis> {
        match s.trim() {
            "exact" => Some(Synthesis::Exact),
            "fast" => Some(Synthesis::Fast),
            "auto" => Some(Synthesis::Auto),
            _ => None,
        }
    }
}

impl Default for SignalSettings {
    fn default() -> Self {
        SignalSettings {
            thermal_noise: true,
            noise_figure_db: 15.0,
            phase_noise: true,
            phase_noise_psd: vec![
                [1e4, -85.0],
                [1e5, -88.0],
                [3e5, -89.0],
                [1e6, -93.0],
                [3e6, -103.0],
                [1e7, -113.0],
            ],
            dc_offset_i_counts: 0.0,
            dc_offset_q_counts: 0.0,
            iq_gain_imbalance_db: 0.0,
            iq_phase_imbalance_deg: 0.0,
            hpf: true,
            adc: true,
            tx_power_dbm: 12.0,
            antenna_gain_dbi: 10.5,
            antenna_azimuth_beamwidth_deg: 66.0,
            antenna_elevation_beamwidth_deg: 30.0,
            antenna_floor_db: -30.0,
            adc_full_scale_dbm: 10.0,
            synthesis: Synthesis::Exact,
            impairments: RadarImpairments::default(),
        }
    }
}

impl SignalSettings {
    /// Every impairment off, no ADC rounding or clipping: the output is the exact sum of the
    /// echoes' beat signals (in counts, with the same radar-equation amplitudes).
    pub fn noiseless() -> Self {
        SignalSettings::default().without_impairments()
    }

    /// These settings with every impairment off and no ADC rounding or clipping, keeping the
    /// radar-equation figures (power, antenna gains and beams, full scale) and the synthesis
    /// path: the exact sum of the echoes' beat signals a scene's own radar would see.
    pub fn without_impairments(&self) -> Self {
        SignalSettings {
            thermal_noise: false,
            phase_noise: false,
            dc_offset_i_counts: 0.0,
            dc_offset_q_counts: 0.0,
            iq_gain_imbalance_db: 0.0,
            iq_phase_imbalance_deg: 0.0,
            hpf: false,
            adc: false,
            impairments: RadarImpairments::default(),
            ..self.clone()
        }
    }

    /// Check every field's physical range.
    pub fn validate(&self) -> Result<(), SignalError> {
        let bad = invalid;
        let finite = [
            ("noise_figure_db", self.noise_figure_db),
            ("dc_offset_i_counts", self.dc_offset_i_counts),
            ("dc_offset_q_counts", self.dc_offset_q_counts),
            ("iq_gain_imbalance_db", self.iq_gain_imbalance_db),
            ("iq_phase_imbalance_deg", self.iq_phase_imbalance_deg),
            ("tx_power_dbm", self.tx_power_dbm),
            ("antenna_gain_dbi", self.antenna_gain_dbi),
            (
                "antenna_azimuth_beamwidth_deg",
                self.antenna_azimuth_beamwidth_deg,
            ),
            (
                "antenna_elevation_beamwidth_deg",
                self.antenna_elevation_beamwidth_deg,
            ),
            ("antenna_floor_db", self.antenna_floor_db),
            ("adc_full_scale_dbm", self.adc_full_scale_dbm),
        ];
        for (field, v) in finite {
            if !v.is_finite() {
                return bad(field, v, "must be finite");
            }
        }
        // Ranges wide around any single-chip radar (the IWR1843: NF 14–15 dB, 12 dBm per TX,
        // ≈ 10 dBi patches); outside them the radar equation and the receiver chain leave
        // the 16-bit ADC all noise, all clipped or all zero (or overflow).
        for (field, v, lo, hi, reason) in [
            // Noise figures far above a receiver's are how the SNR sweeps reach low SNR.
            (
                "noise_figure_db",
                self.noise_figure_db,
                0.0,
                200.0,
                "must be in [0, 200] dB",
            ),
            (
                "tx_power_dbm",
                self.tx_power_dbm,
                -30.0,
                30.0,
                "must be in [−30, +30] dBm (the IWR1843 transmits 12 dBm)",
            ),
            (
                "antenna_gain_dbi",
                self.antenna_gain_dbi,
                -20.0,
                40.0,
                "must be in [−20, +40] dBi (the IWR1843BOOST patches: 10.5 dBi)",
            ),
            (
                "adc_full_scale_dbm",
                self.adc_full_scale_dbm,
                -60.0,
                30.0,
                "must be in [−60, +30] dBm",
            ),
        ] {
            if !(lo..=hi).contains(&v) {
                return bad(field, v, reason);
            }
        }
        if self.iq_gain_imbalance_db.abs() > 6.0 {
            return bad(
                "iq_gain_imbalance_db",
                self.iq_gain_imbalance_db,
                "must be within ±6 dB",
            );
        }
        if self.iq_phase_imbalance_deg.abs() >= 45.0 {
            return bad(
                "iq_phase_imbalance_deg",
                self.iq_phase_imbalance_deg,
                "must be within ±45°",
            );
        }
        for (field, v) in [
            (
                "antenna_azimuth_beamwidth_deg",
                self.antenna_azimuth_beamwidth_deg,
            ),
            (
                "antenna_elevation_beamwidth_deg",
                self.antenna_elevation_beamwidth_deg,
            ),
        ] {
            if v <= 0.0 || v >= 180.0 {
                return bad(field, v, "must be in (0, 180) degrees");
            }
        }
        if self.antenna_floor_db > 0.0 {
            return bad(
                "antenna_floor_db",
                self.antenna_floor_db,
                "must be ≤ 0 dB (relative to the peak)",
            );
        }
        let mut last = 0.0;
        for (i, p) in self.phase_noise_psd.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite()) {
                return bad("phase_noise_psd", p[0] + p[1], "entries must be finite");
            }
            if p[0] <= last {
                return Err(SignalError::InvalidSetting {
                    field: "phase_noise_psd",
                    value: format!("[{}, {}] at index {i}", p[0], p[1]),
                    reason: "offsets must be > 0 Hz and strictly increasing",
                });
            }
            if p[1] > -20.0 {
                return Err(SignalError::InvalidSetting {
                    field: "phase_noise_psd",
                    value: format!("[{}, {}] at index {i}", p[0], p[1]),
                    reason: "levels above −20 dBc/Hz break the small-angle model",
                });
            }
            last = p[0];
        }
        if self.phase_noise && self.phase_noise_psd.is_empty() {
            return Err(SignalError::InvalidSetting {
                field: "phase_noise_psd",
                value: "[]".into(),
                reason: "needs at least one point when phase_noise is on",
            });
        }
        self.impairments.validate()
    }
}

impl RadarImpairments {
    /// Check every field's physical range: finite; the rms values ≥ 0 and bounded (phase
    /// jitter < 45°, start-frequency jitter ≤ 10 MHz, gain mismatch ≤ 6 dB, phase mismatches
    /// < 180°); the coupling level ≤ +40 dBFS and its path in (0, 1] m. Fields are named
    /// `impairments.<field>` in the errors.
    pub fn validate(&self) -> Result<(), SignalError> {
        let bad = invalid;
        // (field, value, upper bound, whether the bound is inclusive, reason)
        let rms: [(&'static str, f64, f64, bool, &'static str); 6] = [
            (
                "impairments.chirp_start_jitter_s",
                self.chirp_start_jitter_s,
                100e-9,
                true,
                "must be in [0, 100 ns]",
            ),
            (
                "impairments.chirp_phase_jitter_deg",
                self.chirp_phase_jitter_deg,
                45.0,
                false,
                "must be in [0, 45) degrees rms",
            ),
            (
                "impairments.chirp_freq_jitter_hz",
                self.chirp_freq_jitter_hz,
                10e6,
                true,
                "must be in [0, 10 MHz] rms",
            ),
            (
                "impairments.rx_gain_mismatch_db",
                self.rx_gain_mismatch_db,
                6.0,
                true,
                "must be in [0, 6] dB",
            ),
            (
                "impairments.rx_phase_mismatch_deg",
                self.rx_phase_mismatch_deg,
                180.0,
                false,
                "must be in [0, 180) degrees",
            ),
            (
                "impairments.tx_phase_mismatch_deg",
                self.tx_phase_mismatch_deg,
                180.0,
                false,
                "must be in [0, 180) degrees",
            ),
        ];
        for (field, v, max, inclusive, reason) in rms {
            if !v.is_finite() {
                return bad(field, v, "must be finite");
            }
            if v < 0.0 || v > max || (!inclusive && v == max) {
                return bad(field, v, reason);
            }
        }
        if let Some(k) = &self.coupling {
            if !k.level_dbfs.is_finite() {
                return bad(
                    "impairments.coupling.level_dbfs",
                    k.level_dbfs,
                    "must be finite",
                );
            }
            if k.level_dbfs > 40.0 {
                return bad(
                    "impairments.coupling.level_dbfs",
                    k.level_dbfs,
                    "must be ≤ +40 dBFS (before the IF high-pass)",
                );
            }
            if !k.path_m.is_finite() {
                return bad("impairments.coupling.path_m", k.path_m, "must be finite");
            }
            if k.path_m <= 0.0 || k.path_m > 1.0 {
                return bad(
                    "impairments.coupling.path_m",
                    k.path_m,
                    "must be in (0, 1] m (an on-board leakage path)",
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_noiseless_is_all_off() {
        SignalSettings::default().validate().unwrap();
        let n = SignalSettings::noiseless();
        n.validate().unwrap();
        assert!(!n.thermal_noise && !n.phase_noise && !n.hpf && !n.adc);
    }

    #[test]
    fn bad_psd_is_rejected() {
        let s = SignalSettings {
            phase_noise_psd: vec![[1e6, -93.0], [1e5, -90.0]],
            ..Default::default()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("phase_noise_psd"), "{e}");
    }

    #[test]
    fn impairments_are_validated() {
        let with = |imp: RadarImpairments| SignalSettings {
            impairments: imp,
            ..Default::default()
        };
        let field_of = |imp: RadarImpairments| match with(imp).validate() {
            Err(SignalError::InvalidSetting { field, .. }) => field,
            other => panic!("accepted: {other:?}"),
        };
        let ok = RadarImpairments {
            chirp_phase_jitter_deg: 44.9,
            chirp_freq_jitter_hz: 10e6,
            chirp_start_jitter_s: 100e-9,
            rx_gain_mismatch_db: 6.0,
            rx_phase_mismatch_deg: 179.0,
            tx_phase_mismatch_deg: 179.0,
            coupling: Some(Coupling {
                level_dbfs: 40.0,
                path_m: 1.0,
            }),
        };
        with(ok.clone()).validate().unwrap();
        let cases: [(RadarImpairments, &str); 12] = [
            (
                RadarImpairments {
                    chirp_phase_jitter_deg: 45.0,
                    ..ok.clone()
                },
                "impairments.chirp_phase_jitter_deg",
            ),
            (
                RadarImpairments {
                    chirp_phase_jitter_deg: f64::NAN,
                    ..ok.clone()
                },
                "impairments.chirp_phase_jitter_deg",
            ),
            (
                RadarImpairments {
                    chirp_freq_jitter_hz: -1.0,
                    ..ok.clone()
                },
                "impairments.chirp_freq_jitter_hz",
            ),
            (
                RadarImpairments {
                    chirp_freq_jitter_hz: 10.1e6,
                    ..ok.clone()
                },
                "impairments.chirp_freq_jitter_hz",
            ),
            (
                RadarImpairments {
                    rx_gain_mismatch_db: 6.5,
                    ..ok.clone()
                },
                "impairments.rx_gain_mismatch_db",
            ),
            (
                RadarImpairments {
                    rx_phase_mismatch_deg: 180.0,
                    ..ok.clone()
                },
                "impairments.rx_phase_mismatch_deg",
            ),
            (
                RadarImpairments {
                    tx_phase_mismatch_deg: f64::INFINITY,
                    ..ok.clone()
                },
                "impairments.tx_phase_mismatch_deg",
            ),
            (
                RadarImpairments {
                    tx_phase_mismatch_deg: -0.5,
                    ..ok.clone()
                },
                "impairments.tx_phase_mismatch_deg",
            ),
            (
                RadarImpairments {
                    coupling: Some(Coupling {
                        level_dbfs: 40.5,
                        path_m: 0.1,
                    }),
                    ..ok.clone()
                },
                "impairments.coupling.level_dbfs",
            ),
            (
                RadarImpairments {
                    coupling: Some(Coupling {
                        level_dbfs: f64::NEG_INFINITY,
                        path_m: 0.1,
                    }),
                    ..ok.clone()
                },
                "impairments.coupling.level_dbfs",
            ),
            (
                RadarImpairments {
                    coupling: Some(Coupling {
                        level_dbfs: -20.0,
                        path_m: 0.0,
                    }),
                    ..ok.clone()
                },
                "impairments.coupling.path_m",
            ),
            (
                RadarImpairments {
                    coupling: Some(Coupling {
                        level_dbfs: -20.0,
                        path_m: 1.5,
                    }),
                    ..ok.clone()
                },
                "impairments.coupling.path_m",
            ),
        ];
        for (imp, field) in cases {
            assert_eq!(field_of(imp.clone()), field, "{imp:?}");
        }
        assert!(RadarImpairments::default().is_off());
        assert!(!ok.is_off());
    }

    #[test]
    fn bad_phase_imbalance_is_rejected() {
        let s = SignalSettings {
            iq_phase_imbalance_deg: 50.0,
            ..Default::default()
        };
        assert!(matches!(
            s.validate(),
            Err(SignalError::InvalidSetting {
                field: "iq_phase_imbalance_deg",
                ..
            })
        ));
    }
}
