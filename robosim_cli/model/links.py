"""Links: an object's drawing, colour, inertial and collisions, and the check that
every slot it sees evaluates (so `check` reports errors in any of them)."""

from __future__ import annotations

from collections import Counter
from functools import lru_cache

from ..errors import InputError, Pos, did_you_mean, error, warning
from ..language.commands import rgba_of
from ..language.evaluator import FUNCTION_NAMES
from ..language.objects import STRUCTURAL_SLOTS, ResolvedObject
from ..language.printer import to_lisp
from ..language.reader import Lst, Sym
from ..language.record import FrozenRecord
from ..language.values import NIL
from ..primitives import RGBA, MeshLoader, Point, Primitive
from ..primitives.mass import MassProperties
from .closures import CLOSURE_SLOTS
from .physics import link_collisions, link_inertial
from .slots import SlotReader

MAX_PRIMITIVES = 2_000  # per link: each is meshed, weighed and written

# The slots robosim reads; a close misspelling of one is a warning.
KNOWN_SLOTS = (
    "model_point",
    "local_point",
    "rotatex",
    "rotatey",
    "rotatez",
    "joint",
    "axis",
    "limits",
    "draw",
    "color",
    "velocity",
    "effort",
    "density",
    "mass",
    "inertia",
    "com",
    "collision",
    "mimic",
    "joint_name",
    "robot_name",
    "damping",
    "friction",
    "inertial",
    "home",
    "units_checked",
    *CLOSURE_SLOTS,
    *STRUCTURAL_SLOTS,
)


class LinkSpec(FrozenRecord):
    """One link (a plain class, language/record.py; with a __dict__: model/replay.py's
    `mended` copies one)."""

    FIELDS = ("name", "pos", "local_point", "primitives", "rgba", "inertial", "collisions")

    def __init__(
        self,
        *,
        name: str,
        pos: Pos,
        local_point: Point = (0.0, 0.0, 0.0),
        primitives: tuple[Primitive, ...] = (),
        rgba: RGBA | None = None,
        inertial: MassProperties | None = None,
        collisions: tuple[Primitive, ...] = (),
    ) -> None:
        self.name = name
        self.pos = pos
        self.local_point = local_point  # geometry frame D = J · Trans(-local_point)
        self.primitives = primitives
        self.rgba = rgba
        self.inertial = inertial  # centre of mass in J; None for the world link
        self.collisions = collisions  # in D, like the primitives


def evaluate_all(ro: ResolvedObject, reader: SlotReader) -> None:
    """Evaluate every slot an object sees; warn about misspelt slots robosim reads
    (a misspelt placement slot would otherwise be silently ignored)."""
    for failure in reader.ev.evaluate_every(ro.name):
        reader.report(failure.diagnostic)
    for slot, sd in ro.definition.slots.items():
        if slot not in KNOWN_SLOTS:
            close = misspelling_of(slot)
            if close is not None:
                reader.report(
                    warning(
                        f"slot '{slot}' of '{ro.name}' looks like a misspelling of "
                        f"'{close}', which robosim reads",
                        sd.pos,
                    )
                )


MISSPELT = 0.85  # difflib's ratio to a known slot from which a slot reads as misspelt
_LETTERS: dict[str, Counter[str]] = {}  # each known slot's letters, counted


@lru_cache(maxsize=256)
def misspelling_of(slot: str) -> str | None:
    """The known slot `slot` looks like a misspelling of (difflib.get_close_matches at
    MISSPELT), or None. difflib is imported only when some known slot has letters
    enough in common (difflib's quick_ratio, which bounds its ratio from above, at
    least MISSPELT): the slots a program adds seldom have."""
    if not _LETTERS:
        _LETTERS.update((known, Counter(known)) for known in KNOWN_SLOTS)
    letters = Counter(slot)
    if not any(
        2.0 * (letters & counted).total() / (len(slot) + len(known)) >= MISSPELT
        for known, counted in _LETTERS.items()
    ):
        return None
    import difflib

    close = difflib.get_close_matches(slot, KNOWN_SLOTS, n=1, cutoff=MISSPELT)
    return close[0] if close else None


def link(obj: str, reader: SlotReader, meshes: MeshLoader) -> LinkSpec:
    primitives: tuple[Primitive, ...] = ()
    v, prims = reader.drawing(obj, "draw")
    drawn_ok = v is not None or not reader.has(obj, "draw")
    if v is not None and (v != NIL or prims):
        if prims is None:
            hint = ""
            sd = reader.slot_def(obj, "draw")
            node = sd.value if sd is not None else None
            if isinstance(node, Lst) and node.items and isinstance(node.items[0], Sym):
                head = node.items[0].name
                if head not in FUNCTION_NAMES:
                    hint = did_you_mean(
                        head, ["command", "mesh", "progn", "place", "color", "named"]
                    )
            reader.bad(
                obj,
                "draw",
                f"'draw' of '{obj}' must give (command ...) or (mesh ...) calls, "
                f"got {to_lisp(v)}{hint}",
            )
            drawn_ok = False
        elif len(prims) > MAX_PRIMITIVES:
            reader.bad(
                obj,
                "draw",
                f"'draw' of '{obj}' makes {len(prims):,} primitives; a link draws at most "
                f"{MAX_PRIMITIVES:,} (a mesh file holds many more triangles)",
            )
            drawn_ok = False
        else:
            primitives = tuple(prims)
    rgba = None
    color = reader.numbers(obj, "color", (3, 4))
    if color is not None:
        rgba = _rgba(obj, color, reader)
    local_point = reader.point(obj, "local_point")
    inertial = link_inertial(obj, primitives, local_point, reader, meshes, drawn_ok)
    collisions = link_collisions(obj, primitives, reader)
    _read_mesh_files(primitives + collisions, meshes, reader)
    return LinkSpec(
        name=obj,
        pos=reader.where(obj),
        local_point=local_point,
        primitives=primitives,
        rgba=rgba,
        inertial=inertial,
        collisions=collisions,
    )


def _read_mesh_files(
    primitives: tuple[Primitive, ...], meshes: MeshLoader, reader: SlotReader
) -> None:
    """The mesh files the link's visuals and collisions name, checked as far as can be
    told without parsing them (mesh_files.quick_check; the ones mass is computed from
    were read in full already): a collision mesh no reader loads is an error at its
    (mesh ...) call, not a URDF Pinocchio's geometry loader refuses later."""
    from .mesh_files import quick_check

    for p in primitives:
        for path in p.input_files():
            try:
                quick_check(path)
            except InputError as exc:
                reader.report(error(exc.message, p.pos))


def _rgba(obj: str, c: tuple[float, ...], reader: SlotReader) -> RGBA | None:
    try:
        return rgba_of(c)
    except ValueError as exc:
        shown = " ".join(f"{x:g}" for x in c)
        reader.bad(obj, "color", f"'color' of '{obj}' is ({shown}): {exc}")
        return None
