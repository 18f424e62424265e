//! Encoder speed and size on a 640x480 render-like image.
//!
//! `cargo bench -p illum-image --bench encode -- --warm-up-time 1 --measurement-time 3`
//! Also prints the file size of every PNG deflate setting, to justify the one `encode_png` uses.

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use illum_image::{Display, ExrPrecision, Image, encode_exr, encode_png, to_rgba8};
use image::ImageEncoder as _;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

/// A frame like the renderer makes: sky gradient, checkered floor, two Phong-lit spheres with
/// highlights above 1, partial coverage on the silhouettes.
fn render_like(width: u32, height: u32) -> Image {
    let mut image = Image::new(width, height);
    let spheres = [
        ([-0.6f32, 0.0, 3.0], 0.8f32, [0.8f32, 0.2, 0.1]),
        ([0.9, 0.2, 4.0], 0.9, [0.2, 0.4, 0.9]),
    ];
    let light = {
        let l = [-0.5f32, 0.8, -0.6];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        [l[0] / n, l[1] / n, l[2] / n]
    };
    let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for y in 0..height {
        for x in 0..width {
            let u = (x as f32 + 0.5) / width as f32 * 2.0 - 1.0;
            let v = 1.0 - (y as f32 + 0.5) / height as f32 * 2.0;
            let d = {
                let d = [u * 1.333, v, 1.5];
                let n = dot(d, d).sqrt();
                [d[0] / n, d[1] / n, d[2] / n]
            };
            let mut colour = [0.3 + 0.4 * v.max(0.0), 0.4 + 0.3 * v.max(0.0), 0.7, 0.0];
            if d[1] < -0.05 {
                let t = -1.0 / d[1];
                let (px, pz) = (d[0] * t, d[2] * t);
                let checker = ((px.floor() + pz.floor()) as i32).rem_euclid(2) as f32;
                let shade = (0.2 + 0.6 * checker) * light[1] / (1.0 + 0.02 * t * t);
                colour = [shade, shade, shade * 0.9, 1.0];
            }
            let mut nearest = f32::INFINITY;
            for (centre, radius, kd) in spheres {
                let b = dot(d, centre);
                let c = dot(centre, centre) - radius * radius;
                let disc = b * b - c;
                if disc <= 0.0 {
                    continue;
                }
                let t = b - disc.sqrt();
                if t <= 0.0 || t >= nearest {
                    continue;
                }
                nearest = t;
                let p = [d[0] * t, d[1] * t, d[2] * t];
                let n = [
                    (p[0] - centre[0]) / radius,
                    (p[1] - centre[1]) / radius,
                    (p[2] - centre[2]) / radius,
                ];
                let nl = dot(n, light).max(0.0);
                let r = [
                    2.0 * nl * n[0] - light[0],
                    2.0 * nl * n[1] - light[1],
                    2.0 * nl * n[2] - light[2],
                ];
                let spec = if nl > 0.0 {
                    dot(r, [-d[0], -d[1], -d[2]]).max(0.0).powf(40.0) * 3.0
                } else {
                    0.0
                };
                // Coverage falls off over the last pixel of the silhouette.
                let edge = (disc.sqrt() * width as f32 * 0.25).min(1.0);
                let mut shaded = [
                    0.05 + kd[0] * nl + spec,
                    0.05 + kd[1] * nl + spec,
                    0.05 + kd[2] * nl + spec,
                ];
                for (s, &bg) in shaded.iter_mut().zip(&colour[..3]) {
                    *s = *s * edge + bg * (1.0 - edge);
                }
                colour = [shaded[0], shaded[1], shaded[2], edge.max(colour[3])];
            }
            image.set(x, y, colour);
        }
    }
    image
}

fn png_with(rgb: &[u8], compression: CompressionType, filter: FilterType) -> Vec<u8> {
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, compression, filter)
        .write_image(rgb, 640, 480, image::ExtendedColorType::Rgb8)
        .unwrap();
    out
}

const OPTIONS: [(&str, CompressionType); 5] = [
    ("fast", CompressionType::Fast),
    ("level3", CompressionType::Level(3)),
    ("default", CompressionType::Default),
    ("level9", CompressionType::Level(9)),
    ("best", CompressionType::Best),
];

fn bench(c: &mut Criterion) {
    let image = render_like(640, 480);
    let display = Display::default();
    let rgb: Vec<u8> = to_rgba8(&image, &display)
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    for (name, compression) in OPTIONS {
        let start = Instant::now();
        let bytes = png_with(&rgb, compression, FilterType::Adaptive);
        eprintln!(
            "png {name:8} adaptive: {:7} bytes, one encode {:?}",
            bytes.len(),
            start.elapsed()
        );
    }
    for (name, f32_or_f16) in [("f32", ExrPrecision::F32), ("f16", ExrPrecision::F16)] {
        let bytes = encode_exr(&image, f32_or_f16).unwrap();
        eprintln!("exr {name}: {} bytes", bytes.len());
    }

    let mut group = c.benchmark_group("png_compression_640x480");
    for (name, compression) in OPTIONS {
        group.bench_function(name, |b| {
            b.iter(|| png_with(black_box(&rgb), compression, FilterType::Adaptive));
        });
    }
    group.finish();

    c.bench_function("to_rgba8_640x480", |b| {
        b.iter(|| to_rgba8(black_box(&image), &display));
    });
    c.bench_function("encode_png_640x480", |b| {
        b.iter(|| encode_png(black_box(&image), &display));
    });
    c.bench_function("encode_exr_f32_640x480", |b| {
        b.iter(|| encode_exr(black_box(&image), ExrPrecision::F32));
    });
    c.bench_function("encode_exr_f16_640x480", |b| {
        b.iter(|| encode_exr(black_box(&image), ExrPrecision::F16));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
