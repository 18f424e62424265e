//! Eight lanes in two SSE registers (baseline x86-64; NEON pairs on aarch64 through glam).

use glam::{BVec4A, Vec4};

use super::{Lanes, Wide};

#[derive(Clone, Copy)]
pub(super) struct F8(Vec4, Vec4);

/// A lane mask of [`F8`].
#[derive(Clone, Copy)]
pub(super) struct M8(BVec4A, BVec4A);

impl Wide for F8 {
    type Mask = M8;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Self(Vec4::splat(v), Vec4::splat(v))
    }
    #[inline(always)]
    fn load(a: &Lanes) -> Self {
        Self(Vec4::from_slice(&a[..4]), Vec4::from_slice(&a[4..]))
    }
    #[inline(always)]
    fn store(self, out: &mut Lanes) {
        self.0.write_to_slice(&mut out[..4]);
        self.1.write_to_slice(&mut out[4..]);
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M8 {
        M8(self.0.cmpgt(o.0), self.1.cmpgt(o.1))
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M8 {
        M8(self.0.cmpge(o.0), self.1.cmpge(o.1))
    }
    #[inline(always)]
    fn ne(self, o: Self) -> M8 {
        M8(self.0.cmpne(o.0), self.1.cmpne(o.1))
    }
    #[inline(always)]
    fn finite(self) -> M8 {
        M8(self.0.is_finite_mask(), self.1.is_finite_mask())
    }
    #[inline(always)]
    fn select(m: M8, a: Self, b: Self) -> Self {
        Self(Vec4::select(m.0, a.0, b.0), Vec4::select(m.1, a.1, b.1))
    }
    #[inline(always)]
    fn or_zero(m: M8, a: Self) -> Self {
        Self::select(m, a, Self::splat(0.0))
    }
    #[inline(always)]
    fn all() -> M8 {
        M8(BVec4A::splat(true), BVec4A::splat(true))
    }
    #[inline(always)]
    fn bits(m: M8) -> u32 {
        m.0.bitmask() | (m.1.bitmask() << 4)
    }
}

macro_rules! binary {
    ($ty:ident, $trait:ident, $f:ident, $op:tt) => {
        impl std::ops::$trait for $ty {
            type Output = Self;
            #[inline(always)]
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
    #[inline(always)]
    fn neg(self) -> Self {
        Self(-self.0, -self.1)
    }
}
