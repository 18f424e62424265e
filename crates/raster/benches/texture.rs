//! Building a texture's mip chain: a 1024 x 1024 colour texture (sRGB bytes, each level
//! re-encoded from linear means) and the same bytes as a data texture (linear bytes).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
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
}

criterion_group!(benches, bench);
criterion_main!(benches);
