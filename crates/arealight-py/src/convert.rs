//! Array-likes to the kernel's f64 vectors: dtype and shape checks that
//! name the argument, numpy broadcasting of the leading dimensions, and
//! read access by flat point index.

use arealight::weld_triangles;
use arealight::{DVec3, Occluder, PolygonLight, Region};
use numpy::ndarray::{ArrayViewD, IxDyn};
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyAnyMethods, PyList, PyTuple};

/// A float32 or float64 array, borrowed read-only from Python.
pub enum Readonly<'py> {
    /// Single precision, widened to f64 exactly on read.
    F32(PyReadonlyArrayDyn<'py, f32>),
    /// Double precision, read as is.
    F64(PyReadonlyArrayDyn<'py, f64>),
}

impl<'py> Readonly<'py> {
    /// Borrows `obj` as a float32 or float64 array. Arrays of those dtypes
    /// are used in place (any strides); anything else goes through
    /// `numpy.asarray`, and integers (exactly, up to 2^53), float16 and
    /// byte-swapped floats are converted to float64. Other dtypes are a `ValueError` naming `name`.
    pub fn new(py: Python<'py>, name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
            return Ok(Self::F64(array.try_readonly()?));
        }
        if let Ok(array) = obj.cast::<PyArrayDyn<f32>>() {
            return Ok(Self::F32(array.try_readonly()?));
        }
        let numpy = py.import("numpy")?;
        let array = numpy
            .getattr("asarray")?
            .call1((obj,))
            .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers: {e}")))?;
        if let Ok(array) = array.cast::<PyArrayDyn<f64>>() {
            return Ok(Self::F64(array.try_readonly()?));
        }
        if let Ok(array) = array.cast::<PyArrayDyn<f32>>() {
            return Ok(Self::F32(array.try_readonly()?));
        }
        let dtype = array.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
        // Integers, float16 and byte-swapped floats widen to f64 exactly;
        // long double would round, so it is refused.
        if kind == "i" || kind == "u" || (kind == "f" && itemsize <= 8) {
            let converted = array.call_method1("astype", (numpy.getattr("float64")?,))?;
            let converted = converted.cast_into::<PyArrayDyn<f64>>()?;
            return Ok(Self::F64(converted.try_readonly()?));
        }
        let shape: Vec<usize> = array.getattr("shape")?.extract()?;
        Err(PyValueError::new_err(format!(
            "{name}: expected float32 or float64 values, got dtype {} (shape {})",
            dtype.str()?,
            shape_text(&shape)
        )))
    }

    /// The array's shape.
    pub fn shape(&self) -> &[usize] {
        match self {
            Self::F32(a) => a.shape(),
            Self::F64(a) => a.shape(),
        }
    }

    /// Checks that the last axis has length 3 and returns the leading shape.
    pub fn leading_shape(&self, name: &str) -> PyResult<&[usize]> {
        match self.shape().split_last() {
            Some((3, leading)) => Ok(leading),
            _ => Err(PyValueError::new_err(format!(
                "{name}: expected an array of shape (..., 3), got shape {}",
                shape_text(self.shape())
            ))),
        }
    }
}

