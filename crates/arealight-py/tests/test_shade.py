"""Values, broadcasting and dtypes of Kernel.shade and shade.

The reference is `arealight query` (the command-line tool reading JSON
lines): the module must give its values to the last bit for the same f64
inputs, since both normalise N and E the same way and run the same kernel.
"""

import _thread
import json
import signal
import threading
import time
import zlib

import numpy as np
import pytest

import arealight
from conftest import run

# A 1 x 1 ceiling light at height 2, counter-clockwise seen from below.
QUAD = np.array([[-0.5, -0.5, 2.0], [-0.5, 0.5, 2.0], [0.5, 0.5, 2.0], [0.5, -0.5, 2.0]])
# A tilted triangle and a concave L-shaped hexagon, both facing down.
TRIANGLE = np.array([[-1.0, 0.2, 1.5], [0.3, 1.1, 2.5], [0.8, -0.9, 1.8]])
L_SHAPE = np.array(
    [[0, 0, 1.2], [0, 1, 1.2], [0.5, 1, 1.2], [0.5, 0.5, 1.2], [1, 0.5, 1.2], [1, 0, 1.2]],
    dtype=float,
)
LIGHTS = {"quad": QUAD, "triangle": TRIANGLE, "l-shape": L_SHAPE}


def bits(a) -> np.ndarray:
    """The float64 values' bit patterns, so that -0.0 != 0.0 and NaN == NaN."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def random_points(count: int, seed: int):
    """Shading points around and below the lights; normals and views of random lengths."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1.5, 1.5, (count, 3))
    points[:, 2] = rng.uniform(-0.5, 1.0, count)  # some above the lights' planes: zero
    normals = rng.normal(size=(count, 3)) * rng.uniform(0.01, 100.0, (count, 1))
    normals[:, 2] = np.abs(normals[:, 2]) + 0.1
    views = rng.normal(size=(count, 3)) * rng.uniform(0.01, 100.0, (count, 1))
    views[:, 2] = np.abs(views[:, 2])
    return points, normals, views


def query(cli, light, points, normals, views, exponent, method=None, tolerance=None):
    """`arealight query`'s D and S, one JSON line per point."""
    lines = []
    for p, n, v in zip(points, normals, views):
        q = {
            "point": [float(x) for x in p],
            "normal": [float(x) for x in n],
            "view": [float(x) for x in v],
            "light": [[float(x) for x in vertex] for vertex in light],
            "exponent": float(exponent),
        }
        if method is not None:
            q["method"] = method
        if tolerance is not None:
            q["tolerance"] = tolerance
        lines.append(json.dumps(q))
    done = run(cli, "query", stdin="\n".join(lines) + "\n")
    assert done.returncode == 0, done.stdout + done.stderr
    replies = [json.loads(line) for line in done.stdout.splitlines()]
    assert len(replies) == len(lines)
    return (
        np.array([r["diffuse"] for r in replies]),
        np.array([r["specular"] for r in replies]),
    )


CASES = [
    # (light, exponent, method, tolerance)
    ("quad", 64.0, None, None),
    ("quad", 0.0, None, None),
    ("triangle", 7.5, "chebyshev", 1e-9),
    ("l-shape", 1000.0, "chebyshev:1e-4", None),
    ("quad", 16.0, "exact", None),
    ("l-shape", 3.0, "exact", None),
    ("triangle", 64.0, "points:16", None),
    ("quad", 20.0, "mc:64:7", None),
    ("l-shape", 5.0, "mc:8", None),
]


@pytest.mark.parametrize("light,exponent,method,tolerance", CASES)
def test_equals_query_to_the_last_bit(cli, light, exponent, method, tolerance):
    points, normals, views = random_points(200, seed=zlib.crc32(f"{light} {exponent}".encode()))
    expected_d, expected_s = query(
        cli, LIGHTS[light], points, normals, views, exponent, method, tolerance
    )
    kernel = arealight.Kernel(exponent, method or "chebyshev", tolerance)
    d, s = kernel.shade(LIGHTS[light], points, normals, views)
    assert d.dtype == np.float64 and s.dtype == np.float64
    assert d.shape == s.shape == (200,)
    np.testing.assert_array_equal(bits(d), bits(expected_d))
    np.testing.assert_array_equal(bits(s), bits(expected_s))
    # Some points are lit and some are not: the comparison is not vacuous.
    assert 0 < np.count_nonzero(d) < len(d)
    # The one-off form is the same.
    d1, s1 = arealight.shade(
        LIGHTS[light], points, normals, views, exponent, method or "chebyshev", tolerance
    )
    np.testing.assert_array_equal(bits(d1), bits(d))
    np.testing.assert_array_equal(bits(s1), bits(s))


