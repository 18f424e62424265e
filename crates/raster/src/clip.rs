//! The snap to the fixed-point sample grid and homogeneous clipping (Sutherland-Hodgman).

use bytemuck::cast;
use glam::{Mat4, Vec3, Vec4};
use wide::{CmpGe, CmpGt, CmpLe, f32x4, i32x4};

/// Fractional bits of the fixed-point sample grid: a coordinate `>> SUB_SHIFT` is its sample
/// column (or row), `& SUB_MASK` its fraction.
pub(crate) const SUB_SHIFT: u32 = 8;
/// Fixed-point units per sample.
pub(crate) const SUB: i64 = 1 << SUB_SHIFT;
/// The fraction bits of a fixed-point coordinate.
pub(crate) const SUB_MASK: i32 = (SUB - 1) as i32;
/// `1 / SUB`.
pub(crate) const INV_SUB: f32 = 1.0 / SUB as f32;
/// `SUB^2`: fixed-point area units per square sample.
pub(crate) const SUB_AREA: f64 = (SUB * SUB) as f64;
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
        // `((X x + Y y) + Z z) + W`, spelled out (glam's `mul_vec4` on SSE2, with `W 1 = W`)
        // so that `screen4` can take the same operations lane by lane on every target.
        vp.x_axis * p.x + vp.y_axis * p.y + vp.z_axis * p.z + vp.w_axis
    }

    /// [`Viewport::screen`] of [`Viewport::transform`] for four points at once, channel by
    /// channel: the same IEEE operations in the same order, so the same bits. The snap is done
    /// in the lanes too (`round`'s truncation and correction), and the four results leave as
    /// one transpose: taking each lane out to branch on it cost more than all the arithmetic.
    #[inline]
    pub fn screen4(&self, vp: &Mat4, p: &[Vec3; 4]) -> [ScreenVert; 4] {
        let lanes = |c: usize| f32x4::new([p[0][c], p[1][c], p[2][c], p[3][c]]);
        let (x, y, z) = (lanes(0), lanes(1), lanes(2));
        let m = vp.transpose();
        // Row r of `vp` is column r of its transpose: clip_r = ((m_r0 x + m_r1 y) + m_r2 z) + m_r3.
        let row = |r: Vec4| {
            f32x4::splat(r.x) * x
                + f32x4::splat(r.y) * y
                + f32x4::splat(r.z) * z
                + f32x4::splat(r.w)
        };
        let (cx, cy, cz, cw) = (row(m.x_axis), row(m.y_axis), row(m.z_axis), row(m.w_axis));
        let one = f32x4::ONE;
        let q = one / cw;
        let fx = (cx * q + one) * f32x4::splat(self.sx);
        let fy = (one - cy * q) * f32x4::splat(self.sy);
        let zw = (cz * q) * f32x4::splat(0.5) + f32x4::splat(0.5);
        let limit = f32x4::splat(LIMIT);
        // As `screen`: inside near and far, `w > 0`, within the limit, finite depth (every
        // comparison is false for NaN).
        let ok = cz.cmp_ge(-cw)
            & cz.cmp_le(cw)
            & cw.cmp_gt(f32x4::ZERO)
            & fx.abs().cmp_le(limit)
            & fy.abs().cmp_le(limit)
            & zw.is_finite();
        let ok: i32x4 = cast(ok);
        let clip = i32x4::splat(ScreenVert::CLIP.x);
        let (ix, iy) = (ok.blend(round4(fx), clip), ok.blend(round4(fy), clip));
        // `CLIP` has zero depth and `1 / w`: its bits are zero.
        let (iz, iq) = (ok & cast::<_, i32x4>(zw), ok & cast::<_, i32x4>(q));
        i32x4::transpose([ix, iy, iz, iq]).map(|v| {
            let [x, y, z, q] = v.to_array();
            ScreenVert {
                x,
                y,
                z: f32::from_bits(z as u32),
                q: f32::from_bits(q as u32),
            }
        })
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

/// [`round`] in four lanes, for `|v| <= LIMIT` (other lanes give unspecified values): the
/// truncation is exact there, so the correction sees the same `i` and `t` as the scalar one.
#[inline]
fn round4(v: f32x4) -> i32x4 {
    let t = v + f32x4::splat(0.5);
    let i = t.fast_trunc_int();
    // The mask is -1 where `i > t`, which is `i - 1`.
    i + cast::<_, i32x4>(i.round_float().cmp_gt(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn screen4_is_screen_lane_by_lane() {
        let view = Viewport::new(640, 360);
        let vp = crate::Camera {
            eye: Vec3::new(0.3, 0.4, 3.0),
            target: Vec3::ZERO,
            ..crate::Camera::default()
        }
        .view_projection(16.0 / 9.0);
        // A pseudo-random cloud around the view, with points behind the eye, past the far
        // plane, at the eye, far outside the guard band and not finite.
        let mut state = 0x2545_F491_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32 * 8.0 - 4.0
        };
        let mut points: Vec<Vec3> = (0..4000)
            .map(|_| Vec3::new(next(), next(), next() * 20.0))
            .collect();
        points.extend([
            Vec3::new(0.3, 0.4, 3.0),
            Vec3::splat(f32::NAN),
            Vec3::new(f32::INFINITY, 0.0, 0.0),
            Vec3::new(1e30, 1e30, 0.0),
            Vec3::new(0.0, 0.0, 1e-30),
            Vec3::new(0.0, 0.0, -49.0),
            Vec3::new(0.0, 0.0, -60.0),
            Vec3::new(0.0, 0.0, 2.9),
        ]);
        let mut clipped = 0;
        for four in points.chunks_exact(4) {
            let four: [Vec3; 4] = four.try_into().unwrap();
            let got = view.screen4(&vp, &four);
            for (g, &p) in got.iter().zip(&four) {
                let want = view.screen(Viewport::transform(&vp, p));
                assert_eq!(
                    (g.x, g.y, g.z.to_bits(), g.q.to_bits()),
                    (want.x, want.y, want.z.to_bits(), want.q.to_bits()),
                    "{p}"
                );
                clipped += usize::from(want.needs_clip());
            }
        }
        assert!(
            clipped > 100 && clipped < 3900,
            "{clipped} of {}",
            points.len()
        );
    }

    #[test]
    fn round_is_floor_of_half_up() {
        assert_eq!(round(1.5), 2);
        assert_eq!(round(1.49), 1);
        assert_eq!(round(-1.5), -1);
        assert_eq!(round(-1.51), -2);
        assert_eq!(round(0.0), 0);
    }

    #[test]
    fn round4_is_round_lane_by_lane() {
        // Halves, values just off them, negatives, and the ends of the range.
        let mut values = vec![LIMIT, -LIMIT, 0.0, -0.0, 0.5, -0.5, 1.5, -1.5, -2.5];
        for k in -3000..3000 {
            let v = k as f32 * 0.25;
            values.extend([v, v.next_up(), v.next_down(), v * 4097.0 + 0.5]);
        }
        for four in values.chunks_exact(4) {
            let got = round4(f32x4::new(four.try_into().unwrap())).to_array();
            let want = [0, 1, 2, 3].map(|i| round(four[i]));
            assert_eq!(got, want, "{four:?}");
        }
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
