//! `cargo xtask`: project automation.
//!
//! ```text
//! cargo xtask render [SCENE...]    render scenes/*.toml (or the named ones) into target/renders/
//! cargo xtask golden [--bless]     check (or remake) the golden images in tests/golden/
//! cargo xtask bench [--frames N] [--rounds R]
//!                                  time scenes/bench/*.toml with `illum bench`, 1 and 2 threads
//!                                  (each the run of lowest median of R, default 1)
//! cargo xtask bench --sweep [--frames N] [--rounds R]
//!                                  cost against triangles and pixels: two tables and
//!                                  docs/images/perf-scaling.png
//! cargo xtask figures [--check]    render (or check) the lecture's figures in docs/images/
//! cargo xtask same-bits REV [--models DIR]
//!                                  render scenes/*.toml and scenes/bench/*.toml (and every
//!                                  .gltf/.glb/.obj under DIR at 320 x 240, Phong and Gouraud)
//!                                  with the release `illum` of git revision REV and of the
//!                                  working tree; fails unless the EXR files are byte-identical
//! ```

mod bench;
mod figures;
mod same_bits;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use illum_image::{ExrPrecision, OutputOptions};
use illum_raster::Renderer;
use illum_scene::{ModelOptions, Prepared, Scene};
use illum_tests::{
    GOLDEN_MAX_ABS, GOLDEN_MIN_FRACTION, compare, golden_path, render_golden, scene_name,
    scene_paths, workspace_root,
};

const USAGE: &str = "usage: cargo xtask render [SCENE...] | cargo xtask golden [--bless] | \
cargo xtask bench [--sweep] [--frames N] [--rounds R] | cargo xtask figures [--check] | \
cargo xtask same-bits REV [--models DIR]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("render") => render(&args[1..]),
        Some("golden") => match &args[1..] {
            [] => golden(false),
            [flag] if flag == "--bless" => golden(true),
            _ => Err(USAGE.to_owned()),
        },
        Some("bench") => bench::main(&args[1..]),
        Some("figures") => match &args[1..] {
            [] => figures::run(false, &workspace_root()),
            [flag] if flag == "--check" => figures::run(true, &workspace_root()),
            _ => Err("usage: cargo xtask figures [--check]".to_owned()),
        },
        Some("same-bits") => same_bits::main(&args[1..]),
        Some("-h" | "--help") | None => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Some(other) => Err(format!("unknown task {other:?}; {USAGE}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}

/// The scenes named on the command line (a path, or a name in `scenes/`), or all of them.
fn select(names: &[String]) -> Result<Vec<PathBuf>, String> {
    if names.is_empty() {
        let all = scene_paths();
        if all.is_empty() {
            return Err("no scenes in scenes/".to_owned());
        }
        return Ok(all);
    }
    names
        .iter()
        .map(|name| {
            let direct = PathBuf::from(name);
            if direct.is_file() {
                return Ok(direct);
            }
            let stem = name.trim_end_matches(".toml");
            let in_scenes = workspace_root().join("scenes").join(format!("{stem}.toml"));
            if in_scenes.is_file() {
                Ok(in_scenes)
            } else {
                Err(format!("{name}: no such scene (looked in scenes/)"))
            }
        })
        .collect()
}

/// `cargo xtask render`: every scene to `target/renders/<name>.png` and `.exr`, with a table.
fn render(names: &[String]) -> Result<(), String> {
    let scenes = select(names)?;
    let out_dir = workspace_root().join("target").join("renders");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let mut renderer = Renderer::new();
    let width = scenes
        .iter()
        .map(|p| scene_name(p).len())
        .max()
        .unwrap_or(5)
        .max(5);
    println!(
        "{:<width$}  {:>9}  {:>9}  {:>8}  files",
        "scene", "size", "triangles", "ms"
    );
    let mut failed = 0;
    for path in &scenes {
        let name = scene_name(path);
        let row = (|| -> Result<String, String> {
            let start = Instant::now();
            let scene = Scene::load(path, &ModelOptions::default()).map_err(|e| e.to_string())?;
            let prepared = Prepared::new(&scene).map_err(|e| e.to_string())?;
            let image = prepared.render(&mut renderer).map_err(|e| e.to_string())?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let png = out_dir.join(format!("{name}.png"));
            let exr = out_dir.join(format!("{name}.exr"));
            for file in [&png, &exr] {
                illum_image::write_image(file, &image, &OutputOptions::default())
                    .map_err(|e| e.to_string())?;
            }
            Ok(format!(
                "{:>9}  {:>9}  {ms:>8.1}  {} {}",
                format!("{}x{}", image.width(), image.height()),
                prepared.triangle_count(),
                relative(&png),
                relative(&exr)
            ))
        })();
        match row {
            Ok(row) => println!("{name:<width$}  {row}"),
            Err(e) => {
                failed += 1;
                println!("{name:<width$}  FAILED: {e}");
            }
        }
    }
    if failed > 0 {
        return Err(format!("{failed} of {} scenes failed", scenes.len()));
    }
    Ok(())
}

/// `cargo xtask golden [--bless]`: compare each scene's quarter-size render with its golden image,
/// or (with `--bless`) write the renders as the new goldens (f16 EXR).
fn golden(bless: bool) -> Result<(), String> {
    let scenes = scene_paths();
    let dir = workspace_root().join("tests").join("golden");
    if bless {
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    println!(
        "tolerance: {GOLDEN_MAX_ABS} linear on {:.1}% of pixels",
        GOLDEN_MIN_FRACTION * 100.0
    );
    let mut mismatches = 0;
    for path in &scenes {
        let name = scene_name(path);
        let file = golden_path(&name);
        let image = render_golden(path).map_err(|e| e.to_string())?;
        let previous = illum_image::read_exr(&file).ok();
        let status = match previous.as_ref().map(|g| compare(&image, g)) {
            None => "new".to_owned(),
            Some(None) => "size changed".to_owned(),
            Some(Some(d)) => {
                if !d.passes() {
                    mismatches += 1;
                }
                d.to_string()
            }
        };
        if bless {
            illum_image::write_exr(&file, &image, ExrPrecision::F16).map_err(|e| e.to_string())?;
        } else if previous.is_none() {
            mismatches += 1;
        }
        println!("{name}: {status}");
    }
    if bless {
        println!("wrote {} golden images to {}", scenes.len(), relative(&dir));
        // Stale goldens of scenes that no longer exist.
        let names: Vec<String> = scenes.iter().map(|p| scene_name(p)).collect();
        if let Ok(entries) = std::fs::read_dir(&dir) {
            for entry in entries.filter_map(Result::ok) {
                if !names.contains(&scene_name(&entry.path())) {
                    let _ = std::fs::remove_file(entry.path());
                    println!("removed stale {}", relative(&entry.path()));
                }
            }
        }
        Ok(())
    } else if mismatches > 0 {
        Err(format!(
            "{mismatches} golden mismatches; `cargo xtask golden --bless` remakes them"
        ))
    } else {
        Ok(())
    }
}

fn relative(path: &Path) -> String {
    path.strip_prefix(workspace_root())
        .unwrap_or(path)
        .display()
        .to_string()
}
