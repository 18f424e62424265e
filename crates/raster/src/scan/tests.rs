//! Exactness of the span ends, the edge steppers and the edge functions.

use glam::Vec4;
use wide::i32x4;

use super::edge::{Edge, ceil_div};
use super::edge_fns::{EdgeFn, EdgeFns, QUAD, SMALL, coverage_mask};
use crate::tile::{SetupVert, first_at, last_at};

#[test]
fn first_and_last_sample() {
    // Sample 0 centre at 128, sample 1 at 384.
    assert_eq!(first_at(128), 0);
    assert_eq!(first_at(129), 1);
    assert_eq!(first_at(-200), -1);
    assert_eq!(last_at(383), 0);
    assert_eq!(last_at(384), 1);
    assert_eq!(last_at(127), -1);
}

#[test]
fn edge_column_is_exact() {
    // Vertical edge at x = 2.5 samples (640): samples with centre >= 640 start at column 2.
    let e = Edge::new(640, 0, 640, 2560);
    assert_eq!(e.col(0), 2);
    // Edge at x = 2.6 samples: column 3.
    let e = Edge::new(666, 0, 666, 2560);
    assert_eq!(e.col(5), 3);
    // Slanted edge from (0, 0) to (2560, 2560): at row j (Y = 256 j + 128) x = Y, so the
    // first column with 256 k + 128 >= 256 j + 128 is k = j.
    let e = Edge::new(0, 0, 2560, 2560);
    for j in 0..10 {
        assert_eq!(e.col(j), j);
    }
    // Negative coordinates.
    let e = Edge::new(-1000, -1000, -1000, 1000);
    assert_eq!(e.col(0), first_at(-1000));
}

/// Deterministic `i32`s in `-range..=range`: a linear congruential generator's bits from
/// `shift` up.
fn lcg(mut seed: u32, shift: u32) -> impl FnMut(i32) -> i32 {
    move |range| {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (seed >> shift) as i32 % (2 * range + 1) - range
    }
}

/// Stepped row by row, an edge gives the columns of its division at every row, for
/// slopes and sub-sample offsets of both signs.
#[test]
fn edge_rows_are_the_columns() {
    let mut next = lcg(0x9e37_79b9, 4);
    for _ in 0..2000 {
        let (tx, ty) = (next(1 << 20), next(1 << 20));
        let (bx, dy) = (tx + next(1 << 16), 1 + next(1 << 14).abs());
        let e = Edge::new(tx, ty, bx, ty + dy);
        let j0 = first_at(ty);
        let mut rows = e.rows_from(j0);
        for j in j0..first_at(ty + dy) {
            assert_eq!(rows.next_col(), e.col(j), "{tx} {ty} {bx} {dy} row {j}");
        }
    }
}

#[test]
fn coverage_mask_is_the_edge_functions_sample_by_sample() {
    // Edge functions of the magnitudes a triangle of at most 16 x 16 samples has.
    let mut next = lcg(0x2545_f491, 8);
    let mut covered = 0;
    for _ in 0..2000 {
        let edges = [(); 3].map(|()| EdgeFn {
            f0: next(1 << 22),
            fx: next(1 << 20),
            fy: next(1 << 20),
        });
        let lanes =
            |f: fn(&EdgeFn) -> i32| i32x4::new([f(&edges[0]), f(&edges[1]), f(&edges[2]), 0]);
        let simd = EdgeFns {
            f0: lanes(|e| e.f0),
            fx: lanes(|e| e.fx),
            fy: lanes(|e| e.fy),
        };
        let (width, height) = (1 + next(3).abs(), 1 + next(3).abs());
        let (width8, height8) = (1 + next(7).abs(), 1 + next(7).abs());
        for (mask, side, width, height) in [
            (
                coverage_mask::<1>(&simd, width, height),
                QUAD,
                width,
                height,
            ),
            (
                coverage_mask::<2>(&simd, width8, height8),
                2 * QUAD,
                width8,
                height8,
            ),
        ] {
            for r in 0..side {
                for c in 0..side {
                    let f = edges.map(|e| e.f0 + c * e.fx + r * e.fy);
                    let inside = c < width && r < height && f.iter().all(|&f| f >= 0);
                    let bit = mask >> (side * r + c) & 1 == 1;
                    assert_eq!(bit, inside, "{edges:?} {side} {c} {r}");
                    covered += usize::from(inside);
                }
            }
        }
    }
    assert!(
        covered > 1000,
        "{covered} samples in: too few to test the mask"
    );
}

/// The three edges found at once, in SIMD lanes, are the scalar definition's, bit for bit,
/// for triangles of every shape in a box of up to [`SMALL`] units a side (horizontal edges,
/// both orientations, corners anywhere on the sub-sample grid) and any sample in the box.
#[test]
fn edge_functions_in_lanes_are_the_scalar_ones() {
    let mut next = lcg(0x9e37_79b9, 4);
    let corner = |x: i32, y: i32| SetupVert {
        x,
        y,
        a: Vec4::ZERO,
    };
    let (mut horizontal, mut right) = (0, 0);
    for n in 0..20_000 {
        let side = if n % 2 == 0 { SMALL as i32 } else { 700 };
        let (ox, oy) = (next(1 << 20), next(1 << 20));
        let mut v = [(); 3].map(|()| {
            let y = if n % 5 == 0 { 0 } else { next(side / 2) };
            corner(ox + next(side / 2), oy + y)
        });
        v.sort_by_key(|p| p.y);
        let [a, b, c] = v;
        let orient = (i64::from(b.x) - i64::from(a.x)) * i64::from(c.y - a.y)
            - i64::from(b.y - a.y) * (i64::from(c.x) - i64::from(a.x));
        let mid_right = orient > 0;
        let (lo_x, hi_x) = (a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x));
        let x0 = lo_x + next(1 << 26).rem_euclid(hi_x - lo_x + 1);
        let y0 = a.y + next(1 << 26).rem_euclid(c.y - a.y + 1);
        let lanes = EdgeFns::new(a, b, c, mid_right, x0, y0).split();
        let (x, y) = (i64::from(x0), i64::from(y0));
        let scalar = [
            EdgeFn::new(a, c, mid_right, x, y),
            EdgeFn::new(a, b, !mid_right, x, y),
            EdgeFn::new(b, c, !mid_right, x, y),
        ];
        for (l, s) in lanes.iter().zip(&scalar) {
            assert_eq!((l.f0, l.fx, l.fy), (s.f0, s.fx, s.fy), "{v:?} ({x0}, {y0})");
        }
        horizontal += usize::from(a.y == b.y || b.y == c.y);
        right += usize::from(!mid_right);
    }
    assert!(horizontal > 2000 && right > 5000, "{horizontal} {right}");
}

#[test]
fn ceil_div_rounds_up() {
    assert_eq!(ceil_div(7, 2), 4);
    assert_eq!(ceil_div(6, 2), 3);
    assert_eq!(ceil_div(-7, 2), -3);
    assert_eq!(ceil_div(-6, 2), -3);
    assert_eq!(ceil_div(0, 5), 0);
}
