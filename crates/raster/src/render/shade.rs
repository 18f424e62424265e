//! Pass 2 of a tile: the colour of every visible sample, then the resolve.
//!
//! This is the one place where a deferred sample becomes a colour: [`ShadeCache::load`] fetches
//! the source triangle's vertex data when the sample's primitive id changes,
//! [`ShadeCache::weights`] turns the stored `(b1/w, b2/w, 1/w)` into barycentrics, and
//! [`shade_tile`] interpolates the attributes and evaluates the model (Phong: eight samples at
//! a time, a tile's batches in one call to [`Lighting::shade_batches`]). Small untextured Phong triangles interpolate
//! their points already in pass 1 ([`ForwardPhong`], into the tile's [`GBuffer`]); pass 2
//! reads those with the same bits as its own interpolation would give.
//!
//! Texture lookups plug in here: `uv = b0 uv0 + b1 uv1 + b2 uv2` from the source triangle's
//! vertices (fetched in [`ShadeCache::load`] next to the normals), with the screen-space
//! derivatives taken from the neighbouring samples of the same row and column in the tile (or
//! from the triangle's plane equations of `b / w` and `1 / w`), and the texel multiplying the
//! tint handed to [`PointBatch::set`].

use glam::{Mat4, Vec3, Vec3A, Vec4};
use illum_lighting::{LANES, Lanes, Lighting, Material, MaterialBatch, PointBatch};

use crate::texture::{GB, RGB, UvAt, UvSetup, sample_each};

use super::{Frame, tinted};
use crate::raster::{EMPTY, FORWARD, GBUFFER, GBuffer, Tile, TileScratch};
use crate::{Primitives, ShadingMode, Texture, map3, map4};

/// The source triangle of the last deferred sample, fetched once for the samples that follow.
// Independent flags of one entry, each tested on its own in the hot loop.
#[allow(clippy::struct_excessive_bools)]
#[derive(Default)]
pub(super) struct ShadeCache {
    id: u32,
    valid: bool,
    p: [Vec3A; 3],
    n: [Vec3A; 3],
    c: [Vec3A; 3],
    material: Material,
    /// Which material `material` is: `(mesh, index)`, so a batch knows when it changes.
    material_key: (u32, u32),
    /// Whether the mesh has vertex colours (without them the material is used as it is).
    tinted: bool,
    flat: Vec3,
    /// Whether the triangle's material has a texture or maps: `(mesh, material)` names it.
    textured: bool,
    /// Whether the material has an emission or a metallic-roughness map (shaded per sample,
    /// never batched).
    mapped: bool,
    tex_key: (u32, u32),
    uv: UvSetup,
    /// Gouraud with a texture: the corners' specular parts (`c` holds ambient + diffuse).
    spec: [Vec3A; 3],
    /// `p`, `n` and `c` with each component in all four lanes, for [`lerp3x4`].
    p4: Splat,
    n4: Splat,
    c4: Splat,
}

/// The channels shading reads of [`ShadeCache::textures`]: the colour and emission without
/// alpha (alpha only masks and blends, which read their own), roughness and metallic.
const TEXEL_CHANNELS: [crate::texture::Channels; 3] = [RGB, RGB, GB];

/// A texel's RGB, white where there is no texture.
#[inline]
fn rgb(texel: Option<Vec4>) -> Vec3 {
    texel.map_or(Vec3::ONE, Vec4::truncate)
}

/// A triangle's [`edges`] with each component splat into four lanes: `[edge][component]`.
type Splat = [[Vec4; 3]; 3];

/// [`edges`] values splat for [`lerp3x4`].
#[inline]
fn splat(e: &[Vec3A; 3]) -> Splat {
    map3(*e, |v| map3([v.x, v.y, v.z], Vec4::splat))
}

impl ShadeCache {
    /// Fetches what the shading mode needs of deferred primitive `id`.
    fn load(&mut self, f: &Frame<'_, '_>, id: u32) {
        let SourceTriangle {
            mesh: m,
            index: t,
            corners: tri,
            face,
        } = SourceTriangle::of(f, id);
        let (mesh, info) = (&f.meshes[m], f.info[m]);
        self.load_texture(f, m, face, tri);
        match f.settings.shading {
            ShadingMode::Gouraud if self.textured => {
                // The corners lit twice: ambient + diffuse (the texture's part) and specular.
                let material = mesh.materials[self.tex_key.1 as usize];
                for (k, &v) in tri.iter().enumerate() {
                    let v = v as usize;
                    let col = mesh.colors.map_or(Vec3::ONE, |c| c[v]);
                    let m = tinted(&material, col);
                    let (p, n) = (mesh.positions[v], mesh.normals[v].normalize_or_zero());
                    let diffuse = Material {
                        ks: Vec3::ZERO,
                        ..m
                    };
                    let specular = Material {
                        ka: Vec3::ZERO,
                        kd: Vec3::ZERO,
                        ..m
                    };
                    self.c[k] = f.shader.shade(&diffuse, p, n).into();
                    self.spec[k] = f.shader.shade(&specular, p, n).into();
                }
                self.c = edges(self.c);
                self.spec = edges(self.spec);
            }
            ShadingMode::Flat => {
                self.flat = f.face_colors[info.face_base + face];
            }
            ShadingMode::Gouraud => {
                self.c = corner_colors(f, info, t, tri);
                self.c4 = splat(&self.c);
            }
            ShadingMode::Phong => {
                self.p = edges(map3(tri, |v| mesh.positions[v as usize].into()));
                self.n = edges(map3(tri, |v| mesh.normals[v as usize].into()));
                self.p4 = splat(&self.p);
                self.n4 = splat(&self.n);
                self.tinted = mesh.colors.is_some();
                if let Some(colors) = mesh.colors {
                    self.c = edges(map3(tri, |v| colors[v as usize].into()));
                    self.c4 = splat(&self.c);
                }
                let index = info.material(mesh, face);
                let key = (m as u32, index);
                if !self.valid || key != self.material_key {
                    self.material = mesh.materials[index as usize];
                    self.material_key = key;
                }
            }
        }
        self.id = id;
        self.valid = true;
    }

    /// Sets up the texture and maps of triangle `tri` (of source polygon `face`) of mesh `m`,
    /// when its material has them.
    fn load_texture(&mut self, f: &Frame<'_, '_>, m: usize, face: usize, tri: [u32; 3]) {
        self.textured = false;
        self.mapped = false;
        let Some(Some(surface)) = f.surfaces.get(m) else {
            return;
        };
        let mesh = &f.meshes[m];
        let mat = mesh.face_materials[face];
        self.mapped = surface.has_maps(mat as usize);
        if surface.textures[mat as usize].is_none() && !self.mapped {
            return;
        }
        // An emissive colour without textures needs no coordinates (they may be absent).
        self.uv = if surface.uvs.is_empty() {
            UvSetup::default()
        } else {
            UvSetup::new(
                &f.vp,
                tri.map(|v| mesh.positions[v as usize]),
                tri.map(|v| surface.uvs[v as usize]),
                f.grid.ws as f32,
                f.grid.hs as f32,
                f.settings.interpolation == crate::Interpolation::Perspective,
            )
        };
        self.textured = true;
        self.tex_key = (m as u32, mat);
    }

    /// A sample's texture coordinates and their derivatives, once for its texture and maps
    /// (zero when untextured, where nothing reads them).
    #[inline]
    fn uv_at(&self, a: Vec4) -> UvAt {
        if self.textured {
            self.uv.at(a)
        } else {
            UvAt::default()
        }
    }

