"""render: per-pixel depth (no speckles where parts interpenetrate, no seams along
boxes seen edge-on), deterministic bytes, and --labels that never overlap."""

from __future__ import annotations

import io
import itertools
import math

import numpy as np
import pytest
import trimesh
from PIL import Image
from test_render import BLUE, RED, coloured, mesh_part, tile

from robosim_cli.cli.options import load
from robosim_cli.drawing.figure import figure_rows
from robosim_cli.drawing.raster import rasterise
from robosim_cli.drawing.render import figure, figure_png, png
from robosim_cli.drawing.scene import WorldPart

THETA = math.radians(40.0)
SLAB = (0.9, 0.12, 0.2)  # the blue box's size, turned THETA about z, centred at SLAB_AT
SLAB_AT = np.array([0.0, -0.1, 0.05])
CUBE = 0.4  # the red cube's side, centred at the origin


def _rz(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _ray_box(origin, d, rot: np.ndarray, centre: np.ndarray, half) -> np.ndarray:
    """Distance along `d` from each origin (k, 3) to the box `rot`, `centre`,
    half-sizes `half` (the slab method); inf where the ray misses it."""
    o = (origin - centre) @ rot  # into the box's frame
    d = np.asarray(d, float) @ rot
    near, far = np.full(len(o), -np.inf), np.full(len(o), np.inf)
    for k in range(3):
        if abs(d[k]) < 1e-12:
            outside = np.abs(o[:, k]) > half[k]
            near[outside], far[outside] = np.inf, -np.inf
            continue
        a, b = (-half[k] - o[:, k]) / d[k], (half[k] - o[:, k]) / d[k]
        near, far = np.maximum(near, np.minimum(a, b)), np.minimum(far, np.maximum(a, b))
    return np.where(near <= far, near, np.inf)


def _boxes() -> list[WorldPart]:
    cube = mesh_part("cube", trimesh.creation.box((CUBE,) * 3), RED)
    slab = trimesh.creation.box(SLAB)
    slab.apply_transform(trimesh.transformations.rotation_matrix(THETA, (0, 0, 1)))
    return [cube, mesh_part("slab", slab, BLUE, SLAB_AT)]


# Per view: the axis across the screen, the ray's start (the viewer's side) and direction.
_RAYS = {
    "front": (0, np.array([0.0, -10.0, 0.0]), (0, 1, 0)),
    "side": (1, np.array([10.0, 0.0, 0.0]), (-1, 0, 0)),
}


def _expected(view: str, shape, left: int, top: int, px: float, lo: float, margin: float):
    """Per pixel of the view: 0 (nothing), 1 (the cube) or 2 (the slab) nearest, and
    whether that holds over the pixel's neighbourhood `margin` pixels wide."""
    across, start, direction = _RAYS[view]
    rows, cols = np.mgrid[0 : shape[0], 0 : shape[1]]

    def nearest(dx: float, dz: float) -> np.ndarray:
        origin = np.tile(start, (rows.size, 1))
        origin[:, across] = lo + (cols.ravel() - left + 0.5 + dx) * px
        origin[:, 2] = CUBE / 2 - (rows.ravel() - top + 0.5 + dz) * px
        t_cube = _ray_box(origin, direction, np.eye(3), np.zeros(3), np.full(3, CUBE / 2))
        t_slab = _ray_box(origin, direction, _rz(THETA), SLAB_AT, np.asarray(SLAB) / 2)
        which = np.where(t_cube < t_slab, 1, 2)
        return np.where(np.isinf(np.minimum(t_cube, t_slab)), 0, which).reshape(rows.shape)

    expected = nearest(0, 0)
    stable = np.ones_like(expected, bool)
    for dx, dz in itertools.product((-margin, 0, margin), repeat=2):
        stable &= nearest(dx, dz) == expected
    return expected, stable


def test_interpenetrating_boxes_show_the_nearer_surface_at_every_pixel():
    """A red cube and a blue slab turned 40 degrees through it, so that each is the
    nearer in parts of the other's outline. Front and side views: the pixels are
    mapped to world coordinates from the outline's box (known from the sizes), the
    nearest surface is found by casting a ray per pixel by hand, and every pixel
    whose answer is the same a pixel and a half around it has that surface's colour."""
    image = np.asarray(Image.open(io.BytesIO(figure_png([("boxes", _boxes(), {})]))))
    image = image[..., :3].astype(float) / 255
    c, s = math.cos(THETA), math.sin(THETA)
    half_x = SLAB[0] / 2 * c + SLAB[1] / 2 * s  # the turned slab's half-extents
    half_y = SLAB[0] / 2 * s + SLAB[1] / 2 * c
    spans = {"front": (-half_x, half_x), "side": (SLAB_AT[1] - half_y, SLAB_AT[1] + half_y)}
    for view, (lo, hi) in spans.items():
        picture = tile(image, 0, view)
        red, blue = coloured(picture, RED), coloured(picture, BLUE)
        ys, xs = np.nonzero(red | blue)
        px = (hi - lo) / (xs.max() - xs.min() + 1)  # metres per pixel
        assert abs(CUBE / (ys.max() - ys.min() + 1) - px) < 0.02 * px  # one scale both ways
        expected, stable = _expected(view, picture.shape, xs.min(), ys.min(), px, lo, 1.5)
        for k in (1, 2):
            assert ((expected == k) & stable).sum() > 2000, view  # both surfaces show
        got = np.where(red, 1, np.where(blue, 2, 0))
        assert (got[stable] != expected[stable]).sum() == 0, view


@pytest.mark.parametrize("tilt", [0.0, 1e-6, 1e-3])
def test_a_box_seen_edge_on_has_no_seam(tilt):
    """A long box along x, tilted `tilt` rad about x and z, so that its faces along
    the view are seen edge-on or nearly so in the front and top views. Every row of
    its outline, the edge rows included, is one colour from end to end (away from
    the two ends and the post it meets): no dashed seam."""
    b = trimesh.creation.box((0.8, 0.1, 0.1))
    for axis in ((1, 0, 0), (0, 0, 1)):
        b.apply_transform(trimesh.transformations.rotation_matrix(tilt, axis))
    beam = mesh_part("beam", b, BLUE, (0, 0, 0.3))
    post = mesh_part("post", trimesh.creation.box((0.1, 0.1, 0.3)), RED, (0.45, 0, 0.15))
    data = figure_png([("beam", [beam, post], {})])
    image = np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).astype(float) / 255
    for view in ("front", "top"):  # the side view sees the beam end-on
        picture = tile(image, 0, view)
        ys, xs = np.nonzero(coloured(picture, BLUE))
        x0, x1 = xs.min() + 3, xs.max() - 3
        if view == "top":
            x1 = min(x1, np.nonzero(coloured(picture, RED))[1].min() - 3)
        for y in range(ys.min(), ys.max() + 1):
            line = picture[y, x0:x1]
            assert np.abs(line - np.median(line, axis=0)).max() < 0.02, (view, y)


