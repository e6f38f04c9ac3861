//! A seeded generator of test inputs (SplitMix64), shared by rrs-core's tests and, through
//! `#[path]`, by the workspace's tests crate (`tests/tests/common/mod.rs`); no part of the
//! library.

/// A seeded generator (SplitMix64): uniform, approximately normal and triangular draws.
pub struct Draws(u64);

impl Draws {
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x9e37_79b9_7f4a_7c15)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Approximately normal (sum of four uniforms, scaled to unit variance).
    pub fn normal(&mut self) -> f64 {
        let s: f64 = (0..4).map(|_| self.uniform()).sum();
        (s - 2.0) * 3f64.sqrt()
    }

    /// A symmetric draw of unit variance (triangular: the sum of two uniforms from one draw).
    pub fn spread(&mut self) -> f64 {
        let z = self.next_u64();
        let (a, b) = ((z >> 32) as f64, (z & 0xffff_ffff) as f64);
        ((a + b) / 4_294_967_296.0 - 1.0) * 6f64.sqrt()
    }
}
