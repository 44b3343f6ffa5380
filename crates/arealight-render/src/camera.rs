//! A pinhole camera: position, look-at point, up vector, vertical field of view.

use glam::DVec3;

/// Field of view limits in degrees: a pinhole camera's projection is
/// defined for 0° < fov < 180° only.
pub const FOV_RANGE_DEGREES: std::ops::RangeInclusive<f64> = 0.01..=179.0;

/// A pinhole camera with an orthonormal frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    position: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    tan_half_fov: f64,
}

/// Why a camera could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A vector is NaN or infinite.
    #[error("{0} is not finite")]
    NonFinite(&'static str),
    /// The look-at point is the camera's position.
    #[error("look_at equals position: the camera has no viewing direction")]
    NoDirection,
    /// The up vector is zero or parallel to the viewing direction.
    #[error("up is zero or parallel to the viewing direction")]
    BadUp,
    /// The field of view is out of range.
    #[error("vertical_fov must be in [{min}, {max}] degrees, got {0}", min = FOV_RANGE_DEGREES.start(), max = FOV_RANGE_DEGREES.end())]
    BadFov(f64),
}

impl Camera {
    /// A camera at `position` looking at `look_at`, with `up` giving the
    /// image's vertical and `vertical_fov` in degrees.
    pub fn new(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        vertical_fov: f64,
    ) -> Result<Self, CameraError> {
        for (name, v) in [("position", position), ("look_at", look_at), ("up", up)] {
            if !v.is_finite() {
                return Err(CameraError::NonFinite(name));
            }
        }
        if !FOV_RANGE_DEGREES.contains(&vertical_fov) {
            return Err(CameraError::BadFov(vertical_fov));
        }
        let forward = (look_at - position)
            .try_normalize()
            .ok_or(CameraError::NoDirection)?;
        let right = forward
            .cross(up)
            .try_normalize()
            .ok_or(CameraError::BadUp)?;
        if forward.cross(up).length() < 1e-9 * up.length() {
            return Err(CameraError::BadUp);
        }
        Ok(Self {
            position,
            forward,
            right,
            up: right.cross(forward),
            tan_half_fov: (0.5 * vertical_fov.to_radians()).tan(),
        })
    }

    /// The eye point.
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// Unit viewing direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// Unit direction of the image's +x.
    pub fn right(&self) -> DVec3 {
        self.right
    }

    /// Unit direction of the image's up.
    pub fn up(&self) -> DVec3 {
        self.up
    }

    /// The (unnormalised) ray direction through the film point
    /// `(x, y)` in pixels (continuous, `(0, 0)` the top-left corner) of a
    /// `width × height` image.
    pub fn direction(&self, x: f64, y: f64, width: u32, height: u32) -> DVec3 {
        let aspect = width as f64 / height as f64;
        let ndc_x = 2.0 * x / width as f64 - 1.0;
        let ndc_y = 1.0 - 2.0 * y / height as f64;
        self.forward + self.tan_half_fov * (ndc_x * aspect * self.right + ndc_y * self.up)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_ray_is_forward_and_corners_span_the_fov() {
        let c = Camera::new(DVec3::ZERO, DVec3::new(0.0, 0.0, -2.0), DVec3::Y, 90.0).unwrap();
        assert!((c.direction(50.0, 25.0, 100, 50) - DVec3::NEG_Z).length() < 1e-15);
        // Top edge centre: 45° up.
        let top = c.direction(50.0, 0.0, 100, 50).normalize();
        assert!((top.y - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        // Right edge centre: tan = aspect = 2.
        let right = c.direction(100.0, 25.0, 100, 50);
        assert!((right.x - 2.0).abs() < 1e-12 && right.y.abs() < 1e-12);
    }

    #[test]
    fn bad_cameras_are_rejected() {
        assert_eq!(
            Camera::new(DVec3::ONE, DVec3::ONE, DVec3::Y, 45.0),
            Err(CameraError::NoDirection)
        );
        assert_eq!(
            Camera::new(DVec3::ZERO, DVec3::Y, DVec3::Y, 45.0),
            Err(CameraError::BadUp)
        );
        assert_eq!(
            Camera::new(DVec3::ZERO, DVec3::Z, DVec3::Y, 180.0),
            Err(CameraError::BadFov(180.0))
        );
    }
}
