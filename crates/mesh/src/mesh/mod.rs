//! The polygon mesh: shared vertices with optional attributes, faces of any length in a flat
//! index buffer with a material each, and what edits it as a whole (validation, appending,
//! keeping faces, reversing the winding).
//!
//! Its other jobs are apart: `normals` (Newell face normals, the lecture's smooth vertex
//! normals, creases), `triangulate` (fans and ear clipping), `weld` (vertices grouped by
//! position), `transform` (the object-to-world matrix and its action on a mesh), `bounds`.

mod bounds;
mod normals;
mod transform;
mod triangulate;
mod weld;

use glam::{Vec2, Vec3, Vec4};

pub use bounds::Aabb;
pub use normals::FALLBACK_NORMAL;
pub use transform::Transform;
pub use triangulate::Triangulation;
pub use weld::WeldMap;

use crate::MeshError;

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
