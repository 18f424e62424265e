//! File-level tests: EXR and PNG/JPEG round trips, real-world EXR layouts built with the `exr` crate,
//! corrupt input, atomic writes through the public writers.

use std::fs;
use std::path::Path;

use exr::prelude::{
    AnyChannel, AnyChannels, Blocks, Compression, Encoding, FlatSamples, Layer, LayerAttributes,
    LineOrder, ReadChannels as _, ReadLayers as _, SmallVec, WritableImage as _, f16,
};
use illum_image::{
    Display, ExrPrecision, Format, Image, ImageError, OutputOptions, ToneMap, decode_exr,
    decode_ldr, decode_rgba8, diff, encode_exr, encode_jpeg, encode_png, read_exr, read_ldr,
    read_rgba8, srgb_decode, write_exr, write_image, write_jpeg, write_png,
};

/// A test image with values a renderer produces and some it should not: negatives, > 1, tiny.
fn sample_image(width: u32, height: u32) -> Image {
    let mut image = Image::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let u = x as f32 / width as f32;
            let v = y as f32 / height as f32;
            image.set(
                x,
                y,
                [
                    u * 7.5 - 0.5,
                    (v * 3.1).sin() * 1e-3,
                    u * v * 1234.5,
                    (u + v).min(1.0),
                ],
            );
        }
    }
    image
}

fn exr_file(layers: Vec<Layer<AnyChannels<FlatSamples>>>) -> Vec<u8> {
    let size = layers[0].size;
    let attributes = exr::meta::header::ImageAttributes::with_size(size);
    let image = exr::prelude::Image::from_layers(attributes, layers);
    let mut bytes = Vec::new();
    image
        .write()
        .to_buffered(std::io::Cursor::new(&mut bytes))
        .unwrap();
    bytes
}

fn layer(
    name: Option<&str>,
    size: (usize, usize),
    encoding: Encoding,
    channels: Vec<AnyChannel<FlatSamples>>,
) -> Layer<AnyChannels<FlatSamples>> {
    let attributes = match name {
        Some(n) => LayerAttributes::named(n),
        None => LayerAttributes::default(),
    };
    Layer::new(
        size,
        attributes,
        encoding,
        AnyChannels::sort(SmallVec::from_vec(channels)),
    )
}

fn f32_channel(name: &str, values: impl Iterator<Item = f32>) -> AnyChannel<FlatSamples> {
    AnyChannel::new(name, FlatSamples::F32(values.collect()))
}

fn f16_channel(name: &str, values: impl Iterator<Item = f32>) -> AnyChannel<FlatSamples> {
    AnyChannel::new(name, FlatSamples::F16(values.map(f16::from_f32).collect()))
}

// ---------------------------------------------------------------------------------------------
// EXR round trips

