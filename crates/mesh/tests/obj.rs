//! OBJ/MTL loading from small files written into a temporary folder.
#![cfg(feature = "obj")]

use glam::{Vec2, Vec3};
use illum_mesh::{LoadOptions, MeshError, ModelMaterial, MtlMaterial, load, load_obj};
use std::path::PathBuf;

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn mtl(m: &ModelMaterial) -> &MtlMaterial {
    match m {
        ModelMaterial::Mtl(m) => m,
        ModelMaterial::Gltf(_) => panic!("not an MTL material"),
    }
}

const MTL: &str = "newmtl red\nKa 0.1 0.0 0.0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nKe 0 0 0.25\nNs 32\nd 0.75\nillum 2\nmap_Kd tex/red.png\n\nnewmtl blue\nKd 0 0 1\nTr 0.25\n";

#[test]
fn polygons_groups_materials_and_relative_indices() {
    let dir = tempfile::tempdir().unwrap();
    write(&dir, "m.mtl", MTL);
    // CRLF line ends; a quad in "red", then a triangle with negative indices and a pentagon in
    // "blue"; vt/vn on every corner.
    let obj = "mtllib m.mtl\r\n\
        v 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\n\
        vt 0 0\r\nvt 1 0\r\nvt 1 1\r\nvt 0 1\r\n\
        vn 0 0 1\r\n\
        usemtl red\r\n\
        f 1/1/1 2/2/1 3/3/1 4/4/1\r\n\
        usemtl blue\r\n\
        v 2 0 0\r\nv 3 0 0\r\nv 3 1 0\r\n\
        f -3/1/1 -2/2/1 -1/3/1\r\n\
        v 2.5 2 0\r\nv 2 1.5 0\r\n\
        f 5/1/1 6/2/1 7/3/1 8/4/1 9/4/1\r\n";
    let path = write(&dir, "m.obj", obj);
    let model = load(&path, &LoadOptions::default()).unwrap();
    let m = &model.mesh;
    assert_eq!(m.face_count(), 3);
    let lens: Vec<usize> = m.faces().map(<[u32]>::len).collect();
    assert_eq!(lens, vec![4, 3, 5], "polygons stay whole");
    assert_eq!(m.triangle_count(), 2 + 1 + 3);
    // The quad's corners, in order.
    let quad: Vec<Vec3> = m.face(0).iter().map(|&i| m.positions[i as usize]).collect();
    assert_eq!(
        quad,
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1., 1., 0.), Vec3::Y]
    );
    // Negative indices: -3..-1 after 7 positions are 5, 6, 7.
    let tri: Vec<Vec3> = m.face(1).iter().map(|&i| m.positions[i as usize]).collect();
    assert_eq!(
        tri,
        vec![
            Vec3::new(2., 0., 0.),
            Vec3::new(3., 0., 0.),
            Vec3::new(3., 1., 0.)
        ]
    );
    let uv: Vec<Vec2> = m
        .face(0)
        .iter()
        .map(|&i| m.uvs.as_ref().unwrap()[i as usize])
        .collect();
    assert_eq!(uv, vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
    assert!(m.normals.as_ref().unwrap().iter().all(|&n| n == Vec3::Z));
    // Materials per face and their MTL values.
    let names: Vec<&str> = model
        .materials
        .iter()
        .map(|x| mtl(x).name.as_str())
        .collect();
    assert_eq!(names, vec!["red", "blue"]);
    assert_eq!(m.face_materials(), &[0, 1, 1]);
    let red = mtl(&model.materials[0]);
    assert_eq!(red.ka, Some([0.1, 0.0, 0.0]));
    assert_eq!(red.kd, Some([0.8, 0.1, 0.1]));
    assert_eq!(red.ks, Some([0.5, 0.5, 0.5]));
    assert_eq!(red.ke, Some([0.0, 0.0, 0.25]));
    assert_eq!(red.ns, Some(32.0));
    assert_eq!(red.d, Some(0.75));
    assert_eq!(red.illum, Some(2));
    assert_eq!(
        red.map_kd.as_deref(),
        Some(dir.path().join("tex/red.png").as_path())
    );
    let blue = mtl(&model.materials[1]);
    assert_eq!(
        (blue.kd, blue.ks, blue.map_kd.clone()),
        (Some([0.0, 0.0, 1.0]), None, None)
    );
    assert_eq!(blue.d, Some(0.75), "Tr 0.25 reads as d = 1 - 0.25");
}

#[test]
fn out_of_range_index_names_file_line_and_face() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        &dir,
        "bad.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# comment\nf 1 2 9\n",
    );
    let e = load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, MeshError::Obj { line: Some(6), .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!(
            "{}:6: face 1: index 9 out of range (3 vertices)",
            path.display()
        )
    );
    let path = write(&dir, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    let e = load_obj(&path, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("zero.obj:4: face 0: index 0 out of range (3 vertices)"),
        "{e}"
    );
    let path = write(&dir, "neg.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");
    let e = load_obj(&path, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("neg.obj:3: face 0: index -3 out of range (3 vertices)"),
        "{e}"
    );
}

#[test]
fn parse_errors_and_bad_values_name_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(&dir, "p.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n");
    let e = load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, MeshError::Obj { line: Some(2), .. }), "{e}");
    let path = write(&dir, "nan.obj", "v 0 0 0\nv 1 0 0\nv 0 NaN 0\nf 1 2 3\n");
    let e = load_obj(&path, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nan.obj: vertex 2: position") && e.contains("not finite"),
        "{e}"
    );
    let e = load_obj(&dir.path().join("missing.obj"), &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(e, MeshError::Io { .. }) && e.to_string().contains("missing.obj"),
        "{e}"
    );
    let path = write(
        &dir,
        "big.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n",
    );
    let e = load_obj(&path, &LoadOptions { max_triangles: 1 }).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::TooManyTriangles {
                count: 2,
                limit: 1,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn missing_mtl_keeps_geometry_with_a_default_material() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        &dir,
        "nomtl.obj",
        "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl ghost\nf 1 2 3\n",
    );
    let model = load_obj(&path, &LoadOptions::default()).unwrap();
    assert_eq!(model.mesh.face_count(), 1);
    assert_eq!(model.materials.len(), 1);
    assert_eq!(
        mtl(&model.materials[0]),
        &MtlMaterial {
            name: "default".into(),
            ..MtlMaterial::default()
        }
    );
    assert_eq!(model.mesh.face_materials(), &[0]);
    assert!(model.mesh.normals.is_none() && model.mesh.uvs.is_none());
    // A malformed MTL file is an error naming it.
    write(&dir, "broken.mtl", "newmtl x\nKd 1 nope 0\n");
    let path = write(
        &dir,
        "broken.obj",
        "mtllib broken.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n",
    );
    let e = load_obj(&path, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("broken.mtl"), "{e}");
}
