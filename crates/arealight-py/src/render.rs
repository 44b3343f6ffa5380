//! `Scene`, `load_scene` and `render`: the renderer from Python.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use arealight::Kernel;
use arealight_render::{
    render as render_scene, Image, Progress, RenderSettings, Scene, ShadowMode,
};
use arealight_render::{SceneError, SceneErrorCause};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::shade::{parse_method, value_error};

/// Progress is reported about this many times over a render.
const PROGRESS_STEPS: usize = 50;

/// A loaded, validated scene (TOML; format in scenes/README.md), to render
/// once or several times. Made by `load_scene(path)` or
/// `Scene.from_toml(text, base_dir=".")`.
#[pyclass(frozen, module = "arealight", name = "Scene")]
pub struct PyScene {
    scene: Scene,
}

#[pymethods]
impl PyScene {
    /// Parses scene text; relative paths in it (OBJ, BPT files) resolve
    /// against `base_dir`, and `name` names the scene in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = PathBuf::from("."), name = "<string>"))]
    fn from_toml(text: &str, base_dir: PathBuf, name: &str) -> PyResult<Self> {
        let scene = Scene::from_toml_str(text, base_dir, name).map_err(scene_error)?;
        Ok(Self { scene })
    }

    /// The scene file (or the name given to `from_toml`).
    #[getter]
    fn file(&self) -> PathBuf {
        self.scene.file.clone()
    }

    /// The image width the scene asks for, in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.scene.resolution.width
    }

    /// The image height the scene asks for, in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.scene.resolution.height
    }

    /// Number of lights.
    #[getter]
    fn light_count(&self) -> usize {
        self.scene.lights.len()
    }

    /// Number of triangles over all meshes.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.scene.triangle_count()
    }

    /// The shadow mode the scene asks for (`[render] shadows`; "exact"
    /// when it does not say), in the form `render(shadows=...)` accepts.
    #[getter]
    fn shadows(&self) -> String {
        self.scene.defaults.shadows.unwrap_or_default().to_string()
    }

    fn __repr__(&self) -> String {
        format!(
            "<arealight.Scene {:?}: {}x{}, {} triangles, {} lights>",
            self.scene.file.display().to_string(),
            self.width(),
            self.height(),
            self.triangle_count(),
            self.light_count()
        )
    }

    /// Renders this scene: the same as `arealight.render(scene, ...)`.
    #[pyo3(signature = (width = None, height = None, spp = None, method = None, shadows = None, tolerance = None, threads = 0, *, progress = None))]
    #[allow(clippy::too_many_arguments)] // The Python signature.
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: Option<u32>,
        height: Option<u32>,
        spp: Option<u32>,
        method: Option<&str>,
        shadows: Option<&str>,
        tolerance: Option<f64>,
        threads: usize,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let overrides = Overrides {
            width,
            height,
            spp,
            method,
            shadows,
            tolerance,
            threads,
        };
        let settings = overrides.settings(&self.scene)?;
        render_to_dict(py, &self.scene, &settings, progress)
    }
}

/// Reads and validates a scene file (TOML); relative paths in it resolve
/// against its directory. A missing or unreadable file is an `OSError`, a
/// malformed one a `ValueError` naming the file, line and field.
#[pyfunction]
pub fn load_scene(path: PathBuf) -> PyResult<PyScene> {
    let scene = Scene::load(&path).map_err(scene_error)?;
    Ok(PyScene { scene })
}

/// Renders `scene` (a `Scene`, a path to a scene file, or TOML text: a
/// `str` with a newline in it) and returns a dict of (H, W, 3) float32
/// arrays of linear RGB: "radiance" (the total), "diffuse", "specular"
/// and "emission" (lights seen directly). Each setting overrides the
/// scene's own, as on the command line: `width` alone keeps the scene's
/// aspect ratio (and `height` alone), `spp` samples per pixel, `method` as
/// for `Kernel`, `shadows` one of "exact" (the visible part of each light,
/// integrated: noise-free), "none" (every light reaches every point, the
/// paper's model), "rays:N[:SEED]" (N shadow rays per light and point) or
/// "ratio:N[:SEED]" (analytic shading times a ray-traced shadow ratio,
/// Heitz et al. 2018), by default the scene's `[render] shadows`, else
/// "exact"; `threads` = 0 uses every core (the image does not depend on
/// it). `progress(rows_done, rows_total)` is called every few percent
/// with the GIL held. The GIL is released while rendering.
#[pyfunction]
#[pyo3(signature = (scene, width = None, height = None, spp = None, method = None, shadows = None, tolerance = None, threads = 0, *, progress = None))]
#[allow(clippy::too_many_arguments)] // The Python signature.
pub fn render<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    method: Option<&str>,
    shadows: Option<&str>,
    tolerance: Option<f64>,
    threads: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let overrides = Overrides {
        width,
        height,
        spp,
        method,
        shadows,
        tolerance,
        threads,
    };
    if let Ok(loaded) = scene.cast::<PyScene>() {
        let scene = &loaded.get().scene;
        return render_to_dict(py, scene, &overrides.settings(scene)?, progress);
    }
    let scene = scene_argument(scene)?;
    render_to_dict(py, &scene, &overrides.settings(&scene)?, progress)
}

/// A path, or TOML text when a `str` holds a newline.
fn scene_argument(scene: &Bound<'_, PyAny>) -> PyResult<Scene> {
    if let Ok(text) = scene.cast::<PyString>() {
        let text = text.to_cow()?;
        if text.contains('\n') {
            return Scene::from_toml_str(&text, ".", "<string>").map_err(scene_error);
        }
    }
    let path: PathBuf = scene.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "scene: expected an arealight.Scene, a path or TOML text, got {}",
            scene
                .get_type()
                .name()
                .map_or_else(|_| "?".into(), |n| n.to_string())
        ))
    })?;
    Scene::load(&path).map_err(scene_error)
}