def test_the_picture_is_the_same_bytes_every_time():
    rows = [("boxes", _boxes(), {})]
    assert figure_png(rows, labels=True, title="t") == figure_png(rows, labels=True, title="t")


def _label_boxes(rows) -> list[list[tuple[float, float, float, float]]]:
    canvas, layers = figure(rows, True, "labels", 40000)
    png(canvas, layers)
    renderer = canvas.get_renderer()
    out = []
    for _ax, _image, over in layers[:-1]:  # the last layer is the figure's title
        labels = [a for a in over if a.get_gid() == "link-label"]
        out.append([tuple(a.get_window_extent(renderer).extents) for a in labels])
    return out


def _overlaps(boxes) -> int:
    return sum(
        a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
        for a, b in itertools.combinations(boxes, 2)
    )


def test_labels_at_frames_piled_up_do_not_overlap():
    """Nine frames 2 cm apart on a diagonal (about 7 px: each keeps its own label,
    and the four corners around one origin cover the next ones'): no two label
    boxes, as matplotlib measures them drawn, overlap in any viewport."""
    poses = {}
    for k in range(9):
        m = np.eye(4)
        m[:3, 3] = (0.3 + 0.02 * k, 0.02 * k, 0.4 + 0.02 * k)
        poses[f"frame_{k}"] = m
    rows = [("pile", _boxes(), poses)]
    for boxes in _label_boxes(rows):
        assert len(boxes) >= 5
        assert _overlaps(boxes) == 0


def test_panda_wrist_labels_do_not_overlap():
    src, kin = load("panda", None)
    poses = [(None, {}), (None, {"panda_joint6": 30.0, "panda_joint4": -120.0})]
    rows = figure_rows(src, kin, {}, poses, True, True, 24, None, None, lambda _m: None)
    for boxes in _label_boxes(rows):
        assert len(boxes) >= 3
        assert _overlaps(boxes) == 0


def test_rasterise_fills_shared_edges_and_keeps_the_nearest():
    """Two triangles sharing a diagonal tile a 6 x 4 rectangle exactly (every pixel
    centre inside it, none outside); a nearer triangle over it wins where it covers."""
    quad = np.array([[[1, 1, 0], [7, 1, 0], [7, 5, 0]], [[1, 1, 0], [7, 5, 0], [1, 5, 0]]], float)
    front = np.array([[[0, 0, 1], [4, 0, 1], [0, 4, 1]]], float)
    colours = np.array([[1, 0, 0, 1], [1, 0, 0, 1], [0, 0, 1, 1]], float)
    image = rasterise(np.concatenate([quad, front]), colours, 10, 8)
    jj, ii = np.meshgrid(np.arange(10) + 0.5, np.arange(8) + 0.5)
    in_quad = (jj >= 1) & (jj <= 7) & (ii >= 1) & (ii <= 5)
    in_front = jj + ii <= 4
    assert (image[..., 3] > 0).tolist() == (in_quad | in_front).tolist()
    assert (image[..., 2] == 1).tolist() == in_front.tolist()
