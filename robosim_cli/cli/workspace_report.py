"""`robosim workspace`'s reports: the table and the JSON on standard output, the
voxel map written as .npy, .csv or .ply (coloured by manipulability), and the
parsing of --dexterous. The figures come from workspace/summary.py.
"""

from __future__ import annotations

import json

import numpy as np

from ..numbers import counted, num, parse_number
from ..workspace.voxels import VoxelMap


def parse_dexterous(text: str) -> tuple[float, bool]:
    """'50%' (of the largest manipulability sampled) or an absolute value."""
    t = text.strip()
    relative = t.endswith("%")
    value = parse_number(t[:-1] if relative else t)
    if value is None or value < 0 or (relative and value > 100):
        raise ValueError(f"expected a percentage (50%) or a manipulability >= 0, got {text!r}")
    return (value / 100 if relative else value), relative


def render_json(rep: dict) -> str:
    return json.dumps(rep, indent=2)


def _g(x: float) -> str:
    return f"{x:.6g}"


SHAPE_WORDS = {
    "volume": "volume",
    "plane": "area",
    "surface": "area",
    "line": "length",
    "curve": "length",
}


def render_table(rep: dict) -> str:
    n = rep["samples"]
    lines = [
        f"workspace of {rep['frame']} ({rep['source']}): {n} samples of "
        f"{counted(len(rep['joints']), 'joint')}, seed {rep['seed']}, voxel {num(rep['voxel'])} m",
    ]
    for name, (lo, hi) in rep["joints"].items():
        lines.append(f"  {name:<22} {_g(lo)} .. {_g(hi)} {rep['units']['joints'][name]}")
    for name, value in rep["held"].items():
        lines.append(f"  {name:<22} held at {_g(value)} {rep['units']['joints'][name]}")
    if rep["rejected"]:
        why = "a mimic follower left its limits"
        if rep.get("loops"):
            why = "a closed loop did not assemble, or a mimic follower left its limits"
        lines.append(f"{rep['rejected']} samples rejected: {why}")
    lines += _measure_lines(rep)
    lo, hi = rep["bbox"]["min"], rep["bbox"]["max"]
    lines.append(
        "bounding box        "
        + "  ".join(f"{a} {_g(lo[i])} .. {_g(hi[i])}" for i, a in enumerate("xyz"))
        + " m"
    )
    lines.append(f"max reach           {_g(rep['max_reach'])} m from the root (world origin)")
    man = rep["manipulability"]
    lines.append(f"manipulability      max {_g(man['max'])}, mean {_g(man['mean'])}")
    dex = rep["dexterous"]
    of = f", {_g(100 * dex['of_max'])} % of the max" if dex["of_max"] is not None else ""
    if dex["estimate"] is not None:
        lines.append(
            f"dexterous volume    {_g(dex['estimate'])} m^3 (estimate, as the reachable one; "
            f"{dex['voxels']} voxels whose best manipulability >= {_g(dex['threshold'])}{of},"
            f" {_g(dex['volume'])} m^3 counted full)"
        )
    else:
        lines.append(
            f"dexterous voxels    {dex['voxels']} ({_g(dex['volume'])} m^3 counted full) whose "
            f"best manipulability >= {_g(dex['threshold'])}{of}"
        )
    lines.append(f"(manipulability: {rep['units']['manipulability']})")
    return "\n".join(lines)


