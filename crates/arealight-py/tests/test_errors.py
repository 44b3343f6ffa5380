"""Every error path: a Python exception naming what is wrong and where."""

import numpy as np
import pytest

import arealight

QUAD = np.array([[-0.5, -0.5, 2.0], [-0.5, 0.5, 2.0], [0.5, 0.5, 2.0], [0.5, -0.5, 2.0]])
POINTS = np.zeros((4, 3))
UP = [0.0, 0.0, 1.0]


@pytest.fixture(scope="module")
def kernel():
    return arealight.Kernel(16.0)


@pytest.mark.parametrize("argument", ["points", "normals", "views"])
@pytest.mark.parametrize("shape", [(4, 2), (3, 4), (), (4, 3, 1)])
def test_wrong_shape_names_argument_and_shape(kernel, argument, shape):
    args = {"points": POINTS, "normals": UP, "views": UP}
    args[argument] = np.ones(shape)
    with pytest.raises(ValueError) as error:
        kernel.shade(QUAD, args["points"], args["normals"], args["views"])
    message = str(error.value)
    assert message.startswith(f"{argument}: expected an array of shape (..., 3)"), message
    assert f"got shape {np.ones(shape).shape}" in message, message


@pytest.mark.parametrize("argument", ["points", "normals", "views", "light"])
@pytest.mark.parametrize("dtype", [np.complex128, np.bool_, "U3", object])
def test_wrong_dtype_names_argument_and_dtype(kernel, argument, dtype):
    args = {"light": QUAD, "points": POINTS, "normals": UP, "views": UP}
    args[argument] = np.ones_like(np.asarray(args[argument]), dtype=dtype)
    with pytest.raises(ValueError) as error:
        kernel.shade(args["light"], args["points"], args["normals"], args["views"])
    message = str(error.value)
    assert message.startswith(f"{argument}: "), message
    assert "float32 or float64" in message or "not an array of numbers" in message, message


def test_ragged_input_is_a_value_error(kernel):
    with pytest.raises(ValueError, match="^points: not an array of numbers"):
        kernel.shade(QUAD, [[0, 0, 0], [0, 0]], UP, UP)


def test_shapes_that_do_not_broadcast(kernel):
    with pytest.raises(ValueError) as error:
        kernel.shade(QUAD, np.zeros((4, 3)), np.ones((5, 3)), np.ones((2, 1, 3)))
    assert str(error.value) == (
        "shapes cannot be broadcast together: points (4, 3), normals (5, 3), views (2, 1, 3)"
    )


@pytest.mark.parametrize(
    "argument,value,problem",
    [
        ("points", [0.0, np.inf, 0.0], "has a non-finite coordinate: [0, inf, 0]"),
        ("normals", [0.0, 0.0, np.nan], "has a non-finite coordinate: [0, 0, NaN]"),
        ("views", [0.0, 0.0, 0.0], "has zero length: [0, 0, 0]"),
        ("normals", [0.0, 0.0, 0.0], "has zero length: [0, 0, 0]"),
    ],
)
def test_bad_vector_names_argument_index_and_value(kernel, argument, value, problem):
    args = {
        "points": np.zeros((3, 4, 3)),
        "normals": np.tile(UP, (3, 4, 1)),
        "views": np.tile(UP, (3, 4, 1)),
    }
    args[argument][2, 1] = value
    args[argument][2, 3] = value  # a later bad point: the first one is reported
    with pytest.raises(ValueError) as error:
        kernel.shade(QUAD, args["points"], args["normals"], args["views"])
    assert str(error.value) == f"{argument}: the vector at index [2, 1] {problem}"


def test_bad_broadcast_vector_says_the_index_is_in_the_broadcast_shape(kernel):
    with pytest.raises(ValueError) as error:
        kernel.shade(QUAD, np.zeros((5, 3)), [0, 0, 0], UP)
    assert str(error.value) == (
        "normals: the vector at index [0] has zero length: [0, 0, 0] "
        "(index into the broadcast shape (5,); normals has shape (3,))"
    )


def test_first_bad_point_is_found_across_batches(kernel):
    points = np.zeros((200_000, 3))
    points[150_123] = np.nan
    points[199_999] = np.nan
    with pytest.raises(ValueError, match=r"^points: the vector at index \[150123\]"):
        kernel.shade(QUAD, points, UP, UP)


