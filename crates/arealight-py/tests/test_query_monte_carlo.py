"""`arealight query` against Monte Carlo written here in numpy, independently
of the Rust code: area sampling of each light's own surface, a shadow ray
per sample (Möller–Trumbore against every occluder), the integrands of D
and S as README's conventions state them:

    D = (1/π) ∫ max(0, N·u) dω,   S = ((n+1)/2π) ∫ max(0, E_r·u)^n dω

over directions above P's horizon, dω = cos θ_L dA / r² for a sample of
the emitting surface facing P (for a convex light, exactly the part P
sees). Random polygons with random occluders (loose triangles, welded
meshes with shared edges, triangles crossing the light's plane or
touching P), and sphere, disk, cylinder and box lights with occluders
(kept clear of the light: lights must not intersect occluders).

Each value must agree within 5 standard errors, plus the shape's stated
tolerance for curved lights.
"""

import json

import numpy as np
import pytest

from conftest import run

SAMPLES = 200_000
SIGMAS = 5.0


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def blocked(origin, dirs, tmax, triangles):
    """Whether the segment origin + t·dirs, 0 < t < tmax, hits a triangle."""
    hit = np.zeros(len(dirs), bool)
    for a, b, c in triangles:
        e1, e2 = b - a, c - a
        pv = np.cross(dirs, e2)
        det = pv @ e1
        ok = np.abs(det) > 1e-14
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        tv = origin - a
        u = (pv @ tv) * inv
        qv = np.cross(tv, e1)
        v = (dirs @ qv) * inv
        t = (qv @ e2) * inv
        hit |= ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9) & (t < tmax * (1 - 1e-9))
    return hit


def estimate(p, normal, mirror, n, points, normals, area, triangles):
    """D and S with their standard errors from area samples of a light."""
    d = points - p
    r = np.linalg.norm(d, axis=1)
    u = d / r[:, None]
    cos_light = -np.einsum("ij,ij->i", u, normals)
    weight = np.where(cos_light > 0, cos_light / r**2, 0.0) * area
    cos_n = u @ normal
    weight = weight * (cos_n > 0) * ~blocked(p, u, r, triangles)
    fd = weight * np.maximum(cos_n, 0) / np.pi
    fs = weight * np.maximum(u @ mirror, 0) ** n * (n + 1) / (2 * np.pi)
    m = len(points)
    return fd.mean(), fd.std() / np.sqrt(m), fs.mean(), fs.std() / np.sqrt(m)


def convex_polygon_samples(rng, polygon, m):
    """Uniform samples of a convex polygon (fan from its first corner)."""
    fan = [(polygon[0], polygon[i], polygon[i + 1]) for i in range(1, len(polygon) - 1)]
    areas = np.array([0.5 * np.linalg.norm(np.cross(b - a, c - a)) for a, b, c in fan])
    pick = rng.choice(len(fan), m, p=areas / areas.sum())
    r1, r2 = rng.random(m), rng.random(m)
    s = np.sqrt(r1)
    corners = [np.array([f[k] for f in fan])[pick] for k in range(3)]
    x = corners[0] * (1 - s)[:, None] + corners[1] * (s * (1 - r2))[:, None]
    x += corners[2] * (s * r2)[:, None]
    newell = sum(np.cross(polygon[i], polygon[(i + 1) % len(polygon)]) for i in range(len(polygon)))
    return x, np.tile(unit(newell), (m, 1)), areas.sum()


def disk_samples(rng, center, normal, radius, m):
    t1 = unit(np.cross(normal, [0.3, 1.0, 0.2]))
    t2 = np.cross(normal, t1)
    rr = radius * np.sqrt(rng.random(m))
    a = 2 * np.pi * rng.random(m)
    x = center + rr[:, None] * (np.cos(a)[:, None] * t1 + np.sin(a)[:, None] * t2)
    return x, np.tile(normal, (m, 1)), np.pi * radius**2


