//! A tile of samples and what pass 1 hands to pass 2 through it: the sample ids, the corners
//! that scan conversion takes, forward Phong's G-buffer and the fixed-point sample rows.

use crate::clip::{SUB, SUB_SHIFT};
use glam::Vec4;

/// Sample id of an uncovered sample.
pub(crate) const EMPTY: u32 = u32::MAX;

/// Sample id of a sample shaded during scan conversion (polygons): its colour is in `zpq.yzw`.
pub(crate) const FORWARD: u32 = u32::MAX - 1;

/// First sample id of a Phong sample whose point pass 1 interpolated into the [`GBuffer`]:
/// ids `GBUFFER..FORWARD` name the frame's material slot `id - GBUFFER` (primitive ids are
/// below it).
pub(crate) const GBUFFER: u32 = 1 << 31;

/// Forward Phong's per-sample points, written by pass 1 where the depth test passes and read
/// by pass 2: position, normal (not yet renormalized) and tint, one vector a sample (`w` is
/// 0), so that pass 1 stores each with one write and pass 2 transposes four neighbours.
#[derive(Debug, Default)]
pub(crate) struct GBuffer {
    pub(crate) p: Vec<Vec4>,
    pub(crate) n: Vec<Vec4>,
    pub(crate) t: Vec<Vec4>,
}

impl GBuffer {
    /// Room for `n` samples; contents are not cleared (only covered samples are read).
    pub(crate) fn reserve(&mut self, n: usize) {
        for v in [&mut self.p, &mut self.n, &mut self.t] {
            if v.len() < n {
                v.resize(n, Vec4::ZERO);
            }
        }
    }
}

/// One tile in samples: columns `x0..x1`, rows `y0..y1`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tile {
    pub(crate) x0: i32,
    pub(crate) y0: i32,
    pub(crate) x1: i32,
    pub(crate) y1: i32,
}

impl Tile {
    #[inline]
    pub(crate) fn width(&self) -> usize {
        (self.x1 - self.x0) as usize
    }
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.width() * (self.y1 - self.y0) as usize
    }
}

/// A triangle corner ready for scan conversion: `a = (z, b1 / w, b2 / w, 1 / w)` in
/// perspective mode, `(z, b1, b2, 1)` in screen mode, `b` its barycentrics in the source triangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SetupVert {
    pub(crate) x: i32,
    pub(crate) y: i32,
    pub(crate) a: Vec4,
}

/// A polygon corner: `a[0] = (z, q, attr0, attr1)`, `a[1..]` further attributes, every
/// attribute multiplied by `q` (`q = 1 / w` in perspective mode, 1 in screen mode).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PolyVert {
    pub(crate) x: i32,
    pub(crate) y: i32,
    pub(crate) a: [Vec4; 3],
}

/// First sample row (or column) whose centre is at or past the fixed-point coordinate `v`:
/// `ceil((v - SUB/2) / SUB)`.
#[inline]
pub(crate) fn first_at(v: i32) -> i32 {
    ((i64::from(v) - SUB / 2 + SUB - 1) >> SUB_SHIFT) as i32
}

/// Last sample row (or column) whose centre is at or before `v`: `floor((v - SUB/2) / SUB)`.
#[inline]
pub(crate) fn last_at(v: i32) -> i32 {
    ((i64::from(v) - SUB / 2) >> SUB_SHIFT) as i32
}
