//! `[environment]`, `light = []` and the `[image]` display keys, through the whole pipeline.

use std::path::Path;

use glam::Vec3;
use illum_image::ToneMap;
use illum_raster::Renderer;
use illum_scene::{EnvironmentMap, Prepared, Scene};

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, Path::new("dir/test.toml")).unwrap()
}

fn error(text: &str) -> String {
    Scene::from_toml_str(text, Path::new("test.toml"))
        .unwrap_err()
        .to_string()
}

fn render(scene: &Scene) -> illum_image::Image {
    Prepared::new(scene)
        .unwrap()
        .render(&mut Renderer::new())
        .unwrap()
}

#[test]
fn an_empty_light_list_means_no_lights_and_no_key_the_default_light() {
    assert_eq!(scene("").lights.len(), 1);
    assert!(scene("light = []").lights.is_empty());
    let s = scene("light = []\n[ambient]\nintensity = 0.5\n");
    // Only the ambient term lights the sphere: Ka Ia = 0.6 * 0.5 at its centre.
    let image = render(&s);
    let px = image.get(image.width() / 2, image.height() / 2);
    assert!((px[0] - 0.3).abs() < 1e-6, "{px:?}");
}

#[test]
fn environment_and_image_keys_parse() {
    let s = scene(
        "[environment]\nmap = \"studio.hdr\"\nintensity = [1, 2, 3]\nrotation = 90\n\
         [image]\nbackground = \"environment\"\nexposure = -1.5\ntone_map = \"pbr-neutral\"\n",
    );
    let env = s.environment.unwrap();
    assert_eq!(
        env.map,
        EnvironmentMap::File(Path::new("dir/studio.hdr").to_path_buf())
    );
    assert_eq!(env.intensity, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(env.rotation, 90.0);
    assert!(s.image.background_environment);
    assert_eq!(s.image.exposure, -1.5);
    assert_eq!(s.image.tone_map, Some(ToneMap::PbrNeutral));
    assert_eq!(
        scene("[image]\ntone_map = \"aces\"").image.tone_map,
        Some(ToneMap::AcesHill)
    );
    for (name, map) in [
        ("uniform", EnvironmentMap::Uniform),
        ("studio", EnvironmentMap::Studio),
        ("sky", EnvironmentMap::Sky),
    ] {
        let s = scene(&format!("[environment]\nmap = \"{name}\""));
        assert_eq!(s.environment.unwrap().map, map);
    }
    assert!(scene("").environment.is_none());
}

#[test]
fn bad_environment_keys_are_placed_errors() {
    let e = error("[environment]\nmap = \"room.png\"");
    assert!(
        e.contains("test.toml:2:7") && e.contains("unknown environment map"),
        "{e}"
    );
    let e = error("[environment]\nintensity = 2");
    assert!(e.contains("needs a map"), "{e}");
    let e = error("[environment]\nmap = \"sky\"\nintensity = -1");
    assert!(e.contains("negative"), "{e}");
    let e = error("[image]\nbackground = \"environment\"");
    assert!(e.contains("needs an [environment]"), "{e}");
    let e = error("[image]\nbackground = \"sky\"");
    assert!(e.contains("unknown background"), "{e}");
    let e = error("[image]\ntone_map = \"filmic\"");
    assert!(e.contains("pbr-neutral"), "{e}");
    let e = error("[environment]\nmap = \"sky\"\ncolour = 1");
    assert!(e.contains("colour"), "{e}");
    // A missing map file names itself.
    let s = scene("[environment]\nmap = \"missing.hdr\"");
    let e = Prepared::new(&s).unwrap_err().to_string();
    assert!(e.contains("missing.hdr"), "{e}");
}

#[test]
fn the_uniform_map_renders_as_the_ambient_term() {
    for mode in ["flat", "gouraud", "phong"] {
        let base = format!(
            "[image]\nwidth = 64\nheight = 48\n[shading]\nmode = \"{mode}\"\n\
             [ambient]\nintensity = [0.2, 0.3, 0.4]\n"
        );
        let ambient = render(&scene(&base));
        let uniform = render(&scene(&format!("{base}[environment]\nmap = \"uniform\"\n")));
        let d = illum_image::diff(&ambient, &uniform).unwrap();
        assert!(d.max_abs <= 1e-6, "{mode}: {}", d.max_abs);
        // Both ran: the sphere is lit (the ambient term is nowhere zero on it).
        let c = uniform.get(32, 24);
        assert!(c[0] > 0.1, "{c:?}");
    }
}

#[test]
fn the_background_shows_the_map_through_the_camera() {
    // The default camera looks along -Z from (0, 0, 5): its top-left pixel looks 17 degrees up,
    // at the studio's grey surround (0.25 above the horizon's 5-degree blend, no soft box in
    // view); the centre is the sphere's.
    let s = scene(
        "light = []\n[image]\nwidth = 32\nheight = 24\nbackground = \"environment\"\n\
         [environment]\nmap = \"studio\"\n",
    );
    let image = render(&s);
    let corner = image.get(0, 0);
    assert!(corner[3] == 0.0, "{corner:?}");
    assert!((corner[0] - 0.25).abs() < 1e-6, "{corner:?}");
    let without = render(&scene(
        "light = []\n[image]\nwidth = 32\nheight = 24\n[environment]\nmap = \"studio\"\n",
    ));
    assert_eq!(without.get(0, 0)[0], 0.0);
    // The sphere is lit by the environment alone (no lights): Ka E(N) / pi + Ks S_n(R) > 0.
    let centre = image.get(16, 12);
    assert!(centre[0] > 0.05 && centre[3] == 1.0, "{centre:?}");
    assert_eq!(centre, without.get(16, 12));
}
