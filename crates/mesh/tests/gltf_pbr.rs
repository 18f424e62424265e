//! Tangents (from the file and MikkTSpace), the glTF material maps and extensions, from files
//! built in a temporary folder.
#![cfg(feature = "gltf")]

use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat3, Quat, Vec2, Vec3, Vec4};
use illum_mesh::{
    ExtraAttributes, LoadOptions, Mesh, ModelMaterial, TextureTransform, generate_mikktspace,
    gltf_extensions, load_gltf,
};

/// A unit cube with its own four vertices per face, `uv = (s, t)` over each face, and the
/// tangents glTF gives that parametrisation: `T = dP/du`, `w` such that `cross(N, T) w` is
/// `-dP/dv` (up the image, v runs down it). Faces alternate the direction of v
/// (`+-cross(N, U)`) and so `w = -1` and `w = +1`; corners counter-clockwise from outside.
/// Positions, normals, UVs, tangents and triangle indices.
type Cube = (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<Vec4>, Vec<u16>);

fn cube() -> Cube {
    let (mut p, mut n, mut uv, mut t, mut idx) = (vec![], vec![], vec![], vec![], vec![]);
    for (k, normal) in [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ]
    .into_iter()
    .enumerate()
    {
        let u_axis = normal.any_orthonormal_vector();
        let w = if k % 2 == 0 { 1.0 } else { -1.0 };
        let v_axis = normal.cross(u_axis) * w;
        let base = p.len() as u16;
        for (s, r) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
            p.push(0.5 * normal + (s - 0.5) * u_axis + (r - 0.5) * v_axis);
            n.push(normal);
            uv.push(Vec2::new(s, r));
            t.push(u_axis.extend(-w));
        }
        // (U, V, N) is right-handed for w = +1: corners 0, 1, 2, 3 run counter-clockwise.
        let quad: [u16; 6] = if w > 0.0 {
            [0, 1, 2, 0, 2, 3]
        } else {
            [0, 2, 1, 0, 3, 2]
        };
        idx.extend(quad.iter().map(|&i| base + i));
    }
    (p, n, uv, t, idx)
}

fn mesh_of(p: &[Vec3], n: &[Vec3], uv: &[Vec2], idx: &[u16]) -> Mesh {
    let tris: Vec<[u32; 3]> = idx
        .chunks(3)
        .map(|c| [u32::from(c[0]), u32::from(c[1]), u32::from(c[2])])
        .collect();
    let mut m = Mesh::from_triangles(p.to_vec(), &tris);
    m.normals = Some(n.to_vec());
    m.uvs = Some(uv.to_vec());
    m
}

#[test]
fn mikktspace_gives_a_cube_its_analytic_tangents() {
    let (p, n, uv, t, idx) = cube();
    let mut mesh = mesh_of(&p, &n, &uv, &idx);
    let mut extra = ExtraAttributes::default();
    assert!(generate_mikktspace(&mut mesh, &mut extra, 0));
    // No vertex is split: each face's corners agree.
    assert_eq!(mesh.vertex_count(), 24);
    let got = extra.tangents.unwrap();
    for (i, (g, want)) in got.iter().zip(&t).enumerate() {
        assert!((*g - *want).length() < 1e-5, "vertex {i}: {g} vs {want}");
    }
    // Without the UV set there is nothing to derive tangents from.
    let mut extra = ExtraAttributes::default();
    assert!(!generate_mikktspace(&mut mesh, &mut extra, 1));
    assert!(extra.tangents.is_none());
}

#[test]
fn mikktspace_splits_a_mirrored_seam() {
    // Two quads in z = 0 sharing the edge x = 0; u = |x| mirrors the right half onto the left.
    // v = 1 - y, so up the image is +Y. Left: T = dP/du = -X, cross(Z, -X) = -Y: w = -1.
    // Right: T = +X, cross(Z, X) = +Y: w = +1.
    let p = [
        (-1.0, 0.0),
        (0.0, 0.0),
        (0.0, 1.0),
        (-1.0, 1.0),
        (1.0, 0.0),
        (1.0, 1.0),
    ]
    .map(|(x, y)| Vec3::new(x, y, 0.0))
    .to_vec();
    let uv: Vec<Vec2> = p.iter().map(|q| Vec2::new(q.x.abs(), 1.0 - q.y)).collect();
    let idx = [0u16, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2];
    let mut mesh = mesh_of(&p, &[Vec3::Z; 6], &uv, &idx);
    let mut extra = ExtraAttributes::default();
    assert!(generate_mikktspace(&mut mesh, &mut extra, 0));
    // The two seam vertices get a copy each for the right half.
    assert_eq!(mesh.vertex_count(), 8);
    mesh.validate().unwrap();
    let t = extra.tangents.unwrap();
    assert_eq!(t.len(), 8);
    for (f, face) in mesh.faces().enumerate() {
        let want = if f < 2 {
            Vec4::new(-1.0, 0.0, 0.0, -1.0)
        } else {
            Vec4::new(1.0, 0.0, 0.0, 1.0)
        };
        for &v in face {
            assert!(
                (t[v as usize] - want).length() < 1e-5,
                "face {f} vertex {v}: {}",
                t[v as usize]
            );
            // Copies carry the other attributes of their source.
            let q = mesh.positions[v as usize];
            assert_eq!(
                mesh.uvs.as_ref().unwrap()[v as usize],
                Vec2::new(q.x.abs(), 1.0 - q.y)
            );
        }
    }
}

