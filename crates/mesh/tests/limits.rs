//! Hostile glTF and OBJ files: each is a typed error naming the file and the element, found
//! without reading more than the file holds.

use std::path::{Path, PathBuf};

use illum_mesh::{LoadOptions, MeshError, load_gltf, load_obj};

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            out.push(if i <= chunk.len() {
                A[(n >> (18 - 6 * i) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    out
}

/// A unit quad: 4 positions (48 bytes) then 6 u16 indices (12 bytes).
fn quad_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for p in [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ] {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin
}

/// The quad as a `.gltf` document with `index_count` indices, `nodes` as the node list and
/// `buffer` as the buffer object (`None`: embedded).
fn quad_gltf(index_count: usize, nodes: &str, buffer: Option<&str>) -> String {
    let bin = quad_bin();
    let embedded = format!(
        r#"{{"byteLength": 60, "uri": "data:application/octet-stream;base64,{}"}}"#,
        base64(&bin)
    );
    let buffer = buffer.map_or(embedded, str::to_owned);
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
"nodes": {nodes},
"meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
"accessors": [
 {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
 {{"bufferView": 1, "componentType": 5123, "count": {index_count}, "type": "SCALAR"}}],
"bufferViews": [
 {{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
 {{"buffer": 0, "byteOffset": 48, "byteLength": 12}}],
"buffers": [{buffer}]}}"#
    )
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// The element and message of a glTF error, after checking that it names `path`.
fn gltf_err(path: &Path, options: LoadOptions) -> (String, String) {
    match load_gltf(path, &options) {
        Err(e @ MeshError::Gltf { .. }) => {
            assert!(
                e.to_string().starts_with(&path.display().to_string()),
                "{e}"
            );
            let MeshError::Gltf {
                element, message, ..
            } = e
            else {
                unreachable!()
            };
            (element, message)
        }
        other => panic!("expected a glTF error, got {other:?}"),
    }
}

#[test]
fn the_quad_itself_loads() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "quad.gltf",
        quad_gltf(6, r#"[{"mesh": 0}]"#, None).as_bytes(),
    );
    let m = load_gltf(&p, &LoadOptions::default()).unwrap();
    assert_eq!((m.mesh.vertex_count(), m.mesh.triangle_count()), (4, 2));
}

#[test]
fn index_count_not_a_multiple_of_three_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    for count in [1, 2, 4, 5] {
        let p = write(
            dir.path(),
            "quad.gltf",
            quad_gltf(count, r#"[{"mesh": 0}]"#, None).as_bytes(),
        );
        let (element, message) = gltf_err(&p, LoadOptions::default());
        assert_eq!(element, "accessor 1");
        assert_eq!(
            message,
            format!("{count} vertices in a triangle list: not a multiple of 3")
        );
    }
}

#[test]
fn triangle_limit_is_checked_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "quad.gltf",
        quad_gltf(6, r#"[{"mesh": 0}]"#, None).as_bytes(),
    );
    let e = load_gltf(&p, &LoadOptions { max_triangles: 1 }).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::TooManyTriangles {
                count: 2,
                limit: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(load_gltf(&p, &LoadOptions { max_triangles: 2 }).is_ok());
}

#[test]
fn external_buffer_longer_than_its_file_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "quad.bin", &quad_bin());
    // Claims 2^40 bytes: refused from the file size, nothing of that size is allocated.
    let buffer = r#"{"byteLength": 1099511627776, "uri": "quad.bin"}"#;
    let p = write(
        dir.path(),
        "quad.gltf",
        quad_gltf(6, r#"[{"mesh": 0}]"#, Some(buffer)).as_bytes(),
    );
    let (element, message) = gltf_err(&p, LoadOptions::default());
    assert_eq!(element, "buffer 0");
    assert_eq!(
        message,
        "60 bytes, but byteLength is 1099511627776 (truncated file?)"
    );
}

#[cfg(unix)]
#[test]
fn external_buffer_that_is_a_device_is_not_read() {
    let dir = tempfile::tempdir().unwrap();
    // /dev/zero never ends: reading it whole would exhaust memory.
    let buffer = r#"{"byteLength": 60, "uri": "/dev/zero"}"#;
    let p = write(
        dir.path(),
        "quad.gltf",
        quad_gltf(6, r#"[{"mesh": 0}]"#, Some(buffer)).as_bytes(),
    );
    let (element, message) = gltf_err(&p, LoadOptions::default());
    assert_eq!(element, "buffer 0");
    assert_eq!(message, "/dev/zero: not a regular file");
}

#[test]
fn longer_external_buffer_is_read_only_to_its_length() {
    let dir = tempfile::tempdir().unwrap();
    let mut long = quad_bin();
    long.extend(std::iter::repeat_n(0xAB, 1000));
    write(dir.path(), "quad.bin", &long);
    let buffer = r#"{"byteLength": 60, "uri": "quad.bin"}"#;
    let p = write(
        dir.path(),
        "quad.gltf",
        quad_gltf(6, r#"[{"mesh": 0}]"#, Some(buffer)).as_bytes(),
    );
    let m = load_gltf(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.mesh.triangle_count(), 2);
}

#[test]
fn cyclic_and_too_deep_node_graphs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let cycle = r#"[{"mesh": 0, "children": [1]}, {"children": [0]}]"#;
    let p = write(
        dir.path(),
        "cycle.gltf",
        quad_gltf(6, cycle, None).as_bytes(),
    );
    let (element, message) = gltf_err(&p, LoadOptions::default());
    // The validator or the walk: either way the node is named.
    assert!(
        element.starts_with("node") || element.starts_with("nodes"),
        "{element}: {message}"
    );
    // A chain of 300 nodes, each the child of the one before: deeper than the 256 allowed.
    let chain: Vec<String> = (0..300)
        .map(|i| {
            if i < 299 {
                format!(r#"{{"children": [{}]}}"#, i + 1)
            } else {
                r#"{"mesh": 0}"#.to_owned()
            }
        })
        .collect();
    let nodes = format!("[{}]", chain.join(", "));
    let p = write(
        dir.path(),
        "deep.gltf",
        quad_gltf(6, &nodes, None).as_bytes(),
    );
    let (element, message) = gltf_err(&p, LoadOptions::default());
    assert_eq!(element, "node 256");
    assert_eq!(message, "hierarchy deeper than 256 levels");
}

/// Found by `cargo fuzz run gltf`: a primitive whose POSITION names a missing accessor made
/// gltf-json's validator index out of bounds (a panic).
#[test]
fn fuzz_dangling_position_accessor_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = include_bytes!("data/fuzz-position-accessor-dangling.gltf");
    let p = write(dir.path(), "fuzz.gltf", bytes);
    let (element, message) = gltf_err(&p, LoadOptions::default());
    assert_eq!(element, "mesh 1 primitive 0");
    assert_eq!(message, "POSITION accessor 3 does not exist (2 accessors)");
}

#[cfg(unix)]
#[test]
fn mtllib_naming_a_device_is_a_missing_library() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "m.obj",
        b"mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let m = load_obj(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.mesh.triangle_count(), 1);
    assert!(
        m.notes.iter().any(|n| n.contains("MTL library not found")),
        "{:?}",
        m.notes
    );
}

#[test]
fn mtl_colour_with_two_values_is_an_error_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.mtl", b"newmtl red\nKa 0.1 0 0\nKd 0.8 0.1\n");
    let p = write(
        dir.path(),
        "m.obj",
        b"mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    );
    let e = load_obj(&p, &LoadOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:3: Kd needs 3 values (r g b), found 2",
            dir.path().join("a.mtl").display()
        )
    );
}

/// Found by `cargo fuzz run obj` (input: the OBJ, a line `#MTL`, then `a.mtl`): tobj panicked
/// on `Kd 0.8 0.1` (it unwraps a conversion to three values).
#[test]
fn fuzz_mtl_short_colour_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = include_bytes!("data/fuzz-mtl-short-colour.objmtl");
    let at = bytes.windows(6).position(|w| w == b"\n#MTL\n").unwrap();
    write(dir.path(), "a.mtl", &bytes[at + 6..]);
    let p = write(dir.path(), "m.obj", &bytes[..=at]);
    let e = load_obj(&p, &LoadOptions::default()).unwrap_err();
    let MeshError::Obj {
        path,
        line,
        message,
    } = &e
    else {
        panic!("expected an OBJ/MTL error, got {e:?}")
    };
    assert_eq!(path, &dir.path().join("a.mtl"));
    assert_eq!(*line, Some(3));
    assert_eq!(message, "Kd needs 3 values (r g b), found 2");
}
