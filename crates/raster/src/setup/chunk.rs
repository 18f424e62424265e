//! A chunk of one mesh's primitives and its bins: the sample bounds and the binning into tiles.

use super::blended::BlendTri;
use crate::RasterError;
use crate::clip::ClipVert;
use crate::frame::{Frame, Grid};
use crate::tile::{PolyVert, SetupVert, first_at, last_at};
use glam::Vec4;
use std::sync::atomic::Ordering;

/// Bin entries with this bit set name a clipped sub-triangle of the chunk, not a source triangle.
pub(crate) const CLIPPED_BIT: u32 = 1 << 31;

/// A clipped polygon ready for the tiles.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PolyRec {
    pub(crate) start: u32,
    pub(crate) len: u32,
    pub(crate) mesh: u32,
    pub(crate) face: u32,
}

/// A contiguous run of one mesh's primitives, set up and binned by one job.
#[derive(Debug, Default)]
pub(crate) struct Chunk {
    pub(crate) mesh: usize,
    pub(crate) start: usize,
    pub(crate) end: usize,
    /// Per tile: bin entries in submission order.
    pub(crate) bins: Vec<Vec<u32>>,
    pub(crate) clipped: Vec<([SetupVert; 3], u32)>,
    pub(crate) polys: Vec<PolyRec>,
    pub(crate) pverts: Vec<PolyVert>,
    pub(crate) drawn: usize,
    pub(crate) error: Option<RasterError>,
    pub(crate) tri_in: Vec<ClipVert<[f32; 2]>>,
    pub(crate) tri_tmp: Vec<ClipVert<[f32; 2]>>,
    pub(crate) poly_in: Vec<ClipVert<[Vec4; 3]>>,
    pub(crate) poly_tmp: Vec<ClipVert<[Vec4; 3]>>,
    /// Triangles of blended materials, left out of `bins` (see `blend`).
    pub(crate) blend: Vec<BlendTri>,
}

/// Sample range `[k0, k1] x [j0, j1]` (inclusive, clamped to the image) of fixed-point bounds,
/// or `None` if no sample centre is inside.
#[inline]
pub(crate) fn sample_bounds(
    grid: &Grid,
    minx: i32,
    maxx: i32,
    miny: i32,
    maxy: i32,
) -> Option<(i32, i32, i32, i32)> {
    let k0 = first_at(minx).max(0);
    let k1 = last_at(maxx).min(grid.ws - 1);
    let j0 = first_at(miny).max(0);
    let j1 = last_at(maxy).min(grid.hs - 1);
    (k0 <= k1 && j0 <= j1).then_some((k0, k1, j0, j1))
}

/// Appends `entry` to the bin of every tile that the sample bounds `b` overlap.
#[allow(clippy::inline_always)]
#[inline(always)]
pub(crate) fn bin(ch: &mut Chunk, grid: &Grid, b: (i32, i32, i32, i32), entry: u32) {
    let (k0, k1, j0, j1) = b;
    let (tx0, tx1) = (grid.tile_col(k0), grid.tile_col(k1));
    let (ty0, ty1) = (grid.tile_row(j0), grid.tile_row(j1));
    if tx0 == tx1 && ty0 == ty1 {
        // Most triangles of a fine mesh: one tile, without the loops.
        ch.bins[ty0 * grid.ntx + tx0].push(entry);
        return;
    }
    for ty in ty0..=ty1 {
        for tx in tx0..=tx1 {
            ch.bins[ty * grid.ntx + tx].push(entry);
        }
    }
}

#[inline]
pub(crate) fn orient(a: (i32, i32), b: (i32, i32), c: (i32, i32)) -> i64 {
    (i64::from(b.0) - i64::from(a.0)) * (i64::from(c.1) - i64::from(a.1))
        - (i64::from(b.1) - i64::from(a.1)) * (i64::from(c.0) - i64::from(a.0))
}

/// Flat: a drawn primitive's face needs its colour.
#[inline]
pub(crate) fn mark_face(f: &Frame<'_, '_>, face: usize) {
    if let Some(used) = f.face_used {
        used[face].store(1, Ordering::Relaxed);
    }
}
