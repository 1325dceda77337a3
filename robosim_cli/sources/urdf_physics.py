"""A URDF's physical sense, each finding at its element: what urdfdom and
Pinocchio load without a word, and `robosim check` reports.

- Inertia tensors: a negative principal moment, or moments that break the
  triangle inequality (ixx + iyy >= izz and the other two, within REL_TOL of
  the trace: no body has one moment larger than the sum of the other two),
  are errors; a zero principal moment (a point or a rod) is a warning.
- Masses: a negative mass is an error on any link; a mass of 0 on a link that
  moves (the child of a joint that is not fixed) is a warning.
- A centre of mass farther outside the link's geometry than the geometry's
  own size (its bounding box's diagonal) is a warning; only for links drawn
  with boxes, cylinders and spheres (meshes are not read).
- Joints: velocity or effort 0 in a revolute, continuous or prismatic joint's
  <limit> is a warning, and so are position limits (lower, upper) on a
  continuous joint, which turns without them (Pinocchio ignores them).

Not here, because urdfdom or `urdf_diagnostics` already says it: a revolute or
prismatic joint without <limit>, or with no velocity or effort attribute
(urdfdom refuses them), mimics (`mimic_diagnostics`), axes and reversed limits.
Numbers that do not read as numbers are urdfdom's to report, and skipped here.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence

from ..errors import Diagnostic, Pos
from .urdf_diagnostics import UrdfText
from .urdf_xml import element_positions

REL_TOL = 1e-4  # of the trace: URDFs print inertias rounded (a thin plate is on the edge)
ABS_TOL = 1e-12  # kg m^2: below it a moment is rounding noise (icub's 1e-20), taken as 0
NOT_MOVING = ("fixed",)  # a link moves when the joint to it is any other type
MOVING = ("revolute", "continuous", "prismatic")  # the joints a mimic can follow
NO_MESH = ("box", "cylinder", "sphere")  # geometry bounded without reading a file
INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


class _At:
    """Diagnostics at elements of the URDF: FILE:LINE:COL when it is a file."""

    def __init__(self, source: UrdfText, positions: dict[ET.Element, tuple[int, int]]) -> None:
        self.source, self.positions = source, positions

    def __call__(self, severity: str, message: str, element: ET.Element) -> Diagnostic:
        file = self.source.file
        if file is None or element not in self.positions:
            return Diagnostic(severity, f"{self.source.label}: {message}")
        line, col = self.positions[element]
        return Diagnostic(severity, message, Pos(str(file), line, col))


def located_tree(source: UrdfText) -> tuple[ET.Element, _At] | None:
    """The URDF's tree and what locates its elements; None for a text that is not XML
    (the reading of the file said why)."""
    try:
        root, positions = element_positions(source.text)
    except ET.ParseError:
        return None
    return root, _At(source, positions)


def physics_diagnostics(source: UrdfText) -> list[Diagnostic]:
    """Every finding of the module's checks, links first, then joints, in file order."""
    tree = located_tree(source)
    if tree is None:
        return []
    root, at = tree
    moving = {}
    for joint in root.findall("joint"):
        child = joint.find("child")
        if child is not None and joint.get("type") not in NOT_MOVING:
            moving[child.get("link", "")] = joint
    out: list[Diagnostic] = []
    massless = _massless_subtrees(root)
    for link in root.findall("link"):
        name = link.get("name", "")
        inertial = link.find("inertial")
        if inertial is not None:
            out += _inertial_findings(link, inertial, name in moving, at)
        elif name in moving and name in massless:
            message = (
                f"link '{name}' moves (joint '{moving[name].get('name', '')}') but has no "
                "<inertial>, and no link below it has mass: Pinocchio takes it as 0 kg, "
                "so its joint drives nothing, and dynamics (dyn, path's torques) need a "
                "mass; give it an <inertial> with its mass in kg"
            )
            out.append(at("warning", message, link))
    for joint in root.findall("joint"):
        limit = joint.find("limit")
        if limit is not None:
            out += _limit_findings(joint, limit, at)
    return out + mimic_chain_warnings(root, at)


