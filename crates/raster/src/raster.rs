//! Scan conversion inside one tile: exact integer span ends, incremental stepping.
//!
//! Coordinates are in fixed point, [`SUB`] units per sample; sample column `k` of row `j` sits
//! at `(SUB k + SUB/2, SUB j + SUB/2)`. An edge from `top` to `bot` (`top.y < bot.y`) is active
//! on the rows with `top.y <= Y < bot.y` and crosses row `j` at
//! `x(Y) = top.x + (Y - top.y) dx / dy`; a sample belongs to the span `[Q, R)` if
//! `x_Q <= X < x_R`. The column where that starts, `ceil((x(Y) - SUB/2) / SUB)`, is computed
//! exactly in integers, so two primitives sharing an edge agree on it to the last bit: every
//! sample is covered once. That is the top-left rule: samples on a left or a top edge are in,
//! on a right or a bottom edge out.

use glam::{Vec3, Vec4};
use wide::{CmpEq, i16x8, i32x4};

use crate::clip::{INV_SUB, SUB};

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
    pub p: Vec<Vec4>,
    pub n: Vec<Vec4>,
    pub t: Vec<Vec4>,
}

impl GBuffer {
    /// Room for `n` samples; contents are not cleared (only covered samples are read).
    fn reserve(&mut self, n: usize) {
        for v in [&mut self.p, &mut self.n, &mut self.t] {
            if v.len() < n {
                v.resize(n, Vec4::ZERO);
            }
        }
    }
}

/// Restart the incremental stepping from the plane equation every this many samples
/// (aligned to absolute columns), so the values are the same whatever the tile size.
const BLOCK: i32 = 8;

/// One tile in samples: columns `x0..x1`, rows `y0..y1`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tile {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl Tile {
    #[inline]
    pub fn width(&self) -> usize {
        (self.x1 - self.x0) as usize
    }
    #[inline]
    pub fn len(&self) -> usize {
        self.width() * (self.y1 - self.y0) as usize
    }
}

/// A triangle corner ready for scan conversion: `a = (z, b1 / w, b2 / w, 1 / w)` in
/// perspective mode, `(z, b1, b2, 1)` in screen mode, `b` its barycentrics in the source triangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SetupVert {
    pub x: i32,
    pub y: i32,
    pub a: Vec4,
}

/// A polygon corner: `a[0] = (z, q, attr0, attr1)`, `a[1..]` further attributes, every
/// attribute multiplied by `q` (`q = 1 / w` in perspective mode, 1 in screen mode).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PolyVert {
    pub x: i32,
    pub y: i32,
    pub a: [Vec4; 3],
}

#[derive(Clone, Copy, Debug)]
struct PEdge {
    top: u32,
    bot: u32,
    j0: i32,
    j1: i32,
    e: Edge,
}

#[derive(Clone, Copy, Debug)]
struct Crossing {
    c: i32,
    x: f32,
    a: [Vec4; 3],
}

/// The per-thread buffers of one tile: per sample `(z, b1/w, b2/w, 1/w)` and the primitive id.
#[derive(Debug, Default)]
pub(crate) struct TileScratch {
    pub zpq: Vec<Vec4>,
    pub ids: Vec<u32>,
    /// Pass 2: the colour of each sample.
    pub color: Vec<Vec3>,
    /// Pass 2: the tile's Phong points, in batches.
    pub gathered: Vec<crate::render::Gathered>,
    /// The texture coordinates of the textured batches of `gathered` (by batch index; apart,
    /// so that untextured frames do not carry them through the cache).
    pub gathered_uvd: Vec<[crate::texture::UvAt; illum_lighting::LANES]>,
    /// Pass 2: the colours of the batches of `gathered`, shaded in one call.
    pub batch_colors: Vec<[illum_lighting::Lanes; 3]>,
    /// The blend pass: the alpha of each sample (1 opaque, 0 empty, between: blended only).
    pub alpha: Vec<f32>,
    /// Forward Phong: the interpolated points of the samples with [`GBUFFER`] ids.
    pub gbuf: GBuffer,
    edges: Vec<PEdge>,
    active: Vec<u32>,
    xings: Vec<Crossing>,
}

impl TileScratch {
    /// Empties the first `n` samples: depth +inf, id [`EMPTY`] (or 0 hits when counting).
    pub fn clear(&mut self, n: usize, count: bool) {
        self.zpq.clear();
        self.zpq.resize(n, Vec4::new(f32::INFINITY, 0.0, 0.0, 0.0));
        self.ids.clear();
        self.ids.resize(n, if count { 0 } else { EMPTY });
        self.gbuf.reserve(n);
    }
}

/// First sample row (or column) whose centre is at or past the fixed-point coordinate `v`:
/// `ceil((v - SUB/2) / SUB)`.
#[inline]
pub(crate) fn first_at(v: i32) -> i32 {
    ((i64::from(v) - SUB / 2 + SUB - 1) >> 8) as i32
}

