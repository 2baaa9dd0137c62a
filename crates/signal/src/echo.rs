//! The echo seam: what `signal` needs to know of one propagation path during one chirp.
//!
//! Architecture invariant: this is the only way geometry enters the synthesiser. `scene`
//! implements [`EchoSource`]; tests implement it with fixed scatterer lists. Multipath paths are
//! ordinary echoes with `bounces > 0`.

use nalgebra::Vector3;

/// Round-trip length of one path for one (TX, RX) pair, as a second-order expansion about the
/// ramp start `t0` of the chirp: `L(t0 + u) = length_m + rate_m_s·u + ½·accel_m_s2·u²`, with `u`
/// the fast time from the ramp start (s). The residual of this expansion over a chirp
/// (`|L'''|·u³/6`, ≈ 1e-13 m for platform jerks of 100 m/s³ over 60 µs) is far below a
/// phase-noise floor of 1e-6 m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathLength {
    /// `L(t0) = |p_tx − q| + |q − p_rx|` (m), including any specular bounce legs.
    pub length_m: f64,
    /// `dL/dt` at t0 (m/s); positive when the path grows.
    pub rate_m_s: f64,
    /// `d²L/dt²` at t0 (m/s²).
    pub accel_m_s2: f64,
}

impl PathLength {
    /// The expansion evaluated at fast time `u_s` (m).
    #[inline]
    pub fn at(&self, u_s: f64) -> f64 {
        self.length_m + u_s * (self.rate_m_s + 0.5 * self.accel_m_s2 * u_s)
    }
}

/// One propagation path (direct or multipath) present during one chirp.
#[derive(Debug, Clone, PartialEq)]
pub struct Echo {
    /// Round-trip path length per `[tx][rx]` pair (TX1, TX2, TX3 × RX1..RX4, physical indices).
    pub path: [[PathLength; 4]; 3],
    /// Radar cross-section of the scatterer at this aspect (m²).
    pub rcs_m2: f64,
    /// Unit vector, radar frame, along which the path leaves the TX antennas (for the TX gain).
    pub departure_dir: Vector3<f64>,
    /// Unit vector, radar frame, from the radar toward where the path arrives from (RX gain).
    pub arrival_dir: Vector3<f64>,
    /// Unfolded length from the array to the scatterer along the TX side (m) (spreading loss).
    pub tx_leg_m: f64,
    /// Unfolded length from the scatterer back to the array along the RX side (m).
    pub rx_leg_m: f64,
    /// Product of the amplitude reflection coefficients of the specular bounces (1 for direct).
    pub reflection_gain: f64,
    /// The scatterer's own phase (rad), constant over time.
    pub phase_rad: f64,
    /// Scatterer identifier (the scene's index), for diagnostics.
    pub scatterer_id: u32,
    /// Number of specular bounces (0 = direct path).
    pub bounces: u8,
}

/// Supplies the echoes of each chirp. Implemented by `scene` (and by tests).
pub trait EchoSource: Sync {
    /// Append to `out` every path present during the chirp whose ramp starts at `t_ramp_s`
    /// (seconds on the capture clock; see `RadarConfig::chirp_ramp_start_s`). Path expansions
    /// are taken about `t_ramp_s`.
    fn echoes(&self, t_ramp_s: f64, out: &mut Vec<Echo>);

    /// As [`Self::echoes`], for a chirp that fires only the transmitters in `tx_mask` (bit `i`
    /// = TX`i+1`, as the cfg's `chirpCfg` TX mask): the same echoes in the same order, with the
    /// same values in every `path[tx]` row of a firing `tx` and in every other field, but the
    /// rows of the transmitters that do not fire may be left at [`PathLength::default`] (zero).
    /// TDM-MIMO fires one TX per chirp, so a source that computes path lengths per (TX, RX)
    /// pair saves two thirds of that work; the synthesiser reads only the firing rows. The
    /// default computes every row.
    fn echoes_firing(&self, t_ramp_s: f64, tx_mask: u8, out: &mut Vec<Echo>) {
        let _ = tx_mask;
        self.echoes(t_ramp_s, out);
    }
}

/// Whether TX`tx+1` fires in a chirp of TX mask `tx_mask` (bit `i` = TX`i+1`, the cfg's
/// `chirpCfg` mask and [`EchoSource::echoes_firing`]'s).
#[inline]
pub fn fires(tx_mask: u8, tx: usize) -> bool {
    tx_mask & (1 << tx) != 0
}
