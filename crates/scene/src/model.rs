//! Model files shown without a scene: automatic framing, the light rig, and the mapping of a
//! file's cameras and KHR_lights_punctual lights.

use glam::{Mat4, Vec3};
use illum_lighting::{Attenuation, Light};
use illum_mesh::{Aabb, ModelCamera, ModelLight, ModelLightKind};

use crate::spec::CameraSpec;

/// The ambient intensity `Ia` of a scene built from a model file (0.15 grey): with the rig's key
/// (0.75) and fill (0.25) a white diffuse surface facing both stays near 1.
pub const MODEL_AMBIENT: Vec3 = Vec3::splat(0.15);

/// One light of the default rig, given in the camera's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigLight {
    /// `key`, `fill` or `rim`.
    pub name: &'static str,
    /// Towards the light (normalized when used) in camera coordinates: x right, y up, z back
    /// towards the eye. The light travels the opposite way.
    pub toward: Vec3,
    /// Grey `Il`.
    pub intensity: f32,
}

/// The key/fill/rim rig of model scenes: directional lights fixed to the camera, so any camera
/// (automatic or from the file) sees the model lit the same way.
pub const RIG: [RigLight; 3] = [
    // Key: upper left, in front, about 35 degrees above and 35 to the side.
    RigLight {
        name: "key",
        toward: Vec3::new(-1.0, 1.0, 1.5),
        intensity: 0.75,
    },
    // Fill: right, near eye level, softening the key's shadow side.
    RigLight {
        name: "fill",
        toward: Vec3::new(1.0, 0.25, 1.0),
        intensity: 0.25,
    },
    // Rim: above and behind, lighting silhouettes the camera sees edge-on.
    RigLight {
        name: "rim",
        toward: Vec3::new(0.25, 1.0, -1.5),
        intensity: 0.4,
    },
];

/// The rig's lights for a camera looking from `eye` at `target` with up hint `up`.
pub(crate) fn rig_lights(eye: Vec3, target: Vec3, up: Vec3) -> Vec<(String, Light)> {
    let back = (eye - target).normalize_or(Vec3::Z);
    let right = up.cross(back).normalize_or(Vec3::X);
    let up = back.cross(right);
    RIG.iter()
        .map(|r| {
            let toward = (r.toward.x * right + r.toward.y * up + r.toward.z * back).normalize();
            (
                format!("rig {}", r.name),
                Light::directional(-toward, Vec3::splat(r.intensity)),
            )
        })
        .collect()
}

/// A KHR_lights_punctual light, moved by the object's matrix `m`, before [`expose_file_lights`].
///
/// One lux or candela is one unit of `Il`: directional `Il = color * intensity` (lux), point
/// and spot `Il = color * intensity` (candela) with the inverse-square attenuation `p = 2, K = 0`,
/// so that the illuminance at distance d is `I / d^2` as in the extension. Spots use the outer
/// cone as the cutoff and Warn's exponent [`spot_exponent`] for the inner-to-outer fall-off;
/// `range` is ignored (the extension only recommends it as a hint for culling).
pub(crate) fn file_light(l: &ModelLight, m: Mat4) -> Option<Light> {
    let il = Vec3::from_array(l.color) * l.intensity;
    let il = if il.is_finite() {
        il.max(Vec3::ZERO)
    } else {
        return None;
    };
    let position = m.transform_point3(l.position);
    let direction = m.transform_vector3(l.direction).try_normalize()?;
    let inverse_square = Attenuation { p: 2.0, k: 0.0 };
    Some(match l.kind {
        ModelLightKind::Point => Light::point(position, il).with_attenuation(inverse_square),
        ModelLightKind::Directional => Light::directional(direction, il),
        ModelLightKind::Spot {
            inner_cone,
            outer_cone,
        } => Light::spot(
            position,
            direction,
            il,
            outer_cone.to_degrees().clamp(0.0, 90.0),
            spot_exponent(inner_cone, outer_cone),
        )
        .with_attenuation(inverse_square),
    })
}

/// Warn's exponent `e` for a KHR spot with cone angles `inner <= outer` (radians): the
/// extension's fall-off goes from 1 at the inner cone to 0 at the outer one, so half of it is
/// reached at about `a_h = (inner + outer) / 2`; `cos(a_h)^e = 1/2` gives
/// `e = ln(1/2) / ln(cos a_h)`, at most 1000 (and 0 when `a_h` is 0). Inside the inner cone
/// Warn's factor is then between `2^-(inner/a_h)^2` and 1 instead of exactly 1.
pub(crate) fn spot_exponent(inner: f32, outer: f32) -> f32 {
    let outer = if outer.is_finite() {
        outer.clamp(0.0, std::f32::consts::FRAC_PI_2)
    } else {
        0.0
    };
    let inner = if inner.is_finite() {
        inner.clamp(0.0, outer)
    } else {
        0.0
    };
    let c = ((inner + outer) * 0.5).cos();
    if c >= 1.0 || c <= 0.0 {
        return 0.0;
    }
    (0.5f32.ln() / c.ln()).min(1000.0)
}

