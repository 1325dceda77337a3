"""What `robosim view --play FILE --world FILE --workspace FILE` reads: the motion
(through `sim_input`, the reader of `robosim sim --path`), the obstacles (as
`robosim path --world` loads them) and the workspace map (the ASCII PLY of
`robosim workspace -o`). Errors are located at their line and column."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import CompileError, Pos, error
from ..numbers import parse_number
from .boundary import note, warn
from .options import load

PLY_NEEDS = ("x", "y", "z", "red", "green", "blue", "manipulability_max")


def recording_reader(path: Path, world_scene, check_collisions: bool = True):
    """`recording(scene)` for PlayExtension: the CSV read against the scene's
    slider joints (limits and units as `robosim sim --path` checks them), the
    frame's trace, and the colliding pairs at every sample (with the obstacles of
    `world_scene`, a (kin, src) pair, or None). One reading per loaded robot."""
    from ..drawing.viewer_play import Recording, sample_contacts
    from .sim_input import frame_positions, read_reference

    cache: dict[int, Recording] = {}

    def recording(scene) -> Recording:
        key = id(scene)
        if key not in cache:
            kin = scene.kin
            driven = [s.joint for s in scene.sliders()]
            limits = {n: (kin.joint(n).lower, kin.joint(n).upper) for n in driven}
            slides = frozenset(n for n in driven if kin.joint(n).kind == "prismatic")
            ref = read_reference(path, driven, limits, slides)
            rec = Recording(ref.joints, ref.times, ref.q, frame_positions(path), (), str(path))
            if check_collisions:
                contacts = _contacts(scene, world_scene)
                rec = replace(rec, contacts=sample_contacts(scene, rec, contacts))
            cache.clear()
            cache[key] = rec
        return cache[key]

    return recording


def _contacts(scene, world_scene):
    """CollisionScene.contacts for the robot (and the obstacles), as `path --check`
    builds it; pairs touching at home are left out, as there."""
    from ..motion.collision import collision_scene
    from ..sources.meshes import resolve_mesh_path

    src, kin = scene.src, scene.kin
    world = None
    if world_scene is not None:
        wkin, wsrc = world_scene
        world = (wkin, wsrc, lambda f: resolve_mesh_path(f, wsrc))
    size = scene.framing({})[2]
    collisions = collision_scene(kin, src, lambda f: resolve_mesh_path(f, src), warn, world, size)
    if collisions.home_pairs:
        note(
            f"--play: {len(collisions.home_pairs)} link pair(s) already touch at home and "
            "are not checked for self-collision"
        )
    return collisions.contacts


def load_world(world: str, package_dirs):
    """The obstacles' robot (kin, src), read as `robosim path --world` reads it."""
    wsrc, wkin = load(world, None, package_dirs)
    return wkin, wsrc


def read_cloud(path: Path):
    """The voxel centres, colours and best manipulability of an ASCII PLY that
    `robosim workspace -o` wrote."""
    from ..drawing.viewer_cloud import Cloud

    where = lambda line, col=1: Pos(str(path), line, col)  # noqa: E731
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        why = (exc.strerror or str(exc)).lower()
        raise CompileError([error(f"cannot read the map: {why}", Pos.of_file(str(path)))]) from exc
    except UnicodeDecodeError as exc:
        message = f"cannot read the map: not an ASCII PLY (byte {exc.start})"
        raise CompileError([error(message, Pos.of_file(str(path)))]) from exc
    if not lines or lines[0].strip() != "ply":
        raise CompileError([error("not a PLY file (its first line is not 'ply')", where(1))])
    names, count, end = _ply_header(path, lines)
    rows = np.empty((count, len(PLY_NEEDS)))
    picks = [names.index(n) for n in PLY_NEEDS]
    for r in range(count):
        k = end + 1 + r
        if k >= len(lines):
            message = f"the header says {count} vertices, the file has {r}"
            raise CompileError([error(message, where(len(lines)))])
        cells = lines[k].split()
        if len(cells) != len(names):
            message = f"a vertex of {len(cells)} values, the header names {len(names)} properties"
            raise CompileError([error(message, where(k + 1))])
        for c, p in enumerate(picks):
            value = parse_number(cells[p])
            if value is None:
                message = f"{cells[p]!r} is not a finite number"
                raise CompileError([error(message, where(k + 1, _column(lines[k], p)))])
            rows[r, c] = value
    colours = np.clip(rows[:, 3:6], 0, 255).astype(np.uint8)
    return Cloud(rows[:, :3], colours, rows[:, 6], str(path))


def _ply_header(path: Path, lines: list[str]) -> tuple[list[str], int, int]:
    """The vertex properties' names, the vertex count and the end_header line index."""
    names: list[str] = []
    count = None
    for i, line in enumerate(lines):
        words = line.split()
        if words[:1] == ["format"] and words[1:2] != ["ascii"]:
            message = "a binary PLY: `robosim workspace -o` writes ASCII ones"
            raise CompileError([error(message, Pos(str(path), i + 1, 8))])
        if words[:2] == ["element", "vertex"] and len(words) == 3 and words[2].isdigit():
            count = int(words[2])
        if words[:1] == ["property"] and count is not None and len(words) >= 3:
            names.append(words[-1])
        if words == ["end_header"]:
            missing = [n for n in PLY_NEEDS if n not in names]
            if count is None or missing:
                what = "no 'element vertex N'" if count is None else f"no {', '.join(missing)}"
                message = f"not a workspace map of `robosim workspace -o`: {what}"
                raise CompileError([error(message, Pos(str(path), i + 1, 1))])
            return names, count, i
    raise CompileError([error("the PLY header has no end_header", Pos(str(path), len(lines), 1))])


def _column(line: str, p: int) -> int:
    """The 1-based column where the p-th blank-separated cell of `line` starts."""
    col, seen, inside = 0, -1, False
    for col, ch in enumerate(line):
        if not ch.isspace() and not inside:
            seen += 1
            if seen == p:
                return col + 1
        inside = not ch.isspace()
    return col + 1
