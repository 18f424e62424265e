//! Figures 1 to 6: the four illumination models on spheres, as TOML scenes.

use std::fmt::Write as _;

use illum_image::Image;

use super::Ctx;
use super::canvas::{Canvas, Panel, compose};

/// `Ia` of figures 1 to 5 (low enough that the ambient term does not wash out the others).
const IA: f32 = 0.5;

/// `[image]` of one panel: [`PANEL`](super::canvas::PANEL) square, 3 x 3 samples, dark grey.
pub fn image_table() -> String {
    format!(
        "[image]\nwidth = {p}\nheight = {p}\nsamples = 3\nbackground = 0.035\n",
        p = super::canvas::PANEL
    )
}

/// One smooth sphere seen head-on, lit by a point light at the upper left, with the lecture's
/// coefficients.
fn sphere(ka: f32, kd: f32, ks: f32, n: f32, specular: &str) -> String {
    format!(
        r#"{image}
[camera]
eye = [0.0, 0.0, 4.4]
fov_y = 40.0

[shading]
mode = "phong"
specular = "{specular}"

[ambient]
intensity = {IA}

[[light]]
kind = "point"
position = [-5.0, 5.0, 7.0]
intensity = 1.0

[[object]]
mesh = "sphere"
segments = 96
material = {{ ka = {ka}, kd = {kd}, ks = {ks}, n = {n} }}
"#,
        image = image_table()
    )
}

/// Figure 1, model 1: `I = Ka Ia`. Uniform discs.
pub fn ambient(ctx: &mut Ctx) -> Result<Canvas, String> {
    let mut row = Vec::new();
    for ka in [0.7, 0.5, 0.6] {
        let image = ctx.scene("fig01.toml", &sphere(ka, 0.0, 0.0, 1.0, "phong"))?;
        row.push(Panel::new(image, format!("Ka = {ka}")));
    }
    Ok(compose(&[row]))
}

/// Figure 2, model 2: `I = Ka Ia + Il Kd max(N.L, 0)`. Matte.
pub fn diffuse(ctx: &mut Ctx) -> Result<Canvas, String> {
    let mut row = Vec::new();
    for (ka, kd) in [(0.7, 0.2), (0.5, 0.4), (0.6, 0.3)] {
        let image = ctx.scene("fig02.toml", &sphere(ka, kd, 0.0, 1.0, "phong"))?;
        row.push(Panel::new(image, format!("Ka = {ka}, Kd = {kd}")));
    }
    Ok(compose(&[row]))
}

/// Figure 3, model 3: growing `Ks` at fixed `Ka, Kd`.
pub fn specular(ctx: &mut Ctx) -> Result<Canvas, String> {
    let mut row = Vec::new();
    for ks in [0.0, 0.2, 0.4, 0.6] {
        let image = ctx.scene("fig03.toml", &sphere(0.5, 0.4, ks, 20.0, "phong"))?;
        row.push(Panel::lines(
            image,
            &[&format!("Ks = {ks}"), "Ka = 0.5, Kd = 0.4, n = 20"],
        ));
    }
    Ok(compose(&[row]))
}

/// Figure 3, model 3: the lecture's three combinations of `(Ka, Kd, Ks)`.
pub fn combinations(ctx: &mut Ctx) -> Result<Canvas, String> {
    let mut row = Vec::new();
    for (ka, kd, ks) in [(0.6, 0.3, 0.2), (0.5, 0.4, 0.4), (0.7, 0.2, 0.8)] {
        let image = ctx.scene("fig03.toml", &sphere(ka, kd, ks, 20.0, "phong"))?;
        row.push(Panel::lines(
            image,
            &[&format!("Ka = {ka}, Kd = {kd}, Ks = {ks}"), "n = 20"],
        ));
    }
    Ok(compose(&[row]))
}

/// Figure 4: the exponent `n` from paper to metal, Phong `(R.V)^n` above, Blinn `(N.H)^n` below.
pub fn exponent(ctx: &mut Ctx) -> Result<Canvas, String> {
    let mut rows = Vec::new();
    for (model, name) in [("phong", "Phong (R·V)ⁿ"), ("blinn", "Blinn (N·H)ⁿ")] {
        let mut row = Vec::new();
        for n in [1.0, 5.0, 20.0, 50.0, 200.0] {
            let image = ctx.scene("fig04.toml", &sphere(0.3, 0.45, 0.5, n, model))?;
            row.push(Panel::new(image, format!("{name}, n = {n}")));
        }
        rows.push(row);
    }
    Ok(compose(&rows))
}

/// The distances of figure 5's two spheres from the light.
pub const NEAR: f32 = 2.5;
/// See [`NEAR`].
pub const FAR: f32 = 6.0;

