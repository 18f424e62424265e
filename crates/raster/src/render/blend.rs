//! The blend pass: transparent triangles composited over a tile's opaque samples, back to front.
//!
//! Triangles of blended materials ([`crate::Surface::opacity`]) are kept out of pass 1 by the
//! setup stage, which collects them (already snapped, clipped and culled) per chunk.
//! [`Blends::collect`] then sorts them once per frame by the clip-space `w` of their centroid,
//! farthest first (a stable sort: ties keep submission order, so the image depends neither on
//! the thread count nor on the tile size) and bins them, in that order, into the tiles.
//!
//! Per tile, after [`super::shade::shade_tile`], [`blend_tile`] scan-converts each binned
//! triangle with the same exact coverage rules as pass 1 ([`raster_triangle_with`]), tests
//! each sample against the opaque depth (no depth write), shades it forward with the frame's
//! shading mode and composites
//! `C = alpha C_src + (1 - alpha) C_dst`, `A = alpha + (1 - alpha) A_dst`,
//! where `C_dst` starts as the opaque colour (`A_dst = 1`) or the background (`A_dst = 0`), so
//! that over the background `A = 1 - prod(1 - alpha)`. [`resolve_tile`] then averages colour
//! and alpha per pixel.
//!
//! Known limit: the order is per triangle, not per sample; intersecting transparent triangles,
//! or ones whose centroid order differs from their order at some sample, composite wrongly there.

use glam::{Vec3, Vec4};
use illum_lighting::Material;
use rayon::prelude::*;

use super::shade::SourceTriangle;
use super::{Chunk, Frame, Grid, MAX_RADIANCE, tinted};
use crate::raster::{EMPTY, SetupVert, Tile, TileScratch, raster_triangle_with};
use crate::texture::UvSetup;
use crate::{ShadingMode, Texture};

/// One blended triangle (or clipped piece of one) ready for the tiles.
#[derive(Clone, Copy, Debug)]
pub(super) struct BlendTri {
    /// Snapped corners, `a = (z, b1/w, b2/w, 1/w)` (or `(z, b1, b2, 1)` screen-linear) in the
    /// source triangle's barycentrics.
    v: [SetupVert; 3],
    /// The source primitive id.
    id: u32,
    /// Sort key: clip-space `w` of the source triangle's centroid (view depth).
    w: f32,
    /// Inclusive sample bounds `(k0, k1, j0, j1)`.
    bounds: (i32, i32, i32, i32),
}

