//! Seeds derived from one seed, and a tiny seeded stream: SplitMix64 (Steele, Lea and Flood,
//! "Fast splittable pseudorandom number generators", 2014), the one implementation the
//! workspace uses wherever a seed is split (a run's generations, a crossover's further
//! insertions, the picks of diversity selection). Everything random in FAME-rs flows from
//! the user's one seed through these.
//!
//! ```
//! use fame_geom::seed::{SplitMix64, derive};
//!
//! // The seeds of two generations of a run seeded 7 differ, and never change.
//! assert_ne!(derive(7, 0), derive(7, 1));
//! assert_eq!(derive(7, 1), derive(7, 1));
//!
//! let mut rng = SplitMix64::new(7);
//! let i = rng.below(10);
//! assert!(i < 10);
//! assert!((0.0..1.0).contains(&rng.fraction()));
//! ```

/// The increment of the SplitMix64 stream (the golden ratio's 64-bit fraction).
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// The SplitMix64 finaliser: a bijective 64-bit mix in which every input bit flips about
/// half of the output bits.
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of item `index` of something seeded `seed`: [`mix`] of
/// `seed ^ index * golden`.
pub fn derive(seed: u64, index: u64) -> u64 {
    mix(seed ^ index.wrapping_mul(GOLDEN))
}

/// A SplitMix64 stream: small, fast and reproducible, for picking indices (not for
/// anything that needs statistical strength beyond that; the samplers use `rand`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The stream seeded `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN);
        mix(self.0)
    }

    /// Uniform in `0..n`, by rejection (no modulo bias). Panics when `n` is 0.
    pub fn below(&mut self, n: usize) -> usize {
        assert!(n > 0, "SplitMix64::below(0)");
        let n = n as u64;
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let v = self.next_u64();
            if v < zone {
                return (v % n) as usize;
            }
        }
    }

    /// Uniform in `[0, 1)`, with 53 random bits.
    pub fn fraction(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
