//! The manifest: one JSON object a line, `{"id", "input", "outputs", "args"}`; reading it, its
//! checks and its SHA-256.

use std::collections::HashSet;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::CliError;

/// One item: a model or scene and the images made from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Item {
    /// A name unique in the manifest (the input's path relative to its folder).
    pub id: String,
    /// The scene (.toml) or model (.obj, .gltf, .glb); a relative path is taken from the
    /// current folder.
    pub input: PathBuf,
    /// One output per view, relative to `--out`; the extension picks the format.
    pub outputs: Vec<String>,
    /// How the item is rendered.
    pub args: ItemArgs,
}

/// The render settings of one item: `illum render`'s flags, as their names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ItemArgs {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Orbit angles rendered from the one model (one output each).
    pub views: u32,
    /// `--samples`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u32>,
    /// `--shading`: flat, gouraud or phong.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shading: Option<String>,
    /// `--specular`: phong or blinn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub specular: Option<String>,
    /// `--interpolation`: screen or perspective.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<String>,
    /// `--method`: raster or path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// `--spp`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spp: Option<u32>,
    /// `--exposure`, in stops.
    #[serde(default)]
    pub exposure: f32,
    /// `--tone-map`: clamp, reinhard or aces.
    #[serde(default = "clamp")]
    pub tone_map: String,
    /// `--alpha`.
    #[serde(default)]
    pub alpha: bool,
    /// `--half`.
    #[serde(default)]
    pub half: bool,
    /// `--camera` (model files only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<String>,
    /// `--up`: y or z (model files only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up: Option<String>,
}

fn clamp() -> String {
    "clamp".to_owned()
}

/// A manifest read from a file: its items with their 0-based line numbers, and its SHA-256.
#[derive(Debug)]
pub struct Manifest {
    /// Every item, in line order (item j is line j).
    pub items: Vec<Item>,
    /// Lowercase hex SHA-256 of the file's bytes.
    pub sha256: String,
}

/// Lowercase hex SHA-256 of `bytes` (FIPS 180-4).
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    Sha256::digest(bytes)
        .iter()
        .fold(String::with_capacity(64), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

/// Reads and checks a manifest; every error names the file and the line (1-based).
pub fn read(path: &Path) -> Result<Manifest, CliError> {
    let bytes = std::fs::read(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let sha256 = sha256_hex(&bytes);
    let text = String::from_utf8(bytes)
        .map_err(|_| CliError::Usage(format!("{}: not valid UTF-8", path.display())))?;
    let items = parse(&text).map_err(|(line, message)| {
        CliError::Usage(format!("{}:{line}: {message}", path.display()))
    })?;
    Ok(Manifest { items, sha256 })
}

/// Parses the lines of a manifest; an error gives its 1-based line and message.
pub fn parse(text: &str) -> Result<Vec<Item>, (usize, String)> {
    let mut items = Vec::new();
    let mut ids = HashSet::new();
    let mut outputs = HashSet::new();
    for (j, line) in text.lines().enumerate() {
        let at = j + 1;
        let item: Item = serde_json::from_str(line).map_err(|e| (at, e.to_string()))?;
        check(&item).map_err(|m| (at, format!("item {:?}: {m}", item.id)))?;
        if !ids.insert(item.id.clone()) {
            return Err((at, format!("item {:?}: the id is used twice", item.id)));
        }
        for o in &item.outputs {
            if !outputs.insert(o.clone()) {
                return Err((
                    at,
                    format!("item {:?}: output {o:?} is used twice", item.id),
                ));
            }
        }
        items.push(item);
    }
    Ok(items)
}

/// One output per view, each a relative path inside `--out` with an image extension.
fn check(item: &Item) -> Result<(), String> {
    if item.args.views == 0 {
        return Err("views must be at least 1".to_owned());
    }
    if item.outputs.len() != item.args.views as usize {
        return Err(format!(
            "{} outputs for {} views: expected one output per view",
            item.outputs.len(),
            item.args.views
        ));
    }
    for o in &item.outputs {
        let p = Path::new(o);
        let inside = p.components().all(|c| matches!(c, Component::Normal(_)));
        if o.is_empty() || !inside {
            return Err(format!(
                "output {o:?} is not a relative path inside the output folder"
            ));
        }
        if illum_image::Format::from_path(p).is_err() {
            return Err(format!(
                "output {o:?} has no image extension: expected png, jpg, jpeg or exr"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &str = r#"{"id":"a.obj","input":"lib/a.obj","outputs":["a.obj.png"],"args":{"width":64,"height":48,"views":1}}"#;

    #[test]
    fn reads_a_line_with_defaults() {
        let items = parse(LINE).unwrap();
        assert_eq!(items.len(), 1);
        let a = &items[0].args;
        assert_eq!((a.width, a.height, a.views), (64, 48, 1));
        assert_eq!(a.tone_map, "clamp");
        assert_eq!((a.exposure, a.alpha, a.half), (0.0, false, false));
        // Written back, the optional flags that were not given stay out of the line.
        let json = serde_json::to_string(&items[0]).unwrap();
        assert!(
            !json.contains("shading") && json.contains("\"tone_map\":\"clamp\""),
            "{json}"
        );
        assert_eq!(parse(&json).unwrap(), items);
    }

    #[test]
    fn bad_lines_name_their_line() {
        let cases = [
            (format!("{LINE}\n{{\"id\":1}}"), 2, "invalid type"),
            (format!("{LINE}\n{LINE}"), 2, "used twice"),
            (
                LINE.replace("a.obj.png", "../a.png"),
                1,
                "not a relative path",
            ),
            (
                LINE.replace("a.obj.png", "/tmp/a.png"),
                1,
                "not a relative path",
            ),
            (LINE.replace("a.obj.png", "a.bmp"), 1, "no image extension"),
            (
                LINE.replace("\"views\":1", "\"views\":2"),
                1,
                "one output per view",
            ),
            (
                LINE.replace("\"views\":1", "\"views\":1,\"colour\":2"),
                1,
                "unknown field",
            ),
            (format!("{LINE}\n"), 0, ""),
            (format!("{LINE}\n\n"), 2, "EOF"),
        ];
        for (text, line, message) in cases {
            match parse(&text) {
                Ok(items) => assert_eq!(line, 0, "{text}: parsed {items:?}"),
                Err((at, m)) => {
                    assert_eq!(at, line, "{text}: {m}");
                    assert!(m.contains(message), "{text}: {m}");
                }
            }
        }
    }

    #[test]
    fn sha256_of_known_strings() {
        // FIPS 180-4's examples.
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
    }
}