    /// The textures a textured sample reads: its material's texture, and a mapped material's
    /// emissive and (Phong) metallic-roughness textures, each `None` where there is none.
    #[inline]
    fn textures<'m>(&self, f: &Frame<'_, 'm>) -> [Option<&'m Texture>; 3] {
        let Some(surface) = f.surfaces[self.tex_key.0 as usize].as_ref() else {
            return [None; 3];
        };
        let mat = self.tex_key.1 as usize;
        let (emissive, metal_rough) = if self.mapped {
            let mr = match f.settings.shading {
                ShadingMode::Phong => surface.metal_rough_of(mat).map(|mr| mr.texture),
                _ => None,
            };
            (surface.emission_texture(mat), mr)
        } else {
            (None, None)
        };
        [surface.textures[mat], emissive, metal_rough]
    }

    /// The texels of [`ShadeCache::textures`] at a sample with coordinates `uvd`, read
    /// together ([`sample_each`]).
    #[inline]
    fn texels(&self, f: &Frame<'_, '_>, uvd: UvAt) -> [Option<Vec4>; 3] {
        let [texels] = sample_each(self.textures(f), TEXEL_CHANNELS, &[uvd]);
        texels
    }

    /// Makes this entry hold primitive `id`.
    #[inline]
    fn ensure(&mut self, f: &Frame<'_, '_>, id: u32) {
        if !self.valid || self.id != id {
            self.load(f, id);
        }
    }

    /// The barycentrics `(b1, b2)` of a sample: `b1 = (b1/w) / (1/w)`, `b2` likewise.
    #[inline]
    fn weights(&mut self, f: &Frame<'_, '_>, id: u32, a: Vec4) -> (f32, f32) {
        self.ensure(f, id);
        let inv_q = 1.0 / a.w;
        (a.y * inv_q, a.z * inv_q)
    }

    /// Phong's interpolated point of the loaded triangle at barycentrics `(b1, b2)`:
    /// `p = sum b_i p_i`, `n = sum b_i N_i` (not yet renormalized) and the tint
    /// `c = sum b_i c_i` (1 without vertex colours) times the texture's colour `t`.
    // Not inlined, this costs a call per sample in the hottest loop.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn point_with(&self, t: Vec3, b1: f32, b2: f32) -> (Vec3A, Vec3A, Vec3) {
        let p = lerp3(&self.p, b1, b2);
        let n = lerp3(&self.n, b1, b2);
        if !self.tinted {
            return (p, n, t);
        }
        (p, n, Vec3::from(lerp3(&self.c, b1, b2)) * t)
    }

    /// Pass 2 for one sample without the batch: the shading mode's colour.
    #[inline]
    fn shade(&mut self, f: &Frame<'_, '_>, id: u32, a: Vec4) -> Vec3 {
        match f.settings.shading {
            ShadingMode::Flat => {
                self.weights(f, id, a);
                if !self.textured {
                    return self.flat;
                }
                let texels = self.texels(f, self.uv_at(a));
                let c = self.flat * rgb(texels[0]);
                if self.mapped {
                    c + maps(f, self.tex_key, texels, Vec3::ONE).0
                } else {
                    c
                }
            }
            ShadingMode::Gouraud => {
                let (b1, b2) = self.weights(f, id, a);
                let c = Vec3::from(lerp3(&self.c, b1, b2));
                if !self.textured {
                    return c;
                }
                let s = lerp3(&self.spec, b1, b2);
                let texels = self.texels(f, self.uv_at(a));
                let c = c * rgb(texels[0]) + Vec3::from(s);
                if self.mapped {
                    c + maps(f, self.tex_key, texels, Vec3::ONE).0
                } else {
                    c
                }
            }
            ShadingMode::Phong => {
                let (b1, b2) = self.weights(f, id, a);
                let texels = if self.textured {
                    self.texels(f, self.uv_at(a))
                } else {
                    [None; 3]
                };
                let (p, n, c) = self.point_with(rgb(texels[0]), b1, b2);
                let (e, mapped) = if self.mapped {
                    maps(f, self.tex_key, texels, c)
                } else {
                    (Vec3::ZERO, None)
                };
                let m = match mapped {
                    Some(m) => m,
                    None if self.tinted || self.textured => tinted(&self.material, c),
                    None => self.material,
                };
                f.shader
                    .shade(&m, p.into(), Vec3::from(n).normalize_or_zero())
                    + e
            }
        }
    }
}

/// Where primitive `id` of the frame comes from: its mesh, its index there, its corners and
/// its source polygon.
#[derive(Clone, Copy, Debug)]
pub(super) struct SourceTriangle {
    pub mesh: usize,
    pub index: usize,
    pub corners: [u32; 3],
    pub face: usize,
}

impl SourceTriangle {
    /// The triangle behind a deferred or blended primitive id (always a triangle: whole
    /// polygons are shaded during scan conversion).
    #[inline]
    pub(super) fn of(f: &Frame<'_, '_>, id: u32) -> Self {
        let m = if f.info.len() == 1 {
            0
        } else {
            f.info.partition_point(|i| i.prim_base <= id) - 1
        };
        let t = (id - f.info[m].prim_base) as usize;
        let Primitives::Triangles {
            triangles,
            source_face,
        } = f.meshes[m].primitives
        else {
            unreachable!("deferred and blended primitives are triangles");
        };
        Self {
            mesh: m,
            index: t,
            corners: triangles[t],
            face: source_face[t] as usize,
        }
    }
}

/// Gouraud: the lit colours of triangle `t`'s corners (of the frame's vertices, or of its own
/// corners in a mesh of several materials), in [`edges`] form.
#[inline]
pub(super) fn corner_colors(
    f: &Frame<'_, '_>,
    info: super::MeshInfo,
    t: usize,
    tri: [u32; 3],
) -> [Vec3A; 3] {
    // Widened in each branch: one `[Vec3; 3]` for both went through the stack, and its
    // 16-byte loads spanned two 12-byte stores (a failed store forward every triangle).
    edges(match info.corner_base {
        Some(base) => map3(f.corner_colors[base + t], Vec3A::from),
        None => map3(tri, |v| f.vert_colors[info.vert_base + v as usize]),
    })
}

/// Gouraud at a sample, forward: `(z, c)` with `c = sum b_i c_i` from `a = (z, b1/w, b2/w,
/// 1/w)`, the same operations as the deferred path's, so both give the same bits.
#[inline]
pub(super) fn gouraud_sample(c: &[Vec3A; 3], a: Vec4) -> Vec4 {
    let inv_q = 1.0 / a.w;
    let v = lerp3(c, a.y * inv_q, a.z * inv_q);
    Vec4::new(a.x, v.x, v.y, v.z)
}

/// Forward Phong's triangle in pass 1: its corners' positions, normals and colours in
/// [`edges`] form, interpolated into the tile's G-buffer at each sample that passes the depth
/// test with the operations of the deferred path ([`ShadeCache::point_with`]), so that both
/// give the same bits.
pub(super) struct ForwardPhong {
    p: [Vec4; 3],
    n: [Vec4; 3],
    c: Option<[Vec4; 3]>,
}

/// [`edges`] of three points as vectors with `w` = 0 (the same operations on `x`, `y`, `z`,
/// so the same bits as in `Vec3A`).
#[inline]
fn edges4(v: [Vec3; 3]) -> [Vec4; 3] {
    edges(map3(v, |v| v.extend(0.0)))
}

