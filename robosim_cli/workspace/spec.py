"""What a chunk task carries: `WorkspaceSpec` (the URDF text, compressed, the
sampled joints and their ranges, the voxel, N and the seed, the dimension and the
flat the frame moves in), and the samples of a chunk.

The work is cut into chunks of CHUNK consecutive sample indices. Chunk c draws
its samples from np.random.default_rng([seed, c]), so they depend on the seed
and c only, never on what runs the chunks. sampling.py builds a spec from the
user's request.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass

import numpy as np

CHUNK = 1 << 18  # samples per task: fixed, so the samples never depend on the engine


@dataclass(frozen=True)
class WorkspaceSpec:
    """Everything a chunk task needs, small and picklable. SI units: radians, metres."""

    urdf_z: bytes  # the URDF text, zlib-compressed
    mimics: tuple[tuple[str, str, float, float], ...]  # (joint, driver, multiplier, offset)
    frame: str
    joints: tuple[str, ...]  # the sampled joints
    lower: tuple[float, ...]  # their sampling ranges, SI
    upper: tuple[float, ...]
    base_q: tuple[float, ...]  # Pinocchio q of the held configuration (-j values)
    voxel: float
    samples: int
    seed: int
    rank: int = 3  # the dimension the frame moves in (see manipulability)
    chunk: int = CHUNK
    # Mimic followers of sampled joints, with limits: (column of the driver, factor,
    # offset, lower, upper), SI; a sample that takes one beyond them is dropped.
    followers: tuple[tuple[int, float, float, float, float], ...] = ()
    # The plane (rank 2) or line (rank 1) a probe of samples lies in: its point
    # nearest the origin, then its axes (measures.fit_flat); () if none.
    flat: tuple[tuple[float, ...], ...] = ()
    flat_tolerance: float = 0.0  # m: samples this close to it lie in it

    @property
    def n_chunks(self) -> int:
        return -(-self.samples // self.chunk)

    def chunk_range(self, c: int) -> tuple[int, int]:
        start = c * self.chunk
        return start, min(self.samples, start + self.chunk)

    @functools.cached_property
    def model_key(self) -> str:
        """What the cached chain depends on (not N, the seed or the voxel)."""
        h = hashlib.sha256(self.urdf_z)
        h.update(repr((self.mimics, self.frame, self.joints, self.base_q)).encode())
        return h.hexdigest()


def sample_values(spec: WorkspaceSpec, c: int) -> np.ndarray:
    """Chunk c's samples: (m, k) joint values, SI, uniform in [lower, upper)."""
    start, stop = spec.chunk_range(c)
    rng = np.random.default_rng([spec.seed, c])
    u = rng.random((stop - start, len(spec.joints)))
    lo, hi = np.asarray(spec.lower), np.asarray(spec.upper)
    return lo + u * (hi - lo)