#[test]
fn exr_f32_round_trip_is_bit_exact() {
    let mut image = sample_image(37, 23);
    // Specials survive too.
    image.set(
        0,
        0,
        [
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            f32::MIN_POSITIVE / 8.0,
        ],
    );
    image.set(1, 0, [f32::MAX, -f32::MAX, 1e-30, 0.0]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("round.exr");
    write_exr(&path, &image, ExrPrecision::F32).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!((back.width(), back.height()), (37, 23));
    for (a, b) in image.as_flat().iter().zip(back.as_flat()) {
        assert_eq!(a.to_bits(), b.to_bits(), "{a} became {b}");
    }
    // NaN payloads are stored as raw bits as well.
    let nan = Image::filled(2, 2, [f32::NAN, 1.0, 2.0, 0.5]);
    let back = decode_exr(&encode_exr(&nan, ExrPrecision::F32).unwrap()).unwrap();
    assert!(back.get(1, 1)[0].is_nan());
    assert_eq!(back.get(1, 1)[1..], [1.0, 2.0, 0.5]);
}

#[test]
fn exr_f16_round_trip_within_half_precision() {
    let image = sample_image(40, 30);
    let back = decode_exr(&encode_exr(&image, ExrPrecision::F16).unwrap()).unwrap();
    for (&a, &b) in image.as_flat().iter().zip(back.as_flat()) {
        // Round to nearest half: relative error <= 2^-11 for normals, absolute <= 2^-25 for
        // subnormals (half's smallest step is 2^-24).
        let tolerance = (a.abs() * 2f32.powi(-11)).max(2f32.powi(-25));
        assert!((a - b).abs() <= tolerance, "{a} became {b}");
    }
    // Beyond half's range: inf, as the format defines.
    let big = Image::filled(1, 1, [1e6, -1e6, 65504.0, 1.0]);
    let back = decode_exr(&encode_exr(&big, ExrPrecision::F16).unwrap()).unwrap();
    assert_eq!(
        back.get(0, 0),
        [f32::INFINITY, f32::NEG_INFINITY, 65504.0, 1.0]
    );
}

#[test]
fn exr_same_image_same_bytes_and_f16_is_smaller() {
    let image = sample_image(64, 200);
    let a = encode_exr(&image, ExrPrecision::F32).unwrap();
    let b = encode_exr(&image, ExrPrecision::F32).unwrap();
    assert_eq!(a, b);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.exr");
    write_exr(&path, &image, ExrPrecision::F32).unwrap();
    assert_eq!(fs::read(&path).unwrap(), a);
    let half = encode_exr(&image, ExrPrecision::F16).unwrap();
    assert!(half.len() < a.len(), "{} !< {}", half.len(), a.len());
    assert_eq!(&a[..4], &[0x76, 0x2f, 0x31, 0x01], "EXR magic number");
}

#[test]
fn exr_row_zero_is_the_top_row() {
    let mut image = Image::new(2, 3);
    image.set(1, 0, [1.0, 2.0, 3.0, 1.0]);
    let bytes = encode_exr(&image, ExrPrecision::F32).unwrap();
    // Read it back with exr itself: its y axis points down (row 0 = top of the display window).
    let read = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(&bytes))
        .unwrap()
        .layer_data;
    let r = read
        .channel_data
        .list
        .iter()
        .find(|c| c.name.eq("R"))
        .unwrap();
    assert_eq!(r.sample_data.value_by_flat_index(1).to_f32(), 1.0);
    assert_eq!(r.sample_data.value_by_flat_index(3).to_f32(), 0.0);
}

// ---------------------------------------------------------------------------------------------
// EXR layouts found in real files

#[test]
fn reads_rgb_without_alpha_as_opaque() {
    let values = [0.25f32, -2.0, 8.0, 0.5, 0.0, 1.0];
    let bytes = exr_file(vec![layer(
        None,
        (3, 2),
        Encoding::SMALL_LOSSLESS,
        vec![
            f32_channel("R", values.iter().copied()),
            f32_channel("G", values.iter().map(|v| v * 2.0)),
            f32_channel("B", values.iter().map(|v| v * 3.0)),
        ],
    )]);
    let image = decode_exr(&bytes).unwrap();
    assert_eq!(image.get(1, 0), [-2.0, -4.0, -6.0, 1.0]);
    assert_eq!(image.get(2, 1), [1.0, 2.0, 3.0, 1.0]);
}

#[test]
fn reads_single_g_and_y_channels_replicated() {
    let g = exr_file(vec![layer(
        None,
        (4, 1),
        Encoding::UNCOMPRESSED,
        vec![f32_channel("G", [1e-20f32, 3.0, 1e20, -7.0].into_iter())],
    )]);
    let image = decode_exr(&g).unwrap();
    assert_eq!(image.get(2, 0), [1e20, 1e20, 1e20, 1.0]);
    assert_eq!(image.get(3, 0), [-7.0, -7.0, -7.0, 1.0]);

    let y = exr_file(vec![layer(
        None,
        (2, 2),
        Encoding::FAST_LOSSLESS,
        vec![
            f16_channel("Y", [0.5f32, 1.5, 2.0, 4.0].into_iter()),
            f16_channel("A", [1.0f32, 0.5, 0.25, 0.0].into_iter()),
        ],
    )]);
    let image = decode_exr(&y).unwrap();
    assert_eq!(image.get(1, 0), [1.5, 1.5, 1.5, 0.5]);
    assert_eq!(image.get(0, 1), [2.0, 2.0, 2.0, 0.25]);
}

