//! The built-in environments: a uniform surround, a studio of soft boxes and a clear sky.

use std::f32::consts::PI;

use glam::Vec3;

use super::RadianceMap;
use crate::LightingError;

/// The side of the generated maps: `512 x 256` texels (0.7 degrees each).
const WIDTH: u32 = 512;
const HEIGHT: u32 = 256;

/// A uniform surround of radiance `radiance` (an `8 x 4` map): the lecture's `Ia`.
pub fn uniform(radiance: Vec3) -> Result<RadianceMap, LightingError> {
    RadianceMap::uniform(radiance)
}

/// A soft box: a rectangle of constant radiance seen at `centre`, `half_width` by `half_height`
/// radians across (measured along the box's horizontal and vertical axes), its edges softened
/// over `soft` radians by a smoothstep.
struct SoftBox {
    centre: Vec3,
    half_width: f32,
    half_height: f32,
    soft: f32,
    radiance: Vec3,
}

impl SoftBox {
    fn at(&self, d: Vec3) -> Vec3 {
        let c = self.centre;
        let cos = d.dot(c);
        if cos <= 0.0 {
            return Vec3::ZERO;
        }
        // Gnomonic (tangent-plane) coordinates of d around the box's centre.
        let right = Vec3::Y.cross(c).try_normalize().unwrap_or(Vec3::X);
        let up = c.cross(right);
        let (x, y) = (d.dot(right) / cos, d.dot(up) / cos);
        let edge = |t: f32, half: f32| {
            let e = ((half.tan() - t.abs()) / self.soft + 0.5).clamp(0.0, 1.0);
            e * e * (3.0 - 2.0 * e)
        };
        self.radiance * edge(x, self.half_width) * edge(y, self.half_height)
    }
}

/// A neutral photographic studio (`512 x 256`): a grey surround of radiance 0.25 above a
/// darker floor of 0.1 (blended over 5 degrees at the horizon), lit by three soft boxes: a
/// large key light of radiance 6 high on the front left (seen from a camera on `+Z` looking at
/// the origin), a fill of 2 on the right and a strip of 4 overhead behind the object. The
/// values are this project's choice, not a measured room.
pub fn studio() -> Result<RadianceMap, LightingError> {
    let boxes = [
        SoftBox {
            centre: Vec3::new(-0.55, 0.55, 0.63).normalize(),
            half_width: 0.32,
            half_height: 0.26,
            soft: 0.08,
            radiance: Vec3::splat(6.0),
        },
        SoftBox {
            centre: Vec3::new(0.85, 0.2, 0.5).normalize(),
            half_width: 0.22,
            half_height: 0.3,
            soft: 0.1,
            radiance: Vec3::splat(2.0),
        },
        SoftBox {
            centre: Vec3::new(0.0, 0.8, -0.6).normalize(),
            half_width: 0.5,
            half_height: 0.08,
            soft: 0.04,
            radiance: Vec3::splat(4.0),
        },
    ];
    RadianceMap::from_fn(WIDTH, HEIGHT, |d| {
        let t = (d.y / (5.0f32.to_radians().sin()) * 0.5 + 0.5).clamp(0.0, 1.0);
        let surround = Vec3::splat(0.1 + (0.25 - 0.1) * t);
        boxes.iter().fold(surround, |l, b| l.max(b.at(d)))
    })
}

/// The CIE standard clear sky (CIE S 011/E:2003, sky type 12; Kittler's 1967 clear sky) for a
/// sun at `sun` (unit, above the horizon), relative to the zenith luminance:
///
/// `L(gamma, theta) / L_z = f(gamma) phi(theta) / (f(Z_s) phi(0))`,
/// `phi(theta) = 1 - exp(-0.32 / cos theta)`,
/// `f(gamma) = 0.91 + 10 exp(-3 gamma) + 0.45 cos^2 gamma`,
///
/// with `theta` the zenith angle of the direction, `gamma` its angle to the sun and `Z_s` the
/// sun's zenith angle.
#[must_use]
pub fn cie_clear_sky(d: Vec3, sun: Vec3) -> f32 {
    let phi = |cos_theta: f32| 1.0 - (-0.32 / cos_theta.max(1e-3)).exp();
    let f = |gamma: f32| 0.91 + 10.0 * (-3.0 * gamma).exp() + 0.45 * gamma.cos().powi(2);
    let gamma = d.dot(sun).clamp(-1.0, 1.0).acos();
    let zs = sun.y.clamp(-1.0, 1.0).acos();
    f(gamma) * phi(d.y) / (f(zs) * phi(1.0))
}

