"""Orthographic views in numpy: the four viewports' view matrices, the ground
grid, flat (Lambert) shading with two lights fixed to the viewer, and the
projection of a row's geometry into view-space triangles for the depth
buffer (raster.py). No matplotlib here: render.py composes the picture.
"""

from __future__ import annotations

import math

import numpy as np

from .render_geometry import Soup

AMBIENT = 0.36
DIFFUSE = 0.56  # key light
FILL = 0.16  # weaker light from the other side, so no face is left at ambient only
# Light directions in view space (x right, y up, z toward the viewer), fixed
# relative to the viewer so every viewport reads: the key from the upper left
# in front, the fill from the right.
LIGHT = np.array([-0.45, 0.55, 0.70]) / np.linalg.norm([-0.45, 0.55, 0.70])
FILL_LIGHT = np.array([0.7, -0.1, 0.7]) / np.linalg.norm([0.7, -0.1, 0.7])
DARKEST = 0.30  # colours darker than this (max channel) are lifted so shading shows

LINE_PX = 1.8  # segments: drawn as quads this many (output) pixels wide


def view_matrix(toward: tuple[float, float, float], up: tuple[float, float, float]) -> np.ndarray:
    """Rows: screen right, screen up, toward the viewer (an orthonormal right-handed frame)."""
    t = np.asarray(toward, float)
    t /= np.linalg.norm(t)
    u = np.asarray(up, float)
    u = u - u.dot(t) * t
    u /= np.linalg.norm(u)
    r = np.cross(u, t)
    return np.array([r, u, t])


_ISO_ELEV = math.atan(1 / math.sqrt(2))  # 35.26 degrees: the true isometric
_ISO_AZIM = math.radians(-45.0)
VIEWS: tuple[tuple[str, np.ndarray], ...] = (
    ("top", view_matrix((0, 0, 1), (0, 1, 0))),  # looks down -z: x right, y up
    ("front", view_matrix((0, -1, 0), (0, 0, 1))),  # looks along +y: x right, z up
    ("side", view_matrix((1, 0, 0), (0, 0, 1))),  # looks along -x: y right, z up
    (
        "isometric",
        view_matrix(
            (
                math.cos(_ISO_ELEV) * math.cos(_ISO_AZIM),
                math.cos(_ISO_ELEV) * math.sin(_ISO_AZIM),
                math.sin(_ISO_ELEV),
            ),
            (0, 0, 1),
        ),
    ),
)


def _nice_step(span: float) -> float:
    raw = span / 8.0
    mag = 10 ** math.floor(math.log10(raw))
    for m in (1, 2, 2.5, 5, 10):
        if m * mag >= raw:
            return m * mag
    return 10 * mag


def ground_grid(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grid lines (L, 2, 3) on z = lo[2] a little beyond the footprint, and which
    of them run through the world origin."""
    size = max(hi[0] - lo[0], hi[1] - lo[1], 0.3 * (hi[2] - lo[2]), 1e-6)
    margin = 0.15 * size
    step = _nice_step(size + 2 * margin)
    x0 = math.floor((lo[0] - margin) / step) * step
    x1 = math.ceil((hi[0] + margin) / step) * step
    y0 = math.floor((lo[1] - margin) / step) * step
    y1 = math.ceil((hi[1] + margin) / step) * step
    z = lo[2]
    xs = np.arange(round((x1 - x0) / step) + 1) * step + x0
    ys = np.arange(round((y1 - y0) / step) + 1) * step + y0
    lines = [((x, y0, z), (x, y1, z)) for x in xs] + [((x0, y, z), (x1, y, z)) for y in ys]
    axis = [abs(x) < step * 1e-6 for x in xs] + [abs(y) < step * 1e-6 for y in ys]
    return np.array(lines, float), np.array(axis, bool)


def shade(rgba: np.ndarray, normals_view: np.ndarray) -> np.ndarray:
    k = (
        AMBIENT
        + DIFFUSE * np.clip(normals_view @ LIGHT, 0.0, 1.0)
        + FILL * np.clip(normals_view @ FILL_LIGHT, 0.0, 1.0)
    )
    out = rgba.copy()
    rgb = rgba[:, :3]
    lift = np.clip(DARKEST - rgb.max(axis=1), 0.0, None)[:, None]  # black would hide the shape
    out[:, :3] = np.clip((rgb + lift) * np.minimum(k, 1.0)[:, None], 0, 1)
    return out


def project_view(soup: Soup, R: np.ndarray, bias: float, px: float):
    """The row's geometry in view coordinates (x right, y up, z toward the viewer):
    triangles (n, 3, 3) and their shaded colours (n, 4), for the depth buffer.

    Back faces of closed meshes are culled, faces seen exactly edge-on dropped;
    each segment becomes two triangles LINE_PX wide (`px` is the size of an
    output pixel in data units), `bias` nearer the viewer than the surface it
    lies on.
    """
    nz = soup.normals @ R[2]
    vis = np.where(soup.closed, nz > 1e-9, np.abs(nz) > 1e-9)
    tris = soup.tris[vis] @ R.T
    sign = np.where(nz[vis] < 0, -1.0, 1.0)
    colours = shade(soup.tri_rgba[vis], (soup.normals[vis] @ R.T) * sign[:, None])
    segs = soup.segs @ R.T
    segs[:, :, 2] += bias
    a, b = segs[:, 0], segs[:, 1]
    d = b[:, :2] - a[:, :2]
    length = np.linalg.norm(d, axis=1, keepdims=True)
    d = np.where(length > 0, d / np.where(length > 0, length, 1), [1.0, 0.0])
    off = np.zeros_like(a)
    off[:, :2] = d[:, ::-1] * [-1.0, 1.0] * (LINE_PX / 2 * px)
    quads = np.concatenate(
        [np.stack([a - off, b - off, b + off], 1), np.stack([a - off, b + off, a + off], 1)]
    )
    seg_colour = np.concatenate([soup.seg_rgba, soup.seg_rgba])
    return np.concatenate([tris, quads]), np.concatenate([colours, seg_colour])
