//! SplitMix64 (Steele, Lea & Flood 2014): a few lines whose stream is fixed by definition, so a seed names the
//! same sea (and the same test layout) on every machine and in every version. A crate's generator may change
//! its stream between releases, which would silently change a seeded scene; hence no dependency here.

/// The generator; its state is the seed.
#[derive(Clone, Copy, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The state increment (the golden ratio in 64 bits).
    pub const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

    /// The next number, uniform in [0, 1) with 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(Self::GAMMA);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}
