//! Flat vs Gouraud vs Phong: the properties that tell the three polygon shading methods apart.

use std::collections::HashSet;
use std::path::Path;

use illum_image::Image;
use illum_raster::Renderer;
use illum_scene::{Overrides, Prepared, Scene, ShadingMode};

fn scene(segments: u32, rotate: &str, light: &str, material: &str, extra: &str) -> Scene {
    let text = format!(
        r#"
[image]
width = 96
height = 96
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov_y = 40.0
[shading]
{extra}
[ambient]
intensity = [0.1, 0.1, 0.1]
[[light]]
{light}
[[object]]
mesh = "sphere"
segments = {segments}
rotate = {rotate}
material = {material}
"#
    );
    Scene::from_toml_str(&text, Path::new("shading.toml")).unwrap()
}

fn render_mode(scene: &Scene, mode: ShadingMode) -> (Image, usize) {
    let mut scene = scene.clone();
    scene.apply(&Overrides {
        shading: Some(mode),
        ..Overrides::default()
    });
    let prepared = Prepared::new(&scene).unwrap();
    let image = prepared.render(&mut Renderer::new()).unwrap();
    (image, prepared.polygon_count())
}

fn distinct_covered_colours(image: &Image) -> usize {
    image
        .pixels()
        .iter()
        .filter(|p| p[3] == 1.0)
        .map(|p| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()])
        .collect::<HashSet<_>>()
        .len()
}

fn max_red(image: &Image) -> f32 {
    image
        .pixels()
        .iter()
        .filter(|p| p[3] == 1.0)
        .map(|p| p[0])
        .fold(0.0, f32::max)
}

const OFF_AXIS_LIGHT: &str = "kind = \"point\"\nposition = [2.0, 3.0, 4.0]";
const SHINY: &str = "{ ka = 1.0, kd = 0.5, ks = 0.8, n = 100.0 }";

#[test]
fn flat_gives_one_colour_per_polygon() {
    let s = scene(12, "[0.0, 0.0, 0.0]", OFF_AXIS_LIGHT, SHINY, "");
    let (flat, polygons) = render_mode(&s, ShadingMode::Flat);
    let (gouraud, _) = render_mode(&s, ShadingMode::Gouraud);
    let (phong, _) = render_mode(&s, ShadingMode::Phong);
    // 12 segments: 12 x 6 = 72 polygons, about half of them facing the camera.
    assert_eq!(polygons, 72);
    let n_flat = distinct_covered_colours(&flat);
    assert!(
        n_flat <= polygons / 2 + 6,
        "flat: {n_flat} colours for {polygons} polygons"
    );
    // Faces turned away from the light all show Ka Ia alone: one colour among them.
    assert!(n_flat >= 12, "flat: only {n_flat} colours");
    // Interpolation gives (nearly) every pixel its own colour.
    for (name, image) in [("gouraud", &gouraud), ("phong", &phong)] {
        let n = distinct_covered_colours(image);
        assert!(n > 10 * n_flat, "{name}: {n} colours vs flat {n_flat}");
    }
    // Same coverage in all three modes: shading does not move edges.
    for (a, b) in flat.pixels().iter().zip(phong.pixels()) {
        assert_eq!(a[3], b[3]);
    }
}

#[test]
fn flat_shading_is_the_same_whole_or_triangulated() {
    let rotate = "[10.0, 20.0, 0.0]";
    let triangulated = scene(
        12,
        rotate,
        OFF_AXIS_LIGHT,
        SHINY,
        "polygons = \"triangulate\"",
    );
    let whole = scene(12, rotate, OFF_AXIS_LIGHT, SHINY, "polygons = \"scanline\"");
    let (a, _) = render_mode(&triangulated, ShadingMode::Flat);
    let (b, _) = render_mode(&whole, ShadingMode::Flat);
    let same = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| p == q)
        .count();
    // One colour per source polygon either way; only pixels whose centres lie exactly on a
    // polygon's diagonal could go to the other side of it.
    assert!(
        same * 1000 >= 995 * a.pixels().len(),
        "{same} of {} pixels equal",
        a.pixels().len()
    );
}

#[test]
fn phong_catches_a_highlight_inside_a_face_that_gouraud_misses() {
    // 8 segments turned by half a face each way: the eye looks at the middle of a face, far
    // (about 30 degrees) from its corners. Light at the eye, n = 100: at the corners
    // (R.V)^100 = cos(60 deg)^100 is nothing, so Gouraud interpolates no highlight at all, while
    // Phong's interpolated normal points at the eye near the face's middle: spec close to 1.
    let light = "kind = \"point\"\nposition = [0.0, 0.0, 4.0]";
    let s = scene(8, "[22.5, 22.5, 0.0]", light, SHINY, "");
    let (gouraud, _) = render_mode(&s, ShadingMode::Gouraud);
    let (phong, _) = render_mode(&s, ShadingMode::Phong);
    let (g, p) = (max_red(&gouraud), max_red(&phong));
    // Without specular the peak is at most Ka Ia + Kd = 0.6.
    assert!(g < 0.65, "gouraud peak {g}");
    assert!(p > g + 0.4, "phong peak {p} vs gouraud {g}");
}

#[test]
fn gouraud_approaches_phong_as_the_tessellation_grows() {
    let diffuse = "{ ka = 1.0, kd = 0.8, ks = 0.0, n = 1.0 }";
    let mean_difference = |segments| {
        let s = scene(segments, "[0.0, 0.0, 0.0]", OFF_AXIS_LIGHT, diffuse, "");
        let (g, _) = render_mode(&s, ShadingMode::Gouraud);
        let (p, _) = render_mode(&s, ShadingMode::Phong);
        let d = illum_image::diff(&g, &p).unwrap();
        assert_eq!(d.coverage_mismatch, 0, "{segments} segments");
        d.mean_abs
    };
    let coarse = mean_difference(8);
    let fine = mean_difference(128);
    assert!(coarse > 1e-3, "8 segments: {coarse}");
    assert!(
        fine < coarse / 10.0,
        "128 segments: {fine} vs 8 segments: {coarse}"
    );
}
