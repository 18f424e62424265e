//! Irradiance from nine spherical-harmonic coefficients (Ramamoorthi and Hanrahan 2001).

use std::f64::consts::PI;

use glam::{DVec3, Vec3};

use super::RadianceMap;

/// The real spherical harmonics of bands 0 to 2 at a unit direction `(x, y, z)`, in the order
/// `Y00, Y1-1, Y10, Y11, Y2-2, Y2-1, Y20, Y21, Y22`:
/// `0.282095; 0.488603 (y, z, x); 1.092548 (xy, yz, xz); 0.315392 (3 z^2 - 1);
/// 0.546274 (x^2 - y^2)` (Ramamoorthi and Hanrahan 2001, eq. 3; the axes are the world's, any
/// fixed assignment spans the same nine functions).
#[inline]
#[must_use]
pub fn sh9(d: Vec3) -> [f32; 9] {
    let Vec3 { x, y, z } = d;
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// [`sh9`] in `f64`, for the projection.
fn sh9_f64(d: DVec3) -> [f64; 9] {
    let DVec3 { x, y, z } = d;
    [
        0.282_094_791_773_878_1,
        0.488_602_511_902_919_9 * y,
        0.488_602_511_902_919_9 * z,
        0.488_602_511_902_919_9 * x,
        1.092_548_430_592_079 * x * y,
        1.092_548_430_592_079 * y * z,
        0.315_391_565_252_520_05 * (3.0 * z * z - 1.0),
        1.092_548_430_592_079 * x * z,
        0.546_274_215_296_039_5 * (x * x - y * y),
    ]
}

/// The irradiance of a radiance map around any normal, from its projection on the nine
/// spherical harmonics of bands 0 to 2.
///
/// Ramamoorthi and Hanrahan (2001), "An Efficient Representation for Irradiance Environment
/// Maps": `E(N) = sum_lm A_l L_lm Y_lm(N)` with `A_0 = pi`, `A_1 = 2 pi / 3`, `A_2 = pi / 4`
/// (their eq. 7 and 8) and `L_lm = int L(w) Y_lm(w) dw`. Bands above 2 carry less than 1 % of
/// the energy of the clamped cosine, so the error is at most a few percent for any map (their
/// figure 3) and below 1 % of the maximum for smooth maps (`tests/environment.rs` measures it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Irradiance {
    /// `A_l L_lm / pi` per channel, so that [`Irradiance::diffuse`] is `E(N) / pi` directly.
    scaled: [Vec3; 9],
}

impl Irradiance {
    /// The nine coefficients of `map` (in the map's frame), integrated over its texels in
    /// `f64`: `L_lm = sum L_ij Y_lm(w_ij) dw_ij` with `dw_ij` proportional to `sin theta_j`,
    /// scaled so that the texels' solid angles add up to `4 pi` exactly (then a uniform map
    /// of radiance `L` gives `E = pi L` to rounding).
    #[must_use]
    pub fn project(map: &RadianceMap) -> Self {
        let (w, h) = (map.width(), map.height());
        let mut sum = [DVec3::ZERO; 9];
        let mut total_weight = 0.0;
        for j in 0..h {
            let theta = PI * (f64::from(j) + 0.5) / f64::from(h);
            let (sin_t, cos_t) = theta.sin_cos();
            let mut row = [DVec3::ZERO; 9];
            for i in 0..w {
                let phi = 2.0 * PI * ((f64::from(i) + 0.5) / f64::from(w) - 0.5);
                let (sin_p, cos_p) = phi.sin_cos();
                let d = DVec3::new(sin_t * sin_p, cos_t, -sin_t * cos_p);
                let l = map.texel(i, j).as_dvec3();
                for (r, y) in row.iter_mut().zip(sh9_f64(d)) {
                    *r += l * y;
                }
            }
            for (s, r) in sum.iter_mut().zip(row) {
                *s += r * sin_t;
            }
            total_weight += sin_t * f64::from(w);
        }
        let dw = 4.0 * PI / total_weight;
        let band = [
            1.0,
            2.0 / 3.0,
            2.0 / 3.0,
            2.0 / 3.0,
            0.25,
            0.25,
            0.25,
            0.25,
            0.25,
        ];
        Self {
            scaled: std::array::from_fn(|k| (sum[k] * (dw * band[k])).as_vec3()),
        }
    }

    /// `E(N) / pi` for a unit normal `n` in the map's frame, clamped at 0 (nine bands can ring
    /// below zero behind a bright source); `Ka E(N) / pi` is the ambient term it replaces, and
    /// a uniform radiance `L` gives `L` back.
    #[inline]
    #[must_use]
    pub fn diffuse(&self, n: Vec3) -> Vec3 {
        let y = sh9(n);
        let mut e = self.scaled[0] * y[0];
        for (c, y) in self.scaled.iter().zip(y).skip(1) {
            e += *c * y;
        }
        e.max(Vec3::ZERO)
    }

    /// The mean radiance over the sphere, `L_00 Y_00`.
    #[inline]
    #[must_use]
    pub fn mean(&self) -> Vec3 {
        (self.scaled[0] * 0.282_095).max(Vec3::ZERO)
    }

    /// The coefficients `L_lm` (`A_l L_lm / pi` divided back by `A_l / pi`).
    #[must_use]
    pub fn coefficients(&self) -> [Vec3; 9] {
        let band = [
            1.0,
            2.0 / 3.0,
            2.0 / 3.0,
            2.0 / 3.0,
            0.25,
            0.25,
            0.25,
            0.25,
            0.25,
        ];
        std::array::from_fn(|k| self.scaled[k] / band[k])
    }
}
