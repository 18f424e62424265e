//! Spectra sampled at 5 nm from 360 to 830 nm, for the lecture's wavelength-dependent model
//! `I(lambda) = K(lambda) Ia(lambda) + Il(lambda) Kd(lambda) cos(theta) + Il(lambda) w(i, lambda) cos^n(phi)`.
//!
//! - [`Spectrum`]: 95 samples, `360 + 5 i` nm, in `f64` (spectra are built and integrated once, when
//!   a scene is prepared; the renderers shade in RGB).
//! - [`cie`]: the CIE 1931 2-degree colour-matching functions, illuminants D65 and A, Planck's law.
//! - [`color`]: spectrum to CIE XYZ to linear sRGB (D65 white).
//! - [`rgb2spec`]: RGB to spectrum by Jakob and Hanika's (2019) sigmoid polynomials.
//! - [`metal`]: measured `n`, `k` of gold, silver, copper and aluminium.
//! - [`fresnel`]: the exact unpolarised Fresnel reflectance of conductors and dielectrics, the
//!   lecture's `w(i, lambda)`.
//! - [`table`]: the per-channel tables over `cos i` that carry a spectral `w(i, lambda)` (alone, or
//!   times a light's spectrum) into the three-channel shading.
//! - [`products`]: the spectral mode's per-(material, light) products, integrated once.
//!
//! No crate provides these together without heavy dependencies (`colorimetry` pulls in nalgebra
//! and geo; `rgb2spec` ships no tables and solves nothing per colour), so the published tables
//! live here, each with its source, and are tested against published numbers.
//!
//! ```
//! use illum_lighting::spectrum::{cie, color};
//!
//! // A white Lambertian surface under D65 is white in linear sRGB.
//! let rgb = color::spectrum_to_srgb(&cie::d65());
//! assert!((rgb - glam::DVec3::ONE).abs().max_element() < 1e-3);
//! ```

use std::ops::{Add, Mul};

pub mod cie;
pub mod color;
pub mod fresnel;
pub mod metal;
pub mod products;
pub mod rgb2spec;
pub mod table;

/// The first sampled wavelength, in nanometres.
pub const LAMBDA_MIN: f64 = 360.0;
/// The last sampled wavelength, in nanometres.
pub const LAMBDA_MAX: f64 = 830.0;
/// The sampling interval, in nanometres.
pub const LAMBDA_STEP: f64 = 5.0;
/// The number of samples: `(830 - 360) / 5 + 1`.
pub const SAMPLES: usize = 95;

/// Why a spectrum, a colour or an index of refraction is not a valid input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    /// A tabulated spectrum has no samples.
    #[error("a spectrum needs at least one sample")]
    Empty,
    /// A sample, a colour component or a parameter is NaN or infinite.
    #[error("{field} is not a finite number ({value})")]
    NotFinite {
        /// What the value is (`samples[3]`, `start`, `rgb`, `n`, ...).
        field: String,
        /// The offending value.
        value: f64,
    },
    /// A sample, a colour component or a parameter is below zero.
    #[error("{field} is negative ({value})")]
    Negative {
        /// What the value is.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// A step, a temperature or an index of refraction that must be above zero is not.
    #[error("{field} must be above zero ({value})")]
    NotPositive {
        /// What the value is.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// A reflectance colour has a component above 1, which no bounded reflectance can match.
    #[error("{field} is above 1 ({value}): a reflectance spectrum is bounded to [0, 1]")]
    AboveOne {
        /// What the value is.
        field: String,
        /// The offending value.
        value: f64,
    },
}

/// Checks that `value` is finite and non-negative, naming `field` in the error.
pub(crate) fn check_finite_non_negative(field: &str, value: f64) -> Result<(), SpectrumError> {
    if !value.is_finite() {
        Err(SpectrumError::NotFinite {
            field: field.to_owned(),
            value,
        })
    } else if value < 0.0 {
        Err(SpectrumError::Negative {
            field: field.to_owned(),
            value,
        })
    } else {
        Ok(())
    }
}

/// Checks that `value` is finite and above zero, naming `field` in the error.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<(), SpectrumError> {
    check_finite_non_negative(field, value)?;
    if value == 0.0 {
        return Err(SpectrumError::NotPositive {
            field: field.to_owned(),
            value,
        });
    }
    Ok(())
}

/// A spectral quantity (a reflectance, a ratio, a relative power) at the 95 wavelengths
/// `360 + 5 i` nm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spectrum {
    samples: [f64; SAMPLES],
}

impl Spectrum {
    /// The spectrum that is `value` at every wavelength.
    #[must_use]
    pub const fn constant(value: f64) -> Self {
        Self {
            samples: [value; SAMPLES],
        }
    }

    /// The spectrum with the given samples (sample `i` at `360 + 5 i` nm).
    #[must_use]
    pub const fn from_samples(samples: [f64; SAMPLES]) -> Self {
        Self { samples }
    }

    /// The spectrum `f(lambda)`, `lambda` in nanometres.
    #[must_use]
    pub fn from_fn(mut f: impl FnMut(f64) -> f64) -> Self {
        Self {
            samples: std::array::from_fn(|i| f(wavelength(i))),
        }
    }

