"""Pictures of posed robots: the paper's four AutoCAD viewports per pose.

`render_figure` draws one row per pose, each row being four 400 x 400 px
viewports (top, front, side, isometric) with one shared scale, a ground grid
and flat (Lambert) shading. It projects the geometry itself and draws it with
a depth buffer (raster.py), which is exact per pixel where parts interpenetrate
and much faster than mplot3d:

1. meshes heavier than `face_budget` are reduced by vertex clustering (snap to
   a voxel grid, merge, drop degenerate and duplicate faces);
2. per viewport: project, cull back faces of closed meshes, shade each face
   from its normal with a light fixed relative to the viewer, and rasterise
   every face and segment at twice the size with a per-pixel depth test; the
   image is laid over the ground grid on plain 2D axes;
3. the figure (image, grid, titles, labels) is drawn at twice the size and
   averaged down to the exact size, which anti-aliases every edge.

Labels (`--labels`) are placed so that no two overlap: each takes the nearest
free spot around its link origin, with a leader line when it had to move away.

matplotlib is imported inside `figure` only, so `robosim --help` and
every other command stay fast.
"""

from __future__ import annotations

import io
import math
import warnings
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..output import atomic_file
from .projection import VIEWS, ground_grid, project_view
from .raster import rasterise
from .render_geometry import geometry_points, prepare_row
from .scene import FigureRow

TILE_PX = 400  # each viewport is TILE_PX x TILE_PX pixels
DPI = 100
HEADER_PX = 24  # viewport title strip, inside the tile
TITLE_PX = 22  # extra strip for the figure title (reserved in every tile, drawn once)
PAD_PX = 14  # free margin around the drawing

BACKGROUND = "#f6f7f9"
HEADER_BG = "#e7eaef"
BORDER = "#b9bfc8"
TEXT = "#1f2329"
GRID = "#d3d7de"
GRID_AXIS = "#aab1bb"

SUPERSAMPLE = 2  # the figure is drawn at this multiple, then averaged down
LABEL_MERGE_PX = 5.0  # link origins this close share one label


def render_figure(
    rows: list[FigureRow],
    out: Path,
    labels: bool = False,
    title: str | None = None,
    face_budget: int = 40000,
) -> None:
    """`figure_png`, written atomically to `out`."""
    data = figure_png(rows, labels, title, face_budget)
    with atomic_file(Path(out)) as fh:
        fh.write(data)


def figure_png(
    rows: list[FigureRow],
    labels: bool = False,
    title: str | None = None,
    face_budget: int = 40000,
) -> bytes:
    """Draw each pose as a row of top, front, side and isometric viewports: the bytes
    of a PNG of 1600 x 400*len(rows) pixels.

    `face_budget` bounds the triangles drawn per row (each pose is one scene).
    Raises InputError when no row has any geometry.
    """
    return png(*figure(rows, labels, title, face_budget))


def figure(rows: list[FigureRow], labels: bool, title: str | None, face_budget: int):
    """The figure's canvas, not drawn yet, and its layers for `png`: per viewport its
    axes, its depth-buffered picture and the artists drawn over the picture."""
    lo, hi = _extent(rows)
    diag = float(np.linalg.norm(hi - lo)) or 1.0
    soups = [prepare_row(parts, face_budget, math.inf) for _, parts, _ in rows]
    grid, grid_axis = ground_grid(lo, hi)
    header = HEADER_PX + (TITLE_PX if title else 0)
    avail_h = TILE_PX - header - 2 * PAD_PX
    centres, scale = _one_scale(grid, soups, avail_h, diag)

    from matplotlib import patheffects
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n_rows = len(rows)
    fig = Figure(
        figsize=(4 * TILE_PX / DPI, n_rows * TILE_PX / DPI),
        dpi=DPI * SUPERSAMPLE,
        facecolor=BACKGROUND,
    )
    canvas = FigureCanvasAgg(fig)
    halo = [patheffects.withStroke(linewidth=2.2, foreground=BACKGROUND)]
    tile_w, tile_h = 1 / 4, 1 / n_rows
    layers = []  # per viewport: its axes, its picture and the artists drawn over it

    for r, ((label, _, poses), soup) in enumerate(zip(rows, soups)):
        for c, (view, R) in enumerate(VIEWS):
            rect = (c * tile_w, 1 - (r + 1) * tile_h, tile_w, tile_h)
            ax = viewport_axes(fig, rect, centres[c], scale, avail_h)
            y0 = ax.get_ylim()[0]  # the tile's bottom, for its header strip
            image = _draw_view(ax, R, soup, (grid, grid_axis), scale, diag)
            under = set(ax.get_children())
            _triad(ax, R, halo)
            if labels:
                _labels(ax, poses, R, scale, header, halo)
            _tile_header(ax, f"{label} — {view}", y0, header, scale)
            over = [a for a in ax.get_children() if a not in under]
            for a in over:
                a.set_animated(True)  # drawn after the picture, by png
            layers.append((ax, image, sorted(over, key=lambda a: a.get_zorder())))
    if title:
        heading = fig.text(
            0.5,
            1 - (TITLE_PX / 2) / (n_rows * TILE_PX),
            title,
            ha="center",
            va="center",
            fontsize=11,
            fontweight="bold",
            color=TEXT,
            zorder=8,
            animated=True,  # drawn last, over the viewports' header strips
        )
        layers.append((fig, None, [heading]))
    return canvas, layers


