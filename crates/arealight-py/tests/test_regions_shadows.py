"""Regions with holes and exact shadows (`occluders=`) in Kernel.shade and shade.

Two kinds of reference:
- `arealight query` (the command-line tool reading JSON lines) for the same
  f64 inputs, to the last bit: the module must run the same validation,
  visibility and kernel;
- results built by hand from geometry, to rounding: D and S are sums of
  boundary terms over the contours (Tanaka & Takahashi 1991, eq. 12 for D,
  eq. 9-11 for S), so a hole takes away exactly what it gives alone as an
  outline, and disjoint pieces add up; an occluder whose shadow on the
  light's plane is known by central projection leaves the light with that
  shadow as a hole (Tanaka & Takahashi 1997, section 3: the uncovered part
  of the light is integrated with the same D and S).
"""

import json

import numpy as np
import pytest

import arealight
from conftest import run

Z = 2.0  # the lights' plane: they face down, toward the shading points


def square(cx, cy, half, z=Z):
    """A square outline counter-clockwise seen from below (the front of a downward light)."""
    return np.array(
        [
            [cx - half, cy - half, z],
            [cx - half, cy + half, z],
            [cx + half, cy + half, z],
            [cx + half, cy - half, z],
        ]
    )


QUAD = square(0.0, 0.0, 0.5)
L_SHAPE = np.array(
    [[0, 0, 1.2], [0, 1, 1.2], [0.5, 1, 1.2], [0.5, 0.5, 1.2], [1, 0.5, 1.2], [1, 0, 1.2]],
    dtype=float,
)
# Regions: outer boundaries counter-clockwise seen from the front, holes clockwise.
REGIONS = {
    "square-with-hole": [QUAD, square(0.1, -0.05, 0.2)[::-1]],
    "two-pieces": [square(-0.6, 0.0, 0.3), square(0.6, 0.2, 0.25)],
    "l-shape-three-holes": [
        L_SHAPE,
        square(0.25, 0.25, 0.1, 1.2)[::-1],
        square(0.25, 0.75, 0.1, 1.2)[::-1],
        square(0.75, 0.25, 0.1, 1.2)[::-1],
    ],
}


def bits(a) -> np.ndarray:
    """The float64 values' bit patterns, so that -0.0 != 0.0 and NaN == NaN."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def listed(a):
    """A nested list of Python floats (JSON numbers that read back exactly)."""
    return np.asarray(a, dtype=np.float64).tolist()


def random_points(count: int, seed: int, top: float = 1.0):
    """Shading points below the lights; normals and views of random lengths."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1.2, 1.2, (count, 3))
    points[:, 2] = rng.uniform(-0.5, top, count)
    normals = rng.normal(size=(count, 3)) * rng.uniform(0.01, 100.0, (count, 1))
    normals[:, 2] = np.abs(normals[:, 2]) + 0.1
    views = rng.normal(size=(count, 3)) * rng.uniform(0.01, 100.0, (count, 1))
    views[:, 2] = np.abs(views[:, 2])
    return points, normals, views


def query(cli, light, points, normals, views, exponent, method=None, occluders=None):
    """`arealight query`'s D and S, one JSON line per point; `light` as the module takes it."""
    if isinstance(light, np.ndarray) and light.ndim == 2:
        light_json = listed(light)
    else:
        light_json = [listed(c) for c in light]
    lines = []
    for p, n, v in zip(points, normals, views):
        q = {
            "point": listed(p),
            "normal": listed(n),
            "view": listed(v),
            "light": light_json,
            "exponent": float(exponent),
        }
        if method is not None:
            q["method"] = method
        if occluders is not None:
            q["occluders"] = listed(occluders)
        lines.append(json.dumps(q))
    done = run(cli, "query", stdin="\n".join(lines) + "\n")
    assert done.returncode == 0, done.stdout[:2000] + done.stderr
    replies = [json.loads(line) for line in done.stdout.splitlines()]
    assert len(replies) == len(lines)
    return (
        np.array([r["diffuse"] for r in replies]),
        np.array([r["specular"] for r in replies]),
    )


