//! Figures 11 and 12: the scan-line interpolation itself, with [`illum_raster`] called directly
//! (a scene cannot give vertices their own intensities or read an interpolated attribute back).

use glam::{Vec2, Vec3};
use illum_image::Image;
use illum_lighting::{Lighting, Material};
use illum_raster::{
    Camera, DrawMesh, FrameInput, Interpolation, Primitives, Settings, ShadingMode,
};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::Ctx;
use super::canvas::{Canvas, PANEL, Panel, compose, plot_error};

/// Panel background, linear.
const BACKGROUND: f32 = 0.035;

/// A mesh of vertex "intensities": `Ka = 1, Kd = Ks = 0` under `Ia = 1` and no lights, with the
/// vertex colours multiplying `Ka`, so the model at vertex `v` is exactly its colour `c_v`, and
/// Gouraud shading shows how the rasterizer interpolates `c` across the screen.
struct Attribute {
    positions: Vec<Vec3>,
    colors: Vec<Vec3>,
    primitives: Shape,
}

enum Shape {
    Triangles(Vec<[u32; 3]>),
    Polygon(Vec<u32>),
}

impl Attribute {
    fn render(
        &self,
        ctx: &mut Ctx,
        camera: &Camera,
        size: u32,
        samples: u32,
        interpolation: Interpolation,
    ) -> Result<Image, String> {
        let normals = vec![Vec3::Z; self.positions.len()];
        let offsets;
        let source;
        let (primitives, faces) = match &self.primitives {
            Shape::Triangles(t) => {
                source = (0..t.len() as u32).collect::<Vec<_>>();
                (
                    Primitives::Triangles {
                        triangles: t,
                        source_face: &source,
                    },
                    t.len(),
                )
            }
            Shape::Polygon(indices) => {
                offsets = [0, indices.len() as u32];
                (
                    Primitives::Polygons {
                        indices,
                        offsets: &offsets,
                    },
                    1,
                )
            }
        };
        let face_normals = vec![Vec3::Z; faces];
        let face_centroids = vec![Vec3::ZERO; faces];
        let face_materials = vec![0; faces];
        let materials = [Material::grey(1.0, 0.0, 0.0, 1.0)];
        let mesh = DrawMesh {
            positions: &self.positions,
            normals: &normals,
            colors: Some(&self.colors),
            primitives,
            face_normals: &face_normals,
            face_centroids: &face_centroids,
            face_materials: &face_materials,
            materials: &materials,
            clusters: None,
        };
        let lighting = Lighting {
            ambient: Vec3::ONE,
            ..Lighting::default()
        };
        let settings = Settings {
            width: size,
            height: size,
            samples,
            background: Vec3::splat(BACKGROUND),
            shading: ShadingMode::Gouraud,
            interpolation,
            cull_backfaces: false,
        };
        let frame = ctx
            .renderer()
            .render(&FrameInput::new(camera, &lighting, &[mesh], &settings))
            .map_err(|e| e.to_string())?;
        Image::from_pixels(size, size, frame.pixels().to_vec()).map_err(|e| e.to_string())
    }
}

/// Window coordinates (pixels, row 0 on top) of a world point.
fn to_window(camera: &Camera, size: u32, p: Vec3) -> Vec2 {
    let clip = camera.view_projection(1.0) * p.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    Vec2::new(
        (ndc.x + 1.0) * 0.5 * size as f32,
        (1.0 - ndc.y) * 0.5 * size as f32,
    )
}

/// The lecture's quad ABCD: A top left, B bottom left, C bottom right, D top right
/// (counter-clockwise), with intensities far from those of a plane (`I_A + I_C != I_B + I_D`).
const QUAD: [([f32; 2], f32, &str); 4] = [
    ([-0.45, 0.62], 0.95, "A"),
    ([-0.66, -0.48], 0.12, "B"),
    ([0.62, -0.62], 0.70, "C"),
    ([0.46, 0.48], 0.06, "D"),
];
/// The scan line, a pixel row (the sample row through its centre).
const ROW: u32 = 140;

