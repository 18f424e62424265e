//! Textures: a mip chain of sRGB-encoded RGBA8 levels, wrap modes, bilinear and trilinear
//! sampling with the level chosen from the screen-space footprint.
//!
//! Texels are stored as 8-bit sRGB (alpha linear), four bytes each, and decoded to linear through
//! a 256-entry table when sampled: a 4096 x 4096 texture and its chain take 85 MB instead of the
//! 340 MB of `f32` RGBA, and models such as Sponza carry dozens of textures. Filtering (mip
//! construction and interpolation) happens on linear values.

use std::sync::LazyLock;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use rayon::prelude::*;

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
    fn pair(self, i: i64, size: u32) -> (u32, u32) {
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

/// `floor(x)`, bit for bit (`-0.0` stays `-0.0`, NaN and infinities stay), without a call: baseline
/// x86-64 has no rounding instruction, so `f32::floor` is a call into libm, and a bilinear
/// sample takes two.
#[inline]
fn floor(x: f32) -> f32 {
    // From 2^23 up every f32 is an integer.
    if x.abs() < 8_388_608.0 {
        let t = (x as i32 as f32).copysign(x);
        if t > x { t - 1.0 } else { t }
    } else {
        x
    }
}

/// What is wrong with a texture's input.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TextureError {
    /// A side is zero or larger than [`MAX_TEXTURE_SIZE`].
    #[error("texture size {width} x {height}: each side must be 1 ..= {MAX_TEXTURE_SIZE}")]
    Size {
        /// Width in texels.
        width: u32,
        /// Height in texels.
        height: u32,
    },
    /// The texel slice does not hold `width * height` texels.
    #[error("texture of {width} x {height} needs {expected} texels, got {found}")]
    Length {
        /// Width in texels.
        width: u32,
        /// Height in texels.
        height: u32,
        /// `width * height`.
        expected: usize,
        /// Texels given.
        found: usize,
    },
}

/// Largest accepted texture side.
pub const MAX_TEXTURE_SIZE: u32 = 32768;

/// sRGB byte to linear: `c / 12.92` below `0.04045`, `((c + 0.055) / 1.055)^2.4` above (IEC 61966-2-1).
static SRGB_TO_LINEAR: LazyLock<[f32; 256]> = LazyLock::new(|| {
    std::array::from_fn(|v| {
        let c = v as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    })
});

