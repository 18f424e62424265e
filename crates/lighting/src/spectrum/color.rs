//! Spectra to CIE 1931 XYZ (normalised so that illuminant D65 has `Y = 1`) and to linear sRGB,
//! whose white is that D65.
//!
//! The integrals are the CIE's 5 nm sums (CIE 015:2018, section 7.1):
//!
//! `X = k sum_i S(lambda_i) x(lambda_i)`, and likewise `Y`, `Z`, with `k = 1 / sum_i D65(lambda_i) y(lambda_i)`
//!
//! (the interval `d lambda = 5 nm` cancels in `k`). A reflectance `R` seen under D65 is
//! `to_xyz(R * D65)`, which is `Y = 1` for the perfect white.

use std::sync::OnceLock;

use glam::{DMat3, DVec2, DVec3};

use super::{SAMPLES, Spectrum, cie};

/// The chromaticities `(x, y)` of the sRGB primaries red, green, blue (IEC 61966-2-1, ITU-R BT.709).
const SRGB_PRIMARIES: [[f64; 2]; 3] = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];

/// What every conversion needs, computed once from the tables.
struct Colorimetry {
    /// `k = 1 / sum D65 y`.
    k: f64,
    /// D65's XYZ, `Y = 1`.
    white: DVec3,
    /// Linear sRGB to XYZ.
    rgb_to_xyz: DMat3,
    /// XYZ to linear sRGB.
    xyz_to_rgb: DMat3,
    /// `k M^-1 (x, y, z)(lambda_i)`: the sRGB channels' matching functions, so that the linear sRGB
    /// of a spectrum is `sum_i S(lambda_i) weights[i]`.
    weights: [DVec3; SAMPLES],
}

/// The tables' colorimetry, built on first use.
fn colorimetry() -> &'static Colorimetry {
    static CELL: OnceLock<Colorimetry> = OnceLock::new();
    CELL.get_or_init(|| {
        let d65 = cie::d65();
        let sum_y: f64 = (0..SAMPLES)
            .map(|i| d65.samples()[i] * cie::cmf(i)[1])
            .sum();
        let k = 1.0 / sum_y;
        let white = xyz_with(k, &d65);
        let rgb_to_xyz = rgb_to_xyz_matrix(SRGB_PRIMARIES, white);
        let xyz_to_rgb = rgb_to_xyz.inverse();
        let weights = std::array::from_fn(|i| k * (xyz_to_rgb * DVec3::from(cie::cmf(i))));
        Colorimetry {
            k,
            white,
            rgb_to_xyz,
            xyz_to_rgb,
            weights,
        }
    })
}

/// `k sum_i S(lambda_i) (x, y, z)(lambda_i)`.
fn xyz_with(k: f64, s: &Spectrum) -> DVec3 {
    let sum = (0..SAMPLES).fold(DVec3::ZERO, |acc, i| {
        acc + s.samples()[i] * DVec3::from(cie::cmf(i))
    });
    k * sum
}

/// The RGB-to-XYZ matrix of three primaries and a white (SMPTE RP 177-1993, section 3.3):
///
/// `P = [x_c / y_c; 1; z_c / y_c]` (one column per primary, `z = 1 - x - y`), `S = P^-1 W`,
/// `M = P diag(S)`, so that `M (1, 1, 1) = W`.
#[must_use]
pub fn rgb_to_xyz_matrix(primaries: [[f64; 2]; 3], white: DVec3) -> DMat3 {
    let column = |[x, y]: [f64; 2]| DVec3::new(x / y, 1.0, (1.0 - x - y) / y);
    let p = DMat3::from_cols(
        column(primaries[0]),
        column(primaries[1]),
        column(primaries[2]),
    );
    let s = p.inverse() * white;
    DMat3::from_cols(p.x_axis * s.x, p.y_axis * s.y, p.z_axis * s.z)
}

/// The CIE XYZ of a spectral radiance (or of a reflectance times its illuminant), normalised so
/// that D65 has `Y = 1`: `X = k sum_i S(lambda_i) x(lambda_i)`, `Y`, `Z` likewise.
#[must_use]
pub fn to_xyz(s: &Spectrum) -> DVec3 {
    xyz_with(colorimetry().k, s)
}

/// The XYZ of illuminant D65 (the sRGB white) from the tables: about `(0.9505, 1, 1.0890)`.
#[must_use]
pub fn white() -> DVec3 {
    colorimetry().white
}

/// The chromaticity `(x, y) = (X, Y) / (X + Y + Z)`; `(0, 0)` for black.
#[must_use]
pub fn chromaticity(xyz: DVec3) -> DVec2 {
    let sum = xyz.x + xyz.y + xyz.z;
    if sum == 0.0 {
        DVec2::ZERO
    } else {
        DVec2::new(xyz.x, xyz.y) / sum
    }
}

/// The matrix from linear sRGB to XYZ: the sRGB primaries with the tables' D65 as white, so that
/// `(1, 1, 1)` is D65 exactly.
#[must_use]
pub fn srgb_to_xyz_matrix() -> DMat3 {
    colorimetry().rgb_to_xyz
}

/// XYZ to linear sRGB: `RGB = M^-1 XYZ`.
#[must_use]
pub fn xyz_to_srgb(xyz: DVec3) -> DVec3 {
    colorimetry().xyz_to_rgb * xyz
}

/// Linear sRGB to XYZ: `XYZ = M RGB`.
#[must_use]
pub fn srgb_to_xyz(rgb: DVec3) -> DVec3 {
    colorimetry().rgb_to_xyz * rgb
}