/// Last sample row (or column) whose centre is at or before `v`: `floor((v - SUB/2) / SUB)`.
#[inline]
pub(crate) fn last_at(v: i32) -> i32 {
    ((i64::from(v) - SUB / 2) >> 8) as i32
}

/// `ceil(n / d)` for `d > 0`; on magnitudes, so small operands take the 32-bit divider.
#[inline]
fn ceil_div(n: i64, d: i64) -> i64 {
    if n >= 0 {
        (n as u64).div_ceil(d as u64) as i64
    } else {
        -(((-n) as u64 / d as u64) as i64)
    }
}

/// An edge's span-end column per row, `ceil((x(Y) - SUB/2) / SUB)`, in exact integers:
/// with `top.x = SUB base + r`, it is `base + ceil(((r - SUB/2) dy + (Y - top.y) dx) / (SUB dy))`.
#[derive(Clone, Copy, Debug)]
struct Edge {
    base: i64,
    n0: i64,
    dx: i64,
    d: i64,
}

impl Edge {
    #[inline]
    fn new(tx: i32, ty: i32, bx: i32, by: i32) -> Self {
        let dy = i64::from(by) - i64::from(ty);
        let dx = i64::from(bx) - i64::from(tx);
        let base = i64::from(tx >> 8);
        let r = i64::from(tx & 255);
        // n at Y = SUB/2 (row 0); n(j) = n0 + SUB j dx.
        Self {
            base,
            n0: (r - SUB / 2) * dy + (SUB / 2 - i64::from(ty)) * dx,
            dx,
            d: SUB * dy,
        }
    }

    #[inline]
    fn col(&self, j: i32) -> i32 {
        (self.base + ceil_div(self.n0 + SUB * i64::from(j) * self.dx, self.d)) as i32
    }

    /// The columns from row `j` on, one row at a time without a division (`dy > 0`).
    #[inline]
    fn rows_from(&self, j: i32) -> EdgeRows {
        let n = self.n0 + SUB * i64::from(j) * self.dx;
        let c = ceil_div(n, self.d);
        let step = SUB * self.dx;
        EdgeRows {
            col: self.base + c,
            rem: c * self.d - n,
            q: step.div_euclid(self.d),
            r: step.rem_euclid(self.d),
            d: self.d,
        }
    }
}

/// [`Edge::col`] row after row: with `col = base + ceil(n / d)` and `rem = ceil(n / d) d - n`
/// (in `[0, d)`), the next row's `n + SUB dx = (c + q) d + (r - rem)` for `SUB dx = q d + r`,
/// `0 <= r < d`, so its column is `c + q`, one more where `r > rem`, exactly.
#[derive(Clone, Copy, Debug)]
struct EdgeRows {
    col: i64,
    rem: i64,
    q: i64,
    r: i64,
    d: i64,
}

impl EdgeRows {
    /// This row's column; then steps to the next row.
    #[inline]
    fn next_col(&mut self) -> i32 {
        let col = self.col as i32;
        let carry = i64::from(self.r > self.rem);
        self.col += self.q + carry;
        self.rem += carry * self.d - self.r;
        col
    }
}

/// Triangles whose bounding box is at most this many fixed-point units a side (16 samples)
/// take the edge-function path: no division per row, and every value fits in `i32`.
const SMALL: i64 = 16 * SUB;

/// An edge's function at the sample centres, `F(k, j) = f0 + (k - k0) fx + (j - j0) fy`,
/// `F >= 0` on the inner side.
///
/// With the edge from `top` to `bot` (`top.y <= bot.y`),
/// `E(X, Y) = (X - top.x) dy - (Y - top.y) dx` is `>= 0` exactly where `X >= x(Y)`, the
/// edge's crossing of row `Y` (`dy > 0`), in exact integers. A left edge keeps `X >= x(Y)`
/// (`F = E`), a right edge `X < x(Y)` (`F = -E - 1`): the same span `[Q, R)` and so the same
/// samples as the scanline path. A horizontal edge bounds rows only, which the row range
/// `[first_at(a.y), first_at(c.y))` already does (`F = 0`). Inside a convex triangle the
/// third edge never excludes a sample of the span, so the three tests together are the span.
#[derive(Clone, Copy, Debug, Default)]
struct EdgeFn {
    f0: i32,
    fx: i32,
    fy: i32,
}

impl EdgeFn {
    /// One edge's function, the scalar definition that [`EdgeFns::new`] computes three at a
    /// time.
    #[cfg(test)]
    fn new(top: SetupVert, bot: SetupVert, left: bool, x0: i64, y0: i64) -> Self {
        let dy = i64::from(bot.y) - i64::from(top.y);
        if dy == 0 {
            return Self::default();
        }
        let dx = i64::from(bot.x) - i64::from(top.x);
        let e = (x0 - i64::from(top.x)) * dy - (y0 - i64::from(top.y)) * dx;
        let (f0, fx, fy) = if left {
            (e, SUB * dy, -SUB * dx)
        } else {
            (-e - 1, -SUB * dy, SUB * dx)
        };
        Self {
            f0: f0 as i32,
            fx: fx as i32,
            fy: fy as i32,
        }
    }
}