METHODS = [(64.0, None), (16.0, "exact"), (7.5, "chebyshev:1e-9"), (8.0, "points:16"), (8.0, "mc:64:5")]


@pytest.mark.parametrize("name", sorted(REGIONS))
@pytest.mark.parametrize("exponent,method", METHODS)
def test_regions_equal_query(cli, name, exponent, method):
    region = REGIONS[name]
    points, normals, views = random_points(150, seed=len(name) + int(exponent))
    kwargs = {} if method is None else {"method": method}
    got = arealight.Kernel(exponent, **kwargs).shade(region, points, normals, views)
    want = query(cli, region, points, normals, views, exponent, method)
    np.testing.assert_array_equal(bits(got.diffuse), bits(want[0]))
    np.testing.assert_array_equal(bits(got.specular), bits(want[1]))
    # Not a comparison of zeros: most points see the region.
    assert np.count_nonzero(got.diffuse) > 100


def test_region_forms_agree():
    """A list of arrays, a tuple, nested lists and a (C, K, 3) array are one region."""
    region = REGIONS["two-pieces"]
    points, normals, views = random_points(50, seed=3)
    kernel = arealight.Kernel(20.0)
    first = kernel.shade(region, points, normals, views)
    for other in (tuple(region), [listed(c) for c in region], np.stack(region), np.stack(region).astype(np.float32)):
        again = kernel.shade(other, points, normals, views)
        if getattr(other, "dtype", None) == np.float32:
            # float32 vertices round; compare with the region rounded the same way.
            rounded = [c.astype(np.float32) for c in region]
            first_rounded = kernel.shade(rounded, points, normals, views)
            np.testing.assert_array_equal(bits(again.diffuse), bits(first_rounded.diffuse))
            continue
        np.testing.assert_array_equal(bits(again.diffuse), bits(first.diffuse))
        np.testing.assert_array_equal(bits(again.specular), bits(first.specular))


def test_one_contour_region_is_the_outline():
    points, normals, views = random_points(50, seed=4)
    kernel = arealight.Kernel(16.0, "exact")
    outline = kernel.shade(QUAD, points, normals, views)
    region = kernel.shade([QUAD], points, normals, views)
    np.testing.assert_array_equal(bits(region.diffuse), bits(outline.diffuse))
    np.testing.assert_array_equal(bits(region.specular), bits(outline.specular))


@pytest.mark.parametrize("name", sorted(REGIONS))
def test_contours_add_up(name):
    # D and S are sums of boundary terms, contour by contour (Tanaka &
    # Takahashi 1991, eq. 12 and eq. 9-11): a hole takes away what it gives
    # alone as a counter-clockwise outline; disjoint pieces add.
    region = REGIONS[name]
    points, normals, views = random_points(200, seed=11)
    kernel = arealight.Kernel(16.0, "exact")
    whole = kernel.shade(region, points, normals, views)
    d = np.zeros(len(points))
    s = np.zeros(len(points))
    for contour in region:
        x, y = contour[:, 0], contour[:, 1]
        area_seen_from_above = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        # The lights face down: outer boundaries run clockwise seen from
        # above, holes counter-clockwise; a hole reversed is an outline.
        if area_seen_from_above > 0:
            alone = kernel.shade(contour[::-1], points, normals, views)
            d -= alone.diffuse
            s -= alone.specular
        else:
            alone = kernel.shade(contour, points, normals, views)
            d += alone.diffuse
            s += alone.specular
    np.testing.assert_allclose(whole.diffuse, d, rtol=0, atol=1e-12)
    np.testing.assert_allclose(whole.specular, s, rtol=0, atol=1e-11)
    assert np.count_nonzero(whole.diffuse) > 150


