//! Shared pieces of illum's end-to-end tests and of `cargo xtask golden`: the example scenes, the
//! golden images and the comparison (with its stated tolerance) between a render and its golden.
//!
//! The tests themselves live in `tests/tests/*.rs` (through the library) and
//! `crates/cli/tests/cli/*.rs` (through the `illum` binary); see `tests/README.md`.

use std::fmt;
use std::path::{Path, PathBuf};

use illum_image::Image;
use illum_raster::Renderer;
use illum_scene::{ModelOptions, Overrides, Prepared, Scene, SceneError};

/// Goldens are rendered at `1 / GOLDEN_DIVISOR` of each scene's own width and height.
pub const GOLDEN_DIVISOR: u32 = 4;
/// Largest per-channel linear difference a pixel may show and still count as equal
/// (f16 storage alone rounds values below 2 by at most 2^-11 relative, about 1e-3 absolute).
pub const GOLDEN_MAX_ABS: f32 = 2e-3;
/// Fraction of pixels that must be within [`GOLDEN_MAX_ABS`] on every channel (RGB and coverage).
pub const GOLDEN_MIN_FRACTION: f64 = 0.999;

/// The workspace's root folder.
#[must_use]
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits inside the workspace")
        .to_path_buf()
}

/// Every `scenes/*.toml`, sorted by name.
#[must_use]
pub fn scene_paths() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(workspace_root().join("scenes"))
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "toml"))
                .collect()
        })
        .unwrap_or_default();
    paths.sort();
    paths
}

/// A scene's name: its file stem.
#[must_use]
pub fn scene_name(path: &Path) -> String {
    path.file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

/// Where the golden image of scene `name` is stored: `tests/golden/<name>.exr` (f16).
#[must_use]
pub fn golden_path(name: &str) -> PathBuf {
    workspace_root()
        .join("tests")
        .join("golden")
        .join(format!("{name}.exr"))
}

/// Loads, prepares and renders a scene or model file with `overrides`.
pub fn render_file(path: &Path, overrides: &Overrides) -> Result<Image, SceneError> {
    let mut scene = Scene::load(path, &ModelOptions::default())?;
    scene.apply(overrides);
    render(&scene)
}

/// Prepares and renders a scene.
pub fn render(scene: &Scene) -> Result<Image, SceneError> {
    Prepared::new(scene)?.render(&mut Renderer::new())
}

/// Renders a scene file the way its golden image is made: at `1 / GOLDEN_DIVISOR` of its size.
pub fn render_golden(path: &Path) -> Result<Image, SceneError> {
    let mut scene = Scene::load(path, &ModelOptions::default())?;
    let overrides = Overrides {
        width: Some((scene.image.width / GOLDEN_DIVISOR).max(1)),
        height: Some((scene.image.height / GOLDEN_DIVISOR).max(1)),
        ..Overrides::default()
    };
    scene.apply(&overrides);
    render(&scene)
}

/// How a render compares with its golden image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoldenDiff {
    /// Pixels compared.
    pub pixels: usize,
    /// Pixels with some channel (RGB or coverage) off by more than [`GOLDEN_MAX_ABS`].
    pub outside: usize,
    /// Largest difference over all channels and pixels.
    pub max_abs: f32,
    /// Mean absolute RGB difference.
    pub mean_abs: f64,
    /// The worst pixel `(x, y)`.
    pub worst: (u32, u32),
}

impl GoldenDiff {
    /// True when at least [`GOLDEN_MIN_FRACTION`] of the pixels are within [`GOLDEN_MAX_ABS`].
    #[must_use]
    pub fn passes(&self) -> bool {
        (self.pixels - self.outside) as f64 >= GOLDEN_MIN_FRACTION * self.pixels as f64
    }
}

impl fmt::Display for GoldenDiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} of {} pixels differ by more than {GOLDEN_MAX_ABS} (allowed: {:.1}%), max abs {:.3e} at {:?}, mean abs {:.3e}",
            self.outside,
            self.pixels,
            (1.0 - GOLDEN_MIN_FRACTION) * 100.0,
            self.max_abs,
            self.worst,
            self.mean_abs
        )
    }
}

/// Compares a render with its golden image; `None` if their sizes differ.
#[must_use]
pub fn compare(actual: &Image, golden: &Image) -> Option<GoldenDiff> {
    if (actual.width(), actual.height()) != (golden.width(), golden.height()) {
        return None;
    }
    let mut d = GoldenDiff {
        pixels: actual.pixels().len(),
        outside: 0,
        max_abs: 0.0,
        mean_abs: 0.0,
        worst: (0, 0),
    };
    let mut sum = 0.0_f64;
    for (i, (a, g)) in actual.pixels().iter().zip(golden.pixels()).enumerate() {
        let mut worst = 0.0_f32;
        for c in 0..4 {
            let e = (a[c] - g[c]).abs();
            // NaN is never within tolerance.
            let e = if e.is_nan() { f32::INFINITY } else { e };
            worst = worst.max(e);
            if c < 3 {
                sum += f64::from(e.min(1e6));
            }
        }
        if worst > GOLDEN_MAX_ABS {
            d.outside += 1;
        }
        if worst > d.max_abs {
            d.max_abs = worst;
            let w = actual.width() as usize;
            d.worst = ((i % w) as u32, (i / w) as u32);
        }
    }
    d.mean_abs = sum / (3 * d.pixels.max(1)) as f64;
    Some(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compare_counts_pixels_outside_the_tolerance() {
        let a = Image::filled(10, 10, [0.5, 0.5, 0.5, 1.0]);
        let mut b = a.clone();
        assert_eq!(compare(&a, &b).unwrap().outside, 0);
        b.set(3, 4, [0.5, 0.51, 0.5, 1.0]);
        b.set(0, 0, [0.5, 0.5, 0.5 + GOLDEN_MAX_ABS * 0.5, 1.0]);
        let d = compare(&a, &b).unwrap();
        assert_eq!(d.outside, 1);
        assert_eq!(d.worst, (3, 4));
        assert!((d.max_abs - 0.01).abs() < 1e-6);
        // 1 of 100 pixels outside is more than 0.1%.
        assert!(!d.passes());
        b.set(5, 5, [f32::NAN, 0.5, 0.5, 1.0]);
        assert_eq!(compare(&a, &b).unwrap().outside, 2);
        assert!(compare(&a, &Image::new(10, 9)).is_none());
    }

    #[test]
    fn scenes_are_found() {
        let scenes = scene_paths();
        assert!(scenes.len() >= 10, "{scenes:?}");
        assert!(scenes.iter().all(|p| p.extension().unwrap() == "toml"));
    }
}
