//! The setup of whole polygons: attributes at the corners, clipping, culling by area, binning.

use super::chunk::{Chunk, PolyRec, bin, mark_face, sample_bounds};
use crate::clip::{ClipVert, Viewport};
use crate::frame::{Frame, material_of, tinted};
use crate::tile::PolyVert;
use crate::{DrawMesh, Interpolation, RasterError, ShadingMode};
use glam::{Vec3, Vec4};

pub(crate) fn setup_polygons(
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
