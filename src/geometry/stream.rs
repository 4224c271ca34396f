//! A deterministic stream of numbers in `[0, 1)` for the tests' random
//! cases (test builds only): the same seed gives the same cases on every
//! machine, with no dependency. Not for anything a user sees.

/// Numbers in `[0, 1)` from a 64-bit linear congruential generator
/// (Knuth's MMIX constants), the top 53 bits of each state.
pub fn unit_stream(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}
