//! Running the binary in a scratch folder and checking what it leaves there.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `illum` binary cargo built for these tests.
pub fn illum() -> Command {
    Command::new(env!("CARGO_BIN_EXE_illum"))
}

/// Runs `illum args...` in `dir`.
pub fn run(dir: &Path, args: &[&str]) -> Output {
    illum()
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the illum binary runs")
}

/// Writes `files` (relative path, bytes) into `dir`, creating folders as needed.
pub fn write_files(dir: &Path, files: &[(&str, Vec<u8>)]) {
    for (name, bytes) in files {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).unwrap();
        }
        fs::write(path, bytes).unwrap();
    }
}

/// Every file and folder below `dir`, relative, with `/` separators.
pub fn listing(dir: &Path) -> BTreeSet<String> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeSet<String>) {
        for entry in fs::read_dir(dir).unwrap() {
            let path: PathBuf = entry.unwrap().path();
            let rel = path
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.insert(rel);
            if path.is_dir() {
                walk(root, &path, out);
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

/// Text of a stream, lossily.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The `line:col` right after the first `file:` in `message`, if there is one.
pub fn place_after(message: &str, file: &str) -> Option<(usize, usize)> {
    let needle = format!("{file}:");
    let mut rest = &message[message.find(&needle)? + needle.len()..];
    let mut number = || -> Option<usize> {
        let end = rest
            .find(|c: char| !c.is_ascii_digit())
            .unwrap_or(rest.len());
        let n = rest[..end].parse().ok()?;
        rest = rest[end..].strip_prefix(':')?;
        Some(n)
    };
    let line = number()?;
    let column = number()?;
    Some((line, column))
}

/// A one-triangle-per-face model as a binary glTF (GLB): a unit quad of two triangles.
pub fn glb() -> Vec<u8> {
    let (json, bin) = gltf_parts(false);
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// The same quad as a `.gltf` with its buffer embedded as base64, and a camera named "front".
pub fn gltf() -> String {
    gltf_parts(true).0
}

/// A square of side 2 in the XY plane facing +Z: 4 vertices, 6 indices (u16), 48 + 12 bytes.
fn gltf_parts(embedded: bool) -> (String, Vec<u8>) {
    let mut bin = Vec::new();
    for p in [
        [-1.0f32, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ] {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let buffer = if embedded {
        format!(
            r#"{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}"#,
            bin.len(),
            base64(&bin)
        )
    } else {
        format!(r#"{{"byteLength": {}}}"#, bin.len())
    };
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0,
"scenes": [{{"nodes": [0, 1]}}],
"nodes": [{{"mesh": 0}}, {{"name": "front", "camera": 0, "translation": [0.0, 0.0, 4.0]}}],
"cameras": [{{"name": "front", "type": "perspective", "perspective": {{"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}}}],
"meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
"accessors": [
 {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]}},
 {{"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
"bufferViews": [
 {{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
 {{"buffer": 0, "byteOffset": 48, "byteLength": 12}}],
"buffers": [{buffer}]}}"#
    );
    (json, bin)
}

/// Standard base64 with padding (tests write their own inputs; no crate needed for this).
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
            if i <= chunk.len() {
                out.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A small valid scene: a sphere, 64 x 48.
pub const GOOD_SCENE: &str =
    "[image]\nwidth = 64\nheight = 48\n[[object]]\nmesh = \"sphere\"\nsegments = 16\n";

#[test]
fn base64_matches_the_rfc_examples() {
    assert_eq!(base64(b"foob"), "Zm9vYg==");
    assert_eq!(base64(b"fooba"), "Zm9vYmE=");
    assert_eq!(base64(b"foobar"), "Zm9vYmFy");
}

#[test]
fn place_is_found_after_the_file_name() {
    assert_eq!(
        place_after("illum: a/s.toml:12:8: bad", "s.toml"),
        Some((12, 8))
    );
    assert_eq!(place_after("illum: s.toml: bad", "s.toml"), None);
}
