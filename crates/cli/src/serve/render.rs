//! One frame for the page: the scene with the parameters applied, prepared and rendered by
//! illum-scene's pipeline and encoded as `illum render` encodes a PNG, so that the two give the
//! same pixels.

use std::sync::{Mutex, PoisonError};

use illum_image::{Display, Image};
use illum_raster::Renderer;
use illum_scene::{Prepared, Scene};

use super::params::{ParamError, Params};

/// Renderers (their buffers) kept between requests, one taken per render in flight.
#[derive(Default)]
pub struct RendererPool {
    free: Mutex<Vec<Renderer>>,
}

impl RendererPool {
    /// Runs `work` with a renderer from the pool (a new one when all are in use) and puts it
    /// back.
    pub fn with<T>(&self, work: impl FnOnce(&mut Renderer) -> T) -> T {
        let taken = self
            .free
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .pop();
        let mut renderer = taken.unwrap_or_default();
        let result = work(&mut renderer);
        self.free
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(renderer);
        result
    }
}

/// A copy of `base` with `params` applied, checked against the frame limits.
pub fn scene_with(base: &Scene, params: &Params) -> Result<Scene, ParamError> {
    let mut scene = base.clone();
    params.apply(&mut scene)?;
    scene.image.check_limits().map_err(|message| ParamError {
        key: Some("width".to_owned()),
        message,
    })?;
    Ok(scene)
}

/// The frame of `scene`: `Prepared::new`, then `Prepared::render`.
fn image(scene: &Scene, pool: &RendererPool) -> Result<Image, String> {
    let prepared = Prepared::new(scene).map_err(|e| e.to_string())?;
    pool.with(|r| prepared.render(r)).map_err(|e| e.to_string())
}

/// The PNG of `scene`, encoded as `illum render` writes one with its default output options
/// (exposure 0, clamp, no alpha: [`Display::default`]).
pub fn png(scene: &Scene, pool: &RendererPool) -> Result<Vec<u8>, String> {
    illum_image::encode_png(&image(scene, pool)?, &Display::default()).map_err(|e| e.to_string())
}

/// The same 8-bit sRGB values as [`png`] without the deflate step (about 35 ms of a 640x480
/// frame, see illum-image's `PNG_COMPRESSION`): the width and the height as little-endian
/// `u32`, then `width * height` RGBA pixels, row 0 first, alpha 255. The page puts them into a
/// canvas as they are.
pub fn rgba(scene: &Scene, pool: &RendererPool) -> Result<Vec<u8>, String> {
    let image = image(scene, pool)?;
    let pixels = illum_image::to_rgba8(&image, &Display::default());
    let mut out = Vec::with_capacity(8 + pixels.len());
    out.extend_from_slice(&image.width().to_le_bytes());
    out.extend_from_slice(&image.height().to_le_bytes());
    out.extend_from_slice(&pixels);
    Ok(out)
}
