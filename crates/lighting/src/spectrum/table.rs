//! Per-channel tables over `cos i` that carry a spectral `w(i, lambda)` into three-channel shading:
//! the Fresnel curve integrated against each sRGB channel's matching function, under D65 (the
//! `rgb` mode's `w`) or under a light's own spectrum (the `spectral` mode's specular product).
//!
//! Entry `j` is at `cos i = j / (TABLE_SIZE - 1)`; [`ChannelTable::eval`] interpolates linearly,
//! so a renderer pays one lookup and one lerp per sample for the angle dependence.

use glam::{DVec3, Vec3};

use super::color::{product_to_srgb, spectrum_to_srgb};
use super::fresnel::Interface;
use super::{Spectrum, cie};

/// The number of entries, `cos i = 0, 1/32, ..., 1`.
pub const TABLE_SIZE: usize = 33;

/// A colour as a function of the cosine of the angle of incidence, tabulated.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelTable {
    values: [Vec3; TABLE_SIZE],
}

impl ChannelTable {
    /// The table of `f(cos i)` at `cos i = j / (TABLE_SIZE - 1)`.
    #[must_use]
    pub fn from_fn(mut f: impl FnMut(f64) -> DVec3) -> Self {
        Self {
            values: std::array::from_fn(|j| f(j as f64 / (TABLE_SIZE - 1) as f64).as_vec3()),
        }
    }

    /// The table that is `value` at every angle (today's constant `Ks`).
    #[must_use]
    pub const fn constant(value: Vec3) -> Self {
        Self {
            values: [value; TABLE_SIZE],
        }
    }

    /// The entries, entry `j` at `cos i = j / (TABLE_SIZE - 1)`.
    #[must_use]
    pub const fn values(&self) -> &[Vec3; TABLE_SIZE] {
        &self.values
    }

    /// The value at `cos_i`, linearly interpolated between the two nearest entries:
    /// `t = cos_i (TABLE_SIZE - 1)`, `v = v_j + (v_{j+1} - v_j) (t - j)`, `j = floor(t)`.
    /// `cos_i` is clamped to `[0, 1]` (NaN reads entry 0).
    #[inline]
    #[must_use]
    pub fn eval(&self, cos_i: f32) -> Vec3 {
        let last = (TABLE_SIZE - 1) as f32;
        let t = (cos_i * last).clamp(0.0, last);
        let t = if t.is_nan() { 0.0 } else { t };
        let j = (t as usize).min(TABLE_SIZE - 2);
        let f = t - j as f32;
        self.values[j] + (self.values[j + 1] - self.values[j]) * f
    }

    /// The specular product of an interface and a light, per sRGB channel:
    /// `P_c(cos i) = k sum_lambda w(i, lambda) L(lambda) cbar_c(lambda)`, with `cbar_c` channel `c`'s
    /// matching function (`M^-1 (x, y, z)`) and `k` the D65 normalisation of
    /// [`super::color::to_xyz`]. The spectral mode multiplies it by the specular term `cos^n(phi)`
    /// (and the attenuation) in place of `Il Ks`.
    #[must_use]
    pub fn specular(interface: &Interface, light: &Spectrum) -> Self {
        Self::from_fn(|cos_i| product_to_srgb(&interface.reflectance(cos_i), light))
    }

    /// The `rgb` mode's `w(cos i)` per channel: [`ChannelTable::specular`] under D65 with `Y = 1`,
    /// `w_c(cos i) = sum_lambda w(i, lambda) D65(lambda) cbar_c(lambda) / sum_lambda D65(lambda) cbar_c(lambda)`
    /// (the denominator is 1 in every channel, D65 being the sRGB white). It takes `Ks`'s place.
    #[must_use]
    pub fn ratio(interface: &Interface) -> Self {
        let d65 = cie::d65();
        let white = spectrum_to_srgb(&d65);
        Self::from_fn(|cos_i| product_to_srgb(&interface.reflectance(cos_i), &d65) / white)
    }
}

#[cfg(test)]
mod tests {
    use super::super::metal::Metal;
    use super::*;

    #[test]
    fn lookups_interpolate_between_entries_and_clamp() {
        let table = ChannelTable::from_fn(|c| DVec3::new(c, c * c, 1.0));
        assert_eq!(table.eval(1.0), Vec3::new(1.0, 1.0, 1.0));
        assert_eq!(table.eval(0.0), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(table.eval(2.0), table.eval(1.0));
        assert_eq!(table.eval(-1.0), table.eval(0.0));
        assert_eq!(table.eval(f32::NAN), table.eval(0.0));
        // Linear in cos i is exact; c^2 halfway between entries 16 and 17 is their mean.
        let mid = 16.5 / 32.0;
        let v = table.eval(mid);
        assert!((v.x - mid).abs() < 1e-6);
        let (a, b) = (16.0f32 / 32.0, 17.0f32 / 32.0);
        assert!((v.y - f32::midpoint(a * a, b * b)).abs() < 1e-6);
        assert_eq!(ChannelTable::constant(Vec3::ONE).eval(0.3), Vec3::ONE);
    }

    #[test]
    fn gold_ratio_is_its_colour_at_normal_incidence_and_white_at_grazing() {
        let gold = ChannelTable::ratio(&Interface::Conductor(Metal::Au));
        let f0 = gold.eval(1.0);
        assert!(
            (f0 - Vec3::new(1.0376, 0.7284, 0.3646)).abs().max_element() < 1e-3,
            "{f0}"
        );
        assert!((gold.eval(0.0) - Vec3::ONE).abs().max_element() < 1e-3);
        // Blue rises monotonically towards grazing incidence.
        let blues: Vec<f32> = gold.values().iter().map(|v| v.z).collect();
        assert!(blues.windows(2).all(|w| w[0] >= w[1]), "{blues:?}");
    }

    #[test]
    fn the_table_follows_the_exact_curve_between_its_entries() {
        // Half-way between entries, where linear interpolation errs most, against the exact
        // per-channel integral; the error is largest near grazing incidence.
        for metal in Metal::ALL {
            let interface = Interface::Conductor(metal);
            let table = ChannelTable::ratio(&interface);
            let d65 = cie::d65();
            for j in 0..TABLE_SIZE - 1 {
                let c = (j as f64 + 0.5) / (TABLE_SIZE - 1) as f64;
                let exact = product_to_srgb(&interface.reflectance(c), &d65).as_vec3();
                let error = (table.eval(c as f32) - exact).abs().max_element();
                assert!(error < 5e-3, "{metal:?} at cos i = {c}: {error}");
            }
        }
    }

    #[test]
    fn a_grey_dielectric_under_a_grey_light_is_grey() {
        // Glass (n = 1.5) under D65 scaled by 2: 2 * 0.04 in every channel at normal incidence.
        let table = ChannelTable::specular(&Interface::Dielectric { n: 1.5 }, &(cie::d65() * 2.0));
        let v = table.eval(1.0);
        assert!((v - Vec3::splat(0.08)).abs().max_element() < 1e-6, "{v}");
        // Under illuminant A the same glass reflects A's colour: red above blue.
        let under_a =
            ChannelTable::specular(&Interface::Dielectric { n: 1.5 }, &cie::illuminant_a());
        assert!(under_a.eval(1.0).x > under_a.eval(1.0).z);
    }
}