SHAPE_MESSAGE = (
    "light: expected an array of shape (K, 3) (one outline, K vertices), a list of (K, 3) "
    "arrays or a (C, K, 3) array (a region: outer boundaries counter-clockwise seen from the "
    "front, holes clockwise), got shape "
)


@pytest.mark.parametrize(
    "light,message",
    [
        (np.zeros((4, 2)), SHAPE_MESSAGE + "(4, 2)"),
        (np.zeros((4,)), SHAPE_MESSAGE + "(4,)"),
        (np.zeros((2, 4, 3, 1)), SHAPE_MESSAGE + "(2, 4, 3, 1)"),
        (QUAD[:2], "light: light polygon needs at least 3 distinct, non-collinear vertices (has 2 distinct)"),
        ([[0, 0, 1], [1, 0, 1], [2, 0, 1]], "light: light polygon has zero area (its vertices are collinear)"),
        ([[0, 0, 1], [1, 0, 1], [1, 1, 1.5], [0, 1, 1]], "light: light polygon is not planar: vertex"),
        ([[0, 0, 1], [1, np.nan, 1], [1, 1, 1]], "light: light vertex 1 has a non-finite coordinate"),
    ],
)
def test_bad_light(kernel, light, message):
    with pytest.raises(ValueError) as error:
        kernel.shade(light, POINTS, UP, UP)
    assert str(error.value).startswith(message), str(error.value)


@pytest.mark.parametrize(
    "args,message",
    [
        ((-1.0,), "Phong exponent must be finite and in [0, 100000], got -1"),
        ((float("nan"),), "Phong exponent must be finite and in [0, 100000], got NaN"),
        ((2e5,), "Phong exponent must be finite and in [0, 100000], got 200000"),
        ((2.5, "exact"), "exact mode needs an integer exponent, got 2.5"),
        ((8.0, "chebyshev", 0.5), "tolerance must be in"),
        ((8.0, "chebyshev:-1"), "tolerance must be in"),
        ((8.0, "exact", 1e-3), "tolerance applies to the chebyshev and auto methods only, not to exact"),
        ((8.0, "simpson"), 'method: unknown method "simpson"'),
        ((8.0, "points:0"), "points: count: needs at least 1 point light, got 0"),
        ((8.0, "mc:x"), 'method: cannot read sample count "x"'),
    ],
)
def test_bad_kernel_parameters(args, message):
    with pytest.raises(ValueError) as error:
        arealight.Kernel(*args)
    assert str(error.value).startswith(message), str(error.value)
    with pytest.raises(ValueError):
        arealight.shade(QUAD, POINTS, UP, UP, *args)


def test_wrong_argument_types_are_type_errors():
    with pytest.raises(TypeError):
        arealight.Kernel("sixty-four")
    with pytest.raises(TypeError):
        arealight.Kernel(8.0, method=3)


def test_a_broadcast_too_large_to_hold_is_an_error_not_a_crash(kernel):
    # Views of size-one axes broadcast to 2^40 x 2^40 points: far more than
    # any machine holds. numpy raises for such arrays; so does shade.
    huge = np.broadcast_to(np.zeros(3), (2**40, 1, 3))
    wide = np.broadcast_to(np.array(UP), (2**40, 3))
    with pytest.raises((MemoryError, ValueError)) as error:
        kernel.shade(QUAD, huge, wide, UP)
    assert "points" in str(error.value) or "too many" in str(error.value), str(error.value)


# Regions: a list of (K, 3) contours, outer boundaries counter-clockwise seen
# from the front (here from below), holes clockwise.
def square(cx, cy, half, z=2.0):
    return [[cx - half, cy - half, z], [cx - half, cy + half, z], [cx + half, cy + half, z], [cx + half, cy - half, z]]


# An outline whose edge 0-1 crosses its edge 2-3 (lobes of unequal area, so
# the net area does not cancel).
BOWTIE = [[0, 0, 2.0], [3, 1.5, 2.0], [3, 0, 2.0], [0, 1, 2.0]]


