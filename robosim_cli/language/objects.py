"""Stage 2: forms -> objects (the frames of the frame language), includes
followed, inheritance resolved.

An object is `(NAME (SLOT VALUE) ...)`. `a-kind-of` lists its kinds in lookup
order; a slot is found in the object itself, then depth first through K1 and
everything K1 inherits, then K2, and so on. Structural slots are never
inherited (Table 2's arm2, a kind of arm1, must not become its own child).
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import (
    CompileError,
    Diagnostic,
    Diagnostics,
    InputError,
    Note,
    Pos,
    did_you_mean,
    error,
    escaped,
    has_control,
)
from .reader import Lst, MissingFileError, Node, Str, Sym, read_file, read_text, to_text
from .record import FrozenRecord, Record

STRUCTURAL_SLOTS = frozenset({"a-kind-of", "children", "parents"})


# Plain classes (language/record.py): no dataclass to build at start-up.
class SlotDef(FrozenRecord):
    __slots__ = FIELDS = ("name", "value", "owner", "pos")

    def __init__(self, name: str, value: Node, owner: str, pos: Pos) -> None:
        self.name = name
        self.value = value
        self.owner = owner  # the object that defines it
        self.pos = pos  # position of the `(SLOT VALUE)` form


class ObjectDef(FrozenRecord):
    __slots__ = FIELDS = ("name", "pos", "slots", "from_prelude")

    def __init__(
        self, name: str, pos: Pos, slots: dict[str, SlotDef], from_prelude: bool = False
    ) -> None:
        self.name = name
        self.pos = pos
        self.slots = slots
        self.from_prelude = from_prelude

    def names(self, slot: str) -> list[Sym]:
        """A structural slot's value as a list of names (validated by `check_names`)."""
        sd = self.slots.get(slot)
        if sd is None:
            return []
        v = sd.value
        if isinstance(v, Sym):
            return [] if v.name == "nil" else [v]
        if isinstance(v, Str):  # a name written as a string: "1", "base link"
            return [Sym(v.value, v.pos)]
        if isinstance(v, Lst):
            return [
                i if isinstance(i, Sym) else Sym(i.value, i.pos)
                for i in v.items
                if isinstance(i, (Sym, Str))
            ]
        return []


class Program(Record):
    __slots__ = FIELDS = ("objects", "files", "warnings")

    def __init__(
        self,
        objects: dict[str, ObjectDef],
        files: list[Path],
        warnings: list[Diagnostic] | None = None,
    ) -> None:
        self.objects = objects
        self.files = files
        self.warnings = [] if warnings is None else warnings


class ResolvedObject(FrozenRecord):
    """An object with every slot it can see, own or inherited, looked up once."""

    __slots__ = FIELDS = ("definition", "kinds", "slots")

    def __init__(
        self, definition: ObjectDef, kinds: tuple[str, ...], slots: dict[str, SlotDef]
    ) -> None:
        self.definition = definition
        self.kinds = kinds  # its a-kind-of objects, in lookup order
        self.slots = slots  # first-found wins, own slots first

    @property
    def name(self) -> str:
        return self.definition.name


# -- loading -------------------------------------------------------------------


def prelude_path() -> Path:
    """The prelude, beside this module (importlib.resources costs a start-up import)."""
    return Path(__file__).with_name("prelude.lsp")


def load_program(path: Path, with_prelude: bool = True, text: str | None = None) -> Program:
    """Read a program and everything it includes; objects by name. With `text`, that
    is the program, read as if it were the file at `path` (nothing is read there)."""
    diags = Diagnostics()
    objects: dict[str, ObjectDef] = {}
    if with_prelude:
        prelude = prelude_path()
        _collect(read_file(prelude), objects, diags, from_prelude=True)
    loader = _Loader(objects, diags)
    loader.load(Path(path), include_pos=None, text=text)
    diags.raise_if_errors()
    return Program(objects, loader.files, diags.warnings())


