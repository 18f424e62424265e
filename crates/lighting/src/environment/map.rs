//! The equirectangular radiance map: texels, directions and bilinear lookups.

use std::f32::consts::{PI, TAU};

use glam::{Quat, Vec3};

use crate::LightingError;

/// The largest width or height of a radiance map (as for every image the project reads).
pub const MAX_MAP_SIDE: u32 = 32_768;

/// Linear RGB radiance over the sphere of directions, stored as an equirectangular
/// (latitude-longitude) image, row 0 at the top (`+Y`), rotated about `+Y`.
///
/// A direction `d = (x, y, z)` of the map's own frame is at
/// `u = 1/2 + atan2(x, -z) / (2 pi)`, `v = acos(y) / pi`: the centre column looks along `-Z`,
/// `u = 3/4` along `+X`, and texel `(i, j)` is centred at `((i + 1/2) / W, (j + 1/2) / H)`.
/// A world direction is turned into the map's frame by `R_y(-rotation)`, so the map is seen
/// rotated by `rotation` radians about `+Y` (counter-clockwise seen from above).
#[derive(Clone, Debug, PartialEq)]
pub struct RadianceMap {
    width: u32,
    height: u32,
    texels: Vec<Vec3>,
    rotation: f32,
    /// `R_y(-rotation)`, world to map.
    to_map: Quat,
}

impl RadianceMap {
    /// A map of `width x height` texels, row-major from the top row.
    ///
    /// Errors: a side of 0 or above [`MAX_MAP_SIDE`], a texel count other than `width * height`,
    /// a texel that is not finite or negative (named by its column and row).
    pub fn new(width: u32, height: u32, texels: Vec<Vec3>) -> Result<Self, LightingError> {
        if width == 0 || height == 0 || width > MAX_MAP_SIDE || height > MAX_MAP_SIDE {
            return Err(LightingError::MapSize { width, height });
        }
        let expected = width as usize * height as usize;
        if texels.len() != expected {
            return Err(LightingError::MapTexels {
                expected,
                found: texels.len(),
            });
        }
        for (k, t) in texels.iter().enumerate() {
            if !t.is_finite() || t.min_element() < 0.0 {
                return Err(LightingError::MapTexel {
                    x: (k % width as usize) as u32,
                    y: (k / width as usize) as u32,
                    value: t.to_array(),
                });
            }
        }
        Ok(Self {
            width,
            height,
            texels,
            rotation: 0.0,
            to_map: Quat::IDENTITY,
        })
    }

    /// A map of one radiance in every direction (`width x height = 8 x 4`).
    pub fn uniform(radiance: Vec3) -> Result<Self, LightingError> {
        Self::new(8, 4, vec![radiance; 32])
    }

    /// The map from a function of the direction (in the map's frame), sampled at texel centres.
    pub fn from_fn(
        width: u32,
        height: u32,
        f: impl Fn(Vec3) -> Vec3,
    ) -> Result<Self, LightingError> {
        if width == 0 || height == 0 || width > MAX_MAP_SIDE || height > MAX_MAP_SIDE {
            return Err(LightingError::MapSize { width, height });
        }
        let texels = (0..height)
            .flat_map(|j| (0..width).map(move |i| (i, j)))
            .map(|(i, j)| f(texel_direction(i, j, width, height)))
            .collect();
        Self::new(width, height, texels)
    }

    /// The same map seen rotated by `degrees` about `+Y`.
    #[must_use]
    pub fn with_rotation(mut self, degrees: f32) -> Self {
        self.rotation = degrees.to_radians();
        self.to_map = Quat::from_rotation_y(-self.rotation);
        self
    }

    /// Width in texels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The rotation about `+Y`, in radians.
    #[must_use]
    pub fn rotation(&self) -> f32 {
        self.rotation
    }

    /// The texels, row-major from the top row.
    #[must_use]
    pub fn texels(&self) -> &[Vec3] {
        &self.texels
    }

    /// Texel `(i, j)`.
    #[must_use]
    pub fn texel(&self, i: u32, j: u32) -> Vec3 {
        self.texels[j as usize * self.width as usize + i as usize]
    }

    /// A world direction in the map's own frame: `R_y(-rotation) d`.
    #[inline]
    #[must_use]
    pub fn to_map(&self, d: Vec3) -> Vec3 {
        self.to_map * d
    }

    /// A direction of the map's frame in the world: `R_y(rotation) d`.
    #[inline]
    #[must_use]
    pub fn to_world(&self, d: Vec3) -> Vec3 {
        self.to_map.inverse() * d
    }

    /// The radiance arriving from world direction `d` (any length; zero gives the top row),
    /// bilinear between texel centres, wrapping in `u` and clamped in `v`.
    #[inline]
    #[must_use]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let (u, v) = direction_uv(self.to_map(d));
        bilinear(&self.texels, self.width, self.height, u, v)
    }
}

/// `(u, v)` of a direction in the map's frame: `u = 1/2 + atan2(x, -z) / (2 pi)`,
/// `v = acos(y / |d|) / pi`.
#[inline]
#[must_use]
pub fn direction_uv(d: Vec3) -> (f32, f32) {
    let len = d.length();
    let y = if len > 0.0 {
        (d.y / len).clamp(-1.0, 1.0)
    } else {
        1.0
    };
    (0.5 + d.x.atan2(-d.z) / TAU, y.acos() / PI)
}