def _massless_subtrees(root: ET.Element) -> set[str]:
    """The links whose own mass and every descendant's is 0 (or not given)."""
    children: dict[str, list[str]] = {}
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            children.setdefault(parent.get("link", ""), []).append(child.get("link", ""))
    own = {}
    for link in root.findall("link"):
        mass = _numbers(link.find("inertial/mass"), ("value",))
        own[link.get("name", "")] = mass is not None and mass[0] > 0
    heavy: dict[str, bool] = {}

    def has_mass(name: str, seen: frozenset[str]) -> bool:
        if name not in heavy:
            below = [c for c in children.get(name, []) if c not in seen]
            heavy[name] = own.get(name, False) or any(has_mass(c, seen | {name}) for c in below)
        return heavy[name]

    return {name for name in own if not has_mass(name, frozenset())}


def mimic_chain_warnings(root: ET.Element, at: _At) -> list[Diagnostic]:
    """A warning at the <mimic> of each joint that mimics a mimic (j3 mimics j2,
    itself a mimic of j1). robosim's commands follow the chain, and import writes
    it as a mimic of the driver, composed; Pinocchio's own mimic reading
    (buildModelFromUrdf(..., mimic=True)) refuses the file (a mimicked joint must
    have a configuration). Chains that end in a cycle are `mimic_diagnostics`'
    error, and mimics it ignores (of no moving joint) end a chain."""
    joints = root.findall("joint")
    kinds = {j.get("name", ""): j.get("type", "") for j in joints}
    follows: dict[str, tuple[str, float, float, ET.Element]] = {}
    for joint in joints:
        mimic, name = joint.find("mimic"), joint.get("name", "")
        other = mimic.get("joint", "") if mimic is not None else ""
        if mimic is None or other == name or kinds.get(other) not in MOVING:
            continue
        m, c = (_numbers(mimic, (a,), d) for a, d in (("multiplier", 1), ("offset", 0)))
        if kinds.get(name) in MOVING and m is not None and c is not None:
            follows[name] = (other, m[0], c[0], mimic)
    out = []
    for name, (other, _, _, mimic) in follows.items():
        if other not in follows:
            continue
        driver, factor, offset, seen = name, 1.0, 0.0, {name}
        while driver in follows:
            up, f, o, _ = follows[driver]
            driver, factor, offset = up, factor * f, factor * o + offset
            if driver in seen:
                break
            seen.add(driver)
        if driver in follows:
            continue  # a cycle: an error already
        unit = "m" if kinds[name] == "prismatic" else "rad"
        message = (
            f"joint '{name}' mimics '{other}', itself a mimic of '{follows[other][0]}': "
            f"robosim's commands follow the chain ({name} = {factor:.6g} * {driver} "
            f"{'-' if offset < 0 else '+'} {abs(offset):.6g} {unit}) and import writes it "
            f"as a mimic of '{driver}', but "
            "Pinocchio's own mimic reading (buildModelFromUrdf(..., mimic=True)) refuses "
            f"the file; mimic '{driver}' directly: <mimic joint=\"{driver}\" "
            f'multiplier="{factor!r}" offset="{offset!r}"/>'
        )
        out.append(at("warning", message, mimic))
    return out


def _numbers(
    element: ET.Element | None, attrs: Sequence[str], default: float | None = None
) -> list[float] | None:
    """The attributes as finite numbers (`default` for one left out); None when one
    is missing (without a default) or not a number."""
    if element is None:
        return None
    try:
        values = [float(element.get(a, "" if default is None else str(default))) for a in attrs]
    except ValueError:
        return None
    return values if all(math.isfinite(v) for v in values) else None


def _vector(element: ET.Element | None, attr: str) -> list[float] | None:
    """A three-number attribute (xyz, rpy, size), 0 0 0 when left out."""
    if element is None:
        return [0.0, 0.0, 0.0]
    try:
        values = [float(v) for v in element.get(attr, "0 0 0").split()]
    except ValueError:
        return None
    return values if len(values) == 3 and all(math.isfinite(v) for v in values) else None


