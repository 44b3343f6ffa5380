//! The `[camera]` and `[render]` tables: the view, the image size, and
//! the render settings the file suggests.

use toml::Spanned;

use super::loader::{Loader, Result};
use crate::camera::{Camera, CameraError, Resolution};
use crate::format::{CameraDef, RenderDef};

/// Render settings a scene file may suggest; the command line overrides them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SceneDefaults {
    /// Samples per pixel.
    pub spp: Option<u32>,
    /// Exposure in stops for 8-bit output.
    pub exposure: Option<f64>,
    /// How shadows are computed (`[render] shadows`); files that do not say
    /// get [`ShadowMode::Exact`](crate::ShadowMode::Exact).
    pub shadows: Option<crate::shadow::ShadowMode>,
}

impl Loader<'_> {
    pub(super) fn camera(&self, def: &CameraDef) -> Result<(Camera, Resolution)> {
        let position = self.finite("camera.position", &def.position)?;
        let look_at = self.finite("camera.look_at", &def.look_at)?;
        let up = match &def.up {
            Some(up) => self.finite("camera.up", up)?,
            None => glam::DVec3::Y,
        };
        let fov = *def.vertical_fov.get_ref();
        let camera = Camera::new(position, look_at, up, fov).map_err(|e| {
            let (span, field) = match e {
                CameraError::BadFov(_) => (def.vertical_fov.span(), "camera.vertical_fov"),
                CameraError::BadUp => (
                    def.up.as_ref().map_or(def.look_at.span(), Spanned::span),
                    "camera.up",
                ),
                _ => (def.look_at.span(), "camera.look_at"),
            };
            self.invalid(span, field, e.to_string())
        })?;
        let [width, height] = *def.resolution.get_ref();
        let resolution = Resolution::new(width, height)
            .map_err(|e| self.invalid(def.resolution.span(), "camera.resolution", e.to_string()))?;
        Ok((camera, resolution))
    }

    pub(super) fn defaults(&self, render: Option<&RenderDef>) -> Result<SceneDefaults> {
        let Some(render) = render else {
            return Ok(SceneDefaults::default());
        };
        if let Some(spp) = &render.spp {
            if *spp.get_ref() == 0 {
                return Err(self.invalid(
                    spp.span(),
                    "render.spp",
                    "samples per pixel must be at least 1",
                ));
            }
        }
        if let Some(exposure) = &render.exposure {
            if !exposure.get_ref().is_finite() {
                return Err(self.invalid(
                    exposure.span(),
                    "render.exposure",
                    "exposure must be finite",
                ));
            }
        }
        let shadows = match &render.shadows {
            Some(text) => Some(
                text.get_ref()
                    .parse::<crate::shadow::ShadowMode>()
                    .map_err(|reason| self.invalid(text.span(), "render.shadows", reason))?,
            ),
            None => None,
        };
        Ok(SceneDefaults {
            spp: render.spp.as_ref().map(|s| *s.get_ref()),
            exposure: render.exposure.as_ref().map(|e| *e.get_ref()),
            shadows,
        })
    }
}
