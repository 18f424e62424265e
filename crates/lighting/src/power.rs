//! The powers of the model, `x^e`, computed one way everywhere so that the scalar model and the
//! eight-lane batch give the same bits.
//!
//! An integer exponent `0 <= e <= 1024` (the usual specular exponents, spot exponents and the
//! attenuation exponents 1 and 2) is raised by repeated squaring, one rounding per multiply: the
//! relative error is at most about `e * 2^-24` (`2.4e-6` at `e = 40`, `6.1e-5` at `e = 1024`)
//! against a correctly rounded power, and it is several times faster than libm's `powf`. A
//! power that would come out below the smallest normal `f32` (`2^-126`) is `+0` instead: `x` is
//! compared with the smallest `x` whose power is normal ([`normal_from`]), and the multiplies
//! are done only above it (a multiply with a subnormal result takes a microcode assist on x86;
//! with them pass 2 of the 1M-sphere and low-poly frames took 3 % longer). Other exponents
//! use `powf`, except where the power is certainly zero (see [`powf`]). `x^0 = 1` for every `x`,
//! including 0, as with `powf`.

use std::sync::OnceLock;

/// Largest integer exponent taken by repeated squaring.
pub(crate) const MAX_SQUARING_EXPONENT: f32 = 1024.0;

/// The exponent as an integer, when `e` is one that is raised by repeated squaring.
#[inline]
pub(crate) fn squaring_exponent(e: f32) -> Option<u32> {
    ((0.0..=MAX_SQUARING_EXPONENT).contains(&e) && e == (e as u32) as f32).then_some(e as u32)
}

/// `e (x - 1)` below this is `x^e < 2^-160` (see [`powf`]): `-112 < -160 ln 2 = -110.9`,
/// with room for the two roundings of the product.
const ZERO_BOUND: f32 = -112.0;

/// libm's `powf(x, e)` for `x >= 0`, without its call where the result is certainly `+0`:
/// for `e > 0`, `x^e = 2^(e log2 x) <= 2^(e (x - 1) / ln 2)` (as `ln x <= x - 1`), so
/// `e (x - 1) < -112` gives `x^e < 2^-160`, 2^11 times below the smallest subnormal
/// (`2^-149`), which any `powf` within a few ulps rounds to `+0`. Sharp highlights
/// (metallic-roughness exponents up to 4998) put most samples there, where `powf` also takes
/// its slow underflow path.
#[inline]
#[must_use]
pub(crate) fn powf(x: f32, e: f32) -> f32 {
    if certainly_zero(x, e) {
        return 0.0;
    }
    x.powf(e)
}

/// Whether `x^e` is certainly `+0` for [`powf`]: `e > 0` and `e (x - 1) < -112`.
#[inline]
fn certainly_zero(x: f32, e: f32) -> bool {
    e * (x - 1.0) < ZERO_BOUND && e > 0.0
}

/// `x^e` for `x >= 0`: repeated squaring for integer `e` in `0..=1024` (`+0` where that is
/// below `2^-126`), [`powf`] otherwise.
#[inline]
#[must_use]
pub(crate) fn pow(x: f32, e: f32) -> f32 {
    let Some(k) = squaring_exponent(e) else {
        return powf(x, e);
    };
    if x < normal_from(k) {
        return 0.0;
    }
    squarings(x, k)
}