impl ForwardPhong {
    /// A triangle of mesh `m` with corners `tri`.
    // Once per small triangle in pass 1; as a call its corners went through memory.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    pub(super) fn new(f: &Frame<'_, '_>, m: usize, tri: [u32; 3]) -> Self {
        let mesh = &f.meshes[m];
        Self {
            p: edges4(map3(tri, |v| mesh.positions[v as usize])),
            n: edges4(map3(tri, |v| mesh.normals[v as usize])),
            c: mesh.colors.map(|c| edges4(map3(tri, |v| c[v as usize]))),
        }
    }

    /// The sample id of source polygon `face` of mesh `m`: [`GBUFFER`] plus its material's
    /// slot.
    #[inline]
    pub(super) fn id(f: &Frame<'_, '_>, m: usize, face: u32) -> u32 {
        let info = f.info[m];
        GBUFFER + info.slot_base + info.material(&f.meshes[m], face as usize)
    }

    /// Writes the point at sample `i`, `a = (z, b1/w, b2/w, 1/w)`, into `g`.
    // Called per covered sample inside the scan conversion's innermost loop.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    pub(super) fn write(&self, g: &mut GBuffer, i: usize, a: Vec4) {
        let inv_q = 1.0 / a.w;
        let (b1, b2) = (a.y * inv_q, a.z * inv_q);
        let lerp = |e: &[Vec4; 3]| e[0] + e[1] * b1 + e[2] * b2;
        g.p[i] = lerp(&self.p);
        g.n[i] = lerp(&self.n);
        if let Some(col) = &self.c {
            g.t[i] = lerp(col);
        }
    }
}

/// Pass 2 for one forward Phong sample (id `id`, at `k` in the tile) without the batch.
#[inline]
fn shade_gbuffer(f: &Frame<'_, '_>, g: &GBuffer, id: u32, k: usize) -> Vec3 {
    let slot = &f.slots[(id - GBUFFER) as usize];
    let at = |v: &[Vec4]| v[k].truncate();
    let m = if slot.tinted {
        tinted(&slot.material, at(&g.t))
    } else {
        slot.material
    };
    f.shader.shade(&m, at(&g.p), at(&g.n).normalize_or_zero())
}

/// The material slot of a group whose visible samples are all forward Phong samples of one
/// material.
#[inline]
fn gbuffer_slot(gid: &[u32; GROUP]) -> Option<usize> {
    let id = *gid.iter().find(|&&i| i != EMPTY)?;
    ((GBUFFER..FORWARD).contains(&id) && gid.iter().all(|&i| i == id || i == EMPTY))
        .then(|| (id - GBUFFER) as usize)
}

/// A triangle's corner values as `[v0, v1 - v0, v2 - v0]`, the form [`lerp3`] interpolates.
#[inline]
fn edges<V: Copy + std::ops::Sub<Output = V>>(v: [V; 3]) -> [V; 3] {
    [v[0], v[1] - v[0], v[2] - v[0]]
}

/// Linear interpolation over a triangle in the barycentrics `(b1, b2)`:
/// `v = v0 + b1 (v1 - v0) + b2 (v2 - v0)`, which is `b0 v0 + b1 v1 + b2 v2` with
/// `b0 = 1 - b1 - b2` (two multiplies per component instead of three), `e` from [`edges`].
#[inline]
fn lerp3(e: &[Vec3A; 3], b1: f32, b2: f32) -> Vec3A {
    e[0] + e[1] * b1 + e[2] * b2
}

/// Batches that [`Pending`] fills before it shades them, in one call.
const PENDING_BATCHES: usize = 16;

/// Up to [`PENDING_BATCHES`] batches of [`LANES`] points of one material waiting for
/// [`Lighting::shade_batches`], and the samples (or vertices) their colours go to.
pub(super) struct Pending<'l> {
    lighting: &'l Lighting,
    eye: Vec3,
    len: usize,
    slot: [[u32; LANES]; PENDING_BATCHES],
    points: [PointBatch; PENDING_BATCHES],
    colors: [[Lanes; 3]; PENDING_BATCHES],
    material: Material,
}

impl<'l> Pending<'l> {
    /// Nothing pending yet, for points of `material` lit by `lighting` and seen from `eye`.
    pub(super) fn new(lighting: &'l Lighting, eye: Vec3, material: Material) -> Self {
        Self {
            lighting,
            eye,
            len: 0,
            slot: [[0; LANES]; PENDING_BATCHES],
            points: [PointBatch::default(); PENDING_BATCHES],
            colors: [[[0.0; LANES]; 3]; PENDING_BATCHES],
            material,
        }
    }

    /// Adds a point; shades and hands out the batches (`out(slot, colour)`) when they are
    /// full.
    #[inline]
    pub(super) fn push(
        &mut self,
        (slot, p, n, tint): (u32, Vec3, Vec3, Vec3),
        out: &mut impl FnMut(u32, Vec3A),
    ) {
        let (b, i) = (self.len / LANES, self.len % LANES);
        self.points[b].set(i, p, n, tint);
        self.slot[b][i] = slot;
        self.len += 1;
        if self.len == LANES * PENDING_BATCHES {
            self.flush(out);
        }
    }

    /// Shades what is pending; a non-finite colour (from non-finite input) becomes black.
    pub(super) fn flush(&mut self, out: &mut impl FnMut(u32, Vec3A)) {
        if self.len == 0 {
            return;
        }
        let nb = self.len.div_ceil(LANES);
        // Unused lanes of the last batch repeat its lane 0 so that they compute finite values.
        let last = &mut self.points[nb - 1];
        for i in (self.len - (nb - 1) * LANES)..LANES {
            for c in 0..3 {
                last.p[c][i] = last.p[c][0];
                last.n[c][i] = last.n[c][0];
            }
        }
        let material = &self.material;
        self.lighting.shade_batches(
            self.eye,
            &self.points[..nb],
            |p| (material, p),
            &mut self.colors[..nb],
        );
        // Four lanes at a time, transposed to one vector a point (lane by lane, the colour
        // took 37 instructions a vertex).
        for (k, slot) in self.slot.as_flattened()[..self.len]
            .chunks(GROUP)
            .enumerate()
        {
            let (b, lane) = (k * GROUP / LANES, k * GROUP % LANES);
            let c = map3([0, 1, 2], |ch| {
                Vec4::from_slice(&self.colors[b][ch][lane..lane + GROUP])
            });
            let finite = c[0].is_finite_mask() & c[1].is_finite_mask() & c[2].is_finite_mask();
            let c = c.map(|c| Vec4::select(finite, c, Vec4::ZERO));
            let t = transpose4([c[0], c[1], c[2], Vec4::ZERO]);
            for (&slot, v) in slot.iter().zip([t.x_axis, t.y_axis, t.z_axis, t.w_axis]) {
                out(slot, Vec3A::from_vec4(v));
            }
        }
        self.len = 0;
    }
}

/// Source triangles kept at once, direct-mapped by id: neighbouring samples of a fine mesh
/// alternate between the two triangles of a quad (and the next quad's), which one entry
/// would reload at every sample.
pub(super) const CACHE_WAYS: usize = 16;

/// Samples per group: four neighbours in a row, gathered and stored with one SIMD operation
/// per quantity when they show the same triangle.
const GROUP: usize = 4;

