//! MikkTSpace tangents of a triangle mesh (through `bevy_mikktspace`, a byte-identical safe
//! port of Mikkelsen's reference code), with vertices split where their corners disagree.

use std::collections::HashMap;

use glam::{Vec2, Vec3, Vec4};

use crate::{ExtraAttributes, Mesh};

/// The triangles, read by MikkTSpace corner by corner, and the tangent it gives each corner.
struct Corners<'a> {
    mesh: &'a Mesh,
    normals: &'a [Vec3],
    uvs: &'a [Vec2],
    tangents: Vec<Option<Vec4>>,
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.face_count()
    }

    fn num_vertices_of_face(&self, face: usize) -> usize {
        self.mesh.face(face).len()
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.mesh.face(face)[vert] as usize].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.mesh.face(face)[vert] as usize].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.mesh.face(face)[vert] as usize].to_array()
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        // MikkTSpace's bitangent follows increasing v; glTF's, `cross(N, T) w`, points up the
        // image, towards decreasing v (its normal maps have +Y up and UV (0, 0) at the top
        // left): the handedness is negated, as three.js does for glTF (`negateSign`).
        // A zero tangent (a corner whose UVs are degenerate) counts as none.
        self.tangents[3 * face + vert] = tangent_space
            .map(|t| {
                let [x, y, z, w] = t.tangent_encoded();
                Vec4::new(x, y, z, -w)
            })
            .filter(|t| t.truncate().length_squared() > 1e-12);
    }
}

/// Gives `mesh` (triangles only, with normals) MikkTSpace tangents from its texture coordinate
/// set `set` (0: [`Mesh::uvs`], 1: [`ExtraAttributes::uvs1`]), stored in
/// [`ExtraAttributes::tangents`], in glTF's convention: `T` along increasing u, and
/// `cross(N, T) w` along decreasing v (up the image), which is MikkTSpace's handedness negated.
///
/// MikkTSpace gives a tangent per triangle corner; where the corners of one vertex get different
/// tangents (UV seams, mirrored halves) the vertex is duplicated, with every other attribute
/// copied, and the later corners refer to the copy. Vertices whose corners agree keep their
/// index, so a mesh without such splits keeps its vertices and faces as they were. A corner
/// MikkTSpace leaves without a tangent, or with a zero one (degenerate UVs without neighbours),
/// gets a unit vector perpendicular to its normal, handedness +1.
///
/// Returns `false`, changing nothing, where the mesh has no such UV set or no normals, or a face
/// is not a triangle.
pub fn generate_mikktspace(mesh: &mut Mesh, extra: &mut ExtraAttributes, set: u32) -> bool {
    let uvs = match set {
        0 => mesh.uvs.clone(),
        1 => extra.uvs1.clone(),
        _ => None,
    };
    let (Some(uvs), Some(normals)) = (uvs, mesh.normals.clone()) else {
        return false;
    };
    if mesh.faces().any(|f| f.len() != 3) {
        return false;
    }
    let mut corners = Corners {
        mesh: &*mesh,
        normals: &normals,
        uvs: &uvs,
        tangents: vec![None; 3 * mesh.face_count()],
    };
    if bevy_mikktspace::generate_tangents(&mut corners).is_err() {
        return false;
    }
    let corner_tangents = corners.tangents;
    let fallback = |v: usize| normals[v].any_orthonormal_vector().extend(1.0);

    let n = mesh.vertex_count();
    let mut tangents: Vec<Option<Vec4>> = vec![None; n];
    let mut copies: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    let mut source: Vec<u32> = Vec::new();
    let mut indices = Vec::with_capacity(3 * mesh.face_count());
    for (c, &v) in mesh.indices().iter().enumerate() {
        let t = corner_tangents[c].unwrap_or_else(|| fallback(v as usize));
        let slot = &mut tangents[v as usize];
        let index = match slot {
            None => {
                *slot = Some(t);
                v
            }
            Some(kept) if kept.to_array().map(f32::to_bits) == t.to_array().map(f32::to_bits) => v,
            Some(_) => *copies
                .entry((v, t.to_array().map(f32::to_bits)))
                .or_insert_with(|| {
                    source.push(v);
                    tangents.len() as u32 + source.len() as u32 - 1
                }),
        };
        indices.push(index);
    }
    let mut all: Vec<Vec4> = tangents
        .iter()
        .enumerate()
        .map(|(v, t)| t.unwrap_or_else(|| fallback(v)))
        .collect();
    if !source.is_empty() {
        let mut extra_tangents = vec![Vec4::ZERO; source.len()];
        for (&(_, bits), &index) in &copies {
            extra_tangents[index as usize - n] = Vec4::from_array(bits.map(f32::from_bits));
        }
        all.extend(extra_tangents);
        duplicate(mesh, extra, &source);
        let materials = mesh.face_materials().to_vec();
        mesh.set_triangles(indices, 0);
        for (face, material) in materials.into_iter().enumerate() {
            mesh.set_face_material(face, material);
        }
    }
    extra.tangents = Some(all);
    true
}

/// Appends copies of the vertices `source` (every attribute of the mesh and of `extra`).
fn duplicate(mesh: &mut Mesh, extra: &mut ExtraAttributes, source: &[u32]) {
    fn copy<T: Copy>(v: &mut Vec<T>, source: &[u32]) {
        let more: Vec<T> = source.iter().map(|&s| v[s as usize]).collect();
        v.extend(more);
    }
    copy(&mut mesh.positions, source);
    if let Some(v) = &mut mesh.normals {
        copy(v, source);
    }
    if let Some(v) = &mut mesh.uvs {
        copy(v, source);
    }
    if let Some(v) = &mut mesh.colors {
        copy(v, source);
    }
    if let Some(v) = &mut extra.uvs1 {
        copy(v, source);
    }
}
