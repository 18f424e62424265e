//! Model files shown without a scene: material mapping, automatic framing, the light rig and
//! the mapping of KHR_lights_punctual lights.

use glam::{Mat4, Vec3};
use illum_lighting::{Attenuation, Light, Material};
use illum_mesh::{Aabb, GltfMaterial, ModelCamera, ModelLight, ModelLightKind, MtlMaterial};

use crate::spec::{CameraSpec, default_material};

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

/// An MTL material as it is: `Ka`, `Kd`, `Ks`, `Ns`; a missing statement takes the default
/// material's value (ka 0.6, kd 0.3, ks 0.2, n 20).
pub(crate) fn mtl_material(m: &MtlMaterial) -> Material {
    let d = default_material();
    let rgb = |v: Option<[f32; 3]>, d: Vec3| v.map_or(d, Vec3::from_array);
    sanitize(Material::new(
        rgb(m.ka, d.ka),
        rgb(m.kd, d.kd),
        rgb(m.ks, d.ks),
        m.ns.unwrap_or(d.n),
    ))
}

/// The smallest and largest GGX alpha used for the exponent: alpha = 0.02 gives n = 4998, and
/// alpha = 1 would give n = 0, a constant `spec = 1`, so n is also kept at 1 or more.
const ALPHA_RANGE: (f32, f32) = (0.02, 1.0);

/// A glTF metallic-roughness material as Phong coefficients.
///
/// `Kd = (1 - m) C`, `Ka = Kd`, `Ks = 0.04 (1 - m) + m C`, `n = max(2 / alpha^2 - 2, 1)` with
/// `alpha = clamp(r^2, 0.02, 1)`, where `C` is the base colour (its RGB; vertex colours multiply
/// Ka and Kd in the rasterizer), `m` metallic and `r` roughness. Dielectrics reflect 4% at normal
/// incidence (F0 of an index of 1.5) and metals tint their reflection with the base colour and
/// have no diffuse term; `2 / alpha^2 - 2` is the Phong exponent whose lobe matches a
/// Beckmann/GGX lobe of width alpha (Walter et al. 2007).
pub(crate) fn gltf_material(m: &GltfMaterial) -> Material {
    let c = Vec3::new(m.base_color[0], m.base_color[1], m.base_color[2]);
    let metallic = m.metallic.clamp(0.0, 1.0);
    let kd = c * (1.0 - metallic);
    let ks = Vec3::splat(0.04 * (1.0 - metallic)) + c * metallic;
    sanitize(Material::new(kd, kd, ks, phong_exponent(m.roughness)))
}

/// `n = max(2 / alpha^2 - 2, 1)`, `alpha = clamp(roughness^2, 0.02, 1)`.
pub(crate) fn phong_exponent(roughness: f32) -> f32 {
    let r = if roughness.is_finite() {
        roughness
    } else {
        1.0
    };
    let alpha = (r * r).clamp(ALPHA_RANGE.0, ALPHA_RANGE.1);
    (2.0 / (alpha * alpha) - 2.0).max(1.0)
}

/// Files may hold negative or NaN values; the model needs finite non-negative ones.
fn sanitize(m: Material) -> Material {
    let v = |x: Vec3| {
        Vec3::new(
            if x.x.is_finite() { x.x.max(0.0) } else { 0.0 },
            if x.y.is_finite() { x.y.max(0.0) } else { 0.0 },
            if x.z.is_finite() { x.z.max(0.0) } else { 0.0 },
        )
    };
    let n = if m.n.is_finite() { m.n.max(0.0) } else { 0.0 };
    Material::new(v(m.ka), v(m.kd), v(m.ks), n)
}

/// A KHR_lights_punctual light, moved by the object's matrix `m`.
///
/// One lux or candela is one unit of `Il`: directional `Il = color * intensity` (lux), point
/// and spot `Il = color * intensity` (candela) with the inverse-square attenuation `p = 2, K = 0`,
/// so that the illuminance at distance d is `I / d^2` as in the extension. Spots use the outer
/// cone as the cutoff and exponent 0 (a hard edge); `range` is ignored.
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
        ModelLightKind::Spot { outer_cone, .. } => Light::spot(
            position,
            direction,
            il,
            outer_cone.to_degrees().clamp(0.0, 90.0),
            0.0,
        )
        .with_attenuation(inverse_square),
    })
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

/// The automatic camera: from +Z of the bounds' centre, at the distance where the bounding
/// sphere of radius r just fits the narrower of the two fields of view:
/// `d = r / sin(min(fov_y, fov_x) / 2)` with `tan(fov_x / 2) = aspect tan(fov_y / 2)`;
/// `near = (d - r) / 2`, `far = 2 (d + r)`.
pub(crate) fn frame_bounds(bounds: &Aabb, aspect: f32, fov_y_deg: f32) -> CameraSpec {
    let (centre, r) = bounding_sphere(bounds);
    let half_y = (fov_y_deg * 0.5).to_radians();
    let half_x = (aspect * half_y.tan()).atan();
    let d = r / half_y.min(half_x).sin();
    CameraSpec {
        eye: centre + Vec3::new(0.0, 0.0, d),
        target: centre,
        up: Vec3::Y,
        fov_y: fov_y_deg,
        near: (d - r) * 0.5,
        far: (d + r) * 2.0,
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
