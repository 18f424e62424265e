//! Writes `docs/images/fig13-global.png`: one scene rendered local (rasterized), local with
//! shadows, global (path traced) and the difference `|global - local with shadows| x 2`.
//!
//! `cargo run --release -p illum-scene --example global [OUT.png]`
//!
//! The path-traced panel uses the physical normalization with every light's intensity times
//! `pi`: the BRDF's diffuse lobe is `Kd / pi`, so a delta light of intensity `pi Il` lights a
//! point exactly as the rasterizer's `Kd Il max(N.L, 0)` does. `Ka = Kd` everywhere, so the local
//! `Ka Ia` and the environment's `Ia` reflected by the Lambertian lobe agree on an unoccluded
//! point; what is left in the difference is what global illumination adds (light from other
//! surfaces: colour bleeding) and takes away (environment light blocked: contact darkening).
#![allow(missing_docs)]

use std::f32::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use illum_image::{Display, Image, ToneMap, write_png};
use illum_raster::Renderer;
use illum_scene::{LightSpec, Normalization, Prepared, RenderMethod, Scene};

const SCENE: &str = r#"
[image]
width = 240
height = 180
samples = 2
[camera]
eye = [0.0, 1.6, 5.6]
target = [0.0, 0.8, 0.0]
fov_y = 42
[ambient]
intensity = 0.2
[[light]]
position = [1.6, 3.6, 2.4]
intensity = 0.75
[[object]]
mesh = "plane"
scale = [2.5, 1.0, 2.0]
translate = [0.5, 0.0, 0.0]
material = { ka = 0.6, kd = 0.6, ks = 0.0, n = 1 }
[[object]]
mesh = "plane"
scale = [2.0, 1.0, 2.0]
rotate = [0.0, 0.0, -90.0]
translate = [-2.0, 2.0, 0.0]
material = { ka = [0.65, 0.12, 0.1], kd = [0.65, 0.12, 0.1], ks = 0.0, n = 1 }
[[object]]
mesh = "plane"
scale = [2.5, 1.0, 2.0]
rotate = [90.0, 0.0, 0.0]
translate = [0.5, 2.0, -2.0]
material = { ka = 0.6, kd = 0.6, ks = 0.0, n = 1 }
[[object]]
mesh = "sphere"
scale = 0.7
translate = [0.55, 0.7, 0.3]
material = { ka = [0.15, 0.3, 0.65], kd = [0.15, 0.3, 0.65], ks = 0.0, n = 1 }
[[object]]
mesh = "cube"
scale = 0.5
rotate = [0.0, 30.0, 0.0]
translate = [-0.9, 0.5, -0.7]
material = { ka = 0.6, kd = 0.6, ks = 0.0, n = 1 }
"#;

fn frame(scene: &Scene) -> Image {
    let start = Instant::now();
    let prepared = Prepared::new(scene).expect("the figure's scene is valid");
    let prepare = start.elapsed();
    let start = Instant::now();
    let image = prepared
        .render(&mut Renderer::new())
        .expect("the figure's scene renders");
    let render = start.elapsed();
    eprintln!(
        "{:>6} shadows {:5}: prepare {:.1} ms, render {:.1} ms",
        scene.render.method.name(),
        scene.shading.shadows,
        prepare.as_secs_f64() * 1e3,
        render.as_secs_f64() * 1e3
    );
    image
}

fn main() {
    let out = std::env::args_os().nth(1).map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/images/fig13-global.png"),
        PathBuf::from,
    );
    let mut scene = Scene::from_toml_str(SCENE, Path::new("fig13.toml")).expect("valid scene");
    let local = frame(&scene);
    scene.shading.shadows = true;
    let shadows = frame(&scene);
    scene.render.method = RenderMethod::Path;
    scene.render.normalization = Normalization::Physical;
    scene.render.spp = 96;
    scene.render.bounces = 5;
    for light in &mut scene.lights {
        if let LightSpec::Point { intensity, .. } = light {
            *intensity *= PI;
        }
    }
    let global = frame(&scene);

    let (w, h) = (local.width(), local.height());
    let mut figure = Image::new(4 * w, h);
    for y in 0..h {
        for x in 0..w {
            let g = global.get(x, y);
            let s = shadows.get(x, y);
            let diff = [0, 1, 2].map(|c| 2.0 * (g[c] - s[c]).abs());
            figure.set(x, y, local.get(x, y));
            figure.set(w + x, y, s);
            figure.set(2 * w + x, y, g);
            figure.set(3 * w + x, y, [diff[0], diff[1], diff[2], 1.0]);
        }
    }
    let display = Display {
        exposure: 0.0,
        tone_map: ToneMap::Clamp,
        alpha: false,
    };
    write_png(&out, &figure, &display).expect("the figure is written");
    eprintln!("wrote {}", out.display());
}
