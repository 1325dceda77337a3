"""Typed reads of slot values for the model: each failure becomes one diagnostic
and a default, so one compile reports every bad slot together."""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import Diagnostic, Diagnostics, Note, Pos, error
from ..language.evaluator import EvalFailure, Evaluator, Failed
from ..language.objects import ResolvedObject, SlotDef
from ..language.printer import to_lisp
from ..language.values import NIL, Radians, Value, as_point, is_number
from ..numbers import LENGTH_LIMIT
from ..primitives import Point, Primitive
from ..primitives.mass import MassProperties


class SlotReader:
    """Slots of the objects of one evaluator, read as numbers, points and lists."""

    def __init__(self, ev: Evaluator, diags: Diagnostics) -> None:
        self.ev = ev
        self.diags = diags
        self._reported: set[tuple[str, str, Pos | None]] = set()
        # (density, drawn_ok, ids of primitives) -> (those primitives, kept alive; the body)
        self.weighed: dict[tuple, tuple[Sequence[Primitive], MassProperties]] = {}
        # replay.py: the slots touched by the computation running, the reports made,
        # and the results kept for other objects
        self.touched: list[tuple[str, str]] | None = None
        self.reports = 0
        self.replays: dict[str, list] = {}

    # -- what the program says ------------------------------------------------------

    def has(self, obj: str, slot: str) -> bool:
        if self.touched is not None:
            self.touched.append((obj, slot))
        return self.ev.has(obj, slot)

    def slot_def(self, obj: str, slot: str) -> SlotDef | None:
        if self.touched is not None:
            self.touched.append((obj, slot))
        return self.ev.slot_def(obj, slot)

    def object(self, obj: str) -> ResolvedObject:
        return self.ev.objects[obj]

    def where(self, obj: str) -> Pos:
        """Where the object is defined."""
        return self.ev.objects[obj].definition.pos

    def value_pos(self, obj: str, slot: str) -> Pos:
        """Where a slot's value is written (the object, when it has no such slot)."""
        sd = self.slot_def(obj, slot)
        return sd.value.pos if sd is not None else self.where(obj)

    # -- reporting -----------------------------------------------------------------------

    def report(self, diag: Diagnostic) -> None:
        self.reports += 1
        key = (diag.severity, diag.message, diag.pos)
        if key not in self._reported:
            self._reported.add(key)
            self.diags.add(diag)

    def bad(self, obj: str, slot: str, message: str) -> None:
        """An error at the slot's value, with a note when the object inherits it."""
        sd = self.slot_def(obj, slot)
        notes = []
        if sd is not None and sd.owner != obj:
            notes.append(Note(self.where(obj), f"inherited by '{obj}' from '{sd.owner}'"))
        self.report(error(message, sd.value.pos if sd else None, *notes))

    # -- typed reads ---------------------------------------------------------------------

    def raw(self, obj: str, slot: str) -> Value | None:
        """The evaluated value; None when absent or when it failed (reported)."""
        if self.touched is not None:
            self.touched.append((obj, slot))
        value = self.ev.memo.get((obj, slot))  # read before: most reads are
        if value is not None and not isinstance(value, Failed):
            return value
        ev = self.ev
        if slot not in ev.objects[obj].slots:
            return None
        try:
            return ev.value(obj, slot)
        except EvalFailure as exc:
            self.report(exc.diagnostic)
            return None

    def drawing(self, obj: str, slot: str) -> tuple[Value | None, list[Primitive] | None]:
        """(value, primitives) of a draw-like slot: value None when absent or failed
        (reported); primitives None when the slot draws nothing and holds no drawing."""
        if self.touched is not None:
            self.touched.append((obj, slot))
        if not self.ev.has(obj, slot):
            return None, None
        try:
            return self.ev.value(obj, slot), self.ev.drawing(obj, slot)
        except EvalFailure as exc:
            self.report(exc.diagnostic)
            return None, None

    def number(self, obj: str, slot: str, default: float, limit: float = LENGTH_LIMIT) -> float:
        """A number within ±`limit` (every number robosim places, sizes or turns by)."""
        v = self.raw(obj, slot)
        if v is None or v == NIL:
            return default
        if not is_number(v):
            self.bad(obj, slot, f"'{slot}' of '{obj}' must be a number, got {to_lisp(v)}")
            return default
        if abs(v) > limit:
            self.bad(obj, slot, f"'{slot}' of '{obj}' is {to_lisp(v)}, beyond ±{limit:g}")
            return default
        return v if isinstance(v, Radians) else float(v)  # (rad X) keeps its radians

    def point(self, obj: str, slot: str) -> Point:
        v = self.raw(obj, slot)
        if v is None or v == NIL:
            return (0.0, 0.0, 0.0)
        point = as_point(v)
        if point is None:
            self.bad(obj, slot, f"'{slot}' of '{obj}' must be a point (x y z), got {to_lisp(v)}")
            return (0.0, 0.0, 0.0)
        if any(abs(c) > LENGTH_LIMIT for c in point):
            message = f"'{slot}' of '{obj}' is beyond ±{LENGTH_LIMIT:g} length units"
            self.bad(obj, slot, message)
            return (0.0, 0.0, 0.0)
        return point

    def numbers(
        self, obj: str, slot: str, n: tuple[int, ...], limit: float = LENGTH_LIMIT
    ) -> tuple[float, ...] | None:
        v = self.raw(obj, slot)
        if v is None:
            return None
        if isinstance(v, tuple) and len(v) in n and all(is_number(c) for c in v):
            if any(abs(c) > limit for c in v):
                self.bad(obj, slot, f"'{slot}' of '{obj}' has a number beyond ±{limit:g}")
                return None
            return tuple(c if isinstance(c, Radians) else float(c) for c in v)
        counts = " or ".join(str(k) for k in n)
        self.bad(
            obj, slot, f"'{slot}' of '{obj}' must be a list of {counts} numbers, got {to_lisp(v)}"
        )
        return None
