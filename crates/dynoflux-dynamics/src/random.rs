//! Uniform numbers from a caller's RNG.
//!
//! Every random choice in DynoFluxBench comes from a seeded generator passed in
//! by the caller (a `rand_chacha::ChaCha8Rng` in practice); this module turns
//! its raw 64-bit words into floats, with no global state.

use rand_core::Rng;

/// A uniform float in `[0, 1)` with 53 random bits.
#[inline]
pub fn unit(rng: &mut dyn Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform float in `[lo, hi)`; returns `lo` when `hi <= lo`.
#[inline]
pub fn uniform(rng: &mut dyn Rng, lo: f64, hi: f64) -> f64 {
    if hi <= lo { lo } else { lo + (hi - lo) * unit(rng) }
}

/// A uniform index in `0..n` (`n > 0`), by multiply-shift (bias below 2^-32 for
/// the sizes used here).
#[inline]
pub fn index(rng: &mut dyn Rng, n: usize) -> usize {
    debug_assert!(n > 0);
    (((rng.next_u64() >> 32) * n as u64) >> 32) as usize
}
