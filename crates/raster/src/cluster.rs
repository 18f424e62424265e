//! Back faces culled a cluster at a time ([`ClusterBounds`]).

use std::sync::atomic::{AtomicU8, Ordering};

use glam::Vec3;
use rayon::prelude::*;

/// Triangles per cluster: the clusters of a mesh are triangles `64 k .. 64 (k + 1)`.
pub const CLUSTER_TRIANGLES: usize = 64;

/// Vertices per block of the vertex stage: with clusters, a frame transforms only the blocks
/// `VERTEX_BLOCK k .. VERTEX_BLOCK (k + 1)` that a cluster it may draw uses.
pub(crate) const VERTEX_BLOCK: usize = 64;

/// `sin 3°`: how far from edge-on every triangle of a cluster must be seen to be passed over.
const MARGIN: f32 = 0.052;

/// Back faces culled a cluster at a time: the bounds of each run of [`CLUSTER_TRIANGLES`]
/// consecutive triangles, so that the setup passes over a run whose every triangle faces away
/// from the eye without loading its corners.
///
/// A cluster's bounds are a sphere around its corners (centre `c`, radius `r`) and a cone
/// around its triangles' unit normals (axis `a`, half-angle `t < 90°`). Every triangle of the
/// cluster faces away from an eye `e` when, for every point `p` of the sphere and normal `n`
/// of the cone, `n.(p - e) > 0`. With `d = c - e`, `n.(p - e) >= |d| cos(f + t) - r` where
/// `f` is the angle between `a` and `d`, and `|d| cos(f + t) = (a.d) cos t - |a x d| sin t`.
/// The test asks a margin on top, `(a.d) cos t - |a x d| sin t - r > m (|d| + r)` with
/// `m = sin 3°`, so that every triangle's plane is seen at 3° or more, well clear
/// of the rounding of the test and of the corners' projection: a triangle that the snap of its
/// corners (1/256 of a sample) would turn to face the eye must be under about half a sample
/// across. (The `f32` transform rounds relative to the coordinates, so geometry far from the
/// origin compared with its distance from the eye can turn larger triangles round; the exact
/// test would then draw a back face by rounding, which the cluster leaves out.)
///
/// ```
/// use glam::Vec3;
/// use illum_raster::ClusterBounds;
///
/// // Two triangles of the plane z = 0, facing +z (counter-clockwise seen from +z).
/// let positions = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
/// let triangles = [[0, 1, 2], [1, 3, 2]];
/// let clusters = ClusterBounds::of_triangles(&positions, &triangles);
/// assert_eq!(clusters.len(), 1);
/// assert!(clusters[0].faces_away_from(Vec3::new(0.5, 0.5, -4.0)));
/// assert!(!clusters[0].faces_away_from(Vec3::new(0.5, 0.5, 4.0)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterBounds {
    center: Vec3,
    radius: f32,
    axis: Vec3,
    cos_half: f32,
    sin_half: f32,
    /// The vertex blocks of its corners as bits from block `first_block` (bit `b` for block
    /// `first_block + b`), or `0` when they span more than 64 blocks.
    first_block: u32,
    blocks: u64,
}

impl ClusterBounds {
    /// Bounds that never pass their cluster over: for a cluster with a triangle of no area, a
    /// corner out of range or not finite, or normals that no cone under 90° holds.
    const NEVER: Self = Self {
        center: Vec3::ZERO,
        radius: f32::INFINITY,
        axis: Vec3::ZERO,
        cos_half: -1.0,
        sin_half: 0.0,
        first_block: 0,
        blocks: 0,
    };