/// `log2` of [`SUB`].
const SUB_SHIFT: i32 = SUB.trailing_zeros() as i32;

/// The three [`EdgeFn`]s of a triangle sorted by `y` (`a.y <= b.y <= c.y`), one a lane: the
/// long edge `a -> c`, then `a -> b` and `b -> c`; lane 3 is 0 and excludes nothing.
///
/// Computed together, without a branch: in a box of at most [`SMALL`] units a side every
/// operand of `E = (X - top.x) dy - (Y - top.y) dx` fits 16 bits, so SSE2's 16-bit
/// multiply-add gives the three `E` at once, exactly. A right edge's `F = -E - 1 = !E` and
/// its negated steps are `(v ^ s) - s` with `s = -1`; a horizontal edge's lanes are masked to 0.
#[derive(Clone, Copy, Debug)]
struct EdgeFns {
    f0: i32x4,
    fx: i32x4,
    fy: i32x4,
}

impl EdgeFns {
    /// The edges of `a, b, c` from the sample centre `(x0, y0)`, which lies in the triangle's
    /// bounding box of at most [`SMALL`] units a side; the long edge is a left edge where
    /// `mid_right` (the middle corner is right of it).
    #[inline]
    fn new(a: SetupVert, b: SetupVert, c: SetupVert, mid_right: bool, x0: i32, y0: i32) -> Self {
        let top_x = i32x4::new([a.x, a.x, b.x, 0]);
        let top_y = i32x4::new([a.y, a.y, b.y, 0]);
        let dy = i32x4::new([c.y, b.y, c.y, 0]) - top_y;
        let neg_dx = top_x - i32x4::new([c.x, b.x, c.x, 0]);
        let low = i32x4::splat(0xffff);
        let pair = |lo: i32x4, hi: i32x4| -> i16x8 { bytemuck::cast((lo & low) | (hi << 16)) };
        let e = pair(i32x4::splat(x0) - top_x, i32x4::splat(y0) - top_y).dot(pair(dy, neg_dx));
        let m = -i32::from(!mid_right);
        let s = i32x4::new([m, !m, !m, 0]);
        let live = !dy.cmp_eq(i32x4::ZERO);
        Self {
            f0: (e ^ s) & live,
            fx: (((dy << SUB_SHIFT) ^ s) - s) & live,
            fy: (((neg_dx << SUB_SHIFT) ^ s) - s) & live,
        }
    }

    /// The three edges apart, for the per-sample loop of the boxes [`coverage_mask`] does not take.
    #[inline]
    fn split(&self) -> [EdgeFn; 3] {
        let (f0, fx, fy) = (self.f0.to_array(), self.fx.to_array(), self.fy.to_array());
        std::array::from_fn(|i| EdgeFn {
            f0: f0[i],
            fx: fx[i],
            fy: fy[i],
        })
    }
}

/// One covered sample `i` of the edge-function paths: counted, or its attributes `at()` kept
/// as `write` makes them where they are nearer than what the sample holds.
#[allow(clippy::inline_always)]
#[inline(always)]
fn depth_test(
    s: &mut TileScratch,
    i: usize,
    count: bool,
    id: u32,
    write: &mut impl FnMut(usize, Vec4) -> Option<Vec4>,
    at: impl FnOnce() -> Vec4,
) {
    if count {
        s.ids[i] += 1;
        return;
    }
    let val = at();
    if val.x < s.zpq[i].x
        && let Some(val) = write(i, val)
    {
        s.zpq[i] = val;
        s.ids[i] = id;
    }
}

/// Columns of one lane group of [`coverage_mask`].
const QUAD: i32 = 4;

/// The samples of a `width x height` box (both at most `4 G`) inside all three edge
/// functions, as bits `4 G r + c` (row `r`, column `c` from the box's first sample): a sample
/// is in where `F0 | F1 | F2 >= 0`, that is where no `F` is negative.
#[allow(clippy::inline_always)]
#[inline(always)]
fn coverage_mask<const G: usize>(edges: &EdgeFns, width: i32, height: i32) -> u64 {
    let stride = QUAD * G as i32;
    let columns = (1u64 << width) - 1;
    // Columns 0 to 3 of the three edges (a lane each), transposed so that each edge's four
    // columns share a register; a lane's sign bit says its sample is outside the edge.
    let EdgeFns { f0, fx, fy } = *edges;
    let c1 = f0 + fx;
    let c2 = c1 + fx;
    let [t0, t1, t2, _] = i32x4::transpose([f0, c1, c2, c2 + fx]);
    let (steps, rows) = (fx.to_array(), fy.to_array());
    let lanes = |t: i32x4, e: usize| {
        std::array::from_fn::<_, G, _>(|g| t + i32x4::splat(QUAD * g as i32 * steps[e]))
    };
    let (mut f0, mut f1, mut f2) = (lanes(t0, 0), lanes(t1, 1), lanes(t2, 2));
    let (fy0, fy1, fy2) = (
        i32x4::splat(rows[0]),
        i32x4::splat(rows[1]),
        i32x4::splat(rows[2]),
    );
    let mut mask = 0;
    for r in 0..height {
        let mut outside = 0;
        for g in 0..G {
            outside |= u64::from((f0[g] | f1[g] | f2[g]).move_mask() as u32) << (QUAD * g as i32);
            f0[g] += fy0;
            f1[g] += fy1;
            f2[g] += fy2;
        }
        mask |= (!outside & columns) << (stride * r);
    }
    mask
}