@pytest.mark.parametrize(
    "light,message",
    [
        ([], "light: a region needs at least one contour, got none"),
        ([QUAD, np.zeros((4, 2))], "light[1]: expected an array of shape (K, 3) (one contour, K vertices), got shape (4, 2)"),
        ([QUAD, np.zeros((4, 3, 1))], "light[1]: expected an array of shape (K, 3) (one contour, K vertices), got shape (4, 3, 1)"),
        ([QUAD, [[0, 0, 2], [1, 0, 2]]], "light: contour 1: light polygon needs at least 3 distinct"),
        ([QUAD, np.array(square(0, 0, 0.1), dtype=complex)], "light[1]: expected float32 or float64 values, got dtype complex128"),
        ([QUAD, [[0, 0, 2], [0.1, 0.1]]], "light[1]: not an array of numbers"),
        (BOWTIE, "light: light polygon is self-intersecting: its edge 0\u20131 crosses its edge 2\u20133"),
        ([QUAD, BOWTIE[::-1]], "light: contour 1: light polygon is self-intersecting: its edge"),
        ([QUAD, square(2.0, 0.0, 0.1)[::-1]], "light: contour 1 of 2 is not inside an outer boundary"),
        ([QUAD, square(0.5, 0.0, 0.2)[::-1]], "light: contours cross: edge 2\u20133 of contour 0 crosses edge 1\u20132 of contour 1"),
        ([QUAD, square(0.0, 0.0, 0.2, z=2.5)[::-1]], "light: contour 0: light polygon is not planar"),
        ([QUAD, square(0.0, 0.0, 0.2)], "light: contour 1 of 2 overlaps another contour (winding number 2)"),
        (np.zeros((2, 4, 3)), "light: contour 0: light polygon needs at least 3 distinct"),
    ],
)
def test_bad_region(kernel, light, message):
    with pytest.raises(ValueError) as error:
        kernel.shade(light, POINTS, UP, UP)
    assert str(error.value).startswith(message), str(error.value)


@pytest.mark.parametrize("shape", [(2, 3), (2, 3, 2), (3, 3), (2, 4, 3), (1, 3, 3, 1), ()])
def test_occluders_of_the_wrong_shape(kernel, shape):
    with pytest.raises(ValueError) as error:
        kernel.shade(QUAD, POINTS, UP, UP, occluders=np.zeros(shape))
    assert str(error.value) == (
        "occluders: expected an array of shape (M, 3, 3) (M triangles, 3 corners each), "
        f"got shape {np.zeros(shape).shape}"
    )


def test_occluders_of_the_wrong_dtype(kernel):
    with pytest.raises(ValueError, match="^occluders: expected float32 or float64 values, got dtype complex128"):
        kernel.shade(QUAD, POINTS, UP, UP, occluders=np.zeros((2, 3, 3), dtype=complex))
    with pytest.raises(ValueError, match="^occluders: not an array of numbers"):
        arealight.shade(QUAD, POINTS, UP, UP, 8.0, occluders=[[[0, 0, 1], [1, 0, 1], [0, 1]]])


def test_non_finite_occluder_names_triangle_and_corner(kernel):
    occluders = np.zeros((3, 3, 3)) + [0.0, 0.0, 1.0]
    occluders[1, 2] = [0.0, np.inf, 1.0]
    with pytest.raises(ValueError) as error:
        kernel.shade(QUAD, POINTS, UP, UP, occluders=occluders)
    assert str(error.value) == "occluders: triangle 1, corner 2 has a non-finite coordinate: [0, inf, 1]"


@pytest.mark.parametrize(
    "shadows,message",
    [
        ("soft", "shadows: unknown shadow mode `soft`"),
        ("rays:0", "shadows: `rays:0`: the number of shadow rays must be at least 1"),
        ("ratio:x", "shadows: `ratio:x`: the number of shadow rays N in `ratio:N` must be a positive integer"),
        ("rays:4:-1", "shadows: `rays:4:-1`: the seed in `rays:N:SEED` must be a non-negative integer"),
    ],
)
def test_bad_shadow_mode(shadows, message):
    import pathlib

    scene = pathlib.Path(__file__).resolve().parents[3] / "scenes" / "fig5a.toml"
    with pytest.raises(ValueError) as error:
        arealight.render(scene, width=8, height=6, shadows=shadows)
    assert str(error.value).startswith(message), str(error.value)
    with pytest.raises(ValueError):
        arealight.load_scene(scene).render(width=8, height=6, shadows=shadows)
