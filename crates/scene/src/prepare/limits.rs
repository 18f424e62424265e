//! The limits a scene is checked against before anything is loaded: the format's image and
//! render limits, and the rasterizer's own, tighter in places.

use crate::{Scene, SceneError};

/// Checks `scene`'s image and `[render]` limits and the rasterizer's, so that a scene too large
/// to draw is reported before any loading rather than at the first frame.
pub(super) fn check(scene: &Scene) -> Result<(), SceneError> {
    let origin = &scene.origin;
    scene
        .image
        .check_limits()
        .map_err(|m| SceneError::input(origin, m))?;
    check_raster(scene).map_err(|m| SceneError::input(origin, m))?;
    scene
        .render
        .check_limits()
        .map_err(|m| SceneError::input(origin, m))
}

/// The rasterizer's limits on the image size, the samples per axis and the samples a side.
fn check_raster(scene: &Scene) -> Result<(), String> {
    let i = &scene.image;
    let extent = u64::from(i.width.max(i.height)) * u64::from(i.samples);
    if i.width > illum_raster::MAX_SIZE
        || i.height > illum_raster::MAX_SIZE
        || i.samples > illum_raster::MAX_SAMPLES
        || extent > u64::from(illum_raster::MAX_SAMPLE_EXTENT)
    {
        return Err(format!(
            "image {}x{} with {} samples per axis exceeds the rasterizer's limits ({} pixels a side, \
             {} samples per axis, {} samples a side)",
            i.width,
            i.height,
            i.samples,
            illum_raster::MAX_SIZE,
            illum_raster::MAX_SAMPLES,
            illum_raster::MAX_SAMPLE_EXTENT
        ));
    }
    Ok(())
}
