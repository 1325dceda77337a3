"""The robot's tree from `children` and `parents` slots: edges, root, cycles, order."""

from __future__ import annotations

from ..errors import Diagnostics, Note, Pos, did_you_mean, error, warning
from ..language.objects import ResolvedObject, check_names
from ..language.record import FrozenRecord


class Structure(FrozenRecord):
    """The tree (a plain class, language/record.py)."""

    __slots__ = FIELDS = ("root", "parent_of", "order")

    def __init__(self, root: str, parent_of: dict[str, str], order: tuple[str, ...]) -> None:
        self.root = root
        self.parent_of = parent_of  # child -> parent
        self.order = order  # depth first from the root, children as their parent lists them


def structure(
    objects: dict[str, ResolvedObject], root: str | None, diags: Diagnostics, file: str
) -> Structure:
    """The tree of the program in `file`; every problem is added to `diags` (raised
    after edges and again after root and cycles, so later steps see a sound graph).
    Program-wide errors are placed at `file` itself."""
    parent_of = _edges(objects, diags)
    diags.raise_if_errors()
    children: dict[str, list[str]] = {}
    for child, (parent, _) in parent_of.items():
        children.setdefault(parent, []).append(child)
    _order_children(objects, children)
    chosen = _choose_root(objects, parent_of, children, root, diags, Pos.of_file(file))
    _check_cycles(parent_of, children, diags)
    diags.raise_if_errors()
    order = _depth_first([chosen], children)
    return Structure(chosen, {c: p for c, (p, _) in parent_of.items()}, tuple(order))


def _edges(objects: dict[str, ResolvedObject], diags: Diagnostics) -> dict[str, tuple[str, Pos]]:
    """child -> (parent, where declared), from both children and parents slots."""
    parent_of: dict[str, tuple[str, Pos]] = {}

    def link(parent: str, child: str, pos: Pos) -> None:
        seen = parent_of.get(child)
        if seen is None:
            parent_of[child] = (parent, pos)
        elif seen[0] != parent:
            diags.add(
                error(
                    f"'{child}' has two different parents, '{seen[0]}' and '{parent}'",
                    pos,
                    Note(seen[1], f"'{seen[0]}' is declared its parent here"),
                )
            )

    for name, ro in objects.items():
        for slot in ("children", "parents"):
            sd = ro.definition.slots.get(slot)
            if sd is None or not check_names(sd, diags):
                continue
            seen: set[str] = set()
            for sym in ro.definition.names(slot):
                if sym.name in seen:
                    diags.add(
                        warning(f"'{sym.name}' is listed twice in {slot} of '{name}'", sym.pos)
                    )
                    continue
                seen.add(sym.name)
                what = "child" if slot == "children" else "parent"
                if sym.name not in objects:
                    hint = did_you_mean(sym.name, objects)
                    diags.add(
                        error(f"{what} '{sym.name}' of '{name}' is not defined{hint}", sym.pos)
                    )
                elif sym.name == name:
                    diags.add(error(f"'{name}' cannot be its own {what}", sym.pos))
                elif slot == "children":
                    link(name, sym.name, sym.pos)
                else:
                    link(sym.name, name, sym.pos)
    return parent_of


def _order_children(objects: dict[str, ResolvedObject], children: dict[str, list[str]]) -> None:
    """Children in the order the parent lists them, then in program order."""
    rank = {n: i for i, n in enumerate(objects)}
    for parent, kids in children.items():
        if len(kids) < 2:  # nothing to order (a chain: every parent but the last)
            continue
        listed = [s.name for s in objects[parent].definition.names("children")]
        pos = {n: i for i, n in enumerate(listed)}
        kids.sort(key=lambda k: (pos.get(k, len(listed)), rank[k]))


def _choose_root(
    objects: dict[str, ResolvedObject],
    parent_of: dict[str, tuple[str, Pos]],
    children: dict[str, list[str]],
    root: str | None,
    diags: Diagnostics,
    program: Pos,
) -> str:
    if root is not None:
        if root not in objects:
            hint = did_you_mean(root, objects)
            diags.add(error(f"--root: no object named '{root}'{hint}", program))
        return root
    candidates = [n for n in children if n not in parent_of]
    if len(candidates) == 1:
        return candidates[0]
    if len(candidates) > 1:
        listing = ", ".join(candidates)
        notes = [Note(objects[c].definition.pos, f"'{c}' could be the root") for c in candidates]
        message = f"several objects could be the root: {listing}; choose one with --root"
        diags.add(error(message, program, *notes))
        return candidates[0]
    if not children and not parent_of:
        user = [n for n, ro in objects.items() if not ro.definition.from_prelude]
        kinds = {k for ro in objects.values() for k in ro.kinds}
        singles = [n for n in user if n not in kinds]
        if len(singles) == 1:
            return singles[0]
        message = "no robot found: no object has children (name the root with --root)"
        if not user:
            message = "empty program: it defines no objects"
        diags.add(error(message, program))
        return ""
    return next(iter(children))  # every object has a parent: a cycle, reported below


def _check_cycles(
    parent_of: dict[str, tuple[str, Pos]], children: dict[str, list[str]], diags: Diagnostics
) -> None:
    reached = set(_depth_first([n for n in children if n not in parent_of], children))
    reported: set[str] = set()
    for start in parent_of:
        if start in reached or start in reported:
            continue
        path: list[str] = []
        node = start
        while node not in path and node in parent_of:
            path.append(node)
            node = parent_of[node][0]
        if node in path:
            cycle = path[path.index(node) :]
            reported.update(cycle)
            text = " -> ".join([*reversed(cycle), cycle[-1]])
            diags.add(error(f"cycle in the tree: {text}", parent_of[cycle[0]][1]))


def _depth_first(roots: list[str], children: dict[str, list[str]]) -> list[str]:
    out: list[str] = []
    seen: set[str] = set()
    stack = list(reversed(roots))
    while stack:  # iterative: a 10,000-link chain needs no recursion limit
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        out.append(n)
        stack.extend(reversed(children.get(n, ())))
    return out
