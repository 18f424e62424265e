//! Linear sRGB colours to smooth spectra by Jakob and Hanika's sigmoid polynomials ("A Low-
//! Dimensional Function Space for Efficient Spectral Upsampling", Computer Graphics Forum 38(2),
//! 2019), solved per colour by Gauss-Newton as their `rgb2spec_opt` does.
//!
//! A reflectance is `s(lambda) = S(c0 x^2 + c1 x + c2)` with `x = (lambda - 360) / 470` and the
//! sigmoid `S(p) = 1/2 + p / (2 sqrt(1 + p^2))`, so it lies in `(0, 1)` at every wavelength. The
//! coefficients minimise the CIELAB difference between the colour and the spectrum's colour under
//! D65. The `rgb2spec` crate reads precomputed tables and ships none; a scene has few colours, so
//! each is solved when the scene is prepared.

use glam::{DMat3, DVec3};

use super::color::{lab, srgb_to_xyz, srgb_weights, white};
use super::{LAMBDA_MAX, LAMBDA_MIN, SAMPLES, Spectrum, SpectrumError, cie, wavelength};

/// The sigmoid `S(p) = 1/2 + p / (2 sqrt(1 + p^2))` (Jakob and Hanika 2019, eq. 4), with
/// `S(-inf) = 0` and `S(+inf) = 1`.
#[must_use]
pub fn sigmoid(p: f64) -> f64 {
    if p.is_infinite() {
        if p > 0.0 { 1.0 } else { 0.0 }
    } else {
        0.5 + p / (2.0 * (1.0 + p * p).sqrt())
    }
}

/// The largest coefficient magnitude the solver allows (`rgb2spec_opt` rescales at 200 too), which
/// bounds how steep a spectrum's edges get.
const MAX_COEFFICIENT: f64 = 200.0;
/// Central-difference step of the Jacobian (`rgb2spec_opt`'s `RGB2SPEC_EPSILON`).
const EPSILON: f64 = 1e-4;
/// Stop when the CIELAB residual is this small.
const TOLERANCE: f64 = 1e-6;
/// Steps from the colour's grey to the colour, each solved from the last solution.
const STAGES: usize = 8;
/// Gauss-Newton iterations per stage.
const ITERATIONS: usize = 40;

/// A spectrum `S(c0 x^2 + c1 x + c2)`, `x = (lambda - 360) / 470`, bounded to `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SigmoidPolynomial {
    /// `(c0, c1, c2)` in the normalised wavelength `x`.
    c: [f64; 3],
}

impl SigmoidPolynomial {
    /// The constant reflectance `value` in `[0, 1]`: `c0 = c1 = 0`,
    /// `c2 = (value - 1/2) / sqrt(value (1 - value))` (`S` inverted; infinite at 0 and 1).
    #[must_use]
    pub fn constant(value: f64) -> Self {
        let c2 = if value <= 0.0 {
            f64::NEG_INFINITY
        } else if value >= 1.0 {
            f64::INFINITY
        } else {
            (value - 0.5) / (value * (1.0 - value)).sqrt()
        };
        Self { c: [0.0, 0.0, c2] }
    }

    /// The coefficients `(c0, c1, c2)` in the normalised wavelength `x = (lambda - 360) / 470`.
    #[must_use]
    pub const fn coefficients(&self) -> [f64; 3] {
        self.c
    }

    /// `s(lambda) = S(c0 x^2 + c1 x + c2)`, `x = (lambda - 360) / 470`, `lambda` in nanometres.
    #[must_use]
    pub fn eval(&self, lambda: f64) -> f64 {
        let x = (lambda - LAMBDA_MIN) / (LAMBDA_MAX - LAMBDA_MIN);
        let [c0, c1, c2] = self.c;
        if c0 == 0.0 && c1 == 0.0 {
            return sigmoid(c2);
        }
        sigmoid((c0 * x + c1) * x + c2)
    }

    /// The spectrum on the 5 nm grid.
    #[must_use]
    pub fn to_spectrum(&self) -> Spectrum {
        Spectrum::from_fn(|lambda| self.eval(lambda))
    }

    /// The sigmoid polynomial whose colour under D65 is the linear sRGB reflectance `rgb`, each
    /// component in `[0, 1]`.
    ///
    /// Greys are exact ([`SigmoidPolynomial::constant`]). Other colours are solved by Gauss-Newton
    /// on the CIELAB residual `r(c) = Lab(rgb(c)) - Lab(rgb)` (Jakob and Hanika 2019, section 4):
    /// `c <- c - J^-1 r` with `J` by central differences and the step halved until `|r|` falls.
    /// Where `rgb2spec_opt` walks its table from neighbouring solutions, this walks from the
    /// colour's grey to the colour in `STAGES` (8) steps, each started from the last solution.
    pub fn fit(rgb: DVec3) -> Result<Self, SpectrumError> {
        check_reflectance(rgb)?;
        if rgb.x == rgb.y && rgb.y == rgb.z {
            return Ok(Self::constant(rgb.x));
        }
        let grey = DVec3::splat(rgb.element_sum() / 3.0);
        let basis = reflectance_weights();
        let mut fit = Self::constant(grey.x);
        for stage in 1..=STAGES {
            let target = grey + (rgb - grey) * (stage as f64 / STAGES as f64);
            fit = fit.refine(target, basis);
        }
        Ok(fit)
    }

