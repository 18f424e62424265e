//! Preparing a scene once and re-rendering it: what `illum bench` measures.
#![allow(missing_docs)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use illum_raster::Renderer;
use illum_scene::{Prepared, Scene};

const TEAPOT: &str = "[image]\nwidth = 640\nheight = 480\n[camera]\neye = [0, 1.5, 4]\n\
    [[light]]\nposition = [3, 4, 5]\n[[light]]\nkind = \"spot\"\nposition = [-3, 3, 2]\n\
    direction = [1, -1, -0.7]\nspot = { cutoff = 30, exponent = 4 }\n\
    [[object]]\nmesh = \"teapot\"\nsegments = 16\n";

fn bench(c: &mut Criterion) {
    let sphere = Scene::from_toml_str("", Path::new("empty.toml")).unwrap();
    let teapot = Scene::from_toml_str(TEAPOT, Path::new("teapot.toml")).unwrap();
    c.bench_function("prepare/teapot16", |b| {
        b.iter(|| Prepared::new(std::hint::black_box(&teapot)).unwrap());
    });
    for (name, scene) in [("sphere32", &sphere), ("teapot16", &teapot)] {
        let prepared = Prepared::new(scene).unwrap();
        let mut renderer = Renderer::new();
        c.bench_function(&format!("rerender/{name}/640x480"), |b| {
            b.iter(|| prepared.render(&mut renderer).unwrap());
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
