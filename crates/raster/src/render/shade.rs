//! Pass 2 of a tile: the colour of every visible sample, then the resolve.
//!
//! This is the one place where a deferred sample becomes a colour: [`ShadeCache::load`] fetches
//! the source triangle's vertex data when the sample's primitive id changes,
//! [`ShadeCache::weights`] turns the stored `(b1/w, b2/w, 1/w)` into barycentrics, and
//! [`shade_tile`] interpolates the attributes and evaluates the model (Phong: eight samples at
//! a time through [`Lighting::shade_batch`]).
//!
//! Texture lookups plug in here: `uv = b0 uv0 + b1 uv1 + b2 uv2` from the source triangle's
//! vertices (fetched in [`ShadeCache::load`] next to the normals), with the screen-space
//! derivatives taken from the neighbouring samples of the same row and column in the tile (or
//! from the triangle's plane equations of `b / w` and `1 / w`), and the texel multiplying the
//! tint handed to [`PointBatch::set`].

use glam::{Vec3, Vec3A, Vec4};
use illum_lighting::{LANES, Lighting, Material, PointBatch};

use crate::texture::UvSetup;

use super::{Frame, tinted};
use crate::raster::{EMPTY, FORWARD, Tile, TileScratch};
use crate::{Primitives, ShadingMode};

/// The source triangle of the last deferred sample, fetched once for the samples that follow.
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
    /// Whether the triangle's material has a texture: `(mesh, material)` names it.
    textured: bool,
    tex_key: (u32, u32),
    uv: UvSetup,
    /// Gouraud with a texture: the corners' specular parts (`c` holds ambient + diffuse).
    spec: [Vec3A; 3],
}

