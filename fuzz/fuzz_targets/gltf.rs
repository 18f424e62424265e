//! The glTF loader: the input is a `.glb` (if it starts with `glTF`) or `.gltf` JSON. A model
//! that loads must be a valid mesh within the triangle limit.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    let dir = common::scratch();
    let name = if data.starts_with(b"glTF") { "m.glb" } else { "m.gltf" };
    let path = dir.join(name);
    std::fs::write(&path, data).unwrap();
    let options = illum_mesh::LoadOptions {
        max_triangles: 1 << 20,
    };
    let result = illum_mesh::load_gltf(&path, &options);
    let _ = std::fs::remove_file(&path);
    if let Ok(model) = result {
        model.mesh.validate().expect("a loaded mesh is valid");
        assert!(model.mesh.triangle_count() <= options.max_triangles);
        let materials = model.materials.len() as u32;
        assert!(model.mesh.face_materials().iter().all(|&m| m < materials));
        for c in &model.cameras {
            assert!(c.eye.is_finite());
        }
    }
});
