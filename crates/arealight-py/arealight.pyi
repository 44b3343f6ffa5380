"""Exact, noise-free shading from polygonal area lights (Tanaka & Takahashi 1991).

D = (1/pi) * integral of max(0, N.u) over the light (Lambert's closed form,
paper eq. 12) and S = ((n+1)/(2 pi)) * integral of max(0, E_r.u)^n over the
part of the light above the point's horizon, N.u > 0 (normalised Phong around
the mirror direction E_r = 2(N.E)N - E, paper eq. 9-11), both in [0, 1] for
the analytic methods; u is the unit direction from the point toward the
light and the integrals are over solid angle. A light is a
planar polygon emitting from the face from which its vertices run
counter-clockwise, or a region with holes on one plane (outer boundaries
counter-clockwise, holes clockwise). Occluding triangles give exact
shadows: D and S over the part of the light a point sees past them.
"""

import os
from typing import Callable, Dict, NamedTuple, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

DEFAULT_TOLERANCE: float
"""Default absolute error bound of the Chebyshev method on S (1e-6)."""

MAX_EXPONENT: float
"""Largest supported Phong exponent (1e5)."""

Vectors = npt.ArrayLike
"""An array-like of shape (..., 3): float32 or float64 (integers are converted)."""

Outline = npt.ArrayLike
"""A (K, 3) array-like of light vertices, counter-clockwise seen from the front."""

Light = Union[Outline, Sequence[Outline]]
"""One outline, or a region: a list of (K, 3) contours (or one (C, K, 3) array) on one
plane, outer boundaries counter-clockwise seen from the front and holes clockwise,
pieces disjoint or sharing only edges and vertices."""

Triangles = npt.ArrayLike
"""An (M, 3, 3) array-like of occluding triangles (M triangles, 3 corners each, either orientation)."""

ProgressCallback = Callable[[int, int], object]
"""Called as progress(done, total) every few percent, with the GIL held."""

class Shading(NamedTuple):
    """D and S at every shading point: two float64 arrays of the broadcast shape."""

    diffuse: npt.NDArray[np.float64]
    """D = (1/pi) * integral of max(0, N.u) over the light (Lambert)."""
    specular: npt.NDArray[np.float64]
    """S = ((n+1)/(2 pi)) * integral of max(0, E_r.u)^n over the light above the horizon, N.u > 0 (normalised Phong)."""

class Kernel:
    """Exact, noise-free D and S for one Phong exponent and method.

    `method` is "chebyshev" (the paper's method, |S error| <= tolerance),
    "chebyshev:TOL", "exact" (integer exponents), "points:K" (K point lights)
    or "mc:N" / "mc:N:SEED" (Monte Carlo, N samples per point), as on the
    command line. `tolerance` (Chebyshev and "auto") defaults to 1e-6. Building the
    kernel tabulates the Chebyshev series once (milliseconds): build one per
    exponent and reuse it.

    Raises ValueError for an exponent outside [0, MAX_EXPONENT], an unknown
    method, a tolerance out of range or given with another method, and a
    non-integer exponent with "exact".
    """

    def __init__(
        self, exponent: float, method: str = "chebyshev", tolerance: Optional[float] = None
    ) -> None: ...
    @property
    def exponent(self) -> float:
        """The Phong exponent n."""
    @property
    def method(self) -> str:
        """The method, in the form Kernel accepts ("chebyshev", "exact", "points:K", "mc:N:SEED")."""
    @property
    def tolerance(self) -> Optional[float]:
        """The Chebyshev method's bound on |S error|; None for other methods."""
    def shade(
        self,
        light: Light,
        points: Vectors,
        normals: Vectors,
        views: Vectors,
        *,
        occluders: Optional[Triangles] = None,
        progress: Optional[ProgressCallback] = None,
    ) -> Shading:
        """D and S at every shading point for `light` (one outline or a region with holes).

        `points`, `normals` and `views` (from the point toward the viewer)
        are array-likes of shape (..., 3), float32 or float64, broadcast
        against each other (e.g. one normal for all points); normals and
        views need not be unit length. `occluders`, an (M, 3, 3) array of
        triangles, gives exact shadows: D and S over the part of the light
        each point sees past them (an exact polygon boolean per point; the
        cost grows with M). Returns Shading(diffuse, specular), two float64
        arrays of the broadcast shape, equal to `arealight query`'s values
        to the last bit. The GIL is released while shading, on all cores.
        Raises ValueError naming the argument for a wrong shape or dtype,
        the argument, index and vector for a non-finite or zero-length one,
        the contour and edges for a self-intersecting or misnested light,
        and the triangle and corner for a non-finite occluder.
        """