/// A byte as a linear unorm value `b / 255`, the decoding of [`Texture::from_linear_data`]
/// and of every alpha byte (a division a texel cost a fifth of a bilinear sample).
static UNORM_TO_LINEAR: [f32; 256] = {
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
fn byte_to_linear(data: bool) -> &'static [f32; 256] {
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
fn decode<const C: Channels>(t: [u8; 4], lut: &[f32; 256]) -> Vec4 {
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
fn linear_to_srgb8(l: f32) -> u8 {
    SRGB8_ENCODER.code(l)
}

/// [`linear_to_srgb8`] as its formula says it, the definition its tables are built from.
fn srgb8_by_formula(l: f32) -> u8 {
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
const BUCKETS: usize = 4096;

/// The tables of [`linear_to_srgb8`].
struct Srgb8Encoder {
    /// `least[k]`: the least `f32` in `[0, 1]` that [`srgb8_by_formula`] rounds to `k` or more;
    /// `least[256]` is infinite (no code above 255).
    least: [f32; 257],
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
    fn code(&self, l: f32) -> u8 {
        let l = clamp_unit(l);
        let mut code = usize::from(self.start[((l * BUCKETS as f32) as usize).min(BUCKETS - 1)]);
        code -= usize::from(l < self.least[code]);
        code += usize::from(l >= self.least[code + 1]);
        code as u8
    }
}

static SRGB8_ENCODER: LazyLock<Srgb8Encoder> = LazyLock::new(|| {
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
fn unorm8(a: f32) -> u8 {
    (f64::from(clamp_unit(a) * 255.0) + 0.5) as u8
}

/// Rows of a mip level built by one rayon task at least.
const MIP_ROWS_PER_TASK: usize = 16;

/// One level of the chain: RGB bytes (sRGB, or linear for data textures) and linear alpha,
/// row 0 first.
#[derive(Clone, Debug, PartialEq)]
struct Level {
    width: u32,
    height: u32,
    texels: Vec<[u8; 4]>,
}

/// A texture with its mip chain, built once; sampling never allocates.
///
/// Texture coordinates follow glTF: `(0, 0)` is the top-left corner of the first row of texels,
/// `(1, 1)` the bottom-right corner of the last; texel `(i, j)` has its centre at
/// `((i + 0.5) / width, (j + 0.5) / height)`.
///
/// ```
/// use glam::{Vec2, Vec4};
/// use illum_raster::{Texture, WrapMode};
///
/// // 2 x 1: a black texel and a white one.
/// let t = Texture::from_srgb8(2, 1, [[0, 0, 0, 255], [255, 255, 255, 255]], WrapMode::Repeat, WrapMode::Repeat)?;
/// assert_eq!(t.sample_level(Vec2::new(0.75, 0.5), 0), Vec4::ONE); // the white texel's centre
/// assert!((t.sample_level(Vec2::new(0.5, 0.5), 0).x - 0.5).abs() < 1e-6); // halfway, linear
/// # Ok::<(), illum_raster::TextureError>(())
/// ```
///
/// Colour textures ([`Texture::from_srgb8`], [`Texture::from_linear`]) keep their RGB as sRGB
/// bytes; data textures ([`Texture::from_linear_data`], such as glTF's metallic-roughness maps,
/// whose channels are not colours) keep it as linear bytes `b / 255`. Sampling returns linear
/// values either way.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    levels: Vec<Level>,
    wrap_s: WrapMode,
    wrap_t: WrapMode,
    /// RGB bytes are linear (`b / 255`) rather than sRGB.
    data: bool,
}

impl Texture {
    /// A texture from 8-bit sRGB RGBA texels (alpha linear), row 0 first, with its mip chain.
    /// Texels given as a `Vec` are kept, not copied.
    pub fn from_srgb8(
        width: u32,
        height: u32,
        texels: impl Into<Vec<[u8; 4]>>,
        wrap_s: WrapMode,
        wrap_t: WrapMode,
    ) -> Result<Self, TextureError> {
        Self::from_bytes(width, height, texels.into(), wrap_s, wrap_t, false)
    }

    /// A data texture from 8-bit RGBA texels whose channels are the numbers `b / 255` (no sRGB
    /// curve), as a PNG of a metallic-roughness map stores them; see
    /// [`Texture::from_linear_data`].
    pub fn from_data8(
        width: u32,
        height: u32,
        texels: impl Into<Vec<[u8; 4]>>,
        wrap_s: WrapMode,
        wrap_t: WrapMode,
    ) -> Result<Self, TextureError> {
        Self::from_bytes(width, height, texels.into(), wrap_s, wrap_t, true)
    }

    /// A texture from linear RGBA texels (encoded to 8-bit sRGB, values clamped to `[0, 1]`).
    pub fn from_linear(
        width: u32,
        height: u32,
        texels: &[[f32; 4]],
        wrap_s: WrapMode,
        wrap_t: WrapMode,
    ) -> Result<Self, TextureError> {
        let texels = texels
            .iter()
            .map(|t| {
                [
                    linear_to_srgb8(t[0]),
                    linear_to_srgb8(t[1]),
                    linear_to_srgb8(t[2]),
                    unorm8(t[3]),
                ]
            })
            .collect();
        Self::from_bytes(width, height, texels, wrap_s, wrap_t, false)
    }

    /// A data texture from linear RGBA values (clamped to `[0, 1]`), stored as 8-bit unorm
    /// without the sRGB curve: for maps whose channels are numbers, not colours (glTF's
    /// metallic-roughness texture), where sRGB bytes would be coarser at the top of the range.
    ///
    /// ```
    /// use glam::{Vec2, Vec4};
    /// use illum_raster::{Texture, WrapMode};
    ///
    /// let t = Texture::from_linear_data(1, 1, &[[0.0, 0.5, 1.0, 1.0]], WrapMode::Repeat, WrapMode::Repeat)?;
    /// let v = t.sample_level(Vec2::splat(0.5), 0);
    /// assert_eq!(v, Vec4::new(0.0, 128.0 / 255.0, 1.0, 1.0));
    /// # Ok::<(), illum_raster::TextureError>(())
    /// ```
    pub fn from_linear_data(
        width: u32,
        height: u32,
        texels: &[[f32; 4]],
        wrap_s: WrapMode,
        wrap_t: WrapMode,
    ) -> Result<Self, TextureError> {
        let texels = texels.iter().map(|t| t.map(unorm8)).collect();
        Self::from_bytes(width, height, texels, wrap_s, wrap_t, true)
    }

    /// Whether this is a data texture (linear bytes, [`Texture::from_linear_data`]).
    #[inline]
    #[must_use]
    pub fn is_data(&self) -> bool {
        self.data
    }

    /// The byte-to-linear table of the RGB channels.
    #[inline]
    fn lut(&self) -> &'static [f32; 256] {
        byte_to_linear(self.data)
    }

    /// Checks that `texels` holds `width x height` texels, then builds the chain down to 1 x 1:
    /// level `k + 1` is `max(1, floor(size_k / 2))` a side, each texel the mean of the (up to)
    /// 2 x 2 texels it covers in level `k` (box filter, on linear values, re-encoded as the base
    /// level's bytes). An odd side's last row or column is folded into its neighbour's texel (a
    /// 3-wide box there).
    fn from_bytes(
        width: u32,
        height: u32,
        texels: Vec<[u8; 4]>,
        wrap_s: WrapMode,
        wrap_t: WrapMode,
        data: bool,
    ) -> Result<Self, TextureError> {
        check(width, height, texels.len())?;
        let base = Level {
            width,
            height,
            texels,
        };
        let lut = byte_to_linear(data);
        let srgb8 = &*SRGB8_ENCODER;
        let encode = |l: f32| if data { unorm8(l) } else { srgb8.code(l) };
        let mut levels = vec![base];
        loop {
            let src = levels.last().expect("the chain has its base level");
            if src.width == 1 && src.height == 1 {
                break;
            }
            let (w, h) = ((src.width / 2).max(1), (src.height / 2).max(1));
            // The source texels `first..=last` of destination texel `d` along one axis.
            let span = |d: u32, dst: u32, src: u32| {
                let first = (d * 2).min(src - 1);
                let last = if d + 1 == dst { src - 1 } else { d * 2 + 1 };
                (first as usize, last.min(src - 1) as usize)
            };
            let sw = src.width as usize;
            // Rows in parallel (a scene's textures are decoded in parallel too, but a few big
            // ones would leave a core idle); each texel depends on its sources only.
            let mut texels = vec![[0u8; 4]; w as usize * h as usize];
            texels
                .par_chunks_mut(w as usize)
                .with_min_len(MIP_ROWS_PER_TASK)
                .enumerate()
                .for_each(|(y, out)| {
                    let (y0, y1) = span(y as u32, h, src.height);
                    for (x, o) in out.iter_mut().enumerate() {
                        let (x0, x1) = span(x as u32, w, src.width);
                        let mut sum = Vec4::ZERO;
                        let mut count = 0.0;
                        for row in src.texels[y0 * sw..(y1 + 1) * sw].chunks_exact(sw) {
                            for t in &row[x0..=x1] {
                                sum += decode::<RGBA>(*t, lut);
                                count += 1.0;
                            }
                        }
                        let m = sum / count;
                        *o = [encode(m.x), encode(m.y), encode(m.z), unorm8(m.w)];
                    }
                });
            levels.push(Level {
                width: w,
                height: h,
                texels,
            });
        }
        Ok(Self {
            levels,
            wrap_s,
            wrap_t,
            data,
        })
    }

    /// Number of mip levels (1 for a 1 x 1 texture).
    #[inline]
    #[must_use]
    pub fn levels(&self) -> usize {
        self.levels.len()
    }

    /// Width and height of level `level` (the last level past the end).
    #[inline]
    #[must_use]
    pub fn size(&self, level: usize) -> (u32, u32) {
        let l = &self.levels[level.min(self.levels.len() - 1)];
        (l.width, l.height)
    }

    /// The texel of the last (1 x 1) level: the texture's mean, box-filtered level by level
    /// (exact for power-of-two sides up to the 8-bit rounding of each level), linear RGBA.
    #[inline]
    #[must_use]
    pub fn mean(&self) -> Vec4 {
        self.texel(self.levels.len() - 1, 0, 0)
    }

    /// The wrap modes along u and v.
    #[inline]
    #[must_use]
    pub fn wrap(&self) -> (WrapMode, WrapMode) {
        (self.wrap_s, self.wrap_t)
    }

    /// Texel `(x, y)` of `level`, after wrapping, as linear RGBA.
    #[inline]
    #[must_use]
    pub fn texel(&self, level: usize, x: i64, y: i64) -> Vec4 {
        let l = &self.levels[level.min(self.levels.len() - 1)];
        let i = self.wrap_s.apply(x, l.width);
        let j = self.wrap_t.apply(y, l.height);
        decode::<RGBA>(l.texels[(j * l.width + i) as usize], self.lut())
    }

    /// Bilinear sample of one level: with `x = u w - 1/2`, `y = v h - 1/2`,
    /// `T = (1-fx)(1-fy) t00 + fx (1-fy) t10 + (1-fx) fy t01 + fx fy t11` over the four texels
    /// around `(x, y)`, each index wrapped on its own (the texels [`Texture::texel`] gives).
    /// Non-finite coordinates read texel 0.
    #[must_use]
    pub fn sample_level(&self, uv: Vec2, level: usize) -> Vec4 {
        self.filter::<RGBA>(&self.taps(uv, level))
    }

    /// Where [`Texture::sample_level`] reads level `level` at `uv`: what depends on the level's
    /// size and the wrap modes only, so textures that share them share it.
    // Six times a sample of a glTF material; as calls they cost 4 % of such a frame.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn taps(&self, uv: Vec2, level: usize) -> Taps {
        let level = level.min(self.levels.len() - 1);
        let (w, h) = self.size(level);
        let finite = |v: f32| if v.is_finite() { v } else { 0.0 };
        let x = finite(uv.x) * w as f32 - 0.5;
        let y = finite(uv.y) * h as f32 - 0.5;
        let (x0, y0) = (floor(x), floor(y));
        // Saturating casts: huge coordinates stay in range of the i64 wrap arithmetic.
        let (i0, i1) = self.wrap_s.pair(x0 as i64, w);
        let (j0, j1) = self.wrap_t.pair(y0 as i64, h);
        Taps {
            level,
            rows: [(j0 * w) as usize, (j1 * w) as usize],
            cols: [i0 as usize, i1 as usize],
            fx: x - x0,
            fy: y - y0,
        }
    }

    /// The bilinear sum at taps `t`.
    // Six times a sample of a glTF material; as calls they cost 4 % of such a frame.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn filter<const C: Channels>(&self, t: &Taps) -> Vec4 {
        let texels = &self.levels[t.level].texels;
        let lut = self.lut();
        let at = |row: usize, col: usize| decode::<C>(texels[row + col], lut);
        let [r0, r1] = t.rows;
        let [c0, c1] = t.cols;
        let top = at(r0, c0).lerp(at(r0, c1), t.fx);
        let bottom = at(r1, c0).lerp(at(r1, c1), t.fx);
        top.lerp(bottom, t.fy)
    }

    /// Whether `other` is read at the same texels with the same weights as `self` for any
    /// coordinates and derivatives: the same level 0, hence the same chain, and wrap modes.
    #[inline]
    fn same_footprint(&self, other: &Texture) -> bool {
        self.size(0) == other.size(0)
            && self.levels.len() == other.levels.len()
            && (self.wrap_s, self.wrap_t) == (other.wrap_s, other.wrap_t)
    }

    /// The level of detail `lambda = log2(rho)`, `rho = max(|du/dx, dv/dx| , |du/dy, dv/dy|)`
    /// measured in texels of level 0 (OpenGL 4.6 section 8.14, the isotropic footprint), clamped
    /// to `[0, levels - 1]`; non-finite derivatives give 0.
    #[must_use]
    pub fn lod(&self, duv_dx: Vec2, duv_dy: Vec2) -> f32 {
        let (w, h) = self.size(0);
        let scale = Vec2::new(w as f32, h as f32);
        let rho2 = (duv_dx * scale)
            .length_squared()
            .max((duv_dy * scale).length_squared());
        if rho2 <= 1.0 {
            // Magnified: lambda <= 0, clamped to 0, without the square root and the log2.
            return 0.0;
        }
        let rho = rho2.sqrt();
        let max = (self.levels.len() - 1) as f32;
        let lambda = rho.log2();
        if lambda.is_nan() {
            0.0
        } else {
            lambda.clamp(0.0, max)
        }
    }

    /// Trilinear sample: bilinear in levels `floor(lambda)` and `floor(lambda) + 1`, blended by
    /// the fraction of `lambda = lod(duv_dx, duv_dy)`; `duv_dx` and `duv_dy` are the changes of
    /// `uv` from one pixel to the next along the screen's x and y.
    #[must_use]
    pub fn sample(&self, uv: Vec2, duv_dx: Vec2, duv_dy: Vec2) -> Vec4 {
        let [s] = self.sample_lanes::<1, RGBA>(&[(uv, duv_dx, duv_dy)]);
        s
    }

    /// The levels a trilinear sample at level of detail `lambda` reads: `floor(lambda)`, and
    /// the fraction of `lambda` when it is not 0 and the next level exists.
    #[inline]
    fn levels_at(&self, lambda: f32) -> (usize, Option<f32>) {
        let k = floor(lambda);
        let (f, k) = (lambda - k, k as usize);
        (k, (f > 0.0 && k + 1 < self.levels.len()).then_some(f))
    }

    /// [`Texture::sample`] at `L` points `(uv, d uv / dx, d uv / dy)` at once, each step done
    /// for every point before the next (the points' chains of dependent operations, from the
    /// `log2` to the texel reads, then overlap), each result the bits of its own `sample` in
    /// the channels `C` (the others 0).
    #[inline]
    pub(crate) fn sample_lanes<const L: usize, const C: Channels>(
        &self,
        uvd: &[UvAt; L],
    ) -> [Vec4; L] {
        let lambda = uvd.map(|(_, dx, dy)| self.lod(dx, dy));
        let levels = lambda.map(|lambda| self.levels_at(lambda));
        let near: [Taps; L] = std::array::from_fn(|i| self.taps(uvd[i].0, levels[i].0));
        let a = near.map(|t| self.filter::<C>(&t));
        std::array::from_fn(|i| match levels[i] {
            (k, Some(f)) => a[i].lerp(self.filter::<C>(&self.taps(uvd[i].0, k + 1)), f),
            (_, None) => a[i],
        })
    }
}

/// Where a bilinear sample of one level reads: the level, the offsets of its two rows and
/// its two columns, and the weights.
#[derive(Clone, Copy, Debug, Default)]
struct Taps {
    level: usize,
    rows: [usize; 2],
    cols: [usize; 2],
    fx: f32,
    fy: f32,
}

/// A point to sample: `(uv, d uv / dx, d uv / dy)`.
pub(crate) type UvAt = (Vec2, Vec2, Vec2);

/// The trilinear samples ([`Texture::sample`]) of several textures at `L` points, `None`
/// where there is no texture, each with the bits of its own `sample` in its `channels` (the
/// others 0).
///
/// Textures with the first one's sizes and wrap modes share its level of detail and texel
/// positions (a glTF material's maps usually do): one `log2` and one set of wrapped indices a
/// point for all of them, and their texel reads independent of each other. (For one texture
/// [`Texture::sample_lanes`] is the same, compiled leaner.)
#[inline]
pub(crate) fn sample_each<const N: usize, const L: usize>(
    textures: [Option<&Texture>; N],
    channels: [Channels; N],
    points: &[UvAt; L],
) -> [[Option<Vec4>; N]; L] {
    let Some(first) = textures.iter().flatten().next() else {
        return [[None; N]; L];
    };
    // Loops over the points step by step, not `map` and `from_fn`: those moved the arrays
    // through `memcpy` calls (5 % of a frame of metallic-roughness materials).
    let mut levels = [(0, None); L];
    for (level, (_, dx, dy)) in levels.iter_mut().zip(points) {
        *level = first.levels_at(first.lod(*dx, *dy));
    }
    let mut near = [Taps::default(); L];
    let mut far = [None; L];
    for i in 0..L {
        let (k, f) = levels[i];
        near[i] = first.taps(points[i].0, k);
        far[i] = f.map(|f| (first.taps(points[i].0, k + 1), f));
    }
    let mut out = [[None; N]; L];
    for (j, t) in textures.into_iter().enumerate() {
        let Some(t) = t else { continue };
        let samples = match channels[j] {
            RGB => each_point::<L, RGB>(t, first, points, &near, &far),
            GB => each_point::<L, GB>(t, first, points, &near, &far),
            _ => each_point::<L, RGBA>(t, first, points, &near, &far),
        };
        for i in 0..L {
            out[i][j] = Some(samples[i]);
        }
    }
    out
}

/// [`sample_each`]'s samples of one texture `t` in channels `C`, at the taps `near` and `far`
/// of texture `first` where `t` has its footprint.
#[allow(clippy::inline_always)]
#[inline(always)]
fn each_point<const L: usize, const C: Channels>(
    t: &Texture,
    first: &Texture,
    points: &[UvAt; L],
    near: &[Taps; L],
    far: &[Option<(Taps, f32)>; L],
) -> [Vec4; L] {
    if !t.same_footprint(first) {
        return t.sample_lanes::<L, C>(points);
    }
    let mut out = [Vec4::ZERO; L];
    for i in 0..L {
        let a = t.filter::<C>(&near[i]);
        out[i] = match &far[i] {
            Some((far, f)) => a.lerp(t.filter::<C>(far), *f),
            None => a,
        };
    }
    out
}

/// Texture coordinates across one source triangle and their screen-space derivatives.
///
/// The rasterizer keeps per sample `(P1, P2, Q) = (b1/w, b2/w, 1/w)`, linear on the screen.
/// With `c_i = (x_i, y_i, w_i)` the clip-space corners, `[X w, Y w, w]^T = M b` for the matrix
/// `M = [c0 c1 c2]`, so `b / w = M^-1 (X, Y, 1)^T`: the rows of `M^-1` are the NDC gradients of
/// `b_i / w` (Olano and Greer 1997), exact even for corners behind the eye. Then
/// `uv = uv0 + b1 (uv1 - uv0) + b2 (uv2 - uv0)` with `b_i = P_i / Q`, and
/// `d b_i = (d P_i - b_i d Q) / Q`. Screen interpolation takes `w = 1` at the projected corners.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct UvSetup {
    uv0: Vec2,
    e1: Vec2,
    e2: Vec2,
    /// Per-sample gradients of `P1`, `P2` and `Q` along x and y.
    g1: Vec2,
    g2: Vec2,
    gq: Vec2,
}