/// Scan-converts one triangle into the tile: the lecture's scanline algorithm with the
/// attributes as plane equations, `A(x, y) = A_a + dA/dx (x - x_a) + dA/dy (y - y_a)`,
/// evaluated at the first sample of each span (and every [`BLOCK`] columns) and then stepped
/// with one add per sample. Keeps per sample the nearest `(z, ...)` and `id` (depth test
/// less-than), or counts hits when `count`. Returns the number of samples covered.
pub(crate) fn raster_triangle(
    s: &mut TileScratch,
    tile: &Tile,
    v: &[SetupVert; 3],
    id: u32,
    count: bool,
) -> usize {
    raster_triangle_with(s, tile, v, id, count, |_, a| Some(a))
}

/// As [`raster_triangle`], a sample that passes the depth test storing `write(i, a)` for its
/// index `i` in the tile and its attributes `a`, or nothing for `None`: the alpha test of
/// masked materials keeps `a` or nothing, forward Gouraud stores `(z, colour)`, the blend
/// pass composites there and stores nothing.
#[inline]
pub(crate) fn raster_triangle_with(
    s: &mut TileScratch,
    tile: &Tile,
    v: &[SetupVert; 3],
    id: u32,
    count: bool,
    write: impl FnMut(usize, Vec4) -> Option<Vec4>,
) -> usize {
    raster_triangle_lazy(s, tile, *v, id, count, move || write)
}

/// A triangle sorted by `y` (`a.y <= b.y <= c.y`) and placed in a tile: its rows `[j0, j1)`
/// there, the row `jb` of its middle corner, its orientation and, for a small triangle, its
/// columns `[k0, k1)` and, in a box of at most 8 samples a side, the mask of its samples.
#[derive(Clone, Copy, Debug)]
struct Placed {
    a: SetupVert,
    b: SetupVert,
    c: SetupVert,
    j0: i32,
    j1: i32,
    jb: i32,
    orient: i64,
    mid_right: bool,
    small: bool,
    k0: i32,
    k1: i32,
    quad: Option<(u64, u32)>,
}

/// Sorts and places a triangle; `None` where it covers no sample of the tile. Inlined into
/// its callers' loops, whose registers it then shares (called, it spilled them).
#[allow(clippy::inline_always)]
#[inline(always)]
fn place(tile: &Tile, v: [SetupVert; 3]) -> Option<Placed> {
    let [mut a, mut b, mut c] = v;
    if b.y < a.y {
        std::mem::swap(&mut a, &mut b);
    }
    if c.y < a.y {
        std::mem::swap(&mut a, &mut c);
    }
    if c.y < b.y {
        std::mem::swap(&mut b, &mut c);
    }
    let jb = first_at(b.y);
    let j0 = first_at(a.y).max(tile.y0);
    let j1 = first_at(c.y).min(tile.y1);
    if j0 >= j1 {
        return None;
    }
    let orient = (i64::from(b.x) - i64::from(a.x)) * (i64::from(c.y) - i64::from(a.y))
        - (i64::from(b.y) - i64::from(a.y)) * (i64::from(c.x) - i64::from(a.x));
    if orient == 0 {
        return None;
    }
    let mid_right = orient > 0;
    let minx = a.x.min(b.x).min(c.x);
    let maxx = a.x.max(b.x).max(c.x);
    let small =
        i64::from(maxx) - i64::from(minx) <= SMALL && i64::from(c.y) - i64::from(a.y) <= SMALL;
    let mut placed = Placed {
        a,
        b,
        c,
        j0,
        j1,
        jb,
        orient,
        mid_right,
        small,
        k0: 0,
        k1: 0,
        quad: None,
    };
    // The small path's samples, `[k0, k1)` of rows `[j0, j1)`, inside the edge functions
    // `F >= 0`, oriented so that left edges include their samples and right edges exclude
    // them (see `EdgeFn`); horizontal edges are left to the rows.
    if small {
        let k0 = first_at(minx).max(tile.x0);
        let k1 = (last_at(maxx) + 1).min(tile.x1);
        if k0 >= k1 {
            return None;
        }
        (placed.k0, placed.k1) = (k0, k1);
        let edges = placed.edges();
        // Nearly every triangle of a fine mesh: its samples as one mask (and the bit shift of
        // its rows), before the plane equations, which a triangle between the sample centres
        // does not need.
        let (bw, bh) = (k1 - k0, j1 - j0);
        placed.quad = if bw <= QUAD && bh <= QUAD {
            Some((coverage_mask::<1>(&edges, bw, bh), QUAD.trailing_zeros()))
        } else if bw <= 2 * QUAD && bh <= 2 * QUAD {
            Some((
                coverage_mask::<2>(&edges, bw, bh),
                (2 * QUAD).trailing_zeros(),
            ))
        } else {
            None
        };
        if placed.quad.is_some_and(|(mask, _)| mask == 0) {
            return None;
        }
    }
    Some(placed)
}

