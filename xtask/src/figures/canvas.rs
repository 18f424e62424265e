//! The figure canvas: 8-bit sRGB pixels, panels copied from linear renders, labels and plots
//! drawn with plotters (DejaVu Sans through ab_glyph), PNG out and in.

use std::sync::OnceLock;

use ab_glyph::{Font as _, FontRef, PxScale, ScaleFont as _, point};

use illum_image::{Display, Image};
use image::ImageEncoder as _;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// Side of a square panel, in pixels.
pub const PANEL: u32 = 240;
/// Space around the whole figure.
pub const MARGIN: u32 = 14;
/// Space between panels.
pub const GAP: u32 = 12;
/// Height of one label line under a panel.
pub const LINE: u32 = 19;
/// Label text size in pixels.
pub const TEXT_SIZE: f32 = 15.0;
/// The figure's neutral background.
pub const PAPER: RGBColor = RGBColor(242, 242, 240);
/// Label colour.
pub const INK: RGBColor = RGBColor(30, 30, 32);

static FONT_BYTES: &[u8] = include_bytes!("../../../docs/fonts/DejaVuSans.ttf");

/// The committed DejaVu Sans, parsed once.
fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| {
        FontRef::try_from_slice(FONT_BYTES).expect("docs/fonts/DejaVuSans.ttf is a valid font")
    })
}

/// The glyphs of `text` in DejaVu Sans of `size` pixels, each with its kerned x offset from
/// the start, and the advance of the whole line.
fn layout(text: &str, size: f32) -> (Vec<(ab_glyph::GlyphId, f32)>, f32) {
    let font = font().as_scaled(PxScale::from(size));
    let mut caret = 0.0f32;
    let mut glyphs = Vec::with_capacity(text.len());
    let mut previous = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = previous {
            caret += font.kern(p, id);
        }
        glyphs.push((id, caret));
        caret += font.h_advance(id);
        previous = Some(id);
    }
    (glyphs, caret)
}

/// The width in pixels of `text` drawn by [`Canvas::text`] at `size`.
pub fn text_width(text: &str, size: f32) -> f32 {
    layout(text, size).1
}

/// A plotters error as a message.
pub fn plot_error(e: impl std::fmt::Debug) -> String {
    format!("drawing: {e:?}")
}

/// An RGB8 image, row 0 on top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Canvas {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes, sRGB.
    pub rgb: Vec<u8>,
}

impl Canvas {
    /// A canvas filled with [`PAPER`].
    pub fn new(width: u32, height: u32) -> Self {
        let mut rgb = Vec::with_capacity(width as usize * height as usize * 3);
        for _ in 0..width * height {
            rgb.extend_from_slice(&[PAPER.0, PAPER.1, PAPER.2]);
        }
        Self { width, height, rgb }
    }

    /// Copies a linear render to `(x, y)` through the default display transform (exposure 0,
    /// clamp, sRGB), the same one `illum render -o out.png` uses.
    pub fn blit(&mut self, x: u32, y: u32, image: &Image) {
        let rgba = illum_image::to_rgba8(image, &Display::default());
        let w = image.width().min(self.width.saturating_sub(x)) as usize;
        for row in 0..image.height().min(self.height.saturating_sub(y)) as usize {
            let src = &rgba[row * image.width() as usize * 4..];
            let dst = ((y as usize + row) * self.width as usize + x as usize) * 3;
            for i in 0..w {
                self.rgb[dst + i * 3..dst + i * 3 + 3].copy_from_slice(&src[i * 4..i * 4 + 3]);
            }
        }
    }

    /// The whole canvas as a plotters drawing area.
    pub fn area(&mut self) -> DrawingArea<BitMapBackend<'_>, Shift> {
        BitMapBackend::with_buffer(&mut self.rgb, (self.width, self.height)).into_drawing_area()
    }

    /// Draws `text` in DejaVu Sans of `size` pixels with its anchor (`h`, `v`) at `(x, y)`:
    /// kerned, each glyph at its own sub-pixel position, coverage blended over the canvas.
    pub fn text(
        &mut self,
        text: &str,
        (x, y): (i32, i32),
        size: f32,
        (h, v): (HPos, VPos),
        color: RGBColor,
    ) {
        let font = font().as_scaled(PxScale::from(size));
        let (glyphs, caret) = layout(text, size);
        let left = x as f32
            - match h {
                HPos::Left => 0.0,
                HPos::Center => caret / 2.0,
                HPos::Right => caret,
            };
        // ascent > 0 above the baseline, descent < 0 below it.
        let baseline = y as f32
            + match v {
                VPos::Top => font.ascent(),
                VPos::Center => f32::midpoint(font.ascent(), font.descent()),
                VPos::Bottom => font.descent(),
            };
        let ink = [color.0, color.1, color.2];
        for (id, dx) in glyphs {
            let glyph = id.with_scale_and_position(font.scale(), point(left + dx, baseline));
            let Some(outline) = font.outline_glyph(glyph) else {
                continue;
            };
            let bounds = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                let px = bounds.min.x as i64 + i64::from(gx);
                let py = bounds.min.y as i64 + i64::from(gy);
                if px < 0 || py < 0 || px >= i64::from(self.width) || py >= i64::from(self.height) {
                    return;
                }
                let i = (py as usize * self.width as usize + px as usize) * 3;
                let a = coverage.clamp(0.0, 1.0);
                for (dst, &ink) in self.rgb[i..i + 3].iter_mut().zip(&ink) {
                    let under = f32::from(*dst);
                    *dst = (under + (f32::from(ink) - under) * a).round() as u8;
                }
            });
        }
    }

    /// Centred label lines under a panel whose top-left corner is `(x, y)`.
    pub fn label(&mut self, (x, y): (u32, u32), lines: &[String]) {
        for (i, line) in lines.iter().enumerate() {
            let cy = y + PANEL + 5 + i as u32 * LINE;
            self.text(
                line,
                ((x + PANEL / 2) as i32, cy as i32),
                TEXT_SIZE,
                (HPos::Center, VPos::Top),
                INK,
            );
        }
    }

    /// The canvas as a PNG (maximum deflate: the files are committed).
    pub fn encode_png(&self) -> Result<Vec<u8>, String> {
        let mut bytes = Vec::new();
        PngEncoder::new_with_quality(&mut bytes, CompressionType::Best, FilterType::Adaptive)
            .write_image(
                &self.rgb,
                self.width,
                self.height,
                image::ExtendedColorType::Rgb8,
            )
            .map_err(|e| format!("PNG encoding: {e}"))?;
        Ok(bytes)
    }

    /// Decodes a PNG written by [`Canvas::encode_png`] (or any PNG, converted to RGB8).
    pub fn decode_png(bytes: &[u8]) -> Result<Self, String> {
        let decoded = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
            .map_err(|e| e.to_string())?
            .to_rgb8();
        Ok(Self {
            width: decoded.width(),
            height: decoded.height(),
            rgb: decoded.into_raw(),
        })
    }
}

