//! The polygon mesh, its normals, triangulation, welding and transforms.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};
use rayon::prelude::*;

use crate::MeshError;

/// Vertices below this count are normalized on one thread: spawning costs more than it saves.
const PAR_MIN_VERTICES: usize = 1 << 15;

/// The normal used where nothing better exists (an isolated degenerate face): +Y.
pub const FALLBACK_NORMAL: Vec3 = Vec3::Y;

/// A polygon mesh: shared vertices with optional attributes; faces of any length in a flat index buffer.
///
/// Faces are stored compactly: `indices` holds the corners of every face one after the other and
/// `offsets` (face count + 1 entries, `offsets[0] = 0`) says where each face starts, so face `i` is
/// `indices[offsets[i]..offsets[i + 1]]`. Faces are counter-clockwise seen from outside.
///
/// Building never checks; [`Mesh::validate`] does, and the loaders call it. The geometric methods
/// (normals, triangulation, welding) assume a valid mesh and panic on an index out of range.
///
/// ```
/// use glam::Vec3;
/// use illum_mesh::Mesh;
/// let mut m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 0.0, -1.0), Vec3::NEG_Z]);
/// m.push_face(&[0, 1, 2, 3]);
/// assert_eq!(m.face_count(), 1);
/// assert_eq!(m.triangle_count(), 2);
/// assert_eq!(m.face_normal(0), Vec3::Y);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals ("file normals"), unit length.
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex texture coordinates.
    pub uvs: Option<Vec<Vec2>>,
    /// Per-vertex colours, linear RGBA.
    pub colors: Option<Vec<Vec4>>,
    indices: Vec<u32>,
    offsets: Vec<u32>,
    face_materials: Vec<u32>,
}

impl Default for Mesh {
    fn default() -> Self {
        Self::new(Vec::new())
    }
}

/// The triangles of a mesh, each with the face it came from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Triangulation {
    /// Vertex indices of each triangle, counter-clockwise like the source face.
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, the index of its source face.
    pub source_face: Vec<u32>,
}

/// An axis-aligned bounding box; empty when `min > max` on some axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box (`min = +inf`, `max = -inf`): the identity of [`Aabb::union`].
    pub const EMPTY: Self = Self {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };

    /// The smallest box holding all `points` (empty for no points).
    #[must_use]
    pub fn from_points(points: &[Vec3]) -> Self {
        points.iter().fold(Self::EMPTY, |b, &p| b.extend(p))
    }

    /// This box grown to hold `p`.
    #[inline]
    #[must_use]
    pub fn extend(self, p: Vec3) -> Self {
        Self {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The centre `(min + max) / 2` (meaningless for an empty box).
    #[inline]
    #[must_use]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The extent `max - min`, zero for an empty box.
    #[inline]
    #[must_use]
    pub fn size(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }

    /// True when the box holds no point.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// The smallest box holding both.
    #[inline]
    #[must_use]
    pub fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
}

/// Scale, then rotate about X, then Y, then Z (degrees), then translate: `M = T Rz Ry Rx S`.
///
/// ```
/// use glam::Vec3;
/// use illum_mesh::Transform;
/// let t = Transform { rotate_deg: Vec3::new(0.0, 90.0, 0.0), ..Transform::default() };
/// let p = t.matrix().transform_point3(Vec3::X);
/// assert!((p - Vec3::NEG_Z).length() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Scale per axis.
    pub scale: Vec3,
    /// Rotation angles about X, Y and Z in degrees, applied in that order.
    pub rotate_deg: Vec3,
    /// Translation, applied last.
    pub translate: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            scale: Vec3::ONE,
            rotate_deg: Vec3::ZERO,
            translate: Vec3::ZERO,
        }
    }
}

impl Transform {
    /// The matrix `M = T Rz Ry Rx S` (column vectors: `S` acts first).
    #[must_use]
    pub fn matrix(&self) -> Mat4 {
        let r = self.rotate_deg * (std::f32::consts::PI / 180.0);
        Mat4::from_translation(self.translate)
            * Mat4::from_rotation_z(r.z)
            * Mat4::from_rotation_y(r.y)
            * Mat4::from_rotation_x(r.x)
            * Mat4::from_scale(self.scale)
    }
}

