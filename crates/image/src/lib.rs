//! Linear float RGBA images for illum: OpenEXR and PNG/JPEG in and out, tone mapping, image differences.
//!
#![doc = include_str!("../README.md")]
//!
//! ## Contents
//!
//! - [`Image`]: linear RGB plus coverage `A` in [0, 1], row-major, row 0 on top.
//! - OpenEXR ([`write_exr`], [`read_exr`]): linear values kept exactly (f32 bit for bit, or f16 on
//!   request); the same image always gives the same bytes. Reads real files: RGBA, RGB, Y or a single
//!   channel, scan lines or tiles, any compression the `exr` crate supports.
//! - PNG and JPEG ([`write_png`], [`write_jpeg`], [`read_ldr`]; [`read_rgba8`] keeps the stored
//!   bytes, for textures): through a [`Display`] transform, i.e.
//!   exposure `x 2^stops`, a [`ToneMap`] (clamp, Reinhard, ACES fits, Khronos PBR Neutral), the sRGB transfer function and
//!   8-bit rounding, so linear 0.5 becomes 188. NaN displays as 0 and +inf as 1.
//! - Every writer goes through [`write_atomic`]: a temporary file in the same folder, fsync, rename,
//!   so a failure never leaves a truncated image (or destroys the previous one).
//! - Radiance maps ([`read_radiance`]): Radiance HDR (`.hdr`, RGBE, through the `image` crate's
//!   decoder, [`read_hdr`]) or OpenEXR, as linear float images with every pixel checked.
//! - [`diff`]: max, mean and 99th-percentile absolute error, RMSE, PSNR and a coverage mismatch count.
//!
//! Errors are one typed [`ImageError`] that names the file; decoders never panic on corrupt input.
//!
//! ## Files
//!
//! A ramp written as linear EXR and as a display PNG:
//!
//! ```
//! use illum_image::{Display, Image, OutputOptions, ToneMap, diff, read_exr, write_image};
//!
//! # fn main() -> Result<(), illum_image::ImageError> {
//! let mut image = Image::new(64, 32);
//! for y in 0..32 {
//!     for x in 0..64 {
//!         // A horizontal ramp from 0 to 4 (over-exposed on the right), full coverage.
//!         let v = x as f32 / 16.0;
//!         image.set(x, y, [v, 0.5 * v, 0.25, 1.0]);
//!     }
//! }
//! let dir = tempfile::tempdir().expect("temporary folder");
//!
//! // Linear EXR: the round trip is exact.
//! let exr = dir.path().join("ramp.exr");
//! write_image(&exr, &image, &OutputOptions::default())?;
//! let back = read_exr(&exr)?;
//! assert_eq!(diff(&image, &back)?.max_abs, 0.0);
//!
//! // Display PNG: one stop darker, Reinhard tone map.
//! let options = OutputOptions {
//!     display: Display { exposure: -1.0, tone_map: ToneMap::Reinhard, alpha: false },
//!     ..OutputOptions::default()
//! };
//! write_image(&dir.path().join("ramp.png"), &image, &options)?;
//! assert_eq!(illum_image::linear_to_srgb8(0.5), 188);
//! # Ok(())
//! # }
//! ```

mod atomic;
mod buffer;
mod diff;
mod error;
mod exr_io;
mod fast_png;
mod format;
mod hdr;
mod ldr;
mod tone;

pub use atomic::write_atomic;
pub use buffer::Image;
pub use diff::{COVERAGE_TOLERANCE, ImageDiff, diff};
pub use error::ImageError;
pub use exr_io::{ExrPrecision, decode_exr, encode_exr, read_exr, write_exr};
pub use fast_png::encode_png_fast;
pub use format::{Format, OutputOptions, write_image};
pub use hdr::{check_radiance, decode_hdr, read_hdr, read_radiance};
pub use ldr::{
    Rgba8, decode_ldr, decode_rgba8, encode_jpeg, encode_png, read_ldr, read_rgba8, write_jpeg,
    write_png,
};
pub use tone::{
    Display, ToneMap, aces_hill, linear_to_srgb8, pbr_neutral, srgb_decode, srgb_encode, to_rgba8,
    tone_map, tone_map_rgb,
};

/// Largest width or height of an image read from a file (the scene format's limit per side).
pub const MAX_SIDE: u32 = 32_768;
/// Largest number of pixels of an image read from a file: 2^28, the scene format's frame limit.
pub const MAX_PIXELS: u64 = 1 << 28;

/// The path named in errors of the in-memory encoders and decoders.
pub(crate) const MEMORY: &str = "<memory>";
