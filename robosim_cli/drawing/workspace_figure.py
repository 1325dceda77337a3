"""The workspace figure (`robosim workspace --render`): the paper's four
viewports of render.py, with one shared scale and a colour bar with its unit
under each. Top, front and side show the density of samples, the voxel counts
summed along the view in bins large enough to hold about MIN_PER_BIN samples
(log scale, from the 1st to the 99th percentile of the bins, cream to dark
purple, never black); the isometric view shows the voxels behind a vertical cut through the
root, coloured by their best manipulability, farthest first. The robot at its
held pose (home unless -j) is drawn in outline in every view.

matplotlib is imported inside `workspace_png` only.
"""

from __future__ import annotations

import io

import numpy as np

from .projection import VIEWS
from .render import (
    BACKGROUND,
    BORDER,
    DPI,
    HEADER_PX,
    PAD_PX,
    TEXT,
    TILE_PX,
    tile_header,
    viewport_axes,
)
from .render_geometry import prepare_row
from .scene import FigureRow

MAX_BINS = 2 * TILE_PX  # density bins across a viewport, at most
MIN_PER_BIN = 40  # bins grow (by whole voxels) until they hold this many samples on average
MAX_POINTS = 200_000  # voxels drawn in the isometric view, at most (every k-th beyond)
OUTLINE_FACES = 6000  # the robot's triangles, decimated to this many
OUTLINE_RGBA = (0.12, 0.13, 0.16, 0.16)  # the edges of the robot's faces
GHOST_RGBA = (1.0, 1.0, 1.0, 0.35)  # and their fill: the robot shows through the map
LINE_RGBA = (0.12, 0.13, 0.16, 0.6)  # line segments of the robot
POINT_PT = 72 / DPI  # a pixel, in points
DENSITY_CMAP = "magma_r"
DENSITY_RANGE = (0.04, 0.82)  # the part of magma used: cream to dark purple, never black
MANIP_CMAP = "viridis"
BAR_PX = 38  # the strip under each drawing that holds its colour bar


def workspace_png(
    table: np.ndarray,
    voxel: float,
    robot: FigureRow | None,
    title: str,
    manipulability_unit: str = "",
) -> bytes:
    """The bytes of a 1600 x 400 PNG. `table`: (M, 6) voxel centres x y z, count,
    mean and max manipulability (workspace.voxel_table); `robot`: a figure row
    of the robot posed (drawing.figure.figure_rows), None to draw the map alone."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    centres = table[:, :3]
    soup, every = _outline(robot, [centres - voxel / 2, centres + voxel / 2])
    header = HEADER_PX + 22
    avail_w, avail_h = TILE_PX - 2 * PAD_PX, TILE_PX - header - BAR_PX - 2 * PAD_PX
    centres_2d, scale = [], 0.0
    for _, R in VIEWS:
        xy = every @ R[:2].T
        a, b = xy.min(axis=0), xy.max(axis=0)
        centres_2d.append((a + b) / 2)
        scale = max(scale, (b[0] - a[0]) / avail_w, (b[1] - a[1]) / avail_h)
    scale = scale or voxel

    fig = Figure(figsize=(4 * TILE_PX / DPI, TILE_PX / DPI), dpi=DPI, facecolor=BACKGROUND)
    canvas = FigureCanvasAgg(fig)
    for c, (view, R) in enumerate(VIEWS):
        ax = viewport_axes(fig, (c / 4, 0, 1 / 4, 1), centres_2d[c], scale, avail_h + BAR_PX)
        if view != "isometric":
            mappable, label = _density_panel(ax, table, voxel, R)
        else:
            mappable, label = _manipulability_panel(ax, table, voxel, R, scale)
            label += f" ({manipulability_unit})" if manipulability_unit else ""
        if soup is not None:
            _draw_outline(ax, soup, R)
        _header(ax, scale, header, (title, view))
        if mappable is not None:
            _colour_bar(fig, c, mappable, label)
    buffer = io.BytesIO()
    canvas.print_png(buffer)
    return buffer.getvalue()


def _outline(robot: FigureRow | None, pts: list[np.ndarray]):
    """The robot's decimated faces and segments (None without a robot), and every
    point the views must hold."""
    soup = None
    parts = robot[1] if robot is not None else []
    if parts:
        vertices = [np.asarray(p.vertices, float).reshape(-1, 3) for p in parts]
        allv = np.concatenate([v for v in vertices if len(v)] or [np.zeros((0, 3))])
        allv = allv[np.isfinite(allv).all(axis=1)]
        if len(allv):
            pts = [*pts, allv]
            diag = float(np.linalg.norm(allv.max(axis=0) - allv.min(axis=0))) or 1.0
            soup = prepare_row(parts, OUTLINE_FACES, diag)
    return soup, np.concatenate(pts)


def _density_panel(ax, table: np.ndarray, voxel: float, R: np.ndarray):
    """Samples summed along the view, in bins that hold enough samples to read (log
    scale between the 1st and 99th percentiles of the occupied bins)."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap, LogNorm

    H, extent, size = _density(table[:, :3], table[:, 3], voxel, R)
    shown = np.ma.masked_less_equal(H.T, 0)
    if not shown.count():
        return None, ""
    filled = H[H > 0]
    lo, hi = np.percentile(filled, [1, 99])
    lo, hi = max(1.0, float(lo)), max(float(hi), float(lo) * 1.5, 2.0)
    cmap = ListedColormap(colormaps[DENSITY_CMAP](np.linspace(*DENSITY_RANGE, 256)))
    image = ax.imshow(
        shown,
        origin="lower",
        extent=extent,
        cmap=cmap,
        norm=LogNorm(vmin=lo, vmax=hi, clip=True),
        interpolation="nearest",
        zorder=1,
    )
    return image, f"samples per {_g(size)} x {_g(size)} m column (log)"