impl BlendTri {
    /// A blended (sub-)triangle of source primitive `id`, whose source corners are `p`.
    #[inline]
    pub(super) fn new(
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
pub(super) fn corners(v: [crate::clip::ScreenVert; 3], perspective: bool) -> [SetupVert; 3] {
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
pub(super) struct Blends {
    tris: Vec<BlendTri>,
    bins: Vec<Vec<u32>>,
}

impl Blends {
    /// Whether the frame has no blended triangle (the blend pass and its resolve are skipped).
    #[inline]
    pub(super) fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Gathers the chunks' blended triangles in submission order, sorts them farthest first
    /// (stable: ties keep submission order) and bins them into the tiles in that order.
    pub(super) fn collect(&mut self, chunks: &mut [Chunk], grid: &Grid) {
        self.tris.clear();
        for ch in chunks {
            self.tris.append(&mut ch.blend);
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

/// What one blended source triangle needs to shade its samples, fetched once per tile.
struct TriShade<'t> {
    material: Material,
    p: [Vec3; 3],
    n: [Vec3; 3],
    /// Vertex colours (white without), Gouraud: the corners' ambient + diffuse colours.
    c: [Vec3; 3],
    /// Gouraud with a texture: the corners' specular parts.
    spec: [Vec3; 3],
    alpha: [f32; 3],
    opacity: f32,
    flat: Vec3,
    texture: Option<&'t Texture>,
    uv: UvSetup,
    /// The surface and material index when the material has maps (emission, metallic-roughness).
    maps: Option<(crate::Surface<'t>, usize)>,
}

impl<'t> TriShade<'t> {
    fn new(f: &Frame<'_, 't>, id: u32) -> Self {
        let SourceTriangle {
            mesh: m,
            corners: tri,
            face,
            ..
        } = SourceTriangle::of(f, id);
        let (mesh, info) = (&f.meshes[m], f.info[m]);
        let mat = mesh.face_materials[face] as usize;
        let material = mesh.materials[mat];
        let surface = f.surfaces.get(m).copied().flatten();
        let opacity = surface
            .and_then(|s| s.opacity.get(mat).copied().flatten())
            .map_or(1.0, |a| {
                if a.is_finite() {
                    a.clamp(0.0, 1.0)
                } else {
                    1.0
                }
            });
        let p = tri.map(|v| mesh.positions[v as usize]);
        let n = tri.map(|v| mesh.normals[v as usize]);
        let colors = tri.map(|v| mesh.colors.map_or(Vec3::ONE, |c| c[v as usize]));
        let alpha = tri.map(|v| {
            surface
                .and_then(|s| s.vertex_alpha)
                .map_or(1.0, |a| a[v as usize])
        });
        let texture = surface.and_then(|s| s.textures[mat]);
        let maps = surface.filter(|s| s.has_maps(mat)).map(|s| (s, mat));
        let uv = match surface {
            Some(s) if !s.uvs.is_empty() && (texture.is_some() || maps.is_some()) => UvSetup::new(
                &f.vp,
                p,
                tri.map(|v| s.uvs[v as usize]),
                f.grid.ws as f32,
                f.grid.hs as f32,
                f.settings.interpolation == crate::Interpolation::Perspective,
            ),
            _ => UvSetup::default(),
        };
        let mut c = colors;
        let mut spec = [Vec3::ZERO; 3];
        let mut flat = Vec3::ZERO;
        match f.settings.shading {
            ShadingMode::Flat => {
                flat = f
                    .face_colors
                    .get(info.face_base + face)
                    .copied()
                    .unwrap_or(Vec3::ZERO);
            }
            ShadingMode::Gouraud => {
                for k in 0..3 {
                    let m = tinted(&material, colors[k]);
                    let nk = n[k].normalize_or_zero();
                    if texture.is_some() {
                        // As the opaque path: T (A + D) + S, both parts interpolated.
                        let diffuse = Material {
                            ks: Vec3::ZERO,
                            ..m
                        };
                        let specular = Material {
                            ka: Vec3::ZERO,
                            kd: Vec3::ZERO,
                            ..m
                        };
                        c[k] = f.shader.shade(&diffuse, p[k], nk);
                        spec[k] = f.shader.shade(&specular, p[k], nk);
                    } else {
                        c[k] = f.shader.shade(&m, p[k], nk);
                    }
                }
            }
            ShadingMode::Phong => {}
        }
        Self {
            material,
            p,
            n,
            c,
            spec,
            alpha,
            opacity,
            flat,
            texture,
            uv,
            maps,
        }
    }

    /// The colour and alpha of a sample with attributes `a = (z, b1/w, b2/w, 1/w)`:
    /// `alpha = a_material T_a sum b_i alpha_i`, the colour by the frame's shading mode (the
    /// texture's RGB multiplying `Ka` and `Kd` as in the opaque path).
    #[inline]
    fn shade(&self, f: &Frame<'_, '_>, a: Vec4) -> (Vec3, f32) {
        let inv_q = 1.0 / a.w;
        let (b1, b2) = (a.y * inv_q, a.z * inv_q);
        let b0 = 1.0 - b1 - b2;
        let lerp3 = |v: &[Vec3; 3]| v[0] * b0 + v[1] * b1 + v[2] * b2;
        let texel = self.texture.map_or(Vec4::ONE, |t| {
            let (uv, dx, dy) = self.uv.at(a);
            t.sample(uv, dx, dy)
        });
        let va = self.alpha[0] * b0 + self.alpha[1] * b1 + self.alpha[2] * b2;
        let alpha = self.opacity * texel.w * va;
        let t = texel.truncate();
        let c = match f.settings.shading {
            ShadingMode::Flat => self.flat * t,
            ShadingMode::Gouraud => lerp3(&self.c) * t + lerp3(&self.spec),
            ShadingMode::Phong => {
                let tint = lerp3(&self.c) * t;
                let m = match self.maps.and_then(|(s, mat)| s.metal_rough_of(mat)) {
                    Some(mr) => mr.at(tint, self.uv.at(a)),
                    None => tinted(&self.material, tint),
                };
                f.shader
                    .shade(&m, lerp3(&self.p), lerp3(&self.n).normalize_or_zero())
            }
        };
        // The emission, added as is after lighting (see `crate::Surface`).
        let c = match self.maps {
            Some((s, mat)) => c + s.emission(mat, || self.uv.at(a)),
            None => c,
        };
        let c = if c.is_finite() {
            c.clamp(Vec3::splat(-MAX_RADIANCE), Vec3::splat(MAX_RADIANCE))
        } else {
            Vec3::ZERO
        };
        let alpha = if alpha.is_finite() {
            alpha.clamp(0.0, 1.0)
        } else {
            0.0
        };
        (c, alpha)
    }
}

/// The blend pass of tile `t` (its opaque colours already in `s.color`): empty samples take
/// the background with alpha 0, opaque ones alpha 1, then every blended triangle binned to the
/// tile, back to front, is composited over them (see the module documentation). Returns the
/// number of samples shaded.
pub(super) fn blend_tile(
    s: &mut TileScratch,
    f: &Frame<'_, '_>,
    blends: &Blends,
    tile: &Tile,
    t: usize,
    bg: Vec3,
) -> usize {
    let n = tile.len();
    let mut color = std::mem::take(&mut s.color);
    let mut alpha = std::mem::take(&mut s.alpha);
    alpha.clear();
    alpha.resize(n, 1.0);
    for ((c, a), &id) in color.iter_mut().zip(&mut alpha).zip(&s.ids[..n]) {
        if id == EMPTY {
            *c = bg;
            *a = 0.0;
        }
    }
    let mut shaded = 0;
    for &e in &blends.bins[t] {
        let tri = &blends.tris[e as usize];
        let sh = TriShade::new(f, tri.id);
        raster_triangle_with(s, tile, &tri.v, tri.id, false, |i, a| {
            let (src, op) = sh.shade(f, a);
            color[i] = src * op + color[i] * (1.0 - op);
            alpha[i] = op + alpha[i] * (1.0 - op);
            shaded += 1;
            None
        });
    }
    s.color = color;
    s.alpha = alpha;
    shaded
}

/// The resolve of a frame with blended triangles: each pixel the mean of its S x S samples'
/// composited colours (the background already in the empty ones) and of their alphas.
pub(super) fn resolve_tile(
    s: &TileScratch,
    tile: &Tile,
    out: &mut [[f32; 4]],
    width: usize,
    ss: usize,
) {
    let tw = tile.width();
    let px0 = tile.x0 as usize / ss;
    let px1 = tile.x1 as usize / ss;
    let rows = (tile.y1 - tile.y0) as usize / ss;
    let inv = 1.0 / (ss * ss) as f32;
    for py in 0..rows {
        for px in px0..px1 {
            let mut sum = Vec3::ZERO;
            let mut a = 0.0;
            for sy in 0..ss {
                let base = (py * ss + sy) * tw + (px - px0) * ss;
                for k in base..base + ss {
                    sum += s.color[k];
                    a += s.alpha[k];
                }
            }
            let c = sum * inv;
            out[py * width + px] = [c.x, c.y, c.z, a * inv];
        }
    }
}
