//! PNG and JPEG output and input with the `image` crate.

use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

use image::codecs::jpeg::JpegEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{DynamicImage, ExtendedColorType, ImageEncoder as _};

use crate::atomic::{read_file, write_atomic};
use crate::tone::to_8bit;
use crate::{Display, Format, Image, ImageError, MEMORY, srgb_decode};

/// PNG deflate setting, `Default` with adaptive filtering. Measured with `benches/encode.rs` on a
/// 640x480 render-like frame (sky gradient, checkered floor, two shaded spheres), 2 shared cores:
///
/// | setting        | bytes  | encode  |
/// |----------------|--------|---------|
/// | `Fast`         | 69 972 | ~3-6 ms |
/// | `Level(3)`     | 48 880 | ~17 ms  |
/// | `Default`      | 43 294 | ~35 ms  |
/// | `Best` (= 9)   | 41 503 | ~89 ms  |
///
/// On an 800x800 synthetic image with flat regions (OpenEXR's BrightRings) `Fast` is 3.2 times the
/// size of `Default`; only on noisy photographs does `Fast` match it. Renders have flat regions,
/// so the balanced level; `Best` costs 2.5 times the time for 4 %.
const PNG_COMPRESSION: CompressionType = CompressionType::Default;

/// Default JPEG quality, used when 0 is asked for.
const DEFAULT_JPEG_QUALITY: u8 = 90;

/// JPEG quality `q` capped at 100, with 0 meaning [`DEFAULT_JPEG_QUALITY`].
pub(crate) fn effective_jpeg_quality(q: u8) -> u8 {
    if q == 0 {
        DEFAULT_JPEG_QUALITY
    } else {
        q.min(100)
    }
}

/// Encodes `image` as an 8-bit sRGB PNG in memory (RGBA if `display.alpha`, else RGB).
pub fn encode_png(image: &Image, display: &Display) -> Result<Vec<u8>, ImageError> {
    encode_png_at(image, *display, Path::new(MEMORY))
}

fn encode_png_at(image: &Image, display: Display, path: &Path) -> Result<Vec<u8>, ImageError> {
    let (channels, color) = if display.alpha {
        (4, ExtendedColorType::Rgba8)
    } else {
        (3, ExtendedColorType::Rgb8)
    };
    let data = to_8bit(image, display, channels);
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, PNG_COMPRESSION, FilterType::Adaptive)
        .write_image(&data, image.width(), image.height(), color)
        .map_err(|source| ImageError::Codec {
            path: path.to_path_buf(),
            format: Format::Png,
            source,
        })?;
    Ok(bytes)
}

/// Writes `image` as an 8-bit sRGB PNG through `display` (exposure, tone map, sRGB), atomically.
///
/// The alpha channel (coverage, linear) is written only when `display.alpha`.
pub fn write_png(path: &Path, image: &Image, display: &Display) -> Result<(), ImageError> {
    let bytes = encode_png_at(image, *display, path)?;
    write_atomic(path, &bytes)
}

/// Encodes `image` as an 8-bit sRGB JPEG in memory; `quality` 1..=100 (0 means 90). No alpha.
pub fn encode_jpeg(image: &Image, display: &Display, quality: u8) -> Result<Vec<u8>, ImageError> {
    encode_jpeg_at(image, *display, quality, Path::new(MEMORY))
}

fn encode_jpeg_at(
    image: &Image,
    display: Display,
    quality: u8,
    path: &Path,
) -> Result<Vec<u8>, ImageError> {
    let quality = effective_jpeg_quality(quality);
    let data = to_8bit(image, display, 3);
    let mut bytes = Vec::new();
    JpegEncoder::new_with_quality(&mut bytes, quality)
        .write_image(
            &data,
            image.width(),
            image.height(),
            ExtendedColorType::Rgb8,
        )
        .map_err(|source| ImageError::Codec {
            path: path.to_path_buf(),
            format: Format::Jpeg,
            source,
        })?;
    Ok(bytes)
}

/// Writes `image` as an 8-bit sRGB JPEG through `display`, atomically; `quality` 1..=100 (0 means 90).
///
/// JPEG has no alpha: `display.alpha` is ignored.
pub fn write_jpeg(
    path: &Path,
    image: &Image,
    display: &Display,
    quality: u8,
) -> Result<(), ImageError> {
    let bytes = encode_jpeg_at(image, *display, quality, path)?;
    write_atomic(path, &bytes)
}

