//! glTF loading from hand-written JSON and little binary buffers in a temporary folder.
#![cfg(feature = "gltf")]

use glam::{Vec2, Vec3, Vec4};
use illum_mesh::{
    AlphaMode, ImageSource, LoadOptions, MeshError, Model, ModelLightKind, ModelMaterial, Wrap,
    load, load_gltf,
};
use std::path::{Path, PathBuf};

/// The binary buffer: triangle positions, normals, u16 indices, u8 colours, u16 UVs, square positions.
fn buffer(indices: [u16; 3]) -> Vec<u8> {
    let mut b = Vec::new();
    let f =
        |b: &mut Vec<u8>, v: &[f32]| v.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    f(&mut b, &[0., 0., 0., 1., 0., 0., 0., 1., 0.]); // 0..36
    f(&mut b, &[0., 0., 1., 0., 0., 1., 0., 0., 1.]); // 36..72
    for i in indices {
        b.extend_from_slice(&i.to_le_bytes()); // 72..78
    }
    b.extend_from_slice(&[0, 0]); // 78..80 padding
    b.extend_from_slice(&[255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 128]); // 80..92
    for i in [0u16, 0, 65535, 0, 0, 65535] {
        b.extend_from_slice(&i.to_le_bytes()); // 92..104
    }
    f(&mut b, &[0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.]); // 104..152
    assert_eq!(b.len(), 152);
    b
}

fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// The document; `BUFFER` is replaced by the buffer object, `REQUIRED` by extensionsRequired.
const DOC: &str = r#"{
  "asset": {"version": "2.0"},
  "extensionsUsed": ["KHR_lights_punctual"],
  REQUIRED
  "extensions": {"KHR_lights_punctual": {"lights": [
    {"type": "spot", "color": [1, 0.5, 0.25], "intensity": 20, "range": 9,
     "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]}},
  "scene": 0,
  "scenes": [{"nodes": [0, 4]}],
  "nodes": [
    {"name": "parent", "translation": [10, 0, 0], "children": [1, 2, 3]},
    {"name": "mirror", "scale": [-1, 1, 1], "mesh": 0},
    {"translation": [0, 0, 5], "camera": 0},
    {"rotation": [-0.70710677, 0, 0, 0.70710677], "extensions": {"KHR_lights_punctual": {"light": 0}}},
    {"translation": [0, 0, -3], "mesh": 1}
  ],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "aspectRatio": 1.5, "znear": 0.1, "zfar": 100}}],
  "meshes": [
    {"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "COLOR_0": 3, "TEXCOORD_0": 4}, "indices": 2, "material": 0}]},
    {"primitives": [
      {"attributes": {"POSITION": 5}, "mode": 5},
      {"attributes": {"POSITION": 5}, "mode": 6},
      {"attributes": {"POSITION": 5}, "mode": 0}]}
  ],
  "materials": [{"name": "paint",
    "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1, 1], "metallicFactor": 0.1, "roughnessFactor": 0.7,
                             "baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 1}},
    "emissiveFactor": [0.1, 0, 0], "emissiveTexture": {"index": 0, "texCoord": 1}, "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": true}],
  "textures": [{"source": 0, "sampler": 0}, {"source": 1}],
  "samplers": [{"wrapS": 33071, "wrapT": 33648}],
  "images": [{"uri": "tex%20ture.png"}, {"uri": "mr.png"}],
  "buffers": [BUFFER],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 36},
    {"buffer": 0, "byteOffset": 36, "byteLength": 36},
    {"buffer": 0, "byteOffset": 72, "byteLength": 6},
    {"buffer": 0, "byteOffset": 80, "byteLength": 12},
    {"buffer": 0, "byteOffset": 92, "byteLength": 12},
    {"buffer": 0, "byteOffset": 104, "byteLength": 48}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"},
    {"bufferView": 3, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC4"},
    {"bufferView": 4, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC2"},
    {"bufferView": 5, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}
  ]
}"#;

fn doc(buffer: &str, required: &str) -> String {
    DOC.replace("BUFFER", buffer).replace("REQUIRED", required)
}

fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b);
    out
}