# Occluders: triangles between the points (z <= 0.3) and the lights (z = 2).
def occluder_soup(seed: int, count: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    centres = rng.uniform([-0.6, -0.6, 0.6], [0.6, 0.6, 1.7], (count, 1, 3))
    return centres + rng.uniform(-0.25, 0.25, (count, 3, 3))


def square_occluder(lo, hi, z):
    """The square [lo, hi]^2 at height z as two triangles, the second reversed."""
    a, b, c, d = [lo, lo, z], [hi, lo, z], [hi, hi, z], [lo, hi, z]
    return np.array([[a, b, c], [a, d, c]], dtype=float)


OCCLUDER_CASES = {
    "quad-soup": (QUAD, occluder_soup(1, 6)),
    "quad-square": (QUAD, square_occluder(-0.1, 0.15, 1.0)),
    "hole-soup": (REGIONS["square-with-hole"], occluder_soup(2, 4)),
    "pieces-soup-and-square": (
        REGIONS["two-pieces"],
        np.concatenate([occluder_soup(3, 3), square_occluder(-0.3, 0.2, 1.3)]),
    ),
}


@pytest.mark.parametrize("case", sorted(OCCLUDER_CASES))
@pytest.mark.parametrize("exponent,method", [(64.0, None), (20.0, "exact"), (8.0, "mc:32:9")])
def test_occluders_equal_query(cli, case, exponent, method):
    light, occluders = OCCLUDER_CASES[case]
    points, normals, views = random_points(120, seed=int(exponent) + len(case), top=0.3)
    kwargs = {} if method is None else {"method": method}
    kernel = arealight.Kernel(exponent, **kwargs)
    got = kernel.shade(light, points, normals, views, occluders=occluders)
    want = query(cli, light, points, normals, views, exponent, method, occluders=occluders)
    np.testing.assert_array_equal(bits(got.diffuse), bits(want[0]))
    np.testing.assert_array_equal(bits(got.specular), bits(want[1]))
    # The occluders matter: some points are shadowed, most still see light.
    free = kernel.shade(light, points, normals, views)
    assert np.count_nonzero(got.diffuse < free.diffuse) > 10
    assert np.count_nonzero(got.diffuse) > 60


def test_a_square_occluder_leaves_the_light_with_its_shadow_as_a_hole():
    # Central projection from P = (px, py, 0) of the occluder square
    # [-0.1, 0.15]^2 at z = 1 onto the light's plane z = 2: x' = 2x - px,
    # y' = 2y - py, inside the light for |px|, |py| <= 0.15.
    rng = np.random.default_rng(5)
    kernel = arealight.Kernel(20.0, "exact")
    occluders = square_occluder(-0.1, 0.15, 1.0)
    for _ in range(20):
        p = np.array([*rng.uniform(-0.15, 0.15, 2), 0.0])
        normal = np.array([*rng.uniform(-0.2, 0.2, 2), 1.0])
        view = rng.normal(size=3)
        view[2] = abs(view[2]) + 0.2
        lo, hi = 2 * -0.1 - p[:2], 2 * 0.15 - p[:2]
        hole = np.array([[lo[0], lo[1], Z], [hi[0], lo[1], Z], [hi[0], hi[1], Z], [lo[0], hi[1], Z]])
        want = kernel.shade([QUAD, hole], p, normal, view)
        got = kernel.shade(QUAD, p, normal, view, occluders=occluders)
        assert abs(got.diffuse - want.diffuse) <= 1e-12, (p, got, want)
        assert abs(got.specular - want.specular) <= 1e-12, (p, got, want)
        assert 0 < got.diffuse < kernel.shade(QUAD, p, normal, view).diffuse


def test_occluders_that_hide_nothing_change_nothing():
    points, normals, views = random_points(100, seed=6, top=0.3)
    kernel = arealight.Kernel(64.0)
    free = kernel.shade(QUAD, points, normals, views)
    above_the_light = occluder_soup(7, 5) + [0.0, 0.0, 2.0]  # z in (2.35, 3.95)
    for occluders in (np.zeros((0, 3, 3)), above_the_light):
        got = kernel.shade(QUAD, points, normals, views, occluders=occluders)
        np.testing.assert_array_equal(bits(got.diffuse), bits(free.diffuse))
        np.testing.assert_array_equal(bits(got.specular), bits(free.specular))


def test_an_occluder_over_the_whole_light_leaves_nothing():
    points = np.array([[0.0, 0.0, 0.0], [0.1, -0.2, 0.3]])
    big = square_occluder(-3.0, 3.0, 1.0)
    got = arealight.shade(QUAD, points, [0, 0, 1], [0.2, 0, 1], 64.0, occluders=big)
    np.testing.assert_array_equal(got.diffuse, [0.0, 0.0])
    np.testing.assert_array_equal(got.specular, [0.0, 0.0])


def test_occluders_broadcast_and_float32():
    # One normal and view for all points, a (5, 4, 3) grid of points, float32 occluders.
    rng = np.random.default_rng(8)
    points = rng.uniform(-0.5, 0.5, (5, 4, 3)) * [1, 1, 0.2]
    occluders = occluder_soup(9, 4).astype(np.float32)
    kernel = arealight.Kernel(30.0)
    got = kernel.shade(QUAD, points, [0, 0, 1], [0.3, 0.1, 1], occluders=occluders)
    assert got.diffuse.shape == (5, 4) and got.diffuse.dtype == np.float64
    flat = kernel.shade(
        QUAD, points.reshape(-1, 3), np.tile([0, 0, 1.0], (20, 1)), np.tile([0.3, 0.1, 1], (20, 1)),
        occluders=occluders.astype(np.float64),
    )
    np.testing.assert_array_equal(bits(got.diffuse.reshape(-1)), bits(flat.diffuse))
    np.testing.assert_array_equal(bits(got.specular.reshape(-1)), bits(flat.specular))


def occluded(origins, targets, triangles):
    """Whether each segment origin -> target crosses one of the triangles (Moller-Trumbore)."""
    d = targets - origins
    hit = np.zeros(len(d), dtype=bool)
    for a, b, c in triangles:
        e1, e2 = b - a, c - a
        q = np.cross(d, e2)
        det = q @ e1
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = origins - a
            u = np.einsum("ij,ij->i", s, q) * inv
            r = np.cross(s, e1)
            v = np.einsum("ij,ij->i", d, r) * inv
            t = r @ e2 * inv
        hit |= (np.abs(det) > 1e-14) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < 1)
    return hit


