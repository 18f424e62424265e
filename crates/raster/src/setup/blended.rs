//! The triangles of blended materials, collected by the setup, sorted back to front once per
//! frame and binned into the tiles.

use crate::frame::{Frame, Grid};
use crate::tile::SetupVert;
use glam::{Vec3, Vec4};
use rayon::prelude::*;

/// One blended triangle (or clipped piece of one) ready for the tiles.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BlendTri {
    /// Snapped corners, `a = (z, b1/w, b2/w, 1/w)` (or `(z, b1, b2, 1)` screen-linear) in the
    /// source triangle's barycentrics.
    pub(crate) v: [SetupVert; 3],
    /// The source primitive id.
    pub(crate) id: u32,
    /// Sort key: clip-space `w` of the source triangle's centroid (view depth).
    pub(crate) w: f32,
    /// Inclusive sample bounds `(k0, k1, j0, j1)`.
    pub(crate) bounds: (i32, i32, i32, i32),
}

impl BlendTri {
    /// A blended (sub-)triangle of source primitive `id`, whose source corners are `p`.
    #[inline]
    pub(crate) fn new(
        f: &Frame<'_, '_>,
        v: [SetupVert; 3],
        id: u32,
        p: [Vec3; 3],
        bounds: (i32, i32, i32, i32),
    ) -> Self {
        let centroid = (p[0] + p[1] + p[2]) / 3.0;
        let w = crate::clip::Viewport::transform(&f.vp, centroid).w;
        Self {
            v,
            id,
            w: if w.is_finite() { w } else { 0.0 },
            bounds,
        }
    }
}

/// The corners of an unclipped triangle as pass 1 sets them up: `(z, b1 q, b2 q, q)` with
/// `q = 1/w` (perspective) or `q = 1` (screen-linear), `(b1, b2)` the corner's barycentrics.
#[inline]
pub(crate) fn corners(v: [crate::clip::ScreenVert; 3], perspective: bool) -> [SetupVert; 3] {
    let bary = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)];
    let mut out = [SetupVert {
        x: 0,
        y: 0,
        a: Vec4::ZERO,
    }; 3];
    for ((o, s), (b1, b2)) in out.iter_mut().zip(v).zip(bary) {
        let q = if perspective { s.q } else { 1.0 };
        *o = SetupVert {
            x: s.x,
            y: s.y,
            a: Vec4::new(s.z, b1 * q, b2 * q, q),
        };
    }
    out
}

/// The frame's blended triangles, sorted back to front, and per tile the ones it touches.
#[derive(Debug, Default)]
pub(crate) struct Blends {
    pub(crate) tris: Vec<BlendTri>,
    pub(crate) bins: Vec<Vec<u32>>,
}

impl Blends {
    /// Whether the frame has no blended triangle (the blend pass and its resolve are skipped).
    #[inline]
    pub(crate) fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Gathers the chunks' blended triangles in submission order, sorts them farthest first
    /// (stable: ties keep submission order) and bins them into the tiles in that order.
    pub(crate) fn collect<'c>(
        &mut self,
        chunk_blends: impl Iterator<Item = &'c mut Vec<BlendTri>>,
        grid: &Grid,
    ) {
        self.tris.clear();
        for blend in chunk_blends {
            self.tris.append(blend);
        }
        let ntiles = grid.ntx * grid.nty;
        self.bins.resize_with(ntiles, Vec::new);
        self.bins.truncate(ntiles);
        for b in &mut self.bins {
            b.clear();
        }
        if self.tris.is_empty() {
            return;
        }
        self.tris.par_sort_by(|a, b| b.w.total_cmp(&a.w));
        for (i, t) in self.tris.iter().enumerate() {
            let (k0, k1, j0, j1) = t.bounds;
            let (tx0, tx1) = (grid.tile_col(k0), grid.tile_col(k1));
            let (ty0, ty1) = (grid.tile_row(j0), grid.tile_row(j1));
            for ty in ty0..=ty1 {
                for tx in tx0..=tx1 {
                    self.bins[ty * grid.ntx + tx].push(i as u32);
                }
            }
        }
    }
}