/// The linear sRGB of a spectral radiance: `sum_i S(lambda_i) k M^-1 (x, y, z)(lambda_i)`
/// (the same as `xyz_to_srgb(to_xyz(s))`).
#[must_use]
pub fn spectrum_to_srgb(s: &Spectrum) -> DVec3 {
    let weights = &colorimetry().weights;
    (0..SAMPLES).fold(DVec3::ZERO, |acc, i| acc + s.samples()[i] * weights[i])
}

/// The sRGB channels' matching functions `k M^-1 (x, y, z)(lambda_i)`: the linear sRGB of a
/// spectrum is `sum_i S(lambda_i) weights[i]`.
pub(crate) fn srgb_weights() -> &'static [DVec3; SAMPLES] {
    &colorimetry().weights
}

/// The linear sRGB of the product of two spectra (a coefficient times a light), without building
/// the product: `sum_i a(lambda_i) b(lambda_i) k M^-1 (x, y, z)(lambda_i)`.
#[must_use]
pub fn product_to_srgb(a: &Spectrum, b: &Spectrum) -> DVec3 {
    let weights = &colorimetry().weights;
    (0..SAMPLES).fold(DVec3::ZERO, |acc, i| {
        acc + (a.samples()[i] * b.samples()[i]) * weights[i]
    })
}

/// The luminance `Y` of a linear sRGB colour (the second row of [`srgb_to_xyz_matrix`], about
/// `0.2126 R + 0.7152 G + 0.0722 B`).
#[must_use]
pub fn luminance(rgb: DVec3) -> f64 {
    srgb_to_xyz(rgb).y
}

/// CIE 1976 L*a*b* of `xyz` relative to the white `white` (CIE 015:2018, eq. 8.1 to 8.4):
///
/// `L = 116 f(Y/Yn) - 16`, `a = 500 (f(X/Xn) - f(Y/Yn))`, `b = 200 (f(Y/Yn) - f(Z/Zn))`,
/// `f(t) = t^(1/3)` above `(6/29)^3`, else `t / (3 (6/29)^2) + 4/29`.
#[must_use]
pub fn lab(xyz: DVec3, white: DVec3) -> DVec3 {
    let f = |t: f64| {
        let delta: f64 = 6.0 / 29.0;
        if t > delta.powi(3) {
            t.cbrt()
        } else {
            t / (3.0 * delta * delta) + 4.0 / 29.0
        }
    };
    let fx = f(xyz.x / white.x);
    let fy = f(xyz.y / white.y);
    let fz = f(xyz.z / white.z);
    DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65s_white_point_is_the_published_one() {
        // CIE 015:2018 table 2 (D65, 1931 observer): x = 0.31272, y = 0.32903; to 4 decimals
        // (0.3127, 0.3290), the sRGB white of IEC 61966-2-1.
        let xy = chromaticity(white());
        assert!((xy.x - 0.3127).abs() < 5e-5, "{xy}");
        assert!((xy.y - 0.3290).abs() < 5e-5, "{xy}");
        // And its tristimulus values, (95.047, 100, 108.883) / 100 to the CIE's rounding.
        let w = white();
        assert!((w.x - 0.95047).abs() < 1e-4 && w.y == 1.0 && (w.z - 1.08883).abs() < 1e-3);
    }

    #[test]
    fn a_white_lambertian_under_d65_is_white() {
        let rgb = spectrum_to_srgb(&cie::d65());
        assert!((rgb - DVec3::ONE).abs().max_element() < 1e-3, "{rgb}");
        // The weights and the XYZ route agree.
        let via_xyz = xyz_to_srgb(to_xyz(&cie::d65()));
        assert!((rgb - via_xyz).abs().max_element() < 1e-12);
    }

    #[test]
    fn the_matrix_is_the_published_srgb_matrix() {
        // IEC 61966-2-1 (amended), XYZ to linear sRGB, to its 4 decimals.
        let published = DMat3::from_cols_array_2d(&[
            [3.2406, -0.9689, 0.0557],
            [-1.5372, 1.8758, -0.2040],
            [-0.4986, 0.0415, 1.0570],
        ]);
        let m = xyz_to_srgb(DVec3::X);
        let diff = |a: DVec3, b: DVec3| (a - b).abs().max_element();
        assert!(diff(m, published.x_axis) < 5e-4, "{m}");
        assert!(diff(xyz_to_srgb(DVec3::Y), published.y_axis) < 5e-4);
        assert!(diff(xyz_to_srgb(DVec3::Z), published.z_axis) < 5e-4);
        // Luminance weights of Rec. 709: 0.2126, 0.7152, 0.0722.
        let y = DVec3::new(
            luminance(DVec3::X),
            luminance(DVec3::Y),
            luminance(DVec3::Z),
        );
        assert!(diff(y, DVec3::new(0.2126, 0.7152, 0.0722)) < 2e-4, "{y}");
    }

    #[test]
    fn lab_of_the_white_is_100_0_0_and_of_black_0_0_0() {
        let w = white();
        assert!(
            (lab(w, w) - DVec3::new(100.0, 0.0, 0.0))
                .abs()
                .max_element()
                < 1e-12
        );
        assert!(lab(DVec3::ZERO, w).abs().max_element() < 1e-12);
        // 18 % grey: L* = 116 * 0.18^(1/3) - 16 = 49.496.
        assert!((lab(w * 0.18, w).x - 49.496).abs() < 1e-3);
    }

    #[test]
    fn products_equal_the_spectrum_of_the_product() {
        let a = Spectrum::from_fn(|lambda| (lambda - 360.0) / 470.0);
        let b = cie::illuminant_a();
        let p = product_to_srgb(&a, &b);
        let q = spectrum_to_srgb(&(a * b));
        assert!((p - q).abs().max_element() < 1e-12);
        assert!(
            p.x > p.z,
            "a reddish ramp under a reddish light is red: {p}"
        );
    }
}
