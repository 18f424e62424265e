//! glTF's per-sample material maps: emission and metallic-roughness, and the mapping of
//! metallic-roughness parameters onto the lecture's coefficients.

use glam::{Vec2, Vec3, Vec4};
use illum_lighting::Material;

use crate::{Surface, Texture};

/// The smallest and largest GGX alpha used for the exponent: alpha = 0.02 gives n = 4998, and
/// alpha = 1 would give n = 0, a constant `spec = 1`, so n is also kept at 1 or more.
const ALPHA_RANGE: (f32, f32) = (0.02, 1.0);

/// A glTF metallic-roughness material as Phong coefficients.
///
/// `Kd = (1 - m) C`, `Ks = 0.04 (1 - m) + m C`, `Ka = C`, `n = max(2 / alpha^2 - 2, 1)`
/// with `alpha = clamp(r^2, 0.02, 1)`, where `C` is the base colour, `m` metallic and `r`
/// roughness. Dielectrics reflect 4% at normal incidence (F0 of an index of 1.5) and metals
/// tint their reflection with the base colour and have no diffuse term; `2 / alpha^2 - 2` is
/// the Phong exponent whose lobe matches a Beckmann/GGX lobe of width alpha (Walter et al.
/// 2007). alpha is kept at least 0.02 so that smooth surfaces keep a visible highlight.
///
/// The ambient term `Ka Ia` stands for light arriving from everywhere: a dielectric reflects
/// it diffusely (`Kd = C`), a metal mirrors it tinted by its colour (`m C`, the uniform
/// surround seen in a mirror), so `Ka = (1 - m) C + m C = C` (a dielectric's 4% specular
/// part is left out, so that an unlit textured surface shows its texture exactly). With
/// `Ka = Kd` a metal (`Kd = 0`) would be black wherever no light's highlight falls.
///
/// Inputs from files may be anything: negative or non-finite channels of `C` become 0, `m` is
/// clamped to `[0, 1]` (non-finite: 1, glTF's default), a non-finite `r` is 1.
///
/// ```
/// use glam::Vec3;
/// use illum_raster::metallic_roughness;
///
/// let m = metallic_roughness(Vec3::new(1.0, 0.5, 0.0), 0.5, 0.5);
/// assert_eq!(m.kd, Vec3::new(0.5, 0.25, 0.0));
/// assert_eq!(m.ka, Vec3::new(1.0, 0.5, 0.0));
/// assert!(m.ks.abs_diff_eq(Vec3::new(0.52, 0.27, 0.02), 1e-6));
/// assert_eq!(m.n, 30.0); // alpha = 0.25
/// ```
#[must_use]
pub fn metallic_roughness(base: Vec3, metallic: f32, roughness: f32) -> Material {
    let c = Vec3::select(base.is_finite_mask(), base.max(Vec3::ZERO), Vec3::ZERO);
    let m = if metallic.is_finite() {
        metallic.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let kd = c * (1.0 - m);
    let ks = Vec3::splat(0.04 * (1.0 - m)) + c * m;
    Material::new(c, kd, ks, phong_exponent(roughness))
}

/// `n = max(2 / alpha^2 - 2, 1)`, `alpha = clamp(roughness^2, 0.02, 1)`.
fn phong_exponent(roughness: f32) -> f32 {
    let r = if roughness.is_finite() {
        roughness
    } else {
        1.0
    };
    let alpha = (r * r).clamp(ALPHA_RANGE.0, ALPHA_RANGE.1);
    (2.0 / (alpha * alpha) - 2.0).max(1.0)
}

/// A material's metallic-roughness texture and the glTF factors it multiplies
/// (for [`Surface::metal_rough`]).
///
/// At a Phong sample with texel `T` (linear: a data texture, see
/// [`Texture::from_linear_data`]), the material is
/// [`metallic_roughness`]`(base_color t, metallic T_b, roughness T_g)`, `t` the product of the
/// vertex colour and the diffuse texture's RGB (each 1 when absent).
#[derive(Clone, Copy, Debug)]
pub struct MetalRough<'a> {
    /// The map: blue = metallic, green = roughness (glTF `metallicRoughnessTexture`).
    pub texture: &'a Texture,
    /// `baseColorFactor` (RGB, linear).
    pub base_color: Vec3,
    /// `metallicFactor`.
    pub metallic: f32,
    /// `roughnessFactor`.
    pub roughness: f32,
}