class _Loader:
    def __init__(self, objects: dict[str, ObjectDef], diags: Diagnostics) -> None:
        self.objects = objects
        self.diags = diags
        self.files: list[Path] = []
        self.active: list[Path] = []  # include stack, for cycles
        self.done: set[Path] = set()

    def load(
        self, path: Path, include_pos: Pos | None, text: str | None = None, written: str = ""
    ) -> None:
        try:
            real = path.resolve()
        except (OSError, ValueError) as exc:  # a NUL byte, a name too long
            message = f"cannot include {str(path)!r}: not a usable file name"
            if include_pos is None:
                raise InputError(message) from exc
            self.diags.add(error(message, include_pos))
            return
        if real in self.active:
            chain = " -> ".join(p.name for p in [*self.active, real][self.active.index(real) :])
            self.diags.add(error(f"include cycle: {chain}", include_pos))
            return
        if real in self.done:  # included twice along different paths: once is enough
            return
        try:
            forms = read_file(path) if text is None else read_text(text, str(path))
        except CompileError as exc:
            self.diags.extend(exc.diagnostics())
            return
        except MissingFileError:
            if include_pos is None:
                raise
            self.diags.add(error(_not_found(written, [path]), include_pos))
            return
        except InputError as exc:
            if include_pos is None:
                raise
            message = f"cannot include {written!r} ({path}): {exc.message}"
            self.diags.add(error(message, include_pos))
            return
        self.files.append(path)
        self.active.append(real)
        self.load_forms(forms, real.parent)
        self.active.pop()
        self.done.add(real)

    def load_forms(self, forms: list[Node], folder: Path) -> None:
        for form in forms:
            inc = _include_target(form, self.diags)
            if inc is not None:
                self.load(folder / inc.value, inc.pos, written=inc.value)
            elif not _is_include(form):
                _collect([form], self.objects, self.diags, from_prelude=False)


def _not_found(written: str, tried: list[Path]) -> str:
    """An include that names no file, with every path tried, in order."""
    paths = ", then ".join(str(p) for p in tried)
    where = "" if Path(written).is_absolute() else " (an include is read relative to its file)"
    return f"cannot include {written!r}: no such file; tried {paths}{where}"


def _is_include(form: Node) -> bool:
    return (
        isinstance(form, Lst) and bool(form.items) and isinstance(form.items[0], Sym)
    ) and form.items[0].name == "include"


def _include_target(form: Node, diags: Diagnostics) -> Str | None:
    if not isinstance(form, Lst) or not _is_include(form):
        return None
    args = form.items[1:]
    if len(args) != 1 or not isinstance(args[0], Str):
        diags.add(error('include takes one file name: (include "other.lsp")', form.pos))
        return None
    return args[0]


_TYPO_RE = r"^([A-Za-z_-]*[A-Za-z_])(-?\d+(\.\d*)?)$"  # compiled when first used


def _collect(
    forms: list[Node], objects: dict[str, ObjectDef], diags: Diagnostics, from_prelude: bool
) -> None:
    for form in forms:
        if not (isinstance(form, Lst) and form.items and isinstance(form.items[0], (Sym, Str))):
            diags.add(error("expected an object definition (NAME (SLOT VALUE) ...)", form.pos))
            continue
        written = form.items[0]
        # A name the reader would misread ("1", "a b") is written as a string.
        head = written if isinstance(written, Sym) else Sym(written.value, written.pos)
        if not head.name.isprintable() and has_control(head.name):  # isprintable: fast
            shown = escaped(head.name)
            diags.add(error(f"object name '{shown}' holds a control character", head.pos))
            continue
        slots: dict[str, SlotDef] = {}
        for item in form.items[1:]:
            sd = _slot(item, head.name, diags)
            if sd is None:
                continue
            if sd.name in slots:
                first = slots[sd.name]
                diags.add(
                    error(
                        f"slot '{sd.name}' of '{head.name}' is defined twice",
                        sd.pos,
                        Note(first.pos, "first defined here"),
                    )
                )
                continue
            slots[sd.name] = sd
        previous = objects.get(head.name)
        if previous is not None and not previous.from_prelude:
            diags.add(
                error(
                    f"object '{head.name}' is defined twice",
                    head.pos,
                    Note(previous.pos, "first defined here"),
                )
            )
            continue
        # A user object of a prelude name replaces the prelude's (the paper's
        # Table 2 writes its own basedraw).
        objects[head.name] = ObjectDef(head.name, head.pos, slots, from_prelude)


def _slot(item: Node, owner: str, diags: Diagnostics) -> SlotDef | None:
    if not (isinstance(item, Lst) and item.items and isinstance(item.items[0], Sym)):
        diags.add(
            error(f"expected a slot (NAME VALUE) in '{owner}', got {to_text(item)}", item.pos)
        )
        return None
    name = item.items[0].name
    values = item.items[1:]
    if not values:
        hint = ""
        m = re.match(_TYPO_RE, name)
        if m:
            hint = f" (did you mean '({m.group(1)} {m.group(2)})'?)"
        diags.add(error(f"slot '{name}' of '{owner}' has no value{hint}", item.items[0].pos))
        return None
    if len(values) > 1:
        diags.add(
            error(
                f"slot '{name}' of '{owner}' has {len(values)} values; a slot has exactly one "
                f"(for a list write ({name} ({' '.join(to_text(v) for v in values)})))",
                values[1].pos,
            )
        )
        return None
    return SlotDef(name, values[0], owner, item.pos)


