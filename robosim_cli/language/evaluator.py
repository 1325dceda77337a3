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
from ..primitives import Primitive
from . import functions as F
from .blame import blame as _blame
from .blame import cycle_error, missing_slot
from .commands import WRAPPERS, make_command, make_mesh
from .objects import STRUCTURAL_SLOTS, ResolvedObject, SlotDef
from .printer import MESSAGE_CHARS, to_lisp
from .reader import Lst, Node, Num, Str, Sym
from .sharing import SHARED_PER_SLOT, Shared
from .values import NIL, Drawing, LispError, Symbol, T, Value, check_value, drawings_in

MAX_DEPTH = 150  # nested evaluations; beyond it a located error, never RecursionError

SPECIAL_FORMS = frozenset(
    {"quote", "if", "cond", "and", "or", "progn", "the", "command", "mesh", *WRAPPERS}
)
FUNCTION_NAMES = frozenset(F.FUNCTIONS) | SPECIAL_FORMS


class EvalFailure(Exception):
    """A slot could not be evaluated; `diagnostic` says where and why.

    `missing` is (object, slot) when the cause is a slot the object does not
    have (a template's expression read by an object that is not its kind)."""

    def __init__(self, diagnostic: Diagnostic, missing: tuple[str, str] | None = None) -> None:
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic
        self.missing = missing


class Failed:
    """A memoised failure: the same failure is raised again for the same slot."""

    __slots__ = ("diagnostic", "missing")

    def __init__(self, failure: EvalFailure) -> None:
        self.diagnostic = failure.diagnostic
        self.missing = failure.missing

    def again(self) -> EvalFailure:
        return EvalFailure(self.diagnostic, self.missing)


def quote_value(node: Node) -> Value:
    """A datum as data, unevaluated: names stay names. Iterative: a datum nested
    thousands of levels deep is still data."""
    done: dict[int, Value] = {}
    stack: list[tuple[Node, bool]] = [(node, False)]
    while stack:
        n, ready = stack.pop()
        if isinstance(n, (Num, Str)):
            done[id(n)] = n.value
        elif isinstance(n, Sym):
            done[id(n)] = NIL if n.name == "nil" else Symbol(n.name)
        elif ready:
            done[id(n)] = tuple(done[id(i)] for i in n.items)
        else:
            stack.append((n, True))
            stack.extend((i, False) for i in n.items)
    return done[id(node)]


class _Frame:
    """One slot being evaluated: what it read with `the` and what it drew. (A plain
    class: one is made per slot evaluated, and a dataclass costs start-up time.)"""

    __slots__ = ("obj", "sd", "reads", "drawn", "own_only")

    def __init__(self, obj: str, sd: SlotDef) -> None:
        self.obj = obj
        self.sd = sd
        self.reads: list[tuple[str, str, Value]] = []
        self.drawn: list[Drawing] = []
        self.own_only = True  # read no other object's slot (no (the 'slot 'object))