/// Where two canvases differ most.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Worst {
    /// The largest difference of one 8-bit channel.
    pub difference: u8,
    /// Its pixel (the first such pixel in row order).
    pub x: u32,
    /// See `x`.
    pub y: u32,
    /// The pixel in the first canvas.
    pub ours: [u8; 3],
    /// The pixel in the second canvas.
    pub theirs: [u8; 3],
}

/// The worst channel difference between two canvases of the same size, or `None` if the sizes
/// differ.
pub fn worst_pixel(a: &Canvas, b: &Canvas) -> Option<Worst> {
    if (a.width, a.height) != (b.width, b.height) {
        return None;
    }
    let mut worst = Worst::default();
    for (i, (p, q)) in a.rgb.chunks_exact(3).zip(b.rgb.chunks_exact(3)).enumerate() {
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        if d > worst.difference {
            let i = i as u32;
            worst = Worst {
                difference: d,
                x: i % a.width,
                y: i / a.width,
                ours: [p[0], p[1], p[2]],
                theirs: [q[0], q[1], q[2]],
            };
        }
    }
    Some(worst)
}

/// A figure's panel grid: `cols x rows` panels with `label_lines` lines of text (and `extra`
/// pixels, e.g. for a plot) under each.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// Panels per row.
    pub cols: u32,
    /// Rows of panels.
    pub rows: u32,
    /// Label lines under each panel.
    pub label_lines: u32,
    /// Extra height under each panel's labels.
    pub extra: u32,
}

impl Grid {
    /// A single row of `cols` panels with `label_lines` lines under each.
    pub fn row(cols: u32, label_lines: u32) -> Self {
        Self {
            cols,
            rows: 1,
            label_lines,
            extra: 0,
        }
    }

    fn cell_height(&self) -> u32 {
        PANEL + 6 + self.label_lines * LINE + self.extra
    }

    /// An empty canvas of the grid's size.
    pub fn canvas(&self) -> Canvas {
        let width = 2 * MARGIN + self.cols * PANEL + (self.cols - 1) * GAP;
        let height = 2 * MARGIN + self.rows * self.cell_height() + (self.rows - 1) * GAP;
        Canvas::new(width, height)
    }

    /// Top-left corner of panel (`col`, `row`).
    pub fn origin(&self, col: u32, row: u32) -> (u32, u32) {
        (
            MARGIN + col * (PANEL + GAP),
            MARGIN + row * (self.cell_height() + GAP),
        )
    }

    /// Top of the space under panel (`col`, `row`)'s labels.
    pub fn below_labels(&self, col: u32, row: u32) -> (u32, u32) {
        let (x, y) = self.origin(col, row);
        (x, y + PANEL + 6 + self.label_lines * LINE)
    }
}

/// One render and its label lines.
pub struct Panel {
    /// The linear render, [`PANEL`] square.
    pub image: Image,
    /// Lines of text under it (the parameters).
    pub label: Vec<String>,
}

impl Panel {
    /// A panel with one label line.
    pub fn new(image: Image, label: impl Into<String>) -> Self {
        Self {
            image,
            label: vec![label.into()],
        }
    }

    /// A panel with several label lines.
    pub fn lines(image: Image, label: &[&str]) -> Self {
        Self {
            image,
            label: label.iter().map(|s| (*s).to_owned()).collect(),
        }
    }
}

/// Lays out rows of panels with their labels.
pub fn compose(rows: &[Vec<Panel>]) -> Canvas {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let label_lines = rows
        .iter()
        .flatten()
        .map(|p| p.label.len())
        .max()
        .unwrap_or(0) as u32;
    let grid = Grid {
        cols,
        rows: rows.len() as u32,
        label_lines,
        extra: 0,
    };
    let mut canvas = grid.canvas();
    for (r, row) in rows.iter().enumerate() {
        for (c, panel) in row.iter().enumerate() {
            let at = grid.origin(c as u32, r as u32);
            canvas.blit(at.0, at.1, &panel.image);
            canvas.label(at, &panel.label);
        }
    }
    canvas
}
