//! The radiance map convolved with normalised Phong lobes, one level per lobe width.

use std::f32::consts::{PI, TAU};

use glam::Vec3;

use super::RadianceMap;
use super::map::{bilinear, direction_uv, texel_direction};

/// The exponents of the levels: `0` (the uniform hemisphere) and `2^0 .. 2^10`.
pub const LOBE_EXPONENTS: [f32; 12] = [
    0.0, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 256.0, 512.0, 1024.0,
];

/// The lobe is cut where its weight falls below this fraction of its peak (the mass beyond is
/// about `1e-3` of the lobe's, and the kept weights are renormalised).
const CUTOFF: f32 = 1e-3;

/// One prefiltered level: `S_n` on an equirectangular grid.
#[derive(Clone, Debug, PartialEq)]
struct Level {
    width: u32,
    height: u32,
    texels: Vec<Vec3>,
}

/// `S_n(R) = int L(w) (n + 1) / (2 pi) max(R.w, 0)^n dw`: the radiance map seen through the
/// normalised Phong lobe of exponent `n` around the mirror direction `R`, for the exponents of
/// [`LOBE_EXPONENTS`].
///
/// A `cos^n` lobe around `R` depends on the angle to `R` alone, so the convolution is a function
/// of `R` only and is exact to tabulate (Heidrich and Seidel 1999, "Realistic,
/// Hardware-accelerated Shading and Lighting"): each level is the exact sum of the lobe over the
/// texels of a box-filtered copy of the map with at least four texels per lobe width
/// (`1 / sqrt(n)` radians), stored with two per lobe width, and read bilinearly. Exponents
/// between two levels interpolate linearly in `log2 n` (the approximation: its error is measured
/// in `tests/environment.rs`); exponents above 1024 use the 1024 level.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecularChain {
    levels: Vec<Level>,
}

impl SpecularChain {
    /// Prefilters `map` (in the map's frame) for every exponent of [`LOBE_EXPONENTS`], on all
    /// the CPU's cores (`std::thread::scope`).
    #[must_use]
    pub fn prefilter(map: &RadianceMap) -> Self {
        let pyramid = Pyramid::new(map);
        let levels = LOBE_EXPONENTS
            .iter()
            .map(|&n| prefilter_level(&pyramid, n, map.height()))
            .collect();
        Self { levels }
    }

    /// `S_n(r)` for a unit `r` in the map's frame, `n >= 0` (see the type's note on exponents
    /// between levels).
    #[inline]
    #[must_use]
    pub fn lookup(&self, r: Vec3, n: f32) -> Vec3 {
        let (u, v) = direction_uv(r);
        let (k, t) = level_position(n);
        let a = self.levels[k].at(u, v);
        if t == 0.0 {
            return a;
        }
        a + (self.levels[k + 1].at(u, v) - a) * t
    }

    /// `S_n(r)` of level `k` alone (`n = LOBE_EXPONENTS[k]`).
    #[must_use]
    pub fn level(&self, k: usize, r: Vec3) -> Vec3 {
        let (u, v) = direction_uv(r);
        self.levels[k].at(u, v)
    }

    /// Each level's `(width, height)`.
    #[must_use]
    pub fn sizes(&self) -> Vec<(u32, u32)> {
        self.levels.iter().map(|l| (l.width, l.height)).collect()
    }
}

/// The level below `n` and the weight of the one above: `n` in `[0, 1]` between the first two
/// levels linearly, above that linearly in `log2 n`, clamped at 1024.
#[inline]
fn level_position(n: f32) -> (usize, f32) {
    if n.is_nan() || n <= 0.0 {
        return (0, 0.0);
    }
    if n < 1.0 {
        return (0, n);
    }
    let x = n.log2();
    if x >= 10.0 {
        return (LOBE_EXPONENTS.len() - 1, 0.0);
    }
    let k = x.floor();
    (k as usize + 1, x - k)
}

impl Level {
    #[inline]
    fn at(&self, u: f32, v: f32) -> Vec3 {
        bilinear(&self.texels, self.width, self.height, u, v)
    }
}

/// The map and its 2 x 2 box-filtered copies down to 8 rows, each with its texels' directions
/// and solid-angle weights (`sin theta`).
struct Pyramid {
    levels: Vec<Source>,
}