def test_float32_input_is_widened_exactly(cli):
    points, normals, views = (a.astype(np.float32) for a in random_points(100, seed=3))
    d, s = arealight.Kernel(64.0).shade(QUAD, points, normals, views)
    # The reference reads the same values, widened to f64 before printing.
    expected_d, expected_s = query(cli, QUAD, *(a.astype(np.float64) for a in (points, normals, views)), 64.0)
    np.testing.assert_array_equal(bits(d), bits(expected_d))
    np.testing.assert_array_equal(bits(s), bits(expected_s))
    light32 = QUAD.astype(np.float32)  # exactly representable: the same light
    d32, _ = arealight.Kernel(64.0).shade(light32, points, normals, views)
    np.testing.assert_array_equal(bits(d32), bits(d))


def test_result_is_a_named_pair():
    shading = arealight.Kernel(8.0).shade(QUAD, [0.1, 0.2, 0.0], [0, 0, 1], [0.3, 0, 1])
    assert isinstance(shading, arealight.Shading)
    d, s = shading
    assert d is shading.diffuse and s is shading.specular
    assert d.shape == () and s.shape == ()
    assert 0 < float(d) < 1 and 0 < float(s) < 1


def test_broadcasting_equals_shading_each_point():
    rng = np.random.default_rng(11)
    points = rng.uniform(-1, 1, (4, 5, 3)) * [1, 1, 0]
    normals = np.array([0.1, -0.2, 1.0])  # one normal for all
    views = rng.uniform(0.1, 1, (5, 3))  # one view per column
    kernel = arealight.Kernel(32.0)
    d, s = kernel.shade(QUAD, points, normals, views)
    assert d.shape == s.shape == (4, 5)
    full_n = np.broadcast_to(normals, points.shape)
    full_v = np.broadcast_to(views, points.shape)
    for i in range(4):
        for j in range(5):
            one = kernel.shade(QUAD, points[i, j], full_n[i, j], full_v[i, j])
            assert bits(one.diffuse) == bits(d[i, j])
            assert bits(one.specular) == bits(s[i, j])
    # Broadcasting along a middle axis, and a point array of size-1 axes.
    d2, _ = kernel.shade(QUAD, points[:, None, :, :], normals, views[None, None])
    assert d2.shape == (4, 1, 5)
    np.testing.assert_array_equal(bits(d2[:, 0]), bits(d))
    d3, _ = kernel.shade(QUAD, points[:1, :1], normals[None, None], views[None])
    assert d3.shape == (1, 5)


def test_strided_and_fortran_inputs_equal_contiguous():
    points, normals, views = random_points(60, seed=5)
    kernel = arealight.Kernel(64.0)
    expected = kernel.shade(QUAD, points, normals, views)
    big = np.zeros((60, 6))
    big[:, ::2] = points
    reversed_views = views[::-1].copy()[::-1]  # negative strides
    fortran = np.asfortranarray(normals)
    got = kernel.shade(QUAD, big[:, ::2], fortran, reversed_views)
    np.testing.assert_array_equal(bits(got.diffuse), bits(expected.diffuse))
    np.testing.assert_array_equal(bits(got.specular), bits(expected.specular))
    # float32 strided too.
    got32 = kernel.shade(QUAD, big[:, ::2].astype(np.float32)[::1], normals, views)
    ref32 = kernel.shade(QUAD, points.astype(np.float32), normals, views)
    np.testing.assert_array_equal(bits(got32.diffuse), bits(ref32.diffuse))


def test_lists_and_integers_are_accepted():
    kernel = arealight.Kernel(4.0)
    d, s = kernel.shade(QUAD.tolist(), [[0, 0, 0], [1, 0, 0]], [0, 0, 1], [0, 0, 1])
    ref = kernel.shade(QUAD, np.array([[0.0, 0, 0], [1, 0, 0]]), [0.0, 0, 1], [0.0, 0, 1])
    np.testing.assert_array_equal(bits(d), bits(ref.diffuse))
    np.testing.assert_array_equal(bits(s), bits(ref.specular))


def test_empty_input_gives_empty_output():
    d, s = arealight.Kernel(4.0).shade(QUAD, np.zeros((0, 3)), [0, 0, 1], [0, 0, 1])
    assert d.shape == s.shape == (0,)
    d, s = arealight.Kernel(4.0).shade(QUAD, np.zeros((2, 0, 3)), [0, 0, 1], [0, 0, 1])
    assert d.shape == (2, 0)


