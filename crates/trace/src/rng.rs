//! A small deterministic random number generator for per-pixel sample streams.

/// PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically Good
/// Algorithms for Random Number Generation"): a 64-bit LCG `s' = s a + c` whose output is the
/// xorshifted high bits rotated by the top five bits (XSH-RR), with one stream per odd `c`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Pcg32 {
    state: u64,
    increment: u64,
}

const MULTIPLIER: u64 = 6_364_136_223_846_793_005;

impl Pcg32 {
    /// The generator with initial state `seed` on stream `stream` (the reference `pcg32_srandom_r`).
    #[must_use]
    pub(crate) fn new(seed: u64, stream: u64) -> Self {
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
    pub(crate) fn for_sample(seed: u64, pixel: u64, sample: u64) -> Self {
        Self::new(
            splitmix64(seed ^ splitmix64(pixel)),
            splitmix64(sample ^ seed.rotate_left(32)),
        )
    }

    /// The next 32 random bits.
    #[inline]
    pub(crate) fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULTIPLIER).wrapping_add(self.increment);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        xorshifted.rotate_right((old >> 59) as u32)
    }

    /// A uniform number in `[0, 1)`: the top 24 bits, so every value is exact and below 1.
    #[inline]
    pub(crate) fn next_f32(&mut self) -> f32 {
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

#[cfg(test)]
mod tests {
    use super::Pcg32;

    /// The first outputs of the reference implementation's demo (pcg-c-basic's `pcg32-demo`:
    /// `pcg32_srandom_r(&rng, 42, 54)`), as O'Neill publishes them.
    #[test]
    fn the_reference_stream() {
        let mut rng = Pcg32::new(42, 54);
        let first: [u32; 6] = std::array::from_fn(|_| rng.next_u32());
        assert_eq!(
            first,
            [
                0xa15c_02b7,
                0x7b47_f409,
                0xba1d_3330,
                0x83d2_f293,
                0xbfa4_784b,
                0xcbed_606e
            ]
        );
    }

    #[test]
    fn floats_are_the_top_24_bits_in_the_unit_interval() {
        let (mut a, mut b) = (Pcg32::new(7, 3), Pcg32::new(7, 3));
        for _ in 0..1000 {
            let bits = a.next_u32() >> 8;
            let x = b.next_f32();
            assert_eq!(x, bits as f32 / 16_777_216.0);
            assert!((0.0..1.0).contains(&x));
        }
        // Each sample of each pixel has a stream of its own.
        let mut s = [(1, 0), (0, 1), (0, 0)].map(|(p, k)| Pcg32::for_sample(9, p, k).next_u32());
        s.sort_unstable();
        assert!(s[0] != s[1] && s[1] != s[2]);
    }
}