def sphere_samples(rng, center, radius, m):
    v = rng.normal(size=(m, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return center + radius * v, v, 4 * np.pi * radius**2


def cylinder_samples(rng, p0, p1, radius, caps, m):
    axis = p1 - p0
    length = np.linalg.norm(axis)
    a = axis / length
    t1 = unit(np.cross(a, [0.3, 1.0, 0.2]))
    t2 = np.cross(a, t1)
    side, cap = 2 * np.pi * radius * length, np.pi * radius**2
    total = side + (2 * cap if caps else 0.0)
    which = rng.random(m) * total
    theta = 2 * np.pi * rng.random(m)
    radial = np.cos(theta)[:, None] * t1 + np.sin(theta)[:, None] * t2
    x = p0 + (rng.random(m) * length)[:, None] * a + radius * radial
    normals = radial.copy()
    if caps:
        for end, (c, nrm) in enumerate([(p0, -a), (p1, a)]):
            sel = (which >= side) & ((which - side >= cap) == bool(end))
            y, ny, _ = disk_samples(rng, c, nrm, radius, m)
            x[sel], normals[sel] = y[sel], ny[sel]
    return x, normals, total


def box_samples(rng, lo, hi, m):
    ext = hi - lo
    areas = np.array([ext[1] * ext[2]] * 2 + [ext[0] * ext[2]] * 2 + [ext[0] * ext[1]] * 2)
    face = rng.choice(6, m, p=areas / areas.sum())
    x = lo + rng.random((m, 3)) * ext
    normals = np.zeros((m, 3))
    for k in range(6):
        axis, high = divmod(k, 2)
        sel = face == k
        x[sel, axis] = hi[axis] if high else lo[axis]
        normals[sel, axis] = 1.0 if high else -1.0
    return x, normals, areas.sum()


def random_frame(rng):
    p = rng.normal(size=3) * 0.3
    normal = unit(rng.normal(size=3) * 0.4 + [0, 0, 1])
    view = unit(rng.normal(size=3) * 0.5 + [0, 0, 1])
    mirror = 2 * (view @ normal) * normal - view
    exponent = float(rng.choice([1, 4, 16, 64, 300]))
    return p, normal, view, mirror, exponent


def random_light_polygon(rng, p):
    """A convex polygon (ellipse corners) above P, front face toward P."""
    c = np.array([0.0, 0.0, 2.0]) + rng.normal(size=3) * 0.3
    ln = unit(rng.normal(size=3) * 0.4 + [0, 0, -1])
    t1 = unit(np.cross(ln, [1.0, 0.3, 0.1]))
    t2 = np.cross(ln, t1)
    k = int(rng.integers(3, 9))
    angles = np.sort(rng.random(k)) * 2 * np.pi
    ea, eb = 0.5 + 0.5 * rng.random(2)
    polygon = [c + ea * np.cos(t) * t1 + eb * np.sin(t) * t2 for t in angles]
    newell = sum(np.cross(polygon[i], polygon[(i + 1) % k]) for i in range(k))
    if newell @ (p - polygon[0]) < 0:
        polygon = polygon[::-1]
    return c, polygon


def uv_sphere(center, radius, rings, sectors):
    """A welded UV-sphere mesh: triangles sharing their edges."""

    def corner(i, j):
        s, t = np.pi * i / rings, 2 * np.pi * j / sectors
        return center + radius * np.array([np.sin(s) * np.cos(t), np.sin(s) * np.sin(t), np.cos(s)])

    triangles = []
    for i in range(rings):
        for j in range(sectors):
            a, b, c, d = corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)
            if i > 0:
                triangles.append([a, b, d])
            if i < rings - 1:
                triangles.append([b, c, d])
    return triangles


def occluders_for(rng, kind, p, c):
    if kind == "loose":
        return [
            [p + h * (c - p) + rng.normal(size=3) * 0.3 for _ in range(3)]
            for h in 0.2 + 0.6 * rng.random(int(rng.integers(1, 5)))
        ]
    if kind == "mesh":
        center = p + (0.3 + 0.4 * rng.random()) * (c - p) + rng.normal(size=3) * 0.2
        rings, sectors = int(rng.integers(3, 8)), int(rng.integers(4, 10))
        return uv_sphere(center, 0.1 + 0.3 * rng.random(), rings, sectors)
    if kind == "crossing":
        return [[c + rng.normal(size=3) * 0.6 for _ in range(3)] for _ in range(3)]
    # Around P, one touching it.
    triangles = [[p + rng.normal(size=3) * 0.4 for _ in range(3)] for _ in range(3)]
    lift = np.array([0.0, 0.0, 0.3])
    triangles.append([p, p + rng.normal(size=3) * 0.3 + lift, p + rng.normal(size=3) * 0.3 + lift])
    return triangles


def query_lines(cli, queries):
    text = "".join(json.dumps(q) + "\n" for q in queries)
    done = run(cli, "query", stdin=text)
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def as_lists(triangles):
    return [[list(map(float, v)) for v in t] for t in triangles]


def assert_agree(replies, references, slack):
    failures = []
    for i, (reply, ref, tol) in enumerate(zip(replies, references, slack)):
        assert "error" not in reply, (i, reply)
        for name, value, mean, sigma in (
            ("D", reply["diffuse"], ref[0], ref[1]),
            ("S", reply["specular"], ref[2], ref[3]),
        ):
            assert 0.0 <= value <= 1.0, (i, name, value)
            if abs(value - mean) > tol + SIGMAS * max(sigma, 1e-12):
                failures.append(f"case {i}: {name} = {value:.6g}, Monte Carlo {mean:.6g} ± {sigma:.2g}")
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("kind", ["loose", "mesh", "crossing", "near"])
def test_polygon_lights_with_occluders(cli, kind):
    rng = np.random.default_rng({"loose": 1, "mesh": 2, "crossing": 3, "near": 4}[kind])
    queries, references = [], []
    for _ in range(12):
        p, normal, view, mirror, n = random_frame(rng)
        c, polygon = random_light_polygon(rng, p)
        triangles = [[np.asarray(v) for v in t] for t in occluders_for(rng, kind, p, c)]
        x, normals, area = convex_polygon_samples(rng, polygon, SAMPLES)
        references.append(estimate(p, normal, mirror, n, x, normals, area, triangles))
        queries.append(
            {
                "point": p.tolist(),
                "normal": normal.tolist(),
                "view": view.tolist(),
                "light": [v.tolist() for v in polygon],
                "exponent": n,
                "method": "exact",
                "occluders": as_lists(triangles),
            }
        )
    assert_agree(query_lines(cli, queries), references, [0.0] * len(queries))


def random_shape(rng, kind, tolerance):
    c = np.array([0.0, 0.0, 1.0]) + rng.normal(size=3) * 0.4
    if kind == "sphere":
        r = 0.1 + 0.4 * rng.random()
        light = {"type": "sphere", "center": c.tolist(), "radius": r, "tolerance": tolerance}
        return c, light, lambda m: sphere_samples(rng, c, r, m)
    if kind == "disk":
        r = 0.2 + 0.4 * rng.random()
        nrm = unit(rng.normal(size=3) * 0.5 + [0, 0, -1])
        light = {"type": "disk", "center": c.tolist(), "normal": nrm.tolist(), "radius": r,
                 "tolerance": tolerance}
        return c, light, lambda m: disk_samples(rng, c, nrm, r, m)
    if kind in ("tube", "capped"):
        r = 0.05 + 0.2 * rng.random()
        d = rng.normal(size=3) * 0.4
        caps = kind == "capped"
        light = {"type": "cylinder", "p0": (c - d).tolist(), "p1": (c + d).tolist(), "radius": r,
                 "caps": caps, "tolerance": tolerance}
        return c, light, lambda m: cylinder_samples(rng, c - d, c + d, r, caps, m)
    e = 0.1 + 0.5 * rng.random(3)
    light = {"type": "box", "min": (c - e / 2).tolist(), "max": (c + e / 2).tolist()}
    return c, light, lambda m: box_samples(rng, c - e / 2, c + e / 2, m)


def clear_occluders(rng, p, c, points):
    """1–3 triangles between P and the light, none within the light's bounding ball."""
    center = points.mean(axis=0)
    ball = np.max(np.linalg.norm(points - center, axis=1)) * 1.02
    grid = np.array([(a / 20, b / 20) for a in range(21) for b in range(21 - a)])
    wanted, triangles = int(rng.integers(1, 4)), []
    for _ in range(200):
        if len(triangles) == wanted:
            break
        middle = p + (0.2 + 0.6 * rng.random()) * (c - p) + rng.normal(size=3) * 0.15
        t = [middle + rng.normal(size=3) * 0.25 for _ in range(3)]
        spread = t[0] + grid[:, :1] * (t[1] - t[0]) + grid[:, 1:] * (t[2] - t[0])
        if np.min(np.linalg.norm(spread - center, axis=1)) > ball:
            triangles.append(t)
    return triangles


@pytest.mark.parametrize("kind", ["sphere", "disk", "tube", "capped", "box"])
@pytest.mark.parametrize("occluded", [False, True], ids=["lit", "occluded"])
def test_shape_lights(cli, kind, occluded):
    kinds = ["sphere", "disk", "tube", "capped", "box"]
    rng = np.random.default_rng(10 + 2 * kinds.index(kind) + int(occluded))
    queries, references, slack = [], [], []
    for _ in range(10):
        p, normal, view, mirror, n = random_frame(rng)
        tolerance = float(rng.choice([1e-3, 1e-4]))
        c, light, sample = random_shape(rng, kind, tolerance)
        x, normals, area = sample(SAMPLES)
        triangles = clear_occluders(rng, p, c, x) if occluded else []
        references.append(estimate(p, normal, mirror, n, x, normals, area, triangles))
        slack.append(0.0 if kind == "box" else tolerance)
        query = {"point": p.tolist(), "normal": normal.tolist(), "view": view.tolist(),
                 "light": light, "exponent": n, "method": "exact"}
        if triangles:
            query["occluders"] = as_lists(triangles)
        queries.append(query)
    assert_agree(query_lines(cli, queries), references, slack)
