//! Wrap modes: how texel indices outside a level map back into it (glTF sampler
//! `wrapS`/`wrapT`).

/// How texture coordinates outside `[0, 1]` are mapped back (glTF sampler `wrapS`/`wrapT`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum WrapMode {
    /// Tile: texel `i` is `i mod size`.
    #[default]
    Repeat,
    /// Clamp to the edge texel.
    ClampToEdge,
    /// Tile, mirroring every other copy: period `2 size`, the second half reversed.
    MirroredRepeat,
}

impl WrapMode {
    /// The texel index that integer coordinate `i` maps to in a level `size` texels wide.
    #[inline]
    #[must_use]
    pub fn apply(self, i: i64, size: u32) -> u32 {
        let n = i64::from(size);
        let j = match self {
            Self::Repeat => i.rem_euclid(n),
            Self::ClampToEdge => i.clamp(0, n - 1),
            Self::MirroredRepeat => {
                let m = i.rem_euclid(2 * n);
                if m >= n { 2 * n - 1 - m } else { m }
            }
        };
        j as u32
    }

    /// [`WrapMode::apply`] of `i` and of `i + 1` (saturating), the two columns (or rows) a
    /// bilinear sample reads, without a division when `i` is inside the level or one level
    /// width to its left (every sample of coordinates in `[0, 1]`).
    // Twice a bilinear sample; as a call it was a tenth of one.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    pub(super) fn pair(self, i: i64, size: u32) -> (u32, u32) {
        let n = i64::from(size);
        match self {
            Self::Repeat if i < i64::MAX => {
                let a = if (0..n).contains(&i) {
                    i
                } else if (-n..0).contains(&i) {
                    i + n
                } else {
                    i.rem_euclid(n)
                };
                let b = if a + 1 == n { 0 } else { a + 1 };
                (a as u32, b as u32)
            }
            Self::ClampToEdge => (
                i.clamp(0, n - 1) as u32,
                i.saturating_add(1).clamp(0, n - 1) as u32,
            ),
            _ => (self.apply(i, size), self.apply(i.saturating_add(1), size)),
        }
    }
}
