//! The environment of a prepared scene: its map read or generated and prefiltered once, and
//! the background it shows behind the objects.

use std::sync::Arc;

use glam::Vec3;
use illum_lighting::environment::presets;
use illum_lighting::{Environment, LightingError, RadianceMap};
use illum_trace::PathCamera;

use crate::spec::{EnvironmentMap, EnvironmentSpec};
use crate::{Scene, SceneError};

/// The scene's environment, or `None`: the map of `[environment]` times its intensity, rotated,
/// with its irradiance coefficients and (except for `"uniform"`, which lights the diffuse term
/// only, as model 1's `Ka Ia` does) its specular chain, built once here and shared by every
/// frame.
pub(super) fn build(scene: &Scene) -> Result<Option<Arc<Environment>>, SceneError> {
    let Some(spec) = &scene.environment else {
        return Ok(None);
    };
    let origin = &scene.origin;
    let lighting = |e: LightingError| SceneError::input(origin, format!("environment: {e}"));
    let map = match &spec.map {
        EnvironmentMap::Uniform => presets::uniform(scene.ambient * spec.intensity),
        EnvironmentMap::Studio => scaled(presets::studio().map_err(lighting)?, spec),
        EnvironmentMap::Sky => scaled(presets::sky().map_err(lighting)?, spec),
        EnvironmentMap::File(path) => {
            let image = illum_image::read_radiance(path)
                .map_err(|e| SceneError::input(origin, e.to_string()))?;
            let texels = image
                .pixels()
                .iter()
                .map(|p| Vec3::new(p[0], p[1], p[2]) * spec.intensity)
                .collect();
            RadianceMap::new(image.width(), image.height(), texels)
        }
    }
    .map_err(lighting)?
    .with_rotation(spec.rotation);
    let environment = match spec.map {
        EnvironmentMap::Uniform => Environment::diffuse_only(map),
        _ => Environment::new(map),
    };
    Ok(Some(Arc::new(environment)))
}

/// A generated map times the scene's intensity.
fn scaled(map: RadianceMap, spec: &EnvironmentSpec) -> Result<RadianceMap, LightingError> {
    if spec.intensity == Vec3::ONE {
        return Ok(map);
    }
    let texels = map.texels().iter().map(|t| *t * spec.intensity).collect();
    RadianceMap::new(map.width(), map.height(), texels)
}

/// `rgb += (1 - a) L(d)` for every pixel of a frame (RGB premultiplied by the coverage `a`),
/// with `d` the direction of the camera ray through the pixel's centre: the map drawn behind
/// the objects, seen through the camera.
pub(super) fn composite(pixels: &mut [[f32; 4]], environment: &Environment, camera: &PathCamera) {
    let (w, _) = camera.size();
    for (k, p) in pixels.iter_mut().enumerate() {
        let rest = 1.0 - p[3].clamp(0.0, 1.0);
        if rest <= 0.0 {
            continue;
        }
        let (x, y) = ((k % w as usize) as f32 + 0.5, (k / w as usize) as f32 + 0.5);
        let l = environment.radiance(camera.ray(x, y).direction) * rest;
        p[0] += l.x;
        p[1] += l.y;
        p[2] += l.z;
    }
}