/// Which welded position each vertex belongs to: vertices with equal positions share one id.
///
/// Built once by sorting (no hashing), then reused by [`Mesh::smooth_normals_welded`]. Positions
/// compare by value after mapping `-0.0` to `+0.0`, i.e. bit-identical otherwise.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WeldMap {
    ids: Vec<u32>,
    unique: usize,
}

impl WeldMap {
    /// Groups the vertices of `mesh` by identical position.
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::from_keys(mesh.positions.len(), |i| position_key(mesh.positions[i]))
    }

    /// The identity map: every vertex is its own position (no welding).
    #[must_use]
    pub fn identity(vertex_count: usize) -> Self {
        Self {
            ids: (0..vertex_count as u32).collect(),
            unique: vertex_count,
        }
    }

    /// Sort-based grouping on an arbitrary key; ids are numbered by first occurrence.
    fn from_keys<K: Ord + Copy + Send + Sync>(n: usize, key: impl Fn(usize) -> K + Sync) -> Self {
        let mut order: Vec<(K, u32)> = (0..n).into_par_iter().map(|i| (key(i), i as u32)).collect();
        order.par_sort_unstable();
        // The smallest vertex of each group names it; then ids are renumbered by first vertex.
        let mut rep = vec![0u32; n];
        let mut start = 0;
        while start < order.len() {
            let mut end = start + 1;
            while end < order.len() && order[end].0 == order[start].0 {
                end += 1;
            }
            let first = order[start].1;
            for &(_, v) in &order[start..end] {
                rep[v as usize] = first;
            }
            start = end;
        }
        let mut ids = vec![0u32; n];
        let mut unique = 0u32;
        for v in 0..n {
            let r = rep[v] as usize;
            if r == v {
                ids[v] = unique;
                unique += 1;
            } else {
                ids[v] = ids[r];
            }
        }
        Self {
            ids,
            unique: unique as usize,
        }
    }

    /// The welded-position id of each vertex.
    #[inline]
    #[must_use]
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// Number of distinct positions.
    #[inline]
    #[must_use]
    pub fn unique_count(&self) -> usize {
        self.unique
    }
}

#[inline]
fn position_key(p: Vec3) -> [u32; 3] {
    // `+ 0.0` turns -0.0 into +0.0 so that both weld together.
    [
        (p.x + 0.0).to_bits(),
        (p.y + 0.0).to_bits(),
        (p.z + 0.0).to_bits(),
    ]
}

/// `(b - v) x (a - v)`: the lecture's corner term for vertex `v` with previous corner `a` and next
/// corner `b`; twice the area of triangle (v, b, a) along its normal.
#[inline]
fn corner_cross<V: std::ops::Sub<Output = V> + Cross>(a: V, v: V, b: V) -> V {
    (b - v).cross(a - v)
}

/// The cross product, for [`corner_cross`] over `Vec3` and `Vec3A`.
trait Cross: Copy {
    fn cross(self, o: Self) -> Self;
}
impl Cross for Vec3 {
    #[inline]
    fn cross(self, o: Self) -> Self {
        Vec3::cross(self, o)
    }
}
impl Cross for Vec3A {
    #[inline]
    fn cross(self, o: Self) -> Self {
        Vec3A::cross(self, o)
    }
}

/// `n / |n|`, or `None` when `|n|` is zero, denormal-tiny or not finite.
#[inline]
fn try_normalize(n: Vec3) -> Option<Vec3> {
    let len2 = n.length_squared();
    if len2 > f32::MIN_POSITIVE && len2.is_finite() {
        Some(n / len2.sqrt())
    } else {
        // Very small or very large sums: rescale before giving up (f32 squares under/overflow).
        let m = n.abs().max_element();
        if m > 0.0 && m.is_finite() {
            let s = n / m;
            Some(s / s.length())
        } else {
            None
        }
    }
}

impl Mesh {
    /// A mesh with these positions and no faces or attributes.
    #[must_use]
    pub fn new(positions: Vec<Vec3>) -> Self {
        Self {
            positions,
            normals: None,
            uvs: None,
            colors: None,
            indices: Vec::new(),
            offsets: vec![0],
            face_materials: Vec::new(),
        }
    }

