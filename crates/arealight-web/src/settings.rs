//! What the page lets the user set: the light, the material, the methods.
//!
//! The page keeps one [`Settings`] value, sends it whole as JSON whenever
//! something changes and reads it back after a drag. Field names are the
//! JSON keys; unknown keys are rejected so that a typo is an error, not a
//! silently ignored setting.

use serde::{Deserialize, Serialize};

use crate::error::SettingsError;

/// Smallest and largest pane side in pixels.
pub const PANE_SIZE_RANGE: [u32; 2] = [16, 1024];

/// Largest number of vertices of a drawn light. The Chebyshev method is
/// specified for regions of up to 32 edges after clipping (README), and
/// clipping to two hemispheres adds at most two.
pub const MAX_OUTLINE_VERTICES: usize = 24;

/// Everything one frame depends on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Width of one view in pixels.
    pub width: u32,
    /// Height of one view in pixels.
    pub height: u32,
    /// The polygon light.
    pub light: LightSettings,
    /// The Phong exponent n.
    pub exponent: f64,
    /// k_s, the specular share; k_d = 1 − k_s (README conventions).
    pub specular_share: f64,
    /// L, the light's radiance (linear RGB).
    pub light_colour: [f64; 3],
    /// R_d of the floor (linear RGB).
    pub floor_colour: [f64; 3],
    /// R_d of the back wall (linear RGB).
    pub wall_colour: [f64; 3],
    /// R_s of both surfaces (linear RGB).
    pub specular_colour: [f64; 3],
    /// Exposure in stops: displayed values are multiplied by 2^exposure.
    pub exposure: f64,
    /// The method of the left view, in the kernel's syntax (`chebyshev`,
    /// `chebyshev:TOL`, `exact`, `points:K`, `mc:N`, `mc:N:SEED`).
    pub method: String,
    /// The method of the second view; with it the frame is three views
    /// side by side: `method`, `compare`, and their difference.
    pub compare: Option<String>,
    /// Gain of the difference view: its red (second method brighter) and
    /// blue (darker) show `gain × 2^exposure × ΔY`.
    pub difference_gain: f64,
}

/// The light's shape and pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSettings {
    /// Its outline in its own plane.
    pub shape: Shape,
    /// Its centre in the room (metres; z up, the wall at y = 1.5).
    pub centre: [f64; 3],
    /// Turn about the vertical axis, degrees.
    pub yaw: f64,
    /// Tilt from facing straight down, degrees (positive tilts the front
    /// toward the back wall).
    pub pitch: f64,
    /// Half the side of the quad (the outer radius of the star), metres.
    pub size: f64,
}

/// The light's outline, in units of [`LightSettings::size`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    /// The square [−1, 1]².
    Quad,
    /// A five-pointed star of outer radius 1 and inner radius
    /// [`STAR_INNER_RADIUS`].
    Star,
    /// A simple polygon drawn by the user, in [−1, 1]² (either turning
    /// sense: it is made counter-clockwise).
    Polygon {
        /// Its vertices (u, v), at most [`MAX_OUTLINE_VERTICES`].
        outline: Vec<[f64; 2]>,
    },
}

/// Inner radius of the star relative to its outer radius: the regular
/// pentagram's, cos 72° / cos 36°.
pub const STAR_INNER_RADIUS: f64 = 0.381_966_011_250_105_1;

impl Default for Settings {
    /// The view the page opens with and the frame-time benchmark renders:
    /// 256 × 256, quad light, n = 64, Chebyshev.
    fn default() -> Self {
        Self {
            width: 256,
            height: 256,
            light: LightSettings {
                shape: Shape::Quad,
                centre: [-0.9, 0.6, 1.0],
                yaw: -117.0,
                pitch: 42.0,
                size: 0.35,
            },
            exponent: 64.0,
            specular_share: 0.2,
            light_colour: [10.0, 9.3, 8.3],
            floor_colour: [0.55, 0.5, 0.45],
            wall_colour: [0.4, 0.45, 0.55],
            specular_colour: [1.0, 1.0, 1.0],
            exposure: 0.0,
            method: "chebyshev".into(),
            compare: None,
            difference_gain: 10.0,
        }
    }
}