def test_diffuse_closed_form_on_axis():
    """D under a centred square light of half-side a at height h, on axis.

    Independent of the kernel's code: the classical form factor of a point to a
    parallel coaxial rectangle (two sides 2a), D = (2/pi) * 2 * (a / sqrt(a^2 +
    h^2)) * atan(a / sqrt(a^2 + h^2)) (Tanaka-Takahashi 1991, eq. 12 evaluated by
    hand for the four edges).
    """
    a, h = 0.5, 2.0
    r = np.hypot(a, h)
    expected = (4.0 / np.pi) * (a / r) * np.arctan(a / r)
    d, _ = arealight.Kernel(1.0).shade(QUAD, [0, 0, 0], [0, 0, 1], [0, 0, 1])
    assert abs(float(d) - expected) < 1e-14


def test_progress_is_reported_and_can_stop_the_work():
    points, normals, views = random_points(100_000, seed=9)
    calls = []
    kernel = arealight.Kernel(8.0)
    kernel.shade(QUAD, points, normals, views, progress=lambda done, total: calls.append((done, total)))
    assert len(calls) >= 2
    assert calls[-1] == (100_000, 100_000)
    assert all(b[0] > a[0] for a, b in zip(calls, calls[1:]))

    def stop(done, total):
        raise KeyError("stopped by the callback")

    with pytest.raises(KeyError, match="stopped by the callback"):
        kernel.shade(QUAD, points, normals, views, progress=stop)


def test_gil_is_released_during_shade():
    """A second Python thread keeps running while a long shade call runs."""
    kernel = arealight.Kernel(64.0)
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        count = 100_000
        while True:  # a call of at least 0.2 s, whatever the machine's speed
            x = np.linspace(-2, 2, count)
            points = np.stack([x, np.sin(x), np.zeros(count)], axis=-1)
            start = time.perf_counter()
            kernel.shade(QUAD, points, [0, 0, 1], [0.3, 0, 1])
            end = time.perf_counter()
            if end - start >= 0.2 or count >= 50_000_000:
                break
            count *= 4
    finally:
        stop.set()
        thread.join()
    during = [t for t in ticks if start < t < end]
    # Holding the GIL throughout would allow no tick at all (no Python code
    # runs in the call); released, the 1 ms ticker runs on.
    assert end - start >= 0.2, f"{count} points took only {end - start:.3f} s"
    assert len(during) >= 20, (len(during), end - start)


def test_ctrl_c_interrupts_a_long_shade():
    """The work is batched; between batches the call checks for signals."""
    count = 2_000_000
    x = np.linspace(-2, 2, count)
    points = np.stack([x, np.cos(x), np.zeros(count)], axis=-1)
    kernel = arealight.Kernel(64.0)
    # Python's own Ctrl-C handler, whatever the test runner inherited: a
    # process started in the background by a shell without job control
    # starts with SIGINT ignored, and then interrupt_main does nothing.
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.05, _thread.interrupt_main)
    timer.start()
    started = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            kernel.shade(QUAD, points, [0, 0, 1], [0.3, 0, 1])
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, inherited)
    # Stopped early: well before shading all the points (about 0.3 s per
    # million on two cores here) would have finished.
    full = time.perf_counter() - started
    probe = time.perf_counter()
    kernel.shade(QUAD, points[: count // 10], [0, 0, 1], [0.3, 0, 1])
    tenth = time.perf_counter() - probe
    assert full < 5 * tenth + 0.1, (full, tenth)


@pytest.mark.parametrize("dtype", [np.float16, ">f8", ">f4", np.int32, np.uint8])
def test_other_exact_dtypes_are_widened(dtype):
    points = np.array([[0.25, -0.5, 0.0], [1.0, 0.5, 0.0]])
    kernel = arealight.Kernel(16.0)
    expected = kernel.shade(QUAD, points.astype(dtype).astype(np.float64), [0, 0, 1], [0, 1, 1])
    got = kernel.shade(QUAD, points.astype(dtype), np.array([0, 0, 1], dtype=dtype), [0, 1, 1])
    np.testing.assert_array_equal(bits(got.diffuse), bits(expected.diffuse))
    np.testing.assert_array_equal(bits(got.specular), bits(expected.specular))


def test_long_double_is_refused():
    if np.dtype(np.longdouble).itemsize <= 8:
        pytest.skip("long double is double on this platform")
    with pytest.raises(ValueError, match=r"^points: expected float32 or float64 values, got dtype float128"):
        arealight.Kernel(16.0).shade(QUAD, np.zeros((2, 3), dtype=np.longdouble), [0, 0, 1], [0, 0, 1])