def _extent(rows: list[FigureRow]) -> tuple[np.ndarray, np.ndarray]:
    """The corners of the box around every finite point of every row; InputError
    when there is none."""
    all_pts = [pts for _, parts, _ in rows for pts in geometry_points(parts)]
    all_pts = [p for p in all_pts if len(p)]
    if not all_pts:
        raise InputError(
            "nothing to draw: no part has triangles or line segments"
            + ("" if rows else " (no poses given)")
        )
    pts = np.concatenate(all_pts)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if not len(pts):
        raise InputError("nothing to draw: every vertex is NaN or infinite")
    return pts.min(axis=0), pts.max(axis=0)


def _one_scale(grid: np.ndarray, soups, avail_h: float, diag: float):
    """One scale for every viewport (units per pixel: the view that needs the most
    room decides), and each view's centre."""
    avail_w = TILE_PX - 2 * PAD_PX
    centres, scale = [], 0.0
    for _, R in VIEWS:
        projected = [grid.reshape(-1, 3) @ R[:2].T]
        for s in soups:
            projected.append(s.tris.reshape(-1, 3) @ R[:2].T)
            projected.append(s.segs.reshape(-1, 3) @ R[:2].T)
        xy = np.concatenate(projected)
        a, b = xy.min(axis=0), xy.max(axis=0)
        centres.append((a + b) / 2)
        scale = max(scale, (b[0] - a[0]) / avail_w, (b[1] - a[1]) / avail_h)
    return centres, scale or diag / avail_w


def _draw_view(ax, R: np.ndarray, soup, ground, scale: float, diag: float):
    """The ground grid on `ax`, and the picture of the row's faces and segments seen
    along R: (TILE_PX * SUPERSAMPLE)^2 RGBA floats, None when nothing faces the viewer."""
    from matplotlib.collections import LineCollection

    grid, grid_axis = ground
    g = grid @ R[:2].T
    ax.add_collection(
        LineCollection(
            g,
            colors=[GRID_AXIS if a else GRID for a in grid_axis],
            linewidths=[0.9 if a else 0.6 for a in grid_axis],
            zorder=1,
        ),
        autolim=False,
    )
    tris, colour = project_view(soup, R, bias=diag * 1e-4, px=scale)
    if not len(tris):
        return None
    (xa, xb), (_ya, yb) = ax.get_xlim(), ax.get_ylim()
    n = TILE_PX * SUPERSAMPLE
    step = (xb - xa) / n  # data units per raster pixel
    screen = np.empty_like(tris)
    screen[:, :, 0] = (tris[:, :, 0] - xa) / step
    screen[:, :, 1] = (yb - tris[:, :, 1]) / step
    screen[:, :, 2] = tris[:, :, 2]
    return rasterise(screen, colour, n, n)


def _tile_header(ax, text: str, y0: float, header: float, scale: float) -> None:
    """The title strip inside the tile (whose bottom is at y0)."""
    tile_header(ax, y0, header, scale, ((header - HEADER_PX / 2, text),), 10)


