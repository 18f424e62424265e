//! What `illum info` says about a glTF file's extensions: which it uses, which it requires, and
//! which of them the loader ignores.

use std::fmt::Write as _;
use std::path::Path;

use illum_mesh::GltfExtensions;

/// Whether `path` names a glTF file (`.gltf` or `.glb`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// Three lines: `extensions used: A, B`, `extensions required: ...`, `extensions ignored: ...`
/// (`none` where a list is empty). "Ignored" are those the loader does not read
/// ([`illum_mesh::READ_EXTENSIONS`]): the image is drawn without them.
pub fn extension_lines(ext: &GltfExtensions) -> String {
    let list = |v: &[&str]| {
        if v.is_empty() {
            "none".to_owned()
        } else {
            v.join(", ")
        }
    };
    let used: Vec<&str> = ext.used.iter().map(String::as_str).collect();
    let required: Vec<&str> = ext.required.iter().map(String::as_str).collect();
    let mut out = String::new();
    let _ = writeln!(out, "extensions used: {}", list(&used));
    let _ = writeln!(out, "extensions required: {}", list(&required));
    let _ = writeln!(out, "extensions ignored: {}", list(&ext.ignored()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_name_each_list() {
        let ext = GltfExtensions {
            used: vec!["KHR_texture_transform".into(), "KHR_materials_sheen".into()],
            required: vec![],
        };
        assert_eq!(
            extension_lines(&ext),
            "extensions used: KHR_texture_transform, KHR_materials_sheen\n\
             extensions required: none\n\
             extensions ignored: KHR_materials_sheen\n"
        );
        assert!(is_gltf(Path::new("a/b.GLB")) && is_gltf(Path::new("x.gltf")));
        assert!(!is_gltf(Path::new("x.obj")) && !is_gltf(Path::new("gltf")));
    }
}
