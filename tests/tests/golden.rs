//! Every scene in `scenes/` against its committed golden image.
//!
//! Each scene is rendered at a quarter of its width and height and compared with
//! `tests/golden/<name>.exr` (f16). Tolerance: every channel (RGB and coverage) within 2e-3 in
//! linear values on at least 99.9% of the pixels (`illum_tests::GOLDEN_MAX_ABS`,
//! `GOLDEN_MIN_FRACTION`). After a deliberate change, `cargo xtask golden --bless` remakes them.

use illum_image::read_exr;
use illum_tests::{compare, golden_path, render_golden, scene_name, scene_paths, workspace_root};

#[test]
fn every_scene_matches_its_golden_image() {
    let scenes = scene_paths();
    assert!(!scenes.is_empty());
    let mut failures = Vec::new();
    for path in &scenes {
        let name = scene_name(path);
        let golden_file = golden_path(&name);
        let actual = match render_golden(path) {
            Ok(image) => image,
            Err(e) => {
                failures.push(format!("{name}: render failed: {e}"));
                continue;
            }
        };
        let golden = match read_exr(&golden_file) {
            Ok(image) => image,
            Err(e) => {
                failures.push(format!(
                    "{name}: no golden image ({e}); run `cargo xtask golden --bless`"
                ));
                continue;
            }
        };
        match compare(&actual, &golden) {
            None => failures.push(format!(
                "{name}: size {}x{} but the golden is {}x{}",
                actual.width(),
                actual.height(),
                golden.width(),
                golden.height()
            )),
            Some(d) if !d.passes() => {
                // Keep the render for a look next to the golden.
                let out = workspace_root().join("target").join("golden-actual");
                let kept = std::fs::create_dir_all(&out)
                    .ok()
                    .and_then(|()| {
                        let p = out.join(format!("{name}.exr"));
                        illum_image::write_exr(&p, &actual, illum_image::ExrPrecision::F32)
                            .ok()
                            .map(|()| p)
                    })
                    .map_or_else(String::new, |p| {
                        format!(" (render kept in {})", p.display())
                    });
                failures.push(format!("{name}: {d}{kept}"));
            }
            Some(d) => println!("{name}: {d}"),
        }
    }
    assert!(
        failures.is_empty(),
        "golden mismatches:\n{}",
        failures.join("\n")
    );
}

#[test]
fn every_golden_image_has_a_scene() {
    let dir = workspace_root().join("tests").join("golden");
    let names: Vec<String> = scene_paths().iter().map(|p| scene_name(p)).collect();
    for entry in std::fs::read_dir(&dir).expect("tests/golden exists") {
        let path = entry.unwrap().path();
        let stem = scene_name(&path);
        assert!(
            names.contains(&stem),
            "{} has no scene in scenes/ (stale golden)",
            path.display()
        );
    }
}