/// Two groups of [`GROUP`] Phong points of one material (lanes `0..4` and `4..8` of
/// `points`) and where the groups start in the tile.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Gathered {
    points: PointBatch,
    start: [u32; 2],
    groups: usize,
    material: Material,
    key: (u32, u32),
    /// Whether the material `key` names has a texture: its texels, read when the batch is
    /// shaded (eight points at once, at the batch's entry of `TileScratch::gathered_uvd`),
    /// then multiply the tints.
    textured: bool,
}

/// A sample's colour as stored: non-finite becomes black and the magnitude is capped, so the
/// resolve's sums stay finite. Found by fuzzing: Gouraud colours extrapolated by the weights
/// of a near-clipped triangle with a vertex at 6e13 were NaN.
#[inline]
fn stored(c: Vec3) -> Vec3 {
    if c.is_finite() {
        c.clamp(
            Vec3::splat(-super::MAX_RADIANCE),
            Vec3::splat(super::MAX_RADIANCE),
        )
    } else {
        Vec3::ZERO
    }
}

/// [`stored`] on four colours in channel lanes.
#[inline]
fn stored4(c: [Vec4; 3]) -> [Vec4; 3] {
    let finite = c[0].is_finite_mask() & c[1].is_finite_mask() & c[2].is_finite_mask();
    let cap = Vec4::splat(super::MAX_RADIANCE);
    map3(c, |v| Vec4::select(finite, v.clamp(-cap, cap), Vec4::ZERO))
}

/// Four vectors in channel lanes: row `c` of the result holds component `c` of `v[0..4]`.
#[inline]
fn transpose4(v: [Vec4; GROUP]) -> Mat4 {
    Mat4::from_cols(v[0], v[1], v[2], v[3]).transpose()
}

/// The barycentrics `(b1, b2)` of four samples from their `(z, b1/w, b2/w, 1/w)`, as
/// [`ShadeCache::weights`] computes them lane by lane.
#[inline]
fn weights4(a: &[Vec4; GROUP]) -> (Vec4, Vec4) {
    let t = transpose4(*a);
    let inv_q = Vec4::ONE / t.w_axis;
    (t.y_axis * inv_q, t.z_axis * inv_q)
}

/// [`lerp3`] at four samples, per component: `v = v0 + b1 (v1 - v0) + b2 (v2 - v0)`, from
/// the [`splat`] edges (the same operations lane by lane, so the same bits).
#[inline]
fn lerp3x4(e: &Splat, b1: Vec4, b2: Vec4) -> [Vec4; 3] {
    map3([0, 1, 2], |c| e[0][c] + e[1][c] * b1 + e[2][c] * b2)
}

/// Pass 2 of one tile: the colour of each visible sample into `s.color`, each shaded once;
/// with `pixels` (one sample per pixel, nothing blended) instead straight into the tile's
/// pixels of the framebuffer, streamed, alpha 1, and the background (alpha 0) at the empty
/// samples.
/// Returns the number of samples shaded.
///
/// The tile is walked in groups of four neighbouring samples of a row. A group whose samples
/// all show one untextured triangle (most of them, but at edges) is interpolated with one SIMD
/// operation per quantity; other groups sample by sample. Phong without a visibility hook
/// then runs in two phases, so that the model's long chains of `sqrt` and `/` run back to back
/// in SIMD registers: *gather* puts the interpolated `p`, `N` and tint of two groups of one
/// material into a batch (structure of arrays), then *shade* evaluates all the batches in one
/// call to [`Lighting::shade_batches`] and stores their colours. Both phases compute the same bits as the
/// sample-by-sample path, so the image does not depend on which path a sample took.
pub(super) fn shade_tile(
    s: &mut TileScratch,
    f: &Frame<'_, '_>,
    tile: &Tile,
    caches: &mut [ShadeCache; CACHE_WAYS],
    pixels: Option<Pixels<'_>>,
) -> usize {
    if f.settings.shading == ShadingMode::Gouraud {
        shade_tile_as::<true>(s, f, tile, caches, pixels)
    } else {
        shade_tile_as::<false>(s, f, tile, caches, pixels)
    }
}