    /// A spectrum tabulated from `start` nm every `step` nm, resampled to the 5 nm grid by linear
    /// interpolation, and held at its first and last values outside the tabulated range:
    ///
    /// `s(lambda) = s_j + (s_{j+1} - s_j) (lambda - lambda_j) / step` for `lambda_j <= lambda <= lambda_{j+1}`.
    ///
    /// The samples must be finite and non-negative, `start` finite, `step` above zero.
    pub fn tabulated(samples: &[f64], start: f64, step: f64) -> Result<Self, SpectrumError> {
        if samples.is_empty() {
            return Err(SpectrumError::Empty);
        }
        if !start.is_finite() {
            return Err(SpectrumError::NotFinite {
                field: "start".to_owned(),
                value: start,
            });
        }
        check_positive("step", step)?;
        for (i, &value) in samples.iter().enumerate() {
            check_finite_non_negative(&format!("samples[{i}]"), value)?;
        }
        let last = samples.len() - 1;
        Ok(Self::from_fn(|lambda| {
            let t = (lambda - start) / step;
            if t <= 0.0 {
                samples[0]
            } else if t >= last as f64 {
                samples[last]
            } else {
                let j = t.floor() as usize;
                let f = t - j as f64;
                samples[j] + (samples[j + 1] - samples[j]) * f
            }
        }))
    }

    /// The samples, sample `i` at `360 + 5 i` nm.
    #[must_use]
    pub const fn samples(&self) -> &[f64; SAMPLES] {
        &self.samples
    }

    /// `f(s(lambda))` at every wavelength.
    #[must_use]
    pub fn map(&self, mut f: impl FnMut(f64) -> f64) -> Self {
        Self {
            samples: self.samples.map(&mut f),
        }
    }

    /// The largest sample.
    #[must_use]
    pub fn max_value(&self) -> f64 {
        self.samples
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The smallest sample.
    #[must_use]
    pub fn min_value(&self) -> f64 {
        self.samples.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// The wavelength of sample `i`: `360 + 5 i` nm.
#[must_use]
pub fn wavelength(i: usize) -> f64 {
    LAMBDA_MIN + LAMBDA_STEP * i as f64
}

impl Mul for Spectrum {
    type Output = Self;

    /// The product at each wavelength (a reflectance times an illuminant, say).
    fn mul(self, rhs: Self) -> Self {
        Self {
            samples: std::array::from_fn(|i| self.samples[i] * rhs.samples[i]),
        }
    }
}

impl Mul<f64> for Spectrum {
    type Output = Self;

    /// The spectrum scaled by `rhs`.
    fn mul(self, rhs: f64) -> Self {
        self.map(|s| s * rhs)
    }
}

impl Add for Spectrum {
    type Output = Self;

    /// The sum at each wavelength.
    fn add(self, rhs: Self) -> Self {
        Self {
            samples: std::array::from_fn(|i| self.samples[i] + rhs.samples[i]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_360_to_830_at_5_nm() {
        assert_eq!(wavelength(0), LAMBDA_MIN);
        assert_eq!(wavelength(SAMPLES - 1), LAMBDA_MAX);
        assert_eq!(wavelength(1) - wavelength(0), LAMBDA_STEP);
    }

    #[test]
    fn tabulated_spectra_interpolate_linearly_and_hold_their_ends() {
        // 1 at 400 nm, 3 at 420 nm: 2 at 410 nm, 1.5 at 405 nm; 1 below 400, 3 above 420.
        let s = Spectrum::tabulated(&[1.0, 3.0], 400.0, 20.0).unwrap();
        let at = |lambda: f64| s.samples()[((lambda - LAMBDA_MIN) / LAMBDA_STEP) as usize];
        assert_eq!(at(360.0), 1.0);
        assert_eq!(at(400.0), 1.0);
        assert!((at(405.0) - 1.5).abs() < 1e-12);
        assert!((at(410.0) - 2.0).abs() < 1e-12);
        assert_eq!(at(420.0), 3.0);
        assert_eq!(at(830.0), 3.0);
    }

    #[test]
    fn tabulated_spectra_reject_bad_input() {
        assert_eq!(
            Spectrum::tabulated(&[], 380.0, 5.0),
            Err(SpectrumError::Empty)
        );
        assert!(matches!(
            Spectrum::tabulated(&[1.0, -0.5], 380.0, 5.0),
            Err(SpectrumError::Negative { field, .. }) if field == "samples[1]"
        ));
        assert!(matches!(
            Spectrum::tabulated(&[1.0], 380.0, 0.0),
            Err(SpectrumError::NotPositive { .. })
        ));
        assert!(matches!(
            Spectrum::tabulated(&[f64::NAN], 380.0, 5.0),
            Err(SpectrumError::NotFinite { .. })
        ));
        assert!(matches!(
            Spectrum::tabulated(&[1.0], f64::INFINITY, 5.0),
            Err(SpectrumError::NotFinite { .. })
        ));
    }

    #[test]
    fn products_and_scales_act_per_wavelength() {
        let a = Spectrum::from_fn(|lambda| lambda / 100.0);
        let b = Spectrum::constant(2.0);
        let p = a * b;
        let q = a * 2.0;
        let r = a + a;
        for i in 0..SAMPLES {
            assert_eq!(p.samples()[i], 2.0 * wavelength(i) / 100.0);
            assert_eq!(q.samples()[i], p.samples()[i]);
            assert_eq!(r.samples()[i], p.samples()[i]);
        }
        assert_eq!(a.max_value(), 8.3);
        assert_eq!(a.min_value(), 3.6);
    }
}
