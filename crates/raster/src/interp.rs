//! Interpolation over a triangle in edge form (`v0 + b1 (v1 - v0) + b2 (v2 - v0)`), at one
//! sample or at a group of four in SIMD lanes.

use crate::map3;
use glam::{Mat4, Vec3, Vec3A, Vec4};

/// A triangle's corner values as `[v0, v1 - v0, v2 - v0]`, the form [`lerp3`] interpolates.
#[inline]
pub(crate) fn edges<V: Copy + std::ops::Sub<Output = V>>(v: [V; 3]) -> [V; 3] {
    [v[0], v[1] - v[0], v[2] - v[0]]
}

/// [`edges`] of three points as vectors with `w` = 0 (the same operations on `x`, `y`, `z`,
/// so the same bits as in `Vec3A`).
#[inline]
pub(crate) fn edges4(v: [Vec3; 3]) -> [Vec4; 3] {
    edges(map3(v, |v| v.extend(0.0)))
}

/// Linear interpolation over a triangle in the barycentrics `(b1, b2)`:
/// `v = v0 + b1 (v1 - v0) + b2 (v2 - v0)`, which is `b0 v0 + b1 v1 + b2 v2` with
/// `b0 = 1 - b1 - b2` (two multiplies per component instead of three), `e` from [`edges`].
#[inline]
pub(crate) fn lerp3(e: &[Vec3A; 3], b1: f32, b2: f32) -> Vec3A {
    e[0] + e[1] * b1 + e[2] * b2
}

/// Samples per group: four neighbours in a row, gathered and stored with one SIMD operation
/// per quantity when they show the same triangle.
pub(crate) const GROUP: usize = 4;

/// Four vectors in channel lanes: row `c` of the result holds component `c` of `v[0..4]`.
#[inline]
pub(crate) fn transpose4(v: [Vec4; GROUP]) -> Mat4 {
    Mat4::from_cols(v[0], v[1], v[2], v[3]).transpose()
}

/// The barycentrics `(b1, b2)` of four samples from their `(z, b1/w, b2/w, 1/w)`, as
/// [`ShadeCache::weights`] computes them lane by lane.
#[inline]
pub(crate) fn weights4(a: &[Vec4; GROUP]) -> (Vec4, Vec4) {
    let t = transpose4(*a);
    let inv_q = Vec4::ONE / t.w_axis;
    (t.y_axis * inv_q, t.z_axis * inv_q)
}

/// A triangle's [`edges`] with each component splat into four lanes: `[edge][component]`.
pub(crate) type Splat = [[Vec4; 3]; 3];

/// [`edges`] values splat for [`lerp3x4`].
#[inline]
pub(crate) fn splat(e: &[Vec3A; 3]) -> Splat {
    map3(*e, |v| map3([v.x, v.y, v.z], Vec4::splat))
}

/// [`lerp3`] at four samples, per component: `v = v0 + b1 (v1 - v0) + b2 (v2 - v0)`, from
/// the [`splat`] edges (the same operations lane by lane, so the same bits).
#[inline]
pub(crate) fn lerp3x4(e: &Splat, b1: Vec4, b2: Vec4) -> [Vec4; 3] {
    map3([0, 1, 2], |c| e[0][c] + e[1][c] * b1 + e[2][c] * b2)
}