/// Settings given from Python; `None` keeps the scene's.
struct Overrides<'a> {
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    method: Option<&'a str>,
    shadows: Option<&'a str>,
    tolerance: Option<f64>,
    threads: usize,
}

impl Overrides<'_> {
    /// The scene's settings with the overrides applied and checked, as
    /// `arealight render` applies its options (arealight-cli, render.rs).
    fn settings(&self, scene: &Scene) -> PyResult<RenderSettings> {
        let mut s = RenderSettings::for_scene(scene);
        let (w, h) = (
            f64::from(scene.resolution.width),
            f64::from(scene.resolution.height),
        );
        // One side given: the other follows the scene's aspect ratio.
        let follow = |side: u32, ratio: f64| (f64::from(side) * ratio).round().max(1.0) as u32;
        (s.width, s.height) = match (self.width, self.height) {
            (Some(width), Some(height)) => (width, height),
            (Some(width), None) => (width, follow(width, h / w)),
            (None, Some(height)) => (follow(height, w / h), height),
            (None, None) => (s.width, s.height),
        };
        if s.width == 0 || s.height == 0 {
            return Err(PyValueError::new_err(format!(
                "image size {}x{} has no pixels (width and height must be at least 1)",
                s.width, s.height
            )));
        }
        if let Some(spp) = self.spp {
            s.spp = spp;
        }
        s.threads = self.threads;
        s.method = match self.method {
            Some(method) => parse_method(method, self.tolerance)?,
            // The renderer's default, as on the command line.
            None => parse_method("auto", self.tolerance)?,
        };
        // Check the tolerance now, rather than per material.
        Kernel::new(1.0, s.method).map_err(value_error)?;
        if let Some(text) = self.shadows {
            s.shadows = text
                .parse::<ShadowMode>()
                .map_err(|e| PyValueError::new_err(format!("shadows: {e}")))?;
        }
        Ok(s)
    }
}

/// Renders with the GIL released and packs the image's four buffers.
fn render_to_dict<'py>(
    py: Python<'py>,
    scene: &Scene,
    settings: &RenderSettings,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let reporter = Reporter::new(progress);
    let rendering = py
        .detach(|| {
            // The message only: the error itself is large to pass back.
            render_scene(scene, settings, &|p: Progress| reporter.report(p))
                .map_err(|e| e.to_string())
        })
        .map_err(PyValueError::new_err)?;
    if let Some(error) = reporter.into_error() {
        return Err(error);
    }
    image_dict(py, &rendering.image)
}

/// Calls the Python progress callback every few percent of the rows,
/// from whichever render thread crosses the step, with the GIL taken.
struct Reporter {
    callback: Option<Py<PyAny>>,
    /// A copy of `state.next_step`, to skip the lock on most rows.
    next_step: AtomicUsize,
    state: Mutex<ReporterState>,
}

/// What the reporter has done, changed under its lock so that the calls
/// are in increasing order of rows.
struct ReporterState {
    /// The next step (of `PROGRESS_STEPS`) to report.
    next_step: usize,
    /// The first exception the callback raised; later calls are skipped.
    error: Option<PyErr>,
}

impl Reporter {
    fn new(callback: Option<Py<PyAny>>) -> Self {
        Self {
            callback,
            next_step: AtomicUsize::new(1),
            state: Mutex::new(ReporterState {
                next_step: 1,
                error: None,
            }),
        }
    }

    fn report(&self, p: Progress) {
        let Some(callback) = &self.callback else {
            return;
        };
        let reached = p.rows_done * PROGRESS_STEPS / p.rows_total.max(1);
        if reached < self.next_step.load(Ordering::Relaxed) {
            return;
        }
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        if state.error.is_some() || reached < state.next_step {
            return;
        }
        state.next_step = reached + 1;
        self.next_step.store(reached + 1, Ordering::Relaxed);
        if let Err(e) = Python::attach(|py| callback.call1(py, (p.rows_done, p.rows_total))) {
            state.error = Some(e);
        }
    }

    /// The exception the callback raised, if any.
    fn into_error(self) -> Option<PyErr> {
        self.state.into_inner().ok().and_then(|state| state.error)
    }
}

/// The image's buffers as (H, W, 3) float32 arrays.
fn image_dict<'py>(py: Python<'py>, image: &Image) -> PyResult<Bound<'py, PyDict>> {
    let shape = [image.height as usize, image.width as usize, 3];
    let dict = PyDict::new(py);
    for (name, buffer) in [
        ("radiance", &image.radiance),
        ("diffuse", &image.diffuse),
        ("specular", &image.specular),
        ("emission", &image.emission),
    ] {
        let flat: Vec<f32> = buffer.iter().flatten().copied().collect();
        dict.set_item(name, PyArray1::from_vec(py, flat).reshape(shape)?)?;
    }
    Ok(dict)
}

/// An unreadable file as the matching `OSError` subclass; anything else
/// as a `ValueError`. Both carry the library's message (file, line, field).
fn scene_error(error: SceneError) -> PyErr {
    let message = error.to_string();
    match error.cause.as_ref() {
        SceneErrorCause::Io { error, .. } => io_error(error.kind(), message),
        SceneErrorCause::Syntax(_)
        | SceneErrorCause::Invalid(_)
        | SceneErrorCause::Light(_)
        | SceneErrorCause::Geometry(_) => PyValueError::new_err(message),
    }
}

fn io_error(kind: std::io::ErrorKind, message: String) -> PyErr {
    match kind {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}
