//! Builtin shapes with exact, documented tessellations.
//!
//! All are centred at the origin, counter-clockwise seen from outside, with positions computed in
//! f64 and stored as f32. Scenes and outside checks rely on the vertex and face order given here.

use std::f64::consts::PI;

use glam::{DVec3, Vec3};

use crate::{Mesh, MeshError, teapot_data};

/// The largest `segments` (or grid size) accepted: above it an error, never an out-of-memory abort.
pub const MAX_SEGMENTS: u32 = 4096;

fn check(
    shape: &'static str,
    parameter: &'static str,
    value: u32,
    min: u32,
) -> Result<(), MeshError> {
    if (min..=MAX_SEGMENTS).contains(&value) {
        Ok(())
    } else {
        Err(MeshError::InvalidParameter {
            shape,
            parameter,
            value: value.into(),
            min: min.into(),
            max: MAX_SEGMENTS.into(),
        })
    }
}

#[inline]
fn f32v(p: DVec3) -> Vec3 {
    p.as_vec3()
}

/// A unit sphere: `s = segments` (>= 4) columns, `t = s / 2` stacks; file normals = positions.
///
/// Vertex 0 is the north pole (0, 1, 0); ring `i = 1..t-1`, column `j = 0..s-1` is vertex
/// `1 + (i-1) s + j` at `(sin th cos ph, cos th, -sin th sin ph)` with `th = pi i / t`,
/// `ph = 2 pi j / s`; the last vertex `1 + (t-1) s` is the south pole (0, -1, 0). No seam duplicates.
/// With `r(i, j) = 1 + (i-1) s + (j mod s)` the faces are, in order: north triangles
/// `(0, r(1,j), r(1,j+1))`; quads `(r(i,j), r(i+1,j), r(i+1,j+1), r(i,j+1))` for `i = 1..t-2`;
/// south triangles `(S, r(t-1,j+1), r(t-1,j))`.
///
/// ```
/// let m = illum_mesh::shapes::sphere(4).unwrap();
/// assert_eq!((m.vertex_count(), m.face_count()), (6, 8));
/// ```
pub fn sphere(segments: u32) -> Result<Mesh, MeshError> {
    check("sphere", "segments", segments, 4)?;
    let s = segments;
    let t = s / 2;
    let mut pos = Vec::with_capacity((2 + (t - 1) * s) as usize);
    pos.push(Vec3::Y);
    for i in 1..t {
        let th = PI * f64::from(i) / f64::from(t);
        let (st, ct) = th.sin_cos();
        for j in 0..s {
            let ph = 2.0 * PI * f64::from(j) / f64::from(s);
            let (sp, cp) = ph.sin_cos();
            pos.push(f32v(DVec3::new(st * cp, ct, -st * sp)));
        }
    }
    pos.push(Vec3::NEG_Y);
    let south = 1 + (t - 1) * s;
    let r = |i: u32, j: u32| 1 + (i - 1) * s + (j % s);
    let mut m = Mesh::new(pos);
    for j in 0..s {
        m.push_face(&[0, r(1, j), r(1, j + 1)]);
    }
    for i in 1..t - 1 {
        for j in 0..s {
            m.push_face(&[r(i, j), r(i + 1, j), r(i + 1, j + 1), r(i, j + 1)]);
        }
    }
    for j in 0..s {
        m.push_face(&[south, r(t - 1, j + 1), r(t - 1, j)]);
    }
    m.normals = Some(m.positions.clone());
    Ok(m)
}