def _g(values: Sequence[float]) -> str:
    return ", ".join(f"{v:.6g}" for v in values)


def _inertial_findings(link: ET.Element, inertial: ET.Element, moves: bool, at: _At):
    name = link.get("name", "")
    out = []
    mass_el = inertial.find("mass")
    mass = _numbers(mass_el, ("value",))
    if mass is not None and mass_el is not None:
        if mass[0] < 0:
            message = f"link '{name}' has a negative mass, {mass[0]:g} kg: no body has one"
            out.append(at("error", message, mass_el))
        elif mass[0] == 0 and moves:
            message = (
                f"link '{name}' moves but has mass 0 kg: its joint drives nothing, and "
                "dynamics (dyn, path's torques) need a mass; give its mass in kg"
            )
            out.append(at("warning", message, mass_el))
    inertia_el = inertial.find("inertia")
    values = _numbers(inertia_el, INERTIA)
    if values is not None and inertia_el is not None and not (mass == [0.0] and not any(values)):
        finding = inertia_problem(values)
        if finding is not None:
            out.append(at(finding[0], f"link '{name}': {finding[1]}", inertia_el))
    if mass is not None and mass[0] > 0:
        far = _far_centre(link, inertial)
        if far is not None:
            origin = inertial.find("origin")
            where = origin if origin is not None else inertial
            out.append(at("warning", f"link '{name}': {far}", where))
    return out


def inertia_problem(values: Sequence[float]) -> tuple[str, str] | None:
    """(severity, message) of what is wrong with an inertia tensor given as URDF's
    ixx, ixy, ixz, iyy, iyz, izz, or None when it is a body's."""
    import numpy as np

    peak = max(abs(v) for v in values) or 1.0  # compared scaled to 1: 1e308 overflows nothing
    ixx, ixy, ixz, iyy, iyz, izz = (v / peak for v in values)
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    scaled = [float(v) for v in np.linalg.eigvalsh(tensor)]  # ascending
    tol = max(REL_TOL * sum(abs(v) for v in scaled), ABS_TOL / peak)
    shown = [v * peak if abs(v * peak) >= ABS_TOL else 0.0 for v in scaled]  # noise as 0
    listed = f"principal moments {_g(shown)} kg m^2"
    if scaled[0] < -tol:
        return "error", (
            f"its inertia is not positive definite: {listed}, one negative; no body has a "
            "negative moment of inertia"
        )
    diagonal = {"ixx": ixx, "iyy": iyy, "izz": izz}
    for big, (a, b) in (("izz", ("ixx", "iyy")), ("iyy", ("ixx", "izz")), ("ixx", ("iyy", "izz"))):
        if diagonal[a] + diagonal[b] < diagonal[big] - tol:
            total = values[INERTIA.index(a)] + values[INERTIA.index(b)]
            return "error", (
                f"its inertia breaks the triangle inequality: {a} + {b} = {total:.6g} < "
                f"{big} = {values[INERTIA.index(big)]:.6g} kg m^2; no body has one moment "
                "larger than the sum of the other two"
            )
    if scaled[0] + scaled[1] < scaled[2] - tol:
        return "error", (
            f"its inertia breaks the triangle inequality: {listed}, the largest more than "
            "the sum of the other two; no body has such moments"
        )
    if scaled[0] <= tol:
        return "warning", (
            f"its inertia is not positive definite: {listed}, the smallest 0 to rounding (a point "
            "or a rod, with no extent about an axis); some simulators refuse it"
        )
    return None