impl MetalRough<'_> {
    /// The material at a sample whose base colour is tinted by `tint`, the texture read at
    /// `(uv, d uv / dx, d uv / dy)`.
    #[inline]
    pub(crate) fn at(&self, tint: Vec3, (uv, dx, dy): (Vec2, Vec2, Vec2)) -> Material {
        self.with_texel(tint, self.texture.sample(uv, dx, dy))
    }

    /// [`MetalRough::at`] with the texel `t` already read.
    #[inline]
    pub(crate) fn with_texel(&self, tint: Vec3, t: Vec4) -> Material {
        metallic_roughness(
            self.base_color * tint,
            self.metallic * t.z,
            self.roughness * t.y,
        )
    }
}

impl<'a> Surface<'a> {
    /// Whether material `mat` has an emission or a metallic-roughness map, which the samples
    /// of its triangles evaluate one by one.
    #[inline]
    pub(crate) fn has_maps(&self, mat: usize) -> bool {
        self.emissive.get(mat).is_some_and(|e| *e != Vec3::ZERO)
            || self.metal_rough.get(mat).is_some_and(Option::is_some)
    }

    /// Whether the maps of material `mat` need texture coordinates.
    #[inline]
    pub(crate) fn maps_need_uvs(&self, mat: usize) -> bool {
        self.emissive_textures.get(mat).is_some_and(Option::is_some)
            || self.metal_rough.get(mat).is_some_and(Option::is_some)
    }

    /// The emissive colour `E` of material `mat` (0 without).
    #[inline]
    pub(crate) fn emissive_of(&self, mat: usize) -> Vec3 {
        self.emissive.get(mat).copied().unwrap_or(Vec3::ZERO)
    }

    /// The emission `E T_e(uv)` of material `mat` at `uvd = (uv, d uv / dx, d uv / dy)`
    /// (`T_e` = 1 without an emissive texture, `E` = 0 without an emissive colour).
    #[inline]
    pub(crate) fn emission(&self, mat: usize, uvd: impl FnOnce() -> (Vec2, Vec2, Vec2)) -> Vec3 {
        let texel = self.emission_texture(mat).map(|t| {
            let (uv, dx, dy) = uvd();
            t.sample(uv, dx, dy)
        });
        self.emission_with(mat, texel)
    }

    /// The emissive texture of material `mat` when its emission reads one: with a texture and
    /// an emissive colour that is not zero.
    #[inline]
    pub(crate) fn emission_texture(&self, mat: usize) -> Option<&'a Texture> {
        if self.emissive_of(mat) == Vec3::ZERO {
            return None;
        }
        self.emissive_textures.get(mat).copied().flatten()
    }

    /// [`Surface::emission`] with the texel of [`Surface::emission_texture`] already read.
    #[inline]
    pub(crate) fn emission_with(&self, mat: usize, texel: Option<Vec4>) -> Vec3 {
        let e = self.emissive_of(mat);
        texel.map_or(e, |t| e * t.truncate())
    }

    /// The metallic-roughness map of material `mat`, if any.
    #[inline]
    pub(crate) fn metal_rough_of(&self, mat: usize) -> Option<MetalRough<'a>> {
        self.metal_rough.get(mat).copied().flatten()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_and_metal_ends_of_the_mapping() {
        let c = Vec3::new(0.8, 0.4, 0.2);
        let d = metallic_roughness(c, 0.0, 1.0);
        assert_eq!((d.ka, d.kd, d.ks, d.n), (c, c, Vec3::splat(0.04), 1.0));
        let m = metallic_roughness(c, 1.0, 0.0);
        assert_eq!((m.ka, m.kd, m.ks), (c, Vec3::ZERO, c));
        // alpha = 0.02: n = 2 / 0.0004 - 2.
        assert!((m.n - 4998.0).abs() < 0.1, "{}", m.n);
    }

    #[test]
    fn bad_inputs_are_sanitized() {
        let m = metallic_roughness(Vec3::new(f32::NAN, -1.0, 0.5), f32::NAN, f32::INFINITY);
        // Non-finite metallic is glTF's default 1: a metal of colour (0, 0, 0.5).
        assert_eq!((m.kd, m.ks), (Vec3::ZERO, Vec3::new(0.0, 0.0, 0.5)));
        assert_eq!(m.n, 1.0);
        let m = metallic_roughness(Vec3::ONE, 2.0, 0.5);
        assert_eq!((m.kd, m.ks), (Vec3::ZERO, Vec3::ONE));
    }
}