# -- inheritance ---------------------------------------------------------------


def resolve_inheritance(program: Program) -> dict[str, ResolvedObject]:
    """Every object's visible slots, depth-first through a-kind-of; errors together."""
    objects = program.objects
    diags = Diagnostics()
    kinds: dict[str, tuple[str, ...]] = {}
    for name, od in objects.items():
        ok: list[str] = []
        sd = od.slots.get("a-kind-of")
        if sd is not None and not check_names(sd, diags):
            kinds[name] = ()
            continue
        for sym in od.names("a-kind-of"):
            if sym.name not in objects:
                hint = did_you_mean(sym.name, objects)
                diags.add(error(f"unknown frame '{sym.name}' in a-kind-of{hint}", sym.pos))
            elif sym.name == name:
                diags.add(error(f"'{name}' cannot be a kind of itself", sym.pos))
            else:
                ok.append(sym.name)
        kinds[name] = tuple(ok)

    order = _topological(objects, kinds, diags)
    diags.raise_if_errors()
    resolved: dict[str, ResolvedObject] = {}
    inheritable: dict[str, dict[str, SlotDef]] = {}  # a kind's slots but the structural
    for name in order:  # kinds before the objects of that kind, so each merge is one pass
        own = objects[name].slots
        parts = [own]
        for k in kinds[name]:
            if k not in inheritable:
                slots = resolved[k].slots
                inheritable[k] = {s: sd for s, sd in slots.items() if s not in STRUCTURAL_SLOTS}
            parts.append(inheritable[k])
        # Updates own, K1, ..., Kn, ..., K1, own: the keys in the order own, K1, K2, ...,
        # each value the first found (own, then K1, ...: written last), at C speed.
        merged: dict[str, SlotDef] = {}
        for part in [*parts, *reversed(parts[:-1])]:
            merged.update(part)
        resolved[name] = ResolvedObject(objects[name], kinds[name], merged)
    return resolved


def _topological(
    objects: dict[str, ObjectDef], parents: dict[str, tuple[str, ...]], diags: Diagnostics
) -> list[str]:
    """Objects with every a-kind-of object first; cycles reported. Iterative."""
    state: dict[str, int] = {}  # 1 = on the stack, 2 = done
    order: list[str] = []
    for start in objects:
        if start in state:
            continue
        stack: list[tuple[str, int]] = [(start, 0)]
        path: list[str] = []
        while stack:
            name, i = stack.pop()
            if i == 0:
                state[name] = 1
                path.append(name)
            ps = parents[name]
            if i < len(ps):
                stack.append((name, i + 1))
                p = ps[i]
                if state.get(p) == 1:
                    diags.add(_cycle(path[path.index(p) :], objects))
                elif p not in state:
                    stack.append((p, 0))
                continue
            state[name] = 2
            path.pop()
            order.append(name)
    return order


def _cycle(members: list[str], objects: dict[str, ObjectDef]) -> Diagnostic:
    """An inheritance cycle (members in the order found, the last one's a-kind-of
    closing it), told at the a-kind-of entry of the last of the user's own objects
    in it: a program that redefines a prelude frame can close a cycle through the
    prelude, and the error belongs in the program."""
    users = [k for k, n in enumerate(members) if not objects[n].from_prelude]
    at = users[-1] if users else len(members) - 1
    order = members[at + 1 :] + members[: at + 1]  # ends with the one told
    name, nxt = order[-1], order[0]
    sym = next(s for s in objects[name].names("a-kind-of") if s.name == nxt)
    return error("inheritance cycle: " + " -> ".join([*order, order[0]]), sym.pos)


def check_names(sd: SlotDef, diags: Diagnostics) -> bool:
    """A structural slot holds names: (a b c), a single name, or ()."""
    v = sd.value
    if isinstance(v, (Sym, Str)):
        return True
    bad: Node = v
    if isinstance(v, Lst):
        first = next((i for i in v.items if not isinstance(i, (Sym, Str))), None)
        if first is None:
            return True
        bad = first
    diags.add(error(f"'{sd.name}' lists object names, got {to_text(bad)}", bad.pos))
    return False
