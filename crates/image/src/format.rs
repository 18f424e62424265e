//! Output formats and the one-call writer.

use std::fmt;
use std::path::Path;

use crate::ldr::effective_jpeg_quality;
use crate::{Display, ExrPrecision, Image, ImageError, write_exr, write_jpeg, write_png};

/// An image file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// PNG, 8-bit sRGB.
    Png,
    /// JPEG, 8-bit sRGB.
    Jpeg,
    /// OpenEXR, linear float.
    Exr,
    /// Radiance HDR (RGBE), linear float; read only (environment maps).
    Hdr,
}

impl Format {
    /// The format named by the extension of `path`, case-insensitive: `png`, `jpg` or `jpeg`, `exr`.
    pub fn from_path(path: &Path) -> Result<Format, ImageError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("jpg" | "jpeg") => Ok(Format::Jpeg),
            Some("exr") => Ok(Format::Exr),
            _ => Err(ImageError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Png => "PNG",
            Format::Jpeg => "JPEG",
            Format::Exr => "OpenEXR",
            Format::Hdr => "Radiance HDR",
        })
    }
}

/// All output settings in one place.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OutputOptions {
    /// Display transform for PNG and JPEG (EXR stays linear and ignores it).
    pub display: Display,
    /// Sample type for EXR.
    pub exr: ExrPrecision,
    /// JPEG quality 1..=100; 0 means 90.
    pub jpeg_quality: u8,
}

impl OutputOptions {
    /// The JPEG quality actually used: `jpeg_quality`, or 90 when it is 0, capped at 100.
    #[must_use]
    pub fn effective_jpeg_quality(&self) -> u8 {
        effective_jpeg_quality(self.jpeg_quality)
    }
}

/// Writes `image` in the format named by the extension of `path` (see [`Format::from_path`]),
/// atomically: EXR linear with `options.exr`, PNG and JPEG through `options.display`.
pub fn write_image(path: &Path, image: &Image, options: &OutputOptions) -> Result<(), ImageError> {
    match Format::from_path(path)? {
        Format::Png => write_png(path, image, &options.display),
        Format::Jpeg => write_jpeg(path, image, &options.display, options.jpeg_quality),
        Format::Exr => write_exr(path, image, options.exr),
        // `from_path` names only the formats written; HDR is read alone.
        Format::Hdr => Err(ImageError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_from_extension() {
        assert_eq!(
            Format::from_path(Path::new("a/b.PNG")).unwrap(),
            Format::Png
        );
        assert_eq!(Format::from_path(Path::new("x.jpg")).unwrap(), Format::Jpeg);
        assert_eq!(
            Format::from_path(Path::new("x.JpEg")).unwrap(),
            Format::Jpeg
        );
        assert_eq!(Format::from_path(Path::new("x.exr")).unwrap(), Format::Exr);
        for bad in ["x.tif", "x", "exr", "x.png.bak"] {
            let err = Format::from_path(Path::new(bad)).unwrap_err();
            assert!(matches!(&err, ImageError::UnknownFormat { path } if path == Path::new(bad)));
            assert!(err.to_string().contains(bad));
        }
    }

    #[test]
    fn jpeg_quality_defaults() {
        let mut o = OutputOptions::default();
        assert_eq!(o.effective_jpeg_quality(), 90);
        o.jpeg_quality = 250;
        assert_eq!(o.effective_jpeg_quality(), 100);
        o.jpeg_quality = 40;
        assert_eq!(o.effective_jpeg_quality(), 40);
    }
}
