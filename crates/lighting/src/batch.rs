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

use glam::Vec3;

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

/// Eight lanes in two SSE registers: the batch's arithmetic, each operation the IEEE one of
/// the scalar model, lane by lane. Two independent halves give the CPU two chains of `sqrt`
/// and `/` to overlap, and constants are splatted once per batch rather than once per half.
/// (AVX would hold the eight lanes in one register, but its intrinsics can only be called
/// from `unsafe` code or from `#[target_feature]` functions, which the crate does not use;
/// plain arrays are not vectorized as well as glam's SSE types.)
mod lanes {
    use glam::{BVec4A, Vec4};

    use super::Lanes;

    #[derive(Clone, Copy)]
    pub(super) struct F8(Vec4, Vec4);

    /// A lane mask of [`F8`].
    #[derive(Clone, Copy)]
    pub(super) struct M8(BVec4A, BVec4A);

    impl F8 {
        #[inline]
        pub fn zero() -> Self {
            Self(Vec4::ZERO, Vec4::ZERO)
        }
        #[inline]
        pub fn one() -> Self {
            Self(Vec4::ONE, Vec4::ONE)
        }
        #[inline]
        pub fn splat(v: f32) -> Self {
            Self(Vec4::splat(v), Vec4::splat(v))
        }
        #[inline]
        pub fn load(a: &Lanes) -> Self {
            Self(Vec4::from_slice(&a[..4]), Vec4::from_slice(&a[4..]))
        }
        #[inline]
        pub fn store(self, out: &mut Lanes) {
            self.0.write_to_slice(&mut out[..4]);
            self.1.write_to_slice(&mut out[4..]);
        }
        #[inline]
        pub fn sqrt(self) -> Self {
            Self(self.0.sqrt(), self.1.sqrt())
        }
        #[inline]
        pub fn max(self, o: Self) -> Self {
            Self(self.0.max(o.0), self.1.max(o.1))
        }
        #[inline]
        pub fn powf(self, e: f32) -> Self {
            Self(self.0.powf(e), self.1.powf(e))
        }
        #[inline]
        pub fn gt(self, o: Self) -> M8 {
            M8(self.0.cmpgt(o.0), self.1.cmpgt(o.1))
        }
        #[inline]
        pub fn ge(self, o: Self) -> M8 {
            M8(self.0.cmpge(o.0), self.1.cmpge(o.1))
        }
        #[inline]
        pub fn ne(self, o: Self) -> M8 {
            M8(self.0.cmpne(o.0), self.1.cmpne(o.1))
        }
        #[inline]
        pub fn finite(self) -> M8 {
            M8(self.0.is_finite_mask(), self.1.is_finite_mask())
        }
        /// `if m { a } else { b }` per lane.
        #[inline]
        pub fn select(m: M8, a: Self, b: Self) -> Self {
            Self(Vec4::select(m.0, a.0, b.0), Vec4::select(m.1, a.1, b.1))
        }
    }

    impl M8 {
        #[inline]
        pub fn all() -> Self {
            Self(BVec4A::splat(true), BVec4A::splat(true))
        }
    }

    macro_rules! binary {
        ($ty:ident, $trait:ident, $f:ident, $op:tt) => {
            impl std::ops::$trait for $ty {
                type Output = Self;
                #[inline]
                fn $f(self, o: Self) -> Self {
                    Self(self.0 $op o.0, self.1 $op o.1)
                }
            }
        };
    }
    binary!(F8, Add, add, +);
    binary!(F8, Sub, sub, -);
    binary!(F8, Mul, mul, *);
    binary!(F8, Div, div, /);
    binary!(M8, BitAnd, bitand, &);
    binary!(M8, BitOr, bitor, |);

    impl std::ops::Neg for F8 {
        type Output = Self;
        #[inline]
        fn neg(self) -> Self {
            Self(-self.0, -self.1)
        }
    }
}

use lanes::{F8, M8};

/// `x.x y.x + ...`: the dot product in the scalar model's order, `(x x' + y y') + z z'`.
#[inline]
fn dot(a: [F8; 3], b: [F8; 3]) -> F8 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `normalize_or_zero` of eight vectors: `v / |v|`, or zero where `1 / |v|` is not a finite
/// positive number (as glam's, so that lanes match the scalar model).
#[inline]
fn normalize_or_zero(v: [F8; 3]) -> [F8; 3] {
    let rcp = F8::one() / dot(v, v).sqrt();
    let ok = rcp.finite() & rcp.gt(F8::zero());
    v.map(|c| F8::select(ok, c * rcp, F8::zero()))
}

