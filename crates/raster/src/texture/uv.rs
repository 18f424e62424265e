//! Texture coordinates across a triangle: the perspective-correct `uv` at a sample and its
//! screen-space derivatives, from the barycentrics the rasterizer keeps.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// A point to sample: `(uv, d uv / dx, d uv / dy)`.
pub(crate) type UvAt = (Vec2, Vec2, Vec2);

/// Texture coordinates across one source triangle and their screen-space derivatives.
///
/// The rasterizer keeps per sample `(P1, P2, Q) = (b1/w, b2/w, 1/w)`, linear on the screen.
/// With `c_i = (x_i, y_i, w_i)` the clip-space corners, `[X w, Y w, w]^T = M b` for the matrix
/// `M = [c0 c1 c2]`, so `b / w = M^-1 (X, Y, 1)^T`: the rows of `M^-1` are the NDC gradients of
/// `b_i / w` (Olano and Greer 1997), exact even for corners behind the eye. Then
/// `uv = uv0 + b1 (uv1 - uv0) + b2 (uv2 - uv0)` with `b_i = P_i / Q`, and
/// `d b_i = (d P_i - b_i d Q) / Q`. Screen interpolation takes `w = 1` at the projected corners.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct UvSetup {
    uv0: Vec2,
    e1: Vec2,
    e2: Vec2,
    /// Per-sample gradients of `P1`, `P2` and `Q` along x and y.
    g1: Vec2,
    g2: Vec2,
    gq: Vec2,
}

impl UvSetup {
    /// The setup of the triangle `p` (world space) with coordinates `uv`, for a frame of
    /// `ws x hs` samples seen through `vp`.
    pub(crate) fn new(
        vp: &Mat4,
        p: [Vec3; 3],
        uv: [Vec2; 3],
        ws: f32,
        hs: f32,
        perspective: bool,
    ) -> Self {
        let c = p.map(|p| {
            let c = vp.mul_vec4(p.extend(1.0));
            if perspective {
                Vec3::new(c.x, c.y, c.w)
            } else {
                Vec3::new(c.x / c.w, c.y / c.w, 1.0)
            }
        });
        let inv = Mat3::from_cols(c[0], c[1], c[2]).inverse();
        // NDC to samples: X = 2 x / ws - 1, Y = 1 - 2 y / hs.
        let scale = Vec2::new(2.0 / ws, -2.0 / hs);
        let g = |i: usize| inv.row(i).truncate() * scale;
        let (g0, g1, g2) = (g(0), g(1), g(2));
        Self {
            uv0: uv[0],
            e1: uv[1] - uv[0],
            e2: uv[2] - uv[0],
            g1,
            g2,
            gq: g0 + g1 + g2,
        }
    }

    /// `(uv, d uv / dx, d uv / dy)` at a sample holding `a = (z, P1, P2, Q)`, per sample.
    #[inline]
    pub(crate) fn at(&self, a: Vec4) -> (Vec2, Vec2, Vec2) {
        let inv_q = 1.0 / a.w;
        let (b1, b2) = (a.y * inv_q, a.z * inv_q);
        let uv = self.uv0 + self.e1 * b1 + self.e2 * b2;
        let d1 = (self.g1 - self.gq * b1) * inv_q;
        let d2 = (self.g2 - self.gq * b2) * inv_q;
        (
            uv,
            self.e1 * d1.x + self.e2 * d2.x,
            self.e1 * d1.y + self.e2 * d2.y,
        )
    }
}
