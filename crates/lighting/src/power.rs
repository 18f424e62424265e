//! The powers of the model, `x^e`, computed one way everywhere so that the scalar model and the
//! eight-lane batch give the same bits.
//!
//! An integer exponent `0 <= e <= 1024` (the usual specular exponents, spot exponents and the
//! attenuation exponents 1 and 2) is raised by repeated squaring, one rounding per multiply: the
//! relative error is at most about `e * 2^-24` (`2.4e-6` at `e = 40`, `6.1e-5` at `e = 1024`)
//! against a correctly rounded power, and it is several times faster than libm's `powf`. Other
//! exponents use `powf`, except where the power is certainly zero (see [`powf`]). `x^0 = 1` for
//! every `x`, including 0, as with `powf`.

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

/// `x^e` for `x >= 0`: repeated squaring for integer `e` in `0..=1024`, [`powf`] otherwise.
#[inline]
#[must_use]
pub(crate) fn pow(x: f32, e: f32) -> f32 {
    let Some(mut k) = squaring_exponent(e) else {
        return powf(x, e);
    };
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

#[cfg(test)]
mod tests {
    use super::{pow, powf};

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