impl UvSetup {
    /// The setup of the triangle `p` (world space) with coordinates `uv`, for a frame of
    /// `ws x hs` samples seen through `vp`.
    pub(crate) fn new(
        vp: &Mat4,
        p: [Vec3; 3],
        uv: [Vec2; 3],
        ws: f32,
        hs: f32,
        perspective: bool,
    ) -> Self {
        let c = p.map(|p| {
            let c = vp.mul_vec4(p.extend(1.0));
            if perspective {
                Vec3::new(c.x, c.y, c.w)
            } else {
                Vec3::new(c.x / c.w, c.y / c.w, 1.0)
            }
        });
        let inv = Mat3::from_cols(c[0], c[1], c[2]).inverse();
        // NDC to samples: X = 2 x / ws - 1, Y = 1 - 2 y / hs.
        let scale = Vec2::new(2.0 / ws, -2.0 / hs);
        let g = |i: usize| inv.row(i).truncate() * scale;
        let (g0, g1, g2) = (g(0), g(1), g(2));
        Self {
            uv0: uv[0],
            e1: uv[1] - uv[0],
            e2: uv[2] - uv[0],
            g1,
            g2,
            gq: g0 + g1 + g2,
        }
    }

    /// `(uv, d uv / dx, d uv / dy)` at a sample holding `a = (z, P1, P2, Q)`, per sample.
    #[inline]
    pub(crate) fn at(&self, a: Vec4) -> (Vec2, Vec2, Vec2) {
        let inv_q = 1.0 / a.w;
        let (b1, b2) = (a.y * inv_q, a.z * inv_q);
        let uv = self.uv0 + self.e1 * b1 + self.e2 * b2;
        let d1 = (self.g1 - self.gq * b1) * inv_q;
        let d2 = (self.g2 - self.gq * b2) * inv_q;
        (
            uv,
            self.e1 * d1.x + self.e2 * d2.x,
            self.e1 * d1.y + self.e2 * d2.y,
        )
    }
}