/// [`shade_tile`], compiled apart for Gouraud (`GOURAUD`), whose groups are mostly forward
/// colours: its loop then carries none of Phong's batches. (Phong and flat share a copy: one
/// of Phong's own measured slower.)
#[inline(never)]
fn shade_tile_as<const GOURAUD: bool>(
    s: &mut TileScratch,
    f: &Frame<'_, '_>,
    tile: &Tile,
    caches: &mut [ShadeCache; CACHE_WAYS],
    pixels: Option<Pixels<'_>>,
) -> usize {
    let n = tile.len();
    let tw = tile.width();
    let TileScratch {
        zpq,
        ids,
        color,
        gathered,
        gathered_uvd,
        batch_colors,
        gbuf,
        ..
    } = s;
    // Read only, as slices: behind the `&mut Vec`s their pointers were loaded at every group.
    let (zpq, ids) = (&zpq[..n], &ids[..n]);
    let gbuf = &*gbuf;
    // Only covered samples are written and read: the buffers are not cleared between tiles.
    if pixels.is_none() && color.len() < n {
        color.resize(n, Vec3::ZERO);
    }
    let bg = f.settings.background;
    let (pixels, place) = match pixels {
        Some(p) => (Some(p.out), p.place),
        None => (None, Place::default()),
    };
    let place = &Place {
        background: [bg.x, bg.y, bg.z, 0.0],
        ..place
    };
    let mut color = Sink { color, pixels };
    let color = &mut color;
    let mode = if GOURAUD {
        ShadingMode::Gouraud
    } else {
        f.settings.shading
    };
    let batched = !GOURAUD && f.batch && mode == ShadingMode::Phong;
    let mut shaded = 0;
    let mut nb = 0;
    let mut mapped = MappedBatch::default();
    for row_start in (0..n).step_by(tw) {
        let row_end = row_start + tw;
        let mut g0 = row_start;
        while g0 < row_end {
            let start = g0;
            g0 += GROUP;
            if g0 > row_end {
                // A row whose width is not a multiple of four: its last samples one by one.
                shaded += shade_samples(
                    f,
                    caches,
                    gbuf,
                    color.reborrow(),
                    place,
                    ids,
                    zpq,
                    start..row_end,
                );
                continue;
            }
            let gid: &[u32; GROUP] = ids[start..g0].try_into().unwrap();
            let id = gid[0];
            let uniform = *gid == [id; GROUP];
            if uniform && id == EMPTY {
                color.background4(place, start, gid);
                continue;
            }
            if !uniform {
                // The empty samples of an edge group, now: the paths below store the others.
                color.background4(place, start, gid);
            }
            // Forward Phong: the points are in the G-buffer, one vector a sample.
            if batched
                && id >= GBUFFER
                && let Some(slot) = gbuffer_slot(gid)
            {
                let slot = &f.slots[slot];
                let lane = open_group(gathered, &mut nb, slot.key, &slot.material, start);
                let load = |v: &[Vec4]| {
                    let m = transpose4(v[start..g0].try_into().unwrap());
                    [m.x_axis, m.y_axis, m.z_axis]
                };
                let t = if slot.tinted {
                    load(&gbuf.t)
                } else {
                    [Vec4::ONE; 3]
                };
                put_group(
                    &mut gathered[nb - 1].points,
                    lane,
                    &load(&gbuf.p),
                    &load(&gbuf.n),
                    &t,
                );
                shaded += gid.iter().filter(|&&i| i != EMPTY).count();
                continue;
            }
            let za: &[Vec4; GROUP] = zpq[start..g0].try_into().unwrap();
            // Shaded forward in pass 1 (untextured Gouraud): the colours are in `zpq.yzw`.
            if uniform && id == FORWARD {
                let t = transpose4(*za);
                color.put4(place, start, &stored4([t.y_axis, t.z_axis, t.w_axis]), gid);
                continue;
            }
            if uniform && id < GBUFFER {
                let cache = &mut caches[way(id)];
                cache.ensure(f, id);
                if !cache.textured {
                    let (b1, b2) = weights4(za);
                    match mode {
                        ShadingMode::Phong if batched => {
                            let p = lerp3x4(&cache.p4, b1, b2);
                            let nrm = lerp3x4(&cache.n4, b1, b2);
                            let tint = if cache.tinted {
                                lerp3x4(&cache.c4, b1, b2)
                            } else {
                                [Vec4::ONE; 3]
                            };
                            let lane = open_group(
                                gathered,
                                &mut nb,
                                cache.material_key,
                                &cache.material,
                                start,
                            );
                            put_group(&mut gathered[nb - 1].points, lane, &p, &nrm, &tint);
                            shaded += GROUP;
                            continue;
                        }
                        ShadingMode::Gouraud => {
                            let c = stored4(lerp3x4(&cache.c4, b1, b2));
                            color.put4(place, start, &c, gid);
                            shaded += GROUP;
                            continue;
                        }
                        _ => {}
                    }
                }
            }
            if batched && gather_lanes(f, caches, gathered, gathered_uvd, &mut nb, gid, za, start) {
                shaded += gid.iter().filter(|&&i| i < FORWARD).count();
                continue;
            }
            if batched
                && shade_mapped(
                    f,
                    caches,
                    &mut mapped,
                    color.reborrow(),
                    place,
                    ids,
                    gid,
                    za,
                    start,
                )
            {
                shaded += gid.iter().filter(|&&i| i != EMPTY).count();
                continue;
            }
            shaded += shade_samples(
                f,
                caches,
                gbuf,
                color.reborrow(),
                place,
                ids,
                zpq,
                start..g0,
            );
        }
    }

    shade_mapped_batch(f, &mut mapped, color.reborrow(), place, ids);
    // Shade: a batch's missing second group repeats the first, so that it computes finite
    // values; lanes of empty samples hold a neighbour's point (see `gather_lanes`).
    for (b, g) in gathered[..nb].iter_mut().enumerate() {
        if g.groups == 1 {
            for c in 0..3 {
                g.points.p[c].copy_within(0..GROUP, GROUP);
                g.points.n[c].copy_within(0..GROUP, GROUP);
                g.points.tint[c].copy_within(0..GROUP, GROUP);
            }
        }
        if g.textured {
            let uvd = &mut gathered_uvd[b];
            if g.groups == 1 {
                uvd.copy_within(0..GROUP, GROUP);
            }
            textured_tints(f, g, uvd);
        }
    }
    // All the tile's batches in one call, back to back.
    if batch_colors.len() < nb {
        batch_colors.resize(nb, [[0.0; LANES]; 3]);
    }
    f.shader.lighting.shade_batches(
        f.shader.eye,
        &gathered[..nb],
        |g| (&g.material, &g.points),
        &mut batch_colors[..nb],
    );
    for (g, colors) in gathered[..nb].iter().zip(&batch_colors[..nb]) {
        for (grp, &start) in g.start[..g.groups].iter().enumerate() {
            let lane = grp * GROUP;
            let c = stored4(map3([0, 1, 2], |c| {
                Vec4::from_slice(&colors[c][lane..lane + GROUP])
            }));
            let start = start as usize;
            color.put4(
                place,
                start,
                &c,
                ids[start..start + GROUP].try_into().unwrap(),
            );
        }
    }
    shaded
}

/// The maps' part of a sample of mapped material `tex_key = (mesh, material)`, from its
/// emissive and metallic-roughness texels ([`ShadeCache::texels`]): the emission `E T_e(uv)`,
/// and in Phong mode the material of the metallic-roughness map for base colour tint `tint`.
// Once per mapped sample; as a call its result came back through memory, read wider than
// written (a stalled store forward).
#[allow(clippy::inline_always)]
#[inline(always)]
fn maps(
    f: &Frame<'_, '_>,
    tex_key: (u32, u32),
    [_, emissive, metal_rough]: [Option<Vec4>; 3],
    tint: Vec3,
) -> (Vec3, Option<Material>) {
    let Some(surface) = f.surfaces[tex_key.0 as usize].as_ref() else {
        return (Vec3::ZERO, None);
    };
    let mat = tex_key.1 as usize;
    let e = surface.emission_with(mat, emissive);
    let m = match f.settings.shading {
        ShadingMode::Phong => surface
            .metal_rough_of(mat)
            .zip(metal_rough)
            .map(|(mr, t)| mr.with_texel(tint, t)),
        _ => None,
    };
    (e, m)
}

/// Two groups of four samples of mapped materials (emissive or metallic-roughness maps), whose
/// material changes from sample to sample: their texels read together, then lit together
/// with a material per lane ([`Lighting::shade_batch_each`]).
#[derive(Clone, Copy, Default)]
struct MappedBatch<'m> {
    /// Each lane's `(p, N, tint)` and texture coordinates, as [`group_lanes`] gives them.
    lanes: [(Vec3A, Vec3A, Vec3); LANES],
    uvd: [UvAt; LANES],
    /// Each group's textures ([`ShadeCache::textures`]), material and `(mesh, material)`.
    textures: [[Option<&'m Texture>; 3]; 2],
    material: [Material; 2],
    tex_key: [(u32, u32); 2],
    /// The points, untinted: the tint is in each lane's material.
    points: PointBatch,
    materials: MaterialBatch,
    /// Each lane's emission `E T_e(uv)`.
    emission: [Vec3; LANES],
    /// Where the groups start in the tile.
    start: [usize; 2],
    groups: usize,
}

/// Gathers the group of four samples at `start` into `batch` when its visible samples show
/// triangles of one mapped material (Phong without a visibility hook); a full batch is
/// shaded at once ([`shade_mapped_batch`]). Returns `false`, gathering nothing, for any other
/// group.
// Out of line: inlined, its size cost the other paths of pass 2 about 2 %.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn shade_mapped<'m>(
    f: &Frame<'_, 'm>,
    caches: &mut [ShadeCache; CACHE_WAYS],
    batch: &mut MappedBatch<'m>,
    color: Sink<'_, '_>,
    place: &Place,
    ids: &[u32],
    gid: &[u32; GROUP],
    za: &[Vec4; GROUP],
    start: usize,
) -> bool {
    let g = batch.groups;
    let lanes = (&mut batch.lanes[g * GROUP..][..GROUP]).try_into().unwrap();
    let uvd = (&mut batch.uvd[g * GROUP..][..GROUP]).try_into().unwrap();
    let Some(entry) = group_lanes(f, caches, gid, za, true, lanes, uvd) else {
        return false;
    };
    let cache = &caches[entry];
    batch.textures[g] = cache.textures(f);
    batch.material[g] = cache.material;
    batch.tex_key[g] = cache.tex_key;
    batch.start[g] = start;
    batch.groups += 1;
    if batch.groups == 2 {
        shade_mapped_batch(f, batch, color, place, ids);
    }
    true
}

