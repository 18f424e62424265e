//! Cost of one shading evaluation: the inner loop of Phong shading.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use illum_lighting::{LANES, Light, Lighting, Material, PointBatch, SpecularModel};
use std::hint::black_box;

fn shade(c: &mut Criterion) {
    let material = Material::default();
    for (name, specular) in [
        ("phong", SpecularModel::Phong),
        ("blinn", SpecularModel::Blinn),
    ] {
        let lighting = Lighting {
            ambient: Vec3::splat(0.3),
            lights: vec![Light::point(Vec3::new(5.0, 5.0, 5.0), Vec3::ONE)],
            specular,
        };
        let normals: Vec<Vec3> = (0..1024)
            .map(|i| {
                let a = i as f32 * 0.01;
                Vec3::new(a.sin(), a.cos(), 0.5).normalize()
            })
            .collect();
        c.bench_function(&format!("shade_1024_points_one_light_{name}"), |b| {
            b.iter(|| {
                let mut sum = Vec3::ZERO;
                for &n in &normals {
                    sum += lighting.shade(&material, black_box(n), n, Vec3::new(0.0, 0.0, 5.0));
                }
                sum
            });
        });
        let batches: Vec<PointBatch> = normals
            .chunks_exact(LANES)
            .map(|ns| {
                let mut b = PointBatch::default();
                for (i, &n) in ns.iter().enumerate() {
                    b.set(i, n, n, Vec3::ONE);
                }
                b
            })
            .collect();
        c.bench_function(&format!("shade_batch_1024_points_one_light_{name}"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for points in &batches {
                    let c = lighting.shade_batch(
                        &material,
                        black_box(points),
                        Vec3::new(0.0, 0.0, 5.0),
                    );
                    sum += c[0][0] + c[1][7];
                }
                sum
            });
        });
        c.bench_function(
            &format!("shade_batch_sse_1024_points_one_light_{name}"),
            |b| {
                b.iter(|| {
                    let mut sum = 0.0;
                    for points in &batches {
                        let c = lighting.shade_batch_sse(
                            &material,
                            black_box(points),
                            Vec3::new(0.0, 0.0, 5.0),
                        );
                        sum += c[0][0] + c[1][7];
                    }
                    sum
                });
            },
        );
    }
}

criterion_group!(benches, shade);
criterion_main!(benches);
