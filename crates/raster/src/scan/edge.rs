//! Edges as exact integer steppers: the first sample column of an edge on each row.

use crate::clip::{SUB, SUB_MASK, SUB_SHIFT};

/// Restart the incremental stepping from the plane equation every this many samples
/// (aligned to absolute columns), so the values are the same whatever the tile size.
pub(crate) const BLOCK: i32 = 8;

/// `ceil(n / d)` for `d > 0`; on magnitudes, so small operands take the 32-bit divider.
#[inline]
pub(crate) fn ceil_div(n: i64, d: i64) -> i64 {
    if n >= 0 {
        (n as u64).div_ceil(d as u64) as i64
    } else {
        -(((-n) as u64 / d as u64) as i64)
    }
}

/// An edge's span-end column per row, `ceil((x(Y) - SUB/2) / SUB)`, in exact integers:
/// with `top.x = SUB base + r`, it is `base + ceil(((r - SUB/2) dy + (Y - top.y) dx) / (SUB dy))`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Edge {
    pub(crate) base: i64,
    pub(crate) n0: i64,
    pub(crate) dx: i64,
    pub(crate) d: i64,
}

impl Edge {
    #[inline]
    pub(crate) fn new(tx: i32, ty: i32, bx: i32, by: i32) -> Self {
        let dy = i64::from(by) - i64::from(ty);
        let dx = i64::from(bx) - i64::from(tx);
        let base = i64::from(tx >> SUB_SHIFT);
        let r = i64::from(tx & SUB_MASK);
        // n at Y = SUB/2 (row 0); n(j) = n0 + SUB j dx.
        Self {
            base,
            n0: (r - SUB / 2) * dy + (SUB / 2 - i64::from(ty)) * dx,
            dx,
            d: SUB * dy,
        }
    }

    #[inline]
    pub(crate) fn col(&self, j: i32) -> i32 {
        (self.base + ceil_div(self.n0 + SUB * i64::from(j) * self.dx, self.d)) as i32
    }

    /// The columns from row `j` on, one row at a time without a division (`dy > 0`).
    #[inline]
    pub(crate) fn rows_from(&self, j: i32) -> EdgeRows {
        let n = self.n0 + SUB * i64::from(j) * self.dx;
        let c = ceil_div(n, self.d);
        let step = SUB * self.dx;
        EdgeRows {
            col: self.base + c,
            rem: c * self.d - n,
            q: step.div_euclid(self.d),
            r: step.rem_euclid(self.d),
            d: self.d,
        }
    }
}

/// [`Edge::col`] row after row: with `col = base + ceil(n / d)` and `rem = ceil(n / d) d - n`
/// (in `[0, d)`), the next row's `n + SUB dx = (c + q) d + (r - rem)` for `SUB dx = q d + r`,
/// `0 <= r < d`, so its column is `c + q`, one more where `r > rem`, exactly.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EdgeRows {
    pub(crate) col: i64,
    pub(crate) rem: i64,
    pub(crate) q: i64,
    pub(crate) r: i64,
    pub(crate) d: i64,
}

impl EdgeRows {
    /// This row's column; then steps to the next row.
    #[inline]
    pub(crate) fn next_col(&mut self) -> i32 {
        let col = self.col as i32;
        let carry = i64::from(self.r > self.rem);
        self.col += self.q + carry;
        self.rem += carry * self.d - self.r;
        col
    }
}
