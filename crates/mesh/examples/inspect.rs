//! Loads each file given on the command line and prints what it holds.
//!
//! `cargo run -p illum-mesh --release --example inspect -- model.gltf other.obj`

fn main() {
    for arg in std::env::args().skip(1) {
        let t = std::time::Instant::now();
        match illum_mesh::load(arg.as_ref(), &illum_mesh::LoadOptions::default()) {
            Ok(m) => println!(
                "{arg}: {} vertices, {} faces, {} triangles, {} materials, {} cameras, {} lights, notes {:?} ({:.1} ms)",
                m.mesh.vertex_count(),
                m.mesh.face_count(),
                m.mesh.triangle_count(),
                m.materials.len(),
                m.cameras.len(),
                m.lights.len(),
                m.notes,
                t.elapsed().as_secs_f64() * 1e3
            ),
            Err(e) => println!("{arg}: error: {e}"),
        }
    }
}
