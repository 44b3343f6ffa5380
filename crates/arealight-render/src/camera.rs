//! A pinhole camera (position, look-at point, up vector, vertical field of
//! view) and the size of the image it makes.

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

/// Largest accepted image side in pixels (keeps buffers below a few GiB).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Image size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resolution {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// Why an image size was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ResolutionError {
    /// A side is zero.
    #[error("image size {width}x{height} has no pixels")]
    NoPixels {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
    /// A side exceeds [`MAX_IMAGE_SIDE`].
    #[error("image size {width}x{height} exceeds {MAX_IMAGE_SIDE} pixels per side")]
    TooLarge {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
}

impl Resolution {
    /// A validated image size: both sides in `1..=MAX_IMAGE_SIDE`.
    pub fn new(width: u32, height: u32) -> Result<Self, ResolutionError> {
        if width == 0 || height == 0 {
            return Err(ResolutionError::NoPixels { width, height });
        }
        if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
            return Err(ResolutionError::TooLarge { width, height });
        }
        Ok(Self { width, height })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolutions_need_pixels_and_a_bounded_side() {
        assert_eq!(
            Resolution::new(3, 2),
            Ok(Resolution {
                width: 3,
                height: 2
            })
        );
        assert!(matches!(
            Resolution::new(0, 2),
            Err(ResolutionError::NoPixels { .. })
        ));
        assert!(matches!(
            Resolution::new(2, MAX_IMAGE_SIDE + 1),
            Err(ResolutionError::TooLarge { .. })
        ));
        assert!(Resolution::new(MAX_IMAGE_SIDE, MAX_IMAGE_SIDE).is_ok());
    }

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
