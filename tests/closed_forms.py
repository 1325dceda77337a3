"""Closed-form mechanisms for the closed-chain tests, written out independently of
robosim: Freudenstein's four-bar, and a four-bar URDF built from its lengths."""

from __future__ import annotations

import math

import numpy as np


def freudenstein(theta: float, a: float, b: float, c: float, d: float) -> tuple[float, float]:
    """The two rocker angles psi (from the ground line, at the rocker's pivot (d, 0))
    of a four-bar with crank a at angle theta about the origin, coupler b, rocker c:
    K1 cos psi - K2 cos theta + K3 = cos(theta - psi), K1 = d/a, K2 = d/c,
    K3 = (a^2 - b^2 + c^2 + d^2) / (2 a c). Raises ValueError where it cannot close."""
    k1, k2, k3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    # (K1 - cos t) cos psi - sin t sin psi = K2 cos t - K3
    p, q, r = k1 - math.cos(theta), -math.sin(theta), k2 * math.cos(theta) - k3
    base, ratio = math.atan2(q, p), r / math.hypot(p, q)
    if abs(ratio) > 1:
        raise ValueError("the four-bar cannot close at this crank angle")
    w = math.acos(ratio)
    return base + w, base - w


def four_bar_points(theta: float, psi: float, a: float, c: float, d: float):
    """Crank end A, coupler end B (= rocker end) in the plane."""
    big_a = np.array([a * math.cos(theta), a * math.sin(theta)])
    big_b = np.array([d + c * math.cos(psi), c * math.sin(psi)])
    return big_a, big_b


def _link(name: str, mass: float, length: float, izz: float) -> str:
    return (
        f'<link name="{name}"><inertial><origin xyz="{length / 2!r} 0 0"/>'
        f'<mass value="{mass!r}"/><inertia ixx="{izz!r}" iyy="{izz!r}" izz="{izz!r}" '
        'ixy="0" ixz="0" iyz="0"/></inertial>'
        f'<visual><origin xyz="{length / 2!r} 0 0"/><geometry><box size="{length!r} 0.01 0.01"/>'
        "</geometry></visual></link>"
    )


def _joint(name: str, parent: str, child: str, xyz: str, yaw: float) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="0 0 {yaw!r}"/><axis xyz="0 0 1"/>'
        '<limit lower="-20" upper="20" effort="100" velocity="10"/></joint>'
    )


def four_bar_urdf(
    a: float,
    b: float,
    c: float,
    d: float,
    masses=(1.0, 1.0, 1.0),
    izz=(0.01, 0.01, 0.01),
    vertical: bool = False,
    drawn_open: float = 0.0,
    driven=("crank_j",),
) -> tuple[str, float, float]:
    """A crank-rocker as a URDF with a robosim closure (the coupler's end meets the
    rocker's), drawn closed at crank angle 0 on the upper branch (the rocker's home
    turned by `drawn_open` rad to draw it open). Returns (URDF, phi0, psi0): the
    coupler's and the rocker's absolute angles at home. `vertical`: the plane is
    world x-z (gravity in the plane: the ground's y axis is world z)."""
    psi0 = freudenstein(0.0, a, b, c, d)[0]
    big_a, big_b = four_bar_points(0.0, psi0, a, c, d)
    phi0 = math.atan2(big_b[1] - big_a[1], big_b[0] - big_a[0])
    base = ""
    root = "ground"
    if vertical:
        base = (
            '<link name="world"/><joint name="world_to_ground" type="fixed"><parent link="world"/>'
            f'<child link="ground"/><origin rpy="{math.pi / 2!r} 0 0"/></joint>'
        )
    marks = "".join(f'<robosim:driven joint="{j}"/>' for j in driven)
    urdf = (
        f'<robot name="four" xmlns:robosim="urn:robosim:urdf:1">{base}'
        f'<link name="{root}"/>'
        + _link("crank", masses[0], a, izz[0])
        + _link("coupler", masses[1], b, izz[1])
        + _link("rocker", masses[2], c, izz[2])
        + _joint("crank_j", "ground", "crank", "0 0 0", 0.0)
        + _joint("coupler_j", "crank", "coupler", f"{a!r} 0 0", phi0)
        + _joint("rocker_j", "ground", "rocker", f"{d!r} 0 0", psi0 + drawn_open)
        + '<robosim:closure name="loop" type="revolute">'
        f'<robosim:parent link="rocker" xyz="{c!r} 0 0"/>'
        f'<robosim:child link="coupler" xyz="{b!r} 0 0"/>'
        '<robosim:axis xyz="0 0 1"/></robosim:closure>'
        f"{marks}</robot>"
    )
    return urdf, phi0, psi0
