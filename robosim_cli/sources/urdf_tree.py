"""Facts of a URDF's tree read from its XML: joint edges, mimics, leaves, subtrees."""

from __future__ import annotations

from .urdf_xml import urdf_root

Mimic = tuple[str, float, float]  # (driving joint, multiplier, offset in SI units)


def joint_edges(urdf_text: str) -> list[tuple[str, str]]:
    """(parent link, child link) of every URDF joint, in file order."""
    edges = []
    for j in urdf_root(urdf_text).iter("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None:
            edges.append((p.get("link", ""), c.get("link", "")))
    return edges


def urdf_mimics(urdf_text: str) -> dict[str, Mimic]:
    """The URDF's <mimic> joints: name -> (driving joint, multiplier, offset)."""
    if "<mimic" not in urdf_text:
        return {}
    out = {}
    for joint in urdf_root(urdf_text).iter("joint"):
        m = joint.find("mimic")
        if m is not None and m.get("joint"):
            out[joint.get("name", "")] = (
                m.get("joint", ""),
                float(m.get("multiplier", 1.0)),
                float(m.get("offset", 0.0)),
            )
    return out


def leaf_links(urdf_text: str) -> list[str]:
    """Links that are no joint's parent, in file order."""
    parents = {p for p, _ in joint_edges(urdf_text)}
    links = urdf_root(urdf_text).iter("link")
    return [name for link in links if (name := link.get("name", "")) not in parents]


def subtree(urdf_text: str, link: str) -> list[str]:
    """`link` and every link below it, depth first in file order."""
    children: dict[str, list[str]] = {}
    for p, c in joint_edges(urdf_text):
        children.setdefault(p, []).append(c)
    out, stack = [], [link]
    while stack:
        n = stack.pop()
        out.append(n)
        stack.extend(reversed(children.get(n, [])))
    return out