impl ShadeCache {
    /// Fetches what the shading mode needs of deferred primitive `id`.
    fn load(&mut self, f: &Frame<'_, '_>, id: u32) {
        let m = if f.info.len() == 1 {
            0
        } else {
            f.info.partition_point(|i| i.prim_base <= id) - 1
        };
        let (mesh, info) = (&f.meshes[m], f.info[m]);
        let t = (id - info.prim_base) as usize;
        let Primitives::Triangles {
            triangles,
            source_face,
        } = mesh.primitives
        else {
            unreachable!("deferred samples come from triangles");
        };
        let tri = triangles[t];
        self.load_texture(f, m, t, tri);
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
            }
            ShadingMode::Flat => {
                self.flat = f.face_colors[info.face_base + source_face[t] as usize];
            }
            ShadingMode::Gouraud => {
                self.c = match info.corner_base {
                    Some(base) => f.corner_colors[base + t],
                    None => tri.map(|v| f.vert_colors[info.vert_base + v as usize]),
                }
                .map(Vec3A::from);
            }
            ShadingMode::Phong => {
                self.p = tri.map(|v| mesh.positions[v as usize].into());
                self.n = tri.map(|v| mesh.normals[v as usize].into());
                self.tinted = mesh.colors.is_some();
                if let Some(colors) = mesh.colors {
                    self.c = tri.map(|v| colors[v as usize].into());
                }
                let index = match info.uniform {
                    Some(index) => index,
                    None => mesh.face_materials[source_face[t] as usize],
                };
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

    /// Sets up the texture of triangle `t` of mesh `m`, when its material has one.
    fn load_texture(&mut self, f: &Frame<'_, '_>, m: usize, t: usize, tri: [u32; 3]) {
        self.textured = false;
        let Some(Some(surface)) = f.surfaces.get(m) else {
            return;
        };
        let mesh = &f.meshes[m];
        let Primitives::Triangles { source_face, .. } = mesh.primitives else {
            return;
        };
        let mat = mesh.face_materials[source_face[t] as usize];
        if surface.textures[mat as usize].is_none() {
            return;
        }
        self.uv = UvSetup::new(
            &f.vp,
            tri.map(|v| mesh.positions[v as usize]),
            tri.map(|v| surface.uvs[v as usize]),
            f.grid.ws as f32,
            f.grid.hs as f32,
            f.settings.interpolation == crate::Interpolation::Perspective,
        );
        self.textured = true;
        self.tex_key = (m as u32, mat);
    }

    /// The texture's linear RGB at a sample (white when untextured).
    #[inline]
    fn texel(&self, f: &Frame<'_, '_>, a: Vec4) -> Vec3 {
        let tex = f.surfaces[self.tex_key.0 as usize]
            .as_ref()
            .and_then(|s| s.textures[self.tex_key.1 as usize]);
        match tex {
            Some(tex) if self.textured => {
                let (uv, dx, dy) = self.uv.at(a);
                tex.sample(uv, dx, dy).truncate()
            }
            _ => Vec3::ONE,
        }
    }

    /// The barycentrics of a sample: `b1 = (b1/w) / (1/w)`, `b2` likewise, `b0 = 1 - b1 - b2`.
    #[inline]
    fn weights(&mut self, f: &Frame<'_, '_>, id: u32, a: Vec4) -> (f32, f32, f32) {
        if !self.valid || self.id != id {
            self.load(f, id);
        }
        let inv_q = 1.0 / a.w;
        let (b1, b2) = (a.y * inv_q, a.z * inv_q);
        (1.0 - b1 - b2, b1, b2)
    }

    /// Phong's interpolated point: `p = sum b_i p_i`, `n = sum b_i N_i` (not yet renormalized)
    /// and the tint `c = sum b_i c_i` (1 without vertex colours).
    // Not inlined, this costs a call per lane group in the hottest loop.
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn phong_point(&mut self, f: &Frame<'_, '_>, id: u32, a: Vec4) -> (Vec3, Vec3, Vec3) {
        let (b0, b1, b2) = self.weights(f, id, a);
        let p = self.p[0] * b0 + self.p[1] * b1 + self.p[2] * b2;
        let n = self.n[0] * b0 + self.n[1] * b1 + self.n[2] * b2;
        let t = if self.textured {
            self.texel(f, a)
        } else {
            Vec3::ONE
        };
        if !self.tinted {
            return (p.into(), n.into(), t);
        }
        let c = self.c[0] * b0 + self.c[1] * b1 + self.c[2] * b2;
        (p.into(), n.into(), Vec3::from(c) * t)
    }

    /// Pass 2 for one sample without the batch: the shading mode's colour.
    #[inline]
    fn shade(&mut self, f: &Frame<'_, '_>, id: u32, a: Vec4) -> Vec3 {
        match f.settings.shading {
            ShadingMode::Flat => {
                self.weights(f, id, a);
                if self.textured {
                    self.flat * self.texel(f, a)
                } else {
                    self.flat
                }
            }
            ShadingMode::Gouraud => {
                let (b0, b1, b2) = self.weights(f, id, a);
                let c = Vec3::from(self.c[0] * b0 + self.c[1] * b1 + self.c[2] * b2);
                if !self.textured {
                    return c;
                }
                let s = self.spec[0] * b0 + self.spec[1] * b1 + self.spec[2] * b2;
                c * self.texel(f, a) + Vec3::from(s)
            }
            ShadingMode::Phong => {
                let (p, n, c) = self.phong_point(f, id, a);
                let m = if self.tinted || self.textured {
                    tinted(&self.material, c)
                } else {
                    self.material
                };
                f.shader.shade(&m, p, n.normalize_or_zero())
            }
        }
    }
}

/// Up to [`LANES`] points of one material waiting for [`Lighting::shade_batch`], and the
/// samples (or vertices) their colours go to.
pub(super) struct Pending {
    len: usize,
    slot: [u32; LANES],
    points: PointBatch,
    material: Material,
    key: (u32, u32),
}

impl Default for Pending {
    fn default() -> Self {
        Self {
            len: 0,
            slot: [0; LANES],
            points: PointBatch::default(),
            material: Material::default(),
            key: (u32::MAX, u32::MAX),
        }
    }
}

impl Pending {
    /// Adds a point; shades and hands out the batch (`out(slot, colour)`) when it is full or
    /// when the material changes.
    #[inline]
    pub(super) fn push(
        &mut self,
        lighting: &Lighting,
        eye: Vec3,
        key: (u32, u32),
        material: &Material,
        (slot, p, n, tint): (u32, Vec3, Vec3, Vec3),
        out: &mut impl FnMut(u32, Vec3),
    ) {
        if key != self.key {
            self.flush(lighting, eye, out);
            self.key = key;
            self.material = *material;
        }
        self.points.set(self.len, p, n, tint);
        self.slot[self.len] = slot;
        self.len += 1;
        if self.len == LANES {
            self.flush(lighting, eye, out);
        }
    }