fn bytes_of(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A glTF of the cube twice: node 0 with TANGENT, node 1 (turned a quarter about Y and
/// mirrored in x) without, both with the normal-mapped material 0; node 2 a primitive without a
/// TEXCOORD_0 for material 1, whose normal map reads TEXCOORD_1.
fn write_cube_gltf(dir: &Path) -> PathBuf {
    let (p, n, uv, t, idx) = cube();
    let flat3 = |v: &[Vec3]| bytes_of(&v.iter().flat_map(Vec3::to_array).collect::<Vec<_>>());
    let mut buf = Vec::new();
    let mut views = Vec::new();
    let mut push = |buf: &mut Vec<u8>, data: Vec<u8>| {
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {}, "byteLength": {}}}"#,
            buf.len(),
            data.len()
        ));
        buf.extend(data);
        while !buf.len().is_multiple_of(4) {
            buf.push(0);
        }
    };
    push(&mut buf, flat3(&p));
    push(&mut buf, flat3(&n));
    push(
        &mut buf,
        bytes_of(&uv.iter().flat_map(Vec2::to_array).collect::<Vec<_>>()),
    );
    push(
        &mut buf,
        bytes_of(&t.iter().flat_map(Vec4::to_array).collect::<Vec<_>>()),
    );
    push(&mut buf, idx.iter().flat_map(|i| i.to_le_bytes()).collect());
    let uv1: Vec<f32> = uv.iter().flat_map(|x| [x.x * 0.5, x.y * 0.25]).collect();
    push(&mut buf, bytes_of(&uv1));
    let data = base64::engine::general_purpose::STANDARD.encode(&buf);
    let json = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_texture_transform", "KHR_materials_unlit", "KHR_materials_emissive_strength", "KHR_materials_clearcoat"],
  "scene": 0,
  "scenes": [{{"nodes": [0, 1, 2]}}],
  "nodes": [
    {{"mesh": 0}},
    {{"mesh": 1, "translation": [3, 0, 0], "rotation": [0, 0.70710677, 0, 0.70710677], "scale": [-1, 1, 1]}},
    {{"mesh": 2}}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TANGENT": 3}}, "indices": 4, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}}, "indices": 4, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_1": 5}}, "indices": 4, "material": 1}}]}}
  ],
  "materials": [
    {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0, "extensions": {{"KHR_texture_transform":
        {{"offset": [0.5, 0.25], "rotation": 0.5, "scale": [2, 3], "texCoord": 1}}}}}}}},
     "normalTexture": {{"index": 0, "scale": 0.75, "extensions": {{"KHR_texture_transform": {{"scale": [4, 4]}}}}}},
     "occlusionTexture": {{"index": 0, "strength": 0.5, "texCoord": 1}},
     "emissiveFactor": [1, 0.5, 0],
     "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": 4}}}}}},
    {{"normalTexture": {{"index": 0, "texCoord": 1}}, "extensions": {{"KHR_materials_unlit": {{}}}}}}
  ],
  "textures": [{{"source": 0}}],
  "images": [{{"uri": "checker.png"}}],
  "buffers": [{{"byteLength": {len}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [{views}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 24, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}},
    {{"bufferView": 1, "componentType": 5126, "count": 24, "type": "VEC3"}},
    {{"bufferView": 2, "componentType": 5126, "count": 24, "type": "VEC2"}},
    {{"bufferView": 3, "componentType": 5126, "count": 24, "type": "VEC4"}},
    {{"bufferView": 4, "componentType": 5123, "count": 36, "type": "SCALAR"}},
    {{"bufferView": 5, "componentType": 5126, "count": 24, "type": "VEC2"}}
  ]
}}"#,
        len = buf.len(),
        views = views.join(", "),
    );
    let path = dir.join("cube.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn file_tangents_and_mikktspace_tangents_agree() {
    let dir = tempfile::tempdir().unwrap();
    let model = load_gltf(&write_cube_gltf(dir.path()), &LoadOptions::default()).unwrap();
    assert_eq!(model.mesh.vertex_count(), 72, "{:?}", model.notes);
    let tangents = model.extra_attributes.tangents.as_ref().unwrap();
    let normals = model.mesh.normals.as_ref().unwrap();
    let (_, _, _, file, _) = cube();
    // Node 0: the file's tangents, unchanged.
    assert_eq!(&tangents[..24], &file[..]);
    // Node 1: MikkTSpace's, moved by the node's matrix M (a quarter turn about Y after a mirror
    // in x): xyz = normalize(M T), w = -w because det M < 0. They agree with the file's moved
    // the same way.
    let m3 = Mat3::from_quat(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2))
        * Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0));
    for i in 0..24 {
        let want = (m3 * file[i].truncate()).normalize().extend(-file[i].w);
        let got = tangents[24 + i];
        assert!((got - want).length() < 1e-5, "vertex {i}: {got} vs {want}");
        // Still a frame: T is perpendicular to the moved normal.
        assert!(got.truncate().dot(normals[24 + i]).abs() < 1e-5);
    }
    // Node 2: MikkTSpace from TEXCOORD_1, which stretches u and v differently but keeps their
    // directions: the same tangents as the file's.
    for i in 0..24 {
        assert!((tangents[48 + i] - file[i]).length() < 1e-5, "vertex {i}");
    }
    let uvs1 = model.extra_attributes.uvs1.as_ref().unwrap();
    assert_eq!(uvs1[..48], [Vec2::ZERO; 48]);
    assert_eq!(uvs1[48 + 2], Vec2::new(0.5, 0.25));
}

