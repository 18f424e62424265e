//! Per-vertex attributes beyond the mesh's own, kept beside it: tangents and the second texture
//! coordinate set.

use glam::{Mat3, Mat4, Vec2, Vec4};

/// Attributes of [`crate::Model::mesh`]'s vertices that the [`crate::Mesh`] type does not carry,
/// index for index (each vector, when present, has one entry per mesh vertex).
///
/// Operations that renumber the mesh's vertices (welding, [`crate::Mesh::weld`]) do not know
/// these: a caller that renumbers must remap them too.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExtraAttributes {
    /// glTF `TANGENT`: unit `xyz` in the surface, `w = +-1` the handedness, so that the
    /// bitangent is `B = cross(N, T.xyz) * w`. From the file, else MikkTSpace
    /// for primitives whose material has a normal map; `(0, 0, 0, 0)` for vertices of primitives
    /// that have neither (no normal map reads them).
    pub tangents: Option<Vec<Vec4>>,
    /// glTF `TEXCOORD_1`; `(0, 0)` for vertices of primitives without it.
    pub uvs1: Option<Vec<Vec2>>,
}

impl ExtraAttributes {
    /// Appends `other`'s attributes (for `their_len` vertices) after this one's (for `my_len`
    /// vertices): an attribute survives when either side has it, the other side filled with
    /// zeros, as [`crate::Mesh::append`] does for UVs.
    pub fn append(&mut self, my_len: usize, other: &Self, their_len: usize) {
        merge(
            &mut self.tangents,
            other.tangents.as_deref(),
            my_len,
            their_len,
        );
        merge(&mut self.uvs1, other.uvs1.as_deref(), my_len, their_len);
    }

    /// Moves tangents by `matrix` as [`crate::Mesh::transform`] moves positions: `xyz` by the
    /// 3x3 part and renormalized (a tangent lies in the surface, so it moves with it, not by
    /// the inverse transpose), `w` times the sign of the determinant, because a mirroring
    /// matrix turns `cross(N', T')` the other way while the bitangent `M B` does not turn.
    pub fn transform(&mut self, matrix: Mat4) {
        let Some(tangents) = &mut self.tangents else {
            return;
        };
        let m3 = Mat3::from_mat4(matrix);
        let flip = if m3.determinant() < 0.0 { -1.0 } else { 1.0 };
        for t in tangents.iter_mut() {
            if t.w == 0.0 {
                continue;
            }
            let xyz = (m3 * t.truncate()).normalize_or_zero();
            *t = xyz.extend(t.w * flip);
        }
    }
}

fn merge<T: Clone + Default>(
    mine: &mut Option<Vec<T>>,
    theirs: Option<&[T]>,
    my_len: usize,
    their_len: usize,
) {
    match (mine.as_mut(), theirs) {
        (Some(m), Some(t)) => m.extend_from_slice(t),
        (Some(m), None) => m.resize(my_len + their_len, T::default()),
        (None, Some(t)) => {
            let mut v = vec![T::default(); my_len];
            v.extend_from_slice(t);
            *mine = Some(v);
        }
        (None, None) => {}
    }
}

#[cfg(test)]
mod tests {
    use glam::{Quat, Vec3};

    use super::*;

    #[test]
    fn append_fills_the_missing_side_with_zeros() {
        let mut a = ExtraAttributes::default();
        let b = ExtraAttributes {
            tangents: Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 2]),
            uvs1: None,
        };
        a.append(3, &b, 2);
        assert_eq!(
            a.tangents.as_deref(),
            Some(
                &[
                    Vec4::ZERO,
                    Vec4::ZERO,
                    Vec4::ZERO,
                    Vec4::X + Vec4::W,
                    Vec4::X + Vec4::W
                ][..]
            )
        );
        assert!(a.uvs1.is_none());
        let c = ExtraAttributes {
            tangents: None,
            uvs1: Some(vec![Vec2::ONE]),
        };
        a.append(5, &c, 1);
        assert_eq!(a.tangents.as_ref().map(Vec::len), Some(6));
        assert_eq!(
            a.uvs1,
            Some(vec![
                Vec2::ZERO,
                Vec2::ZERO,
                Vec2::ZERO,
                Vec2::ZERO,
                Vec2::ZERO,
                Vec2::ONE
            ])
        );
    }

    #[test]
    fn tangents_turn_with_the_surface_and_flip_in_a_mirror() {
        let mut a = ExtraAttributes {
            tangents: Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0), Vec4::ZERO]),
            uvs1: None,
        };
        // A quarter turn about Z and a stretch: T = X goes to Y, w stays.
        a.transform(Mat4::from_scale_rotation_translation(
            Vec3::new(3.0, 2.0, 1.0),
            Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            Vec3::new(5.0, 0.0, 0.0),
        ));
        let t = a.tangents.as_ref().unwrap();
        assert!(
            (t[0] - Vec4::new(0.0, 1.0, 0.0, 1.0)).length() < 1e-6,
            "{}",
            t[0]
        );
        assert_eq!(t[1], Vec4::ZERO);
        // Mirror x: N = Z stays, T = Y stays, and B = M B_old = M cross(Z, Y) = M (-X) = X,
        // which cross(N, T) w = cross(Z, Y) w = -X w gives only with w = -1.
        a.transform(Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        let t = a.tangents.as_ref().unwrap();
        assert!(
            (t[0] - Vec4::new(0.0, 1.0, 0.0, -1.0)).length() < 1e-6,
            "{}",
            t[0]
        );
    }
}
