//! The exact unpolarised Fresnel reflectance of a smooth interface, the physical form of the
//! lecture's `w(i, lambda)`: of a conductor (complex index `n + i k`) and of a dielectric (real `n`).

use super::metal::Metal;
use super::{Spectrum, SpectrumError, check_finite_non_negative, check_positive};

/// A complex number, for the conductor's Fresnel equations only (five operations; `num-complex`
/// would be a dependency for these few lines).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Complex {
    re: f64,
    im: f64,
}

impl Complex {
    const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }

    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }

    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }

    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }

    fn div(self, o: Self) -> Self {
        let d = o.norm_sqr();
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }

    fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }

    /// The principal square root: `sqrt(z) = sqrt((|z| + re) / 2) + i sign(im) sqrt((|z| - re) / 2)`.
    fn sqrt(self) -> Self {
        let r = self.norm_sqr().sqrt();
        let re = f64::midpoint(r, self.re).max(0.0).sqrt();
        let im = f64::midpoint(r, -self.re).max(0.0).sqrt();
        Self::new(re, if self.im < 0.0 { -im } else { im })
    }
}

/// The unpolarised reflectance of a smooth conductor of complex index `eta = n + i k` (relative to
/// the medium of the incident light) at the cosine `cos_i` of the angle of incidence (Born and
/// Wolf, *Principles of Optics*, section 14.2; pbrt-v4's `FrComplex`):
///
/// `sin^2 t = (1 - cos^2 i) / eta^2`, `cos t = sqrt(1 - sin^2 t)`,
/// `r_par = (eta cos i - cos t) / (eta cos i + cos t)`, `r_perp = (cos i - eta cos t) / (cos i + eta cos t)`,
/// `F = (|r_par|^2 + |r_perp|^2) / 2`.
///
/// `cos_i` is clamped to `[0, 1]`; at normal incidence `F = ((n - 1)^2 + k^2) / ((n + 1)^2 + k^2)`,
/// and `F -> 1` at grazing incidence.
#[must_use]
pub fn conductor(cos_i: f64, n: f64, k: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = Complex::new(n, k);
    let c = Complex::new(cos_i, 0.0);
    let sin2_i = Complex::new(1.0 - cos_i * cos_i, 0.0);
    let sin2_t = sin2_i.div(eta.mul(eta));
    let cos_t = Complex::new(1.0, 0.0).sub(sin2_t).sqrt();
    let r_par = eta.mul(c).sub(cos_t).div(eta.mul(c).add(cos_t));
    let r_perp = c.sub(eta.mul(cos_t)).div(c.add(eta.mul(cos_t)));
    let f = 0.5 * (r_par.norm_sqr() + r_perp.norm_sqr());
    // At grazing incidence (cos i = 0) both ratios are -1 and +1 exactly; 0/0 cannot occur for
    // eta != 0, which the callers check.
    f.clamp(0.0, 1.0)
}

/// The unpolarised reflectance of a smooth dielectric of relative index `eta` at the cosine of the
/// angle of incidence `cos_i` (Fresnel; Born and Wolf section 1.5):
///
/// `sin t = sin i / eta`; total internal reflection (`F = 1`) where `sin t >= 1`; otherwise
/// `r_par = (eta cos i - cos t) / (eta cos i + cos t)`, `r_perp = (cos i - eta cos t) / (cos i + eta cos t)`,
/// `F = (r_par^2 + r_perp^2) / 2`.
///
/// `cos_i` is clamped to `[0, 1]`; at normal incidence `F = ((eta - 1) / (eta + 1))^2`.
#[must_use]
pub fn dielectric(cos_i: f64, eta: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (0.5 * (r_par * r_par + r_perp * r_perp)).clamp(0.0, 1.0)
}

/// A smooth interface whose Fresnel reflectance is the lecture's `w(i, lambda)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interface {
    /// A measured conductor (gold, silver, copper, aluminium): `n(lambda)`, `k(lambda)` tabulated.
    Conductor(Metal),
    /// A dielectric of constant real index `n` (glass is about 1.5, water 1.33).
    Dielectric {
        /// The index of refraction, above zero.
        n: f64,
    },
    /// A conductor of constant complex index `n + i k`.
    Complex {
        /// The real part, above zero.
        n: f64,
        /// The extinction coefficient, non-negative.
        k: f64,
    },
}