#[test]
fn reads_tiled_half_piz_and_every_compression() {
    let (w, h) = (70usize, 45usize); // not a multiple of the tile size
    let r = |i: usize| (i % w) as f32 / 8.0;
    let g = |i: usize| (i / w) as f32 / 4.0;
    let compressions = [
        Compression::Uncompressed,
        Compression::RLE,
        Compression::ZIP1,
        Compression::ZIP16,
        Compression::PIZ,
    ];
    for compression in compressions {
        for blocks in [Blocks::ScanLines, Blocks::Tiles(exr::prelude::Vec2(32, 16))] {
            let encoding = Encoding {
                compression,
                blocks,
                line_order: LineOrder::Increasing,
            };
            let bytes = exr_file(vec![layer(
                Some("beauty"),
                (w, h),
                encoding,
                vec![
                    f16_channel("R", (0..w * h).map(r)),
                    f16_channel("G", (0..w * h).map(g)),
                    f16_channel("B", (0..w * h).map(|_| 0.125)),
                    f16_channel("A", (0..w * h).map(|_| 0.75)),
                ],
            )]);
            let image = decode_exr(&bytes).unwrap();
            assert_eq!((image.width(), image.height()), (70, 45));
            // Multiples of 1/8 below 16 are exact in half.
            for (i, p) in image.pixels().iter().enumerate() {
                assert_eq!(
                    *p,
                    [r(i), g(i), 0.125, 0.75],
                    "{compression:?} {blocks:?} pixel {i}"
                );
            }
        }
    }
}

#[test]
fn reads_the_full_resolution_of_mip_maps() {
    use exr::math::RoundingMode;
    let full = exr::prelude::Vec2(16usize, 8usize);
    let levels: Vec<_> = exr::meta::mip_map_levels(RoundingMode::Down, full).collect();
    assert!(levels.len() > 1);
    let channel = |name: &'static str, value: f32| {
        let level_data = levels
            .iter()
            .enumerate()
            .map(|(i, (_, size))| FlatSamples::F32(vec![value + i as f32; size.area()]))
            .collect();
        AnyChannel::new(
            name,
            exr::prelude::Levels::Mip {
                rounding_mode: RoundingMode::Down,
                level_data,
            },
        )
    };
    let layer = Layer::new(
        full,
        LayerAttributes::default(),
        Encoding::FAST_LOSSLESS, // tiled, as mip maps require
        AnyChannels::sort(SmallVec::from_vec(vec![
            channel("R", 0.5),
            channel("G", 10.0),
            channel("B", 20.0),
        ])),
    );
    let mut bytes = Vec::new();
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_buffered(std::io::Cursor::new(&mut bytes))
        .unwrap();
    let image = decode_exr(&bytes).unwrap();
    assert_eq!((image.width(), image.height()), (16, 8));
    assert!(image.pixels().iter().all(|p| *p == [0.5, 10.0, 20.0, 1.0]));
}

#[test]
fn picks_the_first_layer_with_colour() {
    let depth = layer(
        Some("aux"),
        (2, 1),
        Encoding::UNCOMPRESSED,
        vec![
            f32_channel("U", [9.0f32, 9.0].into_iter()),
            f32_channel("V", [9.0f32, 9.0].into_iter()),
        ],
    );
    let colour = layer(
        Some("colour"),
        (2, 1),
        Encoding::UNCOMPRESSED,
        vec![
            f32_channel("R", [1.0f32, 2.0].into_iter()),
            f32_channel("G", [3.0f32, 4.0].into_iter()),
            f32_channel("B", [5.0f32, 6.0].into_iter()),
        ],
    );
    let image = decode_exr(&exr_file(vec![depth, colour])).unwrap();
    assert_eq!(image.get(1, 0), [2.0, 4.0, 6.0, 1.0]);
}

#[test]
fn legacy_prefixed_channels_are_found() {
    let bytes = exr_file(vec![layer(
        None,
        (1, 1),
        Encoding::UNCOMPRESSED,
        vec![
            f32_channel("diffuse.R", [0.5f32].into_iter()),
            f32_channel("diffuse.G", [0.25f32].into_iter()),
            f32_channel("diffuse.B", [0.125f32].into_iter()),
            f32_channel("normal.X", [0.0f32].into_iter()),
            f32_channel("normal.Y", [1.0f32].into_iter()),
        ],
    )]);
    assert_eq!(
        decode_exr(&bytes).unwrap().get(0, 0),
        [0.5, 0.25, 0.125, 1.0]
    );
}