impl Settings {
    /// Reads settings from JSON, checking every field.
    pub fn from_json(text: &str) -> Result<Self, SettingsError> {
        let settings: Settings =
            serde_json::from_str(text).map_err(|e| SettingsError::Json(e.to_string()))?;
        settings.validate()?;
        Ok(settings)
    }

    /// The settings as JSON.
    pub fn to_json(&self) -> String {
        // Every field is a number, string, array or enum: it cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Number of views side by side: 1, or 3 with a second method.
    pub fn panes(&self) -> u32 {
        if self.compare.is_some() {
            3
        } else {
            1
        }
    }

    /// Checks the ranges the kernel does not check itself (it checks the
    /// exponent, the method and the polygon).
    pub fn validate(&self) -> Result<(), SettingsError> {
        let [lo, hi] = PANE_SIZE_RANGE;
        for (field, value) in [("width", self.width), ("height", self.height)] {
            if !(lo..=hi).contains(&value) {
                return Err(SettingsError::field(
                    field,
                    format!("must be in [{lo}, {hi}] pixels, got {value}"),
                ));
            }
        }
        in_range("specular_share", self.specular_share, 0.0, 1.0)?;
        in_range("exposure", self.exposure, -20.0, 20.0)?;
        in_range("difference_gain", self.difference_gain, 0.0, 1e6)?;
        for (field, c) in [
            ("light_colour", self.light_colour),
            ("floor_colour", self.floor_colour),
            ("wall_colour", self.wall_colour),
            ("specular_colour", self.specular_colour),
        ] {
            for value in c {
                in_range(field, value, 0.0, 1e6)?;
            }
        }
        let light = &self.light;
        for value in light.centre {
            in_range("light.centre", value, -1e3, 1e3)?;
        }
        in_range("light.yaw", light.yaw, -1e4, 1e4)?;
        in_range("light.pitch", light.pitch, -1e4, 1e4)?;
        in_range("light.size", light.size, 1e-3, 1e3)?;
        if let Shape::Polygon { outline } = &light.shape {
            if outline.len() > MAX_OUTLINE_VERTICES {
                return Err(SettingsError::field(
                    "light.shape.outline",
                    format!(
                        "has {} vertices, at most {MAX_OUTLINE_VERTICES} are supported",
                        outline.len()
                    ),
                ));
            }
            for &[u, v] in outline {
                in_range("light.shape.outline", u, -1.0, 1.0)?;
                in_range("light.shape.outline", v, -1.0, 1.0)?;
            }
        }
        Ok(())
    }
}

/// `value` finite and in `[lo, hi]`, or an error naming `field`.
fn in_range(field: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), SettingsError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(SettingsError::field(
            field,
            format!("must be in [{lo}, {hi}], got {value}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_round_trips_through_json() {
        let s = Settings::default();
        assert_eq!(Settings::from_json(&s.to_json()).unwrap(), s);
    }

    #[test]
    fn bad_fields_are_named() {
        let s = Settings {
            width: 3,
            ..Settings::default()
        };
        let err = Settings::from_json(&s.to_json()).unwrap_err().to_string();
        assert!(err.contains("width"), "{err}");
        let mut s = Settings::default();
        s.light.size = 0.0;
        let err = Settings::from_json(&s.to_json()).unwrap_err().to_string();
        assert!(err.contains("light.size"), "{err}");
        let text = Settings::default()
            .to_json()
            .replace("\"exposure\"", "\"exposur\"");
        let err = Settings::from_json(&text).unwrap_err().to_string();
        assert!(err.contains("exposur"), "{err}");
    }

    #[test]
    fn star_inner_radius_is_the_pentagrams() {
        let expected = (72f64.to_radians()).cos() / (36f64.to_radians()).cos();
        assert!((STAR_INNER_RADIUS - expected).abs() < 1e-15);
    }
}
