//! The one error type of the crate.

use std::io;
use std::path::PathBuf;

use crate::Format;

/// Everything that can go wrong reading, writing or comparing images.
///
/// Every variant that concerns a file names its path. In-memory encoders and decoders
/// ([`encode_png`](crate::encode_png), [`decode_exr`](crate::decode_exr), ...) use the
/// placeholder path `<memory>`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImageError {
    /// A pixel buffer does not hold `width * height` pixels.
    #[error("a {width}x{height} image needs {expected} pixels, got {actual}")]
    PixelCount {
        /// Image width in pixels.
        width: u32,
        /// Image height in pixels.
        height: u32,
        /// `width * height`.
        expected: usize,
        /// Length of the buffer that was given.
        actual: usize,
    },
    /// Two images that must have the same size do not.
    #[error("images differ in size: {a_width}x{a_height} and {b_width}x{b_height}")]
    SizeMismatch {
        /// Width of the first image.
        a_width: u32,
        /// Height of the first image.
        a_height: u32,
        /// Width of the second image.
        b_width: u32,
        /// Height of the second image.
        b_height: u32,
    },
    /// The file extension names no format this crate writes (`png`, `jpg`/`jpeg`, `exr`).
    #[error("{}: unknown image format (expected extension .png, .jpg, .jpeg or .exr)", path.display())]
    UnknownFormat {
        /// The offending path.
        path: PathBuf,
    },
    /// The output path is a directory (or names no file at all, like `..`).
    #[error("{}: is a directory, not a file", path.display())]
    IsDirectory {
        /// The offending path.
        path: PathBuf,
    },
    /// The folder that should contain the output file does not exist.
    #[error("{}: folder {} does not exist", path.display(), folder.display())]
    MissingFolder {
        /// The output path.
        path: PathBuf,
        /// Its parent folder, which is missing (or is not a folder).
        folder: PathBuf,
    },
    /// An operating-system error while reading or writing a file (permission denied, disk full, ...).
    #[error("{}: cannot {action}: {source}", path.display())]
    Io {
        /// The file that was read or written.
        path: PathBuf,
        /// What was being done, e.g. "read", "create a temporary file next to it".
        action: &'static str,
        /// The underlying error; its `kind()` tells permission problems from others.
        source: io::Error,
    },
    /// The OpenEXR codec failed (corrupt or truncated file, unsupported feature, invalid image).
    #[error("{}: OpenEXR: {source}", path.display())]
    Exr {
        /// The file being read or written.
        path: PathBuf,
        /// The error of the `exr` crate.
        source: exr::error::Error,
    },
    /// The PNG or JPEG codec failed (corrupt or truncated file, image too large for the format).
    #[error("{}: {format}: {source}", path.display())]
    Codec {
        /// The file being read or written.
        path: PathBuf,
        /// PNG or JPEG.
        format: Format,
        /// The error of the `image` crate.
        source: image::ImageError,
    },
    /// An EXR file has no layer with colour channels this crate understands.
    #[error("{}: no layer with RGB, Y or a single channel (found channels: {channels})", path.display())]
    UnsupportedChannels {
        /// The file being read.
        path: PathBuf,
        /// Comma-separated channel names of all layers.
        channels: String,
    },
    /// A file declares an image larger than [`MAX_SIDE`](crate::MAX_SIDE) a side or
    /// [`MAX_PIXELS`](crate::MAX_PIXELS) in all: refused before any pixel memory is allocated.
    #[error("{}: image of {width}x{height} pixels ({layers} layers) exceeds the limits of {} a side and {} pixels in all", path.display(), crate::MAX_SIDE, crate::MAX_PIXELS)]
    TooLarge {
        /// The file being read.
        path: PathBuf,
        /// Width of the largest layer.
        width: u64,
        /// Height of the largest layer.
        height: u64,
        /// Number of layers (parts) in the file.
        layers: usize,
    },
    /// A decoder panicked on malformed input; reported as an error instead of unwinding further.
    #[error("{}: {format} decoder failed on malformed data", path.display())]
    DecoderPanic {
        /// The file being read.
        path: PathBuf,
        /// The format whose decoder failed.
        format: Format,
    },
    /// An image file that holds no pixels (0 x 0, or a side of 0).
    #[error("{}: the image is empty ({width}x{height})", path.display())]
    Empty {
        /// The file being read.
        path: PathBuf,
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// A pixel of a radiance image that is NaN, infinite or negative.
    #[error("{}: pixel ({x}, {y}) is not a finite non-negative radiance ({value:?})", path.display())]
    BadTexel {
        /// The file being read.
        path: PathBuf,
        /// Column.
        x: u32,
        /// Row, from the top.
        y: u32,
        /// Its RGB.
        value: [f32; 3],
    },
    /// An environment map whose extension names no format read for it (`.hdr`, `.exr`).
    #[error("{}: unknown environment map format (expected extension .hdr or .exr)", path.display())]
    UnknownRadianceFormat {
        /// The offending path.
        path: PathBuf,
    },
}
