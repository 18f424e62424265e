//! What the binary does when the input is good: outputs, the summary line, info, bench, threads,
//! all-or-nothing writes and SIGINT.

use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};

use illum_scene::{ModelOptions, Prepared, Scene};

use crate::support::{GOOD_SCENE, glb, gltf, illum, listing, run, text, write_files};

fn scratch(files: &[(&str, Vec<u8>)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir(dir.path().join("out")).unwrap();
    write_files(dir.path(), files);
    dir
}

fn ok(dir: &Path, args: &[&str]) -> (String, String) {
    let out = run(dir, args);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(
        out.status.code(),
        Some(0),
        "illum {args:?}\nstdout: {stdout}\nstderr: {stderr}"
    );
    (stdout, stderr)
}

fn bits(image: &illum_image::Image) -> Vec<[u32; 4]> {
    image.pixels().iter().map(|p| p.map(f32::to_bits)).collect()
}

#[test]
fn render_writes_every_output_and_one_summary_line() {
    let dir = scratch(&[("scene.toml", GOOD_SCENE.as_bytes().to_vec())]);
    let root = dir.path();
    let (stdout, stderr) = ok(
        root,
        &[
            "render",
            "scene.toml",
            "-o",
            "out/a.png",
            "-o",
            "out/a.exr",
            "-o",
            "out/a.jpg",
        ],
    );
    // stderr is not a terminal here: no progress, nothing at all.
    assert_eq!(stderr, "");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    // 16 segments: 16 x 8 faces, 2 x 16 caps of one triangle and 16 x 6 quads of two: 224 triangles.
    assert!(lines[0].contains("64x48"), "{stdout}");
    assert!(lines[0].contains("224 triangles"), "{stdout}");
    assert!(lines[0].ends_with(" ms"), "{stdout}");
    let expected: std::collections::BTreeSet<String> =
        ["out", "out/a.exr", "out/a.jpg", "out/a.png", "scene.toml"]
            .iter()
            .map(|s| (*s).to_owned())
            .collect();
    assert_eq!(listing(root), expected);
    let png = illum_image::read_ldr(&root.join("out/a.png")).unwrap();
    assert_eq!((png.width(), png.height()), (64, 48));
    // The EXR holds exactly what the library renders.
    let exr = illum_image::read_exr(&root.join("out/a.exr")).unwrap();
    let scene = Scene::load(&root.join("scene.toml"), &ModelOptions::default()).unwrap();
    let library = Prepared::new(&scene)
        .unwrap()
        .render(&mut illum_raster::Renderer::new())
        .unwrap();
    assert_eq!(bits(&exr), bits(&library));
}

#[test]
fn flags_override_the_scene() {
    let dir = scratch(&[("scene.toml", GOOD_SCENE.as_bytes().to_vec())]);
    let root = dir.path();
    let (stdout, _) = ok(
        root,
        &[
            "render",
            "scene.toml",
            "-o",
            "out/b.exr",
            "--width",
            "20",
            "--height",
            "10",
            "--samples",
            "2",
            "--shading",
            "flat",
            "--specular",
            "blinn",
            "--interpolation",
            "screen",
            "--half",
        ],
    );
    assert!(stdout.contains("20x10"), "{stdout}");
    let exr = illum_image::read_exr(&root.join("out/b.exr")).unwrap();
    assert_eq!((exr.width(), exr.height()), (20, 10));
    // --half: every value is an f16 (converting to f16 and back changes nothing).
    assert!(
        exr.pixels()
            .iter()
            .flatten()
            .all(|&v| half::f16::from_f32(v).to_f32().to_bits() == v.to_bits())
    );
    // Flat shading and 2x2 samples: alpha takes quarter steps at the outline.
    assert!(
        exr.pixels()
            .iter()
            .any(|p| p[3] == 0.25 || p[3] == 0.5 || p[3] == 0.75)
    );
}

#[test]
fn thread_counts_give_identical_images() {
    let dir = scratch(&[("scene.toml", GOOD_SCENE.as_bytes().to_vec())]);
    let root = dir.path();
    ok(
        root,
        &[
            "render",
            "scene.toml",
            "-o",
            "out/one.exr",
            "--threads",
            "1",
        ],
    );
    ok(
        root,
        &[
            "render",
            "scene.toml",
            "-o",
            "out/two.exr",
            "--threads",
            "2",
        ],
    );
    let one = illum_image::read_exr(&root.join("out/one.exr")).unwrap();
    let two = illum_image::read_exr(&root.join("out/two.exr")).unwrap();
    assert_eq!(bits(&one), bits(&two));
    // Without --half the EXR keeps full f32 values (some are not representable in f16).
    assert!(
        one.pixels()
            .iter()
            .flatten()
            .any(|&v| half::f16::from_f32(v).to_f32().to_bits() != v.to_bits())
    );
}

#[test]
fn exposure_and_tone_map_change_the_png_only() {
    let dir = scratch(&[("scene.toml", GOOD_SCENE.as_bytes().to_vec())]);
    let root = dir.path();
    ok(root, &["render", "scene.toml", "-o", "out/plain.png"]);
    ok(
        root,
        &[
            "render",
            "scene.toml",
            "-o",
            "out/dark.png",
            "--exposure",
            "-2",
            "--tone-map",
            "reinhard",
        ],
    );
    let plain = illum_image::read_ldr(&root.join("out/plain.png")).unwrap();
    let dark = illum_image::read_ldr(&root.join("out/dark.png")).unwrap();
    let centre = |i: &illum_image::Image| i.get(32, 24)[0];
    assert!(
        centre(&dark) < centre(&plain),
        "{} vs {}",
        centre(&dark),
        centre(&plain)
    );
}

#[test]
fn models_render_with_an_automatic_camera_and_their_own() {
    let dir = scratch(&[
        ("quad.glb", glb()),
        ("quad.gltf", gltf().into_bytes()),
        (
            "quads.obj",
            b"v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n".to_vec(),
        ),
    ]);
    let root = dir.path();
    for (model, extra) in [
        ("quad.glb", &[][..]),
        ("quad.gltf", &["--camera", "front"][..]),
        ("quad.gltf", &["--camera", "0"][..]),
        ("quads.obj", &["--up", "z"][..]),
        ("quads.obj", &[][..]),
    ] {
        let mut args = vec![
            "render",
            model,
            "-o",
            "out/m.exr",
            "--width",
            "40",
            "--height",
            "30",
        ];
        args.extend_from_slice(extra);
        let (stdout, _) = ok(root, &args);
        assert!(
            stdout.contains("2 triangles"),
            "{model} {extra:?}: {stdout}"
        );
        let image = illum_image::read_exr(&root.join("out/m.exr")).unwrap();
        if extra != ["--up", "z"] {
            // Framed: the quad faces the camera and covers the centre.
            assert_eq!(image.get(20, 15)[3], 1.0, "{model} {extra:?}");
        }
    }
}

#[test]
fn zero_area_faces_render_what_they_can() {
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 1\n";
    let dir = scratch(&[("deg.obj", obj.as_bytes().to_vec())]);
    let (stdout, _) = ok(
        dir.path(),
        &[
            "render",
            "deg.obj",
            "-o",
            "out/d.exr",
            "--width",
            "32",
            "--height",
            "32",
        ],
    );
    assert!(stdout.contains("32x32"), "{stdout}");
    let image = illum_image::read_exr(&dir.path().join("out/d.exr")).unwrap();
    assert!(
        image
            .pixels()
            .iter()
            .all(|p| p.iter().all(|v| v.is_finite()))
    );
    assert!(image.pixels().iter().any(|p| p[3] > 0.0));
}

#[test]
fn info_lists_what_the_scene_holds() {
    let toml = "[[light]]\nkind = \"point\"\nposition = [0.0, 3.0, 0.0]\n[[light]]\nkind = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n[[object]]\nmesh = \"cube\"\n";
    let dir = scratch(&[("scene.toml", toml.as_bytes().to_vec())]);
    let (stdout, stderr) = ok(dir.path(), &["info", "scene.toml"]);
    assert_eq!(stderr, "");
    let lower = stdout.to_lowercase();
    for word in [
        "triangles",
        "polygons",
        "bounds",
        "materials",
        "lights",
        "camera",
    ] {
        assert!(lower.contains(word), "no {word} in:\n{stdout}");
    }
    // A cube: 24 vertices (unshared corners), 6 quads, 12 triangles, bounds [-1, 1]^3, 2 lights.
    for expected in [
        "vertices: 24",
        "polygons: 6",
        "triangles: 12",
        "[-1, -1, -1] .. [1, 1, 1]",
        "lights: 2",
    ] {
        assert!(stdout.contains(expected), "no {expected:?} in:\n{stdout}");
    }
}

#[test]
fn info_lists_a_gltf_files_extensions() {
    let json = gltf().replace(
        r#""asset": {"version": "2.0"},"#,
        r#""asset": {"version": "2.0"}, "extensionsUsed": ["KHR_materials_sheen", "KHR_texture_transform"],"#,
    );
    let dir = scratch(&[("quad.gltf", json.into_bytes())]);
    let (stdout, _) = ok(dir.path(), &["info", "quad.gltf"]);
    for expected in [
        "extensions used: KHR_materials_sheen, KHR_texture_transform\n",
        "extensions required: none\n",
        "extensions ignored: KHR_materials_sheen\n",
        "triangles: 2",
    ] {
        assert!(stdout.contains(expected), "no {expected:?} in:\n{stdout}");
    }
}

#[test]
fn bench_prints_exactly_one_line() {
    let dir = scratch(&[("scene.toml", GOOD_SCENE.as_bytes().to_vec())]);
    let (stdout, stderr) = ok(
        dir.path(),
        &["bench", "scene.toml", "--frames", "5", "--threads", "1"],
    );
    assert_eq!(stderr, "");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    let fields: Vec<(&str, &str)> = lines[0]
        .split(' ')
        .map(|kv| kv.split_once('=').expect("key=value"))
        .collect();
    let keys: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
    assert_eq!(
        keys,
        [
            "frames",
            "median_ms",
            "min_ms",
            "max_ms",
            "triangles",
            "pixels"
        ]
    );
    let value = |k: &str| {
        fields
            .iter()
            .find(|(key, _)| *key == k)
            .unwrap()
            .1
            .parse::<f64>()
            .unwrap()
    };
    assert_eq!(value("frames"), 5.0);
    assert_eq!(value("triangles"), 224.0);
    assert_eq!(value("pixels"), 64.0 * 48.0);
    assert!(value("min_ms") <= value("median_ms") && value("median_ms") <= value("max_ms"));
    assert!(value("min_ms") > 0.0);
    // Nothing written.
    assert_eq!(listing(dir.path()).len(), 2);
}

#[test]
fn bench_stages_add_one_line_of_stage_medians() {
    let dir = scratch(&[("scene.toml", GOOD_SCENE.as_bytes().to_vec())]);
    let (stdout, _) = ok(
        dir.path(),
        &[
            "bench",
            "scene.toml",
            "--frames",
            "3",
            "--threads",
            "1",
            "--stages",
        ],
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    let (head, rest) = lines[1].split_once(' ').expect("a label and fields");
    assert_eq!(head, "stages");
    let fields: Vec<(&str, f64)> = rest
        .split(' ')
        .map(|kv| {
            let (k, v) = kv.split_once('=').expect("key=value");
            (k, v.parse().expect("a number"))
        })
        .collect();
    let keys: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
    assert_eq!(
        keys,
        [
            "geometry_ms",
            "binning_ms",
            "lighting_ms",
            "tiles_ms",
            "raster_busy_ms",
            "shading_busy_ms"
        ]
    );
    let median: f64 = lines[0]
        .split(' ')
        .find_map(|kv| kv.strip_prefix("median_ms="))
        .unwrap()
        .parse()
        .unwrap();
    // The four wall-clock stages run one after the other inside the timed frame.
    let wall: f64 = fields[..4].iter().map(|(_, v)| v).sum();
    assert!(fields.iter().all(|(_, v)| *v >= 0.0), "{stdout}");
    assert!(fields[3].1 > 0.0, "the tiles take time: {stdout}");
    assert!(
        wall <= median * 1.5 + 0.1,
        "{wall} ms of stages in a {median} ms frame"
    );
}

#[test]
fn a_failed_write_keeps_the_previous_files() {
    // The second output's name is too long for the file system (256 bytes): every earlier
    // output is staged, the renames stop at the failing one, and the old a.png survives intact.
    let long = format!("out/{}.png", "x".repeat(252));
    let dir = scratch(&[
        ("scene.toml", GOOD_SCENE.as_bytes().to_vec()),
        ("out/a.png", b"previous".to_vec()),
    ]);
    let root = dir.path();
    let out = run(
        root,
        &["render", "scene.toml", "-o", &long, "-o", "out/a.png"],
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with("illum: ") && stderr.lines().count() == 1,
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"));
    assert_eq!(fs::read(root.join("out/a.png")).unwrap(), b"previous");
    let names: Vec<String> = listing(root).into_iter().collect();
    assert_eq!(names, ["out", "out/a.png", "scene.toml"]);
}

#[test]
fn sigint_during_a_render_exits_130_and_leaves_nothing() {
    // Big enough to take well over the 300 ms we wait before interrupting.
    let toml = "[image]\nwidth = 2048\nheight = 2048\nsamples = 2\n[[object]]\nmesh = \"sphere\"\nsegments = 1500\n";
    let dir = scratch(&[("scene.toml", toml.as_bytes().to_vec())]);
    let root = dir.path();
    let mut child = illum()
        .args([
            "render",
            "scene.toml",
            "-o",
            "out/big.png",
            "-o",
            "out/big.exr",
        ])
        .current_dir(root)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    std::thread::sleep(Duration::from_millis(300));
    let finished_early = child.try_wait().unwrap().is_some();
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .is_ok_and(|s| s.success());
    let out = child.wait_with_output().unwrap();
    assert!(
        !finished_early,
        "the render finished in under 300 ms; make it bigger"
    );
    assert!(killed, "kill -INT failed");
    assert_eq!(
        out.status.code(),
        Some(130),
        "stderr: {}",
        text(&out.stderr)
    );
    assert!(start.elapsed() < Duration::from_secs(20));
    let names: Vec<String> = listing(root).into_iter().collect();
    assert_eq!(names, ["out", "scene.toml"]);
}

/// A folder where writes fail: a full 64 KiB tmpfs when mounting works (root), else a folder
/// with mode 555 (which stops anyone but root). Unmounted on drop.
#[cfg(unix)]
struct FailingFolder {
    path: std::path::PathBuf,
    mounted: bool,
}

#[cfg(unix)]
impl FailingFolder {
    fn new(parent: &Path) -> Option<Self> {
        use std::os::unix::fs::PermissionsExt;
        let path = parent.join("full");
        fs::create_dir(&path).unwrap();
        let mounted = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(&path)
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        let folder = Self { path, mounted };
        fs::write(folder.path.join("a.exr"), b"previous").unwrap();
        if mounted {
            // Fill the disk: write 1 KiB blocks until the file system refuses.
            use std::io::Write;
            let mut filler = fs::File::create(folder.path.join("filler")).unwrap();
            while filler
                .write_all(&[0u8; 1024])
                .and_then(|()| filler.sync_all())
                .is_ok()
            {}
        } else {
            fs::set_permissions(&folder.path, fs::Permissions::from_mode(0o555)).unwrap();
            // Root ignores the mode: then there is no way to make the write fail here.
            if fs::write(folder.path.join("probe"), b"x").is_ok() {
                return None;
            }
        }
        Some(folder)
    }
}

#[cfg(unix)]
impl Drop for FailingFolder {
    fn drop(&mut self) {
        if self.mounted {
            let _ = std::process::Command::new("umount")
                .arg(&self.path)
                .status();
        } else {
            use std::os::unix::fs::PermissionsExt;
            let _ = fs::set_permissions(&self.path, fs::Permissions::from_mode(0o755));
        }
    }
}

#[cfg(unix)]
#[test]
fn a_full_or_read_only_folder_keeps_the_previous_file() {
    let dir = scratch(&[("scene.toml", GOOD_SCENE.as_bytes().to_vec())]);
    let root = dir.path();
    let Some(folder) = FailingFolder::new(root) else {
        panic!("neither a tmpfs mount nor a read-only folder can make a write fail here");
    };
    let before: Vec<_> = fs::read_dir(&folder.path)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    // 256 x 256 f32 RGBA does not fit in what is left (nothing).
    let out = run(
        root,
        &[
            "render",
            "scene.toml",
            "-o",
            "full/a.exr",
            "--width",
            "256",
            "--height",
            "256",
        ],
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with("illum: ") && stderr.lines().count() == 1 && stderr.contains("a.exr"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(fs::read(folder.path.join("a.exr")).unwrap(), b"previous");
    let after: Vec<_> = fs::read_dir(&folder.path)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(before, after, "a staging file was left behind");
    drop(folder);
}