/// The one factor `k` applied to every file light: `k = 1 / max_l E_l`, where `E_l` is the
/// largest channel of light l's illuminance at the centre `c` of the model's bounds (radius
/// `r`): `Il` for a directional light, `Il / max(d, r/4)^2` for point and spot lights at
/// distance d (spot cones ignored). Files give physical units (lux, candela) whose scale has
/// nothing to do with the lecture's `Il ~ 1`: a 15 cd bulb 10 cm from the surface gives 1500.
/// The factor is an automatic exposure: the ratios between the file's lights are kept and the
/// brightest reaches the model's centre with 1. Non-finite or zero totals leave the lights as
/// they are. Returns `k`.
pub(crate) fn expose_file_lights(lights: &mut [Light], bounds: &Aabb) -> f32 {
    let (c, r) = bounding_sphere(bounds);
    let floor = (0.25 * r) * (0.25 * r);
    let e = lights
        .iter()
        .map(|l| match l {
            Light::Directional { intensity, .. } => intensity.max_element(),
            Light::Point {
                position,
                intensity,
                ..
            }
            | Light::Spot {
                position,
                intensity,
                ..
            } => intensity.max_element() / position.distance_squared(c).max(floor),
        })
        .fold(0.0f32, f32::max);
    if !(e.is_finite() && e > 0.0) {
        return 1.0;
    }
    let k = 1.0 / e;
    for l in lights {
        match l {
            Light::Directional { intensity, .. }
            | Light::Point { intensity, .. }
            | Light::Spot { intensity, .. } => *intensity *= k,
        }
    }
    k
}

/// The bounding sphere of `bounds`: its centre and half its diagonal (1 for empty or point bounds).
fn bounding_sphere(bounds: &Aabb) -> (Vec3, f32) {
    let (min, max) = (bounds.min, bounds.max);
    if !(min.is_finite() && max.is_finite()) || min.cmpgt(max).any() {
        return (Vec3::ZERO, 1.0);
    }
    let centre = (min + max) * 0.5;
    let r = (max - min).length() * 0.5;
    (centre, if r > 0.0 { r } else { 1.0 })
}

/// Azimuth of the automatic camera: this many degrees from +Z towards +X, about the up axis.
pub const VIEW_AZIMUTH_DEG: f32 = 30.0;
/// Elevation of the automatic camera above the horizontal plane, in degrees.
pub const VIEW_ELEVATION_DEG: f32 = 20.0;
/// Fraction of each half field of view left empty around the model.
const FRAME_MARGIN: f32 = 0.08;

/// The automatic camera: a slightly elevated three-quarter view, looking at the centre `c` of
/// `bounds` along `-b` with `b = (sin az cos el, sin el, cos az cos el)` (az =
/// [`VIEW_AZIMUTH_DEG`], el = [`VIEW_ELEVATION_DEG`]), a view that shows three sides of a box
/// and reads depth better than a head-on one.
///
/// The distance is the smallest at which every point fits inside the field of view shrunk by
/// [`FRAME_MARGIN`]: in the camera frame `(x, y, z) = ((p - c).r, (p - c).u, (p - c).b)`, a point
/// is at depth `d - z` and fits when `|x| <= (d - z) t_x` and `|y| <= (d - z) t_y`, so
/// `d = max_p (z + max(|x| / t_x, |y| / t_y))` with `t = (1 - margin) tan(fov / 2)`. This frames
/// the geometry itself, whatever its size or position (a far-off or tiny model fills the frame
/// as a unit one does); without points the bounding sphere is framed instead. `near` is half the
/// distance to the nearest point (at least `d / 1000`), `far` twice the farthest.
pub(crate) fn frame_points<'p>(
    bounds: &Aabb,
    points: impl Iterator<Item = &'p Vec3>,
    aspect: f32,
    fov_y_deg: f32,
) -> CameraSpec {
    let (centre, r) = bounding_sphere(bounds);
    let (az, el) = (
        VIEW_AZIMUTH_DEG.to_radians(),
        VIEW_ELEVATION_DEG.to_radians(),
    );
    let back = Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos());
    let right = Vec3::Y.cross(back).normalize();
    let up = back.cross(right);
    let half_y = (fov_y_deg * 0.5).to_radians();
    let ty = (1.0 - FRAME_MARGIN) * half_y.tan();
    let tx = (1.0 - FRAME_MARGIN) * aspect * half_y.tan();
    let (mut d, mut z_min, mut z_max) = (f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
    for p in points {
        let q = *p - centre;
        let (x, y, z) = (q.dot(right), q.dot(up), q.dot(back));
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            continue;
        }
        d = d.max(z + (x.abs() / tx).max(y.abs() / ty));
        z_min = z_min.min(z);
        z_max = z_max.max(z);
    }
    if !(d.is_finite() && d > z_max) {
        // No points (or all on the axis): the bounding sphere, as wide as the narrower view.
        let half_x = (aspect * half_y.tan()).atan();
        d = r / half_y.min(half_x).sin();
        (z_min, z_max) = (-r, r);
    }
    let near = ((d - z_max) * 0.5).max(d * 1e-3);
    CameraSpec {
        eye: centre + back * d,
        target: centre,
        up: Vec3::Y,
        fov_y: fov_y_deg,
        near,
        far: ((d - z_min) * 2.0).max(near * 2.0),
    }
}

/// A camera of the file, moved by the object's matrix `m`; a missing or infinite `zfar` becomes
/// twice the distance to the farthest corner of `bounds`.
pub(crate) fn file_camera(c: &ModelCamera, m: Mat4, bounds: &Aabb) -> CameraSpec {
    let eye = m.transform_point3(c.eye);
    let forward = m.transform_vector3(c.forward).normalize_or(Vec3::NEG_Z);
    let up = m.transform_vector3(c.up).normalize_or(Vec3::Y);
    let (centre, r) = bounding_sphere(bounds);
    let reach = (eye.distance(centre) + r) * 2.0;
    let near = if c.znear.is_finite() && c.znear > 0.0 {
        c.znear
    } else {
        reach * 1e-4
    };
    let far = match c.zfar {
        Some(f) if f.is_finite() && f > near => f,
        _ => reach.max(near * 2.0),
    };
    CameraSpec {
        eye,
        target: eye + forward,
        up,
        fov_y: c.yfov_deg,
        near,
        far,
    }
}
