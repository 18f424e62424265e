//! A ~1,000,000-triangle sphere at 1920 x 1080, Phong and Gouraud, one point light, culling on:
//! the whole frame (`sphere_998k_1080p`), then each stage of it (`stages`: geometry, binning,
//! raster, shading, as timed by `Renderer::stage_times`; raster and shading are thread-summed
//! busy times of the tile passes).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use illum_lighting::{Light, Lighting, Material, SpecularModel};
use illum_raster::{Camera, DrawMesh, Primitives, Renderer, Settings, ShadingMode, StageTimes};
use std::time::Duration;

/// Picks one stage's time.
type Pick = fn(&StageTimes) -> Duration;

/// UV sphere of radius 1: `segments` around, `segments / 2` rings, outward counter-clockwise.
fn uv_sphere(segments: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (s, t) = (segments, segments / 2);
    let mut pos = vec![Vec3::Y];
    for i in 1..t {
        let theta = std::f32::consts::PI * i as f32 / t as f32;
        for j in 0..s {
            let phi = std::f32::consts::TAU * j as f32 / s as f32;
            pos.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    pos.push(Vec3::NEG_Y);
    let ring = |i: u32, j: u32| 1 + (i - 1) * s + j % s;
    let south = pos.len() as u32 - 1;
    let mut tris = Vec::new();
    for j in 0..s {
        tris.push([0, ring(1, j), ring(1, j + 1)]);
        tris.push([south, ring(t - 1, j + 1), ring(t - 1, j)]);
        for i in 1..t - 1 {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            tris.push([a, c, b]);
            tris.push([b, c, d]);
        }
    }
    for t in &mut tris {
        let [a, b, c] = t.map(|i| pos[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            t.swap(1, 2);
        }
    }
    (pos, tris)
}

fn bench(c: &mut Criterion) {
    let (positions, triangles) = uv_sphere(1000);
    let normals = positions.clone();
    let source_face: Vec<u32> = (0..triangles.len() as u32).collect();
    let face_normals: Vec<Vec3> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect();
    let face_centroids: Vec<Vec3> = triangles
        .iter()
        .map(|t| t.iter().map(|&i| positions[i as usize]).sum::<Vec3>() / 3.0)
        .collect();
    let face_materials = vec![0u32; triangles.len()];
    let materials = [Material::default()];
    let mesh = DrawMesh {
        positions: &positions,
        normals: &normals,
        colors: None,
        primitives: Primitives::Triangles {
            triangles: &triangles,
            source_face: &source_face,
        },
        face_normals: &face_normals,
        face_centroids: &face_centroids,
        face_materials: &face_materials,
        materials: &materials,
    };
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, 2.7),
        ..Camera::default()
    };
    let lighting = Lighting {
        ambient: Vec3::splat(0.2),
        lights: vec![Light::point(Vec3::new(3.0, 3.0, 5.0), Vec3::ONE)],
        specular: SpecularModel::Blinn,
    };
    let mut renderer = Renderer::new();
    let mut group = c.benchmark_group("sphere_998k_1080p");
    group.sample_size(20);
    for (name, shading) in [
        ("phong", ShadingMode::Phong),
        ("gouraud", ShadingMode::Gouraud),
    ] {
        let settings = Settings {
            width: 1920,
            height: 1080,
            shading,
            ..Settings::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                renderer
                    .render(&camera, &lighting, &[mesh], &settings)
                    .map(|f| f.pixels()[0][3])
            });
        });
    }
    group.finish();

    let mut group = c.benchmark_group("stages");
    group.sample_size(10);
    let stages: [(&str, Pick); 4] = [
        ("geometry", |t| t.geometry),
        ("binning", |t| t.binning),
        ("raster", |t| t.raster_busy),
        ("shading", |t| t.shading_busy),
    ];
    for (mode, shading) in [
        ("phong", ShadingMode::Phong),
        ("gouraud", ShadingMode::Gouraud),
    ] {
        let settings = Settings {
            width: 1920,
            height: 1080,
            shading,
            ..Settings::default()
        };
        for (stage, pick) in stages {
            group.bench_function(format!("{mode}/{stage}"), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let _ = renderer.render(&camera, &lighting, &[mesh], &settings);
                        total += pick(&renderer.stage_times());
                    }
                    total
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