class Evaluator:
    def __init__(self, objects: dict[str, ResolvedObject]) -> None:
        self.objects = objects
        # (object, slot) -> its value, or its failure (raised again when read again)
        self.memo: dict[tuple[str, str], Value | Failed] = {}
        self._drawn: dict[tuple[str, str], list[Drawing]] = {}  # what each slot drew
        self._active: dict[tuple[str, str], Pos | None] = {}  # insertion-ordered chain
        # id(SlotDef) -> its latest evaluations, for objects that inherit it (a
        # 10,000-object chain of one template evaluates its expressions once)
        self._shared: dict[int, list[Shared]] = {}
        # (object, slot) -> the evaluation it made or reused, when it can be shared: two
        # slots with the same one have the same value and drawings (model/replay.py)
        self.evaluations: dict[tuple[str, str], Shared] = {}
        # ids of an object's SlotDefs (but the structural) -> their owners and their
        # evaluations for an object whose every slot evaluated and can be shared: an
        # object seeing the same SlotDefs, none its own, takes them all over
        self._alike: dict[tuple[int, ...], tuple[frozenset[str], list[tuple[str, Shared]]]] = {}
        self._frames: list[_Frame] = []
        self._sizes: dict[int, tuple[tuple, int]] = {}  # big lists measured, kept alive
        self._depth = 0
        # What each evaluated prelude-owned slot read (the user's slots behind a
        # template's intermediate values, for placing errors at the user's line).
        self._reads: dict[tuple[str, str], list[tuple[str, str, Value]]] = {}

    # -- public -----------------------------------------------------------------

    def slot_def(self, obj: str, slot: str) -> SlotDef | None:
        return self.objects[obj].slots.get(slot)

    def has(self, obj: str, slot: str) -> bool:
        return slot in self.objects[obj].slots

    def value(self, obj: str, slot: str, default: Value | None = None) -> Value:
        """The evaluated slot; `default` when absent (or an error when no default)."""
        memo = self.memo.get((obj, slot))
        if memo is not None and not isinstance(memo, Failed):
            return memo
        if default is not None and slot not in self.objects[obj].slots:
            return default
        return self._slot(obj, slot, None)

    def evaluate_every(self, obj: str) -> list[EvalFailure]:
        """Evaluate every slot `obj` sees but the structural ones, in order; the failures.
        An object that sees the very SlotDefs another one saw, every one evaluated and
        shareable, takes that one's evaluations over at once (as slot by slot)."""
        slots = self.objects[obj].slots
        names = [s for s in slots if s not in STRUCTURAL_SLOTS]
        key = tuple([id(slots[s]) for s in names])  # the SlotDefs live as long as objects
        like = self._alike.get(key)
        if like is not None and obj not in like[0]:  # none of the slots is obj's own
            memo = self.memo
            for s, entry in like[1]:
                if (obj, s) not in memo:  # else read before, from another object
                    self._adopt((obj, s), entry)
            return []
        failures = []
        for s in names:
            try:
                self.value(obj, s)
            except EvalFailure as exc:
                failures.append(exc)
        made = [(s, self.evaluations.get((obj, s))) for s in names]
        if (
            SHARED_PER_SLOT
            and not failures
            and all(
                m is not None and not any(d in STRUCTURAL_SLOTS for d, _ in m.deps) for _, m in made
            )
        ):
            owners = frozenset(slots[s].owner for s in names)
            self._alike[key] = (owners, [(s, m) for s, m in made if m is not None])
        return failures

    def user_reads(self, obj: str, slot: str) -> list[tuple[str, str, Value]]:
        """The user's slots (object, slot, value) behind `slot` of `obj`: those it read,
        and those the prelude's slots it read read, and so on."""
        reads = self._behind(self._reads.get((obj, slot), []))
        return [r for r in reads if not self._from_prelude(self.objects[r[0]].slots[r[1]])]

    def drawing(self, obj: str, slot: str) -> list[Primitive] | None:
        """The primitives a draw-like slot makes: every `command` and `mesh` call its
        evaluation ran, in order (as AutoCAD runs them), and the drawings its value
        holds from elsewhere (`(the 'shape)`); None when it draws nothing and its
        value is no drawing."""
        value = self.value(obj, slot)
        drawn = self._drawn.get((obj, slot), [])
        held = drawings_in(value)
        if held is None and not drawn:
            return None
        out = [p for d in drawn for p in d.primitives]
        own = {id(d) for d in drawn}
        out += [p for d in held or () if id(d) not in own for p in d.primitives]
        return out

    # -- slots --------------------------------------------------------------------

    def _slot(self, obj: str, slot: str, at: Pos | None) -> Value:
        key = (obj, slot)
        memo = self.memo.get(key)
        if memo is not None:
            if isinstance(memo, Failed):
                raise memo.again()
            return memo
        if key in self._active:
            raise EvalFailure(cycle_error(self.objects, list(self._active), key, at))
        sd = self.objects[obj].slots.get(slot)
        if sd is None:
            frame = self._frames[-1] if self._frames else None
            reading = (frame.obj, frame.sd) if frame is not None else None
            diag = missing_slot(self.objects, reading, obj, slot, at)
            raise EvalFailure(diag, missing=(obj, slot))
        if sd.owner != obj and id(sd) in self._shared:
            reused = self._reuse(obj, key, sd)
            if reused is not None:
                return reused.value
        self._active[key] = at
        frame = _Frame(obj, sd)
        self._frames.append(frame)
        try:
            v = self._eval(sd.value, obj)
        except LispError as exc:
            # Raised by a helper that had no node at hand: place it at the value.
            failure = EvalFailure(self._in_context(error(str(exc), sd.value.pos), obj, sd))
            self.memo[key] = Failed(failure)
            raise failure from exc
        except EvalFailure as exc:
            self.memo[key] = Failed(exc)
            raise
        finally:
            del self._active[key]
            self._frames.pop()
        self.memo[key] = v
        if frame.drawn:
            self._drawn[key] = frame.drawn
        if frame.reads and self._from_prelude(sd):
            self._reads[key] = frame.reads
        self._keep(obj, key, sd, frame, v)
        return v

    def _keep(self, obj: str, key: tuple[str, str], sd: SlotDef, frame: _Frame, v: Value) -> None:
        """Record what the value of `key` depends on, and keep it for reuse."""
        deps: dict[str, SlotDef] = {}
        if frame.own_only:
            slots = self.objects[obj].slots
            for _, name, _ in frame.reads:
                below = self.evaluations.get((obj, name))
                if below is None:  # read a slot that cannot be shared
                    return
                deps[name] = slots[name]
                deps.update(below.deps)
        elif frame.reads:
            return
        names = tuple(name for _, name, _ in frame.reads)
        values = tuple(value for _, _, value in frame.reads)
        noted = bool(frame.reads) and self._from_prelude(sd)
        entry = Shared(tuple(deps.items()), v, frame.drawn, names, values, noted)
        self.evaluations[key] = entry
        entries = self._shared.setdefault(id(sd), [])
        entries.insert(0, entry)
        del entries[SHARED_PER_SLOT:]

    def _reuse(self, obj: str, key: tuple[str, str], sd: SlotDef) -> Shared | None:
        """An evaluation of `sd` for another object whose every dependency is the same
        SlotDef for `obj`: taken over as `obj`'s own (what it read is evaluated for
        `obj` too, as an evaluation would)."""
        slots = self.objects[obj].slots
        for entry in self._shared[id(sd)]:
            for name, d in entry.deps:
                if slots.get(name) is not d:
                    break
            else:
                break
        else:
            return None
        for name in entry.reads:
            if (obj, name) not in self.memo:
                self._slot(obj, name, None)
        self._adopt(key, entry)
        return entry

    def _adopt(self, key: tuple[str, str], entry: Shared) -> None:
        """Another object's evaluation as that of `key`, what it read noted as read here."""
        self.memo[key] = entry.value
        self.evaluations[key] = entry
        if entry.drawn:
            self._drawn[key] = entry.drawn
        if entry.noted:
            obj = key[0]
            self._reads[key] = [(obj, s, v) for s, v in zip(entry.reads, entry.values)]

    def _failure(self, exc: LispError, node: Lst, obj: str) -> EvalFailure:
        """A located error for a failed call. In an inherited expression, the user's
        slot that supplied the offending value is to blame: the error goes there,
        the expression becomes a note."""
        diag = error(str(exc), node.pos)
        frame = self._frames[-1] if self._frames else None
        if frame is not None and frame.sd.owner != obj:
            reads = self._behind(frame.reads)
            blamed = _blame(reads, exc.value, self.objects) if exc.value is not None else None
            if blamed is None and self._from_prelude(frame.sd):
                # nothing read equals the bad value: the user's first slot behind the
                # prelude's expression is the likely cause (a template's input)
                blamed = _blame(reads, None, self.objects)
            if blamed is not None:
                o, s, v = blamed
                sd = self.objects[o].slots[s]
                note = Note(
                    node.pos,
                    f"in '{frame.sd.name}' of '{obj}', inherited from '{frame.sd.owner}'",
                )
                message = f"'{s}' of '{o}' is {to_lisp(v, MESSAGE_CHARS)}, but {exc}"
                diag = error(message, sd.value.pos, note)
        return EvalFailure(diag)

    def _from_prelude(self, sd: SlotDef) -> bool:
        return self.objects[sd.owner].definition.from_prelude

    def _behind(self, reads: list[tuple[str, str, Value]]) -> list[tuple[str, str, Value]]:
        """`reads`, then what the prelude's slots among them read, and so on (bounded):
        the user's slots a template's intermediate values come from."""
        out, seen, k = list(reads), {(o, s) for o, s, _ in reads}, 0
        while k < len(out) and len(out) < 1000:
            o, s, _ = out[k]
            k += 1
            for r in self._reads.get((o, s), ()):
                if (r[0], r[1]) not in seen:
                    seen.add((r[0], r[1]))
                    out.append(r)
        return out

    def _in_context(self, diag: Diagnostic, obj: str, sd: SlotDef) -> Diagnostic:
        if sd.owner == obj:
            return diag
        od = self.objects[obj].definition
        note = Note(od.pos, f"while evaluating '{sd.name}' of '{obj}', inherited from '{sd.owner}'")
        return Diagnostic(diag.severity, diag.message, diag.pos, diag.notes + (note,))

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
                if name in F.FUNCTIONS:
                    args = [self._eval(a, obj) for a in items[1:]]
                    return self._call(name, args, node, obj)
            # A literal list: its elements are evaluated, names stay names.
            value = tuple(self._eval(i, obj) for i in items)
            self._checked(value, "list", node, obj)
            return value
        finally:
            self._depth -= 1

    def _call(self, name: str, args: list[Value], node: Lst, obj: str) -> Value:
        """Every built-in call: guarded, its result validated at any depth."""
        try:
            result = F.apply(name, args)
        except LispError as exc:
            raise self._failure(exc, node, obj) from exc
        self._checked(result, f"'{name}'", node, obj)
        return result

    def _checked(self, value: Value, what: str, node: Lst, obj: str) -> None:
        try:
            check_value(value, self._sizes)
        except LispError as exc:
            raise EvalFailure(error(f"{what} gave {exc}", node.pos)) from exc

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
        if name in WRAPPERS:
            return self._wrapping(name, args, node, obj)
        values = tuple(self._eval(a, obj) for a in args)
        try:
            if name == "command":
                made = make_command(values)
            else:
                made = make_mesh(values, Path(node.pos.file).parent, args[0].pos if args else None)
        except LispError as exc:
            raise self._failure(exc, node, obj) from exc
        # Remember where each primitive was drawn, for later messages.
        drawing = Drawing(tuple(p.located(node.pos) for p in made.primitives))
        if self._frames:
            self._frames[-1].drawn.append(drawing)
        return drawing

    def _wrapping(self, name: str, args: tuple[Node, ...], node: Lst, obj: str) -> Value:
        """(place XYZ RPY DRAWING ...), (color RGBA DRAWING ...), (named NAME DRAWING):
        what the drawings draw, moved, coloured or named; the commands run inside are
        drawn once, wrapped (see commands.make_place, make_color, make_named)."""
        leading, usage, make = WRAPPERS[name]
        if len(args) <= leading:
            raise EvalFailure(error(usage, node.pos))
        heads = [self._eval(a, obj) for a in args[:leading]]
        frame = self._frames[-1] if self._frames else None
        start = len(frame.drawn) if frame is not None else 0
        values = [self._eval(a, obj) for a in args[leading:]]
        drawn: list[Drawing] = []
        if frame is not None:
            drawn = frame.drawn[start:]
            del frame.drawn[start:]
        own = {id(d) for d in drawn}
        for v in values:
            held = drawings_in(v)
            if held is None:
                raise self._failure(LispError(f"{usage}; got {to_lisp(v)}", v), node, obj)
            drawn += [d for d in held if id(d) not in own]
        try:
            made = make(*heads, [p for d in drawn for p in d.primitives])
        except LispError as exc:
            raise self._failure(exc, node, obj) from exc
        if frame is not None:
            frame.drawn.append(made)
        return made

    def _progn(self, args: tuple[Node, ...], obj: str) -> Value:
        """AutoLISP's progn: every form in turn, the last one's value. (A draw slot's
        commands are collected as they run: see `drawing`.)"""
        out: Value = NIL
        for a in args:
            out = self._eval(a, obj)
        return out

    def _the(self, args: tuple[Node, ...], node: Lst, obj: str) -> Value:
        if not 1 <= len(args) <= 2:
            raise EvalFailure(
                error("the takes a slot and an optional object: (the 'slot)", node.pos)
            )
        slot = self._name(self._eval(args[0], obj), "slot", node)
        target = obj
        if len(args) == 2:
            if self._frames:
                self._frames[-1].own_only = False
            target = self._name(self._eval(args[1], obj), "object", node)
            if target not in self.objects:
                hint = did_you_mean(target, self.objects)
                raise EvalFailure(error(f"unknown object '{target}'{hint}", args[1].pos))
        value = self._slot(target, slot, node.pos)
        if self._frames:
            self._frames[-1].reads.append((target, slot, value))
        return value

    @staticmethod
    def _name(v: Value, what: str, node: Lst) -> str:
        if isinstance(v, Symbol):
            return v.name
        if isinstance(v, str):
            return v
        raise EvalFailure(error(f"the expects a {what} name such as 'width", node.pos))
