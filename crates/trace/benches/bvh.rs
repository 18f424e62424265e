//! BVH build time and ray throughput on a ~1,000,000-triangle UV sphere.
//!
//! `cargo bench -p illum-trace --bench bvh -- --warm-up-time 1 --measurement-time 3`
//!
//! Medians measured on the team's shared 2-core machine (load average ~4.8 while measuring, so
//! expect better on an idle core), one thread, 1,000,000 triangles:
//!
//! | build (obvhs single-threaded) | fastest 1.02 s | fast 1.10 s | medium 1.48 s |
//! |-------------------------------|----------------|-------------|---------------|
//! | primary rays, closest hit     |                | 0.94 M/s    | 0.65 M/s      |
//! | shadow rays, any hit          |                | 0.75 M/s    | 0.90 M/s      |

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use illum_trace::{BuildQuality, Ray, TriangleBvh};

/// A unit UV sphere with `2 segments (rings - 1)` triangles, its radius perturbed by a small
/// deterministic noise so that the tree is not built on a perfectly regular grid.
fn sphere(segments: u32, rings: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut positions = vec![];
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let noise = 1.0 + 0.002 * ((r * 7919 + s * 104_729) % 1000) as f32 / 1000.0;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            positions.push(noise * n);
        }
    }
    let row = segments + 1;
    let mut triangles = vec![];
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            if r != 0 {
                triangles.push([a, b, a + 1]);
            }
            if r != rings - 1 {
                triangles.push([a + 1, b, b + 1]);
            }
        }
    }
    (positions, triangles)
}

/// `n` rays from a camera at distance 3 on the x axis (looking at the equator, not at a pole where
/// a thousand sliver triangles meet) through a grid covering the sphere: ~73% hit.
fn primary_rays(n: u32) -> Vec<Ray> {
    let side = (n as f32).sqrt() as u32;
    let eye = Vec3::new(3.0, 0.1, 0.2);
    (0..side * side)
        .map(|k| {
            let (i, j) = (k % side, k / side);
            let target = Vec3::new(
                0.0,
                -1.1 + 2.2 * i as f32 / side as f32,
                -1.1 + 2.2 * j as f32 / side as f32,
            );
            Ray::new(eye, (target - eye).normalize())
        })
        .collect()
}

/// Shadow rays from points just off the sphere's surface towards a point light: the half that
/// faces away is occluded (the ray crosses the sphere), the other half is free.
fn shadow_rays(n: u32) -> Vec<Ray> {
    let light = Vec3::new(5.0, 3.0, 1.0);
    let golden = std::f32::consts::PI * (3.0 - 5.0_f32.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * k as f32;
            let p = 1.003 * Vec3::new(r * phi.cos(), r * phi.sin(), z);
            let d = light - p;
            Ray::segment(p, d.normalize(), 0.0, d.length() * 0.999)
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let (positions, triangles) = sphere(1000, 501);
    eprintln!("{} triangles", triangles.len());

    let mut group = c.benchmark_group("build_1m");
    group.sample_size(10);
    for (name, quality) in [
        ("fastest", BuildQuality::Fastest),
        ("fast", BuildQuality::Fast),
        ("medium", BuildQuality::Medium),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| TriangleBvh::with_quality(&positions, &triangles, quality).unwrap());
        });
    }
    group.finish();

    let primary = primary_rays(100_000);
    let shadow = shadow_rays(100_000);
    for (name, quality) in [
        ("fast", BuildQuality::Fast),
        ("medium", BuildQuality::Medium),
    ] {
        let bvh = TriangleBvh::with_quality(&positions, &triangles, quality).unwrap();
        let hits = primary
            .iter()
            .filter(|r| bvh.closest_hit(r).is_some())
            .count();
        let blocked = shadow.iter().filter(|r| bvh.any_hit(r)).count();
        eprintln!(
            "{name}: {} nodes, primary hits {hits}, shadow blocked {blocked}",
            bvh.node_count()
        );
        let mut group = c.benchmark_group(format!("rays_1m_{name}"));
        group.sample_size(10);
        group.throughput(Throughput::Elements(primary.len() as u64));
        group.bench_function("primary_closest_hit", |b| {
            b.iter(|| {
                primary
                    .iter()
                    .filter(|r| bvh.closest_hit(black_box(r)).is_some())
                    .count()
            });
        });
        group.throughput(Throughput::Elements(shadow.len() as u64));
        group.bench_function("shadow_any_hit", |b| {
            b.iter(|| shadow.iter().filter(|r| bvh.any_hit(black_box(r))).count());
        });
        group.finish();
    }
}

criterion_group!(bvh, benches);
criterion_main!(bvh);
