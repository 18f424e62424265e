//! A sphere lit from the camera is radially symmetric: mirrored pixels agree.

use std::path::Path;

use illum_image::Image;
use illum_scene::Scene;
use illum_tests::render;

fn lit_from_camera(polygons: &str, segments: u32, mode: &str) -> Image {
    let text = format!(
        r#"
[image]
width = 81
height = 81
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov_y = 40.0
[shading]
mode = "{mode}"
polygons = "{polygons}"
[ambient]
intensity = [0.1, 0.1, 0.1]
[[light]]
kind = "point"
position = [0.0, 0.0, 4.0]
intensity = [1.0, 1.0, 1.0]
[[object]]
mesh = "sphere"
segments = {segments}
material = {{ ka = 1.0, kd = 0.6, ks = 0.4, n = 10.0 }}
"#
    );
    render(&Scene::from_toml_str(&text, Path::new("symmetry.toml")).unwrap()).unwrap()
}

/// Largest difference between pixel (x, y) and its mirror images in x and in y, over pixels whose
/// mirror images are covered as well; and the number of coverage disagreements.
fn mirror_error(image: &Image) -> (f32, usize) {
    let (w, h) = (image.width(), image.height());
    let mut max = 0.0_f32;
    let mut coverage = 0;
    for y in 0..h {
        for x in 0..w {
            let p = image.get(x, y);
            for q in [image.get(w - 1 - x, y), image.get(x, h - 1 - y)] {
                if (p[3] == 1.0) != (q[3] == 1.0) {
                    coverage += 1;
                } else if p[3] == 1.0 {
                    for c in 0..3 {
                        max = max.max((p[c] - q[c]).abs());
                    }
                }
            }
        }
    }
    (max, coverage)
}

#[test]
fn sphere_lit_from_the_camera_is_mirror_symmetric() {
    // Triangulated quads split along one diagonal, so mirroring swaps the diagonal: the error
    // shrinks with the tessellation. 128 segments: within 1e-2 (measured at about a third of it).
    for mode in ["gouraud", "phong"] {
        let image = lit_from_camera("triangulate", 128, mode);
        let (max, coverage) = mirror_error(&image);
        assert!(max < 1e-2, "{mode}: mirrored pixels differ by {max}");
        // A pixel on the outline may fall on either side of a mirrored edge (the top-left rule).
        assert!(
            coverage <= 2 * 81 * 2,
            "{mode}: {coverage} coverage mismatches"
        );
    }
}

#[test]
fn radial_profile_falls_off_from_the_centre() {
    // Along the four axes from the centre the intensity is the same function of the radius, and
    // it decreases (N.L and R.V fall as the normal turns away from the eye).
    let image = lit_from_camera("triangulate", 128, "phong");
    let c = 40;
    let mut previous = f32::INFINITY;
    for r in 0..14 {
        let samples = [
            image.get(c + r, c),
            image.get(c - r, c),
            image.get(c, c + r),
            image.get(c, c - r),
        ];
        let v = samples[0][0];
        for s in samples {
            assert_eq!(s[3], 1.0);
            assert!((s[0] - v).abs() < 1e-2, "radius {r}: {samples:?}");
        }
        assert!(v <= previous + 1e-4, "radius {r}: {v} after {previous}");
        previous = v;
    }
    // Ka Ia + Il (Kd + Ks) at the centre, Ka Ia + something small near the rim.
    assert!((image.get(c, c)[0] - (0.1 + 0.6 + 0.4)).abs() < 1e-3);
    assert!(previous < 0.9, "{previous}");
}
