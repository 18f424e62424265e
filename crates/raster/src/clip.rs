//! The snap to the fixed-point sample grid and homogeneous clipping (Sutherland-Hodgman).

use glam::{Mat4, Vec3, Vec4};

/// Fixed-point units per sample (8 fractional bits).
pub(crate) const SUB: i64 = 256;
/// `1 / SUB`.
pub(crate) const INV_SUB: f32 = 1.0 / 256.0;
/// A vertex farther than this from the origin (fixed-point units: 2^19 samples) is clipped
/// first, which keeps every edge product inside `i64`.
const LIMIT: f32 = (1u32 << 27) as f32;
/// Where the guard-band planes sit, in samples (half of [`LIMIT`], so rounding stays inside).
const GUARD_SAMPLES: f32 = 262_144.0;

/// A vertex in window space: fixed-point sample coordinates, window depth and `1 / w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ScreenVert {
    pub x: i32,
    pub y: i32,
    pub z: f32,
    pub q: f32,
}

impl ScreenVert {
    /// Marks a vertex outside the near or far plane, the guard band, or not finite.
    pub const CLIP: Self = Self {
        x: i32::MIN,
        y: i32::MIN,
        z: 0.0,
        q: 0.0,
    };

    #[inline]
    pub fn needs_clip(&self) -> bool {
        self.x == i32::MIN
    }
}

/// Interpolation along a clipped edge.
pub(crate) trait Lerp: Copy {
    /// `a + t (b - a)`.
    fn lerp(a: &Self, b: &Self, t: f32) -> Self;
}

impl Lerp for [f32; 2] {
    #[inline]
    fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }
}

impl Lerp for [Vec4; 3] {
    #[inline]
    fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        [
            a[0] + (b[0] - a[0]) * t,
            a[1] + (b[1] - a[1]) * t,
            a[2] + (b[2] - a[2]) * t,
        ]
    }
}

/// A vertex being clipped: clip-space position and the attributes that travel with it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ClipVert<A> {
    pub c: Vec4,
    pub a: A,
}

/// The window transform of one frame and the clip planes that go with it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Viewport {
    /// `width * S * SUB / 2` and `height * S * SUB / 2`.
    sx: f32,
    sy: f32,
    /// Planes `plane . clip >= 0`: near, far, and the four guard-band planes.
    planes: [Vec4; 6],
}

impl Viewport {
    /// `ws`, `hs`: the image size in samples.
    pub fn new(ws: u32, hs: u32) -> Self {
        let gx = 2.0 * GUARD_SAMPLES / ws as f32 - 1.0;
        let gy = 2.0 * GUARD_SAMPLES / hs as f32 - 1.0;
        Self {
            sx: ws as f32 * SUB as f32 * 0.5,
            sy: hs as f32 * SUB as f32 * 0.5,
            planes: [
                Vec4::new(0.0, 0.0, 1.0, 1.0),  // near: z >= -w
                Vec4::new(0.0, 0.0, -1.0, 1.0), // far: z <= w
                Vec4::new(-1.0, 0.0, 0.0, gx),
                Vec4::new(1.0, 0.0, 0.0, gx),
                Vec4::new(0.0, -1.0, 0.0, gy),
                Vec4::new(0.0, 1.0, 0.0, gy),
            ],
        }
    }

    /// `clip = VP (p, 1)`; one function so that a vertex transformed twice is bit-identical.
    #[inline]
    pub fn transform(vp: &Mat4, p: Vec3) -> Vec4 {
        vp.mul_vec4(p.extend(1.0))
    }

    /// Window coordinates of a clip-space point: `x_w = (x / w + 1) / 2 * width`,
    /// `y_w = (1 - y / w) / 2 * height` (row 0 on top), `z_w = (z / w + 1) / 2`, in fixed point,
    /// snapped to the nearest grid point. `None` if not finite, `w <= 0` or past the limit.
    #[inline]
    pub fn snap(&self, c: Vec4) -> Option<ScreenVert> {
        if c.w.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let q = 1.0 / c.w;
        let fx = (c.x * q + 1.0) * self.sx;
        let fy = (1.0 - c.y * q) * self.sy;
        // Not `mul_add`: without FMA in the target that is a libm call, per vertex.
        let z = (c.z * q) * 0.5 + 0.5;
        // The comparisons are false for NaN, so NaN never gets through.
        if !(fx.abs() <= LIMIT && fy.abs() <= LIMIT && z.is_finite()) {
            return None;
        }
        Some(ScreenVert {
            x: round(fx),
            y: round(fy),
            z,
            q,
        })
    }