    /// A triangle mesh from positions and index triples (material 0).
    #[must_use]
    pub fn from_triangles(positions: Vec<Vec3>, triangles: &[[u32; 3]]) -> Self {
        let mut m = Self::new(positions);
        m.indices.reserve(triangles.len() * 3);
        m.offsets.reserve(triangles.len());
        m.face_materials.reserve(triangles.len());
        for t in triangles {
            m.push_face(t);
        }
        m
    }

    /// A mesh from raw buffers: `indices`, `face_offsets` (face count + 1, starting at 0, ending at
    /// `indices.len()`) and one material per face; checked with [`Mesh::validate`].
    pub fn from_raw_parts(
        positions: Vec<Vec3>,
        indices: Vec<u32>,
        face_offsets: Vec<u32>,
        face_materials: Vec<u32>,
    ) -> Result<Self, MeshError> {
        let m = Self {
            positions,
            normals: None,
            uvs: None,
            colors: None,
            indices,
            offsets: face_offsets,
            face_materials,
        };
        m.validate()?;
        Ok(m)
    }

    /// Replaces the faces by the triangles `indices[3k..3k + 3]`, all with `material`.
    ///
    /// A trailing partial triangle is dropped. Indices are not checked ([`Mesh::validate`] does).
    pub fn set_triangles(&mut self, mut indices: Vec<u32>, material: u32) {
        indices.truncate(indices.len() / 3 * 3);
        let n = indices.len() / 3;
        self.offsets = (0..=n as u32).map(|k| 3 * k).collect();
        self.face_materials = vec![material; n];
        self.indices = indices;
    }

    /// Adds a face with these corners (counter-clockwise seen from outside) and material 0.
    #[inline]
    pub fn push_face(&mut self, corners: &[u32]) {
        self.push_face_with_material(corners, 0);
    }

    /// Adds a face with these corners and a material index.
    ///
    /// Nothing is checked here (faces of any length, any index); [`Mesh::validate`] checks.
    #[inline]
    pub fn push_face_with_material(&mut self, corners: &[u32], material: u32) {
        self.indices.extend_from_slice(corners);
        self.offsets.push(self.indices.len() as u32);
        self.face_materials.push(material);
    }

    /// Number of faces.
    #[inline]
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of vertices.
    #[inline]
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The corners of face `i`.
    #[inline]
    #[must_use]
    pub fn face(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// The faces, in order.
    pub fn faces(&self) -> impl ExactSizeIterator<Item = &[u32]> + '_ {
        self.offsets
            .windows(2)
            .map(|w| &self.indices[w[0] as usize..w[1] as usize])
    }

    /// All corners of all faces, face after face.
    #[inline]
    #[must_use]
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// Where each face starts in [`Mesh::indices`]; face count + 1 entries, the first 0.
    #[inline]
    #[must_use]
    pub fn face_offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// The material index of each face.
    #[inline]
    #[must_use]
    pub fn face_materials(&self) -> &[u32] {
        &self.face_materials
    }

    /// Sets the material of face `i`.
    #[inline]
    pub fn set_face_material(&mut self, i: usize, material: u32) {
        self.face_materials[i] = material;
    }

