//! `Kernel` and `shade`: D and S over numpy arrays of shading points.

use arealight::visible_region;
use arealight::{Error, Kernel, Method, Occluder, Region, ShadingPoint, DEFAULT_TOLERANCE};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use rayon::prelude::*;

use crate::convert::{
    self, allocate, broadcast_shape, point_count, shape_text, unravel, Readonly, Vectors,
};

/// Points per rayon task: large enough that scheduling costs nothing
/// next to the kernel (~1 µs a point), small enough to balance two cores.
const CHUNK: usize = 256;

/// The work is cut into about this many batches, between which the GIL
/// is taken back to report progress and check for Ctrl-C.
const PROGRESS_STEPS: usize = 50;

/// Fewest points in a batch, so that small calls run as one.
const MIN_BATCH: usize = 16 * 1024;

/// Exact, noise-free D and S for one Phong exponent and method.
///
/// Kernel(exponent, method="chebyshev", tolerance=None)
///
/// `method` is one of "chebyshev" (the paper's method, |S error| <= tolerance),
/// "chebyshev:TOL", "exact" (integer exponents), "points:K" (K point lights)
/// or "mc:N" / "mc:N:SEED" (Monte Carlo, N samples per point), as on the
/// command line. `tolerance` (Chebyshev and "auto") defaults to 1e-6. Building
/// the kernel tabulates the Chebyshev series once (milliseconds); build
/// one per exponent and reuse it.
#[pyclass(frozen, module = "arealight", name = "Kernel")]
pub struct PyKernel {
    kernel: Kernel,
}

#[pymethods]
impl PyKernel {
    #[new]
    #[pyo3(signature = (exponent, method = "chebyshev", tolerance = None))]
    fn new(exponent: f64, method: &str, tolerance: Option<f64>) -> PyResult<Self> {
        let method = parse_method(method, tolerance)?;
        let kernel = Kernel::new(exponent, method).map_err(value_error)?;
        Ok(Self { kernel })
    }

    /// The Phong exponent n.
    #[getter]
    fn exponent(&self) -> f64 {
        self.kernel.exponent()
    }

    /// The method, in the form `Kernel` accepts ("chebyshev", "exact",
    /// "points:K", "mc:N:SEED").
    #[getter]
    fn method(&self) -> String {
        method_name(self.kernel.method())
    }

    /// The Chebyshev method's bound on |S error|; None for other methods.
    #[getter]
    fn tolerance(&self) -> Option<f64> {
        match self.kernel.method() {
            Method::Chebyshev { tolerance } | Method::Auto { tolerance } => Some(tolerance),
            _ => None,
        }
    }

    fn __repr__(&self) -> String {
        match self.tolerance() {
            Some(t) => format!(
                "Kernel({:?}, method='{}', tolerance={t:e})",
                self.exponent(),
                self.method()
            ),
            None => format!("Kernel({:?}, method='{}')", self.exponent(), self.method()),
        }
    }

