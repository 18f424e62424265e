//! A small deterministic random number generator for per-pixel sample streams.

/// PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically Good
/// Algorithms for Random Number Generation"): a 64-bit LCG `s' = s a + c` whose output is the
/// xorshifted high bits rotated by the top five bits (XSH-RR), with one stream per odd `c`.
///
/// ```
/// use illum_trace::Pcg32;
/// let (mut a, mut b) = (Pcg32::new(7, 3), Pcg32::new(7, 3));
/// assert_eq!(a.next_u32(), b.next_u32());
/// let x = a.next_f32();
/// assert!((0.0..1.0).contains(&x));
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    state: u64,
    increment: u64,
}

const MULTIPLIER: u64 = 6_364_136_223_846_793_005;

impl Pcg32 {
    /// The generator with initial state `seed` on stream `stream` (the reference `pcg32_srandom_r`).
    #[must_use]
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = Self {
            state: 0,
            increment: (stream << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(seed);
        rng.next_u32();
        rng
    }

    /// The stream for sample `sample` of pixel `pixel` under the user's `seed`: the same numbers for
    /// the same three values, whatever thread draws them.
    #[must_use]
    pub fn for_sample(seed: u64, pixel: u64, sample: u64) -> Self {
        Self::new(
            splitmix64(seed ^ splitmix64(pixel)),
            splitmix64(sample ^ seed.rotate_left(32)),
        )
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULTIPLIER).wrapping_add(self.increment);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        xorshifted.rotate_right((old >> 59) as u32)
    }

    /// A uniform number in `[0, 1)`: the top 24 bits, so every value is exact and below 1.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

/// SplitMix64's finaliser (Steele, Lea and Flood 2014), to decorrelate neighbouring seeds.
#[inline]
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