    /// The vertex stage's snap: [`ScreenVert::CLIP`] unless inside near/far and the limit.
    #[inline]
    pub fn screen(&self, c: Vec4) -> ScreenVert {
        if c.z >= -c.w && c.z <= c.w {
            self.snap(c).unwrap_or(ScreenVert::CLIP)
        } else {
            ScreenVert::CLIP
        }
    }

    /// Bit mask of the planes that `c` is outside of.
    #[inline]
    pub fn outcode(&self, c: Vec4) -> u32 {
        let mut code = 0;
        for (i, plane) in self.planes.iter().enumerate() {
            if plane.dot(c) < 0.0 {
                code |= 1 << i;
            }
        }
        code
    }

    /// Sutherland-Hodgman: clips the polygon `poly` against the planes in `mask`, in order.
    ///
    /// An edge crossing a plane `d(v) = plane . v` is cut at `t = d_in / (d_in - d_out)`,
    /// `v = v_in + t (v_out - v_in)`, attributes likewise. The cut is always computed from the
    /// inside vertex, so the two triangles sharing an edge get bit-identical vertices there
    /// (which keeps clipped meshes watertight).
    pub fn clip<A: Lerp>(
        &self,
        mask: u32,
        poly: &mut Vec<ClipVert<A>>,
        tmp: &mut Vec<ClipVert<A>>,
    ) {
        for (i, plane) in self.planes.iter().enumerate() {
            if mask & (1 << i) == 0 {
                continue;
            }
            tmp.clear();
            let n = poly.len();
            for k in 0..n {
                let cur = poly[k];
                let next = poly[(k + 1) % n];
                let dc = plane.dot(cur.c);
                let dn = plane.dot(next.c);
                if dc >= 0.0 {
                    tmp.push(cur);
                }
                if (dc >= 0.0) != (dn >= 0.0) {
                    let (vin, vout, din, dout) = if dc >= 0.0 {
                        (cur, next, dc, dn)
                    } else {
                        (next, cur, dn, dc)
                    };
                    let t = din / (din - dout);
                    tmp.push(ClipVert {
                        c: vin.c + (vout.c - vin.c) * t,
                        a: A::lerp(&vin.a, &vout.a, t),
                    });
                }
            }
            std::mem::swap(poly, tmp);
            if poly.len() < 3 {
                poly.clear();
                return;
            }
        }
    }
}

/// `floor(v + 0.5)` without a libm call (the baseline x86-64 target has no `roundss`).
#[inline]
fn round(v: f32) -> i32 {
    let t = v + 0.5;
    let i = t as i32;
    if (i as f32) > t { i - 1 } else { i }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_is_floor_of_half_up() {
        assert_eq!(round(1.5), 2);
        assert_eq!(round(1.49), 1);
        assert_eq!(round(-1.5), -1);
        assert_eq!(round(-1.51), -2);
        assert_eq!(round(0.0), 0);
    }

    #[test]
    fn near_clip_cuts_at_the_plane() {
        let vp = Viewport::new(100, 100);
        // One vertex in front (z = -0.5 w), one behind the near plane (z = -2 w).
        let mut poly = vec![
            ClipVert {
                c: Vec4::new(0.0, 0.0, -0.5, 1.0),
                a: [0.0, 0.0],
            },
            ClipVert {
                c: Vec4::new(1.0, 0.0, -4.0, 2.0),
                a: [1.0, 0.0],
            },
            ClipVert {
                c: Vec4::new(0.0, 1.0, -0.5, 1.0),
                a: [0.0, 1.0],
            },
        ];
        let mut tmp = Vec::new();
        vp.clip(1, &mut poly, &mut tmp);
        assert_eq!(poly.len(), 4);
        for v in &poly {
            assert!(v.c.z + v.c.w >= -1e-6, "{v:?}");
        }
        // Cut of (0,0,-0.5,1)-(1,0,-4,2): d = 0.5 and -2, t = 0.2.
        let cut = poly[1];
        assert!((cut.a[0] - 0.2).abs() < 1e-6);
        assert!((cut.c.w - 1.2).abs() < 1e-6);
    }
}
