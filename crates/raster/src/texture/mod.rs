//! Textures: a mip chain of sRGB-encoded RGBA8 levels, wrap modes, bilinear and trilinear
//! sampling with the level chosen from the screen-space footprint, and the texture coordinates
//! of a triangle with their screen-space derivatives.
//!
//! Texels are stored as 8-bit sRGB (alpha linear), four bytes each, and decoded to linear through
//! a 256-entry table when sampled: a 4096 x 4096 texture and its chain take 85 MB instead of the
//! 340 MB of `f32` RGBA, and models such as Sponza carry dozens of textures. Filtering (mip
//! construction and interpolation) happens on linear values.
//!
//! `storage` holds the texture and its constructors, `mips` builds the chain, `srgb` the byte
//! tables, `wrap` the wrap modes, `sample` the reads (one level, trilinear, several textures or
//! points at once), `uv` the coordinates a triangle's samples read at.

mod mips;
mod sample;
mod srgb;
mod storage;
mod uv;
mod wrap;

#[cfg(test)]
mod tests;

pub(crate) use sample::sample_each;
pub(crate) use srgb::{Channels, GB, RGB};
pub use storage::{MAX_TEXTURE_SIZE, Texture, TextureError};
pub(crate) use uv::{UvAt, UvSetup};
pub use wrap::WrapMode;