/// One argument's vectors, ready for reading by flat index over the
/// broadcast shape (C order).
pub enum Vectors<'a> {
    /// A C-contiguous float64 array of the full broadcast shape.
    Flat64(&'a [f64]),
    /// A C-contiguous float32 array of the full broadcast shape.
    Flat32(&'a [f32]),
    /// One vector for every point.
    Single(DVec3),
    /// Anything else (strided or broadcast), gathered in C order.
    Gathered(Vec<DVec3>),
}

impl<'a> Vectors<'a> {
    /// Prepares `array` (leading shape `leading`, last axis 3) for reading
    /// over the broadcast leading shape `shape`; a `MemoryError` when a
    /// broadcast input cannot be gathered.
    pub fn new(array: &'a Readonly<'_>, leading: &[usize], shape: &[usize]) -> PyResult<Self> {
        let count = point_count(shape)?;
        let full: Vec<usize> = shape.iter().copied().chain([3]).collect();
        if leading.iter().product::<usize>() == 1 && count > 0 {
            // The array holds exactly one vector.
            let v: Vec<f64> = match array {
                Readonly::F64(a) => a.as_array().iter().copied().collect(),
                Readonly::F32(a) => a.as_array().iter().map(|&x| f64::from(x)).collect(),
            };
            return Ok(Self::Single(DVec3::new(v[0], v[1], v[2])));
        }
        // `as_slice` also accepts Fortran order: only C order reads by
        // flat index.
        if leading == shape {
            match array {
                Readonly::F64(a) if a.is_c_contiguous() => {
                    if let Ok(slice) = a.as_slice() {
                        return Ok(Self::Flat64(slice));
                    }
                }
                Readonly::F32(a) if a.is_c_contiguous() => {
                    if let Ok(slice) = a.as_slice() {
                        return Ok(Self::Flat32(slice));
                    }
                }
                Readonly::F64(_) | Readonly::F32(_) => {}
            }
        }
        Ok(Self::Gathered(match array {
            Readonly::F64(a) => gather(a.as_array(), &full, count, |x| x)?,
            Readonly::F32(a) => gather(a.as_array(), &full, count, f64::from)?,
        }))
    }

    /// The vector of point `i` (flat index over the broadcast shape).
    #[inline]
    pub fn get(&self, i: usize) -> DVec3 {
        match self {
            Self::Flat64(s) => DVec3::new(s[3 * i], s[3 * i + 1], s[3 * i + 2]),
            Self::Flat32(s) => DVec3::new(
                f64::from(s[3 * i]),
                f64::from(s[3 * i + 1]),
                f64::from(s[3 * i + 2]),
            ),
            Self::Single(v) => *v,
            Self::Gathered(v) => v[i],
        }
    }
}

/// The `count` vectors of `view` broadcast to `full` (leading shape and
/// 3), in C order. The caller has checked that the shapes broadcast.
fn gather<T: Copy>(
    view: ArrayViewD<'_, T>,
    full: &[usize],
    count: usize,
    widen: impl Fn(T) -> f64,
) -> PyResult<Vec<DVec3>> {
    let mut vectors = allocate(count, "a broadcast input's vectors")?;
    let Some(broadcast) = view.broadcast(IxDyn(full)) else {
        debug_assert!(false, "shapes were checked to broadcast");
        return Err(PyValueError::new_err("shapes cannot be broadcast together"));
    };
    vectors.extend(
        broadcast
            .rows()
            .into_iter()
            .map(|r| DVec3::new(widen(r[0]), widen(r[1]), widen(r[2]))),
    );
    Ok(vectors)
}

/// Number of points in `shape`, or a `ValueError` if it overflows.
pub fn point_count(shape: &[usize]) -> PyResult<usize> {
    shape
        .iter()
        .try_fold(1usize, |product, &n| product.checked_mul(n))
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "the broadcast shape {} has too many points",
                shape_text(shape)
            ))
        })
}

/// An empty vector with room for `count` items, or a `MemoryError` naming
/// `what` (numpy's behaviour for an array too large to allocate).
pub fn allocate<T>(count: usize, what: &str) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(count).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "cannot allocate {what} for {count} points"
        ))
    })?;
    Ok(v)
}

/// The numpy broadcast of the leading shapes `shapes` (each named for
/// the error), or a `ValueError` listing them all.
pub fn broadcast_shape(shapes: &[(&str, &[usize])]) -> PyResult<Vec<usize>> {
    let ndim = shapes.iter().map(|(_, s)| s.len()).max().unwrap_or(0);
    let mut result = vec![1usize; ndim];
    for (axis, size) in result.iter_mut().enumerate() {
        // Axis `axis` of the result, aligned from the right.
        let mut chosen: Option<usize> = None;
        for (_, shape) in shapes {
            let Some(offset) = (axis + shape.len()).checked_sub(ndim) else {
                continue;
            };
            let n = shape[offset];
            if n == 1 {
                continue;
            }
            match chosen {
                None => chosen = Some(n),
                Some(m) if m == n => {}
                Some(_) => {
                    let listed: Vec<String> = shapes
                        .iter()
                        .map(|(name, s)| {
                            let with3: Vec<usize> = s.iter().copied().chain([3]).collect();
                            format!("{name} {}", shape_text(&with3))
                        })
                        .collect();
                    return Err(PyValueError::new_err(format!(
                        "shapes cannot be broadcast together: {}",
                        listed.join(", ")
                    )));
                }
            }
        }
        *size = chosen.unwrap_or(1);
    }
    Ok(result)
}

