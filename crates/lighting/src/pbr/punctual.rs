//! KHR_lights_punctual lights in their photometric units, and the PBR material lit by them.
//!
//! A point or spot light of luminous intensity `I` (candela) gives the illuminance
//! `E = I / d^2` (lux) on a surface facing it at distance `d`; a directional light gives its
//! `intensity` in lux directly. The reflected radiance is `L_o = sum f(N, V, L) E cos(theta_L)`,
//! in the same photometric scale: the image's values are what a viewer shows at exposure 0.

use glam::Vec3;

use super::{PbrMaterial, SmithForm};
use crate::{Incidence, LightingError, check_non_negative, check_scalar};

/// The kind of a punctual light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PunctualKind {
    /// Shines in every direction from `position`.
    Point,
    /// Parallel light along `direction`, no falloff.
    Directional,
    /// A cone about `direction`; angles in radians from the axis.
    Spot {
        /// Full intensity inside this angle.
        inner_cone: f32,
        /// No light outside this angle (at most `pi / 2`).
        outer_cone: f32,
    },
}

/// A KHR_lights_punctual light in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PunctualLight {
    /// Point, directional or spot.
    pub kind: PunctualKind,
    /// Linear RGB colour.
    pub color: Vec3,
    /// Candela (point, spot) or lux (directional).
    pub intensity: f32,
    /// Distance beyond which the light is zero (`None`: infinite).
    pub range: Option<f32>,
    /// Position (unused for directional lights).
    pub position: Vec3,
    /// Unit vector the light travels along (unused for point lights).
    pub direction: Vec3,
}

impl PunctualLight {
    /// Checks colour, intensity, range, position, direction and cone angles.
    pub fn validate(&self) -> Result<(), LightingError> {
        check_non_negative("color", self.color)?;
        check_scalar("intensity", self.intensity)?;
        if let Some(range) = self.range {
            check_scalar("range", range)?;
        }
        for value in self.position.to_array() {
            if !value.is_finite() {
                return Err(LightingError::NotFinite {
                    field: "position",
                    value,
                });
            }
        }
        if !self.direction.is_finite() {
            return Err(LightingError::NotFinite {
                field: "direction",
                value: self.direction.length(),
            });
        }
        if self.kind != PunctualKind::Point && self.direction.length_squared() == 0.0 {
            return Err(LightingError::ZeroDirection { field: "direction" });
        }
        if let PunctualKind::Spot {
            inner_cone,
            outer_cone,
        } = self.kind
        {
            check_scalar("spot.innerConeAngle", inner_cone)?;
            check_scalar("spot.outerConeAngle", outer_cone)?;
        }
        Ok(())
    }

    /// The light arriving at `p`: `L`, the distance and the illuminance `E` on a surface facing
    /// the light, per channel (in [`Incidence::radiance`]):
    ///
    /// - directional: `L = -direction`, `E = color intensity`;
    /// - point: `E = color intensity window(d) / d^2` ([`range_window`]);
    /// - spot: the point's `E` times [`spot_attenuation`].
    ///
    /// `None` where nothing arrives: beyond `range`, outside the outer cone, or at the light's
    /// position (`d = 0`, where `L` is undefined).
    #[inline]
    #[must_use]
    pub fn incidence(&self, p: Vec3) -> Option<Incidence> {
        let color = self.color * self.intensity;
        if self.kind == PunctualKind::Directional {
            return Some(Incidence {
                l: -self.direction,
                distance: f32::INFINITY,
                radiance: color,
            });
        }
        let to_light = self.position - p;
        let d2 = to_light.length_squared();
        let distance = d2.sqrt();
        if !(distance > 0.0 && distance.is_finite()) {
            return None;
        }
        let l = to_light / distance;
        let window = range_window(distance, self.range);
        if window <= 0.0 {
            return None;
        }
        let mut falloff = window / d2;
        if let PunctualKind::Spot {
            inner_cone,
            outer_cone,
        } = self.kind
        {
            let cone = spot_attenuation(self.direction.dot(-l), inner_cone, outer_cone);
            if cone <= 0.0 {
                return None;
            }
            falloff *= cone;
        }
        Some(Incidence {
            l,
            distance,
            radiance: color * falloff,
        })
    }
}

/// The `range` window of KHR_lights_punctual's recommended attenuation
/// `max(min(1 - (d / range)^4, 1), 0) / d^2` (the extension's README, "Range Property"):
/// the factor that multiplies `1 / d^2`. 1 without a range (the pure inverse square law), 0 at
/// and beyond it.
#[inline]
#[must_use]
pub fn range_window(distance: f32, range: Option<f32>) -> f32 {
    match range {
        Some(range) if range > 0.0 => {
            let x = distance / range;
            let x2 = x * x;
            (1.0 - x2 * x2).clamp(0.0, 1.0)
        }
        _ => 1.0,
    }
}

/// The spot's angular attenuation, as the KHR_lights_punctual README's reference code writes
/// it ("Inner and Outer Cone Angles"):
///
/// `scale = 1 / max(0.001, cos(inner) - cos(outer))`, `offset = -cos(outer) scale`,
/// `t = saturate(cd scale + offset)`, attenuation `t^2`,
///
/// where `cd` is the cosine of the angle between the spot's axis and the direction to the point.
#[inline]
#[must_use]
pub fn spot_attenuation(cos_angle: f32, inner_cone: f32, outer_cone: f32) -> f32 {
    let cos_outer = outer_cone.cos();
    let scale = 1.0 / (inner_cone.cos() - cos_outer).max(0.001);
    let t = (cos_angle * scale - cos_outer * scale).clamp(0.0, 1.0);
    t * t
}

/// The material lit by punctual lights at `p` with unit normal `n`, seen from `eye`:
///
/// `L_o = sum_i f(N, V, L_i) E_i max(N.L_i, 0)`
///
/// with `E_i` from [`PunctualLight::incidence`]. Light `i` counts only where
/// `visible(i, &incidence)` holds (the hook for shadow rays). Emission and the environment are
/// added by the caller.
#[inline]
#[must_use]
pub fn shade_punctual(
    material: &PbrMaterial,
    form: SmithForm,
    lights: &[PunctualLight],
    p: Vec3,
    n: Vec3,
    eye: Vec3,
    mut visible: impl FnMut(usize, &Incidence) -> bool,
) -> Vec3 {
    let v = (eye - p).normalize_or(n);
    let mut radiance = Vec3::ZERO;
    for (i, light) in lights.iter().enumerate() {
        let Some(incidence) = light.incidence(p) else {
            continue;
        };
        let n_dot_l = n.dot(incidence.l);
        if n_dot_l <= 0.0 || !visible(i, &incidence) {
            continue;
        }
        radiance += material.eval(form, n, v, incidence.l) * incidence.radiance * n_dot_l;
    }
    radiance
}
