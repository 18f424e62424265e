//! Figures 7 to 10 and the README picture: polygon shading and its problems, as TOML scenes.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::Ctx;
use super::canvas::{Canvas, Grid, PANEL, Panel, compose, plot_error};
use super::lecture::image_table;

/// A low-poly sphere (12 columns, 6 stacks) under one shading mode.
fn low_poly(mode: &str, material: &str, ambient: f32, fill: bool) -> String {
    let fill = if fill {
        "\n[[light]]\nkind = \"directional\"\ndirection = [-1.0, 0.2, -0.6]\nintensity = [0.12, 0.16, 0.25]\n"
    } else {
        ""
    };
    format!(
        r#"{image}
[camera]
eye = [0.0, 0.0, 4.4]

[shading]
mode = "{mode}"

[ambient]
intensity = {ambient}

[[light]]
kind = "point"
position = [-5.0, 5.0, 7.0]
intensity = 1.0
{fill}
[[object]]
mesh = "sphere"
segments = 12
rotate = [12.0, 8.0, 0.0]
material = {material}
"#,
        image = image_table()
    )
}

const MODES: [(&str, &str); 3] = [("flat", "flat"), ("gouraud", "Gouraud"), ("phong", "Phong")];

/// Figure 7: flat, Gouraud and Phong shading of the same 12 x 6 sphere.
pub fn shading(ctx: &mut Ctx) -> Result<Canvas, String> {
    let what = [
        "one shade per polygon",
        "vertex intensities interpolated",
        "normals interpolated",
    ];
    let mut row = Vec::new();
    for ((mode, name), what) in MODES.into_iter().zip(what) {
        let toml = low_poly(
            mode,
            "{ ka = 0.4, kd = 0.7, ks = 0.5, n = 30.0 }",
            0.3,
            false,
        );
        let image = ctx.scene("fig07.toml", &toml)?;
        row.push(Panel::lines(image, &[name, what]));
    }
    Ok(compose(&[row]))
}

/// The README picture: the three shading modes on a coloured low-poly sphere.
pub fn readme(ctx: &mut Ctx) -> Result<Canvas, String> {
    let mut row = Vec::new();
    for (mode, name) in MODES {
        let toml = low_poly(
            mode,
            "{ ka = [0.85, 0.4, 0.12], kd = [0.85, 0.4, 0.12], ks = 0.6, n = 40.0 }",
            0.22,
            true,
        );
        let image = ctx.scene("readme.toml", &toml)?;
        row.push(Panel::new(image, name));
    }
    Ok(compose(&[row]))
}

/// Figure 8: simultaneous contrast. The same square, `I = Ka Ia = 0.5`, on a background of 1
/// and of 0.
pub fn contrast(ctx: &mut Ctx) -> Result<Canvas, String> {
    let mut row = Vec::new();
    for background in [1.0, 0.0] {
        let toml = format!(
            r#"[image]
width = {PANEL}
height = {PANEL}
samples = 3
background = {background}

[ambient]
intensity = 1.0

[[object]]
mesh = "plane"
rotate = [90.0, 0.0, 0.0]
scale = 0.6
material = {{ ka = 0.5, kd = 0.0, ks = 0.0, n = 1.0 }}
"#
        );
        let image = ctx.scene("fig08.toml", &toml)?;
        row.push(Panel::new(
            image,
            format!("square 0.5 on background {background}"),
        ));
    }
    Ok(compose(&[row]))
}

/// The row of figure 9's panels whose intensity is plotted.
pub const SCAN_ROW: u32 = 104;
const PLOT_HEIGHT: u32 = 130;

/// Figure 9: Mach bands. Flat, Gouraud and Phong with the intensity along row [`SCAN_ROW`]
/// plotted under each: flat jumps, Gouraud is continuous with kinks in slope, Phong is smooth.
pub fn mach(ctx: &mut Ctx) -> Result<Canvas, String> {
    let grid = Grid {
        extra: PLOT_HEIGHT + 8,
        ..Grid::row(3, 2)
    };
    let mut canvas = grid.canvas();
    let what = [
        "I jumps at every edge",
        "I continuous, slope kinks",
        "I and its slope smooth",
    ];
    for (col, ((mode, name), what)) in MODES.into_iter().zip(what).enumerate() {
        let col = col as u32;
        // Diffuse only, lit from the left: the intensity falls across the scan line.
        let toml = format!(
            r#"{image}
[camera]
eye = [0.0, 0.0, 4.0]

[shading]
mode = "{mode}"

[ambient]
intensity = 0.2

[[light]]
kind = "directional"
direction = [0.7, -0.25, -0.65]
intensity = 1.0

[[object]]
mesh = "sphere"
segments = 12
material = {{ ka = 0.5, kd = 0.8, ks = 0.0, n = 1.0 }}
"#,
            image = image_table()
        );
        let image = ctx.scene("fig09.toml", &toml)?;
        let (x, y) = grid.origin(col, 0);
        canvas.blit(x, y, &image);
        canvas.label((x, y), &[name.to_owned(), what.to_owned()]);
        // Ticks marking the scan line on both sides of the panel.
        {
            let area = canvas.area();
            let marker = RGBColor(220, 40, 30);
            let yy = (y + SCAN_ROW) as i32;
            for (x0, x1) in [
                (x as i32, x as i32 + 14),
                ((x + PANEL) as i32 - 14, (x + PANEL) as i32),
            ] {
                area.draw(&PathElement::new(
                    vec![(x0, yy), (x1, yy)],
                    marker.stroke_width(2),
                ))
                .map_err(plot_error)?;
            }
        }
        // The profile: the linear intensity (red channel, grey material) of covered pixels.
        let profile: Vec<(f32, f32)> = (0..PANEL)
            .map(|i| image.get(i, SCAN_ROW))
            .enumerate()
            .filter(|(_, p)| p[3] >= 1.0)
            .map(|(i, p)| (i as f32 + 0.5, p[0]))
            .collect();
        let (px, py) = grid.below_labels(col, 0);
        plot_profile(&mut canvas, (px, py + 4), &profile)?;
    }
    Ok(canvas)
}