    /// Shades what is pending; a non-finite colour (from non-finite input) becomes black.
    pub(super) fn flush(
        &mut self,
        lighting: &Lighting,
        eye: Vec3,
        out: &mut impl FnMut(u32, Vec3),
    ) {
        if self.len == 0 {
            return;
        }
        // Unused lanes repeat lane 0 so that they compute finite values.
        for i in self.len..LANES {
            for c in 0..3 {
                self.points.p[c][i] = self.points.p[c][0];
                self.points.n[c][i] = self.points.n[c][0];
            }
        }
        let colors = lighting.shade_batch(&self.material, &self.points, eye);
        for (i, &slot) in self.slot[..self.len].iter().enumerate() {
            let c = PointBatch::lane(&colors, i);
            out(slot, if c.is_finite() { c } else { Vec3::ZERO });
        }
        self.len = 0;
    }
}

/// Source triangles kept at once, direct-mapped by id: neighbouring samples of a fine mesh
/// alternate between the two triangles of a quad (and the next quad's), which one entry
/// would reload at every sample.
pub(super) const CACHE_WAYS: usize = 4;

/// Pass 2 of one tile: the colour of each visible sample into `s.color`, each shaded once
/// (Phong in batches of [`LANES`]). Returns the number of samples shaded.
pub(super) fn shade_tile(
    s: &mut TileScratch,
    f: &Frame<'_, '_>,
    tile: &Tile,
    caches: &mut [ShadeCache; CACHE_WAYS],
) -> usize {
    let n = tile.len();
    let TileScratch {
        zpq, ids, color, ..
    } = s;
    color.clear();
    color.resize(n, Vec3::ZERO);
    let mut shaded = 0;
    let batched = f.batch && f.settings.shading == ShadingMode::Phong;
    let lighting = f.shader.lighting;
    let eye = f.shader.eye;
    let mut pending = Pending::default();
    {
        // The one place every sample's colour passes (deferred, batched, forward): non-finite
        // becomes black and the magnitude is capped, so the resolve's sums stay finite. Found
        // by fuzzing: Gouraud colours extrapolated by the weights of a near-clipped triangle
        // with a vertex at 6e13 were NaN.
        let mut put = |slot: u32, c: Vec3| {
            color[slot as usize] = if c.is_finite() {
                c.clamp(
                    Vec3::splat(-super::MAX_RADIANCE),
                    Vec3::splat(super::MAX_RADIANCE),
                )
            } else {
                Vec3::ZERO
            };
        };
        for k in 0..n {
            let id = ids[k];
            let a = zpq[k];
            match id {
                EMPTY => {}
                FORWARD => put(k as u32, Vec3::new(a.y, a.z, a.w)),
                _ => {
                    shaded += 1;
                    let cache = &mut caches[id as usize % CACHE_WAYS];
                    if !batched {
                        let c = cache.shade(f, id, a);
                        put(k as u32, c);
                        continue;
                    }
                    let (p, nrm, tint) = cache.phong_point(f, id, a);
                    pending.push(
                        lighting,
                        eye,
                        cache.material_key,
                        &cache.material,
                        (k as u32, p, nrm, tint),
                        &mut put,
                    );
                }
            }
        }
        pending.flush(lighting, eye, &mut put);
    }
    shaded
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
