//! The vertex stage: clusters that face away from the eye found, and each vertex that the setup
//! may read transformed, divided by `w` and snapped once.

use std::sync::atomic::{AtomicU8, Ordering};

use glam::{Mat4, Vec3};
use rayon::prelude::*;

use crate::clip::{ScreenVert, Viewport};
use crate::cluster::{CLUSTER_TRIANGLES, VERTEX_BLOCK};
use crate::frame::MeshInfo;
use crate::{DrawMesh, Primitives};

/// Vertices per parallel job in the vertex stage (and in the stages that walk per-vertex or
/// per-face flags).
pub(crate) const VERTEX_CHUNK: usize = 4096;
const _: () = assert!(VERTEX_CHUNK.is_multiple_of(VERTEX_BLOCK));

/// `flags` resized to `n` and every flag cleared, in parallel.
pub(crate) fn clear_flags(flags: &mut Vec<AtomicU8>, n: usize) {
    flags.resize_with(n, || AtomicU8::new(0));
    flags.par_chunks(VERTEX_CHUNK).for_each(|c| {
        for u in c {
            u.store(0, Ordering::Relaxed);
        }
    });
}

/// Per cluster of the meshes that have them (`MeshInfo::cluster_base`): whether it may face
/// `eye` (into `facing`), and per block of [`VERTEX_BLOCK`] vertices whether such a cluster uses
/// it (into `needed`).
pub(crate) fn cull_clusters(
    meshes: &[DrawMesh<'_>],
    info: &[MeshInfo],
    eye: Vec3,
    (nclusters, nblocks): (usize, usize),
    facing: &mut Vec<bool>,
    needed: &mut Vec<AtomicU8>,
) {
    facing.resize(nclusters, true);
    clear_flags(needed, nblocks);
    for (mesh, info) in meshes.iter().zip(info) {
        let (Some((cb, bb)), Some(clusters), Primitives::Triangles { triangles, .. }) =
            (info.cluster_base, mesh.clusters, mesh.primitives)
        else {
            continue;
        };
        let needed = &needed[bb..bb + mesh.positions.len().div_ceil(VERTEX_BLOCK)];
        facing[cb..cb + clusters.len()]
            .par_iter_mut()
            .zip(
                clusters
                    .par_iter()
                    .zip(triangles.par_chunks(CLUSTER_TRIANGLES)),
            )
            .with_min_len(256)
            .for_each(|(facing, (cluster, run))| {
                *facing = !cluster.faces_away_from(eye);
                if *facing {
                    cluster.mark_blocks(run, needed);
                }
            });
    }
}

/// Each vertex that the setup may read, `clip = VP p` divided by `w` and snapped, into
/// `verts` (`nv` vertices, each mesh at its `vert_base`); of a mesh with clusters only the
/// blocks that `needed` marks.
pub(crate) fn transform_vertices(
    meshes: &[DrawMesh<'_>],
    info: &[MeshInfo],
    needed: &[AtomicU8],
    vp: &Mat4,
    view: Viewport,
    nv: usize,
    verts: &mut Vec<ScreenVert>,
) {
    verts.resize(nv, ScreenVert::CLIP);
    for (mesh, info) in meshes.iter().zip(info) {
        let out = &mut verts[info.vert_base..info.vert_base + mesh.positions.len()];
        // Only the blocks that a cluster facing the eye uses: the setup reads no other.
        let needed = info.cluster_base.map(|(_, bb)| &needed[bb..]);
        out.par_chunks_mut(VERTEX_CHUNK)
            .zip(mesh.positions.par_chunks(VERTEX_CHUNK))
            .enumerate()
            .for_each(|(c, (out, pos))| {
                let first = c * (VERTEX_CHUNK / VERTEX_BLOCK);
                let blocks = out.chunks_mut(VERTEX_BLOCK).zip(pos.chunks(VERTEX_BLOCK));
                for (k, (out, pos)) in (first..).zip(blocks) {
                    if needed.is_some_and(|n| n[k].load(Ordering::Relaxed) == 0) {
                        continue;
                    }
                    let mut out4 = out.chunks_exact_mut(4);
                    let mut pos4 = pos.chunks_exact(4);
                    for (o, p) in (&mut out4).zip(&mut pos4) {
                        let p: &[Vec3; 4] = p.try_into().expect("chunks of four");
                        o.copy_from_slice(&view.screen4(vp, p));
                    }
                    for (o, &p) in out4.into_remainder().iter_mut().zip(pos4.remainder()) {
                        *o = view.screen(Viewport::transform(vp, p));
                    }
                }
            });
    }
}
