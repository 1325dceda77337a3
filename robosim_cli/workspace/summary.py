"""The figures of a workspace run, JSON-ready: the measure of the set the frame
moves in (volume, area or length, with its bounds: measures.py), its
convergence over the first samples, the bounding box and reach, the
manipulability and the dexterous volume. The table and the files written from
them are cli/workspace_report.py's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..kinematics.layer import Kinematics
from . import measures as wm
from .spec import WorkspaceSpec
from .voxels import NO_SECOND, VoxelMap


def volumes_at(vmap: VoxelMap, voxel: float, n: int) -> float:
    """The reachable volume the first n samples give."""
    return float(np.count_nonzero(vmap.first < n)) * voxel**3


def interior_count(vmap: VoxelMap) -> int:
    """The occupied voxels whose neighbours (faces, edges and corners) are all
    occupied, along every axis the map spans (a planar map in z = 0: the eight in
    its plane): a lower estimate of the volume of the sampled set, as the
    occupied voxels are an upper one."""
    return wm.cell_measure(vmap.keys, vmap.count, vmap.cells.lo, vmap.cells.hi, 3)[1]


def kind_of(spec: WorkspaceSpec, vmap: VoxelMap) -> str:
    """volume, plane, surface, line or curve: the shape of the set the frame moves in."""
    if spec.rank >= 3:
        return "volume"
    flat = bool(spec.flat) and vmap.flat is not None and vmap.off_flat <= spec.flat_tolerance
    if spec.rank == 2:
        return "plane" if flat else "surface"
    return "line" if flat else "curve"


MEASURE_UNITS = {"volume": "m^3", "plane": "m^2", "surface": "m^2", "line": "m", "curve": "m"}


def measure_of(spec: WorkspaceSpec, vmap: VoxelMap, n: int | None = None) -> dict:
    """The set's measure in the dimension the frame moves in, from the first n
    samples (all by default): the estimate, and the occupied and interior cells'
    measures beside it (measures.py explains each)."""
    kind = kind_of(spec, vmap)
    h = spec.voxel
    size = h ** min(3, spec.rank)
    out: dict[str, Any] = {"kind": kind, "unit": MEASURE_UNITS[kind]}
    grid = vmap.cells if kind in ("volume", "surface", "curve") else vmap.flat
    assert grid is not None
    keep = grid.first < (n if n is not None else vmap.samples + 1)
    cells = grid.before(n) if n is not None else grid
    if kind in ("surface", "curve"):
        if kind == "surface":
            w = vmap.wn[keep] / vmap.count[keep]
            if vmap.edge is not None:
                w = np.where(vmap.edge[keep] > 0, w / 2, w)
            once = vmap.second[keep] >= (n if n is not None else NO_SECOND)
            est = float(w.sum() + 2 * w[once].sum())
        else:
            est = wm.chord_sum(cells.count, cells.lo, cells.hi)
        interior: float | None = None
    else:
        dims = {"volume": 3, "plane": 2, "line": 1}[kind]
        est, inner = wm.cell_measure(cells.keys, cells.count, cells.lo, cells.hi, dims)
        interior = sig(inner * size)
    out.update(estimate=sig(est * size), occupied=sig(len(cells) * size), interior=interior)
    out["cells"] = len(cells)
    if kind == "plane":
        out["normal"] = np.cross(spec.flat[1], spec.flat[2]).tolist()
    elif kind == "line":
        out["direction"] = list(spec.flat[1])
    return out


def report(
    spec: WorkspaceSpec,
    vmap: VoxelMap,
    kin: Kinematics,
    source: str,
    dexterous: tuple[float, bool] = (0.5, True),
    degrees: bool = True,
    held: Mapping[str, float] | None = None,
) -> dict:
    """The figures of a run, JSON-ready (SI lengths; joint ranges in user units)."""
    v3 = spec.voxel**3
    n = spec.samples
    interior = interior_count(vmap)
    measure = measure_of(spec, vmap)
    marks = sorted({max(1, n // 4), max(1, n // 2), n})
    convergence = [
        {
            "samples": k,
            "volume": sig(volumes_at(vmap, spec.voxel, k)),
            "estimate": measure["estimate"] if k == n else measure_of(spec, vmap, k)["estimate"],
        }
        for k in marks
    ]
    wmax = float(vmap.wmax.max()) if len(vmap) else 0.0
    value, relative = dexterous
    threshold = value * wmax if relative else value
    dexterous_voxels = vmap.wmax >= threshold
    dex = int(np.count_nonzero(dexterous_voxels))
    dex_estimate = None
    if measure["kind"] == "volume":
        fill, _ = wm.cell_fill(vmap.keys, vmap.count, vmap.cells.lo, vmap.cells.hi, 3)
        dex_estimate = sig(float(fill[dexterous_voxels].sum()) * v3)
    ranges = {}
    for name, lo, hi in zip(spec.joints, spec.lower, spec.upper):
        info = kin.joint(name)
        ranges[name] = [info.user_value(lo, degrees), info.user_value(hi, degrees)]
    units = {n: kin.joint(n).unit(degrees) for n in [*spec.joints, *(held or {})]}
    return {
        "units": {
            "lengths": "m",
            "volume": "m^3",
            "joints": units,
            "manipulability": manipulability_unit(kin, spec),
        },
        "source": source,
        "frame": spec.frame,
        "samples": n,
        "seed": spec.seed,
        "voxel": spec.voxel,
        "joints": ranges,
        "held": dict(held or {}),
        "rejected": vmap.rejected,
        "loops": kin.loops is not None,
        "voxels": len(vmap),
        "volume_estimate": measure["estimate"] if measure["kind"] == "volume" else 0.0,
        "volume": sig(len(vmap) * v3),
        "interior_voxels": interior,
        "interior_volume": sig(interior * v3),
        "measure": measure,
        "volume_note": VOLUME_NOTE,
        "convergence": convergence,
        "bbox": {"min": vmap.lo.tolist(), "max": vmap.hi.tolist()},
        "max_reach": vmap.reach,
        "manipulability": {
            "rank": spec.rank,
            "max": wmax,
            "mean": float(vmap.wsum.sum() / max(1, vmap.samples)),
        },
        "dexterous": {
            "threshold": threshold,
            "of_max": value if relative else None,
            "voxels": dex,
            "volume": sig(dex * v3),
            "estimate": dex_estimate,
        },
    }


VOLUME_NOTE = (
    "volume_estimate counts interior voxels (all 26 neighbours occupied) as full and "
    "boundary voxels by the fraction of them the set fills (the extent of their samples "
    "across a face, else one half); volume (every occupied voxel counted full) is an "
    "upper bound, interior_volume a lower one; all three converge to the set's volume "
    "as the voxel shrinks and the samples grow; a frame that moves on a surface or a "
    "curve has no volume (0): see measure"
)


def sig(x: float) -> float:
    """`x` to 12 significant digits: a count times voxel^3 without float noise
    (0.131513, not 0.13151300000000002)."""
    return float(f"{x:.12g}")


def manipulability_unit(kin: Kinematics, spec: WorkspaceSpec) -> str:
    """What the manipulability is and its unit: a product of r singular values, each
    m/rad for revolute columns and m/m (no unit) for prismatic ones."""
    kinds = {kin.joint(n).kind == "prismatic" for n in spec.joints}
    r = spec.rank
    if kinds == {False}:
        unit = "m/rad" if r == 1 else f"m^{r}/rad^{r}"
    elif kinds == {True}:
        unit = "none (m/m)"
    else:
        unit = f"between none and m^{r}/rad^{r} (m/rad per revolute column, m/m per prismatic)"
    return f"product of the {r} singular values of the position Jacobian; unit {unit}"
