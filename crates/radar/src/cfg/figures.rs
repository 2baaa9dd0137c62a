//! The derived figures of a cfg as one ordered list (`config show`, the Python package).

use super::RadarConfig;

impl RadarConfig {
    /// The derived figures of `egoradar config show` (and the Python package's
    /// `RadarConfig.figures()`), in order: (key, value, unit). SI units; the formulas are the
    /// accessors' (module doc).
    pub fn derived_figures(&self) -> Vec<(&'static str, serde_json::Value, &'static str)> {
        let cfg = self;
        use serde_json::json;
        vec![
            ("start_freq_hz", json!(cfg.start_freq_hz()), "Hz"),
            ("slope_hz_per_s", json!(cfg.slope_hz_per_s()), "Hz/s"),
            ("num_adc_samples", json!(cfg.num_adc_samples()), ""),
            ("sample_rate_hz", json!(cfg.sample_rate_hz()), "Hz"),
            ("num_rx", json!(cfg.num_rx()), ""),
            ("num_tx", json!(cfg.num_tx()), ""),
            ("chirps_per_loop", json!(cfg.chirps_per_loop()), ""),
            ("num_loops", json!(cfg.num_loops()), ""),
            ("frame_period_s", json!(cfg.frame_period_s()), "s"),
            ("bandwidth_hz", json!(cfg.bandwidth_hz()), "Hz"),
            ("range_resolution_m", json!(cfg.range_resolution_m()), "m"),
            ("max_range_m", json!(cfg.max_range_m()), "m"),
            ("chirp_repetition_s", json!(cfg.chirp_repetition_s()), "s"),
            ("loop_period_s", json!(cfg.loop_period_s()), "s"),
            // The two velocity keys keep the `_mps` spelling of the published `config show --json`
            // contract; the accessors are `_m_s` like every other unit in code.
            (
                "velocity_resolution_mps",
                json!(cfg.velocity_resolution_m_s()),
                "m/s",
            ),
            ("max_velocity_mps", json!(cfg.max_velocity_m_s()), "m/s"),
            ("bytes_per_frame", json!(cfg.bytes_per_frame()), "B"),
            ("iq_order", json!(cfg.iq_order().as_str()), ""),
            ("adc_center_freq_hz", json!(cfg.adc_center_freq_hz()), "Hz"),
            (
                "effective_wavelength_m",
                json!(cfg.effective_wavelength_m()),
                "m",
            ),
            ("frame_active_time_s", json!(cfg.frame_active_time_s()), "s"),
        ]
    }
}