fn write(dir: &Path, name: &str, data: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, data).unwrap();
    p
}

fn check_model(m: &Model, dir: &Path) {
    let mesh = &m.mesh;
    mesh.validate().unwrap();
    // The mirrored triangle (T(10,0,0) S(-1,1,1)), then the strip and the fan at z = -3.
    assert_eq!(mesh.face_count(), 5);
    assert_eq!(
        &mesh.positions[..3],
        &[
            Vec3::new(10., 0., 0.),
            Vec3::new(9., 0., 0.),
            Vec3::new(10., 1., 0.)
        ]
    );
    // The negative determinant reversed the winding (corner 0 kept): the face still faces +Z.
    assert_eq!(mesh.face(0), &[0, 2, 1]);
    assert_eq!(mesh.face_normal(0), Vec3::Z);
    let normals = mesh.normals.as_ref().unwrap();
    assert!(normals[..3].iter().all(|&n| n == Vec3::Z));
    // Strip: (v0, v1, v2), (v1, v3, v2); fan: (v1, v2, v0), (v2, v3, v0); vertices 3..7 and 7..11.
    assert_eq!(mesh.face(1), &[3, 4, 5]);
    assert_eq!(mesh.face(2), &[4, 6, 5]);
    assert_eq!(mesh.face(3), &[8, 9, 7]);
    assert_eq!(mesh.face(4), &[9, 10, 7]);
    assert_eq!(mesh.positions[6], Vec3::new(1., 1., -3.));
    assert_eq!(mesh.face_normal(2), Vec3::Z);
    // Normalized integer attributes; the primitives without them are filled white / (0, 0).
    let colors = mesh.colors.as_ref().unwrap();
    assert_eq!(
        &colors[..3],
        &[
            Vec4::new(1., 0., 0., 1.),
            Vec4::new(0., 1., 0., 1.),
            Vec4::new(0., 0., 1., 128. / 255.)
        ]
    );
    assert_eq!(colors[3], Vec4::ONE);
    let uvs = mesh.uvs.as_ref().unwrap();
    assert_eq!(&uvs[..4], &[Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ZERO]);
    // Materials: "paint", then the default for the primitives without one.
    assert_eq!(mesh.face_materials(), &[0, 1, 1, 1, 1]);
    let ModelMaterial::Gltf(paint) = &m.materials[0] else {
        panic!("not glTF")
    };
    assert_eq!(paint.name.as_deref(), Some("paint"));
    assert_eq!(paint.base_color, [0.5, 0.25, 1.0, 1.0]);
    assert_eq!((paint.metallic, paint.roughness), (0.1, 0.7));
    assert_eq!(paint.emissive, [0.1, 0.0, 0.0]);
    assert_eq!(
        (paint.alpha_mode, paint.alpha_cutoff, paint.double_sided),
        (AlphaMode::Mask, 0.3, true)
    );
    let tex = paint.base_color_texture.as_ref().unwrap();
    assert_eq!(tex.image, ImageSource::Path(dir.join("tex ture.png")));
    assert_eq!(
        (tex.wrap_s, tex.wrap_t, tex.tex_coord),
        (Wrap::ClampToEdge, Wrap::MirroredRepeat, 0)
    );
    // The metallic-roughness texture has no sampler (repeat); the emissive one names set 1.
    let mr = paint.metallic_roughness_texture.as_ref().unwrap();
    assert_eq!(mr.image, ImageSource::Path(dir.join("mr.png")));
    assert_eq!(
        (mr.wrap_s, mr.wrap_t, mr.tex_coord),
        (Wrap::Repeat, Wrap::Repeat, 0)
    );
    let e = paint.emissive_texture.as_ref().unwrap();
    assert_eq!(e.image, ImageSource::Path(dir.join("tex ture.png")));
    assert_eq!(
        (e.wrap_s, e.wrap_t, e.tex_coord),
        (Wrap::ClampToEdge, Wrap::MirroredRepeat, 1)
    );
    let ModelMaterial::Gltf(def) = &m.materials[1] else {
        panic!("not glTF")
    };
    assert_eq!((def.base_color, def.metallic), ([1.0; 4], 1.0));
    // Camera at (10, 0, 5) looking down -Z; the spot light at (10, 0, 0) looking down -Y.
    let cam = &m.cameras[0];
    assert_eq!(
        (cam.eye, cam.forward, cam.up),
        (Vec3::new(10., 0., 5.), Vec3::NEG_Z, Vec3::Y)
    );
    assert!((cam.yfov_deg - 0.8f32.to_degrees()).abs() < 1e-5);
    assert_eq!(
        (cam.aspect, cam.znear, cam.zfar),
        (Some(1.5), 0.1, Some(100.0))
    );
    let light = &m.lights[0];
    assert_eq!(
        light.kind,
        ModelLightKind::Spot {
            inner_cone: 0.2,
            outer_cone: 0.5
        }
    );
    assert_eq!(
        (light.color, light.intensity, light.range),
        ([1.0, 0.5, 0.25], 20.0, Some(9.0))
    );
    assert!((light.position - Vec3::new(10., 0., 0.)).length() < 1e-6);
    assert!(
        (light.direction - Vec3::NEG_Y).length() < 1e-6,
        "{}",
        light.direction
    );
    assert!(m.notes.iter().any(|n| n.contains("point or line")));
}

