//! The illumination model for eight points at once, in structure-of-arrays form.
//!
//! [`Lighting::shade_batch`] evaluates
//!
//! `I = Ka Ia + sum_l att_l spot_l Il (Kd max(N.L, 0) + Ks spec)`
//!
//! with `spec = max(R.V, 0)^n` or `max(N.H, 0)^n`, the same operations in the same order as
//! [`Lighting::shade`], lane by lane: IEEE `sqrt`, `/` and `*` round the same in vector
//! registers, and both raise their powers the same way, so every lane is the scalar result to
//! the bit. Lanes are independent
//! and branch-free, so the compiler keeps them in SIMD registers and the long
//! `sqrt` / `div` chains of neighbouring points overlap.
//!
//! # Precision of the powers
//! As in the scalar model: `x^n` with an integer exponent `0 <= n <= 1024` is computed by
//! repeated squaring (relative error about `n * 2^-24`), other exponents by `powf` lane by lane.

use glam::{BVec4A, Vec3, Vec4};

use crate::power::squaring_exponent;
use crate::{Light, Lighting, Material, SpecularModel};

/// Points per batch.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lanes = [f32; LANES];

/// Eight shading points, one per lane: positions, normals and the tints that multiply `Ka`
/// and `Kd` (vertex colours; 1 for none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointBatch {
    /// World-space positions, `[x, y, z]` lanes.
    pub p: [Lanes; 3],
    /// Normals of any length (renormalized by [`Lighting::shade_batch`]), `[x, y, z]` lanes.
    pub n: [Lanes; 3],
    /// Per-channel factors of `Ka` and `Kd`, `[r, g, b]` lanes.
    pub tint: [Lanes; 3],
}

impl Default for PointBatch {
    /// All points at the origin with zero normals, untinted.
    fn default() -> Self {
        Self {
            p: [[0.0; LANES]; 3],
            n: [[0.0; LANES]; 3],
            tint: [[1.0; LANES]; 3],
        }
    }
}

impl PointBatch {
    /// Sets lane `i` to point `p` with normal `n` and tint `tint`.
    #[inline]
    pub fn set(&mut self, i: usize, p: Vec3, n: Vec3, tint: Vec3) {
        for c in 0..3 {
            self.p[c][i] = p[c];
            self.n[c][i] = n[c];
            self.tint[c][i] = tint[c];
        }
    }

    /// The colour of lane `i` in a [`Lighting::shade_batch`] result.
    #[inline]
    #[must_use]
    pub fn lane(colors: &[Lanes; 3], i: usize) -> Vec3 {
        Vec3::new(colors[0][i], colors[1][i], colors[2][i])
    }
}

/// `normalize_or_zero` of four vectors: `v / |v|`, or zero where `1 / |v|` is not a finite
/// positive number (as glam's, so that lanes match the scalar model).
#[inline]
fn normalize_or_zero(x: Vec4, y: Vec4, z: Vec4) -> (Vec4, Vec4, Vec4) {
    let rcp = Vec4::ONE / ((x * x) + (y * y) + (z * z)).sqrt();
    let ok = rcp.is_finite_mask() & rcp.cmpgt(Vec4::ZERO);
    (
        Vec4::select(ok, x * rcp, Vec4::ZERO),
        Vec4::select(ok, y * rcp, Vec4::ZERO),
        Vec4::select(ok, z * rcp, Vec4::ZERO),
    )
}

/// `x^e` per lane for `x >= 0`: repeated squaring for integer `e` in `0..=1024`
/// (relative error about `e * 2^-24`), libm's `powf` otherwise.
#[inline]
fn pow4(x: Vec4, e: f32) -> Vec4 {
    let Some(mut k) = squaring_exponent(e) else {
        return x.powf(e);
    };
    let mut result = Vec4::ONE;
    let mut base = x;
    while k != 0 {
        if k & 1 != 0 {
            result *= base;
        }
        k >>= 1;
        if k != 0 {
            base *= base;
        }
    }
    result
}

/// `x^e` per lane for `x >= 0`, as [`Lighting::shade_batch`] raises its powers: repeated
/// squaring for integer `e` in `0..=1024` (relative error about `e * 2^-24`), libm's `powf`
/// otherwise.
#[must_use]
pub fn pow_lanes(x: &Lanes, e: f32) -> Lanes {
    let lo = pow4(Vec4::from_slice(&x[..4]), e);
    let hi = pow4(Vec4::from_slice(&x[4..]), e);
    let mut out = [0.0; LANES];
    lo.write_to_slice(&mut out[..4]);
    hi.write_to_slice(&mut out[4..]);
    out
}

impl Lighting {
    /// The illumination model at eight points with one material, per lane and channel:
    ///
    /// `I = (Ka t) Ia + sum_l att_l spot_l Il ((Kd t) max(N.L, 0) + Ks spec)`
    ///
    /// where `t` is the lane's tint and `N = normalize_or_zero(n)`, seen from `eye`. Each lane
    /// equals [`Lighting::shade`] with the tinted material and the renormalized normal, except
    /// that integer exponents up to 1024 are raised by repeated squaring (relative error about
    /// `n * 2^-24`; see the module's precision note). Non-finite lanes (from non-finite input)
    /// are returned as they come; the caller decides what to draw.
    #[must_use]
    pub fn shade_batch(&self, material: &Material, points: &PointBatch, eye: Vec3) -> [Lanes; 3] {
        let mut out = [[0.0; LANES]; 3];
        for half in [0, 4] {
            let c = self.shade4(material, points, half, eye);
            for (o, c) in out.iter_mut().zip(c) {
                c.write_to_slice(&mut o[half..half + 4]);
            }
        }
        out
    }

