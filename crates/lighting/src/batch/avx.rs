//! Eight lanes in one AVX register, chosen at run time when the CPU has AVX.
//!
//! The only `unsafe` of the crate. Safety rests on one rule of this private module: an
//! [`F8`] exists only inside [`shade_avx`], a `#[target_feature(enable = "avx")]`
//! function that [`shade`] calls only after `is_x86_feature_detected!("avx")`; every
//! method is `#[inline(always)]`, so each intrinsic is compiled into that AVX function.

use std::arch::x86_64::{
    __m256, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ, _mm256_add_ps,
    _mm256_and_ps, _mm256_andnot_ps, _mm256_blendv_ps, _mm256_castps256_ps128, _mm256_cmp_ps,
    _mm256_div_ps, _mm256_extractf128_ps, _mm256_max_ps, _mm256_movemask_ps, _mm256_mul_ps,
    _mm256_or_ps, _mm256_set_m128, _mm256_set1_ps, _mm256_sqrt_ps, _mm256_sub_ps, _mm256_xor_ps,
};

use glam::{Vec3, Vec4};

use super::{Coefficients, Lanes, Wide, shade_each, shade_lanes};
use crate::{Lighting, Material, PointBatch};

/// Whether the CPU runs [`shade`] (detected once, then cached by the standard library).
#[inline]
pub(super) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx")
}

/// [`super::shade_lanes`] in AVX registers.
///
/// # Panics
/// If the CPU has no AVX (callers check [`available`] first).
#[inline]
pub(super) fn shade<M: Coefficients<F8>>(
    lighting: &Lighting,
    material: &M,
    points: &PointBatch,
    eye: Vec3,
) -> [Lanes; 3] {
    assert!(available(), "AVX shading on a CPU without AVX");
    // SAFETY: the CPU supports AVX, checked just above.
    unsafe { shade_avx(lighting, material, points, eye) }
}

/// [`super::shade_lanes`] in AVX registers for each batch of `items`, into `out`.
///
/// # Panics
/// If the CPU has no AVX (callers check [`available`] first).
#[inline]
pub(super) fn shade_many<'a, T>(
    lighting: &Lighting,
    eye: Vec3,
    items: &'a [T],
    batch: impl Fn(&'a T) -> (&'a Material, &'a PointBatch),
    out: &mut [[Lanes; 3]],
) {
    assert!(available(), "AVX shading on a CPU without AVX");
    // SAFETY: the CPU supports AVX, checked just above.
    unsafe { shade_many_avx(lighting, eye, items, batch, out) }
}

#[target_feature(enable = "avx")]
fn shade_many_avx<'a, T>(
    lighting: &Lighting,
    eye: Vec3,
    items: &'a [T],
    batch: impl Fn(&'a T) -> (&'a Material, &'a PointBatch),
    out: &mut [[Lanes; 3]],
) {
    shade_each::<F8, T>(lighting, eye, items, batch, out);
}

#[target_feature(enable = "avx")]
fn shade_avx<M: Coefficients<F8>>(
    lighting: &Lighting,
    material: &M,
    points: &PointBatch,
    eye: Vec3,
) -> [Lanes; 3] {
    shade_lanes::<F8, M>(lighting, material, points, eye)
}

#[derive(Clone, Copy)]
pub(super) struct F8(__m256);

/// A lane mask of [`F8`]: all bits set where true.
#[derive(Clone, Copy)]
pub(super) struct M8(__m256);

// SAFETY (every block below): AVX intrinsics on plain values, executed only inside
// `shade_avx` (see the module's rule), where AVX is available.
impl Wide for F8 {
    type Mask = M8;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Self(unsafe { _mm256_set1_ps(v) })
    }
    #[inline(always)]
    fn load(a: &Lanes) -> Self {
        let (lo, hi) = (Vec4::from_slice(&a[..4]), Vec4::from_slice(&a[4..]));
        Self(unsafe { _mm256_set_m128(hi.into(), lo.into()) })
    }
    #[inline(always)]
    fn store(self, out: &mut Lanes) {
        let (lo, hi): (Vec4, Vec4) = unsafe {
            (
                _mm256_castps256_ps128(self.0).into(),
                _mm256_extractf128_ps::<1>(self.0).into(),
            )
        };
        lo.write_to_slice(&mut out[..4]);
        hi.write_to_slice(&mut out[4..]);
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(unsafe { _mm256_sqrt_ps(self.0) })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self(unsafe { _mm256_max_ps(self.0, o.0) })
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M8 {
        M8(unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M8 {
        M8(unsafe { _mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn ne(self, o: Self) -> M8 {
        M8(unsafe { _mm256_cmp_ps::<_CMP_NEQ_UQ>(self.0, o.0) })
    }
    /// `|x| < inf`, false for NaN.
    #[inline(always)]
    fn finite(self) -> M8 {
        M8(unsafe {
            let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0);
            _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY))
        })
    }
    #[inline(always)]
    fn select(m: M8, a: Self, b: Self) -> Self {
        Self(unsafe { _mm256_blendv_ps(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn or_zero(m: M8, a: Self) -> Self {
        Self(unsafe { _mm256_and_ps(m.0, a.0) })
    }
    #[inline(always)]
    fn all() -> M8 {
        M8(unsafe {
            let z = _mm256_set1_ps(0.0);
            _mm256_cmp_ps::<_CMP_EQ_OQ>(z, z)
        })
    }
    #[inline(always)]
    fn bits(m: M8) -> u32 {
        (unsafe { _mm256_movemask_ps(m.0) }) as u32
    }
}

macro_rules! binary {
    ($ty:ident, $trait:ident, $f:ident, $intr:ident) => {
        impl std::ops::$trait for $ty {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Self(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binary!(F8, Add, add, _mm256_add_ps);
binary!(F8, Sub, sub, _mm256_sub_ps);
binary!(F8, Mul, mul, _mm256_mul_ps);
binary!(F8, Div, div, _mm256_div_ps);
binary!(M8, BitAnd, bitand, _mm256_and_ps);
binary!(M8, BitOr, bitor, _mm256_or_ps);

impl std::ops::Neg for F8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}
