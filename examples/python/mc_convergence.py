"""Monte Carlo estimates of D and S against arealight's exact values.

A 1 x 1 quad light at height 2 over a floor of shading points: for each
point, D and S are estimated in numpy by sampling N points uniformly on the
light's area (the textbook area-sampling estimator, written here without
arealight), for N = 1, 2, 4, ..., 4096, and compared with arealight's exact
values as ground truth. The RMS error over the points falls as N^(-1/2);
the table prints it and the fitted slope, and a log-log plot is written when
matplotlib is installed.

    python examples/python/mc_convergence.py [--points 400] [--exponent 32] [--plot mc.png]

The estimators, for a light of area A and samples y_k uniform on it, with
u_k = (y_k - P)/|y_k - P|, r_k = |y_k - P| and n_L the light's front normal:
    D ~ (A/N) sum (1/pi) max(0, N.u_k) max(0, -n_L.u_k) / r_k^2
    S ~ (A/N) sum ((n+1)/(2 pi)) max(0, E_r.u_k)^n [N.u_k > 0] max(0, -n_L.u_k) / r_k^2
(Tanaka-Takahashi 1991, eq. 9-12, with dw = cos(theta_L) dA / r^2.)
"""

import argparse

import numpy as np

import arealight

# Counter-clockwise seen from below: the front face looks down at the floor.
QUAD = np.array([[-0.5, -0.5, 2.0], [-0.5, 0.5, 2.0], [0.5, 0.5, 2.0], [0.5, -0.5, 2.0]])
EYE = np.array([0.4, -3.0, 1.5])


def floor_points(count: int, rng):
    """Shading points on the floor z = 0, normals up, views toward EYE."""
    points = np.zeros((count, 3))
    points[:, :2] = rng.uniform(-1.5, 1.5, (count, 2))
    normals = np.tile([0.0, 0.0, 1.0], (count, 1))
    return points, normals, EYE - points


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def estimate(points, normals, views, exponent, samples, rng):
    """Area-sampling estimates of D and S at every point with `samples` samples each."""
    origin, edge_u, edge_v = QUAD[0], QUAD[3] - QUAD[0], QUAD[1] - QUAD[0]
    front = unit(np.cross(QUAD[1] - QUAD[0], QUAD[2] - QUAD[0]))  # right-hand rule on the CCW outline
    area = np.linalg.norm(np.cross(edge_u, edge_v))
    n, e = unit(normals), unit(views)
    mirror = unit(2 * np.sum(n * e, axis=-1, keepdims=True) * n - e)
    st = rng.uniform(size=(len(points), samples, 2))
    y = origin + st[..., :1] * edge_u + st[..., 1:] * edge_v  # (P, N, 3)
    to_light = y - points[:, None, :]
    r2 = np.sum(to_light**2, axis=-1)
    u = to_light / np.sqrt(r2)[..., None]
    cos_n = np.einsum("pkc,pc->pk", u, n)
    cos_light = np.maximum(0.0, -(u @ front))
    geometry = area * cos_light / r2
    lit = cos_n > 0
    d = np.mean(np.where(lit, cos_n, 0.0) * geometry, axis=1) / np.pi
    lobe = np.maximum(0.0, np.einsum("pkc,pc->pk", u, mirror)) ** exponent
    s = np.mean(np.where(lit, lobe, 0.0) * geometry, axis=1) * (exponent + 1) / (2 * np.pi)
    return d, s


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=400, help="shading points")
    parser.add_argument("--exponent", type=float, default=32.0, help="Phong exponent n")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--plot", default=None, help="write a log-log plot to this file (needs matplotlib)")
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    points, normals, views = floor_points(args.points, rng)
    exact = arealight.Kernel(args.exponent, "chebyshev", 1e-9).shade(QUAD, points, normals, views)
    counts = [2**k for k in range(13)]  # 1 ... 4096
    rows = []
    for count in counts:
        d, s = estimate(points, normals, views, args.exponent, count, rng)
        rows.append((
            count,
            np.sqrt(np.mean((d - exact.diffuse) ** 2)),
            np.sqrt(np.mean((s - exact.specular) ** 2)),
        ))
    print(f"{args.points} points, n = {args.exponent:g}; exact mean D = {exact.diffuse.mean():.6f}, "
          f"mean S = {exact.specular.mean():.6f}")
    print(f"{'N':>6} {'RMS error D':>12} {'RMS error S':>12}")
    for count, error_d, error_s in rows:
        print(f"{count:>6} {error_d:12.3e} {error_s:12.3e}")
    log_n = np.log([r[0] for r in rows])
    for label, column in [("D", 1), ("S", 2)]:
        slope = np.polyfit(log_n, np.log([r[column] for r in rows]), 1)[0]
        print(f"fitted slope of log(RMS error {label}) against log N: {slope:.3f} (Monte Carlo: -0.5)")

    if args.plot:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed: no plot written (the table above has the numbers)")
            return
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.loglog(counts, [r[1] for r in rows], "o-", label="D")
        ax.loglog(counts, [r[2] for r in rows], "s-", label=f"S (n = {args.exponent:g})")
        ax.loglog(counts, rows[0][2] / np.sqrt(counts), "k--", lw=0.8, label=r"$\propto N^{-1/2}$")
        ax.set_xlabel("samples per point N")
        ax.set_ylabel("RMS error against arealight")
        ax.set_title("Area-sampling Monte Carlo vs. the exact values")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
