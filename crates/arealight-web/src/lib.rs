//! # arealight-web
//!
//! The arealight kernel compiled to WebAssembly for the interactive page
//! in `demo/`: a floor and a back wall under one polygon light, shaded
//! per pixel by the kernel itself (Tanaka & Takahashi 1991; README), so
//! that the page shows exactly what the library computes.
//!
//! The page talks to the module through the plain `extern "C"` functions
//! of [`ffi`] (no bindings generator): settings and queries go in as JSON
//! text, frames come out as RGBA bytes in memory the module owns. The same
//! code runs natively, which the tests and the `frame_time` example use:
//!
//! ```
//! use arealight_web::{Renderer, Settings};
//!
//! let mut renderer = Renderer::new(Settings { width: 32, height: 32, ..Settings::default() })?;
//! let progress = renderer.render_frame();
//! assert!(progress.done);
//! assert_eq!(renderer.rgba().len(), 32 * 32 * 4);
//! # Ok::<(), arealight_web::SettingsError>(())
//! ```

mod colour;
mod error;
pub mod ffi;
mod render;
mod scene;
mod settings;

pub use arealight_query::QueryEngine;
pub use colour::{luminance, srgb_decode, srgb_encode, srgb_encode_u8};
pub use error::SettingsError;
pub use render::{DragMode, Progress, Renderer, COARSE_BLOCK};
pub use scene::{Camera, Ray};
pub use settings::{
    LightSettings, Settings, Shape, MAX_OUTLINE_VERTICES, PANE_SIZE_RANGE, STAR_INNER_RADIUS,
};