/// Shades the groups gathered in `batch`: reads their texels ([`sample_each`], both groups'
/// eight points at once when they read the same textures, so that more reads are in flight),
/// makes each lane's material and emission from them, as [`ShadeCache::shade`] does sample by
/// sample, lights the lanes and stores their colours as [`Shader::shade`] and [`stored`]
/// would: a non-finite colour black, a finite one capped at [`MAX_RADIANCE`], then the
/// emission added. A missing second group repeats the first.
///
/// [`Shader::shade`]: super::Shader::shade
/// [`MAX_RADIANCE`]: super::MAX_RADIANCE
#[inline(never)]
fn shade_mapped_batch(
    f: &Frame<'_, '_>,
    batch: &mut MappedBatch<'_>,
    mut color: Sink<'_, '_>,
    place: &Place,
    ids: &[u32],
) {
    let groups = batch.groups;
    if groups == 0 {
        return;
    }
    let same = |a: Option<&Texture>, b: Option<&Texture>| match (a, b) {
        (Some(a), Some(b)) => std::ptr::eq(a, b),
        (a, b) => a.is_none() && b.is_none(),
    };
    let texels = if groups == 2 && (0..3).all(|t| same(batch.textures[0][t], batch.textures[1][t]))
    {
        sample_each(batch.textures[0], TEXEL_CHANNELS, &batch.uvd)
    } else {
        let mut texels = [[None; 3]; LANES];
        for g in 0..groups {
            let uvd: &[UvAt; GROUP] = (&batch.uvd[g * GROUP..][..GROUP]).try_into().unwrap();
            let half = sample_each(batch.textures[g], TEXEL_CHANNELS, uvd);
            texels[g * GROUP..][..GROUP].copy_from_slice(&half);
        }
        texels
    };
    // By reference: iterating the arrays by value copied them through `memcpy`.
    for (i, texels) in texels.iter().enumerate().take(groups * GROUP) {
        let g = i / GROUP;
        let (p, n, c) = &batch.lanes[i];
        // The tint times the texture's colour, as `point_with` gives it.
        let c = *c * rgb(texels[0]);
        let (e, mapped) = maps(f, batch.tex_key[g], *texels, c);
        let m = mapped.unwrap_or_else(|| tinted(&batch.material[g], c));
        batch.points.set(i, (*p).into(), (*n).into(), Vec3::ONE);
        batch.materials.set(i, &m);
        batch.emission[i] = e;
    }
    if groups == 1 {
        let (pts, mats) = (&mut batch.points, &mut batch.materials);
        for c in 0..3 {
            pts.p[c].copy_within(0..GROUP, GROUP);
            pts.n[c].copy_within(0..GROUP, GROUP);
            mats.ka[c].copy_within(0..GROUP, GROUP);
            mats.kd[c].copy_within(0..GROUP, GROUP);
            mats.ks[c].copy_within(0..GROUP, GROUP);
        }
        mats.n.copy_within(0..GROUP, GROUP);
    }
    let colors = f
        .shader
        .lighting
        .shade_batch_each(&batch.materials, &batch.points, f.shader.eye);
    let cap = Vec4::splat(super::MAX_RADIANCE);
    for (grp, &start) in batch.start[..groups].iter().enumerate() {
        let lane = grp * GROUP;
        let c = map3([0, 1, 2], |c| {
            Vec4::from_slice(&colors[c][lane..lane + GROUP])
        });
        let finite = c[0].is_finite_mask() & c[1].is_finite_mask() & c[2].is_finite_mask();
        let e = &batch.emission[lane..lane + GROUP];
        let c = map3([0, 1, 2], |ch| {
            let e = Vec4::new(e[0][ch], e[1][ch], e[2][ch], e[3][ch]);
            Vec4::select(finite, c[ch].min(cap), Vec4::ZERO) + e
        });
        color.put4(
            place,
            start,
            &stored4(c),
            ids[start..start + GROUP].try_into().unwrap(),
        );
    }
    batch.groups = 0;
}

/// Samples `range` of the tile one by one (edges of textured or multi-material groups, and
/// the last group of a narrow tile). Returns the number shaded.
#[inline(never)]
fn shade_samples(
    f: &Frame<'_, '_>,
    caches: &mut [ShadeCache; CACHE_WAYS],
    gbuf: &GBuffer,
    mut color: Sink<'_, '_>,
    place: &Place,
    ids: &[u32],
    zpq: &[Vec4],
    range: std::ops::Range<usize>,
) -> usize {
    let mut shaded = 0;
    for k in range {
        let (id, a) = (ids[k], zpq[k]);
        match id {
            EMPTY => color.background(place, k),
            FORWARD => color.put(place, k, stored(Vec3::new(a.y, a.z, a.w))),
            GBUFFER.. => {
                shaded += 1;
                color.put(place, k, stored(shade_gbuffer(f, gbuf, id, k)));
            }
            _ => {
                shaded += 1;
                color.put(place, k, stored(caches[way(id)].shade(f, id, a)));
            }
        }
    }
    shaded
}

/// A tile's pixels in its band of the framebuffer (one sample per pixel): sample `k` of the
/// tile is pixel `(k / tw) width + px0 + k % tw` of `out`.
pub(super) struct Pixels<'o> {
    out: crate::stream::Pixels<'o>,
    place: Place,
}

impl<'o> Pixels<'o> {
    /// The pixels of `tile` in its band `out` of a framebuffer `width` pixels wide.
    pub(super) fn new(out: &'o mut [[f32; 4]], width: usize, tile: &Tile) -> Self {
        let tw = tile.width();
        Self {
            out: crate::stream::Pixels::new(out),
            place: Place {
                width,
                px0: tile.x0 as usize,
                tw,
                shift: tw.is_power_of_two().then(|| tw.trailing_zeros()),
                background: [0.0; 4],
            },
        }
    }
}

/// Where a tile's samples go in its band of the framebuffer, and the pixel of an empty one.
/// Apart from the [`Sink`] and passed by shared reference: behind the sink's `&mut`, which
/// the out-of-line paths of pass 2 take, its fields were copied from one stack slot to
/// another at every group.
#[derive(Clone, Copy, Debug, Default)]
struct Place {
    width: usize,
    px0: usize,
    tw: usize,
    /// `log2 tw` where the tile's width is a power of two (all but the last column's are, by
    /// default): a shift instead of a division.
    shift: Option<u32>,
    /// The pixel of an empty sample.
    background: [f32; 4],
}

impl Place {
    /// The pixel of sample `k`.
    #[inline]
    fn at(&self, k: usize) -> usize {
        let (r, c) = match self.shift {
            Some(shift) => (k >> shift, k & (self.tw - 1)),
            None => (
                (k as u32 / self.tw as u32) as usize,
                (k as u32 % self.tw as u32) as usize,
            ),
        };
        r * self.width + self.px0 + c
    }
}

/// Where pass 2 puts a sample's colour: the tile's colour buffer, or (with one sample per
/// pixel and nothing blended, where the resolve would be a copy) the tile's pixels in the
/// framebuffer at their [`Place`], streamed, alpha 1, and there the background, alpha 0, at
/// the empty samples.
struct Sink<'a, 'o> {
    color: &'a mut Vec<Vec3>,
    pixels: Option<crate::stream::Pixels<'o>>,
}