    /// Gauss-Newton iterations towards `target` from `self`.
    fn refine(self, target: DVec3, basis: &[DVec3; SAMPLES]) -> Self {
        let white = white();
        let target_lab = lab(srgb_to_xyz(target), white);
        let residual = |c: [f64; 3]| lab(srgb_to_xyz(rgb_of(c, basis)), white) - target_lab;
        let mut c = self.c;
        let mut r = residual(c);
        for _ in 0..ITERATIONS {
            if r.length() < TOLERANCE {
                break;
            }
            let jacobian = DMat3::from_cols(
                derivative(&residual, c, 0),
                derivative(&residual, c, 1),
                derivative(&residual, c, 2),
            );
            let det = jacobian.determinant();
            if !det.is_finite() || det.abs() < 1e-300 {
                break;
            }
            let delta = jacobian.inverse() * r;
            let mut step = 1.0;
            let mut improved = false;
            while step > 1e-6 {
                let trial = clamp_coefficients(std::array::from_fn(|j| c[j] - step * delta[j]));
                let trial_r = residual(trial);
                if trial_r.length() < r.length() {
                    c = trial;
                    r = trial_r;
                    improved = true;
                    break;
                }
                step *= 0.5;
            }
            if !improved {
                break;
            }
        }
        Self { c }
    }
}

/// Checks that `rgb` is a reflectance: each component finite and in `[0, 1]`.
fn check_reflectance(rgb: DVec3) -> Result<(), SpectrumError> {
    for (i, value) in rgb.to_array().into_iter().enumerate() {
        let field = format!("rgb[{i}]");
        super::check_finite_non_negative(&field, value)?;
        if value > 1.0 {
            return Err(SpectrumError::AboveOne { field, value });
        }
    }
    Ok(())
}

/// `D65(lambda_i) k M^-1 (x, y, z)(lambda_i)`: the linear sRGB under D65 of a reflectance `s` is
/// `sum_i s(lambda_i) basis[i]`.
fn reflectance_weights() -> &'static [DVec3; SAMPLES] {
    static CELL: std::sync::OnceLock<[DVec3; SAMPLES]> = std::sync::OnceLock::new();
    CELL.get_or_init(|| {
        let d65 = cie::d65();
        let w = srgb_weights();
        std::array::from_fn(|i| w[i] * d65.samples()[i])
    })
}

/// The linear sRGB under D65 of the sigmoid polynomial `c`.
fn rgb_of(c: [f64; 3], basis: &[DVec3; SAMPLES]) -> DVec3 {
    let s = SigmoidPolynomial { c };
    (0..SAMPLES).fold(DVec3::ZERO, |acc, i| acc + s.eval(wavelength(i)) * basis[i])
}

/// Column `j` of the Jacobian: `(r(c + e_j eps) - r(c - e_j eps)) / (2 eps)`.
fn derivative(residual: &impl Fn([f64; 3]) -> DVec3, c: [f64; 3], j: usize) -> DVec3 {
    let mut plus = c;
    let mut minus = c;
    plus[j] += EPSILON;
    minus[j] -= EPSILON;
    (residual(plus) - residual(minus)) / (2.0 * EPSILON)
}

/// Scales the coefficients down so that none exceeds [`MAX_COEFFICIENT`] in magnitude; infinite
/// ones (a grey start at 0 or 1) become the bound.
fn clamp_coefficients(c: [f64; 3]) -> [f64; 3] {
    let c = c.map(|v| v.clamp(-MAX_COEFFICIENT * 10.0, MAX_COEFFICIENT * 10.0));
    let max = c.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if max > MAX_COEFFICIENT {
        c.map(|v| v * MAX_COEFFICIENT / max)
    } else {
        c
    }
}

/// The bounded reflectance spectrum of a linear sRGB reflectance in `[0, 1]^3`
/// ([`SigmoidPolynomial::fit`]).
pub fn reflectance(rgb: DVec3) -> Result<Spectrum, SpectrumError> {
    Ok(SigmoidPolynomial::fit(rgb)?.to_spectrum())
}

/// The spectrum of a non-negative linear sRGB value of any size (pbrt-v4's
/// `RGBUnboundedSpectrum`): with `m = max(r, g, b)`, `s(lambda) = 2 m S_fit(rgb / (2 m))(lambda)`,
/// and 0 for black.
pub fn unbounded(rgb: DVec3) -> Result<Spectrum, SpectrumError> {
    for (i, value) in rgb.to_array().into_iter().enumerate() {
        super::check_finite_non_negative(&format!("rgb[{i}]"), value)?;
    }
    let m = rgb.max_element();
    if m == 0.0 {
        return Ok(Spectrum::constant(0.0));
    }
    let scale = 2.0 * m;
    Ok(SigmoidPolynomial::fit(rgb / scale)?.to_spectrum() * scale)
}