    /// The bounds of each cluster of `triangles` (corners indexing `positions`), in order:
    /// `triangles.len().div_ceil(CLUSTER_TRIANGLES)` of them.
    #[must_use]
    pub fn of_triangles(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Self> {
        triangles
            .par_chunks(CLUSTER_TRIANGLES)
            .map(|run| {
                let (first_block, blocks) = Self::blocks_of(run);
                Self {
                    first_block,
                    blocks,
                    ..Self::of_run(positions, run).unwrap_or(Self::NEVER)
                }
            })
            .collect()
    }

    /// The vertex blocks of `run`'s corners: the first and the mask of them from it, or `0`
    /// when they span more than 64 blocks.
    fn blocks_of(run: &[[u32; 3]]) -> (u32, u64) {
        let block = |i: u32| i / VERTEX_BLOCK as u32;
        let first = run.iter().flatten().map(|&i| block(i)).min().unwrap_or(0);
        let last = run.iter().flatten().map(|&i| block(i)).max().unwrap_or(0);
        if last - first >= u64::BITS {
            return (first, 0);
        }
        let mask = run
            .iter()
            .flatten()
            .fold(0u64, |m, &i| m | 1 << (block(i) - first));
        (first, mask)
    }

    /// Sets `needed[k]` for every vertex block `k` that the cluster's triangles `run` use
    /// (blocks past the end of `needed`, of indices out of range, are left out).
    pub(crate) fn mark_blocks(&self, run: &[[u32; 3]], needed: &[AtomicU8]) {
        let mark = |k: usize| {
            if let Some(flag) = needed.get(k) {
                flag.store(1, Ordering::Relaxed);
            }
        };
        if self.blocks == 0 {
            for &i in run.iter().flatten() {
                mark(i as usize / VERTEX_BLOCK);
            }
            return;
        }
        let mut bits = self.blocks;
        while bits != 0 {
            mark(self.first_block as usize + bits.trailing_zeros() as usize);
            bits &= bits - 1;
        }
    }

    fn of_run(positions: &[Vec3], run: &[[u32; 3]]) -> Option<Self> {
        let mut normals = [Vec3::ZERO; CLUSTER_TRIANGLES];
        let mut lo = Vec3::INFINITY;
        let mut hi = Vec3::NEG_INFINITY;
        let mut sum = Vec3::ZERO;
        for (tri, normal) in run.iter().zip(&mut normals) {
            let [a, b, c] = tri.map(|i| positions.get(i as usize).copied());
            let (a, b, c) = (a?, b?, c?);
            *normal = (b - a).cross(c - a).try_normalize()?;
            sum += *normal;
            lo = lo.min(a).min(b).min(c);
            hi = hi.max(a).max(b).max(c);
        }
        let axis = sum.try_normalize()?;
        let normals = &normals[..run.len()];
        // The cone is rounded outwards (its half-angle a little wider), the sphere too.
        let cos_half = normals.iter().fold(1.0f32, |m, n| m.min(axis.dot(*n))) - 1e-4;
        if cos_half <= 0.0 || !lo.is_finite() || !hi.is_finite() {
            return None;
        }
        let center = (lo + hi) * 0.5;
        let radius = run.iter().flatten().fold(0.0f32, |r, &i| {
            r.max(positions[i as usize].distance(center))
        });
        let radius = radius * (1.0 + 1e-4) + 1e-6 * center.abs().max_element();
        Some(Self {
            center,
            radius,
            axis,
            cos_half,
            sin_half: (1.0 - cos_half * cos_half).max(0.0).sqrt(),
            first_block: 0,
            blocks: 0,
        })
    }

    /// Whether every triangle of the cluster faces away from `eye`, each seen at 3° or more
    /// from edge-on (the test above); `false` when that is not certain.
    #[must_use]
    pub fn faces_away_from(&self, eye: Vec3) -> bool {
        let d = self.center - eye;
        let along = self.axis.dot(d);
        let across = self.axis.cross(d).length();
        along * self.cos_half - across * self.sin_half - self.radius
            > MARGIN * (d.length() + self.radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A latitude-longitude sphere of radius 1 with outward (counter-clockwise) triangles.
    fn sphere(rings: u32, segments: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        for r in 0..=rings {
            let theta = std::f32::consts::PI * r as f32 / rings as f32;
            for s in 0..segments {
                let phi = std::f32::consts::TAU * s as f32 / segments as f32;
                positions.push(Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    -theta.sin() * phi.sin(),
                ));
            }
        }
        let at = |r: u32, s: u32| r * segments + s % segments;
        let mut triangles = Vec::new();
        for r in 1..rings - 1 {
            for s in 0..segments {
                triangles.push([at(r, s), at(r + 1, s), at(r + 1, s + 1)]);
                triangles.push([at(r, s), at(r + 1, s + 1), at(r, s + 1)]);
            }
        }
        (positions, triangles)
    }

    #[test]
    fn the_sphere_faces_outwards() {
        let (p, t) = sphere(24, 48);
        for [a, b, c] in t.iter().map(|t| t.map(|i| p[i as usize])) {
            let n = (b - a).cross(c - a);
            assert!(n.dot(a + b + c) > 0.0, "inward triangle");
        }
    }

    #[test]
    fn a_passed_over_cluster_has_only_triangles_facing_away_by_the_margin() {
        let (p, t) = sphere(100, 600);
        let clusters = ClusterBounds::of_triangles(&p, &t);
        assert_eq!(clusters.len(), t.len().div_ceil(CLUSTER_TRIANGLES));
        let mut away = 0;
        for (k, eye) in [
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::new(2.0, -1.0, 1.5),
            Vec3::new(0.0, 40.0, 0.1),
            Vec3::new(1.1, 0.0, 0.0),
        ]
        .into_iter()
        .enumerate()
        {
            for (cluster, run) in clusters.iter().zip(t.chunks(CLUSTER_TRIANGLES)) {
                if !cluster.faces_away_from(eye) {
                    continue;
                }
                away += 1;
                for [a, b, c] in run.iter().map(|t| t.map(|i| p[i as usize])) {
                    let n = (b - a).cross(c - a).normalize();
                    for q in [a, b, c] {
                        let to = q - eye;
                        assert!(
                            n.dot(to) > 0.05 * to.length(),
                            "eye {k}: a triangle faces the eye"
                        );
                    }
                }
            }
        }
        // From 3 radii away, two thirds of the sphere face away; a cluster is a 32 quads of a
        // ring, 19 degrees.
        let from_three = clusters
            .iter()
            .filter(|c| c.faces_away_from(Vec3::new(0.0, 0.0, 3.0)))
            .count();
        assert!(
            from_three * 2 > clusters.len(),
            "{from_three} of {} clusters passed over",
            clusters.len()
        );
        assert!(away > from_three);
    }

    /// The blocks `mark_blocks` sets for `run` with `blocks` flags, in order.
    fn marked(cluster: &ClusterBounds, run: &[[u32; 3]], blocks: usize) -> Vec<usize> {
        let needed: Vec<AtomicU8> = (0..blocks).map(|_| AtomicU8::new(0)).collect();
        cluster.mark_blocks(run, &needed);
        (0..blocks)
            .filter(|&k| needed[k].load(Ordering::Relaxed) != 0)
            .collect()
    }

    /// The blocks of the corners of `run` below `blocks`, in order.
    fn blocks_of_corners(run: &[[u32; 3]], blocks: usize) -> Vec<usize> {
        let mut k: Vec<usize> = run
            .iter()
            .flatten()
            .map(|&i| i as usize / VERTEX_BLOCK)
            .collect();
        k.sort_unstable();
        k.dedup();
        k.retain(|&k| k < blocks);
        k
    }

    #[test]
    fn a_cluster_marks_exactly_the_vertex_blocks_of_its_corners() {
        // The sphere's clusters span two rings (a mask of a few blocks); the last one is
        // shorter than the others.
        let (p, t) = sphere(40, 1000);
        let blocks = p.len().div_ceil(VERTEX_BLOCK);
        let clusters = ClusterBounds::of_triangles(&p, &t);
        for (cluster, run) in clusters.iter().zip(t.chunks(CLUSTER_TRIANGLES)) {
            assert_ne!(cluster.blocks, 0, "a sphere's cluster spans few blocks");
            assert_eq!(marked(cluster, run, blocks), blocks_of_corners(run, blocks));
        }
        // Corners 64 blocks apart or more (no mask), of no area, or in blocks past the end of
        // the flags: each marks its blocks that have a flag.
        let far = (64 * VERTEX_BLOCK) as u32;
        for run in [
            vec![[0, 1, far]],
            vec![[far - 1, 0, 5], [far, far + 1, 3]],
            vec![[7, 7, 7]],
            vec![[0, 1, u32::MAX]],
            vec![[u32::MAX - 2, u32::MAX - 1, u32::MAX]],
        ] {
            let cluster = ClusterBounds::of_triangles(&p, &run)[0];
            for blocks in [1, 70, 100] {
                assert_eq!(
                    marked(&cluster, &run, blocks),
                    blocks_of_corners(&run, blocks),
                    "{run:?}, {blocks} blocks"
                );
            }
        }
        assert_eq!(ClusterBounds::of_triangles(&p, &[[0, 1, far]])[0].blocks, 0);
    }

    #[test]
    fn clusters_that_cannot_be_bounded_are_never_passed_over() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(f32::NAN, 0.0, 0.0)];
        let eye = Vec3::new(0.2, 0.2, -5.0);
        // Facing +z, seen from -z: passed over.
        assert!(ClusterBounds::of_triangles(&p, &[[0, 1, 2]])[0].faces_away_from(eye));
        for bad in [[0, 1, 1], [0, 1, 3], [0, 1, 9]] {
            let c = ClusterBounds::of_triangles(&p, &[[0, 1, 2], bad]);
            assert!(!c[0].faces_away_from(eye), "{bad:?}");
        }
        // Two faces back to back: no cone under 90 degrees holds both normals.
        let c = ClusterBounds::of_triangles(&p, &[[0, 1, 2], [0, 2, 1]]);
        assert!(!c[0].faces_away_from(eye));
        // The eye inside the sphere of the corners.
        let c = ClusterBounds::of_triangles(&p, &[[0, 1, 2]]);
        assert!(!c[0].faces_away_from(Vec3::new(0.3, 0.3, -0.01)));
        assert!(ClusterBounds::of_triangles(&p, &[]).is_empty());
    }
}