fn check(width: u32, height: u32, found: usize) -> Result<(), TextureError> {
    if width == 0 || height == 0 || width > MAX_TEXTURE_SIZE || height > MAX_TEXTURE_SIZE {
        return Err(TextureError::Size { width, height });
    }
    let expected = width as usize * height as usize;
    if found != expected {
        return Err(TextureError::Length {
            width,
            height,
            expected,
            found,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A 4 x 4 texture whose texel (i, j) has red = i/3 and green = j/3 in sRGB bytes 0, 85, 170, 255.
    fn ramp() -> Texture {
        let texels: Vec<[u8; 4]> = (0..16)
            .map(|k| [(k % 4) as u8 * 85, (k / 4) as u8 * 85, 0, 255])
            .collect();
        Texture::from_srgb8(4, 4, texels, WrapMode::Repeat, WrapMode::Repeat).unwrap()
    }

    fn lin(byte: u8) -> f32 {
        SRGB_TO_LINEAR[byte as usize]
    }

    #[test]
    fn texel_centres_give_exact_texels() {
        let t = ramp();
        for j in 0..4 {
            for i in 0..4 {
                let uv = Vec2::new((i as f32 + 0.5) / 4.0, (j as f32 + 0.5) / 4.0);
                let s = t.sample_level(uv, 0);
                assert_eq!(
                    s,
                    Vec4::new(lin(i * 85), lin(j * 85), 0.0, 1.0),
                    "texel {i} {j}"
                );
            }
        }
    }

    #[test]
    fn bilinear_between_centres_is_the_linear_mean() {
        let t = ramp();
        // Halfway between texels (1, 2) and (2, 2): x = 2 - 0.5 = 1.5.
        let s = t.sample_level(Vec2::new(0.5, 2.5 / 4.0), 0);
        assert!((s.x - 0.5 * (lin(85) + lin(170))).abs() < 1e-6);
        assert!((s.y - lin(170)).abs() < 1e-6);
        // The centre of four texels: the mean of the four.
        let s = t.sample_level(Vec2::new(0.5, 0.5), 0);
        assert!((s.y - 0.5 * (lin(85) + lin(170))).abs() < 1e-6);
    }

    #[test]
    fn srgb_round_trip_is_exact_for_bytes() {
        for b in 0..=255u8 {
            assert_eq!(linear_to_srgb8(lin(b)), b);
        }
        assert!((lin(128) - 0.215_861).abs() < 1e-5);
    }

    /// Floats around `x`: `x` itself and its neighbours up to `n` steps of the bit pattern away.
    fn around(x: f32, n: i32) -> impl Iterator<Item = f32> {
        (-n..=n).map(move |d| f32::from_bits(x.to_bits().saturating_add_signed(d)))
    }

    #[test]
    fn the_table_encoder_is_the_formula() {
        let mut values: Vec<f32> = vec![f32::NAN, f32::INFINITY, -f32::INFINITY, -1.0, -0.0, 2.0];
        for k in 1..256 {
            values.extend(around(SRGB8_ENCODER.least[k], 3));
        }
        for i in 0..=BUCKETS {
            values.extend(around(i as f32 / BUCKETS as f32, 3));
        }
        // Pseudo-random values over [0, 1] (a 32-bit LCG).
        let mut state = 12_345u32;
        values.extend((0..200_000).map(|_| {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        }));
        for l in values {
            assert_eq!(linear_to_srgb8(l), srgb8_by_formula(l), "linear {l:e}");
        }
    }

    /// Every float of `[0, 1]` (about 10^9 `powf`; run with `--ignored`). Passed on x86-64
    /// glibc when the table encoder was written.
    #[test]
    #[ignore = "a billion evaluations of the formula"]
    fn the_table_encoder_is_the_formula_everywhere() {
        for bits in 0..=1.0f32.to_bits() {
            let l = f32::from_bits(bits);
            assert_eq!(linear_to_srgb8(l), srgb8_by_formula(l), "linear {l:e}");
        }
    }

    #[test]
    fn bytes_of_unorm_values_round_half_up() {
        for k in 0..=255u8 {
            let a = f32::from(k) / 255.0;
            assert_eq!(unorm8(a), k);
            for l in around(a, 2).chain(around((f32::from(k) + 0.5) / 255.0, 2)) {
                assert_eq!(
                    unorm8(l),
                    (l.clamp(0.0, 1.0) * 255.0).round() as u8,
                    "{l:e}"
                );
            }
        }
        assert_eq!((unorm8(f32::NAN), unorm8(-3.0), unorm8(7.0)), (0, 0, 255));
    }

    #[test]
    fn wrap_modes_map_indices() {
        let n = 4;
        let r: Vec<u32> = (-5..9).map(|i| WrapMode::Repeat.apply(i, n)).collect();
        assert_eq!(r, [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]);
        let c: Vec<u32> = (-5..9).map(|i| WrapMode::ClampToEdge.apply(i, n)).collect();
        assert_eq!(c, [0, 0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, 3]);
        let m: Vec<u32> = (-5..9)
            .map(|i| WrapMode::MirroredRepeat.apply(i, n))
            .collect();
        assert_eq!(m, [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]);
    }

    #[test]
    fn wrap_modes_outside_the_unit_square() {
        let t = ramp();
        let red = |tex: &Texture, u: f32| tex.sample_level(Vec2::new(u, 0.125), 0).x;
        // Repeat: u + 1 reads the same texel.
        assert_eq!(red(&t, 1.125), lin(0));
        assert_eq!(red(&t, -0.125), lin(255));
        let clamp = Texture {
            wrap_s: WrapMode::ClampToEdge,
            ..t.clone()
        };
        assert_eq!(red(&clamp, 1.875), lin(255));
        assert_eq!(red(&clamp, -3.0), lin(0));
        // Across the seam at u = 0, clamp reads the edge texel alone, repeat blends with the
        // far edge.
        assert_eq!(red(&clamp, 0.0), lin(0));
        assert!((red(&t, 0.0) - 0.5 * lin(255)).abs() < 1e-6);
        let mirror = Texture {
            wrap_s: WrapMode::MirroredRepeat,
            ..t
        };
        // u in [1, 2) is reversed: 1.125 is texel 3's centre (the first texel past the mirror).
        assert_eq!(red(&mirror, 1.125), lin(255));
        assert_eq!(red(&mirror, 1.875), lin(0));
        assert_eq!(red(&mirror, -0.125), lin(0));
    }

    #[test]
    fn chain_sizes_and_box_filter() {
        let t = ramp();
        assert_eq!(t.levels(), 3);
        assert_eq!((t.size(1), t.size(2)), ((2, 2), (1, 1)));
        // Level 1 texel (0, 0) is the linear mean of reds 0, 85, 0, 85.
        let expected = linear_to_srgb8(0.5 * (lin(0) + lin(85)));
        assert_eq!(t.texel(1, 0, 0).x, lin(expected));
        // Non-square and odd: 5 x 2 -> 2 x 1 -> 1 x 1; the odd column joins the last texel.
        let texels: Vec<[u8; 4]> = (0..10)
            .map(|k| [if k % 5 == 4 { 255 } else { 0 }, 0, 0, 255])
            .collect();
        let t = Texture::from_srgb8(5, 2, texels, WrapMode::Repeat, WrapMode::Repeat).unwrap();
        assert_eq!(t.levels(), 3);
        assert_eq!(t.size(1), (2, 1));
        assert_eq!(t.texel(1, 0, 0).x, 0.0);
        assert_eq!(t.texel(1, 1, 0).x, lin(linear_to_srgb8(1.0 / 3.0)));
    }

    #[test]
    fn data_textures_keep_linear_bytes_and_filter_them_linearly() {
        let r = WrapMode::Repeat;
        let texels = [[0.0, 0.2, 1.0, 1.0], [1.0, 0.6, 1.0, 0.0]];
        let t = Texture::from_linear_data(2, 1, &texels, r, r).unwrap();
        assert!(t.is_data());
        // Bytes round(255 v), decoded as b / 255: 0.2 -> 51, 0.6 -> 153.
        assert_eq!(t.texel(0, 0, 0), Vec4::new(0.0, 51.0 / 255.0, 1.0, 1.0));
        assert_eq!(t.texel(0, 1, 0), Vec4::new(1.0, 153.0 / 255.0, 1.0, 0.0));
        // The 1 x 1 level is the linear mean: (0 + 255) / 2 -> 128, (51 + 153) / 2 = 102.
        assert_eq!(t.levels(), 2);
        assert_eq!(
            t.mean(),
            Vec4::new(128.0 / 255.0, 102.0 / 255.0, 1.0, 128.0 / 255.0)
        );
        // The same values as a colour texture take the sRGB curve: the mean of 0 and 1 is
        // linear 0.5 there too, but stored as the sRGB byte 188.
        let c = Texture::from_linear(2, 1, &texels, r, r).unwrap();
        assert!(!c.is_data());
        assert_eq!(c.mean().x, lin(188));
        assert_eq!(linear_to_srgb8(0.5), 188);
        // The same bytes given directly make the same texture.
        let bytes = vec![[0, 51, 255, 255], [255, 153, 255, 0]];
        assert_eq!(Texture::from_data8(2, 1, bytes, r, r).unwrap(), t);
        assert!(Texture::from_data8(2, 2, [[0; 4]], r, r).is_err());
    }

    #[test]
    fn level_selection_from_the_footprint() {
        // 256 x 256: 9 levels.
        let texels = vec![[0u8, 0, 0, 255]; 256 * 256];
        let t = Texture::from_srgb8(256, 256, texels, WrapMode::Repeat, WrapMode::Repeat).unwrap();
        assert_eq!(t.levels(), 9);
        let d = |texels_per_pixel: f32| Vec2::new(texels_per_pixel / 256.0, 0.0);
        assert_eq!(t.lod(d(1.0), Vec2::ZERO), 0.0);
        assert_eq!(t.lod(d(0.25), Vec2::ZERO), 0.0); // magnified: the base level
        assert!((t.lod(d(4.0), Vec2::ZERO) - 2.0).abs() < 1e-6);
        assert!((t.lod(Vec2::ZERO, Vec2::new(0.0, 8.0 / 256.0)) - 3.0).abs() < 1e-6);
        // The larger of the two axes decides.
        assert!((t.lod(d(2.0), Vec2::new(0.0, 16.0 / 256.0)) - 4.0).abs() < 1e-6);
        assert_eq!(t.lod(d(1e9), Vec2::ZERO), 8.0);
        assert_eq!(t.lod(Vec2::NAN, Vec2::ZERO), 0.0);
    }

    #[test]
    fn trilinear_blends_the_two_nearest_levels() {
        // A 2 x 2 checker: level 0 black/white, level 1 the linear mean 0.5.
        let b = [0, 0, 0, 255];
        let w = [255, 255, 255, 255];
        let t =
            Texture::from_srgb8(2, 2, [b, w, w, b], WrapMode::Repeat, WrapMode::Repeat).unwrap();
        let mid = lin(linear_to_srgb8(0.5));
        let centre = Vec2::new(0.25, 0.25);
        assert_eq!(t.sample(centre, Vec2::new(0.5, 0.0), Vec2::ZERO).x, 0.0); // lambda 0
        assert_eq!(t.sample(centre, Vec2::new(1.0, 0.0), Vec2::ZERO).x, mid); // lambda 1
        // lambda = 0.5: halfway between black and the mean.
        let half = t
            .sample(centre, Vec2::new(2f32.sqrt() / 2.0, 0.0), Vec2::ZERO)
            .x;
        assert!((half - 0.5 * mid).abs() < 1e-5, "{half}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let r = WrapMode::Repeat;
        assert_eq!(
            Texture::from_srgb8(0, 4, [], r, r),
            Err(TextureError::Size {
                width: 0,
                height: 4
            })
        );
        assert!(matches!(
            Texture::from_linear(2, 2, &[[0.0; 4]; 3], r, r),
            Err(TextureError::Length {
                expected: 4,
                found: 3,
                ..
            })
        ));
    }

    #[test]
    fn uv_derivatives_of_a_head_on_and_a_receding_quad() {
        use crate::Camera;
        // The quad [-1, 1]^2 at z = 0 fills a 64 x 64 frame seen from z = 1 with 90 degrees:
        // uv = ((x + 1) / 2, (1 - y) / 2) changes by 1/64 per sample.
        let cam = Camera {
            eye: Vec3::Z,
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 90.0,
            near: 0.1,
            far: 10.0,
        };
        let vp = cam.view_projection(1.0);
        let p = [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        let uv = [
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
        ];
        for perspective in [true, false] {
            let s = UvSetup::new(&vp, p, uv, 64.0, 64.0, perspective);
            // b = (1/4, 1/2, 1/4) at w = 1: the point (0.5, -0.5).
            let a = Vec4::new(0.0, 0.5, 0.25, 1.0);
            let (at, dx, dy) = s.at(a);
            assert!((at - Vec2::new(0.75, 0.75)).length() < 1e-6, "{at}");
            assert!((dx - Vec2::new(1.0 / 64.0, 0.0)).length() < 1e-6, "{dx}");
            assert!((dy - Vec2::new(0.0, 1.0 / 64.0)).length() < 1e-6, "{dy}");
        }
        // Tilted away about the x axis by 60 degrees, seen from z = 2: at the far edge (y
        // larger) u changes faster per sample than at the near one, and v faster than u.
        let tilt = glam::Mat3::from_rotation_x(-60f32.to_radians());
        let p = p.map(|q| tilt * q);
        let cam = Camera {
            eye: Vec3::new(0.0, 0.0, 2.0),
            ..cam
        };
        let vp = cam.view_projection(1.0);
        let s = UvSetup::new(&vp, p, uv, 64.0, 64.0, true);
        let sample = |b: [f32; 3]| {
            let q: [f32; 3] = p.map(|q| 1.0 / vp.mul_vec4(q.extend(1.0)).w);
            let qq = b[0] * q[0] + b[1] * q[1] + b[2] * q[2];
            s.at(Vec4::new(0.0, b[1] * q[1], b[2] * q[2], qq))
        };
        let (_, near_dx, near_dy) = sample([0.8, 0.1, 0.1]);
        let (_, far_dx, far_dy) = sample([0.1, 0.1, 0.8]);
        assert!(far_dx.length() > near_dx.length(), "{near_dx} {far_dx}");
        assert!(far_dy.length() > far_dx.length() * 1.5, "{far_dx} {far_dy}");
        assert!(near_dy.length() > near_dx.length(), "{near_dx} {near_dy}");
    }

    /// A 5 x 3 texture (odd sides, several levels) of distinct bytes and alphas.
    fn odd(wrap_s: WrapMode, wrap_t: WrapMode) -> Texture {
        let texels: Vec<[u8; 4]> = (0..15u8)
            .map(|k| [k * 17, 255 - k * 13, k * 7 + 3, 40 + k * 11])
            .collect();
        Texture::from_srgb8(5, 3, texels, wrap_s, wrap_t).unwrap()
    }

    /// The bilinear sample as its formula says it: four [`Texture::texel`] reads, each index
    /// wrapped on its own, and three lerps.
    fn bilinear_by_texels(t: &Texture, uv: Vec2, level: usize) -> Vec4 {
        let (w, h) = t.size(level);
        let finite = |v: f32| if v.is_finite() { v } else { 0.0 };
        let x = finite(uv.x) * w as f32 - 0.5;
        let y = finite(uv.y) * h as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (ix, iy) = (x0 as i64, y0 as i64);
        let (ix1, iy1) = (ix.saturating_add(1), iy.saturating_add(1));
        let top = t.texel(level, ix, iy).lerp(t.texel(level, ix1, iy), fx);
        let bottom = t.texel(level, ix, iy1).lerp(t.texel(level, ix1, iy1), fx);
        top.lerp(bottom, fy)
    }

    /// The trilinear sample as its definition says it: bilinear in levels `floor(lambda)` and
    /// the next, blended by the fraction of `lambda`.
    fn trilinear_by_definition(t: &Texture, (uv, dx, dy): UvAt) -> Vec4 {
        let lambda = t.lod(dx, dy);
        let (k, f) = (lambda.floor() as usize, lambda - lambda.floor());
        let s = t.sample_level(uv, k);
        if f > 0.0 && k + 1 < t.levels() {
            s.lerp(t.sample_level(uv, k + 1), f)
        } else {
            s
        }
    }

    #[test]
    fn the_inline_floor_is_floor_to_the_bit() {
        let mut values = vec![
            -0.0,
            0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            8_388_607.5,
            -8_388_607.5,
        ];
        values.extend([
            8_388_608.0,
            -8_388_608.0,
            1e30,
            -1e30,
            f32::MIN_POSITIVE,
            -1e-45,
        ]);
        for k in -3000..3000 {
            values.extend(around(k as f32 * 0.25, 2));
        }
        values.extend([f32::INFINITY, -f32::INFINITY, f32::MAX, -f32::MAX]);
        for x in values {
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "{x}");
        }
        assert!(floor(f32::NAN).is_nan());
    }

    #[test]
    fn bilinear_reads_the_texels_its_formula_names() {
        let modes = [
            WrapMode::Repeat,
            WrapMode::ClampToEdge,
            WrapMode::MirroredRepeat,
        ];
        let mut uvs = vec![
            Vec2::new(f32::NAN, 0.5),
            Vec2::new(f32::INFINITY, -f32::INFINITY),
        ];
        uvs.extend([
            Vec2::new(1e30, -1e30),
            Vec2::new(3e18, -3e18),
            Vec2::new(-0.0, 1.0),
        ]);
        for k in 0..4000 {
            // From -3 to 3 in both directions, off the texel grid and on it.
            let u = (k % 80) as f32 * 0.075 - 3.0;
            let v = (k / 80) as f32 * 0.12 - 3.0;
            uvs.extend([Vec2::new(u, v), Vec2::new(u.round() / 5.0, v.round() / 3.0)]);
        }
        for s in modes {
            for t in modes {
                let tex = odd(s, t);
                for &uv in &uvs {
                    for level in 0..tex.levels() {
                        let want = bilinear_by_texels(&tex, uv, level);
                        let got = tex.sample_level(uv, level);
                        assert_eq!(
                            got.to_array().map(f32::to_bits),
                            want.to_array().map(f32::to_bits),
                            "{uv} {s:?} {t:?} {level}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn textures_sampled_together_give_what_each_gives_alone() {
        let r = WrapMode::Repeat;
        let bytes = |n: u32| -> Vec<[u8; 4]> {
            (0..n)
                .map(|k| {
                    [
                        (k * 37) as u8,
                        (k * 101) as u8,
                        (k * 7) as u8,
                        (k * 13) as u8,
                    ]
                })
                .collect()
        };
        let colour = Texture::from_srgb8(16, 8, bytes(128), r, r).unwrap();
        // The same size: shares the taps (a data texture: another decoding of the bytes).
        let data = Texture::from_data8(16, 8, bytes(128), r, r).unwrap();
        // Another size, and the same size with another wrap mode: each reads on its own.
        let other = odd(r, WrapMode::ClampToEdge);
        let clamped = Texture::from_srgb8(16, 8, bytes(128), WrapMode::MirroredRepeat, r).unwrap();
        for k in 0..3000 {
            let uv = Vec2::new((k % 60) as f32 * 0.037 - 0.6, (k / 60) as f32 * 0.041 - 0.5);
            // From magnified (lambda 0) to past the last level, and non-finite.
            let s = 0.002 * 1.19f32.powi(k % 40);
            let dx = Vec2::new(s, 0.3 * s);
            let dy = if k % 97 == 0 {
                Vec2::NAN
            } else {
                Vec2::new(-0.2 * s, 0.8 * s)
            };
            // Trilinear as its definition says it, one texture at a time.
            let alone = |t: &Texture| {
                let s = trilinear_by_definition(t, (uv, dx, dy));
                assert_eq!(s, t.sample(uv, dx, dy));
                s.to_array().map(f32::to_bits)
            };
            let [together] = sample_each(
                [
                    Some(&colour),
                    None,
                    Some(&data),
                    Some(&other),
                    Some(&clamped),
                ],
                [RGBA; 5],
                &[(uv, dx, dy)],
            );
            // Fewer channels: the same bits in those, 0 in the others.
            let [fewer] = sample_each(
                [Some(&colour), Some(&data), Some(&other)],
                [RGB, GB, GB],
                &[(uv, dx, dy)],
            );
            let keep = |v: Option<Vec4>, mask: [bool; 4]| {
                v.map(|v| {
                    let a = v.to_array();
                    std::array::from_fn::<u32, 4, _>(|c| if mask[c] { a[c].to_bits() } else { 0 })
                })
            };
            let (rgb, gb) = ([true, true, true, false], [false, true, true, false]);
            let full = |t: &Texture| Some(t.sample(uv, dx, dy));
            assert_eq!(keep(fewer[0], rgb), keep(full(&colour), rgb));
            assert_eq!(keep(fewer[1], gb), keep(full(&data), gb));
            assert_eq!(keep(fewer[2], gb), keep(full(&other), gb));
            assert_eq!(fewer.map(|v| v.map(|v| v.w)), [Some(0.0); 3]);
            assert_eq!(fewer[1].map(|v| v.x), Some(0.0));
            let bits = together.map(|t| t.map(|t| t.to_array().map(f32::to_bits)));
            assert_eq!(bits[0], Some(alone(&colour)), "{uv} {dx} {dy}");
            assert_eq!(bits[1], None);
            assert_eq!(bits[2], Some(alone(&data)), "{uv} {dx} {dy}");
            assert_eq!(bits[3], Some(alone(&other)), "{uv} {dx} {dy}");
            assert_eq!(bits[4], Some(alone(&clamped)), "{uv} {dx} {dy}");
        }
        assert_eq!(
            sample_each::<2, 1>(
                [None, None],
                [RGBA; 2],
                &[(Vec2::ZERO, Vec2::ZERO, Vec2::ZERO)]
            ),
            [[None; 2]]
        );
    }

    #[test]
    fn points_sampled_in_lanes_give_what_each_gives_alone() {
        let t = odd(WrapMode::Repeat, WrapMode::MirroredRepeat);
        // The same footprint (another decoding), and another size.
        let bytes = vec![[9, 200, 77, 3]; 15];
        let same = Texture::from_data8(5, 3, bytes, WrapMode::Repeat, WrapMode::MirroredRepeat);
        let (same, other) = (same.unwrap(), ramp());
        let bits = |v: Vec4| v.to_array().map(f32::to_bits);
        // Trilinear as its definition says it, one point at a time.
        let alone = |t: &Texture, point: UvAt| bits(trilinear_by_definition(t, point));
        for k in 0..2000 {
            let s = 0.01 * 1.13f32.powi(k % 50);
            let points: [UvAt; 4] = std::array::from_fn(|lane| {
                let j = (k * 4 + lane as i32) as f32;
                let uv = Vec2::new(j * 0.0131 - 7.0, j * 0.0077 - 2.0);
                (
                    uv,
                    Vec2::new(s * (lane as f32 + 0.5), 0.1 * s),
                    Vec2::new(0.0, s),
                )
            });
            let lanes = t.sample_lanes::<4, RGBA>(&points);
            let each = sample_each([Some(&t), Some(&same), Some(&other)], [RGBA; 3], &points);
            for ((point, lane), each) in points.into_iter().zip(lanes).zip(each) {
                assert_eq!(bits(lane), alone(&t, point), "{point:?}");
                for (tex, got) in [&t, &same, &other].into_iter().zip(each) {
                    assert_eq!(got.map(bits), Some(alone(tex, point)), "{point:?}");
                }
            }
        }
    }

    proptest! {
        #[test]
        fn samples_stay_within_the_texel_range(
            u in -1e6f32..1e6, v in -1e6f32..1e6, dx in -1.0f32..1.0, dy in -1.0f32..1.0,
            wrap in 0usize..3,
        ) {
            let modes = [WrapMode::Repeat, WrapMode::ClampToEdge, WrapMode::MirroredRepeat];
            let t = Texture { wrap_s: modes[wrap], wrap_t: modes[2 - wrap], ..ramp() };
            let s = t.sample(Vec2::new(u, v), Vec2::new(dx, 0.0), Vec2::new(0.0, dy));
            prop_assert!(s.min_element() >= 0.0 && s.max_element() <= 1.0 + 1e-6);
            prop_assert!((s.w - 1.0).abs() < 1e-6);
        }
    }
}