struct Source {
    width: u32,
    height: u32,
    texels: Vec<Vec3>,
    dirs: Vec<Vec3>,
    /// `sin theta` of each row.
    row_weight: Vec<f32>,
}

impl Source {
    fn new(width: u32, height: u32, texels: Vec<Vec3>) -> Self {
        let dirs = (0..height)
            .flat_map(|j| (0..width).map(move |i| texel_direction(i, j, width, height)))
            .collect();
        let row_weight = (0..height)
            .map(|j| (PI * (j as f32 + 0.5) / height as f32).sin())
            .collect();
        Self {
            width,
            height,
            texels,
            dirs,
            row_weight,
        }
    }

    /// The 2 x 2 box average (the last row or column repeated where a side is odd).
    fn half(&self) -> Self {
        let (w, h) = (self.width as usize, self.height as usize);
        let (w2, h2) = (w.div_ceil(2), h.div_ceil(2));
        let at = |i: usize, j: usize| self.texels[j.min(h - 1) * w + i.min(w - 1)];
        let texels = (0..h2)
            .flat_map(|j| (0..w2).map(move |i| (i, j)))
            .map(|(i, j)| {
                (at(2 * i, 2 * j) + at(2 * i + 1, 2 * j) + at(2 * i, 2 * j + 1))
                    + at(2 * i + 1, 2 * j + 1)
            })
            .map(|s| s * 0.25)
            .collect();
        Self::new(w2 as u32, h2 as u32, texels)
    }
}

impl Pyramid {
    fn new(map: &RadianceMap) -> Self {
        let mut levels = vec![Source::new(
            map.width(),
            map.height(),
            map.texels().to_vec(),
        )];
        while let Some(last) = levels.last()
            && last.height > 8
        {
            let next = last.half();
            levels.push(next);
        }
        Self { levels }
    }

    /// The coarsest copy with at least `rows` rows (or the map itself).
    fn with_rows(&self, rows: u32) -> &Source {
        self.levels
            .iter()
            .rev()
            .find(|s| s.height >= rows)
            .unwrap_or(&self.levels[0])
    }
}

/// The level of exponent `n`: `2 pi / sigma` rows (two per lobe width `sigma = 1 / sqrt(n)`,
/// rounded up to a multiple of 8, 32 to the map's height), from the source copy with at least
/// four texels per lobe width and 64 rows;
/// where even the map itself has fewer than four texels per lobe width, its bilinear
/// reconstruction (the lobe is then narrower than the map's detail).
fn prefilter_level(pyramid: &Pyramid, n: f32, map_height: u32) -> Level {
    let sigma = if n < 1.0 { 1.0 } else { 1.0 / n.sqrt() };
    let rows = ((TAU / sigma).ceil() as u32)
        .next_multiple_of(8)
        .clamp(32, map_height.next_multiple_of(8).max(32));
    let source = pyramid.with_rows((2.0 * TAU / sigma).max(64.0) as u32);
    // A lobe narrower than two of the map's own texels: the lobe over the map's bilinear
    // reconstruction is the reconstruction itself, to within a texel.
    let sharp = source.height < 2 * rows && TAU / sigma > 2.0 * source.height as f32;
    let (width, height) = (2 * rows, rows);
    let cos_max = if n < 1.0 { 0.0 } else { CUTOFF.powf(1.0 / n) };
    let mut texels = vec![Vec3::ZERO; (width * height) as usize];
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    let rows_per = (height as usize).div_ceil(threads).max(1);
    std::thread::scope(|scope| {
        for (chunk, out) in texels.chunks_mut(rows_per * width as usize).enumerate() {
            scope.spawn(move || {
                for (k, o) in out.iter_mut().enumerate() {
                    let index = chunk * rows_per * width as usize + k;
                    let (i, j) = (
                        (index % width as usize) as u32,
                        (index / width as usize) as u32,
                    );
                    let r = texel_direction(i, j, width, height);
                    *o = if sharp {
                        let (u, v) = direction_uv(r);
                        bilinear(&source.texels, source.width, source.height, u, v)
                    } else {
                        convolve(source, r, n, cos_max)
                    };
                }
            });
        }
    });
    Level {
        width,
        height,
        texels,
    }
}