#[test]
fn material_maps_and_extensions_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_cube_gltf(dir.path());
    let model = load_gltf(&path, &LoadOptions::default()).unwrap();
    let ModelMaterial::Gltf(m) = &model.materials[0] else {
        panic!("not a glTF material");
    };
    let base = m.base_color_texture.as_ref().unwrap();
    // texCoord 1 from KHR_texture_transform's override.
    assert_eq!(base.tex_coord, 1);
    assert_eq!(
        base.transform,
        Some(TextureTransform {
            offset: Vec2::new(0.5, 0.25),
            rotation: 0.5,
            scale: Vec2::new(2.0, 3.0)
        })
    );
    let normal = m.normal_texture.as_ref().unwrap();
    assert_eq!(normal.scale, 0.75);
    assert_eq!(normal.texture.tex_coord, 0);
    assert_eq!(normal.texture.transform.unwrap().scale, Vec2::splat(4.0));
    let occlusion = m.occlusion_texture.as_ref().unwrap();
    assert_eq!((occlusion.strength, occlusion.texture.tex_coord), (0.5, 1));
    assert!(occlusion.texture.transform.is_none());
    // emissiveFactor times KHR_materials_emissive_strength.
    assert_eq!(m.emissive, [4.0, 2.0, 0.0]);
    assert!(!m.unlit);
    let ModelMaterial::Gltf(m1) = &model.materials[1] else {
        panic!("not a glTF material");
    };
    assert!(m1.unlit);
    assert!(m1.occlusion_texture.is_none());

    let ext = gltf_extensions(&path).unwrap();
    assert_eq!(ext.used.len(), 4);
    assert!(ext.required.is_empty());
    assert_eq!(ext.ignored(), ["KHR_materials_clearcoat"]);
}

#[test]
fn a_normal_map_without_its_uv_set_is_noted() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_cube_gltf(dir.path());
    // Material 1 reads TEXCOORD_1; give mesh 2 TEXCOORD_0 instead.
    let json = std::fs::read_to_string(&path)
        .unwrap()
        .replace(r#""TEXCOORD_1": 5"#, r#""TEXCOORD_0": 5"#);
    std::fs::write(&path, json).unwrap();
    let model = load_gltf(&path, &LoadOptions::default()).unwrap();
    assert!(
        model
            .notes
            .iter()
            .any(|n| n.contains("mesh 2 primitive 0") && n.contains("TEXCOORD_1")),
        "{:?}",
        model.notes
    );
    // Its vertices have no tangent: zeros.
    let t = model.extra_attributes.tangents.as_ref().unwrap();
    assert_eq!(t[48..], [Vec4::ZERO; 24]);
}