/// Figure 5: two spheres on one ray from a point light, at distances [`NEAR`] and [`FAR`], so
/// they have the same orientation to it. `Il` is chosen so that `att(NEAR) Il = 1`: the near
/// sphere looks the same in every panel, and the far one shows the fall-off.
pub fn attenuation(ctx: &mut Ctx) -> Result<Canvas, String> {
    let light = glam::Vec3::new(-3.0, 0.6, 1.5);
    let ray = glam::Vec3::new(1.0, -0.1, -0.55).normalize();
    let near = light + NEAR * ray;
    let far = light + FAR * ray;
    let cases: [(&str, f32, f32); 5] = [
        ("no attenuation", 0.0, 0.0),
        ("1/d², p = 2, K = 0", 2.0, 0.0),
        ("p = 0.5, K = 1", 0.5, 1.0),
        ("p = 1, K = 1", 1.0, 1.0),
        ("p = 1.5, K = 1", 1.5, 1.0),
    ];
    let mut row = Vec::new();
    for (name, p, k) in cases {
        let factor = |d: f32| illum_lighting::Attenuation { p, k }.factor(d);
        let il = 1.0 / factor(NEAR);
        let toml = format!(
            r#"{image}
[camera]
eye = [-2.2, 1.4, 8.0]
target = [0.7, 0.15, -0.5]
fov_y = 40.0

[ambient]
intensity = 0.3

[[light]]
kind = "point"
position = [{lx}, {ly}, {lz}]
intensity = {il}
attenuation = {{ p = {p}, k = {k} }}

[[object]]
mesh = "sphere"
segments = 96
scale = 0.8
translate = [{nx}, {ny}, {nz}]
material = {{ ka = 0.4, kd = 0.7, ks = 0.3, n = 30.0 }}

[[object]]
mesh = "sphere"
segments = 96
scale = 0.8
translate = [{fx}, {fy}, {fz}]
material = {{ ka = 0.4, kd = 0.7, ks = 0.3, n = 30.0 }}
"#,
            image = image_table(),
            lx = light.x,
            ly = light.y,
            lz = light.z,
            nx = near.x,
            ny = near.y,
            nz = near.z,
            fx = far.x,
            fy = far.y,
            fz = far.z,
        );
        let image = ctx.scene("fig05.toml", &toml)?;
        let ratio = factor(FAR) / factor(NEAR);
        row.push(Panel::lines(
            image,
            &[name, &format!("far / near = {ratio:.2}")],
        ));
    }
    Ok(compose(&[row]))
}

/// Figure 6's lights: red from the upper left, green from the right, blue from below.
const LIGHTS: [(&str, [f32; 3], [f32; 3]); 3] = [
    ("red light, upper left", [-5.0, 4.0, 5.0], [0.9, 0.15, 0.1]),
    ("green light, right", [6.0, 0.5, 3.0], [0.1, 0.8, 0.15]),
    ("blue light, below", [-0.5, -6.0, 4.0], [0.1, 0.2, 0.95]),
];

/// Figure 6's scene with the lights whose indices are in `on` (none: an `Il = 0` light, the
/// ambient term alone).
pub fn lights_scene(on: &[usize], size: u32, samples: u32) -> String {
    let mut toml = format!(
        r#"[image]
width = {size}
height = {size}
samples = {samples}
background = 0.035

[camera]
eye = [0.0, 0.0, 4.4]

[ambient]
intensity = 0.15

[[object]]
mesh = "sphere"
segments = 96
material = {{ ka = 0.6, kd = 0.75, ks = 0.35, n = 25.0 }}
"#
    );
    if on.is_empty() {
        toml.push_str("\n[[light]]\nposition = [0.0, 0.0, 5.0]\nintensity = 0.0\n");
    }
    for &i in on {
        let (_, p, c) = LIGHTS[i];
        let _ = write!(
            toml,
            "\n[[light]]\nposition = [{}, {}, {}]\nintensity = [{}, {}, {}]\n",
            p[0], p[1], p[2], c[0], c[1], c[2]
        );
    }
    toml
}

/// The largest difference, over all pixels and channels, between the render with every light and
/// `sum_l (render with light l alone) - (L - 1) (render with no light)`: the sum of the single-light
/// images minus the ambient term (and the background) they repeat.
pub fn superposition_error(all: &Image, singles: &[Image], ambient: &Image) -> Result<f32, String> {
    let repeated = singles.len() as f32 - 1.0;
    let mut worst = 0.0f32;
    for (i, expected) in all.pixels().iter().enumerate() {
        for (c, &expected) in expected[..3].iter().enumerate() {
            let mut sum = -repeated * ambient.pixels()[i][c];
            for single in singles {
                sum += single.pixels()[i][c];
            }
            worst = worst.max((sum - expected).abs());
        }
    }
    if worst.is_finite() {
        Ok(worst)
    } else {
        Err("figure 6: non-finite pixel".to_owned())
    }
}

/// Tolerance of figure 6's superposition check, linear.
pub const SUPERPOSITION_TOLERANCE: f32 = 1e-5;

/// Renders figure 6's singles, their sum and the ambient alone, and checks the superposition.
pub fn lights_images(
    ctx: &mut Ctx,
    size: u32,
    samples: u32,
) -> Result<(Vec<Image>, Image, f32), String> {
    let mut singles = Vec::new();
    for i in 0..LIGHTS.len() {
        singles.push(ctx.scene("fig06.toml", &lights_scene(&[i], size, samples))?);
    }
    let all = ctx.scene("fig06.toml", &lights_scene(&[0, 1, 2], size, samples))?;
    let ambient = ctx.scene("fig06.toml", &lights_scene(&[], size, samples))?;
    let error = superposition_error(&all, &singles, &ambient)?;
    if error > SUPERPOSITION_TOLERANCE {
        return Err(format!(
            "figure 6: the sum image differs from the sum of the single-light images by {error:e} \
             (tolerance {SUPERPOSITION_TOLERANCE:e})"
        ));
    }
    Ok((singles, all, error))
}

/// Figure 6: each light alone and all three, added linearly.
pub fn lights(ctx: &mut Ctx) -> Result<(Canvas, f32), String> {
    let (singles, all, error) = lights_images(ctx, super::canvas::PANEL, 3)?;
    let mut row: Vec<Panel> = singles
        .into_iter()
        .zip(LIGHTS)
        .map(|(image, (name, ..))| Panel::new(image, name))
        .collect();
    row.push(Panel::new(all, "all three: the sum"));
    Ok((compose(&[row]), error))
}