/// `x^e` per lane for `x >= 0`: repeated squaring for integer `e` in `0..=1024`
/// (relative error about `e * 2^-24`), libm's `powf` otherwise.
#[inline]
fn pow8(x: F8, e: f32) -> F8 {
    let Some(mut k) = squaring_exponent(e) else {
        return x.powf(e);
    };
    let mut result = F8::one();
    let mut base = x;
    while k != 0 {
        if k & 1 != 0 {
            result = result * base;
        }
        k >>= 1;
        if k != 0 {
            base = base * base;
        }
    }
    result
}

/// `x^e` per lane for `x >= 0`, as [`Lighting::shade_batch`] raises its powers: repeated
/// squaring for integer `e` in `0..=1024` (relative error about `e * 2^-24`), libm's `powf`
/// otherwise.
#[must_use]
pub fn pow_lanes(x: &Lanes, e: f32) -> Lanes {
    let mut out = [0.0; LANES];
    pow8(F8::load(x), e).store(&mut out);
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
        let p = points.p.each_ref().map(F8::load);
        let tint = points.tint.each_ref().map(F8::load);
        let n = normalize_or_zero(points.n.each_ref().map(F8::load));
        // V = normalize_or_zero(eye - p).
        let v = normalize_or_zero([0, 1, 2].map(|c| F8::splat(eye[c]) - p[c]));
        // I = Ka Ia, with Ka and Kd tinted as `Material { ka: ka * t, kd: kd * t }`.
        let mut acc =
            [0, 1, 2].map(|c| (F8::splat(material.ka[c]) * tint[c]) * F8::splat(self.ambient[c]));
        let kd = [0, 1, 2].map(|c| F8::splat(material.kd[c]) * tint[c]);
        let blinn = self.specular == SpecularModel::Blinn;
        for light in &self.lights {
            // L, the light's factor att * spot (radiance = Il * factor), and where it arrives.
            let (l, mut live, factor) = match *light {
                Light::Directional { direction, .. } => (
                    [0, 1, 2].map(|c| F8::splat(-direction[c])),
                    M8::all(),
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
                    let to = [0, 1, 2].map(|c| F8::splat(position[c]) - p[c]);
                    let d = dot(to, to).sqrt();
                    let mut live = d.gt(F8::zero()) & d.finite();
                    let l = to.map(|c| c / d);
                    // att = 1 / (d^p + K); d^0 = 1 for every d, as in libm's powf.
                    let dp = if attenuation.p == 0.0 {
                        F8::one()
                    } else {
                        pow8(d, attenuation.p)
                    };
                    let mut factor = F8::one() / (dp + F8::splat(attenuation.k));
                    if let Light::Spot {
                        direction,
                        cos_cutoff,
                        exponent,
                        ..
                    } = *light
                    {
                        // Warn: spot = max(cos a, 0)^e with cos a = D.(-L), none outside the cone.
                        let cos_a = dot([0, 1, 2].map(|c| F8::splat(direction[c])), l.map(|c| -c));
                        live = live & cos_a.ge(F8::splat(cos_cutoff));
                        factor = factor * pow8(cos_a.max(F8::zero()), exponent);
                    }
                    (l, live, Some(factor))
                }
            };
            // N.L, and spec from R.V or N.H clamped at 0 (0 where H is undefined).
            let ndl = dot(n, l);
            live = live & ndl.gt(F8::zero());
            let spec = if blinn {
                let h = normalize_or_zero([0, 1, 2].map(|c| l[c] + v[c]));
                let defined = h[0].ne(F8::zero()) | h[1].ne(F8::zero()) | h[2].ne(F8::zero());
                let nh = dot(n, h).max(F8::zero());
                F8::select(defined, pow8(nh, material.n), F8::zero())
            } else {
                let s = F8::splat(2.0) * ndl;
                let r = [0, 1, 2].map(|c| s * n[c] - l[c]);
                pow8(dot(r, v).max(F8::zero()), material.n)
            };
            // I += (Il att spot) Kd (N.L) + (Il att spot) Ks spec, where the light arrives.
            let intensity = light.intensity();
            for c in 0..3 {
                let radiance = match factor {
                    Some(f) => F8::splat(intensity[c]) * f,
                    None => F8::splat(intensity[c]),
                };
                let diffuse = radiance * kd[c] * ndl;
                let specular = radiance * F8::splat(material.ks[c]) * spec;
                acc[c] = F8::select(live, acc[c] + (diffuse + specular), acc[c]);
            }
        }
        let mut out = [[0.0; LANES]; 3];
        for (o, a) in out.iter_mut().zip(acc) {
            a.store(o);
        }
        out
    }
}
