//! Radiance maps in: Radiance HDR (RGBE) and OpenEXR files as checked linear float images.

use std::io::Cursor;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

use image::ImageDecoder;
use image::codecs::hdr::HdrDecoder;

use crate::atomic::read_file;
use crate::{Format, Image, ImageError, MEMORY, decode_exr};

/// Reads a Radiance HDR (`.hdr`, RGBE) file through the `image` crate's decoder: linear RGB,
/// coverage 1, row 0 on top.
///
/// The header's size is checked against [`MAX_SIDE`](crate::MAX_SIDE) and
/// [`MAX_PIXELS`](crate::MAX_PIXELS) before any pixel memory is allocated; an empty image is
/// [`ImageError::Empty`]; corrupt or truncated files give [`ImageError::Codec`], never a panic.
pub fn read_hdr(path: &Path) -> Result<Image, ImageError> {
    decode_hdr_at(&read_file(path)?, path)
}

/// Decodes a Radiance HDR file held in memory; see [`read_hdr`].
pub fn decode_hdr(bytes: &[u8]) -> Result<Image, ImageError> {
    decode_hdr_at(bytes, Path::new(MEMORY))
}

fn decode_hdr_at(bytes: &[u8], path: &Path) -> Result<Image, ImageError> {
    let codec = |source| ImageError::Codec {
        path: path.to_path_buf(),
        format: Format::Hdr,
        source,
    };
    // Third-party decoder on untrusted bytes: a panic becomes an error.
    let decoded = panic::catch_unwind(AssertUnwindSafe(|| {
        let decoder = HdrDecoder::new(Cursor::new(bytes)).map_err(codec)?;
        let (width, height) = decoder.dimensions();
        check_size(path, width, height)?;
        let mut buf = vec![0u8; decoder.total_bytes() as usize];
        decoder.read_image(&mut buf).map_err(codec)?;
        Ok((width, height, buf))
    }))
    .map_err(|_| ImageError::DecoderPanic {
        path: path.to_path_buf(),
        format: Format::Hdr,
    })?;
    let (width, height, buf) = decoded?;
    // The decoder writes `Rgb32F`: native-endian f32 triples.
    let f = |b: &[u8]| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]);
    let pixels = buf
        .chunks_exact(12)
        .map(|c| [f(&c[0..4]), f(&c[4..8]), f(&c[8..12]), 1.0])
        .collect();
    Image::from_pixels(width, height, pixels)
}