impl Placed {
    /// The edge functions of a small triangle from its first sample `(k0, j0)`.
    #[inline]
    fn edges(&self) -> EdgeFns {
        let half = (SUB / 2) as i32;
        let (x0, y0) = ((self.k0 << SUB_SHIFT) + half, (self.j0 << SUB_SHIFT) + half);
        EdgeFns::new(self.a, self.b, self.c, self.mid_right, x0, y0)
    }

    /// The attributes' plane equations, in sample units:
    /// `dA/dx = (dA1 e2y - dA2 e1y) / area`, `dA/dy = (dA2 e1x - dA1 e2x) / area`.
    #[inline]
    fn plane(&self) -> Plane {
        let Self {
            a, b, c, orient, ..
        } = *self;
        let e1x = (b.x - a.x) as f32 * INV_SUB;
        let e1y = (b.y - a.y) as f32 * INV_SUB;
        let e2x = (c.x - a.x) as f32 * INV_SUB;
        let e2y = (c.y - a.y) as f32 * INV_SUB;
        let inv_area = (65536.0 / orient as f64) as f32;
        let d1 = b.a - a.a;
        let d2 = c.a - a.a;
        let dadx = (d1 * e2y - d2 * e1y) * inv_area;
        let dady = (d2 * e1x - d1 * e2x) * inv_area;
        // Reference column: depends on the triangle only, so the values do not depend on the
        // tile.
        let kref = a.x >> 8;
        Plane {
            origin: a.a + dadx * ((kref as f32 + 0.5) - a.x as f32 * INV_SUB),
            dadx,
            dady,
            kref,
            ay: a.y as f32 * INV_SUB,
        }
    }
}

/// A triangle's attributes `A(k, j) = origin + dady ((j + 1/2) - ay) + dadx (k - kref)` at
/// sample `(k, j)`: the lecture's plane equation, evaluated the same way on every path.
#[derive(Clone, Copy, Debug)]
struct Plane {
    origin: Vec4,
    dadx: Vec4,
    dady: Vec4,
    kref: i32,
    ay: f32,
}

impl Plane {
    /// The attributes at the start of row `j`, column `kref`.
    #[inline]
    fn row(&self, j: i32) -> Vec4 {
        self.origin + self.dady * ((j as f32 + 0.5) - self.ay)
    }

    /// The attributes at column `k` of a row that starts with `row`.
    #[inline]
    fn at(&self, row: Vec4, k: i32) -> Vec4 {
        row + self.dadx * (k - self.kref) as f32
    }
}

/// A small triangle ready for its depth tests: the mask of its samples in a box of at most 8
/// samples a side from `(k0, j0)` (bit `r << shift | c` is row `r`, column `c`), and its plane
/// equations.
#[derive(Clone, Copy, Debug)]
struct Quad {
    mask: u64,
    shift: u32,
    j0: i32,
    k0: i32,
    plane: Plane,
}

impl Quad {
    /// Depth-tests the covered samples in row order (a branch per candidate sample was
    /// mispredicted often), as [`raster_triangle_with`] does; returns their number.
    #[inline]
    fn raster(
        &self,
        s: &mut TileScratch,
        tile: &Tile,
        id: u32,
        count: bool,
        write: &mut impl FnMut(usize, Vec4) -> Option<Vec4>,
    ) -> usize {
        let Self {
            mut mask,
            shift,
            j0,
            k0,
            plane,
        } = *self;
        let w = tile.width();
        let covered = mask.count_ones() as usize;
        while mask != 0 {
            let bit = mask.trailing_zeros() as i32;
            mask &= mask - 1;
            let (j, k) = (j0 + (bit >> shift), k0 + (bit & ((1 << shift) - 1)));
            let i = (j - tile.y0) as usize * w + (k - tile.x0) as usize;
            depth_test(s, i, count, id, write, || plane.at(plane.row(j), k));
        }
        covered
    }
}