impl Sink<'_, '_> {
    /// The same sink for a call: the callee gets its own copy of the fields, so that the
    /// caller's stay in registers (behind a `&mut Sink`, pass 2's loop copied them from slot
    /// to slot at every group).
    #[inline]
    fn reborrow(&mut self) -> Sink<'_, '_> {
        Sink {
            color: &mut *self.color,
            pixels: self.pixels.as_mut().map(crate::stream::Pixels::reborrow),
        }
    }

    /// Empty sample `k`: the background in the tile's pixels (the resolve counts it
    /// otherwise).
    #[inline]
    fn background(&mut self, at: &Place, k: usize) {
        if let Some(px) = &mut self.pixels {
            px.put(at.at(k), at.background);
        }
    }

    /// The background at the empty samples of the group at `k`.
    // Once per group at the edges of what is drawn, and for every empty group.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn background4(&mut self, at: &Place, k: usize, ids: &[u32; GROUP]) {
        if let Some(px) = &mut self.pixels {
            px.put4(at.at(k), [at.background; GROUP], empty_lanes(ids));
        }
    }

    #[inline]
    fn put(&mut self, at: &Place, k: usize, c: Vec3) {
        match &mut self.pixels {
            Some(px) => px.put(at.at(k), [c.x, c.y, c.z, 1.0]),
            None => self.color[k] = c,
        }
    }

    /// Stores the four colours `c` (channel lanes) of samples `k..k + 4` (one row) where
    /// `ids` shows a covered sample.
    // Once per group on every path of pass 2; as a call its colours went through memory.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn put4(&mut self, at: &Place, k: usize, c: &[Vec4; 3], ids: &[u32; GROUP]) {
        if let Some(px) = &mut self.pixels {
            let t = transpose4([c[0], c[1], c[2], Vec4::ONE]);
            let cols = [t.x_axis, t.y_axis, t.z_axis, t.w_axis];
            px.put4(
                at.at(k),
                cols.map(|c| c.to_array()),
                !empty_lanes(ids) & 0b1111,
            );
        } else {
            let out: &mut [Vec3; GROUP] = (&mut self.color[k..k + GROUP]).try_into().unwrap();
            for lane in 0..GROUP {
                if ids[lane] != EMPTY {
                    out[lane] = Vec3::new(c[0][lane], c[1][lane], c[2][lane]);
                }
            }
        }
    }
}

/// Bit `l` set where sample `l` of a group is empty: one SIMD comparison.
#[inline]
fn empty_lanes(ids: &[u32; GROUP]) -> u8 {
    let ids = wide::u32x4::new(*ids);
    let empty: wide::i32x4 = bytemuck::cast(ids.cmp_eq(wide::u32x4::splat(EMPTY)));
    empty.move_mask() as u8
}

/// Finds room for a group starting at sample `start` with `cache`'s material: the second half
/// of the open batch if it has that material, else a new batch. Returns the group's first lane.
// Called once per group from the two gather paths; a call would cost more than its body.
#[allow(clippy::inline_always)]
#[inline(always)]
fn open_group(
    gathered: &mut Vec<Gathered>,
    nb: &mut usize,
    key: (u32, u32),
    material: &Material,
    start: usize,
) -> usize {
    if *nb > 0 {
        let g = &mut gathered[*nb - 1];
        if g.groups == 1 && g.key == key {
            g.start[1] = start as u32;
            g.groups = 2;
            return GROUP;
        }
    }
    if *nb == gathered.len() {
        gathered.push(Gathered::default());
    }
    let g = &mut gathered[*nb];
    g.start[0] = start as u32;
    g.groups = 1;
    g.material = *material;
    g.key = key;
    g.textured = false;
    *nb += 1;
    0
}

/// The lanes of the group of four samples `gid`, their `(p, N, tint)` (the tint not yet
/// times the texture) into `points` and their texture coordinates into `uvd`, when its
/// visible samples show triangles of one material, mapped (emissive or metallic-roughness
/// maps) or not as `mapped` asks (empty lanes repeat a visible one). Returns a cache way
/// holding one of the group's triangles, and so their material; `None` (with the lanes partly
/// written) for a group with a forward-shaded sample, no visible sample, several materials or
/// the other kind of material.
// Inlined into both callers: the unmapped one is on the hot path of textured frames. Written
// into the caller's lanes: returned, they were copied through `memcpy`.
#[allow(clippy::inline_always)]
#[inline(always)]
fn group_lanes(
    f: &Frame<'_, '_>,
    caches: &mut [ShadeCache; CACHE_WAYS],
    gid: &[u32; GROUP],
    za: &[Vec4; GROUP],
    mapped: bool,
    points: &mut [(Vec3A, Vec3A, Vec3); GROUP],
    uvd: &mut [UvAt; GROUP],
) -> Option<usize> {
    if gid.iter().any(|&i| (GBUFFER..EMPTY).contains(&i)) {
        return None;
    }
    // One division for the four lanes, before the loads of their triangles.
    let (b1, b2) = weights4(za);
    let mut key = None;
    let mut first = usize::MAX;
    for (i, &id) in gid.iter().enumerate() {
        if id == EMPTY {
            continue;
        }
        // Everything of the lane's triangle is read here: the next lane may evict its entry.
        let cache = &mut caches[way(id)];
        cache.ensure(f, id);
        if cache.mapped != mapped {
            return None;
        }
        points[i] = cache.point_with(Vec3::ONE, b1[i], b2[i]);
        uvd[i] = cache.uv_at(za[i]);
        match key {
            None => {
                key = Some(cache.material_key);
                first = i;
            }
            Some(k) if k != cache.material_key => return None,
            Some(_) => {}
        }
    }
    if first == usize::MAX {
        return None;
    }
    for (i, &id) in gid.iter().enumerate() {
        if id == EMPTY {
            points[i] = points[first];
            uvd[i] = uvd[first];
        }
    }
    // Every lane's triangle has the material, so whichever is left in the first lane's way.
    Some(way(gid[first]))
}

/// Gathers the group of four samples at `g0` whose visible samples show several triangles (or
/// a textured one) of one material without maps ([`group_lanes`]) into a batch. Returns
/// `false`, gathering nothing, for any other group: a material with maps goes to
/// [`shade_mapped`], the rest sample by sample.
#[inline]
fn gather_lanes(
    f: &Frame<'_, '_>,
    caches: &mut [ShadeCache; CACHE_WAYS],
    gathered: &mut Vec<Gathered>,
    gathered_uvd: &mut Vec<[UvAt; LANES]>,
    nb: &mut usize,
    gid: &[u32; GROUP],
    za: &[Vec4; GROUP],
    g0: usize,
) -> bool {
    // All zero (cleared, not copied from a constant); `group_lanes` writes every lane.
    let mut lanes = [(Vec3A::ZERO, Vec3A::ZERO, Vec3::ZERO); GROUP];
    let mut uvd = [UvAt::default(); GROUP];
    let Some(entry) = group_lanes(f, caches, gid, za, false, &mut lanes, &mut uvd) else {
        return false;
    };
    let cache = &caches[entry];
    let (tinted, textured) = (cache.tinted || cache.textured, cache.textured);
    let lane = open_group(gathered, nb, cache.material_key, &cache.material, g0);
    let batch = &mut gathered[*nb - 1];
    // One material, so one texture: read when the batch is shaded ([`textured_tints`]).
    if textured {
        batch.textured = true;
        if gathered_uvd.len() < *nb {
            gathered_uvd.resize(*nb, [UvAt::default(); LANES]);
        }
        gathered_uvd[*nb - 1][lane..lane + GROUP].copy_from_slice(&uvd);
    }
    let pts = &mut batch.points;
    let xyz = |m: Mat4| [m.x_axis, m.y_axis, m.z_axis];
    let p = xyz(transpose4(map4([0, 1, 2, 3], |i| lanes[i].0.extend(0.0))));
    let n = xyz(transpose4(map4([0, 1, 2, 3], |i| lanes[i].1.extend(0.0))));
    // Untinted lanes have t = 1 (what `point_with` returns): no transpose for them.
    let t = if tinted {
        xyz(transpose4(map4([0, 1, 2, 3], |i| lanes[i].2.extend(0.0))))
    } else {
        [Vec4::ONE; 3]
    };
    put_group(pts, lane, &p, &n, &t);
    true
}

