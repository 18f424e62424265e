//! The OBJ/MTL loader. The input is an OBJ file, optionally followed by a line `#MTL` and the
//! text of `a.mtl` (which the OBJ can name with `mtllib a.mtl`). A model that loads must be a
//! valid mesh.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    let dir = common::scratch();
    let (obj, mtl) = match data.windows(6).position(|w| w == b"\n#MTL\n") {
        Some(at) => (&data[..at + 1], Some(&data[at + 6..])),
        None => (data, None),
    };
    let mtl_path = dir.join("a.mtl");
    match mtl {
        Some(m) => std::fs::write(&mtl_path, m).unwrap(),
        None => {
            let _ = std::fs::remove_file(&mtl_path);
        }
    }
    let path = dir.join("m.obj");
    std::fs::write(&path, obj).unwrap();
    let options = illum_mesh::LoadOptions {
        max_triangles: 1 << 20,
    };
    if let Ok(model) = illum_mesh::load_obj(&path, &options) {
        model.mesh.validate().expect("a loaded mesh is valid");
        assert!(model.mesh.triangle_count() <= options.max_triangles);
        let materials = model.materials.len() as u32;
        assert!(model.mesh.face_materials().iter().all(|&m| m < materials));
        let t = model.mesh.triangulate();
        assert_eq!(t.triangles.len(), model.mesh.triangle_count());
    }
});
