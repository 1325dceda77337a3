"""The workspace figure (`robosim workspace --render`): the paper's four
viewports of render.py, with one shared scale. Top, front and side show the
density of samples, the voxel counts summed along the view (log scale); the
isometric view shows the occupied voxels as points coloured by their best
manipulability, farthest first. The robot at its held pose (home unless -j)
is drawn in outline in every view.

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
    HEADER_BG,
    HEADER_PX,
    PAD_PX,
    TEXT,
    TILE_PX,
    viewport_axes,
)
from .render_geometry import prepare_row
from .scene import FigureRow

MAX_BINS = 2 * TILE_PX  # density bins across a viewport, at most
MAX_POINTS = 200_000  # voxels drawn in the isometric view, at most (every k-th beyond)
OUTLINE_FACES = 6000  # the robot's triangles, decimated to this many
OUTLINE_RGBA = (0.12, 0.13, 0.16, 0.16)  # the edges of the robot's faces
GHOST_RGBA = (1.0, 1.0, 1.0, 0.35)  # and their fill: the robot shows through the map
LINE_RGBA = (0.12, 0.13, 0.16, 0.6)  # line segments of the robot
POINT_PT = 72 / DPI  # a pixel, in points
DENSITY_CMAP = "magma_r"
MANIP_CMAP = "viridis"


def workspace_png(table: np.ndarray, voxel: float, robot: FigureRow, title: str) -> bytes:
    """The bytes of a 1600 x 400 PNG. `table`: (M, 6) voxel centres x y z, count,
    mean and max manipulability (workspace.voxel_table); `robot`: a figure row
    of the robot posed (drawing.figure.figure_rows)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    centres, counts, best = table[:, :3], table[:, 3], table[:, 5]
    _, parts, _ = robot
    pts = [centres - voxel / 2, centres + voxel / 2]
    soup = None
    if parts:
        vertices = [np.asarray(p.vertices, float).reshape(-1, 3) for p in parts]
        allv = np.concatenate([v for v in vertices if len(v)] or [np.zeros((0, 3))])
        allv = allv[np.isfinite(allv).all(axis=1)]
        if len(allv):
            pts.append(allv)
            diag = float(np.linalg.norm(allv.max(axis=0) - allv.min(axis=0))) or 1.0
            soup = prepare_row(parts, OUTLINE_FACES, diag)
    every = np.concatenate(pts)
    header = HEADER_PX + 22
    avail_w, avail_h = TILE_PX - 2 * PAD_PX, TILE_PX - header - 2 * PAD_PX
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
        ax = viewport_axes(fig, (c / 4, 0, 1 / 4, 1), centres_2d[c], scale, avail_h)
        y0 = ax.get_ylim()[0]  # the tile's bottom, for its header strip
        if view != "isometric":
            H, extent = _density(centres, counts, voxel, R)
            shown = np.ma.masked_less_equal(H.T, 0)
            if shown.count():
                ax.imshow(
                    shown,
                    origin="lower",
                    extent=extent,
                    cmap=DENSITY_CMAP,
                    norm=LogNorm(vmin=1, vmax=max(2.0, float(H.max()))),
                    interpolation="nearest",
                    zorder=1,
                )
            legend = "samples per column (log)"
        else:
            step = max(1, -(-len(centres) // MAX_POINTS))
            sel = np.arange(0, len(centres), step)
            q = centres[sel] @ R.T
            order = np.argsort(q[:, 2], kind="stable")
            top = float(best.max()) if len(best) else 0.0
            ax.scatter(
                q[order, 0],
                q[order, 1],
                c=best[sel][order],
                cmap=MANIP_CMAP,
                vmin=0,
                vmax=top or 1.0,
                s=max(0.5, (1.3 * POINT_PT * voxel / scale) ** 2),
                marker="s",
                linewidths=0,
                zorder=1,
            )
            legend = f"best manipulability, 0 (dark) .. {top:.3g} (bright)"
        if soup is not None:
            tris = soup.tris @ R[:2].T
            if len(tris):
                ax.add_collection(
                    PolyCollection(
                        tris,
                        facecolors=[GHOST_RGBA],
                        edgecolors=[OUTLINE_RGBA],
                        linewidths=0.2,
                        zorder=3,
                    ),
                    autolim=False,
                )
            segs = soup.segs @ R[:2].T
            if len(segs):
                ax.add_collection(
                    LineCollection(
                        segs, colors=[(0.12, 0.13, 0.16, 0.6)], linewidths=0.6, zorder=3
                    ),
                    autolim=False,
                )
        ax.axhspan(
            y0 + (TILE_PX - header) * scale, y0 + TILE_PX * scale, color=HEADER_BG, zorder=6, lw=0
        )
        ax.axhline(y0 + (TILE_PX - header) * scale, color=BORDER, lw=0.6, zorder=6)
        for top, line in ((11, title), (22 + HEADER_PX / 2, f"{view}: {legend}")):
            ax.text(
                0.5,
                1 - top / TILE_PX,
                line,
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=8,
                color=TEXT,
                zorder=7,
                clip_on=True,
            )
    buffer = io.BytesIO()
    canvas.print_png(buffer)
    return buffer.getvalue()


def _density(centres: np.ndarray, counts: np.ndarray, voxel: float, R: np.ndarray):
    """Counts summed along the view: a 2-D histogram in screen coordinates, voxel-sized
    bins (coarser when there would be more than MAX_BINS across), and its extent."""
    xy = centres @ R[:2].T
    if not len(xy):
        return np.zeros((1, 1)), (0.0, voxel, 0.0, voxel)
    lo, hi = xy.min(axis=0) - voxel / 2, xy.max(axis=0) + voxel / 2
    across = int(np.ceil(float((hi - lo).max()) / voxel))
    size = voxel * max(1, -(-across // MAX_BINS))
    nx, ny = (np.ceil((hi - lo) / size).astype(int) + 0).clip(min=1)
    H, _, _ = np.histogram2d(
        xy[:, 0],
        xy[:, 1],
        bins=[nx, ny],
        range=[[lo[0], lo[0] + nx * size], [lo[1], lo[1] + ny * size]],
        weights=counts,
    )
    return H, (lo[0], lo[0] + nx * size, lo[1], lo[1] + ny * size)
