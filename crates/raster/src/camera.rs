//! The look-at camera with a gluPerspective projection.

use glam::{Mat4, Vec3};

use crate::RasterError;

/// Look-at camera with a gluPerspective projection (right-handed world, OpenGL clip space).
///
/// Default: eye at (0, 0, 5) looking at the origin, y up, 45 degrees, near 0.1, far 100.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position (also the viewer position V of the illumination model).
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction (need not be orthogonal to the view direction, only not parallel).
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f32,
    /// Distance of the near plane, > 0.
    pub near: f32,
    /// Distance of the far plane, > near.
    pub far: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// The world-to-eye matrix of gluLookAt (eye at the origin looking down -z, y up).
    #[inline]
    #[must_use]
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// The gluPerspective matrix: `f = cot(fov_y / 2)`,
    /// `P = [f/aspect 0 0 0; 0 f 0 0; 0 0 (f+n)/(n-f) 2fn/(n-f); 0 0 -1 0]`, clip z in [-w, w].
    #[inline]
    #[must_use]
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::opengl::perspective(
            self.fov_y_deg.to_radians(),
            aspect,
            self.near,
            self.far,
        )
    }

    /// `P V`: world to clip space.
    #[inline]
    #[must_use]
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Rejects cameras that define no view: non-finite values, `eye == target`, `up` parallel
    /// to the view direction, `near <= 0`, `near >= far`, `fov_y` outside (0, 180).
    pub fn validate(&self) -> Result<(), RasterError> {
        let finite = self.eye.is_finite()
            && self.target.is_finite()
            && self.up.is_finite()
            && self.fov_y_deg.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        if !finite {
            return Err(RasterError::Camera("a value is not finite"));
        }
        let dir = self.target - self.eye;
        if dir.length_squared() <= f32::MIN_POSITIVE {
            return Err(RasterError::Camera("eye equals target"));
        }
        // Relative test: |dir x up| small compared with |dir| |up|.
        let cross = dir.cross(self.up).length();
        if cross <= 1e-6 * dir.length() * self.up.length() {
            return Err(RasterError::Camera(
                "up is zero or parallel to the view direction",
            ));
        }
        if self.near <= 0.0 {
            return Err(RasterError::Camera("near must be > 0"));
        }
        if self.near >= self.far {
            return Err(RasterError::Camera("near must be < far"));
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) {
            return Err(RasterError::Camera("fov_y must be in (0, 180) degrees"));
        }
        Ok(())
    }
}
