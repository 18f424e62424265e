//! Texture reads: bilinear in one level, the level of detail from the screen-space footprint,
//! trilinear, and the same reads at several points, or of several textures, at once.

use glam::{Vec2, Vec4};

use super::srgb::{Channels, GB, RGB, RGBA, decode};
use super::storage::Texture;
use super::uv::UvAt;

/// `floor(x)`, bit for bit (`-0.0` stays `-0.0`, NaN and infinities stay), without a call: baseline
/// x86-64 has no rounding instruction, so `f32::floor` is a call into libm, and a bilinear
/// sample takes two.
#[inline]
pub(super) fn floor(x: f32) -> f32 {
    // From 2^23 up every f32 is an integer.
    if x.abs() < 8_388_608.0 {
        let t = (x as i32 as f32).copysign(x);
        if t > x { t - 1.0 } else { t }
    } else {
        x
    }
}

impl Texture {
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
