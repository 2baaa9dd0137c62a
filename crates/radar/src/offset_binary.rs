//! Offset-binary ADC words: detection and conversion to two's complement.
//!
//! The DCA1000 stores what the radar's LVDS lanes carry. xWR18xx/16xx/68xx parts send two's
//! complement; some front ends and capture set-ups (e.g. AWR1243 captures with the ADC's output
//! format set to offset binary) write `u = v + 2^(bits−1)` instead. Read as two's complement,
//! such data sits near ±full scale: a signal `v ≈ 0` becomes `≈ −2^(bits−1)` or wraps to
//! `≈ +2^(bits−1)`. The check compares the mean magnitude of the words read both ways.

use crate::cfg::AdcBits;

/// Mean |word| of a sample of words read as two's complement and as offset binary.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OffsetBinaryCheck {
    /// Words looked at.
    pub words: u64,
    /// Mean |v| with v the word as two's complement (counts).
    pub mean_abs_twos: f64,
    /// Mean |u − 2^(bits−1)| with u the word as unsigned (counts).
    pub mean_abs_offset: f64,
}

/// How much smaller the offset-binary reading must be before the data is called offset binary.
const RATIO: f64 = 8.0;

impl OffsetBinaryCheck {
    /// Look at little-endian 16-bit words.
    pub fn of(bytes: &[u8], bits: AdcBits) -> Self {
        let half = 1i64 << (bits.bits() - 1);
        let (mut n, mut a, mut b) = (0u64, 0f64, 0f64);
        for c in bytes.chunks_exact(2) {
            let raw = u16::from_le_bytes([c[0], c[1]]);
            a += (raw as i16 as i64).abs() as f64;
            b += (raw as i64 - half).abs() as f64;
            n += 1;
        }
        let d = n.max(1) as f64;
        OffsetBinaryCheck {
            words: n,
            mean_abs_twos: a / d,
            mean_abs_offset: b / d,
        }
    }

    /// Whether the words look offset binary: read as two's complement they average more than
    /// an eighth of full scale, and read as offset binary at least `RATIO` times less.
    pub fn looks_offset_binary(&self, bits: AdcBits) -> bool {
        let half = (1u64 << (bits.bits() - 1)) as f64;
        self.words > 0
            && self.mean_abs_twos > half / 8.0
            && self.mean_abs_offset * RATIO < self.mean_abs_twos
    }
}

/// Turn offset-binary words (`u = v + 2^(bits−1)`, little-endian, in 16-bit containers) into
/// two's complement in place. A word beyond the bit depth (`u ≥ 2^bits`) becomes `i16::MAX`,
/// which is outside every narrower range, so the reader still reports it at its offset.
pub fn offset_binary_to_twos_complement(bytes: &mut [u8], bits: AdcBits) {
    let n = bits.bits();
    let half = 1i32 << (n - 1);
    for c in bytes.chunks_exact_mut(2) {
        let u = u16::from_le_bytes([c[0], c[1]]) as i32;
        let v = if n < 16 && u >= 1 << n {
            i16::MAX
        } else {
            (u - half) as i16
        };
        c.copy_from_slice(&v.to_le_bytes());
    }
}