    /// D and S at every shading point for `light`: a (K, 3) array of
    /// vertices counter-clockwise seen from the emitting side (one
    /// outline), or a region with holes, a list of (K, 3) arrays (or one
    /// (C, K, 3) array) on one plane: outer boundaries counter-clockwise
    /// seen from the front, holes clockwise, pieces disjoint.
    /// `points`, `normals` and `views` (from the point toward the viewer)
    /// are array-likes of shape (..., 3), float32 or float64, broadcast
    /// against each other; normals and views need not be unit length.
    /// `occluders`, an (M, 3, 3) array of triangles (either orientation),
    /// gives exact shadows: D and S over the part of the light that each
    /// point sees past them (an exact polygon boolean per point; the cost
    /// grows with M, as every triangle is tested against every point).
    /// Returns Shading(diffuse, specular): two float64 arrays of the
    /// broadcast shape. `progress(done, total)`, if given, is called every
    /// few percent with the GIL held; an exception it raises stops the work.
    /// The GIL is released while shading, on all cores.
    #[pyo3(signature = (light, points, normals, views, *, occluders = None, progress = None))]
    #[allow(clippy::too_many_arguments)] // The Python signature.
    fn shade<'py>(
        &self,
        py: Python<'py>,
        light: &Bound<'py, PyAny>,
        points: &Bound<'py, PyAny>,
        normals: &Bound<'py, PyAny>,
        views: &Bound<'py, PyAny>,
        occluders: Option<&Bound<'py, PyAny>>,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let light = convert::light(py, light)?;
        let occluders = occluders.map(|o| convert::occluders(py, o)).transpose()?;
        let inputs = [
            Readonly::new(py, "points", points)?,
            Readonly::new(py, "normals", normals)?,
            Readonly::new(py, "views", views)?,
        ];
        let leading = [
            inputs[0].leading_shape("points")?,
            inputs[1].leading_shape("normals")?,
            inputs[2].leading_shape("views")?,
        ];
        let shape = broadcast_shape(&[
            ("points", leading[0]),
            ("normals", leading[1]),
            ("views", leading[2]),
        ])?;
        let count = point_count(&shape)?;
        let mut diffuse = allocate(count, "D")?;
        let mut specular = allocate(count, "S")?;
        diffuse.resize(count, 0.0);
        specular.resize(count, 0.0);
        let vectors = Points {
            position: Vectors::new(&inputs[0], leading[0], &shape)?,
            normal: Vectors::new(&inputs[1], leading[1], &shape)?,
            view: Vectors::new(&inputs[2], leading[2], &shape)?,
        };
        let batch = count.div_ceil(PROGRESS_STEPS).max(MIN_BATCH);
        let mut start = 0;
        while start < count {
            let end = (start + batch).min(count);
            let work = Batch {
                kernel: &self.kernel,
                light: &light,
                occluders: occluders.as_deref(),
                points: &vectors,
                start,
            };
            let (d, s) = (&mut diffuse[start..end], &mut specular[start..end]);
            py.detach(|| work.run(d, s))
                .map_err(|failure| failure.to_py(&vectors, &shape, leading))?;
            start = end;
            if let Some(callback) = progress {
                callback.call1((end, count))?;
            }
            py.check_signals()?;
        }
        let diffuse = PyArray1::from_vec(py, diffuse).reshape(shape.clone())?;
        let specular = PyArray1::from_vec(py, specular).reshape(shape)?;
        shading_tuple(py)?.call1((diffuse, specular))
    }
}

/// The three inputs, read by flat point index.
struct Points<'a> {
    position: Vectors<'a>,
    normal: Vectors<'a>,
    view: Vectors<'a>,
}

/// Points `start..start + d.len()` to shade.
struct Batch<'a> {
    kernel: &'a Kernel,
    light: &'a Region,
    /// Occluding triangles, welded: exact shadows when given.
    occluders: Option<&'a [Occluder]>,
    points: &'a Points<'a>,
    start: usize,
}

/// The first shading point the kernel rejected.
struct Failure {
    /// Flat index over the broadcast shape.
    index: usize,
    error: Error,
}

impl Batch<'_> {
    /// Fills `d` and `s` in parallel; on bad input, the lowest failing
    /// index (the result does not depend on the scheduling).
    fn run(&self, d: &mut [f64], s: &mut [f64]) -> Result<(), Failure> {
        let first = d
            .par_chunks_mut(CHUNK)
            .zip(s.par_chunks_mut(CHUNK))
            .enumerate()
            .filter_map(|(c, (d, s))| self.chunk(self.start + c * CHUNK, d, s).err())
            .min_by_key(|failure| failure.index);
        first.map_or(Ok(()), Err)
    }

    fn chunk(&self, start: usize, d: &mut [f64], s: &mut [f64]) -> Result<(), Failure> {
        for (j, (d, s)) in d.iter_mut().zip(s.iter_mut()).enumerate() {
            let i = start + j;
            let point = ShadingPoint::new(
                self.points.position.get(i),
                self.points.normal.get(i),
                self.points.view.get(i),
            )
            .map_err(|error| Failure { index: i, error })?;
            let shading = match self.occluders {
                None => self.kernel.shade(self.light, &point),
                // What `Kernel::shade_occluded` does, with the triangles
                // welded once for all points instead of once per point.
                Some(occluders) => {
                    let visibility = visible_region(self.light, &point, occluders)
                        .map_err(|error| Failure { index: i, error })?;
                    self.kernel
                        .shade_visibility(self.light, &point, &visibility)
                }
            };
            (*d, *s) = (shading.diffuse, shading.specular);
        }
        Ok(())
    }
}