def test_occluded_diffuse_against_monte_carlo_with_shadow_rays():
    # An independent reference: D = (1/pi) * integral over the light's area
    # of V(x) cos(theta_P) cos(theta_L) / r^2 (Lambert, the integral that
    # Tanaka & Takahashi 1991, eq. 12 evaluates in closed form), by uniform
    # samples over the region's bounding square, with a shadow ray per
    # sample tested against every occluding triangle.
    region, occluders = OCCLUDER_CASES["hole-soup"]
    outer, hole = region
    lo, hi = outer[:, :2].min(axis=0), outer[:, :2].max(axis=0)
    hole_lo, hole_hi = hole[:, :2].min(axis=0), hole[:, :2].max(axis=0)
    rng = np.random.default_rng(12)
    count = 400_000
    kernel = arealight.Kernel(8.0)
    points = np.array([[0.46, 0.22, 0.11], [0.28, 0.11, 0.18], [0.01, 0.45, 0.03]])
    normals = np.array([[0.1, 0.0, 1.0], [0.0, -0.2, 1.0], [0.3, 0.1, 1.0]])
    exact = kernel.shade(region, points, normals, [0, 0, 1], occluders=occluders).diffuse
    free = kernel.shade(region, points, normals, [0, 0, 1]).diffuse
    # Every point is partly shadowed, by far more than the estimate's error.
    assert np.all(exact < 0.95 * free), (exact, free)
    for p, n, want in zip(points, normals, exact):
        xy = rng.uniform(lo, hi, (count, 2))
        inside = ~np.all((xy > hole_lo) & (xy < hole_hi), axis=1)
        x = np.column_stack([xy, np.full(count, Z)])
        d = x - p
        r2 = np.einsum("ij,ij->i", d, d)
        cos_p = np.maximum(d @ (n / np.linalg.norm(n)), 0.0) / np.sqrt(r2)
        cos_l = d[:, 2] / np.sqrt(r2)  # the light faces -z, toward P
        visible = inside & ~occluded(np.broadcast_to(p, x.shape), x, occluders)
        f = np.where(visible, cos_p * cos_l / (np.pi * r2), 0.0) * np.prod(hi - lo)
        estimate, error = f.mean(), f.std() / np.sqrt(count)
        assert abs(estimate - want) <= 5 * error, (p, estimate, want, error)
