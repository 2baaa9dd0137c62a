//! Antenna geometry of each supported board in the radar frame, the chirp → TX map and the
//! virtual array.
//!
//! Radar frame (TI convention): x right, **y boresight**, z up, origin at the array reference
//! point (RX1's phase centre). Element spacing `d = λ_design/2`. RX1..RX4 at x = 0, d, 2d, 3d on
//! every board. Virtual channel (tx, rx) sits at `p_tx + p_rx`.
//!
//! - IWR1843BOOST (λ_design = c/77 GHz): TX1 at x = 0, TX3 at x = 4d (same row), TX2 at x = 2d,
//!   z = d. TX1 and TX3 give the 8-element azimuth ULA (x = 0..7d), TX2 the elevated row
//!   (x = 2d..5d, z = d). TI xWR1843BOOST user's guide, antenna section.
//! - xWR1642BOOST (c/77 GHz): two transmitters in the receivers' row, TX1 at x = 0 and TX2 at
//!   x = 4d (2λ apart): an 8-element azimuth ULA, no elevation. TI xWR1642BOOST user's guide.
//! - xWR6843ISK (λ_design = c/62 GHz): TX1 at x = 0 and TX3 at x = 4d in one row, TX2 at x = 2d
//!   raised by d: the IWR1843BOOST's pattern at the 60-GHz spacing. TI's ISK people-counting
//!   chirp configuration (`ISK_6m_default.cfg`, mmWave industrial toolbox 4.7) states it in units
//!   of λ/2 as `antGeometry0 0 -1 -2 -3 -2 -3 -4 -5 -4 -5 -6 -7` (azimuth of the 12 virtual
//!   antennas, TX1/TX2/TX3 × RX1..4) and `antGeometry1 -1 -1 -1 -1 0 0 0 0 -1 -1 -1 -1`
//!   (elevation): TX2's four channels sit one unit above TX1's and TX3's and two units along the
//!   row; TI's IWR6843 EVM guides give the spacing for 62 GHz.

use crate::cfg::{RadarConfig, SPEED_OF_LIGHT_M_S};
use crate::device::Board;
use nalgebra::Vector3;

/// Frequency for which the board's half-wavelength spacing is designed (Hz).
pub const ANTENNA_DESIGN_FREQ_HZ: f64 = 77e9;

/// Element spacing of the IWR1843BOOST, `d = c/(2·77 GHz)` ≈ 1.9467 mm (m).
pub fn element_spacing_m() -> f64 {
    SPEED_OF_LIGHT_M_S / (2.0 * ANTENNA_DESIGN_FREQ_HZ)
}

/// Phase-centre positions of the board's antennas in the radar frame (m).
#[derive(Debug, Clone, PartialEq)]
pub struct ArrayGeometry {
    /// TX1, TX2, TX3 (index 0..3 = mask bits b0..b2); only the first `num_tx` exist.
    pub tx_m: [Vector3<f64>; 3],
    /// RX1..RX4.
    pub rx_m: [Vector3<f64>; 4],
    /// Transmitters on the board (2 on the xWR1642BOOST; `tx_m[2]` is then unused).
    pub num_tx: usize,
    /// Element spacing `d = c/(2·f_design)` (m).
    pub element_spacing_m: f64,
}

impl Default for ArrayGeometry {
    fn default() -> Self {
        Self::iwr1843boost()
    }
}

impl ArrayGeometry {
    /// The IWR1843BOOST layout.
    pub fn iwr1843boost() -> Self {
        Self::for_board(Board::Iwr1843Boost)
    }

    /// The layout of `board` (module docs).
    pub fn for_board(board: Board) -> Self {
        let d = SPEED_OF_LIGHT_M_S / (2.0 * board.antenna_design_freq_hz());
        let rx_m = [0.0, 1.0, 2.0, 3.0].map(|k| Vector3::new(k * d, 0.0, 0.0));
        let tx_m = match board {
            Board::Iwr1843Boost | Board::Xwr6843Isk => [
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(2.0 * d, 0.0, d),
                Vector3::new(4.0 * d, 0.0, 0.0),
            ],
            Board::Xwr1642Boost => [
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(4.0 * d, 0.0, 0.0),
                Vector3::zeros(),
            ],
        };
        ArrayGeometry {
            tx_m,
            rx_m,
            num_tx: board.num_tx(),
            element_spacing_m: d,
        }
    }

    /// The layout of the board `cfg` is read for.
    pub fn for_cfg(cfg: &RadarConfig) -> Self {
        Self::for_board(cfg.board())
    }
}