#[test]
fn embedded_external_and_binary_files_load_the_same_model() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = buffer([0, 1, 2]);
    let embedded = doc(
        &format!(
            r#"{{"byteLength": 152, "uri": "data:application/octet-stream;base64,{}"}}"#,
            base64(&bin)
        ),
        "",
    );
    let a = load(
        &write(d, "embedded.gltf", embedded.as_bytes()),
        &LoadOptions::default(),
    )
    .unwrap();
    check_model(&a, d);
    write(d, "data 1.bin", &bin);
    let external = doc(r#"{"byteLength": 152, "uri": "data%201.bin"}"#, "");
    let b = load(
        &write(d, "external.gltf", external.as_bytes()),
        &LoadOptions::default(),
    )
    .unwrap();
    check_model(&b, d);
    let binary = glb(&doc(r#"{"byteLength": 152}"#, ""), &bin);
    let c = load(&write(d, "model.glb", &binary), &LoadOptions::default()).unwrap();
    check_model(&c, d);
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.mesh, c.mesh);
}

#[test]
fn truncated_buffers_name_the_buffer() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = buffer([0, 1, 2]);
    let binary = glb(&doc(r#"{"byteLength": 152}"#, ""), &bin);
    let cut = write(d, "cut.glb", &binary[..binary.len() - 20]);
    let e = load_gltf(&cut, &LoadOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: buffer 0: 132 bytes, but byteLength is 152 (truncated file?)",
            cut.display()
        )
    );
    write(d, "short.bin", &bin[..100]);
    let p = write(
        d,
        "short.gltf",
        doc(r#"{"byteLength": 152, "uri": "short.bin"}"#, "").as_bytes(),
    );
    let e = load_gltf(&p, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, MeshError::Gltf { element, .. } if element == "buffer 0"),
        "{e}"
    );
    let p = write(
        d,
        "nobin.gltf",
        doc(r#"{"byteLength": 152, "uri": "absent.bin"}"#, "").as_bytes(),
    );
    let e = load_gltf(&p, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("buffer 0") && e.contains("absent.bin"), "{e}");
    // A header cut inside the JSON chunk.
    let p = write(d, "stub.glb", &binary[..30]);
    assert!(
        load_gltf(&p, &LoadOptions::default())
            .unwrap_err()
            .to_string()
            .contains("glb")
    );
    let p = write(d, "tiny.glb", b"glTF");
    assert!(load_gltf(&p, &LoadOptions::default()).is_err());
}

#[test]
fn bad_documents_are_typed_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let buf = |idx| {
        format!(
            r#"{{"byteLength": 152, "uri": "data:application/octet-stream;base64,{}"}}"#,
            base64(&buffer(idx))
        )
    };
    // Unsupported required extensions, all listed.
    let p = write(d, "ext.gltf", doc(&buf([0, 1, 2]), r#""extensionsRequired": ["KHR_draco_mesh_compression", "KHR_lights_punctual", "EXT_meshopt_compression"],"#).as_bytes());
    let e = load_gltf(&p, &LoadOptions::default()).unwrap_err();
    let MeshError::UnsupportedExtensions { extensions, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(
        extensions,
        &["KHR_draco_mesh_compression", "EXT_meshopt_compression"]
    );
    // Index out of range names the accessor.
    let p = write(d, "index.gltf", doc(&buf([0, 1, 7]), "").as_bytes());
    let e = load_gltf(&p, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("index.gltf: accessor 2: index 7 out of range (3 vertices)"),
        "{e}"
    );
    // Too many triangles: 1 + 2 + 2 before anything is read.
    let p = write(d, "ok.gltf", doc(&buf([0, 1, 2]), "").as_bytes());
    let e = load_gltf(&p, &LoadOptions { max_triangles: 4 }).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::TooManyTriangles {
                count: 5,
                limit: 4,
                ..
            }
        ),
        "{e}"
    );
    // A node cycle is an error, not a stack overflow.
    let cyclic = doc(&buf([0, 1, 2]), "").replace(
        r#"{"translation": [0, 0, -3], "mesh": 1}"#,
        r#"{"mesh": 1, "children": [0]}"#,
    );
    let p = write(d, "cycle.gltf", cyclic.as_bytes());
    let e = load_gltf(&p, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("node"), "{e}");
    // Broken JSON names the line.
    let p = write(
        d,
        "broken.gltf",
        b"{\n \"asset\": {\"version\": \"2.0\"},\n oops\n}",
    );
    let e = load_gltf(&p, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("JSON line 3"), "{e}");
}

#[test]
fn hierarchy_composes_parent_times_child() {
    // gltf-json round trip: a chain of three nodes, each translating by +1 x and rotating 90
    // degrees about Y; the leaf's mesh origin lands at R(0) T + R(90) T + R(180) T = (1,0,0) +
    // (0,0,-1) + (-1,0,0) = (0, 0, -1).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let q = [
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
    ];
    let node = |child: Option<u32>, mesh: bool| {
        format!(
            r#"{{"translation": [1, 0, 0], "rotation": [{}, {}, {}, {}]{}{}}}"#,
            q[0],
            q[1],
            q[2],
            q[3],
            child
                .map(|c| format!(r#", "children": [{c}]"#))
                .unwrap_or_default(),
            if mesh { r#", "mesh": 0"# } else { "" }
        )
    };
    let json = doc(
        &format!(
            r#"{{"byteLength": 152, "uri": "data:application/octet-stream;base64,{}"}}"#,
            base64(&buffer([0, 1, 2]))
        ),
        "",
    )
    .replace(
        r#""scenes": [{"nodes": [0, 4]}]"#,
        r#""scenes": [{"nodes": [5]}]"#,
    )
    .replace(
        r#"{"translation": [0, 0, -3], "mesh": 1}"#,
        &format!(
            "{{\"mesh\": 1}}, {}, {}, {}",
            node(Some(6), false),
            node(Some(7), false),
            node(None, true)
        ),
    );
    // Check with gltf-json that the document we wrote is what we think.
    let root: gltf_json::Root = gltf_json::deserialize::from_str(&json).unwrap();
    assert_eq!(root.nodes.len(), 8);
    let p = write(d, "chain.gltf", json.as_bytes());
    let m = load_gltf(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.mesh.face_count(), 1);
    assert!(
        (m.mesh.positions[0] - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-5,
        "{}",
        m.mesh.positions[0]
    );
    // Three 90-degree turns about Y: local X (vertex 1 - vertex 0) points along R(270) X = +Z.
    let edge = m.mesh.positions[1] - m.mesh.positions[0];
    assert!((edge - Vec3::Z).length() < 1e-5, "{edge}");
}