/// As [`raster_triangle_with`], with the `write` of the samples made by `writer()` only once
/// the triangle may cover one of them: a triangle of a fine mesh that falls between the
/// sample centres (about one in six at 1080p) then loads nothing for forward shading. The
/// corners come by value, so that a caller's corners need not live in memory.
#[inline]
pub(crate) fn raster_triangle_lazy<W: FnMut(usize, Vec4) -> Option<Vec4>>(
    s: &mut TileScratch,
    tile: &Tile,
    v: [SetupVert; 3],
    id: u32,
    count: bool,
    writer: impl FnOnce() -> W,
) -> usize {
    let Some(p) = place(tile, v) else {
        return 0;
    };
    let mut write = writer();
    let plane = p.plane();
    if let Some((mask, shift)) = p.quad {
        let (j0, k0) = (p.j0, p.k0);
        return Quad {
            mask,
            shift,
            j0,
            k0,
            plane,
        }
        .raster(s, tile, id, count, &mut write);
    }
    let Placed {
        a,
        b,
        c,
        j0,
        j1,
        jb,
        mid_right,
        k0,
        k1,
        ..
    } = p;
    let w = tile.width();
    if p.small {
        // Boxes over 8 samples a side: rare in fine meshes, so their edges are found again.
        let edges = p.edges().split();
        let mut covered = 0;
        for j in j0..j1 {
            let r = j - j0;
            let f = crate::map3(edges, |e| e.f0 + r * e.fy);
            let row = (j - tile.y0) as usize * w;
            let row_origin = plane.row(j);
            for k in k0..k1 {
                let c = k - k0;
                let inside =
                    (f[0] + c * edges[0].fx) | (f[1] + c * edges[1].fx) | (f[2] + c * edges[2].fx);
                if inside < 0 {
                    continue;
                }
                let i = row + (k - tile.x0) as usize;
                covered += 1;
                depth_test(s, i, count, id, &mut write, || plane.at(row_origin, k));
            }
        }
        return covered;
    }

    // The span ends stepped row by row (`EdgeRows`): a division per edge and row cost a tenth
    // of the low-poly frame's pass 1. The short side is the upper edge above row `jb`, the
    // lower one from it on; each is stepped only over the rows it bounds, where its `dy > 0`.
    let mut long = Edge::new(a.x, a.y, c.x, c.y).rows_from(j0);
    let lower = Edge::new(b.x, b.y, c.x, c.y);
    let mut short = if j0 < jb {
        Edge::new(a.x, a.y, b.x, b.y).rows_from(j0)
    } else {
        lower.rows_from(j0)
    };
    let mut covered = 0;
    for j in j0..j1 {
        if j == jb && j > j0 {
            short = lower.rows_from(j);
        }
        let cl = long.next_col();
        let cs = short.next_col();
        let (ql, qr) = if mid_right { (cl, cs) } else { (cs, cl) };
        let k0 = ql.max(tile.x0);
        let k1 = qr.min(tile.x1);
        if k0 >= k1 {
            continue;
        }
        let row = (j - tile.y0) as usize * w;
        let lo = row + (k0 - tile.x0) as usize;
        let hi = row + (k1 - tile.x0) as usize;
        covered += hi - lo;
        if count {
            for n in &mut s.ids[lo..hi] {
                *n += 1;
            }
            continue;
        }
        let row_origin = plane.row(j);
        // Block by block: the plane equation at each block's first sample, then one add a
        // sample.
        let mut k = k0;
        while k < k1 {
            let end = ((k | (BLOCK - 1)) + 1).min(k1);
            let mut val = plane.at(row_origin, k);
            let (b0, b1) = (row + (k - tile.x0) as usize, row + (end - tile.x0) as usize);
            for (i, (z, slot)) in (b0..).zip(s.zpq[b0..b1].iter_mut().zip(&mut s.ids[b0..b1])) {
                if val.x < z.x
                    && let Some(v) = write(i, val)
                {
                    *z = v;
                    *slot = id;
                }
                val += plane.dadx;
            }
            k = end;
        }
    }
    covered
}

