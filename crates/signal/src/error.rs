//! Typed errors of the synthesiser: bad settings, bad echoes, mismatched buffers.

use egoradar_radar::FrameShape;

/// Everything that can go wrong while building a [`crate::Synthesizer`] or synthesising a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// A setting is out of its physical range.
    #[error("invalid signal setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// Field name as written in a `[signal]` TOML table.
        field: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What is required.
        reason: &'static str,
    },
    /// The radar configuration uses something the synthesiser does not model.
    #[error("unsupported radar configuration: {0}")]
    UnsupportedConfig(String),
    /// An echo carries a NaN/infinite or otherwise impossible value.
    #[error(
        "echo {echo_index} (scatterer {scatterer_id}) of frame {frame}, loop {loop_index}, chirp {chirp}: field `{field}` = {value} {reason}"
    )]
    BadEcho {
        /// Frame index.
        frame: u64,
        /// Loop within the frame.
        loop_index: usize,
        /// Chirp within the loop.
        chirp: usize,
        /// Position of the echo in the source's list for that chirp.
        echo_index: usize,
        /// `Echo::scatterer_id`.
        scatterer_id: u32,
        /// Field path, e.g. `path[0][3].rate_m_s` or `rcs_m2`.
        field: String,
        /// The value, formatted.
        value: String,
        /// Why it is rejected ("is not finite", "must be > 0").
        reason: &'static str,
    },
    /// A synthesised sample is not finite: the settings or the echoes overflowed the radar
    /// equation or the receiver chain. Nothing of the frame is usable, so it is an error
    /// rather than a word the ADC would clamp.
    #[error(
        "frame {frame}, loop {loop_index}, chirp {chirp}, RX slot {rx_slot}, sample {sample}: the synthesised sample is not finite ({value}); the [signal] settings or the scene's reflectors overflow the radar equation"
    )]
    NonFiniteSample {
        /// Frame index.
        frame: u64,
        /// Loop within the frame.
        loop_index: usize,
        /// Chirp within the loop.
        chirp: usize,
        /// RX slot (`.bin` order).
        rx_slot: usize,
        /// Sample within the chirp.
        sample: usize,
        /// The value, formatted.
        value: String,
    },
    /// The caller's output frame has a different shape than the configuration.
    #[error("output frame shape {found:?} does not match the configuration's {expected:?}")]
    ShapeMismatch {
        /// Shape required by the configuration.
        expected: FrameShape,
        /// Shape of the frame passed in.
        found: FrameShape,
    },
}
