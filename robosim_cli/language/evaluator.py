"""Stage 3: slot values, evaluated lazily and late-bound, in a closed sandbox.

`(the 'slot)` reads a slot of the object being compiled even when the
expression was inherited from an ancestor (the paper's Table 1: rect's
low_corner from the center, width and height of whoever is a kind of rect).
Nothing here touches Python's eval, files (except `mesh`'s existence check),
the network or the environment.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import Diagnostic, Note, Pos, did_you_mean, error
from . import functions as F
from .commands import make_command, make_mesh
from .objects import ResolvedObject, SlotDef
from .reader import Lst, Node, Num, Str, Sym
from .values import NIL, Drawing, LispError, Symbol, T, Value

MAX_DEPTH = 150  # nested evaluations; beyond it a located error, never RecursionError

SPECIAL_FORMS = frozenset({"quote", "if", "cond", "and", "or", "progn", "the", "command", "mesh"})
FUNCTION_NAMES = frozenset(F.FUNCTIONS) | SPECIAL_FORMS


class EvalFailure(Exception):
    """A slot could not be evaluated; `diagnostic` says where and why.

    `missing` is (object, slot) when the cause is a slot the object does not
    have (a template's expression read by an object that is not its kind)."""

    def __init__(self, diagnostic: Diagnostic, missing: tuple[str, str] | None = None) -> None:
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic
        self.missing = missing


class _Failed:
    """A memoised failure: the same failure is raised again for the same slot."""

    __slots__ = ("diagnostic", "missing")

    def __init__(self, failure: EvalFailure) -> None:
        self.diagnostic = failure.diagnostic
        self.missing = failure.missing

    def again(self) -> EvalFailure:
        return EvalFailure(self.diagnostic, self.missing)


def quote_value(node: Node) -> Value:
    """A datum as data, unevaluated: names stay names."""
    if isinstance(node, (Num, Str)):
        return node.value
    if isinstance(node, Sym):
        return NIL if node.name == "nil" else Symbol(node.name)
    return tuple(quote_value(i) for i in node.items)


class Evaluator:
    def __init__(self, objects: dict[str, ResolvedObject]) -> None:
        self.objects = objects
        self._memo: dict[tuple[str, str], Value | _Failed] = {}
        self._active: dict[tuple[str, str], Pos | None] = {}  # insertion-ordered chain
        self._shared: dict[int, Value] = {}  # id(SlotDef) -> value, for slot-free values
        self._depth = 0

    # -- public -----------------------------------------------------------------

    def slot_def(self, obj: str, slot: str) -> SlotDef | None:
        return self.objects[obj].slots.get(slot)

    def has(self, obj: str, slot: str) -> bool:
        return slot in self.objects[obj].slots

    def value(self, obj: str, slot: str, default: Value | None = None) -> Value:
        """The evaluated slot; `default` when absent (or an error when no default)."""
        if default is not None and slot not in self.objects[obj].slots:
            return default
        return self._slot(obj, slot, None)

    # -- slots --------------------------------------------------------------------

    def _slot(self, obj: str, slot: str, at: Pos | None) -> Value:
        key = (obj, slot)
        memo = self._memo.get(key)
        if memo is not None:
            if isinstance(memo, _Failed):
                raise memo.again()
            return memo
        if key in self._active:
            raise EvalFailure(self._cycle_error(key, at))
        sd = self.objects[obj].slots.get(slot)
        if sd is None:
            raise EvalFailure(self._missing_slot(obj, slot, at), missing=(obj, slot))
        # A value that reads no slot is the same for every object that inherits it:
        # evaluate it once (a 10,000-object chain shares its template's constants).
        shared = self._shared.get(id(sd)) if sd.owner != obj else None
        if shared is not None:
            self._memo[key] = shared
            return shared
        self._active[key] = at
        try:
            v = self._eval(sd.value, obj)
        except LispError as exc:
            # Raised by a helper that had no node at hand: place it at the value.
            failure = EvalFailure(self._in_context(error(str(exc), sd.value.pos), obj, sd))
            self._memo[key] = _Failed(failure)
            raise failure from exc
        except EvalFailure as exc:
            self._memo[key] = _Failed(exc)
            raise
        finally:
            del self._active[key]
        self._memo[key] = v
        if not reads_slots(sd.value):
            self._shared[id(sd)] = v
        return v

    def _in_context(self, diag: Diagnostic, obj: str, sd: SlotDef) -> Diagnostic:
        if sd.owner == obj:
            return diag
        od = self.objects[obj].definition
        note = Note(od.pos, f"while evaluating '{sd.name}' of '{obj}', inherited from '{sd.owner}'")
        return Diagnostic(diag.severity, diag.message, diag.pos, diag.notes + (note,))

    def _cycle_error(self, key: tuple[str, str], at: Pos | None) -> Diagnostic:
        chain = list(self._active)
        chain = chain[chain.index(key) :] + [key]
        text = " -> ".join(f"{o}.{s}" for o, s in chain)
        notes = tuple(
            Note(self.objects[o].slots[s].pos, f"'{s}' of '{o}' is defined here")
            for o, s in chain[:-1]
        )
        return error(f"slot depends on itself: {text}", at, *notes)

    def _missing_slot(self, obj: str, slot: str, at: Pos | None) -> Diagnostic:
        hint = did_you_mean(slot, self.objects[obj].slots)
        od = self.objects[obj].definition
        return error(
            f"'{obj}' has no slot '{slot}'{hint}", at, Note(od.pos, f"'{obj}' is defined here")
        )

    # -- expressions ----------------------------------------------------------------

    def _eval(self, node: Node, obj: str) -> Value:
        if isinstance(node, (Num, Str)):
            return node.value
        if isinstance(node, Sym):
            const = F.CONSTANTS.get(node.name)
            return const if const is not None else Symbol(node.name)
        items = node.items
        if not items:
            return NIL
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                message = (
                    f"evaluation goes more than {MAX_DEPTH} levels deep (nested expressions, "
                    "or a chain of (the ...) references from object to object)"
                )
                raise EvalFailure(error(message, node.pos))
            head = items[0]
            if isinstance(head, Sym):
                name = head.name
                if name in SPECIAL_FORMS:
                    return self._special(name, node, obj)
                fn = F.FUNCTIONS.get(name)
                if fn is not None:
                    args = [self._eval(a, obj) for a in items[1:]]
                    return self._call(name, fn, args, node)
            # A literal list: its elements are evaluated, names stay names.
            return tuple(self._eval(i, obj) for i in items)
        finally:
            self._depth -= 1

    def _call(self, name: str, fn, args: list[Value], node: Lst) -> Value:
        func, lo, hi = fn
        if len(args) < lo or (hi is not None and len(args) > hi):
            want = f"{lo}" if lo == hi else (f"at least {lo}" if hi is None else f"{lo} to {hi}")
            raise EvalFailure(
                error(f"'{name}' takes {want} argument(s), got {len(args)}", node.pos)
            )
        try:
            result = func(*args)
        except LispError as exc:
            raise EvalFailure(error(str(exc), node.pos)) from exc
        except (OverflowError, ValueError) as exc:
            # math's own domain and range errors, e.g. (sin 1e308) or a huge (fix x)
            raise EvalFailure(error(f"'{name}': {exc}", node.pos)) from exc
        if isinstance(result, (int, float)) and abs(result) > F.NUMBER_LIMIT:
            raise EvalFailure(error(f"'{name}' gave a number too large", node.pos))
        return result

    def _special(self, name: str, node: Lst, obj: str) -> Value:
        args = node.items[1:]
        if name == "quote":
            if len(args) != 1:
                raise EvalFailure(error("quote takes one value", node.pos))
            return quote_value(args[0])
        if name == "the":
            return self._the(args, node, obj)
        if name == "if":
            if not 2 <= len(args) <= 3:
                raise EvalFailure(error("if takes a test, a then and an optional else", node.pos))
            if self._eval(args[0], obj) != NIL:
                return self._eval(args[1], obj)
            return self._eval(args[2], obj) if len(args) == 3 else NIL
        if name == "cond":
            for clause in args:
                if not isinstance(clause, Lst) or not clause.items:
                    raise EvalFailure(error("a cond clause is (TEST EXPR ...)", clause.pos))
                test = self._eval(clause.items[0], obj)
                if test != NIL:
                    out = test
                    for e in clause.items[1:]:
                        out = self._eval(e, obj)
                    return out
            return NIL
        if name == "and":
            for a in args:
                if self._eval(a, obj) == NIL:
                    return NIL
            return T
        if name == "or":
            for a in args:
                if self._eval(a, obj) != NIL:
                    return T
            return NIL
        if name == "progn":
            return self._progn(args, obj)
        values = tuple(self._eval(a, obj) for a in args)
        try:
            if name == "command":
                drawing = make_command(values)
            else:
                drawing = make_mesh(values, Path(node.pos.file).parent)
        except LispError as exc:
            raise EvalFailure(error(str(exc), node.pos)) from exc
        # Remember where each primitive was drawn, for later messages.
        return Drawing(tuple(p.located(node.pos) for p in drawing.primitives))

    def _progn(self, args: tuple[Node, ...], obj: str) -> Value:
        # A draw slot's (progn (command ...) (command ...)) keeps every primitive,
        # not only the last value as plain progn would.
        out: Value = NIL
        drawn: list = []
        for a in args:
            out = self._eval(a, obj)
            drawn.extend(drawing_primitives(out) or ())
        return Drawing(tuple(drawn)) if drawn else out

    def _the(self, args: tuple[Node, ...], node: Lst, obj: str) -> Value:
        if not 1 <= len(args) <= 2:
            raise EvalFailure(
                error("the takes a slot and an optional object: (the 'slot)", node.pos)
            )
        slot = self._name(self._eval(args[0], obj), "slot", node)
        target = obj
        if len(args) == 2:
            target = self._name(self._eval(args[1], obj), "object", node)
            if target not in self.objects:
                hint = did_you_mean(target, self.objects)
                raise EvalFailure(error(f"unknown object '{target}'{hint}", args[1].pos))
        return self._slot(target, slot, node.pos)

    @staticmethod
    def _name(v: Value, what: str, node: Lst) -> str:
        if isinstance(v, Symbol):
            return v.name
        if isinstance(v, str):
            return v
        raise EvalFailure(error(f"the expects a {what} name such as 'width", node.pos))


def reads_slots(node: Node) -> bool:
    """Whether evaluating `node` may depend on the object: it calls `the`."""
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, Lst):
            if n.items and isinstance(n.items[0], Sym) and n.items[0].name == "the":
                return True
            stack.extend(n.items)
    return False


def drawing_primitives(v: Value) -> list | None:
    """The primitives in a draw value (a drawing, or lists of drawings), else None."""
    if isinstance(v, Drawing):
        return list(v.primitives)
    if isinstance(v, tuple) and v:
        out: list = []
        for x in v:
            sub = drawing_primitives(x)
            if sub is None:
                return None
            out.extend(sub)
        return out
    return None
