//! Pass 2's buffers of one tile (one per thread): the sample colours, the Phong batches and
//! their colours, the blend pass's alphas.

use glam::Vec3;
use illum_lighting::{LANES, Lanes};

use super::batch::Gathered;
use crate::texture::UvAt;

/// Pass 2's buffers of one tile.
#[derive(Debug, Default)]
pub(crate) struct ShadeScratch {
    /// The colour of each sample.
    pub(crate) color: Vec<Vec3>,
    /// The tile's Phong points, in batches.
    pub(crate) gathered: Vec<Gathered>,
    /// The texture coordinates of the textured batches of `gathered` (by batch index; apart,
    /// so that untextured frames do not carry them through the cache).
    pub(crate) gathered_uvd: Vec<[UvAt; LANES]>,
    /// The colours of the batches of `gathered`, shaded in one call.
    pub(crate) batch_colors: Vec<[Lanes; 3]>,
    /// The blend pass: the alpha of each sample (1 opaque, 0 empty, between: blended only).
    pub(crate) alpha: Vec<f32>,
}