def tile_header(ax, y0: float, header: float, scale: float, lines, fontsize: float) -> None:
    """A tile's header strip, `header` px tall at the top of the tile whose bottom
    is at y0, and its lines of text, each (px from the tile's top, text), centred."""
    ax.axhspan(
        y0 + (TILE_PX - header) * scale,
        y0 + TILE_PX * scale,
        color=HEADER_BG,
        zorder=6,
        lw=0,
    )
    ax.axhline(y0 + (TILE_PX - header) * scale, color=BORDER, lw=0.6, zorder=6)
    for top, text in lines:
        ax.text(
            0.5,
            1 - top / TILE_PX,
            text,
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=fontsize,
            color=TEXT,
            zorder=7,
            clip_on=True,
        )


def png(canvas, layers) -> bytes:
    """The figure drawn, each viewport's picture laid over its grid and under its
    titles, labels and axis icon; SUPERSAMPLE x SUPERSAMPLE blocks averaged:
    anti-aliased edges, and the exact size of 400 px per viewport."""
    with warnings.catch_warnings():
        # Link names in scripts DejaVu Sans lacks draw as boxes; no need to say so per glyph.
        warnings.filterwarnings("ignore", message="Glyph .* missing from")
        canvas.draw()
        buffer = np.asarray(canvas.buffer_rgba())
        height = buffer.shape[0]
        for ax, image, over in layers:
            if image is not None:
                x0, y0, x1, y1 = np.rint(ax.get_window_extent().extents).astype(int)
                tile = buffer[height - y1 : height - y0, x0:x1]
                hit = image[:, :, 3] > 0
                rgba, under = image[hit], tile[hit][:, :3] / 255.0
                blend = rgba[:, :3] * rgba[:, 3:] + under * (1 - rgba[:, 3:])
                tile[hit, :3] = np.rint(blend * 255).astype(np.uint8)
            for artist in over:
                ax.draw_artist(artist)  # the axes, or the figure for its title
    from PIL import Image  # a dependency of matplotlib

    picture = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba())
    picture = picture.convert("RGB").reduce(SUPERSAMPLE)
    out = io.BytesIO()
    picture.save(out, format="png")
    return out.getvalue()


def viewport_axes(fig, rect, centre, scale: float, avail_h: float):
    """One viewport's axes at `rect` (figure fractions): the background, a border, no
    ticks, TILE_PX pixels of `scale` units each around `centre`, room for the header."""
    ax = fig.add_axes(rect)
    ax.set_facecolor(BACKGROUND)
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_color(BORDER)
        spine.set_linewidth(0.8)
    cx, cy = centre
    half = TILE_PX / 2 * scale
    ax.set_xlim(cx - half, cx + half)
    y0 = cy - (avail_h / 2 + PAD_PX) * scale
    ax.set_ylim(y0, y0 + TILE_PX * scale)
    return ax


def _triad(ax, R: np.ndarray, halo) -> None:
    """The x/y/z axis directions, AutoCAD's UCS icon, in the lower left corner."""
    ox, oy, length = 0.075, 0.075, 0.055
    for axis, name, colour in ((0, "x", "#c8413b"), (1, "y", "#3f9a4a"), (2, "z", "#3a6fc4")):
        d = R[:2, axis]
        if np.linalg.norm(d) < 0.2:
            continue
        ex, ey = ox + length * d[0], oy + length * d[1]
        ax.annotate(
            "",
            xy=(ex, ey),
            xytext=(ox, oy),
            xycoords="axes fraction",
            arrowprops={
                "arrowstyle": "-|>",
                "color": colour,
                "lw": 1.1,
                "shrinkA": 0,
                "shrinkB": 0,
                "mutation_scale": 7,
            },
            zorder=5,
        )
        ax.text(
            ox + 1.45 * length * d[0],
            oy + 1.45 * length * d[1],
            name,
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=7,
            color=colour,
            zorder=5,
            path_effects=halo,
        )


LABEL_GAPS_PX = (3, 8, 14, 22, 32, 44, 58, 76, 100)  # rings of spots tried around an origin
LABEL_MARGIN_PX = 1.5  # free space kept between two labels (the halo is about 1 px)


