//! The byte encodings of texels: sRGB and linear bytes to linear values through 256-entry
//! tables (one channel set at a time), and linear values back to the nearest sRGB or unorm
//! byte.

use std::sync::LazyLock;

use glam::Vec4;

/// sRGB byte to linear: `c / 12.92` below `0.04045`, `((c + 0.055) / 1.055)^2.4` above (IEC 61966-2-1).
pub(super) static SRGB_TO_LINEAR: LazyLock<[f32; 256]> = LazyLock::new(|| {
    std::array::from_fn(|v| {
        let c = v as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    })
});

/// A byte as a linear unorm value `b / 255`, the decoding of
/// [`Texture::from_linear_data`](super::Texture::from_linear_data)
/// and of every alpha byte (a division a texel cost a fifth of a bilinear sample).
pub(super) static UNORM_TO_LINEAR: [f32; 256] = {
    let mut t = [0.0; 256];
    let mut v = 0;
    while v < 256 {
        t[v] = v as f32 / 255.0;
        v += 1;
    }
    t
};

/// The byte-to-linear table of RGB channels: linear bytes for data textures, sRGB otherwise.
#[inline]
pub(super) fn byte_to_linear(data: bool) -> &'static [f32; 256] {
    if data {
        &UNORM_TO_LINEAR
    } else {
        &SRGB_TO_LINEAR
    }
}

/// Which channels of a texel a read decodes: bit `c` for channel `c` (R = 1, G = 2, B = 4,
/// A = 8); the others read as 0. Each decoded channel has the bits of a read of all four.
pub(crate) type Channels = u8;
/// All four channels.
pub(crate) const RGBA: Channels = 0b1111;
/// Colour without alpha (a base colour or an emission when shading).
pub(crate) const RGB: Channels = 0b0111;
/// Green and blue (glTF's roughness and metallic).
pub(crate) const GB: Channels = 0b0110;

/// A stored texel as linear RGBA in the channels `C` (the others 0): RGB through `lut`
/// ([`byte_to_linear`]), alpha `b / 255`. A channel left out saves its table lookup (the
/// lookups are most of a texture read).
#[allow(clippy::inline_always)]
#[inline(always)]
pub(super) fn decode<const C: Channels>(t: [u8; 4], lut: &[f32; 256]) -> Vec4 {
    let channel = |c: usize, lut: &[f32; 256]| {
        if C & (1 << c) != 0 {
            lut[usize::from(t[c])]
        } else {
            0.0
        }
    };
    Vec4::new(
        channel(0, lut),
        channel(1, lut),
        channel(2, lut),
        channel(3, &UNORM_TO_LINEAR),
    )
}

/// Linear to the nearest sRGB byte (the inverse of [`SRGB_TO_LINEAR`], clamped to `[0, 1]`):
/// `round(255 V)` with `V = 12.92 L` up to `L = 0.0031308`, `1.055 L^(1/2.4) - 0.055` above.
///
/// Equal to [`srgb8_by_formula`] (which a mip chain of 2048 x 2048 texels would call 4 million
/// times a channel, `powf` and `roundf` each), from the least linear value of each code: the
/// formula is monotonic, so the code of `L` is the last code whose least value is at most `L`,
/// found from a table of [`BUCKETS`] starting codes and one comparison each way.
pub(super) fn linear_to_srgb8(l: f32) -> u8 {
    SRGB8_ENCODER.code(l)
}

/// [`linear_to_srgb8`] as its formula says it, the definition its tables are built from.
pub(super) fn srgb8_by_formula(l: f32) -> u8 {
    let l = clamp_unit(l);
    let c = if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    (c * 255.0).round() as u8
}

/// `l` clamped to `[0, 1]`, 0 for NaN and infinities.
#[inline]
fn clamp_unit(l: f32) -> f32 {
    if l.is_finite() {
        l.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Starting codes of [`linear_to_srgb8`]: one per `1 / BUCKETS` of the linear range, fewer
/// than one code apart where the curve is steepest (255 * 12.92 codes per unit near 0).
pub(super) const BUCKETS: usize = 4096;

/// The tables of [`linear_to_srgb8`].
pub(super) struct Srgb8Encoder {
    /// `least[k]`: the least `f32` in `[0, 1]` that [`srgb8_by_formula`] rounds to `k` or more;
    /// `least[256]` is infinite (no code above 255).
    pub(super) least: [f32; 257],
    /// `start[i]`: the code of `i / BUCKETS`.
    start: [u8; BUCKETS],
}

impl Srgb8Encoder {
    /// [`linear_to_srgb8`] of `l`.
    ///
    /// A bucket holds at most one code boundary, so the start needs at most one step up; and
    /// `l * BUCKETS` can round into the next bucket only within an ulp of its edge, so at most
    /// one step down. Both steps are comparisons, not branches.
    #[inline]
    pub(super) fn code(&self, l: f32) -> u8 {
        let l = clamp_unit(l);
        let mut code = usize::from(self.start[((l * BUCKETS as f32) as usize).min(BUCKETS - 1)]);
        code -= usize::from(l < self.least[code]);
        code += usize::from(l >= self.least[code + 1]);
        code as u8
    }
}

pub(super) static SRGB8_ENCODER: LazyLock<Srgb8Encoder> = LazyLock::new(|| {
    // Bisection over the bit patterns, which order non-negative floats as their values.
    let least = std::array::from_fn(|k| {
        let (mut lo, mut hi) = (0u32, 1.0f32.to_bits());
        match k {
            0 => return 0.0,
            256 => return f32::INFINITY,
            _ => {}
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if usize::from(srgb8_by_formula(f32::from_bits(mid))) >= k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        f32::from_bits(hi)
    });
    let start = std::array::from_fn(|i| srgb8_by_formula(i as f32 / BUCKETS as f32));
    Srgb8Encoder { least, start }
});

/// A linear value in `[0, 1]` as the byte `round(255 a)` (clamped; 0 for NaN), without a call
/// to `roundf`: `255 a + 0.5` is exact in `f64`, and truncation then rounds half up.
pub(super) fn unorm8(a: f32) -> u8 {
    (f64::from(clamp_unit(a) * 255.0) + 0.5) as u8
}