/// A clear day (`512 x 256`): the [`cie_clear_sky`] luminance above the horizon, coloured by the
/// RGB `(0.45, 0.65, 1.0)` (this project's choice; the CIE model gives luminance only), with the
/// zenith at luminance 1; a sun of radiance `2000 (1.0, 0.95, 0.85)` in a disc of 1.5 degrees
/// radius (the real sun's 0.27 degrees would fall between the map's texels: its solid angle is
/// taken larger and its radiance lower, as the sky's irradiance is of the same order) at 35
/// degrees elevation; and below the horizon a grey ground of albedo 0.2 lit by sky and sun
/// (Lambertian: `L = 0.2 E_horizontal / pi`).
pub fn sky() -> Result<RadianceMap, LightingError> {
    let sun = Vec3::new(0.45, 35f32.to_radians().sin(), 0.65).normalize();
    let sun_radius = 1.5f32.to_radians();
    let sun_radiance = Vec3::new(1.0, 0.95, 0.85) * 2000.0;
    let sky_colour = Vec3::new(0.45, 0.65, 1.0);
    let above = |d: Vec3| {
        let l = sky_colour * cie_clear_sky(d, sun);
        if d.dot(sun) >= sun_radius.cos() {
            l + sun_radiance
        } else {
            l
        }
    };
    // The ground's irradiance: the sun's disc and the sky integrated over the upper hemisphere.
    let mut e_sky = Vec3::ZERO;
    let (w, h) = (WIDTH, HEIGHT);
    for j in 0..h / 2 {
        let theta = PI * (j as f32 + 0.5) / h as f32;
        let dw = (2.0 * PI / w as f32) * (PI / h as f32) * theta.sin();
        for i in 0..w {
            let d = super::texel_direction(i, j, w, h);
            e_sky += sky_colour * cie_clear_sky(d, sun) * d.y * dw;
        }
    }
    let sun_solid_angle = 2.0 * PI * (1.0 - sun_radius.cos());
    let e = e_sky + sun_radiance * sun_solid_angle * sun.y;
    let ground = e * (0.2 / PI);
    RadianceMap::from_fn(WIDTH, HEIGHT, |d| if d.y > 0.0 { above(d) } else { ground })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cie_clear_sky_is_one_at_the_zenith_and_brightest_near_the_sun() {
        let sun = Vec3::new(0.0, 0.5, 0.75f32.sqrt());
        assert!((cie_clear_sky(Vec3::Y, sun) - 1.0).abs() < 1e-6);
        // At the sun (gamma = 0, theta = 60 degrees): (0.91 + 10 + 0.45) phi(60) / (f(60) phi(0)).
        let phi = |c: f32| 1.0 - (-0.32 / c).exp();
        let f60 = 0.91 + 10.0 * (-3.0 * PI / 3.0).exp() + 0.45 * 0.25;
        let want = 11.36 * phi(0.5) / (f60 * phi(1.0));
        assert!((cie_clear_sky(sun, sun) - want).abs() < 1e-4 * want);
        let away = Vec3::new(0.0, 0.5, -0.75f32.sqrt());
        assert!(cie_clear_sky(away, sun) < cie_clear_sky(sun, sun) / 5.0);
    }

    #[test]
    fn studio_key_box_is_bright_and_the_surround_grey() {
        let map = studio().unwrap();
        let key = map.radiance(Vec3::new(-0.55, 0.55, 0.63));
        assert_eq!(key, Vec3::splat(6.0));
        assert!(
            map.radiance(Vec3::NEG_Y)
                .abs_diff_eq(Vec3::splat(0.1), 1e-6)
        );
        let behind = map.radiance(Vec3::new(0.0, 0.3, -1.0));
        assert!(behind.abs_diff_eq(Vec3::splat(0.25), 1e-6), "{behind}");
    }
}