/// Reads a PNG or JPEG file (format from its content) and decodes sRGB to linear.
///
/// Colour channels go through [`srgb_decode`]; alpha is taken as linear coverage, 1 when absent.
/// Grey images are replicated to RGB, 16-bit PNGs keep their precision. Corrupt or truncated files
/// give [`ImageError::Codec`], never a panic.
pub fn read_ldr(path: &Path) -> Result<Image, ImageError> {
    let bytes = read_file(path)?;
    decode_at(&bytes, path)
}

/// Decodes a PNG or JPEG held in memory; see [`read_ldr`].
pub fn decode_ldr(bytes: &[u8]) -> Result<Image, ImageError> {
    decode_at(bytes, Path::new(MEMORY))
}

/// An image as its file stores it: 8-bit RGBA, no transfer function applied (sRGB bytes for
/// colours, plain numbers for data maps), row 0 on top. [`read_rgba8`] and [`decode_rgba8`]
/// give it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgba8 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels, row-major.
    pub pixels: Vec<[u8; 4]>,
}

/// Reads a PNG or JPEG file and keeps its bytes: what textures are built from, without a
/// round trip through linear floats.
///
/// Grey images are replicated to RGB, alpha is 255 when absent, 16-bit channels are rounded to
/// 8 bits. Corrupt or truncated files give [`ImageError::Codec`], never a panic.
///
/// ```
/// let png = illum_image::encode_png(&illum_image::Image::new(2, 1), &Default::default())?;
/// let image = illum_image::decode_rgba8(&png)?;
/// assert_eq!((image.width, image.height), (2, 1));
/// assert_eq!(image.pixels, vec![[0, 0, 0, 255]; 2]);
/// # Ok::<(), illum_image::ImageError>(())
/// ```
pub fn read_rgba8(path: &Path) -> Result<Rgba8, ImageError> {
    Ok(rgba8_of(load_at(&read_file(path)?, path)?))
}

/// Decodes a PNG or JPEG held in memory to its bytes; see [`read_rgba8`].
pub fn decode_rgba8(bytes: &[u8]) -> Result<Rgba8, ImageError> {
    Ok(rgba8_of(load_at(bytes, Path::new(MEMORY))?))
}

fn rgba8_of(decoded: DynamicImage) -> Rgba8 {
    let (width, height) = (decoded.width(), decoded.height());
    let pixels = decoded.into_rgba8().pixels().map(|p| p.0).collect();
    Rgba8 {
        width,
        height,
        pixels,
    }
}

/// The decoder's image of `bytes` (named `path` in errors).
fn load_at(bytes: &[u8], path: &Path) -> Result<DynamicImage, ImageError> {
    let format = match image::guess_format(bytes) {
        Ok(image::ImageFormat::Jpeg) => Format::Jpeg,
        _ => Format::from_path(path).unwrap_or(Format::Png),
    };
    // Third-party decoder on untrusted bytes: a panic becomes an error.
    panic::catch_unwind(AssertUnwindSafe(|| image::load_from_memory(bytes)))
        .map_err(|_| ImageError::DecoderPanic {
            path: path.to_path_buf(),
            format,
        })?
        .map_err(|source| ImageError::Codec {
            path: path.to_path_buf(),
            format,
            source,
        })
}

fn decode_at(bytes: &[u8], path: &Path) -> Result<Image, ImageError> {
    let decoded = load_at(bytes, path)?;
    let (width, height) = (decoded.width(), decoded.height());
    let pixels = if is_16_bit(&decoded) {
        decoded
            .into_rgba16()
            .pixels()
            .map(|p| {
                let [r, g, b, a] = p.0.map(|v| f32::from(v) / 65535.0);
                [srgb_decode(r), srgb_decode(g), srgb_decode(b), a]
            })
            .collect()
    } else {
        let lut: [f32; 256] = std::array::from_fn(|v| srgb_decode(v as f32 / 255.0));
        decoded
            .into_rgba8()
            .pixels()
            .map(|p| {
                let [r, g, b, a] = p.0;
                [
                    lut[r as usize],
                    lut[g as usize],
                    lut[b as usize],
                    f32::from(a) / 255.0,
                ]
            })
            .collect()
    };
    Image::from_pixels(width, height, pixels)
}

fn is_16_bit(image: &DynamicImage) -> bool {
    matches!(
        image,
        DynamicImage::ImageLuma16(_)
            | DynamicImage::ImageLumaA16(_)
            | DynamicImage::ImageRgb16(_)
            | DynamicImage::ImageRgba16(_)
    )
}
