"""`robosim show`: the paper's "retrieve the value of a slot of an object"."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import CompileError, Diagnostic, Pos, did_you_mean, error
from .evaluator import EvalFailure
from .objects import STRUCTURAL_SLOTS
from .printer import to_json, to_lisp
from .program import LoadedProgram
from .reader import to_text
from .values import Symbol, Value


@dataclass
class SlotReport:
    name: str
    value: Value | None  # None when it failed to evaluate
    source: str  # the expression as written
    owner: str  # the object that defines it
    pos: Pos
    needs: str | None = None  # a slot the object lacks, for a template's expression


@dataclass
class ObjectReport:
    name: str
    pos: Pos
    lineage: list[str]
    slots: list[SlotReport]
    failures: list[Diagnostic] = field(default_factory=list)

    def to_json(self) -> dict:
        return {
            "object": self.name,
            "file": self.pos.file,
            "line": self.pos.line,
            "lineage": self.lineage,
            "slots": {
                s.name: {
                    "value": None if s.value is None else to_json(s.value),
                    "needs": s.needs,
                    "text": None if s.value is None else to_lisp(s.value, None),
                    "expression": s.source,
                    "from": s.owner,
                    "own": s.owner == self.name,
                    "file": s.pos.file,
                    "line": s.pos.line,
                }
                for s in self.slots
            },
        }


def lineage(loaded: LoadedProgram, name: str) -> list[str]:
    """The objects searched for a slot of `name`, in lookup order (depth first)."""
    out: list[str] = []
    stack = [name]
    while stack:
        n = stack.pop()
        if n in out:
            continue
        out.append(n)
        stack.extend(reversed(loaded.objects[n].kinds))
    return out


def describe_object(loaded: LoadedProgram, name: str, wanted: tuple[str, ...]) -> ObjectReport:
    objects = loaded.objects
    if name not in objects:
        program = Pos.of_file(str(loaded.program.files[0])) if loaded.program.files else None
        hint = did_you_mean(name, objects)
        raise CompileError([error(f"no object named '{name}'{hint}", program)])
    ro = objects[name]
    od = ro.definition
    absent = [s for s in wanted if s not in ro.slots]
    if absent:
        raise CompileError(
            [
                error(f"'{name}' has no slot '{s}'{did_you_mean(s, ro.slots)}", od.pos)
                for s in absent
            ]
        )
    report = ObjectReport(name, od.pos, lineage(loaded, name)[1:], [])
    in_tree = "children" in od.slots or "parents" in od.slots
    for slot in wanted or tuple(ro.slots):
        sd = ro.slots[slot]
        value: Value | None
        if slot in STRUCTURAL_SLOTS:
            value = tuple(Symbol(s.name) for s in od.names(slot))
        else:
            try:
                value = loaded.evaluator.value(name, slot)
            except EvalFailure as exc:
                value = None
                if exc.missing is not None and exc.missing[0] == name and not in_tree:
                    # A template's expression reads slots only its kinds define
                    # (box0's draw needs a width): show the expression, not an error.
                    needs = exc.missing[1]
                    report.slots.append(
                        SlotReport(slot, None, to_text(sd.value, None), sd.owner, sd.pos, needs)
                    )
                    continue
                report.failures.append(exc.diagnostic)
        report.slots.append(SlotReport(slot, value, to_text(sd.value, None), sd.owner, sd.pos))
    return report


def render_table(report: ObjectReport) -> str:
    kinds = " -> ".join(report.lineage) if report.lineage else "(no a-kind-of)"
    lines = [f"{report.name}  ({report.pos})  inherits: {kinds}"]
    rows = []
    for s in report.slots:
        if s.needs is not None:
            value = f"{s.source}   ; needs '{s.needs}'"
        else:
            value = "<error>" if s.value is None else to_lisp(s.value, None)
        origin = "own" if s.owner == report.name else f"from {s.owner}"
        rows.append((s.name, value, f"{origin}  {s.pos.file}:{s.pos.line}"))
    w0 = max((len(r[0]) for r in rows), default=4)
    w1 = min(max((len(r[1]) for r in rows), default=5), 60)
    for name, value, origin in rows:
        lines.append(f"  {name:<{w0}}  {value:<{w1}}  {origin}")
    return "\n".join(lines)