    /// Checks indices in range, faces of at least 3 corners, finite positions and attribute lengths.
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        for (name, len) in [
            ("normals", self.normals.as_ref().map(Vec::len)),
            ("uvs", self.uvs.as_ref().map(Vec::len)),
            ("colors", self.colors.as_ref().map(Vec::len)),
        ] {
            if let Some(len) = len
                && len != n
            {
                return Err(MeshError::AttributeLength {
                    attribute: name,
                    len,
                    expected: n,
                });
            }
        }
        if self.offsets.first() != Some(&0) {
            return Err(MeshError::BadOffsets("the first offset must be 0".into()));
        }
        if *self.offsets.last().unwrap_or(&0) as usize != self.indices.len() {
            return Err(MeshError::BadOffsets(format!(
                "the last offset must be the index count {}",
                self.indices.len()
            )));
        }
        if let Some(i) = self.offsets.windows(2).position(|w| w[1] < w[0]) {
            return Err(MeshError::BadOffsets(format!("offset {} decreases", i + 1)));
        }
        if self.face_materials.len() != self.face_count() {
            return Err(MeshError::AttributeLength {
                attribute: "face_materials",
                len: self.face_materials.len(),
                expected: self.face_count(),
            });
        }
        if let Some((vertex, p)) = self
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.is_finite())
        {
            return Err(MeshError::NonFinitePosition {
                vertex,
                position: p.to_array(),
            });
        }
        for (face, f) in self.faces().enumerate() {
            if f.len() < 3 {
                return Err(MeshError::FaceTooSmall {
                    face,
                    corners: f.len(),
                });
            }
            if let Some(&index) = f.iter().find(|&&i| i as usize >= n) {
                return Err(MeshError::IndexOutOfRange {
                    face,
                    index,
                    vertex_count: n,
                });
            }
        }
        Ok(())
    }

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

    /// The face normal: the normalized Newell sum `N = sum_i (v_i - v_0) x (v_{i+1} - v_0)`.
    ///
    /// That sum equals Newell's `sum_i v_i x v_{i+1}` (twice the vector area) but is taken relative
    /// to the first corner, which avoids cancellation far from the origin; for a triangle it is
    /// exactly `(b - a) x (c - a)`. Returns `Vec3::ZERO` for a degenerate face (or < 3 corners).
    #[must_use]
    pub fn face_normal(&self, i: usize) -> Vec3 {
        try_normalize(newell(&self.positions, self.face(i))).unwrap_or(Vec3::ZERO)
    }

    /// [`Mesh::face_normal`] of every face.
    #[must_use]
    pub fn face_normals(&self) -> Vec<Vec3> {
        (0..self.face_count())
            .into_par_iter()
            .map(|i| self.face_normal(i))
            .collect()
    }

    /// The mean of the corners of face `i` (`Vec3::ZERO` for an empty face).
    #[must_use]
    pub fn face_centroid(&self, i: usize) -> Vec3 {
        let f = self.face(i);
        if f.is_empty() {
            return Vec3::ZERO;
        }
        f.iter().map(|&v| self.positions[v as usize]).sum::<Vec3>() / f.len() as f32
    }

    /// [`Mesh::face_centroid`] of every face.
    #[must_use]
    pub fn face_centroids(&self) -> Vec<Vec3> {
        (0..self.face_count())
            .map(|i| self.face_centroid(i))
            .collect()
    }

    /// Smooth vertex normals by the lecture's sum of cross products, over welded positions.
    ///
    /// For each face and each corner `v` with previous corner `a` and next corner `b`, the welded
    /// position of `v` receives `(b - v) x (a - v)`; the sum is normalized:
    /// `N_v = normalize(sum over corners at v of (b - v) x (a - v))`. Larger faces weigh more (the
    /// cross product is twice the corner triangle's area). Vertices with bit-identical positions
    /// (`-0.0` = `+0.0`) share one sum, so seams (duplicated vertices for texture coordinates) do not
    /// show. A zero sum (a degenerate neighbourhood, or faces that cancel) falls back to the face
    /// normal of the first non-degenerate face using that position, else to +Y
    /// ([`FALLBACK_NORMAL`], also for unused vertices): the result is always unit length, never NaN.
    #[must_use]
    pub fn smooth_normals(&self) -> Vec<Vec3> {
        self.smooth_normals_welded(&WeldMap::new(self))
    }

    /// [`Mesh::smooth_normals`] with a precomputed [`WeldMap`] (use [`WeldMap::identity`] for none).
    ///
    /// # Panics
    /// If `weld` was built for a mesh with another vertex count.
    #[must_use]
    pub fn smooth_normals_welded(&self, weld: &WeldMap) -> Vec<Vec3> {
        assert_eq!(
            weld.ids.len(),
            self.positions.len(),
            "weld map built for another mesh"
        );
        let ids = &weld.ids;
        let mut acc = vec![Vec3A::ZERO; weld.unique];
        if self.is_all_triangles() {
            self.accumulate_triangles(ids, &mut acc);
        } else {
            self.accumulate_polygons(ids, &mut acc);
        }
        // Normalize in place; a zero vector marks "no usable sum".
        let norm =
            |n: &mut Vec3A| *n = try_normalize(Vec3::from(*n)).map_or(Vec3A::ZERO, Vec3A::from);
        if acc.len() >= PAR_MIN_VERTICES {
            acc.par_iter_mut().for_each(norm);
        } else {
            acc.iter_mut().for_each(norm);
        }
        if acc.contains(&Vec3A::ZERO) {
            self.fill_fallback(ids, &mut acc);
        }
        let gather = |&id: &u32| Vec3::from(acc[id as usize]);
        if ids.len() >= PAR_MIN_VERTICES {
            ids.par_iter().map(gather).collect()
        } else {
            ids.iter().map(gather).collect()
        }
    }

    /// True when every face has exactly three corners (offsets 0, 3, 6, ...).
    fn is_all_triangles(&self) -> bool {
        self.indices.len() == 3 * self.face_count()
            && self
                .offsets
                .iter()
                .enumerate()
                .all(|(i, &o)| o as usize == 3 * i)
    }

    /// The corner sums of a pure triangle mesh: all three corner terms of a triangle equal
    /// `(b - a) x (c - a)`, so it is computed once and added to the three welded positions.
    fn accumulate_triangles(&self, ids: &[u32], acc: &mut [Vec3A]) {
        let p = &self.positions;
        for t in self.indices.chunks_exact(3) {
            let (i0, i1, i2) = (t[0] as usize, t[1] as usize, t[2] as usize);
            let a = Vec3A::from(p[i0]);
            let n = (Vec3A::from(p[i1]) - a).cross(Vec3A::from(p[i2]) - a);
            acc[ids[i0] as usize] += n;
            acc[ids[i1] as usize] += n;
            acc[ids[i2] as usize] += n;
        }
    }

    /// The corner sums of a general polygon mesh, with unrolled triangles and quads.
    fn accumulate_polygons(&self, ids: &[u32], acc: &mut [Vec3A]) {
        let p = &self.positions;
        let at = |i: u32| Vec3A::from(p[i as usize]);
        for w in self.offsets.windows(2) {
            let f = &self.indices[w[0] as usize..w[1] as usize];
            match *f {
                [i0, i1, i2] => {
                    let a = at(i0);
                    let n = (at(i1) - a).cross(at(i2) - a);
                    acc[ids[i0 as usize] as usize] += n;
                    acc[ids[i1 as usize] as usize] += n;
                    acc[ids[i2 as usize] as usize] += n;
                }
                [i0, i1, i2, i3] => {
                    let (a, b, c, d) = (at(i0), at(i1), at(i2), at(i3));
                    acc[ids[i0 as usize] as usize] += corner_cross(d, a, b);
                    acc[ids[i1 as usize] as usize] += corner_cross(a, b, c);
                    acc[ids[i2 as usize] as usize] += corner_cross(b, c, d);
                    acc[ids[i3 as usize] as usize] += corner_cross(c, d, a);
                }
                _ => {
                    let k = f.len();
                    for c in 0..k {
                        let a = at(f[(c + k - 1) % k]);
                        let b = at(f[(c + 1) % k]);
                        acc[ids[f[c] as usize] as usize] += corner_cross(a, at(f[c]), b);
                    }
                }
            }
        }
    }

    /// Gives zero-sum positions the normal of their first non-degenerate face.
    /// Unused positions (still zero afterwards) get [`FALLBACK_NORMAL`].
    fn fill_fallback(&self, ids: &[u32], unit: &mut [Vec3A]) {
        for (fi, f) in self.faces().enumerate() {
            if f.iter()
                .all(|&v| unit[ids[v as usize] as usize] != Vec3A::ZERO)
            {
                continue;
            }
            let n = self.face_normal(fi);
            if n != Vec3::ZERO {
                for &v in f {
                    let u = &mut unit[ids[v as usize] as usize];
                    if *u == Vec3A::ZERO {
                        *u = n.into();
                    }
                }
            }
        }
        for u in unit.iter_mut().filter(|u| **u == Vec3A::ZERO) {
            *u = FALLBACK_NORMAL.into();
        }
    }

    /// This mesh with `normals = smooth_normals()`.
    #[must_use]
    pub fn with_smooth_normals(mut self) -> Self {
        self.normals = Some(self.smooth_normals());
        self
    }

    /// Smooth normals that split where faces meet at more than `crease_deg` degrees.
    ///
    /// Each corner of face `f` at welded position `P` gets the normalized sum of the corner terms
    /// `(b - v) x (a - v)` of those faces `g` at `P` whose face normals satisfy
    /// `n_f . n_g >= cos(crease)`; corners of a vertex that end with different normals are split
    /// into separate vertices (attributes copied). `crease_deg >= 180` equals
    /// [`Mesh::with_smooth_normals`] (up to rounding); `0` gives faceted normals on curved meshes.
    /// Corners of degenerate faces take the plain smooth normal.
    #[must_use]
    pub fn with_crease_normals(self, crease_deg: f32) -> Self {
        let cos_c = crease_deg.to_radians().cos();
        let weld = WeldMap::new(&self);
        let smooth = self.smooth_normals_welded(&weld);
        let fnorm = self.face_normals();
        // Per-face corner terms, parallel to `indices`.
        let mut terms = vec![Vec3::ZERO; self.indices.len()];
        for w in self.offsets.windows(2) {
            let (s, e) = (w[0] as usize, w[1] as usize);
            let k = e - s;
            for c in 0..k {
                let a = self.positions[self.indices[s + (c + k - 1) % k] as usize];
                let v = self.positions[self.indices[s + c] as usize];
                let b = self.positions[self.indices[s + (c + 1) % k] as usize];
                terms[s + c] = corner_cross(a, v, b);
            }
        }
        // Incidence lists (CSR): for each welded position, the corners (slots in `indices`) there.
        let u = weld.unique;
        let mut start = vec![0u32; u + 1];
        for &v in &self.indices {
            start[weld.ids[v as usize] as usize + 1] += 1;
        }
        for i in 0..u {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut slots = vec![0u32; self.indices.len()];
        let mut slot_face = vec![0u32; self.indices.len()];
        for (fi, w) in self.offsets.windows(2).enumerate() {
            for s in w[0]..w[1] {
                slot_face[s as usize] = fi as u32;
            }
        }
        for (s, &v) in self.indices.iter().enumerate() {
            let id = weld.ids[v as usize] as usize;
            slots[fill[id] as usize] = s as u32;
            fill[id] += 1;
        }
        // Normal of every corner.
        let corner_normal: Vec<Vec3> = (0..self.indices.len())
            .into_par_iter()
            .map(|s| {
                let v = self.indices[s] as usize;
                let nf = fnorm[slot_face[s] as usize];
                if nf == Vec3::ZERO {
                    return smooth[v];
                }
                let id = weld.ids[v] as usize;
                let sum: Vec3 = slots[start[id] as usize..start[id + 1] as usize]
                    .iter()
                    .filter(|&&t| fnorm[slot_face[t as usize] as usize].dot(nf) >= cos_c)
                    .map(|&t| terms[t as usize])
                    .sum();
                try_normalize(sum).unwrap_or(nf)
            })
            .collect();
        self.split_by_corner_normals(&corner_normal)
    }

    /// Rebuilds vertices so that each (old vertex, corner normal) pair is one vertex.
    fn split_by_corner_normals(self, corner_normal: &[Vec3]) -> Self {
        let mut keyed: Vec<(u32, [u32; 3], u32)> = self
            .indices
            .iter()
            .zip(corner_normal)
            .enumerate()
            .map(|(s, (&v, n))| (v, position_key(*n), s as u32))
            .collect();
        keyed.sort_unstable();
        let mut new_index = vec![0u32; self.indices.len()];
        let mut remap: Vec<u32> = Vec::new();
        let mut normals: Vec<Vec3> = Vec::new();
        let mut i = 0;
        while i < keyed.len() {
            let (v, k, _) = keyed[i];
            let id = remap.len() as u32;
            remap.push(v);
            normals.push(corner_normal[keyed[i].2 as usize]);
            while i < keyed.len() && keyed[i].0 == v && keyed[i].1 == k {
                new_index[keyed[i].2 as usize] = id;
                i += 1;
            }
        }
        let mut out = self.remap_vertices(&remap, new_index);
        out.normals = Some(normals);
        out
    }

    /// A mesh whose vertex `i` copies old vertex `remap[i]`, with these new indices.
    fn remap_vertices(self, remap: &[u32], indices: Vec<u32>) -> Self {
        let pick = |r: &u32| self.positions[*r as usize];
        Self {
            positions: remap.iter().map(pick).collect(),
            normals: self
                .normals
                .as_ref()
                .map(|n| remap.iter().map(|&r| n[r as usize]).collect()),
            uvs: self
                .uvs
                .as_ref()
                .map(|n| remap.iter().map(|&r| n[r as usize]).collect()),
            colors: self
                .colors
                .as_ref()
                .map(|n| remap.iter().map(|&r| n[r as usize]).collect()),
            indices,
            offsets: self.offsets,
            face_materials: self.face_materials,
        }
    }

    /// Unshared corners, each with its face normal (flat shading through vertex normals).
    ///
    /// Every corner becomes its own vertex (attributes copied); degenerate faces get +Y.
    #[must_use]
    pub fn with_face_normals(self) -> Self {
        let fnorm = self.face_normals();
        let mut normals = Vec::with_capacity(self.indices.len());
        for (fi, w) in self.offsets.windows(2).enumerate() {
            let n = if fnorm[fi] == Vec3::ZERO {
                FALLBACK_NORMAL
            } else {
                fnorm[fi]
            };
            normals.resize(normals.len() + (w[1] - w[0]) as usize, n);
        }
        let remap = self.indices.clone();
        let indices = (0..self.indices.len() as u32).collect();
        let mut out = self.remap_vertices(&remap, indices);
        out.normals = Some(normals);
        out
    }

    /// Merges vertices with identical position and identical attributes (bit for bit, `-0` = `+0`).
    ///
    /// Vertices are renumbered by first occurrence; faces and materials are kept.
    #[must_use]
    pub fn weld(&self) -> Self {
        let n = self.positions.len();
        let key = |i: usize| {
            let nk = self.normals.as_ref().map_or([0; 3], |v| position_key(v[i]));
            let uk = self.uvs.as_ref().map_or([0; 2], |v| {
                [(v[i].x + 0.0).to_bits(), (v[i].y + 0.0).to_bits()]
            });
            let ck = self
                .colors
                .as_ref()
                .map_or([0; 4], |v| v[i].to_array().map(|c| (c + 0.0).to_bits()));
            (position_key(self.positions[i]), nk, uk, ck)
        };
        let map = WeldMap::from_keys(n, key);
        let mut remap = vec![0u32; map.unique];
        for (v, &id) in map.ids.iter().enumerate().rev() {
            remap[id as usize] = v as u32;
        }
        let indices = self.indices.iter().map(|&v| map.ids[v as usize]).collect();
        self.clone().remap_vertices(&remap, indices)
    }

    /// The bounding box of the positions.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(&self.positions)
    }

    /// Applies `matrix` to positions; normals go by the inverse transpose of its 3x3 part and are
    /// renormalized (`n' = normalize((M^-1)^T n)`); a negative determinant reverses the winding of
    /// every face (corner 0 kept first) so that faces still face outward.
    ///
    /// A singular matrix cannot be inverted: normals then use the cofactor matrix
    /// `det(M) (M^-1)^T`, its continuous limit, and may end as +Y where it maps them to zero.
    pub fn transform(&mut self, matrix: Mat4) {
        for p in &mut self.positions {
            *p = matrix.transform_point3(*p);
        }
        let m3 = Mat3::from_mat4(matrix);
        let det = m3.determinant();
        if let Some(normals) = &mut self.normals {
            let nm = if det.abs() > f32::MIN_POSITIVE && det.is_finite() {
                m3.inverse().transpose()
            } else {
                cofactor(m3)
            };
            for n in normals.iter_mut() {
                *n = try_normalize(nm * *n).unwrap_or(FALLBACK_NORMAL);
            }
        }
        if det < 0.0 {
            self.reverse_winding();
        }
    }

    /// Reverses the corner order of every face, keeping corner 0 first: `(c0, ck, ..., c1)`.
    pub fn reverse_winding(&mut self) {
        for w in self.offsets.windows(2) {
            let f = &mut self.indices[w[0] as usize..w[1] as usize];
            if f.len() > 2 {
                f[1..].reverse();
            }
        }
    }

    /// Appends `other`'s vertices and faces, adding `material_offset` to its face materials.
    ///
    /// An attribute survives when either mesh has it: the missing part is filled with `other`'s
    /// (or this mesh's) smooth normals, UV (0, 0) and white. An empty mesh adopts `other`'s.
    pub fn append(&mut self, other: &Self, material_offset: u32) {
        let base = self.positions.len() as u32;
        let empty = self.positions.is_empty() && self.face_count() == 0;
        let (my_len, their_len) = (self.positions.len(), other.positions.len());
        if empty {
            self.normals.clone_from(&other.normals);
            self.uvs.clone_from(&other.uvs);
            self.colors.clone_from(&other.colors);
        } else {
            let my_smooth = if self.normals.is_none() && other.normals.is_some() {
                self.smooth_normals()
            } else {
                Vec::new()
            };
            merge(
                &mut self.normals,
                other.normals.as_ref(),
                my_len,
                their_len,
                || my_smooth,
                || other.smooth_normals(),
            );
            merge(
                &mut self.uvs,
                other.uvs.as_ref(),
                my_len,
                their_len,
                || vec![Vec2::ZERO; my_len],
                || vec![Vec2::ZERO; their_len],
            );
            merge(
                &mut self.colors,
                other.colors.as_ref(),
                my_len,
                their_len,
                || vec![Vec4::ONE; my_len],
                || vec![Vec4::ONE; their_len],
            );
        }
        self.positions.extend_from_slice(&other.positions);
        let idx_base = self.indices.len() as u32;
        self.indices.extend(other.indices.iter().map(|&i| i + base));
        self.offsets
            .extend(other.offsets[1..].iter().map(|&o| o + idx_base));
        self.face_materials
            .extend(other.face_materials.iter().map(|&m| m + material_offset));
    }

    /// Keeps only faces for which `keep(face index, corners)` holds (vertices are kept).
    pub fn retain_faces(&mut self, mut keep: impl FnMut(usize, &[u32]) -> bool) {
        let mut indices = Vec::with_capacity(self.indices.len());
        let mut offsets = Vec::with_capacity(self.offsets.len());
        let mut mats = Vec::with_capacity(self.face_materials.len());
        offsets.push(0);
        for (fi, f) in self.faces().enumerate() {
            if keep(fi, f) {
                indices.extend_from_slice(f);
                offsets.push(indices.len() as u32);
                mats.push(self.face_materials[fi]);
            }
        }
        self.indices = indices;
        self.offsets = offsets;
        self.face_materials = mats;
    }
}

