//! Normals by the lecture's formulas: the Newell face normal, smooth vertex normals as the sum
//! of corner cross products over welded positions, crease splitting, and faceted normals.

use glam::{Vec3, Vec3A};
use rayon::prelude::*;

use super::Mesh;
use super::weld::{WeldMap, position_key};

/// Vertices below this count are normalized on one thread: spawning costs more than it saves.
const PAR_MIN_VERTICES: usize = 1 << 15;

/// The normal used where nothing better exists (an isolated degenerate face): +Y.
pub const FALLBACK_NORMAL: Vec3 = Vec3::Y;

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
pub(super) fn try_normalize(n: Vec3) -> Option<Vec3> {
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
}

/// The Newell sum (twice the vector area) of a polygon, taken relative to its first corner.
#[inline]
pub(super) fn newell(p: &[Vec3], f: &[u32]) -> Vec3 {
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