/// `sum L(w) max(r.w, 0)^n dw / sum max(r.w, 0)^n dw` over the texels of `source` where
/// `r.w > cos_max`: the normalised lobe, so that a uniform map gives its radiance exactly.
fn convolve(source: &Source, r: Vec3, n: f32, cos_max: f32) -> Vec3 {
    let (w, h) = (source.width as usize, source.height as usize);
    let squarings = n.log2().max(0.0) as u32;
    let theta_r = r.y.clamp(-1.0, 1.0).acos();
    let alpha = cos_max.acos();
    let texel = PI / h as f32;
    let j0 = ((theta_r - alpha) / texel - 1.0).floor().max(0.0) as usize;
    let j1 = (((theta_r + alpha) / texel + 1.0).ceil() as usize).min(h);
    let (u_r, _) = direction_uv(r);
    let (sin_r, cos_r) = theta_r.sin_cos();
    let mut sum = Vec3::ZERO;
    let mut weight_sum = 0.0f32;
    for j in j0..j1 {
        let theta = (j as f32 + 0.5) * texel;
        let (sin_t, cos_t) = theta.sin_cos();
        // The columns whose angle to r can be below alpha: cos(dphi) >= c.
        let denominator = sin_t * sin_r;
        let c = if denominator > 1e-6 {
            (cos_max - cos_t * cos_r) / denominator
        } else {
            -1.0
        };
        if c > 1.0 {
            continue;
        }
        let (start, count) = if c <= -1.0 {
            (0, w)
        } else {
            let half = c.acos() / TAU * w as f32 + 1.5;
            if 2.0 * half >= w as f32 {
                (0, w)
            } else {
                let first = (u_r * w as f32 - 0.5 - half).floor() as i64;
                (
                    first.rem_euclid(w as i64) as usize,
                    (2.0 * half) as usize + 2,
                )
            }
        };
        let row_weight = source.row_weight[j];
        let texels = &source.texels[j * w..(j + 1) * w];
        let dirs = &source.dirs[j * w..(j + 1) * w];
        let mut row_sum = Vec3::ZERO;
        let mut row_w = 0.0f32;
        // The columns start..start + count, wrapped: at most two runs.
        let end = start + count.min(w);
        for range in [start..end.min(w), 0..end.saturating_sub(w)] {
            for (l, d) in texels[range.clone()].iter().zip(&dirs[range]) {
                let x = r.dot(*d);
                if x > cos_max {
                    let mut p = if n == 0.0 { 1.0 } else { x };
                    for _ in 0..squarings {
                        p *= p;
                    }
                    row_sum += *l * p;
                    row_w += p;
                }
            }
        }
        sum += row_sum * row_weight;
        weight_sum += row_w * row_weight;
    }
    if weight_sum > 0.0 {
        sum / weight_sum
    } else {
        Vec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_positions() {
        assert_eq!(level_position(0.0), (0, 0.0));
        assert_eq!(level_position(0.5), (0, 0.5));
        assert_eq!(level_position(1.0), (1, 0.0));
        assert_eq!(level_position(16.0), (5, 0.0));
        assert_eq!(level_position(1024.0), (11, 0.0));
        assert_eq!(level_position(5000.0), (11, 0.0));
        let (k, t) = level_position(20.0);
        assert_eq!(k, 5);
        assert!((t - (20.0f32.log2() - 4.0)).abs() < 1e-6);
        for (k, &n) in LOBE_EXPONENTS.iter().enumerate() {
            assert_eq!(level_position(n), (k, 0.0), "{n}");
        }
    }

    #[test]
    fn uniform_map_gives_its_radiance_at_every_level() {
        let map = RadianceMap::uniform(Vec3::new(0.5, 1.0, 2.0)).unwrap();
        let chain = SpecularChain::prefilter(&map);
        for k in 0..LOBE_EXPONENTS.len() {
            for r in [Vec3::Y, Vec3::NEG_Z, Vec3::new(0.6, -0.48, 0.64)] {
                let s = chain.level(k, r);
                assert!(
                    s.abs_diff_eq(Vec3::new(0.5, 1.0, 2.0), 1e-5),
                    "{k} {r}: {s}"
                );
            }
        }
    }
}
