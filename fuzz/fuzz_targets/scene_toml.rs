//! The TOML scene parser: any text either parses into a scene or gives a placed error. A scene
//! that parses is also prepared (builtin meshes built, limits checked) and, when its frame is
//! tiny, rendered: every pixel must be finite.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // A folder that holds no models: a `mesh = "x.obj"` fails as a missing file.
    let origin = Path::new("/nonexistent-illum-fuzz/scene.toml");
    let Ok(mut scene) = illum_scene::Scene::from_toml_str(text, origin) else {
        return;
    };
    // Keep each run short: tiny frames, few paths. Limits themselves are checked by `Prepared::new`
    // on the values as parsed first.
    if illum_scene::Prepared::new(&scene).is_err() {
        return;
    }
    scene.image.width = scene.image.width.min(8);
    scene.image.height = scene.image.height.min(8);
    scene.image.samples = scene.image.samples.min(2);
    scene.render.spp = scene.render.spp.min(2);
    scene.render.bounces = scene.render.bounces.min(2);
    let Ok(prepared) = illum_scene::Prepared::new(&scene) else {
        return;
    };
    if let Ok(image) = prepared.render(&mut illum_raster::Renderer::new()) {
        for p in image.pixels() {
            assert!(p.iter().all(|v| v.is_finite()), "pixel {p:?}");
        }
    }
});
