//! Setup and binning: each chunk of primitives culled, clipped and appended to the bins of the
//! tiles it touches (blended triangles to the blend pass).

mod blended;
mod chunk;
mod polygons;
mod triangles;

use rayon::prelude::*;

pub(crate) use self::blended::Blends;
pub(crate) use self::chunk::{CLIPPED_BIT, Chunk, PolyRec};
use self::polygons::setup_polygons;
use self::triangles::setup_triangles;
use crate::frame::{Frame, primitive_count};
use crate::{DrawMesh, Primitives, RasterError};

/// The setup stage: the frame's primitives cut into chunks (one mesh's run each, reusing
/// `chunks`' buffers), the chunks set up and binned in parallel, and their blended triangles
/// collected, sorted and binned into `blends`. Returns the number of chunks used and the
/// number of primitives drawn, or the first chunk's error.
pub(crate) fn setup(
    chunks: &mut Vec<Chunk>,
    blends: &mut Blends,
    f: &Frame<'_, '_>,
    prims: usize,
) -> Result<(usize, usize), RasterError> {
    let jobs = plan_chunks(chunks, f.meshes, prims, f.grid.ntx * f.grid.nty);
    let chunks = &mut chunks[..jobs];
    chunks.par_iter_mut().for_each(|ch| setup_chunk(ch, f));
    let mut drawn = 0;
    for ch in chunks.iter_mut() {
        if let Some(e) = ch.error.take() {
            return Err(e);
        }
        drawn += ch.drawn;
    }
    blends.collect(chunks.iter_mut().map(|ch| &mut ch.blend), &f.grid);
    Ok((jobs, drawn))
}

/// Cuts each mesh's `prims` primitives into runs of 4096 to 65536 (about four per thread) and
/// readies a chunk for each, with `ntiles` empty bins; returns the number of chunks.
fn plan_chunks(
    chunks: &mut Vec<Chunk>,
    meshes: &[DrawMesh<'_>],
    prims: usize,
    ntiles: usize,
) -> usize {
    let threads = rayon::current_num_threads().max(1);
    let per_chunk = (prims / (threads * 4)).clamp(4096, 65536);
    let mut jobs = 0;
    for (m, mesh) in meshes.iter().enumerate() {
        let n = primitive_count(mesh);
        let mut start = 0;
        while start < n {
            if chunks.len() <= jobs {
                chunks.push(Chunk::default());
            }
            let ch = &mut chunks[jobs];
            ch.mesh = m;
            ch.start = start;
            ch.end = (start + per_chunk).min(n);
            ch.bins.resize_with(ntiles, Vec::new);
            ch.bins.truncate(ntiles);
            start = ch.end;
            jobs += 1;
        }
    }
    jobs
}

/// One chunk set up: its bins emptied and refilled, its error (if any) kept.
fn setup_chunk(ch: &mut Chunk, f: &Frame<'_, '_>) {
    for b in &mut ch.bins {
        b.clear();
    }
    ch.clipped.clear();
    ch.polys.clear();
    ch.pverts.clear();
    ch.blend.clear();
    ch.drawn = 0;
    ch.error = None;
    let mesh = &f.meshes[ch.mesh];
    let result = match mesh.primitives {
        Primitives::Triangles {
            triangles,
            source_face,
        } => setup_triangles(ch, f, mesh, triangles, source_face),
        Primitives::Polygons { indices, offsets } => setup_polygons(ch, f, mesh, indices, offsets),
    };
    if let Err(e) = result {
        ch.error = Some(e);
    }
}