def _manipulability_panel(ax, table: np.ndarray, voxel: float, R: np.ndarray, scale: float):
    """The voxels behind the vertical plane through the root that faces the viewer,
    coloured by their best manipulability, farthest first: the cut shows the inside."""
    centres, best = table[:, :3], table[:, 5]
    toward = np.array([R[2, 0], R[2, 1], 0.0])  # the view's horizontal direction
    behind = (
        centres @ toward <= voxel / 2 if np.linalg.norm(toward) > 0 else np.ones(len(best), bool)
    )
    if not behind.any():
        behind[:] = True
    idx = np.flatnonzero(behind)
    idx = idx[:: max(1, -(-len(idx) // MAX_POINTS))]
    q = centres[idx] @ R.T
    order = np.argsort(q[:, 2], kind="stable")
    top = float(best.max()) if len(best) else 0.0
    points = ax.scatter(
        q[order, 0],
        q[order, 1],
        c=best[idx][order],
        cmap=MANIP_CMAP,
        vmin=0,
        vmax=top or 1.0,
        s=max(0.5, (1.3 * POINT_PT * voxel / scale) ** 2),
        marker="s",
        linewidths=0,
        zorder=1,
    )
    return points, "best manipulability, cut through the root"


def _draw_outline(ax, soup, R: np.ndarray) -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    tris = soup.tris @ R[:2].T
    if len(tris):
        ax.add_collection(
            PolyCollection(
                tris, facecolors=[GHOST_RGBA], edgecolors=[OUTLINE_RGBA], linewidths=0.2, zorder=3
            ),
            autolim=False,
        )
    segs = soup.segs @ R[:2].T
    if len(segs):
        ax.add_collection(
            LineCollection(segs, colors=[LINE_RGBA], linewidths=0.6, zorder=3), autolim=False
        )


def _header(ax, scale: float, header: int, texts: tuple[str, str]) -> None:
    y0 = ax.get_ylim()[0]  # the tile's bottom, for its header strip
    lines = ((11, texts[0]), (22 + HEADER_PX / 2, texts[1]))
    tile_header(ax, y0, header, scale, lines, 8)


def _colour_bar(fig, column: int, mappable, label: str) -> None:
    """A horizontal colour bar with its label and unit, at the foot of the tile."""
    left = (column + 0.12) / 4
    cax = fig.add_axes((left, 34 / TILE_PX, 0.76 / 4, 7 / TILE_PX))
    from matplotlib.ticker import NullFormatter

    bar = fig.colorbar(mappable, cax=cax, orientation="horizontal")
    bar.ax.xaxis.set_minor_formatter(NullFormatter())  # log bars: decades only, no overlap
    bar.ax.tick_params(which="both", labelsize=6, length=2, pad=1, colors=TEXT)
    bar.outline.set_edgecolor(BORDER)
    bar.set_label(label, fontsize=6.5, color=TEXT, labelpad=1)


def _g(x: float) -> str:
    return f"{x:.3g}"


def _density(centres: np.ndarray, counts: np.ndarray, voxel: float, R: np.ndarray):
    """Counts summed along the view: a 2-D histogram in screen coordinates, its
    extent and its bin size: whole voxels, enough of them that an occupied bin
    holds MIN_PER_BIN samples on average, and at most MAX_BINS across."""
    xy = centres @ R[:2].T
    if not len(xy):
        return np.zeros((1, 1)), (0.0, voxel, 0.0, voxel), voxel
    lo, hi = xy.min(axis=0) - voxel / 2, xy.max(axis=0) + voxel / 2
    across = int(np.ceil(float((hi - lo).max()) / voxel))
    k = max(1, -(-across // MAX_BINS))
    while True:
        size = voxel * k
        nx, ny = np.ceil((hi - lo) / size).astype(int).clip(min=1)
        H, _, _ = np.histogram2d(
            xy[:, 0],
            xy[:, 1],
            bins=[nx, ny],
            range=[[lo[0], lo[0] + nx * size], [lo[1], lo[1] + ny * size]],
            weights=counts,
        )
        if H[H > 0].mean() >= MIN_PER_BIN or size * 8 > float((hi - lo).max()):
            return H, (lo[0], lo[0] + nx * size, lo[1], lo[1] + ny * size), size
        k += max(1, k // 2)