/// A cube of side 2: 24 vertices (4 per face, unshared), 6 quads +X, -X, +Y, -Y, +Z, -Z.
///
/// Corners c0..c3: +X (1,-1,1) (1,-1,-1) (1,1,-1) (1,1,1); -X (-1,-1,-1) (-1,-1,1) (-1,1,1) (-1,1,-1);
/// +Y (-1,1,1) (1,1,1) (1,1,-1) (-1,1,-1); -Y (-1,-1,-1) (1,-1,-1) (1,-1,1) (-1,-1,1);
/// +Z (-1,-1,1) (1,-1,1) (1,1,1) (-1,1,1); -Z (1,-1,-1) (-1,-1,-1) (-1,1,-1) (1,1,-1).
/// File normals are the face normals.
#[must_use]
pub fn cube() -> Mesh {
    const C: [([f32; 3], [[f32; 3]; 4]); 6] = [
        (
            [1.0, 0.0, 0.0],
            [
                [1.0, -1.0, 1.0],
                [1.0, -1.0, -1.0],
                [1.0, 1.0, -1.0],
                [1.0, 1.0, 1.0],
            ],
        ),
        (
            [-1.0, 0.0, 0.0],
            [
                [-1.0, -1.0, -1.0],
                [-1.0, -1.0, 1.0],
                [-1.0, 1.0, 1.0],
                [-1.0, 1.0, -1.0],
            ],
        ),
        (
            [0.0, 1.0, 0.0],
            [
                [-1.0, 1.0, 1.0],
                [1.0, 1.0, 1.0],
                [1.0, 1.0, -1.0],
                [-1.0, 1.0, -1.0],
            ],
        ),
        (
            [0.0, -1.0, 0.0],
            [
                [-1.0, -1.0, -1.0],
                [1.0, -1.0, -1.0],
                [1.0, -1.0, 1.0],
                [-1.0, -1.0, 1.0],
            ],
        ),
        (
            [0.0, 0.0, 1.0],
            [
                [-1.0, -1.0, 1.0],
                [1.0, -1.0, 1.0],
                [1.0, 1.0, 1.0],
                [-1.0, 1.0, 1.0],
            ],
        ),
        (
            [0.0, 0.0, -1.0],
            [
                [1.0, -1.0, -1.0],
                [-1.0, -1.0, -1.0],
                [-1.0, 1.0, -1.0],
                [1.0, 1.0, -1.0],
            ],
        ),
    ];
    let mut m = Mesh::new(C.iter().flat_map(|(_, q)| q.map(Vec3::from)).collect());
    m.normals = Some(C.iter().flat_map(|(n, _)| [Vec3::from(*n); 4]).collect());
    for f in 0..6u32 {
        m.push_face(&[4 * f, 4 * f + 1, 4 * f + 2, 4 * f + 3]);
    }
    m
}

/// One quad (-1,0,1) (1,0,1) (1,0,-1) (-1,0,-1) facing +Y.
#[must_use]
pub fn plane() -> Mesh {
    let mut m = Mesh::new(vec![
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, -1.0),
        Vec3::new(-1.0, 0.0, -1.0),
    ]);
    m.normals = Some(vec![Vec3::Y; 4]);
    m.push_face(&[0, 1, 2, 3]);
    m
}

/// A torus around Y with radii R = 1, r = 0.35; `s = segments` (>= 6) around the ring, `m = s / 2`
/// around the tube.
///
/// Vertex `j m + i` (`ph = 2 pi j / s`, `ps = 2 pi i / m`) is at
/// `((R + r cos ps) cos ph, r sin ps, -(R + r cos ps) sin ph)` with file normal
/// `(cos ps cos ph, sin ps, -cos ps sin ph)`; quads `(A, B, C, D)`, j-major then i, with
/// `A = j m + i`, `B = ((j+1) mod s) m + i`, `C = ((j+1) mod s) m + (i+1) mod m`, `D = j m + (i+1) mod m`.
pub fn torus(segments: u32) -> Result<Mesh, MeshError> {
    check("torus", "segments", segments, 6)?;
    let (big_r, small_r) = (1.0_f64, 0.35_f64);
    let s = segments;
    let m = s / 2;
    let mut pos = Vec::with_capacity((s * m) as usize);
    let mut nrm = Vec::with_capacity((s * m) as usize);
    for j in 0..s {
        let (sp, cp) = (2.0 * PI * f64::from(j) / f64::from(s)).sin_cos();
        for i in 0..m {
            let (ss, cs) = (2.0 * PI * f64::from(i) / f64::from(m)).sin_cos();
            let w = big_r + small_r * cs;
            pos.push(f32v(DVec3::new(w * cp, small_r * ss, -w * sp)));
            nrm.push(f32v(DVec3::new(cs * cp, ss, -cs * sp)));
        }
    }
    let mut mesh = Mesh::new(pos);
    mesh.normals = Some(nrm);
    for j in 0..s {
        let jn = (j + 1) % s;
        for i in 0..m {
            let inext = (i + 1) % m;
            mesh.push_face(&[j * m + i, jn * m + i, jn * m + inext, j * m + inext]);
        }
    }
    Ok(mesh)
}