    /// [`Lighting::shade_batch`] on lanes `h..h + 4`, one SSE register per quantity.
    #[inline]
    fn shade4(&self, material: &Material, points: &PointBatch, h: usize, eye: Vec3) -> [Vec4; 3] {
        let lanes = |a: &Lanes| Vec4::from_slice(&a[h..h + 4]);
        let splat = Vec4::splat;
        let [px, py, pz] = points.p.each_ref().map(lanes);
        let [nx, ny, nz] = points.n.each_ref().map(lanes);
        let tint = points.tint.each_ref().map(lanes);
        let (nx, ny, nz) = normalize_or_zero(nx, ny, nz);
        // V = normalize_or_zero(eye - p).
        let (vx, vy, vz) =
            normalize_or_zero(splat(eye.x) - px, splat(eye.y) - py, splat(eye.z) - pz);
        // I = Ka Ia, with Ka and Kd tinted as `Material { ka: ka * t, kd: kd * t }`.
        let mut acc = [0, 1, 2].map(|c| (splat(material.ka[c]) * tint[c]) * splat(self.ambient[c]));
        let kd = [0, 1, 2].map(|c| splat(material.kd[c]) * tint[c]);
        let blinn = self.specular == SpecularModel::Blinn;
        for light in &self.lights {
            // L, the light's factor att * spot (radiance = Il * factor), and where it arrives.
            let (lx, ly, lz, mut live, factor) = match *light {
                Light::Directional { direction, .. } => (
                    splat(-direction.x),
                    splat(-direction.y),
                    splat(-direction.z),
                    BVec4A::splat(true),
                    None,
                ),
                Light::Point {
                    position,
                    attenuation,
                    ..
                }
                | Light::Spot {
                    position,
                    attenuation,
                    ..
                } => {
                    let (x, y, z) = (
                        splat(position.x) - px,
                        splat(position.y) - py,
                        splat(position.z) - pz,
                    );
                    let d = ((x * x) + (y * y) + (z * z)).sqrt();
                    let mut live = d.cmpgt(Vec4::ZERO) & d.is_finite_mask();
                    let (lx, ly, lz) = (x / d, y / d, z / d);
                    // att = 1 / (d^p + K); d^0 = 1 for every d, as in libm's powf.
                    let dp = if attenuation.p == 0.0 {
                        Vec4::ONE
                    } else {
                        pow4(d, attenuation.p)
                    };
                    let mut factor = Vec4::ONE / (dp + splat(attenuation.k));
                    if let Light::Spot {
                        direction,
                        cos_cutoff,
                        exponent,
                        ..
                    } = *light
                    {
                        // Warn: spot = max(cos a, 0)^e with cos a = D.(-L), none outside the cone.
                        let cos_a = (splat(direction.x) * -lx)
                            + (splat(direction.y) * -ly)
                            + (splat(direction.z) * -lz);
                        live &= cos_a.cmpge(splat(cos_cutoff));
                        factor *= pow4(cos_a.max(Vec4::ZERO), exponent);
                    }
                    (lx, ly, lz, live, Some(factor))
                }
            };
            // N.L, and spec from R.V or N.H clamped at 0 (0 where H is undefined).
            let ndl = (nx * lx) + (ny * ly) + (nz * lz);
            live &= ndl.cmpgt(Vec4::ZERO);
            let spec = if blinn {
                let (hx, hy, hz) = normalize_or_zero(lx + vx, ly + vy, lz + vz);
                let defined = hx.cmpne(Vec4::ZERO) | hy.cmpne(Vec4::ZERO) | hz.cmpne(Vec4::ZERO);
                let nh = ((nx * hx) + (ny * hy) + (nz * hz)).max(Vec4::ZERO);
                Vec4::select(defined, pow4(nh, material.n), Vec4::ZERO)
            } else {
                let s = splat(2.0) * ndl;
                let (rx, ry, rz) = (s * nx - lx, s * ny - ly, s * nz - lz);
                pow4(
                    ((rx * vx) + (ry * vy) + (rz * vz)).max(Vec4::ZERO),
                    material.n,
                )
            };
            // I += (Il att spot) Kd (N.L) + (Il att spot) Ks spec, where the light arrives.
            let intensity = light.intensity();
            for c in 0..3 {
                let radiance = match factor {
                    Some(f) => splat(intensity[c]) * f,
                    None => splat(intensity[c]),
                };
                let diffuse = radiance * kd[c] * ndl;
                let specular = radiance * splat(material.ks[c]) * spec;
                acc[c] = Vec4::select(live, acc[c] + (diffuse + specular), acc[c]);
            }
        }
        acc
    }
}