impl Failure {
    /// A `ValueError` naming the argument, the point's index and the vector.
    fn to_py(&self, points: &Points<'_>, shape: &[usize], leading: [&[usize]; 3]) -> PyErr {
        let index: Vec<String> = unravel(self.index, shape)
            .iter()
            .map(usize::to_string)
            .collect();
        let index = format!("[{}]", index.join(", "));
        let (name, position) = match &self.error {
            Error::NonFinite { what: "point", .. } => ("points", 0),
            Error::NonFinite { what: "normal", .. } | Error::ZeroLength { what: "normal" } => {
                ("normals", 1)
            }
            Error::NonFinite { what: "view", .. } | Error::ZeroLength { what: "view" } => {
                ("views", 2)
            }
            other => return PyValueError::new_err(format!("point {index}: {other}")),
        };
        let value = [&points.position, &points.normal, &points.view][position].get(self.index);
        let problem = match self.error {
            Error::ZeroLength { .. } => "has zero length",
            _ => "has a non-finite coordinate",
        };
        let context = if leading[position] == shape {
            String::new()
        } else {
            format!(
                " (index into the broadcast shape {}; {name} has shape {})",
                shape_text(shape),
                shape_text(
                    &leading[position]
                        .iter()
                        .copied()
                        .chain([3])
                        .collect::<Vec<_>>()
                )
            )
        };
        PyValueError::new_err(format!(
            "{name}: the vector at index {index} {problem}: [{}, {}, {}]{context}",
            value.x, value.y, value.z
        ))
    }
}

/// One-off form of `Kernel(exponent, method, tolerance).shade(light,
/// points, normals, views, occluders=occluders)`. Build a `Kernel` instead
/// when shading with the same exponent more than once: the Chebyshev
/// table takes milliseconds.
#[pyfunction]
#[pyo3(signature = (light, points, normals, views, exponent, method = "chebyshev", tolerance = None, *, occluders = None, progress = None))]
#[allow(clippy::too_many_arguments)] // The Python signature.
pub fn shade<'py>(
    py: Python<'py>,
    light: &Bound<'py, PyAny>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    views: &Bound<'py, PyAny>,
    exponent: f64,
    method: &str,
    tolerance: Option<f64>,
    occluders: Option<&Bound<'py, PyAny>>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    PyKernel::new(exponent, method, tolerance)?
        .shade(py, light, points, normals, views, occluders, progress)
}

/// `method` as the command line reads it, with `tolerance` replacing the
/// Chebyshev method's (as `arealight query` does); a tolerance given with
/// another method is an error.
pub fn parse_method(method: &str, tolerance: Option<f64>) -> PyResult<Method> {
    let parsed: Method = method.parse().map_err(value_error)?;
    match (parsed, tolerance) {
        (Method::Chebyshev { .. }, Some(tolerance)) => Ok(Method::Chebyshev { tolerance }),
        (Method::Auto { .. }, Some(tolerance)) => Ok(Method::Auto { tolerance }),
        (parsed, None) => Ok(parsed),
        (other, Some(_)) => Err(PyValueError::new_err(format!(
            "tolerance applies to the chebyshev and auto methods only, not to {other}"
        ))),
    }
}

/// The string `parse_method` reads back to `method`.
pub fn method_name(method: Method) -> String {
    match method {
        Method::Chebyshev { tolerance } if tolerance == DEFAULT_TOLERANCE => "chebyshev".into(),
        Method::Chebyshev { tolerance } => format!("chebyshev:{tolerance:e}"),
        Method::Auto { tolerance } if tolerance == DEFAULT_TOLERANCE => "auto".into(),
        Method::Auto { tolerance } => format!("auto:{tolerance:e}"),
        Method::Exact => "exact".into(),
        Method::Points { count } => format!("points:{count}"),
        Method::MonteCarlo { samples, seed } => format!("mc:{samples}:{seed}"),
        // Methods added to the library later: their description.
        other => other.to_string(),
    }
}

/// A kernel error as a `ValueError` with the library's message.
pub fn value_error(error: Error) -> PyErr {
    PyValueError::new_err(error.to_string())
}

/// The `Shading` named tuple type, made once.
fn shading_tuple(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static SHADING: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    SHADING
        .get_or_try_init(py, || {
            let namedtuple = py.import("collections")?.getattr("namedtuple")?;
            let kwargs = pyo3::types::PyDict::new(py);
            kwargs.set_item("module", "arealight")?;
            let class = namedtuple.call(("Shading", ("diffuse", "specular")), Some(&kwargs))?;
            class.setattr(
                "__doc__",
                "D and S at every shading point: two float64 arrays of the broadcast shape.\n\n\
                 diffuse: D = (1/pi) * integral of max(0, N.u) over the light (Lambert).\n\
                 specular: S = ((n+1)/(2 pi)) * integral of max(0, E_r.u)^n over the light \
                 above the horizon, N.u > 0 (normalised Phong).",
            )?;
            Ok::<_, PyErr>(class.unbind())
        })
        .map(|class| class.bind(py))
}

/// Registers `Shading` on the module.
pub fn add_shading(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("Shading", shading_tuple(module.py())?)
}
