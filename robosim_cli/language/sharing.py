"""Evaluations shared between objects: an inherited slot's value is the same for every
object that sees the same SlotDefs for all the slots it depends on (evaluator.py keeps
the latest few per SlotDef and reuses them; model/replay.py tells links and joints by
them)."""

from __future__ import annotations

from .objects import SlotDef
from .values import Drawing, Value

# What a slot's value depends on: (slot, SlotDef) of the object evaluated, for every
# slot it read, directly or through the slots it read.
Deps = tuple[tuple[str, SlotDef], ...]
SHARED_PER_SLOT = 4  # evaluations kept for reuse per inherited SlotDef (the latest)


class Shared:
    """One successful evaluation of a SlotDef, for another object that sees the same
    SlotDefs for every slot it depends on (its value is then the same). Told apart by
    identity (model/replay.py); a plain class, made once per slot evaluated afresh."""

    __slots__ = ("deps", "value", "drawn", "reads", "values", "noted")

    def __init__(
        self,
        deps: Deps,
        value: Value,
        drawn: list[Drawing],
        reads: tuple[str, ...],
        values: tuple[Value, ...],
        noted: bool,
    ) -> None:
        self.deps = deps
        self.value = value
        self.drawn = drawn
        self.reads = reads  # the slots it read directly, in order
        self.values = values  # their values
        self.noted = noted  # what it read is noted (a prelude slot's: Evaluator._reads)
