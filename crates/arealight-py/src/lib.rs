//! # arealight for Python
//!
//! The `arealight` Python module: exact, noise-free diffuse (D) and
//! normalised-Phong (S) factors from polygonal area lights on numpy
//! arrays of shading points (Tanaka & Takahashi 1991, eq. 9–12; see
//! `REFERENCES.md`), and the renderer. A light is one outline or a region
//! with holes ([`arealight::Region`]); occluding triangles give exact
//! shadows, the integral over the part of the light each point sees
//! (Tanaka & Takahashi 1997, §3; [`arealight::visible_region`]). The kernel's
//! values are those of `arealight query` to the last bit: the same f64
//! inputs (float32 is widened exactly), the same
//! [`arealight::ShadingPoint`] normalisation, the same
//! [`arealight::Kernel`] and visibility.
//!
//! The GIL is released while shading and rendering; the work runs on all
//! cores (rayon). Errors are Python exceptions carrying the library's
//! message; no panic reaches Python.

use pyo3::prelude::*;

mod convert;
mod render;
mod shade;

/// Exact, noise-free shading from polygonal area lights (Tanaka & Takahashi
/// 1991): D and S on numpy arrays, and the renderer.
#[pymodule]
#[pyo3(name = "arealight")]
fn arealight_module(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    module.add("DEFAULT_TOLERANCE", arealight::DEFAULT_TOLERANCE)?;
    module.add("MAX_EXPONENT", arealight::MAX_EXPONENT)?;
    module.add_class::<shade::PyKernel>()?;
    shade::add_shading(module)?;
    module.add_function(wrap_pyfunction!(shade::shade, module)?)?;
    module.add_class::<render::PyScene>()?;
    module.add_function(wrap_pyfunction!(render::load_scene, module)?)?;
    module.add_function(wrap_pyfunction!(render::render, module)?)?;
    Ok(())
}
