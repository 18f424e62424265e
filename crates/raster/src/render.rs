//! The frame: geometry stage, setup and binning, tiles, deferred shading and resolve.

mod blend;
mod shade;

pub(crate) use self::shade::Gathered;

use std::sync::Mutex;
use std::sync::atomic::{AtomicU8, AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use glam::{Mat4, Vec3, Vec3A, Vec4};
use illum_lighting::{Lighting, Material};
use rayon::prelude::*;

use self::shade::{CACHE_WAYS, Pending, ShadeCache, resolve_tile, shade_tile};
use crate::clip::{ClipVert, ScreenVert, Viewport};
use crate::cluster::{CLUSTER_TRIANGLES, VERTEX_BLOCK};
use crate::raster::{
    FORWARD, GBUFFER, GBuffer, PolyVert, SetupVert, Tile, TileScratch, first_at, last_at,
    raster_polygon, raster_triangle, raster_triangle_lazy,
};
use crate::stream;
use crate::{
    Camera, DrawMesh, FrameStats, Framebuffer, Interpolation, MAX_SAMPLE_EXTENT, MAX_SAMPLES,
    MAX_SIZE, Primitives, RasterError, Settings, ShadingMode, StageTimes, Visibility,
};

/// Bin entries with this bit set name a clipped sub-triangle of the chunk, not a source triangle.
const CLIPPED_BIT: u32 = 1 << 31;
/// Vertices per parallel job in the vertex stage.
const VERTEX_CHUNK: usize = 4096;
const _: () = assert!(VERTEX_CHUNK.is_multiple_of(VERTEX_BLOCK));
/// Default tile size in samples, width and height: 4096 samples, as 64 x 64, but rows twice
/// as long (fewer row starts in both passes, and 2 KB of pixels contiguous a row): 2 to 4 % faster
/// than 64 x 64 on the 1080p benchmark frames (the 1M sphere at 4K, whose triangles straddle
/// a tile row more often, 1 to 3 % slower), and as fast as 256 x 16 or 256 x 32.
const DEFAULT_TILE: (u32, u32) = (128, 32);
/// Largest shaded value per channel: `f32::MAX / 1024`, so that the sum of the at most
/// `16 x 16` samples of a pixel (plus the background) stays finite. Found by fuzzing: a huge,
/// unnormalized face normal gave 1e38 per sample and an infinite pixel.
const MAX_RADIANCE: f32 = f32::MAX / 1024.0;

/// Where a mesh's data sits in the frame-wide buffers.
#[allow(clippy::struct_field_names)]
#[derive(Clone, Copy, Debug, Default)]
struct MeshInfo {
    vert_base: usize,
    prim_base: u32,
    face_base: usize,
    /// Base into the per-corner Gouraud colours, for meshes with several materials.
    corner_base: Option<usize>,
    /// The material of every face, when they share one (saves two lookups per sample).
    uniform: Option<u32>,
    /// First of the mesh's material slots in `Frame::slots`.
    slot_base: u32,
    /// Base into the per-cluster `Frame::facing` and the per-block `Renderer::needed`, for
    /// meshes whose clusters this frame uses (triangles, back faces culled).
    cluster_base: Option<(usize, usize)>,
}

impl MeshInfo {
    /// The material index of source polygon `face` of `mesh`.
    #[inline]
    fn material(&self, mesh: &DrawMesh<'_>, face: usize) -> u32 {
        match self.uniform {
            Some(index) => index,
            None => mesh.face_materials[face],
        }
    }
}

/// One material of one mesh, as forward Phong's sample ids name it (`GBUFFER + slot`).
#[derive(Clone, Copy, Debug)]
struct Slot {
    material: Material,
    /// `(mesh, index)`, the batch key of the deferred path.
    key: (u32, u32),
    /// Whether the mesh has vertex colours (the G-buffer's tint is then set).
    tinted: bool,
}

/// A clipped polygon ready for the tiles.
#[derive(Clone, Copy, Debug)]
struct PolyRec {
    start: u32,
    len: u32,
    mesh: u32,
    face: u32,
}

/// A contiguous run of one mesh's primitives, set up and binned by one job.
#[derive(Debug, Default)]
struct Chunk {
    mesh: usize,
    start: usize,
    end: usize,
    /// Per tile: bin entries in submission order.
    bins: Vec<Vec<u32>>,
    clipped: Vec<([SetupVert; 3], u32)>,
    polys: Vec<PolyRec>,
    pverts: Vec<PolyVert>,
    drawn: usize,
    error: Option<RasterError>,
    tri_in: Vec<ClipVert<[f32; 2]>>,
    tri_tmp: Vec<ClipVert<[f32; 2]>>,
    poly_in: Vec<ClipVert<[Vec4; 3]>>,
    poly_tmp: Vec<ClipVert<[Vec4; 3]>>,
    /// Triangles of blended materials, left out of `bins` (see `blend`).
    blend: Vec<blend::BlendTri>,
}

/// The tiling of one frame, in samples.
#[derive(Clone, Copy, Debug)]
struct Grid {
    ws: i32,
    hs: i32,
    /// Tile size in pixels and in samples.
    th_px: usize,
    tw: i32,
    th: i32,
    ntx: usize,
    nty: usize,
    /// `log2` of `tw` and `th` when both are powers of two (the default tiles are): the tile
    /// of a sample by two shifts, not two divisions.
    shifts: Option<(u32, u32)>,
}

impl Grid {
    /// The tile column of sample column `k >= 0`.
    #[inline]
    fn tile_col(&self, k: i32) -> usize {
        match self.shifts {
            Some((sx, _)) => k as usize >> sx,
            None => k as usize / self.tw as usize,
        }
    }

    /// The tile row of sample row `j >= 0`.
    #[inline]
    fn tile_row(&self, j: i32) -> usize {
        match self.shifts {
            Some((_, sy)) => j as usize >> sy,
            None => j as usize / self.th as usize,
        }
    }

    fn tile(&self, tx: usize, ty: usize) -> Tile {
        let x0 = tx as i32 * self.tw;
        let y0 = ty as i32 * self.th;
        Tile {
            x0,
            y0,
            x1: (x0 + self.tw).min(self.ws),
            y1: (y0 + self.th).min(self.hs),
        }
    }
}

/// Evaluates the illumination model, with or without a visibility test.
#[derive(Clone, Copy)]
struct Shader<'a> {
    lighting: &'a Lighting,
    eye: Vec3,
    vis: Option<&'a dyn Visibility>,
}

impl Shader<'_> {
    /// `I = Ka Ia + sum_l att_l spot_l Il (Kd max(N.L,0) + Ks spec)`; a non-finite result (from
    /// non-finite input) becomes black, so NaN never reaches the framebuffer, and a finite one
    /// is capped at [`MAX_RADIANCE`] so that the resolve's sum of S x S samples cannot overflow.
    #[inline]
    fn shade(&self, m: &Material, p: Vec3, n: Vec3) -> Vec3 {
        let c = match self.vis {
            None => self.lighting.shade(m, p, n, self.eye),
            Some(v) => self
                .lighting
                .shade_visible(m, p, n, self.eye, |i, inc| v.visible(p, n, i, inc)),
        };
        if c.is_finite() {
            c.min(Vec3::splat(MAX_RADIANCE))
        } else {
            Vec3::ZERO
        }
    }
}

/// `Ka` and `Kd` multiplied by the vertex colour.
#[inline]
fn tinted(m: &Material, c: Vec3) -> Material {
    Material {
        ka: m.ka * c,
        kd: m.kd * c,
        ..*m
    }
}

#[inline]
fn material_of<'m>(mesh: &DrawMesh<'m>, face: usize) -> &'m Material {
    &mesh.materials[mesh.face_materials[face] as usize]
}

/// Everything the parallel stages read.
struct Frame<'a, 'm> {
    meshes: &'a [DrawMesh<'m>],
    info: &'a [MeshInfo],
    settings: &'a Settings,
    vp: Mat4,
    view: Viewport,
    grid: Grid,
    shader: Shader<'a>,
    verts: &'a [ScreenVert],
    /// Gouraud: each vertex's colour (aligned: pass 1 loads three a triangle).
    vert_colors: &'a [Vec3A],
    corner_colors: &'a [[Vec3; 3]],
    face_colors: &'a [Vec3],
    /// Whether samples may be shaded eight at a time (no visibility hook).
    batch: bool,
    /// Per cluster (`MeshInfo::cluster_base`): whether it may face the eye.
    facing: &'a [bool],
    /// Gouraud: per vertex, set by the setup stage if a drawn triangle uses it.
    used: Option<&'a [AtomicU8]>,
    /// Flat: per face, set by the setup stage if a drawn primitive belongs to it.
    face_used: Option<&'a [AtomicU8]>,
    /// Texturing per mesh (empty: none).
    surfaces: &'a [Option<crate::Surface<'m>>],
    /// Every mesh's materials, for the ids of forward Phong samples.
    slots: &'a [Slot],
}

