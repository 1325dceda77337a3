"""Mass properties of solids: exact formulas, closed triangle meshes, compounds.

Each primitive's inertia is about its own centre of mass in the axes of the
object's frames (D and J differ only by a translation, and every primitive is
axis-aligned in D), so a link's inertia is the parallel-axis sum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MassProperties:
    """A body's mass, centre of mass and inertia about that centre."""

    mass: float
    com: np.ndarray  # (3,)
    inertia: np.ndarray  # (3, 3) about the centre of mass

    def scaled(self, mass: float) -> MassProperties:
        k = mass / self.mass
        return MassProperties(mass, self.com, self.inertia * k)


def solid_properties(
    vertices: np.ndarray, faces: np.ndarray, density: float
) -> MassProperties | None:
    """Mass properties of a closed, outward-facing triangle mesh (divergence theorem:
    a signed tetrahedron from the origin per face)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))  # 6 x signed volume
    volume = det.sum() / 6
    if volume <= 0:
        return None
    s = a + b + c
    centre = (det[:, None] * s).sum(axis=0) / 24 / volume
    # Second moment about the origin, per tetrahedron det/120 (s s^T + a a^T + b b^T + c c^T).
    outer = (
        np.einsum("i,ij,ik->jk", det, s, s)
        + np.einsum("i,ij,ik->jk", det, a, a)
        + np.einsum("i,ij,ik->jk", det, b, b)
        + np.einsum("i,ij,ik->jk", det, c, c)
    ) / 120
    mass = density * volume
    second = density * outer - mass * np.outer(centre, centre)  # about the centre of mass
    inertia = np.trace(second) * np.eye(3) - second
    return MassProperties(mass, centre, inertia)


def combine(parts: list[MassProperties | None]) -> MassProperties | None:
    """The compound body: total mass, common centre, parallel-axis shifted inertia."""
    solid = [p for p in parts if p is not None and p.mass > 0]
    if len(solid) <= 1:
        return solid[0] if solid else None
    mass = sum(p.mass for p in solid)
    com = np.sum([p.mass * p.com for p in solid], axis=0) / mass
    inertia = np.zeros((3, 3))
    for p in solid:
        d = p.com - com
        inertia += p.inertia + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass, com, inertia)


def inertia_problem(inertia: np.ndarray) -> str | None:
    """Why a tensor is not a physical inertia, or None."""
    if not np.allclose(inertia, inertia.T, atol=1e-12):
        return "is not symmetric"
    moments = np.linalg.eigvalsh(inertia)
    if moments.min() <= 0:
        return (
            f"is not positive definite (principal moments {', '.join(f'{m:g}' for m in moments)})"
        )
    a, b, c = sorted(moments)
    if a + b < c * (1 - 1e-9):
        return f"breaks the triangle inequality (principal moments {a:g} + {b:g} < {c:g})"
    return None


def placeholder(mass: float = 1e-3) -> MassProperties:
    """A small valid body for links that have no volume: a 1 cm solid sphere."""
    r = 0.01
    return MassProperties(mass, np.zeros(3), np.eye(3) * 2 / 5 * mass * r * r)