def _far_centre(link: ET.Element, inertial: ET.Element) -> str | None:
    """Why the centre of mass is far outside the link's geometry, or None (inside,
    near, or a geometry that cannot be bounded without a file)."""
    import numpy as np

    bounds = _geometry_bounds(link)
    centre = _vector(inertial.find("origin"), "xyz")
    if bounds is None or centre is None:
        return None
    lo, hi = bounds
    c = np.asarray(centre)
    size = math.hypot(*(float(v) for v in hi - lo))
    outside = math.hypot(*(float(v) for v in np.maximum(np.maximum(lo - c, c - hi), 0.0)))
    if size <= 0 or outside <= size:  # a geometry of no size (a box 0 0 0) bounds nothing
        return None
    box = ", ".join(f"{axis} {a:.6g} .. {b:.6g}" for axis, a, b in zip("xyz", lo, hi))
    return (
        f"its centre of mass ({_g(centre)} m) is {outside:.3g} m outside its geometry "
        f"({box} m), farther than the geometry's size ({size:.3g} m); is the <inertial>'s "
        "<origin> in the link's frame and in metres?"
    )


def _geometry_bounds(link: ET.Element):
    """(lo, hi) of the link's visuals and collisions in its frame, or None when it
    has none, or one that is a mesh or does not read."""
    import numpy as np

    from ..primitives.rotation import rotation_matrix

    los, his = [], []
    for shape in [*link.findall("visual"), *link.findall("collision")]:
        geometry = shape.find("geometry")
        kinds = list(geometry) if geometry is not None else []
        if len(kinds) != 1 or kinds[0].tag not in NO_MESH:
            return None
        half = _half_extents(kinds[0])
        origin = shape.find("origin")
        xyz, rpy = _vector(origin, "xyz"), _vector(origin, "rpy")
        if half is None or xyz is None or rpy is None:
            return None
        reach = np.abs(rotation_matrix((rpy[0], rpy[1], rpy[2]))) @ np.asarray(half)
        los.append(np.asarray(xyz) - reach)
        his.append(np.asarray(xyz) + reach)
    if not los:
        return None
    return np.min(los, axis=0), np.max(his, axis=0)


def _half_extents(geometry: ET.Element) -> list[float] | None:
    if geometry.tag == "box":
        size = _vector(geometry, "size")
        return [abs(v) / 2 for v in size] if size is not None else None
    if geometry.tag == "sphere":
        radius = _numbers(geometry, ("radius",))
        return [abs(radius[0])] * 3 if radius is not None else None
    dims = _numbers(geometry, ("radius", "length"))  # a cylinder, about z
    return [abs(dims[0]), abs(dims[0]), abs(dims[1]) / 2] if dims is not None else None


UNITS = {"prismatic": ("m/s", "force", "N")}
ROTARY = ("rad/s", "torque", "N m")


def _limit_findings(joint: ET.Element, limit: ET.Element, at: _At) -> list[Diagnostic]:
    kind, name = joint.get("type"), joint.get("name", "")
    if kind not in ("revolute", "continuous", "prismatic"):
        return []
    out = []
    speed, force, force_unit = UNITS.get(kind, ROTARY)
    zero = []
    for attr, unit in (("velocity", speed), ("effort", force_unit)):
        value = _numbers(limit, (attr,))
        if value == [0.0]:
            zero.append(f"{attr} 0 {unit}")
    if zero:
        cannot = {"velocity": "move", "effort": f"exert a {force}"}
        said = [cannot[z.split()[0]] for z in zero]
        message = (
            f"joint '{name}' has a <limit> of {' and '.join(zero)}: it can neither "
            f"{' nor '.join(said)}; give its maximum (URDF has no 'unlimited')"
            if len(zero) == 2
            else f"joint '{name}' has a <limit> of {zero[0]}: it cannot {said[0]}; give its "
            "maximum (URDF has no 'unlimited')"
        )
        out.append(at("warning", message, limit))
    given = [a for a in ("lower", "upper") if limit.get(a) is not None]
    if kind == "continuous" and given:
        shown = " ".join(f'{a}="{limit.get(a)}"' for a in given)
        message = (
            f"continuous joint '{name}' has position limits ({shown}): a continuous joint "
            "turns without limits, and Pinocchio (and so robosim) ignores them; make it "
            "revolute to keep them, or remove them"
        )
        out.append(at("warning", message, limit))
    return out
