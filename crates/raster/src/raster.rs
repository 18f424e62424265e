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
use wide::i32x4;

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
    #[inline]
    fn new(top: SetupVert, bot: SetupVert, left: bool, x0: i64, y0: i64) -> Self {
        let dy = i64::from(bot.y) - i64::from(top.y);
        if dy == 0 {
            return Self {
                f0: 0,
                fx: 0,
                fy: 0,
            };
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
#[inline]
fn coverage_mask<const G: usize>(edges: &[EdgeFn; 3], width: i32, height: i32) -> u64 {
    let stride = QUAD * G as i32;
    let columns = (1u64 << width) - 1;
    // Four columns of each edge function in the lanes of one register; a lane's sign bit
    // says its sample is outside the edge.
    let lanes = |e: &EdgeFn| {
        std::array::from_fn::<_, G, _>(|g| {
            let f = e.f0 + QUAD * g as i32 * e.fx;
            i32x4::new([f, f + e.fx, f + 2 * e.fx, f + 3 * e.fx])
        })
    };
    let [e0, e1, e2] = edges;
    let (mut f0, mut f1, mut f2) = (lanes(e0), lanes(e1), lanes(e2));
    let (fy0, fy1, fy2) = (
        i32x4::splat(e0.fy),
        i32x4::splat(e1.fy),
        i32x4::splat(e2.fy),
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
        return 0;
    }
    let orient = (i64::from(b.x) - i64::from(a.x)) * (i64::from(c.y) - i64::from(a.y))
        - (i64::from(b.y) - i64::from(a.y)) * (i64::from(c.x) - i64::from(a.x));
    if orient == 0 {
        return 0;
    }
    let mid_right = orient > 0;
    let w = tile.width();
    let minx = a.x.min(b.x).min(c.x);
    let maxx = a.x.max(b.x).max(c.x);
    let small =
        i64::from(maxx) - i64::from(minx) <= SMALL && i64::from(c.y) - i64::from(a.y) <= SMALL;
    // The small path's samples, `[k0, k1)` of rows `[j0, j1)`, inside the edge functions
    // `F >= 0`, oriented so that left edges include their samples and right edges exclude
    // them (see `EdgeFn`); horizontal edges are left to the rows.
    let (mut k0, mut k1, mut edges, mut quad) = (0, 0, [EdgeFn::default(); 3], None);
    if small {
        k0 = first_at(minx).max(tile.x0);
        k1 = (last_at(maxx) + 1).min(tile.x1);
        if k0 >= k1 {
            return 0;
        }
        let x0 = SUB * i64::from(k0) + SUB / 2;
        let y0 = SUB * i64::from(j0) + SUB / 2;
        edges = [
            EdgeFn::new(a, c, mid_right, x0, y0),
            EdgeFn::new(a, b, !mid_right, x0, y0),
            EdgeFn::new(b, c, !mid_right, x0, y0),
        ];
        // Nearly every triangle of a fine mesh: its samples as one mask (and the bit shift of
        // its rows), before the plane equations, which a triangle between the sample centres
        // does not need.
        let (bw, bh) = (k1 - k0, j1 - j0);
        quad = if bw <= QUAD && bh <= QUAD {
            Some((coverage_mask::<1>(&edges, bw, bh), QUAD.trailing_zeros()))
        } else if bw <= 2 * QUAD && bh <= 2 * QUAD {
            Some((
                coverage_mask::<2>(&edges, bw, bh),
                (2 * QUAD).trailing_zeros(),
            ))
        } else {
            None
        };
        if quad.is_some_and(|(mask, _)| mask == 0) {
            return 0;
        }
    }

    let mut write = writer();
    // Gradients in sample units: dA/dx = (dA1 e2y - dA2 e1y) / area, dA/dy = (dA2 e1x - dA1 e2x) / area.
    let e1x = (b.x - a.x) as f32 * INV_SUB;
    let e1y = (b.y - a.y) as f32 * INV_SUB;
    let e2x = (c.x - a.x) as f32 * INV_SUB;
    let e2y = (c.y - a.y) as f32 * INV_SUB;
    let inv_area = (65536.0 / orient as f64) as f32;
    let d1 = b.a - a.a;
    let d2 = c.a - a.a;
    let dadx = (d1 * e2y - d2 * e1y) * inv_area;
    let dady = (d2 * e1x - d1 * e2x) * inv_area;
    // Reference column: depends on the triangle only, so the values do not depend on the tile.
    let kref = a.x >> 8;
    let origin = a.a + dadx * ((kref as f32 + 0.5) - a.x as f32 * INV_SUB);
    let ay = a.y as f32 * INV_SUB;

    if let Some((mut mask, shift)) = quad {
        // Only the covered samples, in row order (a branch per candidate sample was
        // mispredicted often); bit `r << shift | c` is row `r`, column `c`.
        let covered = mask.count_ones() as usize;
        while mask != 0 {
            let bit = mask.trailing_zeros() as i32;
            mask &= mask - 1;
            let (j, k) = (j0 + (bit >> shift), k0 + (bit & ((1 << shift) - 1)));
            let i = (j - tile.y0) as usize * w + (k - tile.x0) as usize;
            depth_test(s, i, count, id, &mut write, || {
                let row_origin = origin + dady * ((j as f32 + 0.5) - ay);
                row_origin + dadx * (k - kref) as f32
            });
        }
        return covered;
    }
    if small {
        let mut covered = 0;
        for j in j0..j1 {
            let r = j - j0;
            let f = crate::map3(edges, |e| e.f0 + r * e.fy);
            let row = (j - tile.y0) as usize * w;
            let row_origin = origin + dady * ((j as f32 + 0.5) - ay);
            for k in k0..k1 {
                let c = k - k0;
                let inside =
                    (f[0] + c * edges[0].fx) | (f[1] + c * edges[1].fx) | (f[2] + c * edges[2].fx);
                if inside < 0 {
                    continue;
                }
                let i = row + (k - tile.x0) as usize;
                covered += 1;
                depth_test(s, i, count, id, &mut write, || {
                    row_origin + dadx * (k - kref) as f32
                });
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
        let row_origin = origin + dady * ((j as f32 + 0.5) - ay);
        // Block by block: the plane equation at each block's first sample, then one add a
        // sample.
        let mut k = k0;
        while k < k1 {
            let end = ((k | (BLOCK - 1)) + 1).min(k1);
            let mut val = row_origin + dadx * (k - kref) as f32;
            let (b0, b1) = (row + (k - tile.x0) as usize, row + (end - tile.x0) as usize);
            for (i, (z, slot)) in (b0..).zip(s.zpq[b0..b1].iter_mut().zip(&mut s.ids[b0..b1])) {
                if val.x < z.x
                    && let Some(v) = write(i, val)
                {
                    *z = v;
                    *slot = id;
                }
                val += dadx;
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
            let (width, height) = (1 + next(3).abs(), 1 + next(3).abs());
            let (width8, height8) = (1 + next(7).abs(), 1 + next(7).abs());
            for (mask, side, width, height) in [
                (
                    coverage_mask::<1>(&edges, width, height),
                    QUAD,
                    width,
                    height,
                ),
                (
                    coverage_mask::<2>(&edges, width8, height8),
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

    #[test]
    fn ceil_div_rounds_up() {
        assert_eq!(ceil_div(7, 2), 4);
        assert_eq!(ceil_div(6, 2), 3);
        assert_eq!(ceil_div(-7, 2), -3);
        assert_eq!(ceil_div(-6, 2), -3);
        assert_eq!(ceil_div(0, 5), 0);
    }
}
