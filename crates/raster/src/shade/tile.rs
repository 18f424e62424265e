//! Pass 2 of one tile: the walk in groups of four samples, each group handed to its path.

use super::batch::{gather_lanes, open_group, put_group, textured_tints};
use super::cache::{CACHE_WAYS, ShadeCache, way};
use super::mapped::{MappedBatch, shade_mapped, shade_mapped_batch};
use super::scratch::ShadeScratch;
use crate::frame::{Frame, stored, stored4, tinted};
use crate::interp::{GROUP, lerp3x4, transpose4, weights4};
use crate::output::{Pixels, Place, Sink};
use crate::scan::ScanScratch;
use crate::tile::{EMPTY, FORWARD, GBUFFER, GBuffer, Tile};
use crate::{ShadingMode, map3};
use glam::{Vec3, Vec4};
use illum_lighting::LANES;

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
pub(crate) fn shade_tile(
    scan: &ScanScratch,
    s: &mut ShadeScratch,
    f: &Frame<'_, '_>,
    tile: &Tile,
    caches: &mut [ShadeCache; CACHE_WAYS],
    pixels: Option<Pixels<'_>>,
) -> usize {
    if f.settings.shading == ShadingMode::Gouraud {
        shade_tile_as::<true>(scan, s, f, tile, caches, pixels)
    } else {
        shade_tile_as::<false>(scan, s, f, tile, caches, pixels)
    }
}

/// [`shade_tile`], compiled apart for Gouraud (`GOURAUD`), whose groups are mostly forward
/// colours: its loop then carries none of Phong's batches. (Phong and flat share a copy: one
/// of Phong's own measured slower.)
#[inline(never)]
fn shade_tile_as<const GOURAUD: bool>(
    scan: &ScanScratch,
    s: &mut ShadeScratch,
    f: &Frame<'_, '_>,
    tile: &Tile,
    caches: &mut [ShadeCache; CACHE_WAYS],
    pixels: Option<Pixels<'_>>,
) -> usize {
    let n = tile.len();
    let tw = tile.width();
    let ScanScratch { zpq, ids, gbuf, .. } = scan;
    let ShadeScratch {
        color,
        gathered,
        gathered_uvd,
        batch_colors,
        ..
    } = s;
    // Read only, as slices: behind the `&mut Vec`s their pointers were loaded at every group.
    let (zpq, ids) = (&zpq[..n], &ids[..n]);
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

/// Samples `range` of the tile one by one (edges of textured or multi-material groups, and
/// the last group of a narrow tile). Returns the number shaded.
#[inline(never)]
pub(crate) fn shade_samples(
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

/// Pass 2 for one forward Phong sample (id `id`, at `k` in the tile) without the batch.
#[inline]
pub(crate) fn shade_gbuffer(f: &Frame<'_, '_>, g: &GBuffer, id: u32, k: usize) -> Vec3 {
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
pub(crate) fn gbuffer_slot(gid: &[u32; GROUP]) -> Option<usize> {
    let id = *gid.iter().find(|&&i| i != EMPTY)?;
    ((GBUFFER..FORWARD).contains(&id) && gid.iter().all(|&i| i == id || i == EMPTY))
        .then(|| (id - GBUFFER) as usize)
}
