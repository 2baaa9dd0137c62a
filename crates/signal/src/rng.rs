//! Seeding: one independent Xoshiro256++ stream per (seed, frame, loop, chirp), so a frame is
//! bit-identical at any thread count.
//!
//! Mixing (documented so other tools can reproduce the streams): with SplitMix64's finaliser
//! `mix(x)` (Steele, Lea & Flood 2014; the constants of `java.util.SplittableRandom`),
//!
//! `key = mix(mix(mix(seed) ^ frame) ^ (loop << 20 | chirp))`, then
//! `Xoshiro256PlusPlus::seed_from_u64(key)` (which expands the key with SplitMix64, per
//! rand_xoshiro 0.8).
//!
//! Draw order within a chirp: the phase-noise spectrum (M normals, [`crate::phase_noise`]), then
//! thermal noise (2·N·n_rx normals: I then Q, samples ascending, receivers in `.bin` order), all
//! by [`crate::gauss::fill_normals`].

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// SplitMix64 finaliser of `x + golden` (a bijection on u64).
#[inline]
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of one chirp's stream (see the module docs).
pub(crate) fn chirp_key(seed: u64, frame: u64, loop_index: usize, chirp: usize) -> u64 {
    let lc = ((loop_index as u64) << 20) | chirp as u64;
    splitmix64(splitmix64(splitmix64(seed) ^ frame) ^ lc)
}

/// The generator of one chirp.
pub(crate) fn chirp_rng(
    seed: u64,
    frame: u64,
    loop_index: usize,
    chirp: usize,
) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(chirp_key(seed, frame, loop_index, chirp))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_per_chirp_and_repeat_per_key() {
        let a = chirp_rng(7, 0, 0, 1).next_u64();
        let b = chirp_rng(7, 0, 1, 0).next_u64();
        let c = chirp_rng(7, 1, 0, 0).next_u64();
        let a2 = chirp_rng(7, 0, 0, 1).next_u64();
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_ne!(b, c);
        assert_eq!(a, a2);
    }

    #[test]
    fn splitmix_matches_reference_vector() {
        // SplitMix64 from state 0: first output 0xE220A8397B1DCDAF (Vigna's splitmix64.c).
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
    }
}