/// Concatenates an optional attribute, filling the side that lacks it.
fn merge<T: Clone>(
    mine: &mut Option<Vec<T>>,
    theirs: Option<&Vec<T>>,
    my_len: usize,
    their_len: usize,
    fill_mine: impl FnOnce() -> Vec<T>,
    fill_theirs: impl FnOnce() -> Vec<T>,
) {
    match (mine.as_mut(), theirs) {
        (Some(m), Some(t)) => m.extend_from_slice(t),
        (Some(m), None) => m.extend(fill_theirs().into_iter().take(their_len)),
        (None, Some(t)) => {
            let mut v = fill_mine();
            v.truncate(my_len);
            v.extend_from_slice(t);
            *mine = Some(v);
        }
        (None, None) => {}
    }
}

/// The Newell sum (twice the vector area) of a polygon, taken relative to its first corner.
#[inline]
fn newell(p: &[Vec3], f: &[u32]) -> Vec3 {
    if f.len() < 3 {
        return Vec3::ZERO;
    }
    let o = p[f[0] as usize];
    let mut n = Vec3::ZERO;
    for w in f[1..].windows(2) {
        n += (p[w[0] as usize] - o).cross(p[w[1] as usize] - o);
    }
    n
}

/// The cofactor matrix `det(M) (M^-1)^T`, defined for singular `M` too.
fn cofactor(m: Mat3) -> Mat3 {
    Mat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    )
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
