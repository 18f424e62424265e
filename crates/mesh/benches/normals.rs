//! Smooth normals of an indexed ~1M-triangle sphere, and loading against the parsers alone.
//!
//! `cargo bench -p illum-mesh --bench normals -- --warm-up-time 1 --measurement-time 3`
//! Loading benches run when `ILLUM_BENCH_OBJ` / `ILLUM_BENCH_GLTF` name a file.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use illum_mesh::{LoadOptions, WeldMap, shapes};
use std::hint::black_box;

fn normals(c: &mut Criterion) {
    let sphere = shapes::sphere(1000).expect("sphere");
    let weld = WeldMap::new(&sphere);
    let tri = sphere.triangulate();
    let triangles = illum_mesh::Mesh::from_triangles(sphere.positions.clone(), &tri.triangles);
    let tweld = WeldMap::new(&triangles);
    let mut g = c.benchmark_group("smooth_normals");
    g.throughput(Throughput::Elements(sphere.triangle_count() as u64));
    g.bench_function("sphere1000_quads_welded_map", |b| {
        b.iter(|| black_box(sphere.smooth_normals_welded(&weld)));
    });
    g.bench_function("sphere1000_triangles_welded_map", |b| {
        b.iter(|| black_box(triangles.smooth_normals_welded(&tweld)));
    });
    g.bench_function("weld_map_build", |b| {
        b.iter(|| black_box(WeldMap::new(&sphere)));
    });
    g.finish();
}

fn loading(c: &mut Criterion) {
    let opts = LoadOptions::default();
    if let Ok(path) = std::env::var("ILLUM_BENCH_OBJ") {
        let path = std::path::PathBuf::from(path);
        let mut g = c.benchmark_group("load_obj");
        g.sample_size(10);
        #[cfg(feature = "obj")]
        g.bench_function("tobj_alone", |b| {
            let o = tobj::LoadOptions {
                single_index: true,
                triangulate: false,
                ignore_points: true,
                ignore_lines: true,
            };
            b.iter(|| black_box(tobj::load_obj(&path, &o).expect("tobj")));
        });
        g.bench_function("illum_load_obj", |b| {
            b.iter(|| black_box(illum_mesh::load(&path, &opts).expect("load")));
        });
        g.finish();
    }
    if let Ok(path) = std::env::var("ILLUM_BENCH_GLTF") {
        let path = std::path::PathBuf::from(path);
        let mut g = c.benchmark_group("load_gltf");
        g.sample_size(10);
        #[cfg(feature = "gltf")]
        g.bench_function("gltf_parse_and_read_alone", |b| {
            b.iter(|| {
                let bytes = std::fs::read(&path).expect("read");
                let doc = gltf::Gltf::from_slice(&bytes).expect("gltf");
                let dir = path.parent().expect("dir");
                let buffers: Vec<Vec<u8>> = doc
                    .buffers()
                    .map(|buf| match buf.source() {
                        gltf::buffer::Source::Bin => doc.blob.clone().expect("blob"),
                        gltf::buffer::Source::Uri(u) => std::fs::read(dir.join(u)).expect("bin"),
                    })
                    .collect();
                let mut n = 0usize;
                for m in doc.meshes() {
                    for p in m.primitives() {
                        let r = p.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
                        let pos: Vec<[f32; 3]> = r
                            .read_positions()
                            .map(Iterator::collect)
                            .unwrap_or_default();
                        let idx: Vec<u32> = r
                            .read_indices()
                            .map(|i| i.into_u32().collect())
                            .unwrap_or_default();
                        let nrm: Vec<[f32; 3]> =
                            r.read_normals().map(Iterator::collect).unwrap_or_default();
                        let uv: Vec<[f32; 2]> = r
                            .read_tex_coords(0)
                            .map(|t| t.into_f32().collect())
                            .unwrap_or_default();
                        n += pos.len() + idx.len() + nrm.len() + uv.len();
                    }
                }
                black_box(n)
            });
        });
        g.bench_function("illum_load_gltf", |b| {
            b.iter(|| black_box(illum_mesh::load(&path, &opts).expect("load")));
        });
        g.finish();
    }
}

criterion_group!(benches, normals, loading);
criterion_main!(benches);