/// One virtual channel: a (TX, RX) pair and its position `p_tx + p_rx` (monostatic equivalent
/// at half the sum: the phase of a far target is `2π·û·(p_tx + p_rx)/λ`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualChannel {
    /// Chirp of the loop that fires this TX (0-based within the loop).
    pub chirp: usize,
    /// TX index (0 = TX1, 1 = TX2, 2 = TX3).
    pub tx: usize,
    /// Position of the RX in the `.bin`'s enabled-RX order (0-based).
    pub rx_slot: usize,
    /// Physical RX index (0 = RX1).
    pub rx: usize,
    /// `p_tx + p_rx` (m), radar frame.
    pub position_m: Vector3<f64>,
}

/// The virtual array of a configuration: which chirp fires which TX, and the channels it forms.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualArray {
    /// All channels of single-TX chirps, in (chirp, rx_slot) order.
    pub channels: Vec<VirtualChannel>,
    /// Indices into `channels` of the azimuth ULA (z = 0 row), sorted by x; for the
    /// IWR1843BOOST with TX1 and TX3 this is 8 channels at x = 0..7d.
    pub azimuth: Vec<usize>,
    /// Indices into `channels` of the elevated row (TX2), sorted by x.
    pub elevation: Vec<usize>,
}

impl VirtualArray {
    /// Build from the config's chirp TX masks (TI demos use TX1, TX3, TX2 in that order) and
    /// enabled receivers. Chirps with two simultaneous TX form no single virtual channel and are
    /// skipped here.
    pub fn new(cfg: &RadarConfig, geo: &ArrayGeometry) -> Self {
        let rx = cfg.rx_indices();
        let mut channels = Vec::new();
        for c in 0..cfg.chirps_per_loop() {
            let mask = cfg.chirp_tx_mask(c);
            if mask.count_ones() != 1 {
                continue;
            }
            let tx = mask.trailing_zeros() as usize;
            if tx >= geo.num_tx {
                continue;
            }
            for (slot, &r) in rx.iter().enumerate() {
                channels.push(VirtualChannel {
                    chirp: c,
                    tx,
                    rx_slot: slot,
                    rx: r,
                    position_m: geo.tx_m[tx] + geo.rx_m[r],
                });
            }
        }
        let d = geo.element_spacing_m;
        let row = |z_in_d: f64| {
            let mut idx: Vec<usize> = (0..channels.len())
                .filter(|&i| (channels[i].position_m.z - z_in_d * d).abs() < 1e-9)
                .collect();
            idx.sort_by(|&a, &b| {
                channels[a]
                    .position_m
                    .x
                    .total_cmp(&channels[b].position_m.x)
            });
            // Keep one channel per x position (the first chirp that reaches it).
            idx.dedup_by(|a, b| {
                (channels[*a].position_m.x - channels[*b].position_m.x).abs() < 1e-9
            });
            idx
        };
        let azimuth = row(0.0);
        let elevation = row(1.0);
        VirtualArray {
            channels,
            azimuth,
            elevation,
        }
    }

    /// The array's phase centre, radar frame (m): the mean over the virtual channels of the
    /// monostatic-equivalent positions `(p_tx + p_rx)/2`; the origin when there is no channel.
    ///
    /// Why it is the point whose velocity the radar measures: the round-trip path of channel
    /// k to a far static point in direction û is `L_k = 2r − û·(p_tx + p_rx)`, so its rate is
    /// `L̇_k = −û·(v(p_tx) + v(p_rx)) = −2û·v((p_tx + p_rx)/2)`, where `v(p) = v_0 + ω × p` is
    /// the rigid body's velocity field (affine in p; rotation of û itself does not change a
    /// static point's range). A Doppler or phase estimate that weighs the channels equally (a
    /// beamformer, an FFT over the array, a mean phase) therefore measures
    /// `mean_k v((p_tx + p_rx)/2) = v(c)`, the velocity of this centre — which differs from the
    /// velocity of RX1 (the radar-frame origin) by `ω × c` when the radar rotates (IWR1843BOOST,
    /// TX1+TX2+TX3 × 4 RX: c = (1.75d, 0, d/6), d = λ_77/2 ≈ 1.95 mm, so ≈ 3.4 mm·ω).
    pub fn phase_centre_m(&self) -> Vector3<f64> {
        if self.channels.is_empty() {
            return Vector3::zeros();
        }
        let sum: Vector3<f64> = self.channels.iter().map(|c| c.position_m).sum();
        sum / (2.0 * self.channels.len() as f64)
    }
}