#[test]
fn layer_without_colour_is_a_typed_error() {
    let bytes = exr_file(vec![layer(
        None,
        (1, 1),
        Encoding::UNCOMPRESSED,
        vec![
            f32_channel("U", [0.0f32].into_iter()),
            f32_channel("V", [0.0f32].into_iter()),
        ],
    )]);
    let err = decode_exr(&bytes).unwrap_err();
    match &err {
        ImageError::UnsupportedChannels { channels, .. } => assert_eq!(channels, "U, V"),
        other => panic!("unexpected {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Corrupt and truncated input

#[test]
fn truncated_or_corrupt_exr_is_an_error_not_a_panic() {
    let bytes = encode_exr(&sample_image(48, 40), ExrPrecision::F32).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.exr");
    fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = read_exr(&path).unwrap_err();
    assert!(matches!(err, ImageError::Exr { .. }), "{err:?}");
    assert!(err.to_string().contains("cut.exr"), "{err}");

    for len in (0..bytes.len()).step_by(97) {
        assert!(decode_exr(&bytes[..len]).is_err(), "truncated at {len}");
    }
    // Flipped bytes in the header and in the pixel data must not panic; most are errors, and the
    // ones that decode still give an image of the stated size.
    for i in (0..bytes.len()).step_by(13) {
        let mut bad = bytes.clone();
        bad[i] ^= 0xA5;
        if let Ok(image) = decode_exr(&bad) {
            assert_eq!(
                image.pixels().len(),
                image.width() as usize * image.height() as usize
            );
        }
    }
    assert!(matches!(
        decode_exr(b"not an exr file"),
        Err(ImageError::Exr { .. })
    ));
    let missing = dir.path().join("missing.exr");
    assert!(matches!(read_exr(&missing), Err(ImageError::Io { path, .. }) if path == missing));
}

#[test]
fn truncated_or_corrupt_png_and_jpeg_are_errors() {
    let image = sample_image(32, 32);
    let png = encode_png(&image, &Display::default()).unwrap();
    for len in [0, 8, 20, 40, png.len() / 2, png.len() - 13] {
        let err = decode_ldr(&png[..len]).unwrap_err();
        assert!(
            matches!(err, ImageError::Codec { .. }),
            "png cut at {len}: {err:?}"
        );
    }
    let jpeg = encode_jpeg(&image, &Display::default(), 80).unwrap();
    for len in [0, 3, 100, jpeg.len() / 3] {
        assert!(decode_ldr(&jpeg[..len]).is_err(), "jpeg cut at {len}");
    }
    for i in (0..png.len()).step_by(7) {
        let mut bad = png.clone();
        bad[i] ^= 0x5A;
        let _ = decode_ldr(&bad); // must not panic; CRCs make most of these errors
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("junk.png");
    fs::write(&path, b"\x89PNG\r\n\x1a\n garbage").unwrap();
    let err = read_ldr(&path).unwrap_err();
    assert!(err.to_string().contains("junk.png"), "{err}");
}

// ---------------------------------------------------------------------------------------------
// PNG / JPEG

fn decode_png_bytes(bytes: &[u8]) -> image::DynamicImage {
    image::load_from_memory_with_format(bytes, image::ImageFormat::Png).unwrap()
}

#[test]
fn png_encodes_known_srgb_values() {
    let image = Image::from_pixels(
        4,
        1,
        vec![
            [0.5, 0.0, 1.0, 1.0],
            [0.25, 2.0, -1.0, 0.5],
            [f32::NAN, f32::INFINITY, 0.18, 0.0],
            [
                srgb_decode(128.0 / 255.0),
                srgb_decode(64.0 / 255.0),
                0.0,
                1.0,
            ],
        ],
    )
    .unwrap();
    let png = decode_png_bytes(&encode_png(&image, &Display::default()).unwrap());
    assert_eq!(png.color(), image::ColorType::Rgb8, "no alpha unless asked");
    let rgb = png.into_rgb8();
    assert_eq!(rgb.get_pixel(0, 0).0, [188, 0, 255]);
    assert_eq!(rgb.get_pixel(1, 0).0, [137, 255, 0]); // 0.25 -> 255 * 0.5371 = 136.96
    assert_eq!(rgb.get_pixel(2, 0).0, [0, 255, 118]);
    assert_eq!(rgb.get_pixel(3, 0).0, [128, 64, 0]);

    let with_alpha = Display {
        alpha: true,
        ..Display::default()
    };
    let png = decode_png_bytes(&encode_png(&image, &with_alpha).unwrap());
    assert_eq!(png.color(), image::ColorType::Rgba8);
    let rgba = png.into_rgba8();
    assert_eq!(rgba.get_pixel(0, 0).0, [188, 0, 255, 255]);
    assert_eq!(rgba.get_pixel(1, 0).0, [137, 255, 0, 128]);
    assert_eq!(rgba.get_pixel(2, 0).0, [0, 255, 118, 0]);
}

#[test]
fn png_exposure_and_tone_maps() {
    let image = Image::filled(1, 1, [0.25, 1.0, 3.0, 1.0]);
    let plus_one = Display {
        exposure: 1.0,
        ..Display::default()
    };
    let rgb = decode_png_bytes(&encode_png(&image, &plus_one).unwrap()).into_rgb8();
    // 0.25 * 2 = 0.5 -> 188; the others clip.
    assert_eq!(rgb.get_pixel(0, 0).0, [188, 255, 255]);
    let reinhard = Display {
        tone_map: ToneMap::Reinhard,
        ..Display::default()
    };
    let rgb = decode_png_bytes(&encode_png(&image, &reinhard).unwrap()).into_rgb8();
    // 0.25 -> 0.2 -> 124.0; 1 -> 0.5 -> 188; 3 -> 0.75 -> 225.6.
    assert_eq!(rgb.get_pixel(0, 0).0, [124, 188, 225]);
}

#[test]
fn png_round_trip_through_read_ldr() {
    let image = sample_image(50, 20);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.png");
    let display = Display {
        alpha: true,
        ..Display::default()
    };
    write_png(&path, &image, &display).unwrap();
    let back = read_ldr(&path).unwrap();
    assert_eq!((back.width(), back.height()), (50, 20));
    for (a, b) in image.pixels().iter().zip(back.pixels()) {
        for c in 0..3 {
            let expected = a[c].clamp(0.0, 1.0);
            // Half a code step in sRGB space, seen in linear space: at most ~0.5/255 * 2.4 * (1.055...)
            assert!((expected - b[c]).abs() <= 0.006, "{} vs {}", expected, b[c]);
        }
        assert!((a[3] - b[3]).abs() <= 0.5 / 255.0 + 1e-6);
    }
    assert_eq!(back.get(0, 0)[0], 0.0);
    assert_eq!(srgb_decode(188.0 / 255.0), read_ldr_single(188));
}

#[test]
fn rgba8_keeps_the_stored_bytes_of_grey_rgb_and_16_bit_pngs() {
    use image::{ExtendedColorType, ImageEncoder as _};
    let png = |data: &[u8], w: u32, kind: ExtendedColorType| {
        let mut bytes = Vec::new();
        image::codecs::png::PngEncoder::new(&mut bytes)
            .write_image(data, w, 1, kind)
            .unwrap();
        bytes
    };
    let grey = decode_rgba8(&png(&[0, 77, 255], 3, ExtendedColorType::L8)).unwrap();
    assert_eq!((grey.width, grey.height), (3, 1));
    assert_eq!(
        grey.pixels,
        [[0, 0, 0, 255], [77, 77, 77, 255], [255, 255, 255, 255]]
    );
    let rgba = decode_rgba8(&png(&[10, 20, 30, 40], 1, ExtendedColorType::Rgba8)).unwrap();
    assert_eq!(rgba.pixels, [[10, 20, 30, 40]]);
    // 16 bits to 8: 257 k is k exactly; 0x8080 is 128.
    let wide: Vec<u8> = [257u16 * 9, 0x8080, 65535]
        .iter()
        .flat_map(|v| v.to_be_bytes())
        .collect();
    let rgb16 = decode_rgba8(&png(&wide, 1, ExtendedColorType::Rgb16)).unwrap();
    assert_eq!(rgb16.pixels, [[9, 128, 255, 255]]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.png");
    fs::write(&path, png(&[0, 77, 255], 3, ExtendedColorType::L8)).unwrap();
    assert_eq!(read_rgba8(&path).unwrap(), grey);
    let err = decode_rgba8(b"\x89PNG not really").unwrap_err().to_string();
    assert!(err.contains("PNG"), "{err}");
}

fn read_ldr_single(code: u8) -> f32 {
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image_rgb(code)
        .unwrap();
    decode_ldr(&bytes).unwrap().get(0, 0)[0]
}

trait WriteOne {
    fn write_image_rgb(self, code: u8) -> image::ImageResult<()>;
}

impl<W: std::io::Write> WriteOne for image::codecs::png::PngEncoder<W> {
    fn write_image_rgb(self, code: u8) -> image::ImageResult<()> {
        use image::ImageEncoder;
        self.write_image(&[code, code, code], 1, 1, image::ExtendedColorType::Rgb8)
    }
}

#[test]
fn jpeg_writes_close_values_and_quality_matters() {
    let image = Image::filled(32, 16, [0.5, 0.214_041, 0.0, 1.0]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.JPG");
    write_image(&path, &image, &OutputOptions::default()).unwrap();
    let rgb = image::open(&path).unwrap().into_rgb8();
    let p = rgb.get_pixel(10, 8).0;
    assert!(
        p[0].abs_diff(188) <= 2 && p[1].abs_diff(128) <= 2 && p[2] <= 2,
        "{p:?}"
    );
    let detailed = sample_image(64, 64);
    let small = encode_jpeg(&detailed, &Display::default(), 10).unwrap();
    let large = encode_jpeg(&detailed, &Display::default(), 100).unwrap();
    assert!(small.len() < large.len());
    let q0 = encode_jpeg(&detailed, &Display::default(), 0).unwrap();
    let q90 = encode_jpeg(&detailed, &Display::default(), 90).unwrap();
    assert_eq!(q0, q90);
    write_jpeg(&path, &detailed, &Display::default(), 50).unwrap();
    assert!(read_ldr(&path).is_ok());
}

// ---------------------------------------------------------------------------------------------
// write_image and atomicity

#[test]
fn write_image_dispatches_on_extension() {
    let image = sample_image(8, 8);
    let dir = tempfile::tempdir().unwrap();
    let options = OutputOptions {
        exr: ExrPrecision::F16,
        ..OutputOptions::default()
    };
    for (name, magic) in [
        ("a.png", &b"\x89PNG"[..]),
        ("a.jpeg", &[0xFF, 0xD8][..]),
        ("a.EXR", &[0x76, 0x2f, 0x31, 0x01][..]),
    ] {
        let path = dir.path().join(name);
        write_image(&path, &image, &options).unwrap();
        assert!(fs::read(&path).unwrap().starts_with(magic), "{name}");
    }
    // F16 requested: within half precision, not exact.
    let back = read_exr(&dir.path().join("a.EXR")).unwrap();
    assert!(diff(&image, &back).unwrap().max_abs > 0.0);
    let err = write_image(&dir.path().join("a.bmp"), &image, &options).unwrap_err();
    assert!(matches!(err, ImageError::UnknownFormat { .. }));
    assert_eq!(Format::from_path(Path::new("a.exr")).unwrap(), Format::Exr);
}

fn no_temporaries(folder: &Path) {
    let left: Vec<_> = fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn failed_writes_keep_the_previous_file() {
    let dir = tempfile::tempdir().unwrap();
    let image = sample_image(8, 8);
    for name in ["out.png", "out.exr", "out.jpg"] {
        let path = dir.path().join(name);
        fs::write(&path, b"previous").unwrap();
        // A 0 x 0 image cannot be encoded as PNG or JPEG; EXR rejects it as well.
        let err = write_image(&path, &Image::new(0, 0), &OutputOptions::default()).unwrap_err();
        assert!(err.to_string().contains(name), "{err}");
        assert_eq!(fs::read(&path).unwrap(), b"previous", "{name}");
    }
    // Writing where a folder is: typed error, folder untouched.
    let folder = dir.path().join("folder.png");
    fs::create_dir(&folder).unwrap();
    let err = write_png(&folder, &image, &Display::default()).unwrap_err();
    assert!(matches!(&err, ImageError::IsDirectory { path } if path == &folder));
    // Missing folder.
    let err = write_exr(&dir.path().join("no/such/x.exr"), &image, ExrPrecision::F32).unwrap_err();
    assert!(matches!(err, ImageError::MissingFolder { .. }));
    no_temporaries(dir.path());
}

#[cfg(unix)]
#[test]
fn read_only_folder_keeps_the_previous_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("ro");
    fs::create_dir(&folder).unwrap();
    let path = folder.join("out.png");
    fs::write(&path, b"previous").unwrap();
    fs::set_permissions(&folder, fs::Permissions::from_mode(0o555)).unwrap();
    let enforced = fs::write(folder.join("probe"), b"").is_err();
    let result = write_png(&path, &sample_image(4, 4), &Display::default());
    fs::set_permissions(&folder, fs::Permissions::from_mode(0o755)).unwrap();
    if enforced {
        let err = result.unwrap_err();
        assert!(
            matches!(&err, ImageError::Io { source, .. } if source.kind() == std::io::ErrorKind::PermissionDenied),
            "{err:?}"
        );
        assert!(err.to_string().contains("out.png"));
        assert_eq!(fs::read(&path).unwrap(), b"previous");
    } else {
        // Running as root: permissions are not enforced, the write must then simply succeed.
        result.unwrap();
        assert!(fs::read(&path).unwrap().starts_with(b"\x89PNG"));
    }
    no_temporaries(&folder);
}
