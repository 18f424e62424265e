//! OpenEXR out and back in: the values read back are the rendered ones, bit for bit.

use std::path::Path;

use illum_image::{ExrPrecision, read_exr, write_exr};
use illum_scene::Scene;
use illum_tests::render;

fn rendered() -> illum_image::Image {
    let text = r#"
[image]
width = 48
height = 36
samples = 2
background = [0.25, 0.125, 0.0625]
[[light]]
kind = "point"
position = [2.0, 3.0, 4.0]
intensity = [3.0, 2.0, 1.0]
[[object]]
mesh = "torus"
segments = 24
rotate = [50.0, 10.0, 0.0]
material = { ka = 0.3, kd = [0.7, 0.5, 0.3], ks = 0.9, n = 15.0 }
"#;
    render(&Scene::from_toml_str(text, Path::new("exr.toml")).unwrap()).unwrap()
}

#[test]
fn f32_exr_reads_back_bit_for_bit() {
    let image = rendered();
    // Values above 1 (the strong light) and partial coverage are both present.
    assert!(image.pixels().iter().any(|p| p[0] > 1.0));
    assert!(image.pixels().iter().any(|p| p[3] > 0.0 && p[3] < 1.0));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame.exr");
    write_exr(&path, &image, ExrPrecision::F32).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!((back.width(), back.height()), (48, 36));
    for (i, (a, b)) in image.pixels().iter().zip(back.pixels()).enumerate() {
        let bits = |p: &[f32; 4]| p.map(f32::to_bits);
        assert_eq!(bits(a), bits(b), "pixel {i}: {a:?} vs {b:?}");
    }
}

#[test]
fn f16_exr_reads_back_as_the_rounded_values() {
    let image = rendered();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame-half.exr");
    write_exr(&path, &image, ExrPrecision::F16).unwrap();
    let back = read_exr(&path).unwrap();
    for (a, b) in image.pixels().iter().zip(back.pixels()) {
        for c in 0..4 {
            let want = half::f16::from_f32(a[c]).to_f32();
            assert_eq!(want.to_bits(), b[c].to_bits(), "{a:?} vs {b:?}");
        }
    }
}