/// `x^k` by repeated squaring, from the lowest bit of `k` up, one rounding per multiply.
#[inline]
fn squarings(x: f32, mut k: u32) -> f32 {
    let mut result = 1.0;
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

/// The smallest `x >= 0` whose power `x^k` by repeated squaring is at least `2^-126` (the
/// smallest normal `f32`), for `k <= 1024`: `x^k` is normal or more from it on and subnormal or
/// zero below it, as the squaring is monotonic in `x`. `0` for `k = 0` (`x^0 = 1`).
///
/// # Panics
/// If `k > 1024`.
#[inline]
pub(crate) fn normal_from(k: u32) -> f32 {
    static BOUNDS: OnceLock<Vec<f32>> = OnceLock::new();
    BOUNDS.get_or_init(|| {
        (0..=MAX_SQUARING_EXPONENT as u32)
            .map(search_normal_from)
            .collect()
    })[k as usize]
}

/// [`normal_from`] worked out: from an estimate, `2^(-126 / k)`, the `f32` steps down while the
/// power of the one below is still normal, and up while its own is not (a step or two).
fn search_normal_from(k: u32) -> f32 {
    if k == 0 {
        return 0.0;
    }
    let normal = |x: f32| squarings(x, k) >= f32::MIN_POSITIVE;
    let mut x = (-126.0 / f64::from(k)).exp2() as f32;
    while x > 0.0 && normal(f32::from_bits(x.to_bits() - 1)) {
        x = f32::from_bits(x.to_bits() - 1);
    }
    while !normal(x) {
        x = f32::from_bits(x.to_bits() + 1);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::{normal_from, pow, powf, squarings};

    #[test]
    fn powers_are_normal_from_the_bound_on_and_zero_below_it() {
        assert_eq!(normal_from(0), 0.0);
        assert_eq!(normal_from(1), f32::MIN_POSITIVE);
        // 2^-63 squared is 2^-126 exactly.
        assert_eq!(normal_from(2), 2f32.powi(-63));
        for k in 1..=1024 {
            let b = normal_from(k);
            let below = f32::from_bits(b.to_bits() - 1);
            assert!(squarings(b, k) >= f32::MIN_POSITIVE, "{k}");
            assert!(squarings(below, k) < f32::MIN_POSITIVE, "{k}");
            assert_eq!(pow(below, k as f32), 0.0);
            assert_eq!(pow(b, k as f32).to_bits(), squarings(b, k).to_bits());
            // Near 2^(-126/k), where it should be.
            let estimate = (-126.0 / f64::from(k)).exp2();
            assert!((f64::from(b) / estimate - 1.0).abs() < 1e-4, "{k}: {b}");
        }
        // The usual specular exponent: N.H below 0.113 gives no highlight at n = 40.
        assert!((normal_from(40) - 0.1127).abs() < 1e-4);
        assert_eq!(pow(f32::NAN, 40.0).to_bits(), f32::NAN.to_bits());
    }

    #[test]
    fn integer_powers_are_close_to_powf_and_exact_where_they_can_be() {
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(pow(0.5, 3.0), 0.125);
        assert_eq!(pow(2.0, 10.0), 1024.0);
        for e in [1.0f32, 5.0, 20.0, 50.0, 200.0, 1024.0] {
            for x in [0.1f32, 0.5, 0.9, 0.999, 1.0] {
                let exact = f64::from(x).powf(f64::from(e));
                let got = f64::from(pow(x, e));
                let bound = f64::from(e) * 2f64.powi(-23) * exact + f64::from(f32::MIN_POSITIVE);
                assert!((got - exact).abs() <= bound, "{x}^{e}: {got} vs {exact}");
            }
        }
        // Non-integer exponents are libm's.
        assert_eq!(pow(0.7, 2.5), 0.7f32.powf(2.5));
    }

    #[test]
    fn powf_is_libms_to_the_bit_and_skips_only_certain_zeros() {
        let xs = (0..=2000).map(|i| i as f32 / 1000.0).chain([
            -0.0,
            f32::MIN_POSITIVE,
            1e-30,
            0.999_999,
            f32::INFINITY,
            f32::NAN,
        ]);
        let es = [
            0.5f32,
            1.5,
            2.5,
            29.9,
            111.5,
            112.5,
            500.25,
            4998.0,
            1e6,
            -2.5,
            -500.5,
            f32::INFINITY,
            f32::NAN,
        ];
        let mut skipped = 0;
        for x in xs {
            for e in es {
                let (got, libm) = (powf(x, e), x.powf(e));
                assert!(
                    got.to_bits() == libm.to_bits() || (got.is_nan() && libm.is_nan()),
                    "powf({x}, {e}) = {got}, libm {libm}"
                );
                skipped += usize::from(super::certainly_zero(x, e));
            }
        }
        // The shortcut is taken (and agrees with libm's +0) on much of the grid.
        assert!(skipped > 3000, "{skipped}");
        // Near 1 a sharp highlight is not zero: 0.999^4998 = e^-5.
        assert!((powf(0.999, 4998.0) - 0.006_72).abs() < 1e-4);
    }
}
