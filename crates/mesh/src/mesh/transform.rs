//! The object-to-world transform (scale, rotations, translation) and a matrix applied to a
//! mesh: positions, normals by the inverse transpose, winding kept outward.

use glam::{Mat3, Mat4, Vec3};

use super::Mesh;
use super::normals::{FALLBACK_NORMAL, try_normalize};

/// Scale, then rotate about X, then Y, then Z (degrees), then translate: `M = T Rz Ry Rx S`.
///
/// ```
/// use glam::Vec3;
/// use illum_mesh::Transform;
/// let t = Transform { rotate_deg: Vec3::new(0.0, 90.0, 0.0), ..Transform::default() };
/// let p = t.matrix().transform_point3(Vec3::X);
/// assert!((p - Vec3::NEG_Z).length() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Scale per axis.
    pub scale: Vec3,
    /// Rotation angles about X, Y and Z in degrees, applied in that order.
    pub rotate_deg: Vec3,
    /// Translation, applied last.
    pub translate: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            scale: Vec3::ONE,
            rotate_deg: Vec3::ZERO,
            translate: Vec3::ZERO,
        }
    }
}

impl Transform {
    /// The matrix `M = T Rz Ry Rx S` (column vectors: `S` acts first).
    #[must_use]
    pub fn matrix(&self) -> Mat4 {
        let r = self.rotate_deg * (std::f32::consts::PI / 180.0);
        Mat4::from_translation(self.translate)
            * Mat4::from_rotation_z(r.z)
            * Mat4::from_rotation_y(r.y)
            * Mat4::from_rotation_x(r.x)
            * Mat4::from_scale(self.scale)
    }
}

impl Mesh {
    /// Applies `matrix` to positions; normals go by the inverse transpose of its 3x3 part and are
    /// renormalized (`n' = normalize((M^-1)^T n)`); a negative determinant reverses the winding of
    /// every face (corner 0 kept first) so that faces still face outward.
    ///
    /// A singular matrix cannot be inverted: normals then use the cofactor matrix
    /// `det(M) (M^-1)^T`, its continuous limit, and may end as +Y where it maps them to zero.
    pub fn transform(&mut self, matrix: Mat4) {
        for p in &mut self.positions {
            *p = matrix.transform_point3(*p);
        }
        let m3 = Mat3::from_mat4(matrix);
        let det = m3.determinant();
        if let Some(normals) = &mut self.normals {
            let nm = if det.abs() > f32::MIN_POSITIVE && det.is_finite() {
                m3.inverse().transpose()
            } else {
                cofactor(m3)
            };
            for n in normals.iter_mut() {
                *n = try_normalize(nm * *n).unwrap_or(FALLBACK_NORMAL);
            }
        }
        if det < 0.0 {
            self.reverse_winding();
        }
    }
}

/// The cofactor matrix `det(M) (M^-1)^T`, defined for singular `M` too.
fn cofactor(m: Mat3) -> Mat3 {
    Mat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    )
}