impl Interface {
    /// Checks that the indices are finite, `n > 0` and `k >= 0`.
    pub fn validate(&self) -> Result<(), SpectrumError> {
        match *self {
            Self::Conductor(_) => Ok(()),
            Self::Dielectric { n } => check_positive("n", n),
            Self::Complex { n, k } => {
                check_positive("n", n)?;
                check_finite_non_negative("k", k)
            }
        }
    }

    /// `w(i, lambda)`: the reflectance at every wavelength for the cosine `cos_i` of the angle of
    /// incidence ([`conductor`] or [`dielectric`] per wavelength).
    #[must_use]
    pub fn reflectance(&self, cos_i: f64) -> Spectrum {
        match *self {
            Self::Conductor(metal) => {
                let (n, k) = metal.n_k();
                Spectrum::from_samples(std::array::from_fn(|i| {
                    conductor(cos_i, n.samples()[i], k.samples()[i])
                }))
            }
            Self::Dielectric { n } => Spectrum::constant(dielectric(cos_i, n)),
            Self::Complex { n, k } => Spectrum::constant(conductor(cos_i, n, k)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_is_the_textbook_formula() {
        // ((n - 1)^2 + k^2) / ((n + 1)^2 + k^2): gold at 549 nm (n 0.43, k 2.455) is 0.7869.
        let f = conductor(1.0, 0.43, 2.455);
        let by_hand = (0.57f64.powi(2) + 2.455f64.powi(2)) / (1.43f64.powi(2) + 2.455f64.powi(2));
        assert!(
            (f - by_hand).abs() < 1e-12 && (f - 0.7869).abs() < 1e-4,
            "{f}"
        );
        // Glass, n = 1.5: 4 %.
        assert!((dielectric(1.0, 1.5) - 0.04).abs() < 1e-12);
        // A conductor with k = 0 is a dielectric.
        for c in [1.0, 0.8, 0.5, 0.2, 0.01] {
            assert!((conductor(c, 1.5, 0.0) - dielectric(c, 1.5)).abs() < 1e-12);
        }
    }

    #[test]
    fn brewsters_angle_cancels_the_parallel_polarisation() {
        // At Brewster's angle tan(i) = n, r_par = 0, so F = r_perp^2 / 2; for n = 1.5,
        // r_perp = (cos i - n cos t) / (cos i + n cos t) with cos i = 1/sqrt(1 + n^2), and
        // cos t = n / sqrt(1 + n^2): r_perp = (1 - n^2) / (1 + n^2) = -0.3846, F = 0.07396.
        let n: f64 = 1.5;
        let cos_i = 1.0 / (1.0 + n * n).sqrt();
        let r_perp = (1.0 - n * n) / (1.0 + n * n);
        assert!((dielectric(cos_i, n) - r_perp * r_perp / 2.0).abs() < 1e-12);
    }

    #[test]
    fn total_internal_reflection_and_grazing_incidence_reflect_everything() {
        // From glass into air (eta = 1 / 1.5), past the critical angle sin i = 1 / 1.5.
        assert_eq!(dielectric(0.5, 1.0 / 1.5), 1.0);
        assert!((dielectric(0.0, 1.5) - 1.0).abs() < 1e-12);
        assert!((conductor(0.0, 0.43, 2.455) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_conductor_dips_before_grazing() {
        // A metal's reflectance has a minimum near grazing incidence (the parallel polarisation's
        // pseudo-Brewster angle), then rises to 1: aluminium near 800 nm (n 2.7, k 8.4) falls from
        // 0.872 at normal incidence to 0.758 at cos i = 0.1, and is 0.948 at cos i = 0.01.
        let f = |c: f64| conductor(c, 2.7, 8.4);
        assert!((f(1.0) - 0.8718).abs() < 1e-4 && (f(0.1) - 0.7584).abs() < 1e-4);
        assert!((f(0.01) - 0.9482).abs() < 1e-4);
    }

    #[test]
    fn interfaces_validate_their_indices() {
        assert!(Interface::Dielectric { n: 1.5 }.validate().is_ok());
        assert!(Interface::Dielectric { n: 0.0 }.validate().is_err());
        assert!(Interface::Complex { n: 0.2, k: -1.0 }.validate().is_err());
        assert!(
            Interface::Complex {
                n: f64::NAN,
                k: 1.0
            }
            .validate()
            .is_err()
        );
        assert!(Interface::Conductor(Metal::Au).validate().is_ok());
    }
}
