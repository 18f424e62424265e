//! Building a texture's mip chain: a 1024 x 1024 colour texture (sRGB bytes, each level
//! re-encoded from linear means) and the same bytes as a data texture (linear bytes); and
//! sampling it, trilinear, as a 256 x 256 block of screen samples does (`texture_sample`).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec2;
use illum_raster::{Texture, WrapMode};

fn bench(c: &mut Criterion) {
    const SIDE: u32 = 1024;
    // A smooth pattern with noise in the low bits, like a photographed texture.
    let texels: Vec<[u8; 4]> = (0..SIDE * SIDE)
        .map(|i| {
            let (x, y) = (i % SIDE, i / SIDE);
            let n = (i.wrapping_mul(2_654_435_761) >> 28) as u8;
            [
                (x / 4) as u8 ^ n,
                (y / 4) as u8 ^ n,
                ((x + y) / 8) as u8,
                255,
            ]
        })
        .collect();
    let r = WrapMode::Repeat;
    let mut group = c.benchmark_group("mip_chain_1024");
    group.sample_size(20);
    group.bench_function("srgb8", |b| {
        b.iter(|| Texture::from_srgb8(SIDE, SIDE, texels.clone(), r, r).unwrap());
    });
    group.bench_function("data8", |b| {
        b.iter(|| Texture::from_data8(SIDE, SIDE, texels.clone(), r, r).unwrap());
    });
    group.finish();

    // 256 x 256 samples of a slightly rotated, magnified-then-minified quad: about 2.4 texels a
    // sample, so every sample blends levels 1 and 2, in the order pass 2 visits them.
    let colour = Texture::from_srgb8(SIDE, SIDE, texels.clone(), r, r).unwrap();
    let data = Texture::from_data8(SIDE, SIDE, texels, r, r).unwrap();
    let (dx, dy) = (Vec2::new(0.0023, 0.0004), Vec2::new(-0.0004, 0.0023));
    let uvs: Vec<Vec2> = (0..256 * 256)
        .map(|i| Vec2::new(0.1, 0.05) + dx * (i % 256) as f32 + dy * (i / 256) as f32)
        .collect();
    let mut group = c.benchmark_group("texture_sample_65536");
    group.sample_size(20);
    for (name, t) in [("srgb8", &colour), ("data8", &data)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                uvs.iter()
                    .fold(glam::Vec4::ZERO, |acc, &uv| acc + t.sample(uv, dx, dy))
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