def _labels(
    ax, poses: dict[str, np.ndarray], R: np.ndarray, scale: float, header: float, halo
) -> None:
    """Link names at the link origins. Names at (nearly) the same spot share one
    label; the labels are placed nearest the viewer first, each at the first spot
    around its origin (the four corners first, then rings farther out) where its
    measured box overlaps no label placed before it; a label moved off its corner
    gets a leader line to its origin."""
    spots = _label_spots(poses, R, scale)
    if not spots:
        return
    renderer = ax.figure.canvas.get_renderer()
    to_px = ax.transData.transform
    (xa, xb), (ya, yb) = ax.get_xlim(), ax.get_ylim()
    (left, bottom), (right, top) = to_px((xa, ya)), to_px((xb, yb))
    px = SUPERSAMPLE * DPI / 100  # display pixels per output pixel
    inside = (left, bottom, right, top - header * px)
    placed: list[tuple[float, float, float, float]] = []
    for xy, _depth, names in spots:
        text = ", ".join(names[:2]) + (f" +{len(names) - 2}" if len(names) > 2 else "")
        artist = ax.text(
            *xy,
            text,
            ha="left",
            va="bottom",
            fontsize=6,
            color=TEXT,
            zorder=4,
            path_effects=halo,
            clip_on=True,
            gid="link-label",
        )
        extent = artist.get_window_extent(renderer)
        size = (extent.width, extent.height)
        origin = to_px(xy)
        box, gap = _free_spot(origin, size, px, inside, placed)
        placed.append(box)
        artist.set_position(ax.transData.inverted().transform((box[0], box[1])))
        if gap > LABEL_GAPS_PX[0]:
            near = np.clip(origin, [box[0], box[1]], [box[2], box[3]])
            ax.plot(
                *ax.transData.inverted().transform([origin, near]).T,
                color=TEXT,
                lw=0.5,
                alpha=0.7,
                zorder=4,
                solid_capstyle="butt",
            )
    dots = np.array([xy for xy, _, _ in spots])
    ax.scatter(dots[:, 0], dots[:, 1], s=3.5, color=TEXT, zorder=4, linewidths=0, clip_on=True)


def _label_spots(poses: dict[str, np.ndarray], R: np.ndarray, scale: float):
    """(xy in view, depth, names) per spot, nearest the viewer first; origins
    within LABEL_MERGE_PX of a spot join it."""
    spots: list[tuple[np.ndarray, float, list[str]]] = []
    for name, m in poses.items():
        p = np.asarray(m, float)[:3, 3]
        if not np.isfinite(p).all():
            continue
        q = R @ p
        for xy, _depth, names in spots:
            if np.hypot(*(xy - q[:2])) < LABEL_MERGE_PX * scale:
                names.append(name)
                break
        else:
            spots.append((q[:2], q[2], [name]))
    spots.sort(key=lambda s: -s[1])
    return spots


def _free_spot(origin, size, px: float, inside, placed):
    """The first box of `size` (display pixels) around `origin` inside `inside` that
    keeps LABEL_MARGIN_PX from every placed box, and its gap in output pixels; the
    first corner when there is none."""
    w, h = size
    margin = LABEL_MARGIN_PX * px
    first = None
    for gap in LABEL_GAPS_PX:
        steps = 4 if gap == LABEL_GAPS_PX[0] else 12
        for k in range(steps):
            angle = (np.pi / 4 + k * np.pi / 2) if steps == 4 else k * np.pi / 6 + np.pi / 12
            c, s = np.cos(angle), np.sin(angle)
            x = origin[0] + gap * px * c - (0 if c > 0.3 else w if c < -0.3 else w / 2)
            y = origin[1] + gap * px * s - (0 if s > 0.3 else h if s < -0.3 else h / 2)
            box = (x, y, x + w, y + h)
            first = first or (box, gap)
            fits = inside[0] <= x and x + w <= inside[2] and inside[1] <= y and y + h <= inside[3]
            if fits and not any(
                x - margin < b[2]
                and b[0] < x + w + margin
                and y - margin < b[3]
                and b[1] < y + h + margin
                for b in placed
            ):
                return box, gap
    return first
