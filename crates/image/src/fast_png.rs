//! PNG encoding tuned for throughput: deflate's fast setting, for many small images (thumbnails).

use std::path::Path;

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder as _};

use crate::tone::to_8bit;
use crate::{Display, Format, Image, ImageError, MEMORY};

/// Encodes `image` as an 8-bit sRGB PNG (RGBA if `display.alpha`, else RGB), as
/// [`crate::encode_png`] does, with deflate's `Fast` setting and adaptive filtering.
///
/// The pixels are the same as [`crate::encode_png`]'s, the file larger: `benches/encode.rs`
/// measured `Fast` at ~3-6 ms and 69,972 bytes against `Default`'s ~35 ms and 43,294 bytes on a
/// 640x480 render-like frame (see `PNG_COMPRESSION` in `ldr.rs`). A batch of thumbnails, where
/// the encoder is a large share of each item, trades the size for the time.
pub fn encode_png_fast(image: &Image, display: &Display) -> Result<Vec<u8>, ImageError> {
    let (channels, color) = if display.alpha {
        (4, ExtendedColorType::Rgba8)
    } else {
        (3, ExtendedColorType::Rgb8)
    };
    let data = to_8bit(image, *display, channels);
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&data, image.width(), image.height(), color)
        .map_err(|source| ImageError::Codec {
            path: Path::new(MEMORY).to_path_buf(),
            format: Format::Png,
            source,
        })?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{decode_rgba8, encode_png};

    #[test]
    fn same_pixels_as_the_default_encoder() {
        let mut image = Image::new(37, 21);
        for y in 0..21 {
            for x in 0..37 {
                let v = x as f32 / 36.0;
                image.set(x, y, [v, 1.0 - v, y as f32 / 20.0, 0.5]);
            }
        }
        for alpha in [false, true] {
            let display = Display {
                alpha,
                ..Display::default()
            };
            let fast = encode_png_fast(&image, &display).unwrap();
            let default = encode_png(&image, &display).unwrap();
            assert_ne!(fast, default, "the two settings write different streams");
            let (a, b) = (
                decode_rgba8(&fast).unwrap(),
                decode_rgba8(&default).unwrap(),
            );
            assert_eq!(a, b);
            // Linear 0.5 coverage quantises to 128 when kept, else 255.
            assert_eq!(a.pixels[0][3], if alpha { 128 } else { 255 });
            assert_eq!(a.pixels[0][0], 0);
            assert_eq!(a.pixels[36][0], 255);
        }
    }
}