/// Reusable renderer: keeps its buffers across frames (once warm, a frame allocates only the
/// short list of its bands of tiles).
///
/// Parallel stages run on the current rayon pool; the image does not depend on the number of
/// threads or on the tile size.
#[derive(Debug, Default)]
pub struct Renderer {
    frame: Framebuffer,
    stats: FrameStats,
    times: StageTimes,
    tile_px: Option<(u32, u32)>,
    info: Vec<MeshInfo>,
    /// Per mesh: the one material of all its faces, if they share one.
    uniform: Vec<Option<u32>>,
    slots: Vec<Slot>,
    verts: Vec<ScreenVert>,
    vert_colors: Vec<Vec3A>,
    corner_colors: Vec<[Vec3; 3]>,
    face_colors: Vec<Vec3>,
    face_accum: Vec<(Vec3, u32)>,
    chunks: Vec<Chunk>,
    scratch: Vec<Mutex<TileScratch>>,
    counts: Vec<u32>,
    used: Vec<AtomicU8>,
    face_used: Vec<AtomicU8>,
    facing: Vec<bool>,
    /// Per block of [`VERTEX_BLOCK`] vertices of a mesh with clusters: whether a cluster
    /// that may face the eye uses it (the others are not transformed).
    needed: Vec<AtomicU8>,
    blends: blend::Blends,
}

impl Renderer {
    /// An empty renderer; buffers grow on the first frame.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the tile size in pixels (the width is rounded up to a multiple of 8, both at
    /// least 8 and 1). By default tiles hold about 128 x 32 samples.
    pub fn set_tile_size(&mut self, width: u32, height: u32) {
        self.tile_px = Some((width.max(1).div_ceil(8) * 8, height.max(1)));
    }