def shade(
    light: Light,
    points: Vectors,
    normals: Vectors,
    views: Vectors,
    exponent: float,
    method: str = "chebyshev",
    tolerance: Optional[float] = None,
    *,
    occluders: Optional[Triangles] = None,
    progress: Optional[ProgressCallback] = None,
) -> Shading:
    """One-off form of Kernel(exponent, method, tolerance).shade(light, points, normals, views, occluders=occluders)."""

class Scene:
    """A loaded, validated scene (TOML; format in scenes/README.md), to render several times."""

    @staticmethod
    def from_toml(
        text: str, base_dir: Union[str, os.PathLike[str]] = ".", name: str = "<string>"
    ) -> "Scene":
        """Parses scene text; relative paths in it resolve against `base_dir`."""
    @property
    def file(self) -> str:
        """The scene file (or the name given to from_toml)."""
    @property
    def width(self) -> int:
        """The image width the scene asks for, in pixels."""
    @property
    def height(self) -> int:
        """The image height the scene asks for, in pixels."""
    @property
    def light_count(self) -> int:
        """Number of lights."""
    @property
    def triangle_count(self) -> int:
        """Number of triangles over all meshes."""
    @property
    def shadows(self) -> str:
        """The shadow mode the scene asks for ([render] shadows; "exact" when it does not say)."""
    def render(
        self,
        width: Optional[int] = None,
        height: Optional[int] = None,
        spp: Optional[int] = None,
        method: Optional[str] = None,
        shadows: Optional[str] = None,
        tolerance: Optional[float] = None,
        threads: int = 0,
        *,
        progress: Optional[ProgressCallback] = None,
    ) -> Dict[str, npt.NDArray[np.float32]]:
        """Renders this scene: the same as arealight.render(scene, ...)."""

def load_scene(path: Union[str, os.PathLike[str]]) -> Scene:
    """Reads and validates a scene file (OSError if unreadable, ValueError naming file, line and field if malformed)."""

def render(
    scene: Union[Scene, str, os.PathLike[str]],
    width: Optional[int] = None,
    height: Optional[int] = None,
    spp: Optional[int] = None,
    method: Optional[str] = None,
    shadows: Optional[str] = None,
    tolerance: Optional[float] = None,
    threads: int = 0,
    *,
    progress: Optional[ProgressCallback] = None,
) -> Dict[str, npt.NDArray[np.float32]]:
    """Renders a scene (a Scene, a path, or TOML text: a str with a newline).

    Returns a dict of (H, W, 3) float32 arrays of linear RGB: "radiance"
    (the total), "diffuse", "specular" and "emission" (lights seen
    directly), equal to `arealight render --layers`'s OpenEXR channels.
    Settings override the scene's as on the command line: `width` alone
    keeps the aspect ratio (and `height` alone); `shadows` is "exact" (the
    visible part of each light, integrated: noise-free), "none" (the
    paper's unshadowed model), "rays:N[:SEED]" (N shadow rays per light and
    point) or "ratio:N[:SEED]" (analytic shading times a ray-traced shadow
    ratio, Heitz et al. 2018), by default the scene's [render] shadows,
    else "exact"; threads=0 uses every core (the image does not depend on
    it). The GIL is released while rendering.
    """