/// Figure 11: the quad ABCD scan-converted whole with the scan line, Q on AB, R on CD and P on
/// QR marked; the lecture's interpolation computed by hand and read back from the render; and
/// the same quad split into two triangles either way, which shade differently.
pub fn scanline(ctx: &mut Ctx) -> Result<Canvas, String> {
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, 3.0),
        ..Camera::default()
    };
    let positions: Vec<Vec3> = QUAD
        .iter()
        .map(|(p, ..)| Vec3::new(p[0], p[1], 0.0))
        .collect();
    let colors: Vec<Vec3> = QUAD.iter().map(|(_, i, _)| Vec3::splat(*i)).collect();
    let quad = |primitives| Attribute {
        positions: positions.clone(),
        colors: colors.clone(),
        primitives,
    };
    let whole = quad(Shape::Polygon(vec![0, 1, 2, 3]));
    let screen = Interpolation::Screen;
    let image = whole.render(ctx, &camera, PANEL, 3, screen)?;
    let exact = whole.render(ctx, &camera, PANEL, 1, screen)?;
    let ac = quad(Shape::Triangles(vec![[0, 1, 2], [0, 2, 3]]))
        .render(ctx, &camera, PANEL, 3, screen)?;
    let bd = quad(Shape::Triangles(vec![[0, 1, 3], [1, 2, 3]]))
        .render(ctx, &camera, PANEL, 3, screen)?;

    // The lecture's three steps, with the weights that give each vertex its own value.
    let w: Vec<Vec2> = positions
        .iter()
        .map(|&p| to_window(&camera, PANEL, p))
        .collect();
    let i: Vec<f32> = QUAD.iter().map(|q| q.1).collect();
    let y = ROW as f32 + 0.5;
    let (a, b, c, d) = (w[0], w[1], w[2], w[3]);
    let u = (b.y - y) / (b.y - a.y); // weight of A: QB / AB
    let v = (d.y - y) / (d.y - c.y); // weight of C: RD / CD
    let q = u * a + (1.0 - u) * b;
    let r = v * c + (1.0 - v) * d;
    let iq = u * i[0] + (1.0 - u) * i[1];
    let ir = v * i[2] + (1.0 - v) * i[3];
    // P at the centre of the pixel 40 % of the way from Q to R.
    let px = (q.x + 0.4 * (r.x - q.x)).floor() + 0.5;
    let t = (r.x - px) / (r.x - q.x); // weight of Q: PR / QR
    let p = Vec2::new(px, y);
    let ip = t * iq + (1.0 - t) * ir;
    let rendered = exact.get(px as u32, ROW)[0];
    if (rendered - ip).abs() > 2e-3 {
        return Err(format!(
            "the rendered I_P = {rendered} differs from the lecture's {ip} at P = {p}"
        ));
    }

    let mut canvas = compose(&[vec![
        Panel::lines(
            image,
            &[
                &format!("whole: I(Q) = {iq:.3}, I(R) = {ir:.3}"),
                &format!("I(P) = {ip:.3}, rendered {rendered:.3}"),
            ],
        ),
        Panel::lines(ac, &["two triangles, diagonal AC", "ABC + ACD"]),
        Panel::lines(bd, &["two triangles, diagonal BD", "ABD + BCD"]),
    ]]);

    // Marks on every panel's vertices; the scan line and Q, R, P on the first.
    let accent = RGBColor(255, 120, 40);
    let centre = (a + b + c + d) / 4.0;
    for panel in 0..3 {
        let ox = (super::canvas::MARGIN + panel * (PANEL + super::canvas::GAP)) as f32;
        let oy = super::canvas::MARGIN as f32;
        let at = |p: Vec2| ((ox + p.x) as i32, (oy + p.y) as i32);
        if panel == 0 {
            let area = canvas.area();
            area.draw(&PathElement::new(
                vec![at(Vec2::new(2.0, y)), at(Vec2::new(PANEL as f32 - 2.0, y))],
                accent.mix(0.8).stroke_width(1),
            ))
            .map_err(plot_error)?;
            for point in [q, r, p] {
                area.draw(&Circle::new(at(point), 4, accent.filled()))
                    .map_err(plot_error)?;
            }
        }
        {
            let area = canvas.area();
            for &corner in &w {
                area.draw(&Circle::new(at(corner), 3, WHITE.filled()))
                    .map_err(plot_error)?;
            }
        }
        for (k, &corner) in w.iter().enumerate() {
            let out = (corner - centre).normalize() * 16.0;
            let (name, value) = (QUAD[k].2, QUAD[k].1);
            let text = if panel == 0 {
                format!("{name} {value}")
            } else {
                name.to_owned()
            };
            let h = if out.x < 0.0 { HPos::Right } else { HPos::Left };
            canvas.text(&text, at(corner + out), 14.0, (h, VPos::Center), WHITE);
        }
        if panel == 0 {
            canvas.text(
                "Q",
                at(q + Vec2::new(-7.0, -4.0)),
                14.0,
                (HPos::Right, VPos::Bottom),
                accent,
            );
            canvas.text(
                "R",
                at(r + Vec2::new(7.0, -4.0)),
                14.0,
                (HPos::Left, VPos::Bottom),
                accent,
            );
            canvas.text(
                "P",
                at(p + Vec2::new(0.0, -7.0)),
                14.0,
                (HPos::Center, VPos::Bottom),
                accent,
            );
        }
    }
    Ok(canvas)
}