/// The light: one outline, a (K, 3) array-like (validated as a
/// [`PolygonLight`], as `arealight query` does), or a region with holes, a
/// list of (K, 3) array-likes or a (C, K, 3) array (validated by
/// [`Region::new`]: outer boundaries counter-clockwise seen from the front,
/// holes clockwise).
pub fn light(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Region> {
    let light_error = |e: arealight::Error| PyValueError::new_err(format!("light: {e}"));
    if let Some(items) = contour_list(py, obj)? {
        let contours = items
            .iter()
            .enumerate()
            .map(|(i, item)| vertices(py, &format!("light[{i}]"), item, CONTOUR_SHAPE))
            .collect::<PyResult<Vec<_>>>()?;
        return Region::new(contours).map_err(light_error);
    }
    let array = Readonly::new(py, "light", obj)?;
    if let [count, k, 3] = *array.shape() {
        // A (C, K, 3) array: C contours of K vertices each.
        let leading = [count, k];
        let vectors = Vectors::new(&array, &leading, &leading)?;
        let contours = (0..count)
            .map(|c| (0..k).map(|j| vectors.get(c * k + j)).collect())
            .collect();
        return Region::new(contours).map_err(light_error);
    }
    let outline = vertices_of(&array, "light", LIGHT_SHAPE)?;
    Ok(PolygonLight::new(outline)
        .map_err(light_error)?
        .region()
        .clone())
}

/// What `light` must look like, for the shape error.
const LIGHT_SHAPE: &str = "(K, 3) (one outline, K vertices), a list of (K, 3) arrays \
     or a (C, K, 3) array (a region: outer boundaries counter-clockwise seen from the front, \
     holes clockwise)";

/// What one contour of a region must look like.
const CONTOUR_SHAPE: &str = "(K, 3) (one contour, K vertices)";

/// The items of `obj` when it is a list or tuple of contours: empty, or
/// its first item is itself two-dimensional (a list of vertices).
fn contour_list<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
) -> PyResult<Option<Vec<Bound<'py, PyAny>>>> {
    if !(obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>()) {
        return Ok(None);
    }
    let items: Vec<Bound<'py, PyAny>> = obj.try_iter()?.collect::<PyResult<_>>()?;
    let Some(first) = items.first() else {
        return Ok(Some(items));
    };
    // numpy cannot size a ragged first item (a list of vertices of
    // different lengths): it is a contour, reported by its index.
    let ndim: usize = match py.import("numpy")?.getattr("ndim")?.call1((first,)) {
        Ok(n) => n.extract()?,
        Err(_) => return Ok(Some(items)),
    };
    Ok((ndim >= 2).then_some(items))
}

/// The vertices of one (K, 3) array-like named `name`.
fn vertices(
    py: Python<'_>,
    name: &str,
    obj: &Bound<'_, PyAny>,
    expected: &str,
) -> PyResult<Vec<DVec3>> {
    vertices_of(&Readonly::new(py, name, obj)?, name, expected)
}

/// The vertices of a borrowed array named `name`, which must be (K, 3);
/// `expected` describes that shape in the error.
fn vertices_of(array: &Readonly<'_>, name: &str, expected: &str) -> PyResult<Vec<DVec3>> {
    let shape = array.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name}: expected an array of shape {expected}, got shape {}",
            shape_text(&shape)
        )));
    }
    let full = [shape[0]];
    let vectors = Vectors::new(array, &full, &full)?;
    Ok((0..shape[0]).map(|i| vectors.get(i)).collect())
}

/// Occluding triangles from an (M, 3, 3) array-like (M triangles, three
/// corners each, either orientation), welded into a mesh once
/// ([`weld_triangles`], as [`arealight::Kernel::shade_occluded`] does per
/// call). A non-finite corner is a `ValueError` naming the triangle and
/// corner.
pub fn occluders(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Occluder>> {
    let array = Readonly::new(py, "occluders", obj)?;
    let shape = array.shape().to_vec();
    if shape.len() != 3 || shape[1] != 3 || shape[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "occluders: expected an array of shape (M, 3, 3) (M triangles, 3 corners each), \
             got shape {}",
            shape_text(&shape)
        )));
    }
    let corners = [shape[0], 3];
    let vectors = Vectors::new(&array, &corners, &corners)?;
    let triangles: Vec<[DVec3; 3]> = (0..shape[0])
        .map(|t| [0, 1, 2].map(|k| vectors.get(3 * t + k)))
        .collect();
    weld_triangles(&triangles).map_err(|e| match e {
        arealight::Error::NonFinite { index, value, .. } => PyValueError::new_err(format!(
            "occluders: triangle {}, corner {} has a non-finite coordinate: [{}, {}, {}]",
            index / 3,
            index % 3,
            value[0],
            value[1],
            value[2]
        )),
        other => PyValueError::new_err(format!("occluders: {other}")),
    })
}

/// A shape as Python prints it: `(4, 3)`, `(3,)`, `()`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// The multi-index of flat index `i` in C order over `shape`.
pub fn unravel(mut i: usize, shape: &[usize]) -> Vec<usize> {
    let mut index = vec![0; shape.len()];
    for (slot, &n) in index.iter_mut().zip(shape).rev() {
        if n > 0 {
            *slot = i % n;
            i /= n;
        }
    }
    index
}
