"""render_figure: four shaded viewports per pose, one scale, exact picture size."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import trimesh
from conftest import ROBOTS, assert_exit
from conftest import run_cli as _run
from PIL import Image

from robosim_cli.drawing.render import HEADER_PX, TILE_PX, TITLE_PX, render_figure
from robosim_cli.drawing.render_geometry import decimate, is_closed
from robosim_cli.drawing.scene import WorldPart
from robosim_cli.errors import InputError

RED = (0.85, 0.20, 0.18, 1.0)
BLUE = (0.20, 0.42, 0.85, 1.0)
GREEN = (0.20, 0.70, 0.25, 1.0)
VIEWS = ("top", "front", "side", "isometric")


def mesh_part(link, mesh, rgba, at=(0.0, 0.0, 0.0)):
    return WorldPart(link, np.asarray(mesh.vertices) + at, np.asarray(mesh.faces), None, rgba)


def polyline(link, points, rgba):
    points = np.asarray(points, float)
    segments = np.stack([np.arange(len(points) - 1), np.arange(1, len(points))], axis=1)
    return WorldPart(link, points, None, segments, rgba)


def scene(box_at):
    """A blue column at the origin, a red 0.2 m cube at `box_at`, a green helix."""
    column = mesh_part(
        "column", trimesh.creation.cylinder(0.1, 0.6, sections=48), BLUE, (0, 0, 0.3)
    )
    cube = mesh_part("cube", trimesh.creation.box((0.2, 0.2, 0.2)), RED, box_at)
    t = np.linspace(0, 1, 40)
    helix = polyline(
        "helix",
        np.stack(
            [-0.35 + 0.12 * np.cos(9 * t), -0.3 + 0.12 * np.sin(9 * t), 0.05 + 0.5 * t], axis=1
        ),
        GREEN,
    )
    poses = {"column": np.eye(4), "cube": np.eye(4)}
    poses["cube"][:3, 3] = box_at
    return [column, cube, helix], poses


@pytest.fixture(scope="module")
def picture(tmp_path_factory):
    out = tmp_path_factory.mktemp("render") / "poses.png"
    rows = [("home", *scene((0.5, 0.3, 0.1))), ("moved", *scene((0.5, -0.3, 0.1)))]
    render_figure(rows, out)
    return out, np.asarray(Image.open(out).convert("RGB")).astype(float) / 255.0


def tile(image, row, view):
    c = VIEWS.index(view)
    return image[row * TILE_PX : (row + 1) * TILE_PX, c * TILE_PX : (c + 1) * TILE_PX]


def coloured(pixels, rgba):
    """Mask of pixels that are a shade of `rgba` (k * colour, k from dark to full)."""
    c = np.asarray(rgba[:3])
    k = (pixels @ c) / (c @ c)
    residual = np.linalg.norm(pixels - k[..., None] * c, axis=-1)
    return (k > 0.25) & (k < 1.05) & (residual < 0.05)


def centroid(mask):
    ys, xs = np.nonzero(mask)
    return xs.mean(), ys.mean()


def test_picture_size_is_four_tiles_per_row(picture):
    out, image = picture
    with Image.open(out) as im:
        assert im.size == (1600, 800)
    assert image.shape == (800, 1600, 3)
    assert not list(out.parent.glob(".*.tmp"))  # the temporary file was moved in place


def test_every_viewport_shows_every_part(picture):
    _, image = picture
    for row in (0, 1):
        for view in VIEWS:
            t = tile(image, row, view)
            assert coloured(t, BLUE).sum() > 300, (row, view)
            assert coloured(t, RED).sum() > 150, (row, view)
            assert coloured(t, GREEN).sum() > 30, (row, view)  # the helix


def test_parts_are_shaded_not_flat(picture):
    _, image = picture
    t = tile(image, 0, "isometric")
    c = np.asarray(BLUE[:3])
    k = (t[coloured(t, BLUE)] @ c) / (c @ c)
    assert k.max() - k.min() > 0.3  # lit and unlit sides of the column differ


def test_views_are_oriented(picture):
    _, image = picture
    # The cube sits at +x, +y from the column in row 0.
    top = tile(image, 0, "top")
    cube_x, cube_y = centroid(coloured(top, RED))
    col_x, col_y = centroid(coloured(top, BLUE))
    assert cube_x > TILE_PX / 2 and cube_x > col_x  # x to the right
    assert cube_y < col_y  # y up (image rows grow downward)
    front = tile(image, 0, "front")  # x right, z up
    assert centroid(coloured(front, RED))[0] > centroid(coloured(front, BLUE))[0]
    side = tile(image, 0, "side")  # y right, z up
    assert centroid(coloured(side, RED))[0] > centroid(coloured(side, BLUE))[0]
    side_moved = tile(image, 1, "side")  # the cube went to -y
    assert centroid(coloured(side_moved, RED))[0] < centroid(coloured(side_moved, BLUE))[0]
    top_moved = tile(image, 1, "top")
    assert centroid(coloured(top_moved, RED))[1] > centroid(coloured(top_moved, BLUE))[1]


def test_cube_keeps_its_proportions_from_above(picture):
    _, image = picture
    ys, xs = np.nonzero(coloured(tile(image, 0, "top"), RED))
    width, height = xs.max() - xs.min(), ys.max() - ys.min()
    assert width > 20
    assert abs(width - height) <= 2


def test_tall_robot_fits_below_the_titles_undistorted(tmp_path):
    out = tmp_path / "tall.png"
    column = trimesh.creation.cylinder(0.1, 2.0, sections=48)
    render_figure([("tall", [mesh_part("c", column, BLUE, (0, 0, 1.0))], {})], out, title="t")
    image = np.asarray(Image.open(out).convert("RGB")).astype(float) / 255.0
    for view in ("front", "side", "isometric"):
        ys, xs = np.nonzero(coloured(tile(image, 0, view), BLUE))
        assert ys.min() > HEADER_PX + TITLE_PX and ys.max() < TILE_PX - 2, view
        assert 0 < xs.min() and xs.max() < TILE_PX - 1, view
    ys, xs = np.nonzero(coloured(tile(image, 0, "front"), BLUE))
    height, width = ys.max() - ys.min() + 1, xs.max() - xs.min() + 1
    assert height > 250  # the tallest view fills the tile's height
    assert abs(height / width - 10) < 1  # 2 m by 0.2 m


def test_rows_share_scale_and_limits(picture):
    _, image = picture
    for view in VIEWS:
        if view == "top":
            continue  # the cube moved next to the column there
        a = np.nonzero(coloured(tile(image, 0, view), BLUE))
        b = np.nonzero(coloured(tile(image, 1, view), BLUE))
        for axis in (0, 1):
            assert abs(a[axis].min() - b[axis].min()) <= 1, view
            assert abs(a[axis].max() - b[axis].max()) <= 1, view


def test_labels_are_written_at_the_link_origins(tmp_path):
    """The same two poses with and without --labels: the pictures have the same size and
    differ only in a name drawn (dark text) right beside the labelled link's origin, which
    moves with the link. Only the cube has a pose, so only the cube gets a label; it is
    centred on its origin, so in every view the origin is the centre of its red pixels."""
    rows = []
    for at in ((0.5, 0.3, 0.1), (0.5, -0.3, 0.1)):
        parts, poses = scene(at)
        rows.append((f"cube at {at}", parts, {"cube": poses["cube"]}))
    pictures = {}
    for labels in (False, True):
        out = tmp_path / f"labels-{labels}.png"
        render_figure(rows, out, labels=labels, title="a robot")
        with Image.open(out) as im:
            assert im.size == (1600, 800)
            pictures[labels] = np.asarray(im.convert("RGB")).astype(float) / 255.0
    for row in (0, 1):
        for view in VIEWS:
            plain, labelled = tile(pictures[False], row, view), tile(pictures[True], row, view)
            changed = np.abs(labelled - plain).max(axis=2) > 0
            assert changed.sum() > 100, (row, view)  # a word, not a stray pixel
            text = changed & (labelled.max(axis=2) < 0.45)  # drawn in the dark text colour
            assert text.sum() > 10, (row, view)
            cx, cy = centroid(coloured(plain, RED))
            ys, xs = np.nonzero(changed)
            assert np.hypot(xs - cx, ys - cy).max() < 35, (row, view)  # beside the origin


def test_nothing_to_draw_is_an_input_error(tmp_path):
    out = tmp_path / "empty.png"
    empty = WorldPart("base", np.zeros((0, 3)), None, None, RED)
    with pytest.raises(InputError, match="nothing to draw"):
        render_figure([("home", [empty], {"base": np.eye(4)})], out)
    with pytest.raises(InputError, match="nothing to draw"):
        render_figure([], out)
    with pytest.raises(InputError, match="nothing to draw"):
        render_figure([("home", [], {})], out)
    assert not list(tmp_path.iterdir())


def test_decimation_meets_budget_and_keeps_the_shape():
    sphere = trimesh.creation.uv_sphere(radius=0.5, count=[225, 225])
    v, f = np.asarray(sphere.vertices), np.asarray(sphere.faces)
    assert len(f) > 95_000
    [(dv, df)] = decimate([(v, f)], 5000)
    assert 1500 < len(df) <= 5000
    used = dv[np.unique(df)]
    assert np.allclose(used.min(axis=0), v.min(axis=0), atol=0.03)
    assert np.allclose(used.max(axis=0), v.max(axis=0), atol=0.03)
    radius = np.linalg.norm(used, axis=1)
    assert np.all(np.abs(radius - 0.5) < 0.03)  # still on the sphere


def test_decimation_keeps_small_parts_and_light_scenes():
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    sphere = trimesh.creation.icosphere(subdivisions=6)  # 81920 faces
    meshes = [
        (np.asarray(box.vertices), np.asarray(box.faces)),
        (np.asarray(sphere.vertices), np.asarray(sphere.faces)),
    ]
    (bv, bf), (_, sf) = decimate(meshes, 10_000)
    assert len(bf) == 12 and np.array_equal(bv, box.vertices)
    assert len(sf) <= 10_000 - 12
    assert decimate(meshes[:1], 10_000)[0][1] is meshes[0][1]


def test_closed_meshes_are_recognised():
    sphere = trimesh.creation.icosphere(subdivisions=2)
    assert is_closed(sphere.vertices, sphere.faces)
    assert not is_closed(sphere.vertices, sphere.faces[1:])
    # A triangle soup (every face with its own vertices) is welded first.
    soup = sphere.vertices[sphere.faces].reshape(-1, 3)
    assert is_closed(soup, np.arange(len(soup)).reshape(-1, 3))


def test_large_decimated_scene_renders(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=6, radius=0.3)
    parts = [mesh_part("a", sphere, BLUE, (0, 0, 0.3)), mesh_part("b", sphere, RED, (0.7, 0, 0.3))]
    out = tmp_path / "big.png"
    render_figure([("home", parts, {})], out, face_budget=20_000)
    image = np.asarray(Image.open(out).convert("RGB")).astype(float) / 255.0
    assert image.shape == (400, 1600, 3)
    for view in VIEWS:
        assert coloured(tile(image, 0, view), RED).sum() > 500


def test_importing_render_does_not_import_matplotlib():
    code = "import sys, robosim_cli.drawing.render; print('matplotlib' in sys.modules)"
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"


# -- through the command line ----------------------------------------------------------


def _non_empty_tiles(path, rows: int) -> int:
    image = np.asarray(Image.open(path).convert("RGB")).astype(int)
    count = 0
    for r in range(rows):
        for c in range(4):
            t = image[r * TILE_PX : (r + 1) * TILE_PX, c * TILE_PX : (c + 1) * TILE_PX]
            # robot pixels are saturated colours; background, grid and text are grey
            saturation = t.max(axis=2) - t.min(axis=2)
            count += int((saturation > 60).sum() > 200)
    return count


def test_render_command_draws_a_row_per_pose(tmp_path):
    out = tmp_path / "paper.png"
    result = _run(
        "render",
        ROBOTS / "paper_robot.lsp",
        "--pose",
        "",
        "--pose",
        "arm1=45",
        "--pose",
        "arm4=60",
        "--labels",
        "-o",
        out,
    )
    assert_exit(result, 0)
    assert Image.open(out).size == (4 * TILE_PX, 3 * TILE_PX)
    assert _non_empty_tiles(out, 3) == 12


def test_render_errors(tmp_path):
    result = _run("render", ROBOTS / "paper_robot.lsp", "-o", tmp_path / "x.jpg")
    assert result.exit_code == 1 and "render writes a .png" in result.stderr
    result = _run(
        "render", ROBOTS / "paper_robot.lsp", "--pose", "arm1=500", "-o", tmp_path / "x.png"
    )
    assert result.exit_code == 1 and "outside its limits" in result.stderr
    assert not (tmp_path / "x.png").exists()


def test_demo_writes_figure_and_glb(tmp_path):
    result = _run("demo", "--out-dir", tmp_path)
    assert_exit(result, 0)
    assert Image.open(tmp_path / "paper_robot.png").size == (4 * TILE_PX, 3 * TILE_PX)
    assert _non_empty_tiles(tmp_path / "paper_robot.png", 3) == 12
    assert (tmp_path / "paper_robot.glb").read_bytes()[:4] == b"glTF"
    assert str(tmp_path / "paper_robot.png") in result.stdout
