//! Triangulation: every face split into triangles that name their source face, fans for
//! convex faces and ear clipping in the face's plane for concave ones.

use glam::{Vec2, Vec3};

use super::Mesh;
use super::normals::newell;

/// The triangles of a mesh, each with the face it came from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Triangulation {
    /// Vertex indices of each triangle, counter-clockwise like the source face.
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, the index of its source face.
    pub source_face: Vec<u32>,
}

impl Mesh {
    /// Number of triangles a triangulation gives: `sum(len - 2)` over faces.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.offsets
            .windows(2)
            .map(|w| (w[1] - w[0]).saturating_sub(2) as usize)
            .sum()
    }

    /// Splits every face into triangles, each remembering its source face.
    ///
    /// A convex polygon `(c0, c1, ..., ck)` becomes exactly the fan `(c0, c1, c2), (c0, c2, c3), ...`;
    /// a concave one is ear-clipped in its plane (projected along the largest component of its
    /// Newell normal). Convexity allows a relative tolerance of 1e-6 so that nearly flat corners of
    /// planar quads do not switch to ear clipping. Degenerate faces (zero area) are fanned and their
    /// zero-area triangles kept: the rasterizer skips them. Self-intersecting polygons where no ear
    /// exists finish with a fan of what remains. Faces with fewer than 3 corners give nothing.
    #[must_use]
    pub fn triangulate(&self) -> Triangulation {
        let count = self.triangle_count();
        let mut out = Triangulation {
            triangles: Vec::with_capacity(count),
            source_face: Vec::with_capacity(count),
        };
        let mut scratch = EarScratch::default();
        for (fi, f) in self.faces().enumerate() {
            let fi = fi as u32;
            if f.len() < 3 {
                continue;
            }
            if f.len() == 3 || self.is_convex(f) {
                for k in 1..f.len() - 1 {
                    out.triangles.push([f[0], f[k], f[k + 1]]);
                    out.source_face.push(fi);
                }
            } else {
                let before = out.triangles.len();
                ear_clip(&self.positions, f, &mut scratch, &mut out.triangles);
                out.source_face
                    .resize(out.source_face.len() + (out.triangles.len() - before), fi);
            }
        }
        out
    }

    /// True when every corner turns the same way as the Newell normal (or the face is degenerate).
    fn is_convex(&self, f: &[u32]) -> bool {
        let n = newell(&self.positions, f);
        let nl = n.length();
        if nl == 0.0 || !nl.is_finite() {
            return true;
        }
        let k = f.len();
        (0..k).all(|i| {
            let a = self.positions[f[(i + k - 1) % k] as usize];
            let v = self.positions[f[i] as usize];
            let b = self.positions[f[(i + 1) % k] as usize];
            let e1 = v - a;
            let e2 = b - v;
            e1.cross(e2).dot(n) >= -1e-6 * e1.length() * e2.length() * nl
        })
    }
}

/// Reused buffers of the ear clipper, so concave faces allocate once per mesh.
#[derive(Default)]
struct EarScratch {
    pts: Vec<Vec2>,
    ring: Vec<usize>,
}

/// Picks one coordinate of a point.
type Axis = fn(Vec3) -> f32;

/// Ear clipping of a simple polygon in its own plane; pushes `len - 2` triangles.
fn ear_clip(p: &[Vec3], f: &[u32], s: &mut EarScratch, out: &mut Vec<[u32; 3]>) {
    let n = newell(p, f);
    // Drop the dominant axis; flip one kept axis when the normal points down it, keeping the
    // projected polygon counter-clockwise.
    let ax = n.abs();
    let (u, v): (Axis, Axis) = if ax.x >= ax.y && ax.x >= ax.z {
        if n.x >= 0.0 {
            (|q| q.y, |q| q.z)
        } else {
            (|q| q.z, |q| q.y)
        }
    } else if ax.y >= ax.z {
        if n.y >= 0.0 {
            (|q| q.z, |q| q.x)
        } else {
            (|q| q.x, |q| q.z)
        }
    } else if n.z >= 0.0 {
        (|q| q.x, |q| q.y)
    } else {
        (|q| q.y, |q| q.x)
    };
    s.pts.clear();
    s.pts.extend(f.iter().map(|&i| {
        let q = p[i as usize];
        Vec2::new(u(q), v(q))
    }));
    s.ring.clear();
    s.ring.extend(0..f.len());
    let cross = |a: Vec2, b: Vec2, c: Vec2| (b - a).perp_dot(c - a);
    let mut guard = 0;
    while s.ring.len() > 3 {
        let k = s.ring.len();
        let mut clipped = false;
        for i in 0..k {
            let (ia, ib, ic) = (s.ring[(i + k - 1) % k], s.ring[i], s.ring[(i + 1) % k]);
            let (a, b, c) = (s.pts[ia], s.pts[ib], s.pts[ic]);
            if cross(a, b, c) <= 0.0 {
                continue;
            }
            let inside = s.ring.iter().any(|&j| {
                if j == ia || j == ib || j == ic {
                    return false;
                }
                let q = s.pts[j];
                q != a
                    && q != b
                    && q != c
                    && cross(a, b, q) >= 0.0
                    && cross(b, c, q) >= 0.0
                    && cross(c, a, q) >= 0.0
            });
            if !inside {
                out.push([f[ia], f[ib], f[ic]]);
                s.ring.remove(i);
                clipped = true;
                break;
            }
        }
        guard += 1;
        if !clipped || guard > f.len() {
            break;
        }
    }
    // Whatever is left (a triangle, or a polygon without ears) is fanned.
    for k in 1..s.ring.len().saturating_sub(1) {
        out.push([f[s.ring[0]], f[s.ring[k]], f[s.ring[k + 1]]]);
    }
}
