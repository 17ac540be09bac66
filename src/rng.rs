//! The one random generator: seeded, reproducible on every machine (campaign draws, the
//! pointwise searches' samples, the noise and loss of imperfect links).

/// SplitMix64: a small, fast, reproducible generator (the same seed gives the same
/// stream on every machine).
#[derive(Debug, Clone)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
    /// A generator for stream k of this seed (independent of how many numbers others drew).
    pub fn stream(seed: u64, k: u64) -> SplitMix {
        let mut s = SplitMix(seed ^ k.wrapping_mul(0xD1B54A32D192ED03));
        s.next_u64();
        s
    }
}