/// Scan-converts one polygon (convex or concave, even-odd rule) into the tile with an active
/// edge table, shading as it goes.
///
/// On each sample row the active edges give the crossings, each with its attributes
/// interpolated along its edge, `I_Q = I_top + u (I_bot - I_top)` with
/// `u = (Y - y_top) / (y_bot - y_top)` (the lecture's `I_Q = u I_A + (1 - u) I_B`); sorted
/// crossings pair into spans `[Q, R)` across which `I_P = I_Q + t (I_R - I_Q)`,
/// `t = (x_P - x_Q) / (x_R - x_Q)`, is stepped with one add per attribute per sample.
/// `colour` turns the interpolated attributes into the sample's colour (called only where
/// the depth test passes). Returns the number of samples shaded (or covered when `count`).
pub(crate) fn raster_polygon<F: FnMut(&[Vec4; 3]) -> Vec3>(
    s: &mut TileScratch,
    tile: &Tile,
    verts: &[PolyVert],
    count: bool,
    mut colour: F,
) -> usize {
    let TileScratch {
        zpq,
        ids,
        edges,
        active,
        xings,
        ..
    } = s;
    edges.clear();
    let n = verts.len();
    for i in 0..n {
        let (p, q) = (verts[i], verts[(i + 1) % n]);
        if p.y == q.y {
            continue;
        }
        let (top, bot) = if p.y < q.y {
            (i, (i + 1) % n)
        } else {
            ((i + 1) % n, i)
        };
        let (t, b) = (verts[top], verts[bot]);
        let j0 = first_at(t.y).max(tile.y0);
        let j1 = first_at(b.y).min(tile.y1);
        if j0 < j1 {
            edges.push(PEdge {
                top: top as u32,
                bot: bot as u32,
                j0,
                j1,
                e: Edge::new(t.x, t.y, b.x, b.y),
            });
        }
    }
    if edges.is_empty() {
        return 0;
    }
    edges.sort_unstable_by_key(|e| e.j0);
    let jmin = edges[0].j0;
    let jmax = edges.iter().map(|e| e.j1).max().unwrap_or(jmin);
    let w = tile.width();
    let mut next = 0;
    let mut done = 0;
    active.clear();
    for j in jmin..jmax {
        while next < edges.len() && edges[next].j0 <= j {
            active.push(next as u32);
            next += 1;
        }
        active.retain(|&e| edges[e as usize].j1 > j);
        xings.clear();
        let y = SUB * i64::from(j) + SUB / 2;
        for &e in active.iter() {
            let ed = edges[e as usize];
            let (t, b) = (verts[ed.top as usize], verts[ed.bot as usize]);
            let u = ((y - i64::from(t.y)) as f64 / (i64::from(b.y) - i64::from(t.y)) as f64) as f32;
            let x = (t.x as f32 + u * (b.x - t.x) as f32) * INV_SUB;
            xings.push(Crossing {
                c: ed.e.col(j),
                x,
                a: crate::clip::Lerp::lerp(&t.a, &b.a, u),
            });
        }
        xings.sort_unstable_by(|p, q| p.c.cmp(&q.c).then(p.x.total_cmp(&q.x)));
        let row = (j - tile.y0) as usize * w;
        for pair in xings.chunks_exact(2) {
            let (q, r) = (&pair[0], &pair[1]);
            let k0 = q.c.max(tile.x0);
            let k1 = r.c.min(tile.x1);
            if k0 >= k1 {
                continue;
            }
            let lo = row + (k0 - tile.x0) as usize;
            let hi = row + (k1 - tile.x0) as usize;
            if count {
                for c in &mut ids[lo..hi] {
                    *c += 1;
                }
                done += hi - lo;
                continue;
            }
            let span = r.x - q.x;
            let inv = if span > 0.0 { 1.0 / span } else { 0.0 };
            let d = [
                (r.a[0] - q.a[0]) * inv,
                (r.a[1] - q.a[1]) * inv,
                (r.a[2] - q.a[2]) * inv,
            ];
            let at = |k: i32| {
                let t = (k as f32 + 0.5) - q.x;
                [q.a[0] + d[0] * t, q.a[1] + d[1] * t, q.a[2] + d[2] * t]
            };
            let mut val = at(k0);
            for (k, (z, slot)) in (k0..).zip(zpq[lo..hi].iter_mut().zip(&mut ids[lo..hi])) {
                if k & (BLOCK - 1) == 0 {
                    val = at(k);
                }
                if val[0].x < z.x {
                    let c = colour(&val);
                    *z = Vec4::new(val[0].x, c.x, c.y, c.z);
                    *slot = FORWARD;
                    done += 1;
                }
                val[0] += d[0];
                val[1] += d[1];
                val[2] += d[2];
            }
        }
    }
    done
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_and_last_sample() {
        // Sample 0 centre at 128, sample 1 at 384.
        assert_eq!(first_at(128), 0);
        assert_eq!(first_at(129), 1);
        assert_eq!(first_at(-200), -1);
        assert_eq!(last_at(383), 0);
        assert_eq!(last_at(384), 1);
        assert_eq!(last_at(127), -1);
    }

    #[test]
    fn edge_column_is_exact() {
        // Vertical edge at x = 2.5 samples (640): samples with centre >= 640 start at column 2.
        let e = Edge::new(640, 0, 640, 2560);
        assert_eq!(e.col(0), 2);
        // Edge at x = 2.6 samples: column 3.
        let e = Edge::new(666, 0, 666, 2560);
        assert_eq!(e.col(5), 3);
        // Slanted edge from (0, 0) to (2560, 2560): at row j (Y = 256 j + 128) x = Y, so the
        // first column with 256 k + 128 >= 256 j + 128 is k = j.
        let e = Edge::new(0, 0, 2560, 2560);
        for j in 0..10 {
            assert_eq!(e.col(j), j);
        }
        // Negative coordinates.
        let e = Edge::new(-1000, -1000, -1000, 1000);
        assert_eq!(e.col(0), first_at(-1000));
    }

    /// Deterministic `i32`s in `-range..=range`: a linear congruential generator's bits from
    /// `shift` up.
    fn lcg(mut seed: u32, shift: u32) -> impl FnMut(i32) -> i32 {
        move |range| {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> shift) as i32 % (2 * range + 1) - range
        }
    }

    /// Stepped row by row, an edge gives the columns of its division at every row, for
    /// slopes and sub-sample offsets of both signs.
    #[test]
    fn edge_rows_are_the_columns() {
        let mut next = lcg(0x9e37_79b9, 4);
        for _ in 0..2000 {
            let (tx, ty) = (next(1 << 20), next(1 << 20));
            let (bx, dy) = (tx + next(1 << 16), 1 + next(1 << 14).abs());
            let e = Edge::new(tx, ty, bx, ty + dy);
            let j0 = first_at(ty);
            let mut rows = e.rows_from(j0);
            for j in j0..first_at(ty + dy) {
                assert_eq!(rows.next_col(), e.col(j), "{tx} {ty} {bx} {dy} row {j}");
            }
        }
    }

    #[test]
    fn coverage_mask_is_the_edge_functions_sample_by_sample() {
        // Edge functions of the magnitudes a triangle of at most 16 x 16 samples has.
        let mut next = lcg(0x2545_f491, 8);
        let mut covered = 0;
        for _ in 0..2000 {
            let edges = [(); 3].map(|()| EdgeFn {
                f0: next(1 << 22),
                fx: next(1 << 20),
                fy: next(1 << 20),
            });
            let lanes =
                |f: fn(&EdgeFn) -> i32| i32x4::new([f(&edges[0]), f(&edges[1]), f(&edges[2]), 0]);
            let simd = EdgeFns {
                f0: lanes(|e| e.f0),
                fx: lanes(|e| e.fx),
                fy: lanes(|e| e.fy),
            };
            let (width, height) = (1 + next(3).abs(), 1 + next(3).abs());
            let (width8, height8) = (1 + next(7).abs(), 1 + next(7).abs());
            for (mask, side, width, height) in [
                (
                    coverage_mask::<1>(&simd, width, height),
                    QUAD,
                    width,
                    height,
                ),
                (
                    coverage_mask::<2>(&simd, width8, height8),
                    2 * QUAD,
                    width8,
                    height8,
                ),
            ] {
                for r in 0..side {
                    for c in 0..side {
                        let f = edges.map(|e| e.f0 + c * e.fx + r * e.fy);
                        let inside = c < width && r < height && f.iter().all(|&f| f >= 0);
                        let bit = mask >> (side * r + c) & 1 == 1;
                        assert_eq!(bit, inside, "{edges:?} {side} {c} {r}");
                        covered += usize::from(inside);
                    }
                }
            }
        }
        assert!(
            covered > 1000,
            "{covered} samples in: too few to test the mask"
        );
    }

    /// The three edges found at once, in SIMD lanes, are the scalar definition's, bit for bit,
    /// for triangles of every shape in a box of up to [`SMALL`] units a side (horizontal edges,
    /// both orientations, corners anywhere on the sub-sample grid) and any sample in the box.
    #[test]
    fn edge_functions_in_lanes_are_the_scalar_ones() {
        let mut next = lcg(0x9e37_79b9, 4);
        let corner = |x: i32, y: i32| SetupVert {
            x,
            y,
            a: Vec4::ZERO,
        };
        let (mut horizontal, mut right) = (0, 0);
        for n in 0..20_000 {
            let side = if n % 2 == 0 { SMALL as i32 } else { 700 };
            let (ox, oy) = (next(1 << 20), next(1 << 20));
            let mut v = [(); 3].map(|()| {
                let y = if n % 5 == 0 { 0 } else { next(side / 2) };
                corner(ox + next(side / 2), oy + y)
            });
            v.sort_by_key(|p| p.y);
            let [a, b, c] = v;
            let orient = (i64::from(b.x) - i64::from(a.x)) * i64::from(c.y - a.y)
                - i64::from(b.y - a.y) * (i64::from(c.x) - i64::from(a.x));
            let mid_right = orient > 0;
            let (lo_x, hi_x) = (a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x));
            let x0 = lo_x + next(1 << 26).rem_euclid(hi_x - lo_x + 1);
            let y0 = a.y + next(1 << 26).rem_euclid(c.y - a.y + 1);
            let lanes = EdgeFns::new(a, b, c, mid_right, x0, y0).split();
            let (x, y) = (i64::from(x0), i64::from(y0));
            let scalar = [
                EdgeFn::new(a, c, mid_right, x, y),
                EdgeFn::new(a, b, !mid_right, x, y),
                EdgeFn::new(b, c, !mid_right, x, y),
            ];
            for (l, s) in lanes.iter().zip(&scalar) {
                assert_eq!((l.f0, l.fx, l.fy), (s.f0, s.fx, s.fy), "{v:?} ({x0}, {y0})");
            }
            horizontal += usize::from(a.y == b.y || b.y == c.y);
            right += usize::from(!mid_right);
        }
        assert!(horizontal > 2000 && right > 5000, "{horizontal} {right}");
    }

    #[test]
    fn ceil_div_rounds_up() {
        assert_eq!(ceil_div(7, 2), 4);
        assert_eq!(ceil_div(6, 2), 3);
        assert_eq!(ceil_div(-7, 2), -3);
        assert_eq!(ceil_div(-6, 2), -3);
        assert_eq!(ceil_div(0, 5), 0);
    }
}
