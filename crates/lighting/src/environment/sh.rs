//! Irradiance from nine spherical-harmonic coefficients (Ramamoorthi and Hanrahan 2001).

use std::f64::consts::{PI, TAU};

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
    /// The nine coefficients of `map` (in the map's frame), `L_lm = sum_ij L_ij int Y_lm dw`,
    /// each texel's integral of `Y_lm` over its `(theta, phi)` rectangle taken in closed form
    /// in `f64` (the map read as constant over each texel): the solid angles add up to `4 pi`
    /// and a uniform map has `L_lm = 0` for `l > 0`, so it gives `E = pi L` to rounding.
    #[must_use]
    pub fn project(map: &RadianceMap) -> Self {
        let (w, h) = (map.width(), map.height());
        let columns: Vec<[f64; 6]> = (0..w).map(|i| column_integrals(i, w)).collect();
        let mut sum = [DVec3::ZERO; 9];
        for j in 0..h {
            let t = row_integrals(j, h);
            for (i, p) in columns.iter().enumerate() {
                let l = map.texel(i as u32, j).as_dvec3();
                for (s, y) in sum.iter_mut().zip(texel_integrals(&t, p)) {
                    *s += l * y;
                }
            }
        }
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
            scaled: std::array::from_fn(|k| (sum[k] * band[k]).as_vec3()),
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

/// The constants of [`sh9`] in `f64`: `Y00`, band 1, `xy yz xz`, `3z^2 - 1`, `x^2 - y^2`.
const C: [f64; 5] = [
    0.282_094_791_773_878_1,
    0.488_602_511_902_919_9,
    1.092_548_430_592_079,
    0.315_391_565_252_520_05,
    0.546_274_215_296_039_5,
];

/// The integrals over row `j` of `h` (`theta` from `theta_a` to `theta_b`, `mu = cos theta`) of
/// `g(theta) sin theta d theta` for `g = 1, mu, sin, sin mu, sin^2, mu^2`.
fn row_integrals(j: u32, h: u32) -> [f64; 6] {
    let (ta, tb) = (
        PI * f64::from(j) / f64::from(h),
        PI * f64::from(j + 1) / f64::from(h),
    );
    let (ma, mb) = (ta.cos(), tb.cos());
    let (sa, sb) = (ta.sin(), tb.sin());
    [
        ma - mb,
        (ma * ma - mb * mb) / 2.0,
        (tb - ta) / 2.0 - ((2.0 * tb).sin() - (2.0 * ta).sin()) / 4.0,
        (sb.powi(3) - sa.powi(3)) / 3.0,
        (ma - ma.powi(3) / 3.0) - (mb - mb.powi(3) / 3.0),
        (ma.powi(3) - mb.powi(3)) / 3.0,
    ]
}

/// The integrals over column `i` of `w` (`phi` from `phi_a` to `phi_b`) of
/// `1, sin, cos, cos^2, sin^2, sin cos`.
fn column_integrals(i: u32, w: u32) -> [f64; 6] {
    let (pa, pb) = (
        TAU * (f64::from(i) / f64::from(w) - 0.5),
        TAU * (f64::from(i + 1) / f64::from(w) - 0.5),
    );
    [
        pb - pa,
        pa.cos() - pb.cos(),
        pb.sin() - pa.sin(),
        (pb - pa) / 2.0 + ((2.0 * pb).sin() - (2.0 * pa).sin()) / 4.0,
        (pb - pa) / 2.0 - ((2.0 * pb).sin() - (2.0 * pa).sin()) / 4.0,
        (pb.sin().powi(2) - pa.sin().powi(2)) / 2.0,
    ]
}

/// `int Y_lm dw` over one texel from its row and column integrals, with
/// `x = sin theta sin phi, y = cos theta, z = -sin theta cos phi`.
fn texel_integrals(t: &[f64; 6], p: &[f64; 6]) -> [f64; 9] {
    let [t0, t_mu, t_s, t_smu, t_s2, t_mu2] = *t;
    let [p0, p_sin, p_cos, p_cos2, p_sin2, p_sincos] = *p;
    [
        C[0] * t0 * p0,
        C[1] * t_mu * p0,
        -C[1] * t_s * p_cos,
        C[1] * t_s * p_sin,
        C[2] * t_smu * p_sin,
        -C[2] * t_smu * p_cos,
        C[3] * (3.0 * t_s2 * p_cos2 - t0 * p0),
        -C[2] * t_s2 * p_sincos,
        C[4] * (t_s2 * p_sin2 - t_mu2 * p0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `int Y_lm dw` by the midpoint rule on a fine grid over one texel.
    fn numeric(i: u32, j: u32, w: u32, h: u32) -> [f64; 9] {
        let k = 200;
        let mut out = [0.0; 9];
        for a in 0..k {
            for b in 0..k {
                let u = (f64::from(i) + (f64::from(a) + 0.5) / f64::from(k)) / f64::from(w);
                let v = (f64::from(j) + (f64::from(b) + 0.5) / f64::from(k)) / f64::from(h);
                let (theta, phi) = (PI * v, TAU * (u - 0.5));
                let dw = (TAU / f64::from(w * k)) * (PI / f64::from(h * k)) * theta.sin();
                let d = Vec3::new(
                    (theta.sin() * phi.sin()) as f32,
                    theta.cos() as f32,
                    (-theta.sin() * phi.cos()) as f32,
                );
                for (o, y) in out.iter_mut().zip(sh9(d)) {
                    *o += f64::from(y) * dw;
                }
            }
        }
        out
    }

    #[test]
    fn texel_integrals_match_numeric_integration() {
        for (i, j, w, h) in [(0, 0, 8, 4), (3, 1, 8, 4), (5, 2, 16, 8), (11, 7, 16, 8)] {
            let exact = texel_integrals(&row_integrals(j, h), &column_integrals(i, w));
            for (e, n) in exact.iter().zip(numeric(i, j, w, h)) {
                assert!(
                    (e - n).abs() < 1e-6,
                    "texel ({i}, {j}) of {w}x{h}: {e} vs {n}"
                );
            }
        }
    }
}