/// A profile plot, [`PANEL`] wide (one x unit per image column), I from 0 to 1.
fn plot_profile(
    canvas: &mut Canvas,
    (x, y): (u32, u32),
    profile: &[(f32, f32)],
) -> Result<(), String> {
    {
        let root = canvas.area();
        let area = root.shrink((x, y), (PANEL, PLOT_HEIGHT));
        area.fill(&WHITE).map_err(plot_error)?;
        let mut chart = ChartBuilder::on(&area)
            .build_cartesian_2d(0f32..PANEL as f32, -0.03f32..1.03f32)
            .map_err(plot_error)?;
        let grey = RGBColor(215, 215, 215);
        for level in [0.0f32, 0.25, 0.5, 0.75, 1.0] {
            chart
                .draw_series(LineSeries::new(
                    [(0.0, level), (PANEL as f32, level)],
                    grey.stroke_width(1),
                ))
                .map_err(plot_error)?;
        }
        chart
            .draw_series(LineSeries::new(
                profile.iter().copied(),
                RGBColor(200, 35, 25).stroke_width(2),
            ))
            .map_err(plot_error)?;
        area.draw(&Rectangle::new(
            [(0, 0), (PANEL as i32 - 1, PLOT_HEIGHT as i32 - 1)],
            RGBColor(150, 150, 150).stroke_width(1),
        ))
        .map_err(plot_error)?;
    }
    // Axis values inside the frame, so the plot's x stays aligned with the image's columns.
    for (level, text) in [(1.0f32, "I = 1"), (0.5, "0.5"), (0.0, "0")] {
        let yy = y as f32 + (1.03 - level) / 1.06 * PLOT_HEIGHT as f32;
        canvas.text(
            text,
            (x as i32 + 4, yy as i32 - 1),
            11.0,
            (
                HPos::Left,
                if level > 0.9 { VPos::Top } else { VPos::Bottom },
            ),
            RGBColor(110, 110, 110),
        );
    }
    Ok(())
}

/// Figure 10: a highlight inside one polygon. The light sits where the mirror direction of the
/// view at the quad's centre points, so the highlight is centred between the four vertices:
/// Gouraud evaluates the model only there and loses it, Phong keeps it.
pub fn highlight(ctx: &mut Ctx) -> Result<Canvas, String> {
    let tilt = 60f32.to_radians();
    let normal = glam::Vec3::new(0.0, tilt.cos(), tilt.sin());
    let eye = glam::Vec3::new(0.0, 0.0, 4.2);
    let light = 3.0 * illum_lighting::reflect(eye.normalize(), normal);
    let cases = [
        ("gouraud", 1, "Gouraud, 1 quad"),
        ("gouraud", 8, "Gouraud, 8 × 8 quads"),
        ("phong", 1, "Phong, 1 quad"),
    ];
    let mut row = Vec::new();
    for (mode, segments, name) in cases {
        let toml = format!(
            r#"{image}
[camera]
eye = [{ex}, {ey}, {ez}]

[shading]
mode = "{mode}"

[ambient]
intensity = 0.3

[[light]]
kind = "point"
position = [{lx}, {ly}, {lz}]
intensity = 1.0

[[object]]
mesh = "grid"
segments = {segments}
rotate = [60.0, 0.0, 0.0]
scale = 1.2
material = {{ ka = 0.35, kd = 0.5, ks = 0.9, n = 60.0 }}
"#,
            image = image_table(),
            ex = eye.x,
            ey = eye.y,
            ez = eye.z,
            lx = light.x,
            ly = light.y,
            lz = light.z,
        );
        let image = ctx.scene("fig10.toml", &toml)?;
        row.push(Panel::lines(image, &[name, "Ks = 0.9, n = 60"]));
    }
    Ok(compose(&[row]))
}
