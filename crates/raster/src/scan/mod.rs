//! Scan conversion inside one tile: exact integer span ends, incremental stepping.
//!
//! Coordinates are in fixed point, [`SUB`] units per sample; sample column `k` of row `j` sits
//! at `(SUB k + SUB/2, SUB j + SUB/2)`. An edge from `top` to `bot` (`top.y < bot.y`) is active
//! on the rows with `top.y <= Y < bot.y` and crosses row `j` at
//! `x(Y) = top.x + (Y - top.y) dx / dy`; a sample belongs to the span `[Q, R)` if
//! `x_Q <= X < x_R`. The column where that starts, `ceil((x(Y) - SUB/2) / SUB)`, is computed
//! exactly in integers, so two primitives sharing an edge agree on it to the last bit: every
//! sample is covered once. That is the top-left rule: samples on a left or a top edge are in,
//! on a right or a bottom edge out.

mod edge;
mod edge_fns;
mod polygon;
mod scratch;
#[cfg(test)]
mod tests;
mod triangle;

pub(crate) use polygon::raster_polygon;
pub(crate) use scratch::ScanScratch;
pub(crate) use triangle::{raster_triangle, raster_triangle_lazy, raster_triangle_with};
