//! Welding: vertices grouped by identical position (for smooth normals), and meshes whose
//! identical vertices are merged.

use glam::Vec3;
use rayon::prelude::*;

use super::Mesh;

/// Which welded position each vertex belongs to: vertices with equal positions share one id.
///
/// Built once by sorting (no hashing), then reused by [`Mesh::smooth_normals_welded`]. Positions
/// compare by value after mapping `-0.0` to `+0.0`, i.e. bit-identical otherwise.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WeldMap {
    pub(super) ids: Vec<u32>,
    pub(super) unique: usize,
}

impl WeldMap {
    /// Groups the vertices of `mesh` by identical position.
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::from_keys(mesh.positions.len(), |i| position_key(mesh.positions[i]))
    }

    /// The identity map: every vertex is its own position (no welding).
    #[must_use]
    pub fn identity(vertex_count: usize) -> Self {
        Self {
            ids: (0..vertex_count as u32).collect(),
            unique: vertex_count,
        }
    }

    /// Sort-based grouping on an arbitrary key; ids are numbered by first occurrence.
    fn from_keys<K: Ord + Copy + Send + Sync>(n: usize, key: impl Fn(usize) -> K + Sync) -> Self {
        let mut order: Vec<(K, u32)> = (0..n).into_par_iter().map(|i| (key(i), i as u32)).collect();
        order.par_sort_unstable();
        // The smallest vertex of each group names it; then ids are renumbered by first vertex.
        let mut rep = vec![0u32; n];
        let mut start = 0;
        while start < order.len() {
            let mut end = start + 1;
            while end < order.len() && order[end].0 == order[start].0 {
                end += 1;
            }
            let first = order[start].1;
            for &(_, v) in &order[start..end] {
                rep[v as usize] = first;
            }
            start = end;
        }
        let mut ids = vec![0u32; n];
        let mut unique = 0u32;
        for v in 0..n {
            let r = rep[v] as usize;
            if r == v {
                ids[v] = unique;
                unique += 1;
            } else {
                ids[v] = ids[r];
            }
        }
        Self {
            ids,
            unique: unique as usize,
        }
    }

    /// The welded-position id of each vertex.
    #[inline]
    #[must_use]
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// Number of distinct positions.
    #[inline]
    #[must_use]
    pub fn unique_count(&self) -> usize {
        self.unique
    }
}

#[inline]
pub(super) fn position_key(p: Vec3) -> [u32; 3] {
    // `+ 0.0` turns -0.0 into +0.0 so that both weld together.
    [
        (p.x + 0.0).to_bits(),
        (p.y + 0.0).to_bits(),
        (p.z + 0.0).to_bits(),
    ]
}

impl Mesh {
    /// Merges vertices with identical position and identical attributes (bit for bit, `-0` = `+0`).
    ///
    /// Vertices are renumbered by first occurrence; faces and materials are kept.
    #[must_use]
    pub fn weld(&self) -> Self {
        let n = self.positions.len();
        let key = |i: usize| {
            let nk = self.normals.as_ref().map_or([0; 3], |v| position_key(v[i]));
            let uk = self.uvs.as_ref().map_or([0; 2], |v| {
                [(v[i].x + 0.0).to_bits(), (v[i].y + 0.0).to_bits()]
            });
            let ck = self
                .colors
                .as_ref()
                .map_or([0; 4], |v| v[i].to_array().map(|c| (c + 0.0).to_bits()));
            (position_key(self.positions[i]), nk, uk, ck)
        };
        let map = WeldMap::from_keys(n, key);
        let mut remap = vec![0u32; map.unique];
        for (v, &id) in map.ids.iter().enumerate().rev() {
            remap[id as usize] = v as u32;
        }
        let indices = self.indices.iter().map(|&v| map.ids[v as usize]).collect();
        self.clone().remap_vertices(&remap, indices)
    }
}
