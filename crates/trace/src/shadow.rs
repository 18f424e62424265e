//! Shadow rays: which lights a point sees.

use glam::Vec3;
use illum_lighting::Incidence;

use crate::{Ray, TriangleBvh};

/// Decides whether a point sees a light by casting a shadow ray through a [`TriangleBvh`].
///
/// ```
/// use glam::Vec3;
/// use illum_lighting::Light;
/// use illum_trace::{ShadowTester, TriangleBvh};
///
/// // A unit square blocker at z = 1 over the origin; a light at z = 2.
/// let positions = [Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, -1.0, 1.0),
///                  Vec3::new(1.0, 1.0, 1.0), Vec3::new(-1.0, 1.0, 1.0)];
/// let bvh = TriangleBvh::new(&positions, &[[0, 1, 2], [0, 2, 3]])?;
/// let shadows = ShadowTester::new(&bvh);
/// let light = Light::point(Vec3::new(0.0, 0.0, 2.0), Vec3::ONE);
/// let under = Vec3::ZERO;
/// assert!(!shadows.visible(under, Vec3::Z, 0, &light.incidence(under).unwrap()));
/// let aside = Vec3::new(5.0, 0.0, 0.0);
/// assert!(shadows.visible(aside, Vec3::Z, 0, &light.incidence(aside).unwrap()));
/// # Ok::<(), illum_trace::TraceError>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ShadowTester<'a> {
    /// The occluders.
    pub bvh: &'a TriangleBvh,
    /// The world-space offset of the shadow ray's origin along the normal, and the length by
    /// which it stops short of the light.
    pub epsilon: f32,
}

impl<'a> ShadowTester<'a> {
    /// The default offset as a fraction of the scene's bounding-box diagonal.
    ///
    /// `1e-4` of the diagonal is about 100 000 f32 ulps of the coordinates of a scene centred
    /// near its origin, so the offset clears the rounding of the hit point (no shadow acne), and is
    /// a tenth of a pixel's footprint even at 1000 pixels across the scene (no visible gap at
    /// contacts).
    pub const RELATIVE_EPSILON: f32 = 1e-4;

    /// A tester with `epsilon = RELATIVE_EPSILON * bvh.diagonal()`.
    #[must_use]
    pub fn new(bvh: &'a TriangleBvh) -> Self {
        Self {
            bvh,
            epsilon: Self::RELATIVE_EPSILON * bvh.diagonal(),
        }
    }

    /// Whether the light described by `incidence` reaches the surface point `p` with normal `n`.
    ///
    /// The shadow ray starts at `p + s epsilon n'` with `n' = normalize(n)` and `s = sign(n'.L)`
    /// (+1 where `n'.L = 0`): on the side of the surface that faces the light, so that the surface
    /// the point lies on never shadows it (no acne) and a ray from a point at a contact does not
    /// start behind the touching surface (no leak). It runs along `L`: for a point or spot light
    /// to the light's position `p + distance L`, stopping `epsilon` short of it (a light sitting
    /// on a surface is not shadowed by that surface); for a directional light
    /// (`distance = INFINITY`) to infinity.
    ///
    /// The light's index is not needed (the signature matches the rasterizer's `Visibility`
    /// trait); a point with a non-finite `p` or `L` is reported visible.
    #[must_use]
    pub fn visible(&self, p: Vec3, n: Vec3, light: usize, incidence: &Incidence) -> bool {
        let _ = light;
        let l = incidence.l;
        let n = n.normalize_or_zero();
        let side = if n.dot(l) < 0.0 {
            -self.epsilon
        } else {
            self.epsilon
        };
        let origin = p + side * n;
        let ray = if incidence.distance.is_finite() {
            let to_light = p + incidence.distance * l - origin;
            let distance = to_light.length();
            if distance <= self.epsilon {
                return true;
            }
            Ray::segment(origin, to_light / distance, 0.0, distance - self.epsilon)
        } else {
            Ray::new(origin, l)
        };
        !self.bvh.any_hit(&ray)
    }
}
