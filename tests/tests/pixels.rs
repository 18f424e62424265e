//! Hand-computed pixels through the whole pipeline (TOML text -> Scene -> Prepared -> Image).

use std::path::Path;

use illum_scene::Scene;
use illum_tests::render;

/// An odd-sized frame so that pixel (32, 32)'s centre is exactly the image centre, which the
/// camera's axis hits at the sphere's vertex (0, 0, 1) (32 segments: column 24, ring 8), where
/// the smooth normal is (0, 0, 1).
fn head_on(light: &str, material: &str, mode: &str) -> String {
    format!(
        r#"
[image]
width = 65
height = 65
background = [0.1, 0.2, 0.3]
[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov_y = 30.0
[shading]
mode = "{mode}"
[ambient]
intensity = [0.2, 0.3, 0.4]
[[light]]
{light}
[[object]]
mesh = "sphere"
segments = 32
material = {material}
"#
    )
}

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, Path::new("head-on.toml")).expect("valid scene")
}

fn assert_close(got: [f32; 4], want: [f32; 3], tol: f32, what: &str) {
    for c in 0..3 {
        assert!(
            (got[c] - want[c]).abs() <= tol,
            "{what}: channel {c}: got {got:?}, want {want:?} (tolerance {tol})"
        );
    }
}

#[test]
fn centre_of_a_sphere_lit_head_on_is_ka_ia_plus_il_kd() {
    // Directional light travelling along -Z: L = (0, 0, 1) everywhere, N.L = 1 at the centre.
    let light = "kind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\nintensity = [0.9, 0.8, 0.7]";
    let material = "{ ka = [0.5, 0.6, 0.7], kd = [0.4, 0.3, 0.2], ks = 0.0, n = 10.0 }";
    // Ka Ia + Il Kd, per channel.
    let want = [
        0.5 * 0.2 + 0.9 * 0.4,
        0.6 * 0.3 + 0.8 * 0.3,
        0.7 * 0.4 + 0.7 * 0.2,
    ];
    for mode in ["gouraud", "phong"] {
        let image = render(&scene(&head_on(light, material, mode))).unwrap();
        let centre = image.get(32, 32);
        assert_eq!(centre[3], 1.0, "{mode}: centre covered");
        assert_close(centre, want, 1e-5, mode);
        // The corner sees the background, uncovered.
        assert_eq!(image.get(0, 0), [0.1, 0.2, 0.3, 0.0], "{mode}: corner");
    }
}

#[test]
fn centre_with_the_light_at_the_eye_adds_ks() {
    // Point light at the eye: at the centre L = V = N, so R = N, R.V = 1, spec = 1 for any n
    // (Phong), H = N for Blinn; no attenuation (p = 0, K = 0).
    let light = "kind = \"point\"\nposition = [0.0, 0.0, 5.0]\nintensity = [1.0, 0.5, 0.25]";
    let material = "{ ka = 0.5, kd = 0.4, ks = 0.3, n = 50.0 }";
    let want = [
        0.5 * 0.2 + 1.0 * (0.4 + 0.3),
        0.5 * 0.3 + 0.5 * (0.4 + 0.3),
        0.5 * 0.4 + 0.25 * (0.4 + 0.3),
    ];
    for specular in ["phong", "blinn"] {
        let text = head_on(light, material, "phong").replace(
            "mode = \"phong\"",
            &format!("mode = \"phong\"\nspecular = \"{specular}\""),
        );
        let image = render(&scene(&text)).unwrap();
        assert_close(image.get(32, 32), want, 1e-4, specular);
    }
}

#[test]
fn ambient_only_is_ka_ia_on_every_covered_pixel_in_every_mode() {
    let light = "kind = \"point\"\nposition = [3.0, 2.0, 5.0]";
    let material = "{ ka = [0.5, 0.6, 0.7], kd = 0.0, ks = 0.0, n = 10.0 }";
    let want = [0.5 * 0.2, 0.6 * 0.3, 0.7 * 0.4];
    for mode in ["flat", "gouraud", "phong"] {
        let image = render(&scene(&head_on(light, material, mode))).unwrap();
        let mut covered = 0;
        for p in image.pixels() {
            if p[3] == 1.0 {
                covered += 1;
                assert_close(*p, want, 1e-6, mode);
            }
        }
        // The outline of a unit sphere seen from distance 5 has a radius of tan(asin(0.2)) / tan(15 deg)
        // = 0.762 half-heights, 24.8 pixels: pi 24.8^2 = 1930 pixels (a little fewer: the polygonal
        // outline lies inside the circle).
        assert!(
            (1800..1960).contains(&covered),
            "{mode}: {covered} covered pixels"
        );
    }
}

#[test]
fn supersampled_edge_pixels_blend_with_the_background() {
    // With 4x4 samples a pixel on the outline is a mix: alpha strictly between 0 and 1 and the
    // colour between the background and the sphere's (ambient-only) colour.
    let light = "kind = \"point\"\nposition = [3.0, 2.0, 5.0]";
    let material = "{ ka = 1.0, kd = 0.0, ks = 0.0, n = 10.0 }";
    let text = head_on(light, material, "phong").replace("[image]", "[image]\nsamples = 4");
    let image = render(&scene(&text)).unwrap();
    let mut partial = 0;
    for p in image.pixels() {
        let a = p[3];
        // Each pixel is a*sphere + (1-a)*background with sphere = Ia, per channel.
        let sphere = [0.2, 0.3, 0.4];
        let background = [0.1, 0.2, 0.3];
        for c in 0..3 {
            let want = a * sphere[c] + (1.0 - a) * background[c];
            assert!((p[c] - want).abs() < 1e-5, "{p:?} alpha {a}");
        }
        if a > 0.0 && a < 1.0 {
            partial += 1;
            // Coverage comes in steps of 1/16.
            assert!((a * 16.0 - (a * 16.0).round()).abs() < 1e-5, "{a}");
        }
    }
    assert!(partial > 40, "{partial} partially covered pixels");
}
