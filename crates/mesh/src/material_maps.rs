//! The glTF texture slots beyond colour: normal and occlusion maps with their factors, and the
//! KHR_texture_transform of any texture.

use glam::{Mat3, Vec2};

use crate::TextureRef;

/// KHR_texture_transform: an affine map applied to a texture's coordinates before sampling.
///
/// The identity is `offset = (0, 0)`, `rotation = 0`, `scale = (1, 1)`. The extension's
/// `texCoord` override is applied when loading: [`TextureRef::tex_coord`] is already the set to
/// use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    /// `offset`, in units of the texture's size.
    pub offset: Vec2,
    /// `rotation` in radians, counter-clockwise in UV space (v down, so the image turns
    /// clockwise on screen).
    pub rotation: f32,
    /// `scale`.
    pub scale: Vec2,
}

impl Default for TextureTransform {
    fn default() -> Self {
        Self {
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
        }
    }
}

impl TextureTransform {
    /// The 3x3 matrix `T R S` of the extension (README, "Overview"), with
    ///
    /// ```text
    /// T = [1 0 offset.x; 0 1 offset.y; 0 0 1]
    /// R = [cos r  sin r  0; -sin r  cos r  0; 0 0 1]
    /// S = [scale.x 0 0; 0 scale.y 0; 0 0 1]
    /// ```
    ///
    /// (rows). `R` is the rotation under which the README's example (offset `[0, 1]`, rotation
    /// `pi / 2`, scale `[0.5, 0.5]`) "utilizes only the lower left quadrant of the source image,
    /// rotated clockwise 90 degrees"; the README's GLSL spells the transpose, which maps that
    /// example outside the image, and the viewers (three.js, the Khronos sample viewer) use this one.
    #[must_use]
    pub fn matrix(&self) -> Mat3 {
        let (s, c) = self.rotation.sin_cos();
        let t = Mat3::from_translation(self.offset);
        // Columns of R: (cos, -sin) and (sin, cos).
        let r = Mat3::from_cols_array(&[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]);
        t * r * Mat3::from_scale(self.scale)
    }

    /// `uv' = (T R S (uv, 1)).xy`.
    #[inline]
    #[must_use]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        self.matrix().transform_point2(uv)
    }

    /// Whether this is the identity (the transform may then be skipped).
    #[must_use]
    pub fn is_identity(&self) -> bool {
        *self == Self::default()
    }
}

/// A tangent-space normal map (`normalTexture`).
///
/// The texel `t` (linear, in `[0, 1]`) gives the normal
/// `n = normalize((2 t.rgb - 1) * (scale, scale, 1))` in the frame (T, B, N) with
/// `B = cross(N, T) * tangent.w` (glTF 2.0, "Normal Textures").
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMap {
    /// The texture.
    pub texture: TextureRef,
    /// `scale`: multiplies the X and Y of the unpacked normal (1 unless given).
    pub scale: f32,
}

/// An ambient occlusion map (`occlusionTexture`): the red channel, linear.
///
/// Applied as `1 + strength (texel.r - 1)`, to the environment (indirect) term only.
#[derive(Clone, Debug, PartialEq)]
pub struct OcclusionMap {
    /// The texture.
    pub texture: TextureRef,
    /// `strength` in `[0, 1]` (1 unless given).
    pub strength: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 x 2 checker on the unit square, repeated: 1 on the cells where `floor(2u) + floor(2v)`
    /// is odd.
    fn checker(uv: Vec2) -> u32 {
        let cell = (uv * 2.0).floor();
        (cell.x + cell.y).rem_euclid(2.0) as u32
    }

    #[test]
    fn identity_leaves_uvs() {
        let t = TextureTransform::default();
        assert!(t.is_identity());
        assert_eq!(t.apply(Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7));
    }

    #[test]
    fn readme_example_uses_the_lower_left_quadrant_rotated() {
        // offset [0, 1], rotation pi/2, scale [0.5, 0.5]: (u, v) -> (v / 2, 1 - u / 2).
        let t = TextureTransform {
            offset: Vec2::new(0.0, 1.0),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::splat(0.5),
        };
        for (uv, want) in [
            (Vec2::new(0.0, 0.0), Vec2::new(0.0, 1.0)),
            (Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.5)),
            (Vec2::new(1.0, 1.0), Vec2::new(0.5, 0.5)),
            (Vec2::new(0.0, 1.0), Vec2::new(0.5, 1.0)),
            (Vec2::new(0.25, 0.5), Vec2::new(0.25, 0.875)),
        ] {
            assert!(
                (t.apply(uv) - want).length() < 1e-6,
                "{uv} -> {}",
                t.apply(uv)
            );
        }
        // The second example, "inverts the T axis": offset [0, 1], scale [1, -1].
        let flip = TextureTransform {
            offset: Vec2::new(0.0, 1.0),
            scale: Vec2::new(1.0, -1.0),
            ..TextureTransform::default()
        };
        assert!((flip.apply(Vec2::new(0.2, 0.1)) - Vec2::new(0.2, 0.9)).length() < 1e-6);
    }

    #[test]
    fn transform_on_a_checker() {
        // Sample cell centres of an 8 x 8 grid over the unit square.
        let centres =
            || (0..64).map(|k| Vec2::new((k % 8) as f32 + 0.5, (k / 8) as f32 + 0.5) / 8.0);
        // Scale 2 repeats the checker twice: its cells shrink from 1/2 to 1/4 of the square, so
        // the colour of grid cell (i, j) is the parity of i / 2 + j / 2 (it is i / 4 + j / 4
        // untransformed).
        let scaled = TextureTransform {
            scale: Vec2::splat(2.0),
            ..TextureTransform::default()
        };
        for (k, uv) in centres().enumerate() {
            assert_eq!(
                checker(scaled.apply(uv)),
                ((k % 8 / 2 + k / 8 / 2) % 2) as u32,
                "{uv}"
            );
            assert_eq!(checker(uv), ((k % 8 / 4 + k / 8 / 4) % 2) as u32, "{uv}");
        }
        // An offset of half a checker cell (0.5) swaps black and white.
        let shifted = TextureTransform {
            offset: Vec2::new(0.5, 0.0),
            ..TextureTransform::default()
        };
        for uv in centres() {
            assert_eq!(checker(shifted.apply(uv)), 1 - checker(uv), "{uv}");
        }
        // A quarter turn maps (u, v) to (v, -u); off the grid floor(-2u) = -floor(2u) - 1, so the
        // checker's colours swap.
        let turned = TextureTransform {
            rotation: std::f32::consts::FRAC_PI_2,
            ..TextureTransform::default()
        };
        for uv in centres() {
            let got = turned.apply(uv);
            assert!((got - Vec2::new(uv.y, -uv.x)).length() < 1e-6);
            assert_eq!(checker(got), 1 - checker(uv), "{uv}");
        }
    }
}