/// Refuses an empty image or one above the limits.
fn check_size(path: &Path, width: u32, height: u32) -> Result<(), ImageError> {
    if width == 0 || height == 0 {
        return Err(ImageError::Empty {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    if width > crate::MAX_SIDE
        || height > crate::MAX_SIDE
        || u64::from(width) * u64::from(height) > crate::MAX_PIXELS
    {
        return Err(ImageError::TooLarge {
            path: path.to_path_buf(),
            width: u64::from(width),
            height: u64::from(height),
            layers: 1,
        });
    }
    Ok(())
}

/// Reads an environment map: `.hdr` ([`read_hdr`]) or `.exr` ([`crate::read_exr`]), by
/// extension (case-insensitive), as linear radiance, with every pixel checked: an empty image
/// is [`ImageError::Empty`], a NaN, infinite or negative RGB value [`ImageError::BadTexel`]
/// (naming the pixel). Alpha is ignored.
pub fn read_radiance(path: &Path) -> Result<Image, ImageError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let image = match ext.as_deref() {
        Some("hdr") => read_hdr(path)?,
        Some("exr") => {
            let bytes = read_file(path)?;
            decode_exr(&bytes).map_err(|e| rename(e, path))?
        }
        _ => {
            return Err(ImageError::UnknownRadianceFormat {
                path: path.to_path_buf(),
            });
        }
    };
    check_radiance(&image, path)?;
    Ok(image)
}

/// An in-memory decoder's error with the file's path in place of `<memory>`.
fn rename(e: ImageError, path: &Path) -> ImageError {
    match e {
        ImageError::Exr { source, .. } => ImageError::Exr {
            path: path.to_path_buf(),
            source,
        },
        ImageError::TooLarge {
            width,
            height,
            layers,
            ..
        } => ImageError::TooLarge {
            path: path.to_path_buf(),
            width,
            height,
            layers,
        },
        ImageError::UnsupportedChannels { channels, .. } => ImageError::UnsupportedChannels {
            path: path.to_path_buf(),
            channels,
        },
        ImageError::DecoderPanic { format, .. } => ImageError::DecoderPanic {
            path: path.to_path_buf(),
            format,
        },
        other => other,
    }
}

/// Checks that `image` is not empty and every RGB value is finite and non-negative.
pub fn check_radiance(image: &Image, path: &Path) -> Result<(), ImageError> {
    check_size(path, image.width(), image.height())?;
    for (k, px) in image.pixels().iter().enumerate() {
        let rgb = [px[0], px[1], px[2]];
        if rgb.iter().any(|v| !v.is_finite() || *v < 0.0) {
            let w = image.width() as usize;
            return Err(ImageError::BadTexel {
                path: path.to_path_buf(),
                x: (k % w) as u32,
                y: (k / w) as u32,
                value: rgb,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat (uncompressed) RGBE file: `#?RADIANCE`, the format line, the size line and one
    /// 4-byte RGBE pixel per texel (rows shorter than 8 are never run-length encoded).
    fn rgbe_file(width: u32, height: u32, pixel: [u8; 4]) -> Vec<u8> {
        let mut bytes =
            format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n").into_bytes();
        for _ in 0..width * height {
            bytes.extend_from_slice(&pixel);
        }
        bytes
    }

    #[test]
    fn rgbe_decodes_to_its_value() {
        // RGBE (128, 64, 32, 129): mantissas / 256 * 2^(129 - 128) = (1.0, 0.5, 0.25).
        let image = decode_hdr(&rgbe_file(3, 2, [128, 64, 32, 129])).unwrap();
        assert_eq!((image.width(), image.height()), (3, 2));
        for px in image.pixels() {
            assert_eq!(*px, [1.0, 0.5, 0.25, 1.0]);
        }
    }

    #[test]
    fn corrupt_truncated_and_empty_files_are_errors() {
        let good = rgbe_file(4, 4, [128, 128, 128, 128]);
        let truncated = &good[..good.len() - 10];
        assert!(matches!(
            decode_hdr(truncated),
            Err(ImageError::Codec { .. } | ImageError::DecoderPanic { .. })
        ));
        assert!(matches!(
            decode_hdr(b"not a radiance file"),
            Err(ImageError::Codec { .. })
        ));
        let empty = decode_hdr(&rgbe_file(0, 0, [0; 4]));
        assert!(
            matches!(
                empty,
                Err(ImageError::Empty { .. } | ImageError::Codec { .. })
            ),
            "{empty:?}"
        );
        let huge = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n";
        assert!(matches!(
            decode_hdr(huge),
            Err(ImageError::TooLarge { .. } | ImageError::Codec { .. })
        ));
    }

    #[test]
    fn radiance_checks_name_the_bad_pixel() {
        let mut image = Image::filled(3, 2, [1.0, 1.0, 1.0, 1.0]);
        image.set(2, 1, [0.0, f32::NAN, 0.0, 1.0]);
        let err = check_radiance(&image, Path::new("sky.exr")).unwrap_err();
        assert!(
            matches!(err, ImageError::BadTexel { x: 2, y: 1, .. }),
            "{err:?}"
        );
        assert!(err.to_string().contains("sky.exr"));
        image.set(2, 1, [0.0, -1.0, 0.0, 1.0]);
        assert!(check_radiance(&image, Path::new("m.hdr")).is_err());
        assert!(matches!(
            read_radiance(Path::new("map.png")),
            Err(ImageError::UnknownRadianceFormat { .. })
        ));
    }
}