    /// Renders one frame; every light counts everywhere (no shadows).
    pub fn render(
        &mut self,
        camera: &Camera,
        lighting: &Lighting,
        meshes: &[DrawMesh<'_>],
        settings: &Settings,
    ) -> Result<&Framebuffer, RasterError> {
        self.run(camera, lighting, meshes, &[], settings, None, false)?;
        Ok(&self.frame)
    }

    /// Renders one frame asking `visibility` which lights each shaded point sees.
    pub fn render_with_visibility(
        &mut self,
        camera: &Camera,
        lighting: &Lighting,
        meshes: &[DrawMesh<'_>],
        settings: &Settings,
        visibility: &dyn Visibility,
    ) -> Result<&Framebuffer, RasterError> {
        self.run(
            camera,
            lighting,
            meshes,
            &[],
            settings,
            Some(visibility),
            false,
        )?;
        Ok(&self.frame)
    }

    /// Renders one frame with textures: `surfaces[m]` textures mesh `m` (empty, or one entry
    /// per mesh), and `visibility`, when given, decides which lights each shaded point sees.
    ///
    /// A textured material's `Ka` and `Kd` are multiplied per sample by the texture's linear
    /// RGB at the perspective-correct `uv`, filtered trilinearly from the exact screen-space
    /// derivatives of `uv`. Phong samples the texture per sample; Gouraud lights each corner
    /// twice, ambient + diffuse (`Ks = 0`) and specular (`Ka = Kd = 0`), and a sample is
    /// `T (A + D) + S` with both parts interpolated; flat multiplies the polygon's colour by
    /// `T`. Samples of a material with an alpha cutoff whose texture alpha is below it are
    /// discarded before the depth test. Whole polygons ([`Primitives::Polygons`]) are drawn
    /// untextured. Triangles of blended materials ([`crate::Surface::opacity`]) are composited
    /// back to front over the opaque surfaces after them (see [`crate::Surface`]). Emission is
    /// added after lighting in every mode, and metallic-roughness maps change the Phong
    /// material per sample (see [`crate::Surface`]).
    pub fn render_textured(
        &mut self,
        camera: &Camera,
        lighting: &Lighting,
        meshes: &[DrawMesh<'_>],
        surfaces: &[Option<crate::Surface<'_>>],
        settings: &Settings,
        visibility: Option<&dyn Visibility>,
    ) -> Result<&Framebuffer, RasterError> {
        self.run(
            camera, lighting, meshes, surfaces, settings, visibility, false,
        )?;
        Ok(&self.frame)
    }

    /// Diagnostic: how many primitives cover each sample, ignoring depth and culling nothing
    /// that `settings` would draw. Row-major, `width * S` by `height * S` samples, row 0 on
    /// top. A closed, watertight mesh gives 1 at every sample inside it.
    pub fn sample_coverage(
        &mut self,
        camera: &Camera,
        meshes: &[DrawMesh<'_>],
        settings: &Settings,
    ) -> Result<&[u32], RasterError> {
        let lighting = Lighting::default();
        self.run(camera, &lighting, meshes, &[], settings, None, true)?;
        Ok(&self.counts)
    }

    /// Counts of the last frame.
    #[must_use]
    pub fn stats(&self) -> FrameStats {
        self.stats
    }

    /// Where the last frame's time went, stage by stage.
    #[must_use]
    pub fn stage_times(&self) -> StageTimes {
        self.times
    }

    /// The last frame.
    #[must_use]
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.frame
    }

    /// Runs the frame on a worker of the current rayon pool, so that the parallel stages do
    /// not each pay for waking the pool from outside.
    #[allow(clippy::too_many_arguments)]
    fn run<'m>(
        &mut self,
        camera: &Camera,
        lighting: &Lighting,
        meshes: &[DrawMesh<'m>],
        surfaces: &[Option<crate::Surface<'m>>],
        settings: &Settings,
        vis: Option<&dyn Visibility>,
        count: bool,
    ) -> Result<(), RasterError> {
        if rayon::current_thread_index().is_some() {
            self.run_frame(camera, lighting, meshes, surfaces, settings, vis, count)
        } else {
            rayon::scope(|_| {
                self.run_frame(camera, lighting, meshes, surfaces, settings, vis, count)
            })
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn run_frame<'m>(
        &mut self,
        camera: &Camera,
        lighting: &Lighting,
        meshes: &[DrawMesh<'m>],
        surfaces: &[Option<crate::Surface<'m>>],
        settings: &Settings,
        vis: Option<&dyn Visibility>,
        count: bool,
    ) -> Result<(), RasterError> {
        camera.validate()?;
        lighting.validate().map_err(RasterError::Lighting)?;
        let grid = self.grid(settings)?;
        let prims = validate_meshes(meshes, &mut self.uniform)?;
        validate_surfaces(meshes, surfaces)?;

        let aspect = settings.width as f32 / settings.height as f32;
        let vp = camera.view_projection(aspect);
        let view = Viewport::new(grid.ws as u32, grid.hs as u32);
        let shader = Shader {
            lighting,
            eye: camera.eye,
            vis,
        };
        let batch = vis.is_none();
        let mode = settings.shading;

        // Layout of the frame-wide buffers.
        self.info.clear();
        self.slots.clear();
        let (mut nv, mut np, mut nf, mut nc) = (0usize, 0usize, 0usize, 0usize);
        let (mut nclusters, mut nblocks) = (0usize, 0usize);
        for (m, mesh) in meshes.iter().enumerate() {
            let uniform = self.uniform[m];
            let corner = (!count
                && mode == ShadingMode::Gouraud
                && uniform.is_none()
                && matches!(mesh.primitives, Primitives::Triangles { .. }))
            .then_some(nc);
            let n = primitive_count(mesh);
            let cluster_base = (settings.cull_backfaces
                && mesh.clusters.is_some()
                && matches!(mesh.primitives, Primitives::Triangles { .. }))
            .then_some((nclusters, nblocks));
            if cluster_base.is_some() {
                nclusters += n.div_ceil(CLUSTER_TRIANGLES);
                nblocks += mesh.positions.len().div_ceil(VERTEX_BLOCK);
            }
            self.info.push(MeshInfo {
                vert_base: nv,
                prim_base: np as u32,
                face_base: nf,
                corner_base: corner,
                uniform,
                slot_base: self.slots.len() as u32,
                cluster_base,
            });
            self.slots.extend(
                mesh.materials
                    .iter()
                    .enumerate()
                    .map(|(i, &material)| Slot {
                        material,
                        key: (m as u32, i as u32),
                        tinted: mesh.colors.is_some(),
                    }),
            );
            if corner.is_some() {
                nc += n;
            }
            nv += mesh.positions.len();
            np += n;
            nf += mesh.face_normals.len();
        }
        debug_assert_eq!(np, prims);

        let t_start = Instant::now();
        // Clusters first: which may face the eye, and which vertices those use.
        self.facing.resize(nclusters, true);
        self.needed.resize_with(nblocks, || AtomicU8::new(0));
        self.needed.par_chunks(VERTEX_CHUNK).for_each(|c| {
            for u in c {
                u.store(0, Ordering::Relaxed);
            }
        });
        for (mesh, info) in meshes.iter().zip(&self.info) {
            let (Some((cb, bb)), Some(clusters), Primitives::Triangles { triangles, .. }) =
                (info.cluster_base, mesh.clusters, mesh.primitives)
            else {
                continue;
            };
            let needed = &self.needed[bb..bb + mesh.positions.len().div_ceil(VERTEX_BLOCK)];
            let eye = camera.eye;
            self.facing[cb..cb + clusters.len()]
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
        // Geometry stage: each vertex that the setup may read, transformed once.
        self.verts.resize(nv, ScreenVert::CLIP);
        let gouraud = !count && mode == ShadingMode::Gouraud;
        self.vert_colors
            .resize(if gouraud { nv } else { 0 }, Vec3A::ZERO);
        if gouraud {
            self.used.resize_with(nv, || AtomicU8::new(0));
            self.used.par_chunks(VERTEX_CHUNK).for_each(|c| {
                for u in c {
                    u.store(0, Ordering::Relaxed);
                }
            });
        }
        for (mesh, info) in meshes.iter().zip(&self.info) {
            let out = &mut self.verts[info.vert_base..info.vert_base + mesh.positions.len()];
            // Only the blocks that a cluster facing the eye uses: the setup reads no other.
            let needed = info.cluster_base.map(|(_, bb)| &self.needed[bb..]);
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
                            o.copy_from_slice(&view.screen4(&vp, p));
                        }
                        for (o, &p) in out4.into_remainder().iter_mut().zip(pos4.remainder()) {
                            *o = view.screen(Viewport::transform(&vp, p));
                        }
                    }
                });
        }
        // Gouraud with several materials: light each triangle corner with its own material.
        self.corner_colors.resize(nc, [Vec3::ZERO; 3]);
        for (mesh, info) in meshes.iter().zip(&self.info) {
            let (
                Some(base),
                Primitives::Triangles {
                    triangles,
                    source_face,
                },
            ) = (info.corner_base, mesh.primitives)
            else {
                continue;
            };
            let out = &mut self.corner_colors[base..base + triangles.len()];
            out.par_chunks_mut(VERTEX_CHUNK)
                .enumerate()
                .for_each(|(c, out)| {
                    for (i, o) in out.iter_mut().enumerate() {
                        let t = c * VERTEX_CHUNK + i;
                        let material = material_of(mesh, source_face[t] as usize);
                        for (k, &v) in triangles[t].iter().enumerate() {
                            // Out-of-range indices are reported by the setup stage.
                            let Some(&p) = mesh.positions.get(v as usize) else {
                                continue;
                            };
                            let v = v as usize;
                            let col = mesh.colors.map_or(Vec3::ONE, |c| c[v]);
                            o[k] = shader.shade(
                                &tinted(material, col),
                                p,
                                mesh.normals[v].normalize_or_zero(),
                            );
                        }
                    }
                });
        }
        let flat = !count && mode == ShadingMode::Flat;
        if flat {
            self.face_used.resize_with(nf, || AtomicU8::new(0));
            self.face_used.par_chunks(VERTEX_CHUNK).for_each(|c| {
                for u in c {
                    u.store(0, Ordering::Relaxed);
                }
            });
        }

        let t_geometry = Instant::now();
        // Setup and binning, in chunks of primitives.
        let threads = rayon::current_num_threads().max(1);
        let per_chunk = (prims / (threads * 4)).clamp(4096, 65536);
        let mut jobs = 0;
        let ntiles = grid.ntx * grid.nty;
        for (m, mesh) in meshes.iter().enumerate() {
            let n = primitive_count(mesh);
            let mut start = 0;
            while start < n {
                if self.chunks.len() <= jobs {
                    self.chunks.push(Chunk::default());
                }
                let ch = &mut self.chunks[jobs];
                ch.mesh = m;
                ch.start = start;
                ch.end = (start + per_chunk).min(n);
                ch.bins.resize_with(ntiles, Vec::new);
                ch.bins.truncate(ntiles);
                start = ch.end;
                jobs += 1;
            }
        }
        let frame = Frame {
            meshes,
            info: &self.info,
            settings,
            vp,
            view,
            grid,
            shader,
            verts: &self.verts,
            vert_colors: &self.vert_colors,
            corner_colors: &self.corner_colors,
            face_colors: &self.face_colors,
            batch,
            facing: &self.facing,
            used: gouraud.then_some(&self.used[..]),
            face_used: flat.then_some(&self.face_used[..]),
            surfaces,
            slots: &self.slots,
        };
        let chunks = &mut self.chunks[..jobs];
        chunks.par_iter_mut().for_each(|ch| setup_chunk(ch, &frame));
        let mut drawn = 0;
        for ch in chunks.iter_mut() {
            if let Some(e) = ch.error.take() {
                return Err(e);
            }
            drawn += ch.drawn;
        }
        self.blends.collect(chunks, &grid);

        let t_binning = Instant::now();
        // Flat: one colour per drawn source polygon, at its centroid with its face normal.
        self.face_colors.resize(
            if !count && mode == ShadingMode::Flat {
                nf
            } else {
                0
            },
            Vec3::ZERO,
        );
        if !count && mode == ShadingMode::Flat {
            for (mesh, info) in meshes.iter().zip(&self.info) {
                let nfm = mesh.face_normals.len();
                face_tints(mesh, &mut self.face_accum);
                let accum = &self.face_accum;
                let out = &mut self.face_colors[info.face_base..info.face_base + nfm];
                let used = &self.face_used[info.face_base..info.face_base + nfm];
                out.par_iter_mut().enumerate().for_each(|(f, o)| {
                    if used[f].load(Ordering::Relaxed) == 0 {
                        return;
                    }
                    let tint = accum.get(f).map_or(Vec3::ONE, |&(s, n)| {
                        if n == 0 { Vec3::ONE } else { s / n as f32 }
                    });
                    *o = shader.shade(
                        &tinted(material_of(mesh, f), tint),
                        mesh.face_centroids[f],
                        // Like vertex normals: unit, or zero (ambient only) when degenerate.
                        mesh.face_normals[f].normalize_or_zero(),
                    );
                });
            }
        }

        // Gouraud: each vertex of a drawn triangle lit once, with the mesh's one material.
        if gouraud {
            let used = &self.used;
            for (mesh, info) in meshes.iter().zip(&self.info) {
                if let Some(m) = info.uniform {
                    let material = &mesh.materials[m as usize];
                    let out = &mut self.vert_colors
                        [info.vert_base..info.vert_base + mesh.positions.len()];
                    out.par_chunks_mut(VERTEX_CHUNK)
                        .enumerate()
                        .for_each(|(c, out)| {
                            let base = c * VERTEX_CHUNK;
                            let len = out.len();
                            let mut put = |k: u32, c: Vec3A| out[k as usize] = c;
                            // The chunk's flags as one slice: the scan over the unused
                            // vertices (three in four of a 1M sphere's) is a load and a test.
                            let flags = &used[info.vert_base + base..][..len];
                            let lit = flags
                                .iter()
                                .enumerate()
                                .filter(|(_, u)| u.load(Ordering::Relaxed) != 0)
                                .map(|(i, _)| {
                                    let v = base + i;
                                    let col = mesh.colors.map_or(Vec3::ONE, |c| c[v]);
                                    (i as u32, mesh.positions[v], mesh.normals[v], col)
                                });
                            if !batch {
                                for (i, p, n, col) in lit {
                                    let m = tinted(material, col);
                                    put(i, shader.shade(&m, p, n.normalize_or_zero()).into());
                                }
                                return;
                            }
                            let mut pending = Pending::new(lighting, shader.eye, *material);
                            for point in lit {
                                pending.push(point, &mut put);
                            }
                            pending.flush(&mut put);
                        });
                }
            }
        }
        let frame = Frame {
            meshes,
            info: &self.info,
            settings,
            vp,
            view,
            grid,
            shader,
            verts: &self.verts,
            vert_colors: &self.vert_colors,
            corner_colors: &self.corner_colors,
            face_colors: &self.face_colors,
            batch,
            facing: &self.facing,
            used: None,
            face_used: None,
            surfaces,
            slots: &self.slots,
        };
        let chunks = &self.chunks[..jobs];

        let t_lighting = Instant::now();
        let raster_ns = AtomicU64::new(0);
        let shade_ns = AtomicU64::new(0);
        // Tiles: bands of tile rows in parallel, tiles of a band in order.
        if self.scratch.len() < threads {
            self.scratch
                .resize_with(threads, || Mutex::new(TileScratch::default()));
        }
        let scratch = &self.scratch;
        let shaded = AtomicUsize::new(0);
        let width = settings.width as usize;
        let s = settings.samples as usize;
        if count {
            let ws = grid.ws as usize;
            self.counts.clear();
            self.counts.resize(ws * grid.hs as usize, 0);
            self.counts
                .par_chunks_mut(ws * grid.th as usize)
                .enumerate()
                .with_max_len(1)
                .for_each(|(ty, out)| {
                    let mut guard = lock(scratch);
                    for tx in 0..grid.ntx {
                        let tile = grid.tile(tx, ty);
                        raster_tile(&mut guard, &frame, chunks, &tile, tx, ty, true);
                        let w = tile.width();
                        for (r, row) in guard.ids[..tile.len()].chunks_exact(w).enumerate() {
                            out[r * ws + tile.x0 as usize..][..w].copy_from_slice(row);
                        }
                    }
                });
        } else {
            self.frame.width = settings.width;
            self.frame.height = settings.height;
            self.frame
                .pixels
                .resize(width * settings.height as usize, [0.0; 4]);
            let bg = settings.background;
            let blends = &self.blends;
            // Bands of tile rows, the costliest first, handed to whichever thread is free (a
            // band in rayon's halving order could start last and leave the other thread idle
            // for most of its time). The image does not depend on the order.
            let cost = |ty: usize| {
                (0..grid.ntx)
                    .map(|tx| {
                        let t = ty * grid.ntx + tx;
                        let entries: usize = chunks.iter().map(|ch| ch.bins[t].len()).sum();
                        if entries == 0 {
                            0
                        } else {
                            entries + grid.tile(tx, ty).len() / 8
                        }
                    })
                    .sum::<usize>()
            };
            let mut bands: Vec<(usize, usize, &mut [[f32; 4]])> = self
                .frame
                .pixels
                .chunks_mut(width * grid.th_px)
                .enumerate()
                .map(|(ty, out)| (cost(ty), ty, out))
                .collect();
            bands.sort_unstable_by_key(|&(c, ty, _)| (std::cmp::Reverse(c), ty));
            bands.into_iter().par_bridge().for_each(|(_, ty, out)| {
                let mut guard = lock(scratch);
                let mut cache: [ShadeCache; CACHE_WAYS] = Default::default();
                let mut n = 0;
                let (mut r_ns, mut s_ns) = (0u64, 0u64);
                for tx in 0..grid.ntx {
                    let tile = grid.tile(tx, ty);
                    let t0 = Instant::now();
                    let t = ty * grid.ntx + tx;
                    if blends.is_empty() && chunks.iter().all(|ch| ch.bins[t].is_empty()) {
                        // Nothing binned: the resolve of an empty tile, without the passes.
                        background_tile(&tile, out, width, s, bg);
                        continue;
                    }
                    n += raster_tile(&mut guard, &frame, chunks, &tile, tx, ty, false);
                    let t1 = Instant::now();
                    if s == 1 && blends.is_empty() {
                        // Pass 2 streams the tile's pixels into the band as it shades them.
                        let pixels = shade::Pixels::new(&mut *out, width, &tile);
                        n += shade_tile(&mut guard, &frame, &tile, &mut cache, Some(pixels));
                    } else if blends.is_empty() {
                        n += shade_tile(&mut guard, &frame, &tile, &mut cache, None);
                        resolve_tile(&guard, &tile, out, width, s, bg);
                    } else {
                        n += shade_tile(&mut guard, &frame, &tile, &mut cache, None);
                        n += blend::blend_tile(&mut guard, &frame, blends, &tile, t, bg);
                        blend::resolve_tile(&guard, &tile, out, width, s);
                    }
                    let t2 = Instant::now();
                    r_ns += (t1 - t0).as_nanos() as u64;
                    s_ns += (t2 - t1).as_nanos() as u64;
                }
                // The band's streamed pixels reach memory before the task is seen to end.
                stream::fence();
                shaded.fetch_add(n, Ordering::Relaxed);
                raster_ns.fetch_add(r_ns, Ordering::Relaxed);
                shade_ns.fetch_add(s_ns, Ordering::Relaxed);
            });
        }
        // Every write path (spans, polygons, resolve) replaces non-finite colours: check it.
        debug_assert!(
            count || self.frame.pixels.iter().flatten().all(|v| v.is_finite()),
            "a non-finite value reached the framebuffer"
        );
        let t_end = Instant::now();
        let busy = |ns: &AtomicU64| Duration::from_nanos(ns.load(Ordering::Relaxed));
        self.times = StageTimes {
            geometry: t_geometry - t_start,
            binning: t_binning - t_geometry,
            lighting: t_lighting - t_binning,
            tiles: t_end - t_lighting,
            raster_busy: busy(&raster_ns),
            shading_busy: busy(&shade_ns),
        };
        self.stats = FrameStats {
            triangles_in: prims,
            triangles_drawn: drawn,
            samples_shaded: shaded.into_inner(),
        };
        Ok(())
    }

    fn grid(&self, settings: &Settings) -> Result<Grid, RasterError> {
        let (w, h, s) = (settings.width, settings.height, settings.samples);
        let ok = (1..=MAX_SIZE).contains(&w)
            && (1..=MAX_SIZE).contains(&h)
            && (1..=MAX_SAMPLES).contains(&s)
            && w * s <= MAX_SAMPLE_EXTENT
            && h * s <= MAX_SAMPLE_EXTENT;
        if !ok {
            return Err(RasterError::Size {
                width: w,
                height: h,
                samples: s,
            });
        }
        let (tw_px, th_px) = self.tile_px.unwrap_or_else(|| {
            let (w, h) = ((DEFAULT_TILE.0 / s).max(1), (DEFAULT_TILE.1 / s).max(1));
            (w.div_ceil(8) * 8, h)
        });
        let (ws, hs) = ((w * s) as i32, (h * s) as i32);
        let (tw, th) = ((tw_px * s) as i32, (th_px * s) as i32);
        Ok(Grid {
            ws,
            hs,

            th_px: th_px as usize,
            tw,
            th,
            ntx: (ws as usize).div_ceil(tw as usize),
            nty: (hs as usize).div_ceil(th as usize),
            shifts: ((tw as u32).is_power_of_two() && (th as u32).is_power_of_two())
                .then(|| (tw.trailing_zeros(), th.trailing_zeros())),
        })
    }
}

/// An empty tile's pixels: the background, alpha 0 (what the resolve gives when no sample
/// is covered).
fn background_tile(tile: &Tile, out: &mut [[f32; 4]], width: usize, ss: usize, bg: Vec3) {
    let (px0, px1) = (tile.x0 as usize / ss, tile.x1 as usize / ss);
    for py in 0..(tile.y1 - tile.y0) as usize / ss {
        stream::fill(
            &mut out[py * width + px0..py * width + px1],
            [bg.x, bg.y, bg.z, 0.0],
        );
    }
}

/// The scratch of the current rayon thread (uncontended: one task per thread at a time).
fn lock(scratch: &[Mutex<TileScratch>]) -> std::sync::MutexGuard<'_, TileScratch> {
    let i = rayon::current_thread_index().unwrap_or(0) % scratch.len();
    scratch[i]
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn primitive_count(mesh: &DrawMesh<'_>) -> usize {
    match mesh.primitives {
        Primitives::Triangles { triangles, .. } => triangles.len(),
        Primitives::Polygons { offsets, .. } => offsets.len().saturating_sub(1),
    }
}

/// One pass over a mesh's face materials: the largest index and, if every face has the same
/// one, that material. Both come from this one scan (a 1M-triangle mesh's indices are 4 MB,
/// read once a frame); each chunk's fold compiles to vector maxima and xors.
fn scan_face_materials(face_materials: &[u32]) -> (u32, Option<u32>) {
    let Some(&first) = face_materials.first() else {
        return (0, None);
    };
    let (max, differ) = face_materials
        .par_chunks(1 << 16)
        .map(|c| {
            c.iter().fold((0, 0), |(max, differ), &m| {
                (max.max(m), differ | (m ^ first))
            })
        })
        .reduce(|| (0, 0), |a, b| (a.0.max(b.0), a.1 | b.1));
    (max, (differ == 0).then_some(first))
}

/// Per face: the sum and count of its corners' vertex colours (empty without colours).
fn face_tints(mesh: &DrawMesh<'_>, accum: &mut Vec<(Vec3, u32)>) {
    accum.clear();
    let Some(colors) = mesh.colors else { return };
    accum.resize(mesh.face_normals.len(), (Vec3::ZERO, 0));
    let mut add = |f: usize, v: u32| {
        if let (Some(a), Some(&c)) = (accum.get_mut(f), colors.get(v as usize)) {
            a.0 += c;
            a.1 += 1;
        }
    };
    match mesh.primitives {
        Primitives::Triangles {
            triangles,
            source_face,
        } => {
            for (t, &f) in triangles.iter().zip(source_face) {
                for &v in t {
                    add(f as usize, v);
                }
            }
        }
        Primitives::Polygons { indices, offsets } => {
            for (f, w) in offsets.windows(2).enumerate() {
                if let Some(poly) = indices.get(w[0] as usize..w[1] as usize) {
                    for &v in poly {
                        add(f, v);
                    }
                }
            }
        }
    }
}

/// Length checks (O(1) per slice, O(faces) for the material indices); primitive indices are
/// checked where they are read, in the setup stage.
/// Fills `uniform` with each mesh's one material, if its faces share one.
fn validate_meshes(
    meshes: &[DrawMesh<'_>],
    uniform: &mut Vec<Option<u32>>,
) -> Result<usize, RasterError> {
    uniform.clear();
    let mut total = 0usize;
    for (m, mesh) in meshes.iter().enumerate() {
        let len = |what, expected, found| {
            if expected == found {
                Ok(())
            } else {
                Err(RasterError::Length {
                    mesh: m,
                    what,
                    expected,
                    found,
                })
            }
        };
        let nv = mesh.positions.len();
        len("normals", nv, mesh.normals.len())?;
        if let Some(c) = mesh.colors {
            len("colors", nv, c.len())?;
        }
        let nf = mesh.face_normals.len();
        len("face_centroids", nf, mesh.face_centroids.len())?;
        len("face_materials", nf, mesh.face_materials.len())?;
        match mesh.primitives {
            Primitives::Triangles {
                triangles,
                source_face,
            } => {
                len("source_face", triangles.len(), source_face.len())?;
                if let Some(c) = mesh.clusters {
                    len(
                        "clusters",
                        triangles.len().div_ceil(CLUSTER_TRIANGLES),
                        c.len(),
                    )?;
                }
            }
            Primitives::Polygons { offsets, .. } => {
                len("offsets", nf + 1, offsets.len())?;
            }
        }
        for (i, material) in mesh.materials.iter().enumerate() {
            material
                .validate()
                .map_err(|source| RasterError::Material {
                    mesh: m,
                    material: i,
                    source,
                })?;
        }
        let nm = mesh.materials.len();
        let too_big = |i: &u32| *i as usize >= nm;
        let (max, one) = scan_face_materials(mesh.face_materials);
        uniform.push(one);
        if !mesh.face_materials.is_empty()
            && max as usize >= nm
            && let Some(f) = mesh.face_materials.iter().position(too_big)
        {
            let bad = mesh.face_materials[f];
            return Err(RasterError::Index {
                mesh: m,
                what: "face material",
                element: f,
                index: u64::from(bad),
                len: nm,
            });
        }
        total += primitive_count(mesh);
    }
    if total >= (CLIPPED_BIT - 2) as usize {
        return Err(RasterError::TooManyPrimitives(total));
    }
    Ok(total)
}

/// Sample range `[k0, k1] x [j0, j1]` (inclusive, clamped to the image) of fixed-point bounds,
/// or `None` if no sample centre is inside.
#[inline]
fn sample_bounds(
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
fn bin(ch: &mut Chunk, grid: &Grid, b: (i32, i32, i32, i32), entry: u32) {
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
fn orient(a: (i32, i32), b: (i32, i32), c: (i32, i32)) -> i64 {
    (i64::from(b.0) - i64::from(a.0)) * (i64::from(c.1) - i64::from(a.1))
        - (i64::from(b.1) - i64::from(a.1)) * (i64::from(c.0) - i64::from(a.0))
}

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

/// The error of a triangle with a corner index out of range (its first such index).
#[cold]
fn index_error(mesh: usize, t: usize, tri: [u32; 3], nv: usize) -> RasterError {
    let bad = tri.into_iter().find(|&i| i as usize >= nv).unwrap_or(0);
    RasterError::Index {
        mesh,
        what: "triangle",
        element: t,
        index: u64::from(bad),
        len: nv,
    }
}

/// The triangles of one chunk: culled, clipped when a corner needs it, and binned (or handed
/// to the blend pass). One loop for every triangle of a cluster that may face the eye; what
/// is rare (clipping, blending, errors) is out of line, so that the loop keeps its values in
/// registers.
fn setup_triangles(
    ch: &mut Chunk,
    f: &Frame<'_, '_>,
    mesh: &DrawMesh<'_>,
    triangles: &[[u32; 3]],
    source_face: &[u32],
) -> Result<(), RasterError> {
    let info = f.info[ch.mesh];
    let nv = mesh.positions.len();
    let nf = mesh.face_normals.len();
    let verts = &f.verts[info.vert_base..info.vert_base + nv];
    let used = f.used.map(|u| &u[info.vert_base..info.vert_base + nv]);
    let cull = f.settings.cull_backfaces;
    let grid = f.grid;
    // Per material: blended (its triangles go to the blend pass, not to the bins).
    let opacity = f
        .surfaces
        .get(ch.mesh)
        .copied()
        .flatten()
        .map(|s| s.opacity)
        .filter(|o| o.iter().any(Option::is_some));
    let blended = |face: u32| {
        opacity.is_some_and(|o| {
            let mat = mesh.face_materials[face as usize] as usize;
            o.get(mat).is_some_and(Option::is_some)
        })
    };
    let facing = info
        .cluster_base
        .map(|(cb, _)| &f.facing[cb..cb + triangles.len().div_ceil(CLUSTER_TRIANGLES)]);
    let (triangles, source_face) = (&triangles[..ch.end], &source_face[..ch.end]);
    let mut drawn = 0;
    let mut next = ch.start;
    // The end of the current run: the rest of the chunk, or of the cluster `next` is in
    // (whether it may face the eye, as the vertex stage found, is looked up on entering it).
    let mut run_end = ch.start;
    while next < ch.end {
        if next >= run_end {
            run_end = ch.end;
            if let Some(facing) = facing {
                let k = next / CLUSTER_TRIANGLES;
                run_end = ((k + 1) * CLUSTER_TRIANGLES).min(ch.end);
                if !facing[k] {
                    next = run_end;
                    continue;
                }
            }
        }
        let t = next;
        next += 1;
        let (tri, face) = (triangles[t], source_face[t]);
        let (Some(&a), Some(&b), Some(&c)) = (
            verts.get(tri[0] as usize),
            verts.get(tri[1] as usize),
            verts.get(tri[2] as usize),
        ) else {
            return Err(index_error(ch.mesh, t, tri, nv));
        };
        if face as usize >= nf {
            return Err(RasterError::Index {
                mesh: ch.mesh,
                what: "source_face of triangle",
                element: t,
                index: u64::from(face),
                len: nf,
            });
        }
        let id = info.prim_base + t as u32;
        if a.needs_clip() || b.needs_clip() || c.needs_clip() {
            if clip_triangle(ch, f, mesh, tri, id, blended(face)) {
                mark_used(used, tri);
                mark_face(f, info.face_base + face as usize);
                drawn += 1;
            }
            continue;
        }
        // Front faces are counter-clockwise in NDC (y up), so clockwise in window space.
        let o = orient((a.x, a.y), (b.x, b.y), (c.x, c.y));
        if o == 0 || (cull && o > 0) {
            continue;
        }
        let Some(bounds) = sample_bounds(
            &grid,
            a.x.min(b.x).min(c.x),
            a.x.max(b.x).max(c.x),
            a.y.min(b.y).min(c.y),
            a.y.max(b.y).max(c.y),
        ) else {
            continue;
        };
        if blended(face) {
            blend_triangle(ch, f, mesh, verts, tri, id, bounds);
        } else {
            bin(ch, &grid, bounds, id);
        }
        mark_used(used, tri);
        mark_face(f, info.face_base + face as usize);
        drawn += 1;
    }
    ch.drawn += drawn;
    Ok(())
}

/// A blended triangle goes to the blend pass with its corners (of the mesh's `verts`) and
/// positions. (Its corners are loaded here: passed in, they were loaded for every triangle.)
#[cold]
#[inline(never)]
fn blend_triangle(
    ch: &mut Chunk,
    f: &Frame<'_, '_>,
    mesh: &DrawMesh<'_>,
    verts: &[ScreenVert],
    tri: [u32; 3],
    id: u32,
    bounds: (i32, i32, i32, i32),
) {
    let perspective = f.settings.interpolation == Interpolation::Perspective;
    let v = blend::corners(tri.map(|i| verts[i as usize]), perspective);
    let p = tri.map(|i| mesh.positions[i as usize]);
    ch.blend.push(blend::BlendTri::new(f, v, id, p, bounds));
}

/// Gouraud: the vertices of a drawn triangle (the mesh's flags) need their colours.
#[inline]
fn mark_used(used: Option<&[AtomicU8]>, tri: [u32; 3]) {
    if let Some(used) = used {
        for v in tri {
            if let Some(u) = used.get(v as usize) {
                u.store(1, Ordering::Relaxed);
            }
        }
    }
}

/// Flat: a drawn primitive's face needs its colour.
#[inline]
fn mark_face(f: &Frame<'_, '_>, face: usize) {
    if let Some(used) = f.face_used {
        used[face].store(1, Ordering::Relaxed);
    }
}

/// The slow path of a triangle with a vertex outside near/far or the guard band: clip in
/// homogeneous space, carrying the source barycentrics `(b1, b2)`, fan-triangulate, bin
/// (or, `blended`, hand the pieces to the blend pass). Returns whether anything was binned.
fn clip_triangle(
    ch: &mut Chunk,
    f: &Frame<'_, '_>,
    mesh: &DrawMesh<'_>,
    tri: [u32; 3],
    id: u32,
    blended: bool,
) -> bool {
    let c = tri.map(|i| Viewport::transform(&f.vp, mesh.positions[i as usize]));
    if !c.iter().all(|v| v.is_finite()) {
        return false;
    }
    let codes = c.map(|v| f.view.outcode(v));
    if codes[0] & codes[1] & codes[2] != 0 {
        return false;
    }
    ch.tri_in.clear();
    let bary = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    for (v, a) in c.iter().zip(bary) {
        ch.tri_in.push(ClipVert { c: *v, a });
    }
    f.view.clip(
        codes[0] | codes[1] | codes[2],
        &mut ch.tri_in,
        &mut ch.tri_tmp,
    );
    let perspective = f.settings.interpolation == Interpolation::Perspective;
    let mut sv = [SetupVert {
        x: 0,
        y: 0,
        a: Vec4::ZERO,
    }; 12];
    let n = ch.tri_in.len();
    if n < 3 || n > sv.len() {
        return false;
    }
    for (o, v) in sv.iter_mut().zip(&ch.tri_in) {
        let Some(s) = f.view.snap(v.c) else {
            return false;
        };
        let [b1, b2] = v.a;
        let a = if perspective {
            Vec4::new(s.z, b1 * s.q, b2 * s.q, s.q)
        } else {
            Vec4::new(s.z, b1, b2, 1.0)
        };
        *o = SetupVert { x: s.x, y: s.y, a };
    }
    let p = |v: &SetupVert| (v.x, v.y);
    let total: i64 = (1..n - 1)
        .map(|i| orient(p(&sv[0]), p(&sv[i]), p(&sv[i + 1])))
        .sum();
    if total == 0 || (f.settings.cull_backfaces && total > 0) {
        return false;
    }
    let mut any = false;
    for i in 1..n - 1 {
        let sub = [sv[0], sv[i], sv[i + 1]];
        let o = orient(p(&sub[0]), p(&sub[1]), p(&sub[2]));
        // Snapping can flip a sliver; it covers nothing worth keeping.
        if o == 0 || (o > 0) != (total > 0) {
            continue;
        }
        let xs = sub.map(|v| v.x);
        let ys = sub.map(|v| v.y);
        let Some(bounds) = sample_bounds(
            &f.grid,
            xs.into_iter().min().unwrap_or(0),
            xs.into_iter().max().unwrap_or(0),
            ys.into_iter().min().unwrap_or(0),
            ys.into_iter().max().unwrap_or(0),
        ) else {
            continue;
        };
        if blended {
            let p = tri.map(|i| mesh.positions[i as usize]);
            ch.blend.push(blend::BlendTri::new(f, sub, id, p, bounds));
        } else {
            let entry = CLIPPED_BIT | ch.clipped.len() as u32;
            ch.clipped.push((sub, id));
            bin(ch, &f.grid, bounds, entry);
        }
        any = true;
    }
    any
}

fn setup_polygons(
    ch: &mut Chunk,
    f: &Frame<'_, '_>,
    mesh: &DrawMesh<'_>,
    indices: &[u32],
    offsets: &[u32],
) -> Result<(), RasterError> {
    let info = f.info[ch.mesh];
    let nv = mesh.positions.len();
    let verts = &f.verts[info.vert_base..info.vert_base + nv];
    let mode = f.settings.shading;
    let perspective = f.settings.interpolation == Interpolation::Perspective;
    for i in ch.start..ch.end {
        let (lo, hi) = (offsets[i], offsets[i + 1]);
        if lo > hi || hi as usize > indices.len() {
            return Err(RasterError::Offsets {
                mesh: ch.mesh,
                polygon: i,
                start: lo,
                end: hi,
            });
        }
        let poly = &indices[lo as usize..hi as usize];
        if let Some(&bad) = poly.iter().find(|&&v| v as usize >= nv) {
            return Err(RasterError::Index {
                mesh: ch.mesh,
                what: "polygon",
                element: i,
                index: u64::from(bad),
                len: nv,
            });
        }
        if poly.len() < 3 {
            continue;
        }
        let material = material_of(mesh, i);
        ch.poly_in.clear();
        let mut code_or = 0;
        let mut code_and = u32::MAX;
        let mut finite = true;
        for &v in poly {
            let v = v as usize;
            let (p, n) = (mesh.positions[v], mesh.normals[v]);
            let col = mesh.colors.map_or(Vec3::ONE, |c| c[v]);
            // Lanes 0 and 1 are filled with z and q after projection.
            let a = match mode {
                ShadingMode::Flat => [Vec4::ZERO; 3],
                ShadingMode::Gouraud => {
                    let c = f
                        .shader
                        .shade(&tinted(material, col), p, n.normalize_or_zero());
                    [Vec4::ZERO, Vec4::ZERO, c.extend(0.0)]
                }
                ShadingMode::Phong => [
                    Vec4::new(0.0, 0.0, p.x, p.y),
                    Vec4::new(p.z, n.x, n.y, n.z),
                    col.extend(0.0),
                ],
            };
            let c = Viewport::transform(&f.vp, p);
            finite &= c.is_finite();
            if verts[v].needs_clip() {
                let code = f.view.outcode(c);
                code_or |= code;
                code_and &= code;
            } else {
                code_and = 0;
            }
            ch.poly_in.push(ClipVert { c, a });
        }
        if !finite || code_and != 0 {
            continue;
        }
        if code_or != 0 {
            f.view.clip(code_or, &mut ch.poly_in, &mut ch.poly_tmp);
        }
        let start = ch.pverts.len();
        let mut ok = true;
        for v in &ch.poly_in {
            let Some(s) = f.view.snap(v.c) else {
                ok = false;
                break;
            };
            let q = if perspective { s.q } else { 1.0 };
            let mut a = [v.a[0] * q, v.a[1] * q, v.a[2] * q];
            a[0].x = s.z;
            a[0].y = q;
            ch.pverts.push(PolyVert { x: s.x, y: s.y, a });
        }
        let pv = &ch.pverts[start..];
        if !ok || pv.len() < 3 {
            ch.pverts.truncate(start);
            continue;
        }
        // Shoelace sum in window space: negative for front faces (counter-clockwise in NDC).
        let area: i128 = (0..pv.len())
            .map(|k| {
                let (p, q) = (pv[k], pv[(k + 1) % pv.len()]);
                i128::from(p.x) * i128::from(q.y) - i128::from(q.x) * i128::from(p.y)
            })
            .sum();
        let bounds = pv
            .iter()
            .fold((i32::MAX, i32::MIN, i32::MAX, i32::MIN), |b, v| {
                (b.0.min(v.x), b.1.max(v.x), b.2.min(v.y), b.3.max(v.y))
            });
        let bounds = sample_bounds(&f.grid, bounds.0, bounds.1, bounds.2, bounds.3);
        let (Some(bounds), false) = (bounds, area == 0 || (f.settings.cull_backfaces && area > 0))
        else {
            ch.pverts.truncate(start);
            continue;
        };
        let entry = ch.polys.len() as u32;
        ch.polys.push(PolyRec {
            start: start as u32,
            len: (ch.pverts.len() - start) as u32,
            mesh: ch.mesh as u32,
            face: i as u32,
        });
        bin(ch, &f.grid, bounds, entry);
        mark_face(f, info.face_base + i);
        ch.drawn += 1;
    }
    Ok(())
}

/// Each surface matches its mesh: one uv (if textured) and vertex alpha (if any) per position,
/// one texture, cutoff, and opacity, emission and maps (if any) per material.
fn validate_surfaces(
    meshes: &[DrawMesh<'_>],
    surfaces: &[Option<crate::Surface<'_>>],
) -> Result<(), RasterError> {
    let len = |mesh, what, expected, found| {
        if expected == found {
            Ok(())
        } else {
            Err(RasterError::Length {
                mesh,
                what,
                expected,
                found,
            })
        }
    };
    if !surfaces.is_empty() {
        len(0, "surfaces", meshes.len(), surfaces.len())?;
    }
    for (m, (mesh, s)) in meshes.iter().zip(surfaces).enumerate() {
        if let Some(s) = s {
            // Without textures the coordinates are never read: they may be left out.
            let maps = (0..mesh.materials.len()).any(|k| s.maps_need_uvs(k));
            if !s.uvs.is_empty() || maps || s.textures.iter().any(Option::is_some) {
                len(m, "uvs", mesh.positions.len(), s.uvs.len())?;
            }
            len(m, "textures", mesh.materials.len(), s.textures.len())?;
            if !s.opacity.is_empty() {
                len(m, "opacity", mesh.materials.len(), s.opacity.len())?;
            }
            if !s.emissive.is_empty() {
                len(m, "emissive", mesh.materials.len(), s.emissive.len())?;
            }
            if !s.emissive_textures.is_empty() {
                len(
                    m,
                    "emissive_textures",
                    mesh.materials.len(),
                    s.emissive_textures.len(),
                )?;
            }
            if !s.metal_rough.is_empty() {
                len(m, "metal_rough", mesh.materials.len(), s.metal_rough.len())?;
            }
            if let Some(a) = s.vertex_alpha {
                len(m, "vertex_alpha", mesh.positions.len(), a.len())?;
            }
            len(
                m,
                "alpha_cutoff",
                mesh.materials.len(),
                s.alpha_cutoff.len(),
            )?;
        }
    }
    Ok(())
}

/// Scan-converts triangle `id` of mesh `m`, whose surface has alpha cutoffs: where its
/// material has a texture and a cutoff, a sample is kept only if the texture's alpha there
/// (filtered as for shading) is at least the cutoff.
#[allow(clippy::too_many_arguments)]
fn raster_masked(
    s: &mut TileScratch,
    f: &Frame<'_, '_>,
    tile: &Tile,
    v: &[SetupVert; 3],
    id: u32,
    count: bool,
    m: usize,
) -> usize {
    let (mesh, info) = (&f.meshes[m], f.info[m]);
    let (
        Some(Some(surface)),
        Primitives::Triangles {
            triangles,
            source_face,
        },
    ) = (f.surfaces.get(m), mesh.primitives)
    else {
        return raster_triangle(s, tile, v, id, count);
    };
    let t = (id - info.prim_base) as usize;
    let mat = mesh.face_materials[source_face[t] as usize] as usize;
    let cutoff = surface.alpha_cutoff[mat];
    let Some(tex) = surface.textures[mat].filter(|_| cutoff > 0.0) else {
        return raster_triangle(s, tile, v, id, count);
    };
    let tri = triangles[t];
    let uv = crate::texture::UvSetup::new(
        &f.vp,
        tri.map(|i| mesh.positions[i as usize]),
        tri.map(|i| surface.uvs[i as usize]),
        f.grid.ws as f32,
        f.grid.hs as f32,
        f.settings.interpolation == Interpolation::Perspective,
    );
    crate::raster::raster_triangle_with(s, tile, v, id, count, |_, a| {
        let (p, dx, dy) = uv.at(a);
        (tex.sample(p, dx, dy).w >= cutoff).then_some(a)
    })
}

/// Pass 1 of one tile: every binned primitive, in submission order.
/// Returns the number of samples shaded during scan conversion (polygons).
fn raster_tile(
    s: &mut TileScratch,
    f: &Frame<'_, '_>,
    chunks: &[Chunk],
    tile: &Tile,
    tx: usize,
    ty: usize,
    count: bool,
) -> usize {
    let t = ty * f.grid.ntx + tx;
    s.clear(tile.len(), count);
    let perspective = f.settings.interpolation == Interpolation::Perspective;
    let mut shaded = 0;
    // Written by forward Phong's samples while `s` is lent to the scan conversion.
    let mut gbuf = std::mem::take(&mut s.gbuf);
    for ch in chunks {
        let entries = &ch.bins[t];
        if entries.is_empty() {
            continue;
        }
        let mesh = &f.meshes[ch.mesh];
        let info = f.info[ch.mesh];
        match mesh.primitives {
            Primitives::Triangles {
                triangles,
                source_face,
            } => {
                // Untextured Gouraud is shaded here, forward: the corners' colours are read in
                // submission order, nearly sequential in memory, and a covered sample costs one
                // interpolation, instead of a fetch of its triangle in screen order in pass 2.
                let forward = !count
                    && f.settings.shading == ShadingMode::Gouraud
                    && f.surfaces.get(ch.mesh).is_none_or(Option::is_none);
                let masked = !count
                    && f.surfaces.get(ch.mesh).is_some_and(|s| {
                        s.is_some_and(|s| s.alpha_cutoff.iter().any(|&c| c > 0.0))
                    });
                // Untextured Phong interpolates its points here, forward, for the same reason:
                // pass 2 then reads them in screen order from the tile's G-buffer.
                let phong = !count
                    && f.settings.shading == ShadingMode::Phong
                    && f.surfaces.get(ch.mesh).is_none_or(Option::is_none)
                    && f.slots.len() < (FORWARD - GBUFFER) as usize;
                let kind = if forward {
                    FORWARD_GOURAUD
                } else if phong {
                    FORWARD_PHONG
                } else if masked {
                    MASKED
                } else {
                    DEFERRED
                };
                let run = Run {
                    f,
                    tile,
                    entries,
                    ch,
                    info,
                    triangles,
                    source_face,
                    count,
                };
                shaded += match (kind, perspective) {
                    (FORWARD_GOURAUD, true) => run.entries::<FORWARD_GOURAUD, true>(s, &mut gbuf),
                    (FORWARD_GOURAUD, false) => run.entries::<FORWARD_GOURAUD, false>(s, &mut gbuf),
                    (FORWARD_PHONG, true) => run.entries::<FORWARD_PHONG, true>(s, &mut gbuf),
                    (FORWARD_PHONG, false) => run.entries::<FORWARD_PHONG, false>(s, &mut gbuf),
                    (MASKED, true) => run.entries::<MASKED, true>(s, &mut gbuf),
                    (MASKED, false) => run.entries::<MASKED, false>(s, &mut gbuf),
                    (_, true) => run.entries::<DEFERRED, true>(s, &mut gbuf),
                    (_, false) => run.entries::<DEFERRED, false>(s, &mut gbuf),
                };
            }
            Primitives::Polygons { .. } => {
                for &e in entries {
                    let rec = ch.polys[e as usize];
                    let verts = &ch.pverts[rec.start as usize..(rec.start + rec.len) as usize];
                    shaded += polygon_into_tile(s, f, tile, &rec, verts, count);
                }
            }
        }
    }
    s.gbuf = gbuf;
    if count { 0 } else { shaded }
}

/// How pass 1 draws a chunk's triangles: [`Run::entries`] is compiled once for each, and for
/// each interpolation, so that the loop over a tile's entries keeps only what its kind needs
/// in registers.
const DEFERRED: u8 = 0;
/// Untextured Gouraud, shaded forward.
const FORWARD_GOURAUD: u8 = 1;
/// Untextured Phong, its small triangles' points interpolated forward into the G-buffer.
const FORWARD_PHONG: u8 = 2;
/// Materials with an alpha cutoff: the alpha test at each sample.
const MASKED: u8 = 3;

/// One chunk's triangles in one tile.
#[derive(Clone, Copy)]
struct Run<'r, 'f, 'm> {
    f: &'r Frame<'f, 'm>,
    tile: &'r Tile,
    /// The tile's bin of the chunk `ch`.
    entries: &'r [u32],
    ch: &'r Chunk,
    info: MeshInfo,
    triangles: &'m [[u32; 3]],
    source_face: &'m [u32],
    count: bool,
}

impl Run<'_, '_, '_> {
    /// Scan-converts the run's entries in the tile's bin, in submission order, as `KIND` draws
    /// them; returns the samples shaded forward.
    fn entries<const KIND: u8, const PERSPECTIVE: bool>(
        self,
        s: &mut TileScratch,
        gbuf: &mut GBuffer,
    ) -> usize {
        let Self {
            f,
            tile,
            entries,
            ch,
            info,
            triangles,
            source_face,
            count,
        } = self;
        let mut shaded = 0;
        for &e in entries {
            if e & CLIPPED_BIT != 0 {
                let (v, id) = &ch.clipped[(e & !CLIPPED_BIT) as usize];
                if KIND == FORWARD_PHONG && small(v) {
                    let t = (id - info.prim_base) as usize;
                    let (tri, face) = (triangles[t], source_face[t]);
                    let g = &mut *gbuf;
                    let id = shade::ForwardPhong::id(f, ch.mesh, face);
                    raster_triangle_lazy(s, tile, *v, id, false, move || {
                        let fp = shade::ForwardPhong::new(f, ch.mesh, tri);
                        move |i, a| {
                            fp.write(g, i, a);
                            Some(a)
                        }
                    });
                } else if KIND == MASKED {
                    raster_masked(s, f, tile, v, *id, count, ch.mesh);
                } else {
                    raster_triangle(s, tile, v, *id, count);
                }
                continue;
            }
            let tri = triangles[(e - info.prim_base) as usize];
            let [a, b, c] = crate::map3(tri, |i| f.verts[info.vert_base + i as usize]);
            // `v` stays in registers: it goes by value to the hot paths and as a copy
            // (`&{ v }`) to the cold ones. With its address taken it lived on the stack,
            // and its `(x, y)` came back as one 8-byte load of two 4-byte stores, a
            // failed store forward on every entry (pass 1 of the 1M sphere: 15 %).
            let q = if PERSPECTIVE {
                [a.q, b.q, c.q]
            } else {
                [1.0; 3]
            };
            let v = [
                SetupVert {
                    x: a.x,
                    y: a.y,
                    a: Vec4::new(a.z, 0.0, 0.0, q[0]),
                },
                SetupVert {
                    x: b.x,
                    y: b.y,
                    a: Vec4::new(b.z, q[1], 0.0, q[1]),
                },
                SetupVert {
                    x: c.x,
                    y: c.y,
                    a: Vec4::new(c.z, 0.0, q[2], q[2]),
                },
            ];
            if KIND == FORWARD_PHONG && small(&v) {
                let face = source_face[(e - info.prim_base) as usize];
                let g = &mut *gbuf;
                let id = shade::ForwardPhong::id(f, ch.mesh, face);
                raster_triangle_lazy(s, tile, v, id, false, move || {
                    let fp = shade::ForwardPhong::new(f, ch.mesh, tri);
                    move |i, a| {
                        fp.write(g, i, a);
                        Some(a)
                    }
                });
            } else if KIND == FORWARD_GOURAUD {
                let t = (e - info.prim_base) as usize;
                let done = &mut shaded;
                raster_triangle_lazy(s, tile, v, FORWARD, false, move || {
                    let c = shade::corner_colors(f, info, t, tri);
                    move |_, a| {
                        *done += 1;
                        Some(shade::gouraud_sample(&c, a))
                    }
                });
            } else if KIND == MASKED {
                raster_masked(s, f, tile, &{ v }, e, count, ch.mesh);
            } else {
                raster_triangle(s, tile, &{ v }, e, count);
            }
        }
        shaded
    }
}

/// Forward Phong pays per covered sample in pass 1 what the deferred path saves on a fetch of
/// the triangle in pass 2; triangles with more samples than this a side stay deferred, where
/// groups of four samples of one triangle are interpolated with one SIMD operation per quantity.
const FORWARD_EXTENT: i32 = 8;

/// Whether a triangle's bounding box is at most [`FORWARD_EXTENT`] samples a side.
#[inline]
fn small(v: &[SetupVert; 3]) -> bool {
    let extent =
        |c: [i32; 3]| i64::from(c[0].max(c[1]).max(c[2])) - i64::from(c[0].min(c[1]).min(c[2]));
    let limit = i64::from(FORWARD_EXTENT) * crate::clip::SUB;
    extent(crate::map3(*v, |p| p.x)) <= limit && extent(crate::map3(*v, |p| p.y)) <= limit
}

fn polygon_into_tile(
    s: &mut TileScratch,
    f: &Frame<'_, '_>,
    tile: &Tile,
    rec: &PolyRec,
    verts: &[PolyVert],
    count: bool,
) -> usize {
    let mesh = &f.meshes[rec.mesh as usize];
    let face = rec.face as usize;
    let mode = f.settings.shading;
    let flat = f
        .face_colors
        .get(f.info[rec.mesh as usize].face_base + face)
        .copied();
    let material = material_of(mesh, face);
    let shader = f.shader;
    // Untextured: the emissive colour alone.
    let emission = f
        .surfaces
        .get(rec.mesh as usize)
        .copied()
        .flatten()
        .map_or(Vec3::ZERO, |s| {
            s.emissive_of(mesh.face_materials[face] as usize)
        });
    raster_polygon(s, tile, verts, count, |a| {
        let inv_q = 1.0 / a[0].y;
        emission
            + match mode {
                ShadingMode::Flat => flat.unwrap_or(Vec3::ZERO),
                ShadingMode::Gouraud => a[2].truncate() * inv_q,
                ShadingMode::Phong => {
                    let p = Vec3::new(a[0].z, a[0].w, a[1].x) * inv_q;
                    let n = (Vec3::new(a[1].y, a[1].z, a[1].w) * inv_q).normalize_or_zero();
                    let col = a[2].truncate() * inv_q;
                    shader.shade(&tinted(material, col), p, n)
                }
            }
    })
}

#[cfg(test)]
mod tests {
    use super::scan_face_materials;

    /// The largest index and the shared one, with the odd face in any of several chunks.
    #[test]
    fn face_materials_scanned_once() {
        assert_eq!(scan_face_materials(&[]), (0, None));
        assert_eq!(scan_face_materials(&[0]), (0, Some(0)));
        let n = 3 << 16;
        let mut m = vec![2u32; n];
        assert_eq!(scan_face_materials(&m), (2, Some(2)));
        for at in [0, 1, (1 << 16) - 1, 1 << 16, n / 2, n - 1] {
            m[at] = 7;
            assert_eq!(scan_face_materials(&m), (7, None), "7 at {at}");
            m[at] = 1;
            assert_eq!(scan_face_materials(&m), (2, None), "1 at {at}");
            m[at] = 2;
        }
    }
}