/// Checks per side of figure 12's texture.
const CHECKS: f32 = 8.0;

/// Figure 12: a checkerboard on a tilted plane, drawn from the interpolated texture coordinates
/// `(u, v)`, given to the rasterizer as vertex colours `(u, v, 0)`. Linear interpolation in
/// screen space bends the checks and breaks them along the triangles' shared diagonal;
/// perspective-correct interpolation (`c/w` and `1/w`) keeps them straight.
pub fn perspective(ctx: &mut Ctx) -> Result<Canvas, String> {
    let camera = Camera {
        eye: Vec3::new(0.0, 0.9, 3.2),
        target: Vec3::new(0.0, -0.4, -1.5),
        ..Camera::default()
    };
    let cases = [
        (1, Interpolation::Screen, "screen space, 2 triangles"),
        (8, Interpolation::Screen, "screen space, 8 × 8 quads"),
        (
            1,
            Interpolation::Perspective,
            "perspective-correct, 2 triangles",
        ),
    ];
    let mut row = Vec::new();
    for (n, interpolation, name) in cases {
        let plane = uv_plane(n);
        // Twice the panel's size, one sample per pixel: each pixel's (u, v) is an interpolated
        // value, not an average across an edge; the checks are then box-filtered 2 x 2.
        let big = plane.render(ctx, &camera, 2 * PANEL, 1, interpolation)?;
        row.push(Panel::new(checker(&big), name));
    }
    Ok(compose(&[row]))
}

/// A 2.4 x 9 plane at `y = -0.5`, from `z = 1.5` back to `z = -7.5`, as `n x n` quads split into
/// triangles, with `(u, v, 0)` as vertex colours.
fn uv_plane(n: u32) -> Attribute {
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            positions.push(Vec3::new(-1.2 + 2.4 * u, -0.5, 1.5 - 9.0 * v));
            colors.push(Vec3::new(u, v, 0.0));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let k = j * (n + 1) + i;
            triangles.push([k, k + 1, k + n + 2]);
            triangles.push([k, k + n + 2, k + n + 1]);
        }
    }
    Attribute {
        positions,
        colors,
        primitives: Shape::Triangles(triangles),
    }
}

/// Half-size checkerboard image from an image of `(u, v)` (2 x 2 box filter).
fn checker(uv: &Image) -> Image {
    let size = uv.width() / 2;
    let light = [0.8, 0.72, 0.55];
    let dark = [0.06, 0.09, 0.16];
    let mut out = Image::new(size, size);
    for y in 0..size {
        for x in 0..size {
            let mut sum = [0.0f32; 4];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let p = uv.get(2 * x + dx, 2 * y + dy);
                let c = if p[3] < 0.5 {
                    [BACKGROUND; 3]
                } else {
                    let cu = (p[0] * CHECKS).floor().min(CHECKS - 1.0) as i32;
                    let cv = (p[1] * CHECKS).floor().min(CHECKS - 1.0) as i32;
                    if (cu + cv) % 2 == 0 { light } else { dark }
                };
                for k in 0..3 {
                    sum[k] += c[k] / 4.0;
                }
                sum[3] += p[3] / 4.0;
            }
            out.set(x, y, sum);
        }
    }
    out
}