def _measure_lines(rep: dict) -> list[str]:
    """The measure, its bounds and how it was counted; the voxel map's volumes; the
    convergence of the estimate."""
    m, u = rep["measure"], rep["measure"]["unit"]
    kind, word = m["kind"], SHAPE_WORDS[m["kind"]]
    h = num(rep["voxel"])
    head = f"reachable {word:<9} {_g(m['estimate'])} {u}"
    if m["interior"] is not None:
        head += f" (estimate; between {_g(m['interior'])} and {_g(m['occupied'])} {u})"
    lines = [head]
    if kind == "volume":
        lines += [
            f"  occupied          {_g(rep['volume'])} m^3 ({rep['voxels']} voxels of "
            f"{_g(rep['voxel'] ** 3)} m^3, each counted full: an upper bound)",
            f"  interior          {_g(rep['interior_volume'])} m^3 ({rep['interior_voxels']} "
            "voxels whose 26 neighbours are all occupied: a lower bound)",
            "  the estimate counts interior voxels full and boundary voxels by the fraction "
            "of them the set fills",
        ]
    elif kind in ("plane", "line"):
        axis = "normal" if kind == "plane" else "direction"
        cell = "pixels" if kind == "plane" else "bins"
        lines.append(
            f"  the frame moves in a {kind} ({axis} {' '.join(_g(x) for x in m[axis])}): "
            f"{m['cells']} {cell} of {h} m in it are occupied, the estimate counts "
            "interior ones full and boundary ones by the fraction of them the set fills"
        )
    else:
        per = "1/|n|_1 of the surface's normal" if kind == "surface" else "its samples' chord"
        lines.append(
            f"  the frame moves on a {kind}, not in a {'plane' if kind == 'surface' else 'line'}:"
            f" {rep['voxels']} voxels of {h} m are crossed ({_g(m['occupied'])} {u} at one "
            f"voxel {'face' if kind == 'surface' else 'edge'} each), each weighted by {per}"
        )
    if kind != "volume":
        lines.append(
            f"voxel map           {rep['voxels']} voxels, {_g(rep['volume'])} m^3 (a {kind} "
            "has no volume: these are the voxels it crosses)"
        )
    conv = rep["convergence"]
    lines.append(f"{word} with the first samples (estimate; occupied volume):")
    for c in conv:
        lines.append(
            f"  with {c['samples']:>12} samples  {_g(c['estimate'])} {u}; {_g(c['volume'])} m^3"
        )
    if len(conv) >= 2 and conv[-2]["estimate"] > 0:
        change = 100 * (conv[-1]["estimate"] / conv[-2]["estimate"] - 1)
        lines.append(f"  change of the estimate over the last doubling  {change:+.2f} %")
    return lines


# -- outputs -----------------------------------------------------------------------


def voxel_table(vmap: VoxelMap, voxel: float) -> np.ndarray:
    """(M, 6): voxel centre x y z (m), count, mean and max manipulability."""
    centres = vmap.indices() * voxel
    mean = vmap.wsum / np.maximum(vmap.count, 1)
    return np.column_stack([centres, vmap.count.astype(float), mean, vmap.wmax])


def npy_bytes(table: np.ndarray) -> bytes:
    import io

    buf = io.BytesIO()
    np.save(buf, table, allow_pickle=False)
    return buf.getvalue()


def csv_bytes(table: np.ndarray) -> bytes:
    rows = [",".join(("x_m", "y_m", "z_m", "count", "manipulability_mean", "manipulability_max"))]
    for x, y, z, c, mean, mx in table.tolist():
        rows.append(f"{num(x)},{num(y)},{num(z)},{int(c)},{num(mean)},{num(mx)}")
    return ("\n".join(rows) + "\n").encode()


def colours(w: np.ndarray) -> np.ndarray:
    """(M, 3) uint8 colours of manipulability, 0 dark blue to the max yellow
    (a viridis-like ramp, in numpy)."""
    stops = np.array(
        [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], float
    )
    top = float(w.max()) if len(w) else 0.0
    t = w / top if top > 0 else np.zeros_like(w)
    pos = np.clip(t, 0, 1) * (len(stops) - 1)
    i = np.minimum(pos.astype(int), len(stops) - 2)
    f = (pos - i)[:, None]
    return np.rint(stops[i] * (1 - f) + stops[i + 1] * f).astype(np.uint8)


def ply_bytes(table: np.ndarray) -> bytes:
    """An ASCII PLY point cloud: voxel centres coloured by their best manipulability,
    with the count and both manipulabilities as extra properties."""
    rgb = colours(table[:, 5])
    head = [
        "ply",
        "format ascii 1.0",
        "comment robosim workspace: voxel centres (m), coloured by max manipulability",
        f"element vertex {len(table)}",
        "property double x",
        "property double y",
        "property double z",
        "property uchar red",
        "property uchar green",
        "property uchar blue",
        "property int count",
        "property double manipulability_mean",
        "property double manipulability_max",
        "end_header",
    ]
    rows = [
        f"{num(x)} {num(y)} {num(z)} {r} {g} {b} {int(c)} {num(mean)} {num(mx)}"
        for (x, y, z, c, mean, mx), (r, g, b) in zip(table.tolist(), rgb.tolist())
    ]
    return ("\n".join(head + rows) + "\n").encode()


OUTPUT_WRITERS = {".npy": npy_bytes, ".csv": csv_bytes, ".ply": ply_bytes}