/// The spectrum of a light whose linear sRGB intensity is `rgb` (pbrt-v4's
/// `RGBIlluminantSpectrum`): [`unbounded`] times D65, so that white is D65 with `Y = 1` and a grey
/// light is D65 scaled.
pub fn illuminant(rgb: DVec3) -> Result<Spectrum, SpectrumError> {
    Ok(unbounded(rgb)? * cie::d65())
}

#[cfg(test)]
mod tests {
    use super::super::color::{product_to_srgb, spectrum_to_srgb};
    use super::*;

    /// The linear sRGB of a reflectance under D65.
    fn under_d65(s: &Spectrum) -> DVec3 {
        product_to_srgb(s, &cie::d65())
    }

    #[test]
    fn the_sigmoid_is_bounded_and_odd_about_a_half() {
        assert_eq!(sigmoid(0.0), 0.5);
        assert_eq!(sigmoid(f64::INFINITY), 1.0);
        assert_eq!(sigmoid(f64::NEG_INFINITY), 0.0);
        for p in [-100.0, -3.0, -0.25, 0.25, 3.0, 100.0] {
            let s = sigmoid(p);
            assert!(s > 0.0 && s < 1.0);
            assert!((s + sigmoid(-p) - 1.0).abs() < 1e-12);
        }
        // S(1) = 1/2 + 1 / (2 sqrt 2).
        assert!((sigmoid(1.0) - (0.5 + 0.5 / 2f64.sqrt())).abs() < 1e-15);
    }

    #[test]
    fn greys_are_constant_spectra_exactly() {
        for v in [0.0, 0.18, 0.5, 0.9, 1.0] {
            let s = reflectance(DVec3::splat(v)).unwrap();
            assert!(s.samples().iter().all(|&x| (x - v).abs() < 1e-15), "{v}");
            let rgb = under_d65(&s);
            assert!((rgb - DVec3::splat(v)).abs().max_element() < 1e-3 * v.max(1e-3));
        }
    }

    #[test]
    fn any_reflectance_round_trips_within_a_hundredth() {
        // pbrt-v4's round-trip tolerance for RGB albedo spectra: 0.01 per channel, over a grid of
        // [0, 1]^3 that includes its corners and faces (the hardest, saturated colours).
        let steps = [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0];
        let mut worst: f64 = 0.0;
        for r in steps {
            for g in steps {
                for b in steps {
                    let rgb = DVec3::new(r, g, b);
                    let s = reflectance(rgb).unwrap();
                    assert!(s.min_value() >= 0.0 && s.max_value() <= 1.0);
                    let back = under_d65(&s);
                    let error = (back - rgb).abs().max_element();
                    worst = worst.max(error);
                    assert!(error < 0.01, "{rgb} -> {back}");
                }
            }
        }
        assert!(worst > 0.0, "the saturated corners are not exact");
    }

    #[test]
    fn a_red_paint_reflects_long_wavelengths() {
        let s = SigmoidPolynomial::fit(DVec3::new(0.8, 0.1, 0.05)).unwrap();
        assert!(
            s.eval(650.0) > 0.7 && s.eval(450.0) < 0.1,
            "{:?}",
            s.coefficients()
        );
    }

    #[test]
    fn lights_keep_their_colour_at_any_intensity() {
        for rgb in [
            DVec3::ONE,
            DVec3::splat(3.0),
            DVec3::new(4.0, 2.0, 1.0),
            DVec3::new(0.2, 0.5, 0.9),
        ] {
            let back = spectrum_to_srgb(&illuminant(rgb).unwrap());
            let error = (back - rgb).abs().max_element() / rgb.max_element();
            assert!(error < 0.01, "{rgb} -> {back}");
        }
        let grey = spectrum_to_srgb(&illuminant(DVec3::splat(2.0)).unwrap());
        assert!((grey - DVec3::splat(2.0)).abs().max_element() < 2e-3);
        assert_eq!(unbounded(DVec3::ZERO).unwrap(), Spectrum::constant(0.0));
    }

    #[test]
    fn bad_colours_are_errors() {
        assert!(matches!(
            reflectance(DVec3::new(1.2, 0.5, 0.5)),
            Err(SpectrumError::AboveOne { .. })
        ));
        assert!(reflectance(DVec3::new(-0.1, 0.5, 0.5)).is_err());
        assert!(reflectance(DVec3::new(f64::NAN, 0.5, 0.5)).is_err());
        assert!(unbounded(DVec3::new(f64::INFINITY, 0.0, 0.0)).is_err());
        assert!(unbounded(DVec3::new(5.0, 0.0, 0.0)).is_ok());
    }
}