/// `n x m` quads (n along X, m along Z) covering [-1, 1]^2 in the XZ plane, facing +Y.
///
/// Vertex `j (n+1) + i` (`i = 0..=n`, `j = 0..=m`) is at `(-1 + 2 i / n, 0, 1 - 2 j / m)`; quad
/// `(i, j)` (j-major) is `(v(i,j), v(i+1,j), v(i+1,j+1), v(i,j+1))`, so `grid(1, 1)`'s face
/// has the corners of [`plane`]'s. File normals +Y.
pub fn grid(n: u32, m: u32) -> Result<Mesh, MeshError> {
    check("grid", "n", n, 1)?;
    check("grid", "m", m, 1)?;
    let mut pos = Vec::with_capacity(((n + 1) * (m + 1)) as usize);
    for j in 0..=m {
        for i in 0..=n {
            let x = -1.0 + 2.0 * f64::from(i) / f64::from(n);
            let z = 1.0 - 2.0 * f64::from(j) / f64::from(m);
            pos.push(f32v(DVec3::new(x, 0.0, z)));
        }
    }
    let mut mesh = Mesh::new(pos);
    mesh.normals = Some(vec![Vec3::Y; mesh.vertex_count()]);
    let v = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..m {
        for i in 0..n {
            mesh.push_face(&[v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    Ok(mesh)
}

/// Cubic Bernstein weights `B_k(t) = C(3,k) t^k (1-t)^(3-k)`.
#[inline]
fn bernstein(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t]
}

/// The centre of the Newell control points' box (Z up): x in [-3, 3.525], y in [-2, 2], z in [0, 3.15].
const TEAPOT_CENTER: DVec3 = DVec3::new(0.2625, 0.0, 1.575);
/// Half the largest extent of that box (along x): 3.2625.
const TEAPOT_HALF: f64 = 3.2625;

/// The Utah teapot from Newell's 32 bicubic Bezier patches, `segments` (1..=4096) quads per patch edge.
///
/// Each patch `P(u, v) = sum_ij B_i(u) B_j(v) P_ij` is evaluated in f64 on a
/// `(segments + 1)^2` grid and mapped from the data's Z-up frame by
/// `p' = Rx(-90 deg) (p - c) / 3.2625` with `c = (0.2625, 0, 1.575)`, i.e.
/// `(x, y, z) -> ((x - 0.2625), (z - 1.575), -y) / 3.2625`: Y up, spout along +X, the control
/// box centred at the origin with half-size 1 along X (the surface fits in [-1, 1]^3).
/// Points that coincide (to 1e-9 after scaling) along patch seams are welded. The lid top and the
/// bottom have patches whose first row collapses to a pole: their quads touching it lose the
/// repeated corner and become triangles; faces left with fewer than 3 distinct corners are
/// dropped. Faces are counter-clockwise seen from outside. No file normals (use smooth normals).
pub fn teapot(segments: u32) -> Result<Mesh, MeshError> {
    check("teapot", "segments", segments, 1)?;
    let n = segments as usize;
    let g = n + 1;
    let weights: Vec<[f64; 4]> = (0..g).map(|k| bernstein(k as f64 / n as f64)).collect();
    // Welding by a quantized key; sorting keeps it hash-free and deterministic.
    let mut raw: Vec<DVec3> = Vec::with_capacity(32 * g * g);
    for patch in &teapot_data::PATCHES {
        let cp: Vec<DVec3> = patch
            .iter()
            .map(|&i| DVec3::from(teapot_data::POINTS[i as usize - 1]))
            .collect();
        for wu in &weights {
            for wv in &weights {
                let mut p = DVec3::ZERO;
                for (a, bu) in wu.iter().enumerate() {
                    for (b, bv) in wv.iter().enumerate() {
                        p += cp[a * 4 + b] * (bu * bv);
                    }
                }
                let q = (p - TEAPOT_CENTER) / TEAPOT_HALF;
                raw.push(DVec3::new(q.x, q.z, -q.y));
            }
        }
    }
    let quant = |p: DVec3| [p.x, p.y, p.z].map(|c| (c * 1e9).round() as i64);
    let mut order: Vec<([i64; 3], u32)> = raw
        .iter()
        .enumerate()
        .map(|(i, &p)| (quant(p), i as u32))
        .collect();
    order.sort_unstable();
    let mut id = vec![0u32; raw.len()];
    let mut first = vec![u32::MAX; raw.len()];
    let mut k = 0;
    while k < order.len() {
        let mut e = k + 1;
        while e < order.len() && order[e].0 == order[k].0 {
            e += 1;
        }
        let rep = order[k..e].iter().map(|o| o.1).min().unwrap_or(0);
        for o in &order[k..e] {
            first[o.1 as usize] = rep;
        }
        k = e;
    }
    let mut positions = Vec::new();
    for v in 0..raw.len() {
        let r = first[v] as usize;
        if r == v {
            id[v] = positions.len() as u32;
            positions.push(f32v(raw[v]));
        } else {
            id[v] = id[r];
        }
    }
    let mut mesh = Mesh::new(positions);
    let mut face = Vec::with_capacity(4);
    for p in 0..32 {
        let base = p * g * g;
        for a in 0..n {
            for b in 0..n {
                // Grid (u = a, v = b): stepping v before u faces outward in Newell's data.
                let quad = [
                    base + a * g + b,
                    base + a * g + b + 1,
                    base + (a + 1) * g + b + 1,
                    base + (a + 1) * g + b,
                ];
                face.clear();
                for &q in &quad {
                    let v = id[q];
                    if face.last() != Some(&v) {
                        face.push(v);
                    }
                }
                while face.len() > 1 && face.first() == face.last() {
                    face.pop();
                }
                if face.len() >= 3 {
                    mesh.push_face(&face);
                }
            }
        }
    }
    Ok(mesh)
}