/// Writes a group's points (channel lanes) into lanes `lane..lane + 4` (0 or 4) of a batch.
#[inline]
fn put_group(pts: &mut PointBatch, lane: usize, p: &[Vec4; 3], n: &[Vec4; 3], t: &[Vec4; 3]) {
    fn half(a: &mut Lanes, lane: usize) -> &mut [f32] {
        let (lo, hi) = a.split_at_mut(GROUP);
        if lane == 0 { lo } else { hi }
    }
    for c in 0..3 {
        p[c].write_to_slice(half(&mut pts.p[c], lane));
        n[c].write_to_slice(half(&mut pts.n[c], lane));
        t[c].write_to_slice(half(&mut pts.tint[c], lane));
    }
}

/// A textured batch's tints times its texels: its material's texture read at the eight
/// points together ([`Texture::sample_lanes`], more reads in flight than four), the tint times
/// the texel's colour as the sample-by-sample path does.
#[inline(never)]
fn textured_tints(f: &Frame<'_, '_>, g: &mut Gathered, uvd: &[UvAt; LANES]) {
    let (m, mat) = (g.key.0 as usize, g.key.1 as usize);
    let Some(texture) = f.surfaces[m].as_ref().and_then(|s| s.textures[mat]) else {
        return;
    };
    let texels = texture.sample_lanes::<LANES, RGB>(uvd);
    for (i, texel) in texels.iter().enumerate() {
        for c in 0..3 {
            g.points.tint[c][i] *= texel[c];
        }
    }
}

/// The cache way of primitive `id`: a multiplicative hash, because a fine mesh's neighbouring
/// rows of triangles differ in id by a round number (2,000 in a 1,000-segment sphere), which
/// `id % ways` would send to the same way.
#[inline]
fn way(id: u32) -> usize {
    (id.wrapping_mul(0x9E37_79B9) >> (32 - CACHE_WAYS.trailing_zeros())) as usize
}

/// The resolve of one tile into its band of the framebuffer: each pixel is the mean of its
/// S x S samples' colours (uncovered ones count as the background), alpha the covered fraction.
pub(super) fn resolve_tile(
    s: &TileScratch,
    tile: &Tile,
    out: &mut [[f32; 4]],
    width: usize,
    ss: usize,
    bg: Vec3,
) {
    let TileScratch { ids, color, .. } = s;
    let tw = tile.width();
    let px0 = tile.x0 as usize / ss;
    let px1 = tile.x1 as usize / ss;
    let rows = (tile.y1 - tile.y0) as usize / ss;
    if ss == 1 {
        for py in 0..rows {
            let src = &ids[py * tw..][..tw];
            let col = &color[py * tw..][..tw];
            let dst = &mut out[py * width + px0..][..px1 - px0];
            for ((d, &id), c) in dst.iter_mut().zip(src).zip(col) {
                *d = if id == EMPTY {
                    [bg.x, bg.y, bg.z, 0.0]
                } else {
                    [c.x, c.y, c.z, 1.0]
                };
            }
        }
        return;
    }
    let inv = 1.0 / (ss * ss) as f32;
    for py in 0..rows {
        for px in px0..px1 {
            let mut sum = Vec3::ZERO;
            let mut covered = 0u32;
            for sy in 0..ss {
                let base = (py * ss + sy) * tw + (px - px0) * ss;
                for k in base..base + ss {
                    if ids[k] != EMPTY {
                        sum += color[k];
                        covered += 1;
                    }
                }
            }
            let n_bg = (ss * ss) as u32 - covered;
            let c = (sum + bg * n_bg as f32) * inv;
            out[py * width + px] = [c.x, c.y, c.z, covered as f32 * inv];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{EMPTY, GROUP, LANES, PENDING_BATCHES, Pending, empty_lanes};
    use glam::{Vec3, Vec3A};
    use illum_lighting::{Light, Lighting, Material, SpecularModel};

    /// Every pushed point comes out once, with the scalar model's colour to the bit (black
    /// where that is not finite), for counts that fill no batch, one, several and every one.
    #[test]
    fn pending_points_come_out_as_the_model_lights_them() {
        let lighting = Lighting {
            ambient: Vec3::splat(0.2),
            lights: vec![Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::ONE)],
            specular: SpecularModel::Blinn,
        };
        let (eye, m) = (Vec3::new(0.0, 0.0, 3.0), Material::default());
        let point = |k: u32| {
            let a = k as f32 * 0.37;
            let p = Vec3::new(a.cos(), a.sin(), 0.1 * a);
            // One point in 29 has no finite colour.
            let p = if k % 29 == 5 { Vec3::NAN } else { p };
            let tint = if k.is_multiple_of(3) {
                Vec3::ONE
            } else {
                Vec3::new(0.5, 1.0, 0.25 * (k % 4) as f32)
            };
            (k * 3 + 1, p, p * (1.0 + (k % 5) as f32), tint)
        };
        let full = LANES * PENDING_BATCHES;
        for count in [
            1,
            3,
            GROUP,
            LANES + 1,
            full - 1,
            full,
            full + 1,
            2 * full + 5,
        ] {
            let mut got = vec![None; count * 3 + 2];
            let mut put = |slot: u32, c: Vec3A| {
                let old = got[slot as usize].replace(c);
                assert!(old.is_none(), "slot {slot} written twice");
            };
            let mut pending = Pending::new(&lighting, eye, m);
            for k in 0..count as u32 {
                pending.push(point(k), &mut put);
            }
            pending.flush(&mut put);
            for k in 0..count as u32 {
                let (slot, p, n, t) = point(k);
                let tinted = Material {
                    ka: m.ka * t,
                    kd: m.kd * t,
                    ..m
                };
                let want = lighting.shade(&tinted, p, n.normalize_or_zero(), eye);
                let want = if want.is_finite() { want } else { Vec3::ZERO };
                let c = got[slot as usize].unwrap_or_else(|| panic!("point {k} of {count}"));
                assert_eq!(
                    Vec3::from(c).to_array().map(f32::to_bits),
                    want.to_array().map(f32::to_bits),
                    "point {k} of {count}"
                );
            }
            assert_eq!(got.iter().flatten().count(), count);
        }
    }

    #[test]
    fn empty_lanes_are_the_empty_samples_bit_by_bit() {
        for mask in 0..16u8 {
            let ids: [u32; GROUP] = std::array::from_fn(|l| {
                if mask & (1 << l) != 0 {
                    EMPTY
                } else {
                    l as u32 * 7
                }
            });
            assert_eq!(empty_lanes(&ids), mask, "{ids:?}");
        }
        // Ids next to EMPTY are not empty.
        assert_eq!(empty_lanes(&[EMPTY - 1, 0, u32::MAX - 1, 1 << 31]), 0);
    }
}