/// The unit direction (map frame) at `(u, v)`: `phi = 2 pi (u - 1/2)`, `theta = pi v`,
/// `d = (sin theta sin phi, cos theta, -sin theta cos phi)`.
#[inline]
#[must_use]
pub fn uv_direction(u: f32, v: f32) -> Vec3 {
    let (sin_p, cos_p) = (TAU * (u - 0.5)).sin_cos();
    let (sin_t, cos_t) = (PI * v).sin_cos();
    Vec3::new(sin_t * sin_p, cos_t, -sin_t * cos_p)
}

/// The direction of the centre of texel `(i, j)` of a `width x height` map.
#[inline]
#[must_use]
pub fn texel_direction(i: u32, j: u32, width: u32, height: u32) -> Vec3 {
    uv_direction(
        (i as f32 + 0.5) / width as f32,
        (j as f32 + 0.5) / height as f32,
    )
}

/// Bilinear interpolation of an equirectangular grid at `(u, v)` between texel centres,
/// wrapping in `u`; within half a row of a pole, between the first (or last) row and the
/// pole's value, the mean of that row (the pole is one direction, whatever `u`).
#[inline]
pub(crate) fn bilinear(texels: &[Vec3], width: u32, height: u32, u: f32, v: f32) -> Vec3 {
    let (w, h) = (width as usize, height as usize);
    let x = u * width as f32 - 0.5;
    let y = v * height as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor().clamp(0.0, (h - 1) as f32));
    let fx = x - x0;
    let i0 = (x0 as i64).rem_euclid(w as i64) as usize;
    let i1 = (i0 + 1) % w;
    let along = |j: usize| {
        let row = &texels[j * w..(j + 1) * w];
        row[i0] + (row[i1] - row[i0]) * fx
    };
    let pole = |j: usize| texels[j * w..(j + 1) * w].iter().sum::<Vec3>() / w as f32;
    if y < 0.0 {
        // From the pole (y = -1/2) to row 0's centre (y = 0).
        let t = (y + 0.5).max(0.0) * 2.0;
        let p = pole(0);
        return p + (along(0) - p) * t;
    }
    if y > (h - 1) as f32 {
        let t = ((y - (h - 1) as f32) * 2.0).min(1.0);
        let a = along(h - 1);
        return a + (pole(h - 1) - a) * t;
    }
    let j0 = y0 as usize;
    let j1 = (j0 + 1).min(h - 1);
    let fy = y - y0;
    let (top, bottom) = (along(j0), along(j1));
    top + (bottom - top) * fy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_uv_round_trip() {
        assert!(uv_direction(0.5, 0.5).abs_diff_eq(Vec3::NEG_Z, 1e-6));
        assert!(uv_direction(0.75, 0.5).abs_diff_eq(Vec3::X, 1e-6));
        assert!(uv_direction(0.25, 0.5).abs_diff_eq(Vec3::NEG_X, 1e-6));
        assert!(uv_direction(0.3, 0.0).abs_diff_eq(Vec3::Y, 1e-6));
        for (u, v) in [(0.1, 0.2), (0.6, 0.9), (0.95, 0.5)] {
            let (u2, v2) = direction_uv(uv_direction(u, v));
            assert!((u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5, "{u} {v}");
        }
    }

    #[test]
    fn bilinear_is_exact_at_centres_and_wraps() {
        let texels: Vec<Vec3> = (0..8).map(|k| Vec3::splat(k as f32)).collect();
        let map = RadianceMap::new(4, 2, texels).unwrap();
        let at = |i: u32, j: u32| map.radiance(texel_direction(i, j, 4, 2));
        assert!(at(1, 0).abs_diff_eq(Vec3::splat(1.0), 1e-5));
        assert!(at(2, 1).abs_diff_eq(Vec3::splat(6.0), 1e-5));
        // Halfway between column 3 and column 0 (the seam) of the top row.
        let seam = map.radiance(uv_direction(0.0, 0.25));
        assert!(seam.abs_diff_eq(Vec3::splat(1.5), 1e-5), "{seam}");
    }

    #[test]
    fn bad_maps_are_errors() {
        assert!(matches!(
            RadianceMap::new(0, 0, vec![]),
            Err(LightingError::MapSize { .. })
        ));
        assert!(matches!(
            RadianceMap::new(2, 1, vec![Vec3::ONE]),
            Err(LightingError::MapTexels { .. })
        ));
        assert!(matches!(
            RadianceMap::new(2, 1, vec![Vec3::ONE, Vec3::new(0.0, f32::NAN, 0.0)]),
            Err(LightingError::MapTexel { x: 1, y: 0, .. })
        ));
        assert!(matches!(
            RadianceMap::new(1, 2, vec![Vec3::ONE, Vec3::new(0.0, -1.0, 0.0)]),
            Err(LightingError::MapTexel { x: 0, y: 1, .. })
        ));
    }
}
