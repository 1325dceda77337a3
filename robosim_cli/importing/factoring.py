"""Repeated parts into frames: slots that several objects share become one frame's
slots, which those objects name in `a-kind-of`.

Two objects share a slot when they write it the same, or mirrored: the same text
but for the signs of numbers and the side words of names (`hip_l.stl` and
`hip_r.stl`; left/right, fl/fr/hl/hr, digits). A mirrored slot is written once in
the frame with each difference as a parameter the objects set:
`(model_point ((* (the 'mirror_x) 0.277) (* (the 'mirror_y) 0.116) 0))` with
`(mirror_x -1)` in the hind legs, `(strcat "hip_" (the 'side) ".dae")` with
`(side "l")`. Multiplying by 1 or -1 is exact, so the compiled numbers are the
URDF's to the last bit.

For each slot, the objects writing the same (or the same mirrored) value form a
cluster; slots with the same cluster go into one frame. Each object is in at most
one frame per slot, so its frames never disagree and the lookup order does not
matter. A frame whose objects are all in a bigger frame names it in `a-kind-of`,
so each object names only its most specific frames. A frame is kept only when it
makes the program shorter.
"""

from __future__ import annotations

import functools
import os
import re
from dataclasses import dataclass, field

from .slots import NUMBER, name_text, string_text

# The slots a part is made of.
PART_SLOTS = (
    "joint",
    "axis",
    "limits",
    "velocity",
    "effort",
    "damping",
    "friction",
    "draw",
    "collision",
    "color",
    "inertial",
)
# Placement joins a frame only beside part slots (a shared offset alone is no part).
PLACEMENT_SLOTS = ("model_point", "rotatex", "rotatey", "rotatez")
SLOTS = PLACEMENT_SLOTS + PART_SLOTS  # placement first: parameters named by position

# Words of a name that mirrored parts change (between the separators / _ . -).
SIDE_WORDS = frozenset(
    "l r left right fl fr hl hr rl rr lf rf lh rh lb rb front rear hind back f h b".split()
)
WORD = re.compile(r"[^/_.\-]+|[/_.\-]")
TOKEN = re.compile(r'\s*(?:(\()|(\))|"((?:[^"\\]|\\.)*)"|([^\s()"]+))')


@dataclass
class Frame:
    name: str
    members: list[str]
    slots: dict[str, str]
    parents: list[str] = field(default_factory=list)


# --- slot texts as trees --------------------------------------------------------


@dataclass(frozen=True)
class Str:
    value: str


@dataclass(frozen=True)
class NumHole:  # member k's number is pattern[k] * constant
    constant: str
    pattern: tuple[int, ...]
    hint: str


@dataclass(frozen=True)
class StrHole:  # member k's word is values[k]
    values: tuple[str, ...]
    hint: str


@dataclass(frozen=True)
class StrTemplate:
    pieces: tuple[str | StrHole, ...]


Node = str | Str | list  # an atom, a string, a list of nodes
Template = str | Str | list | NumHole | StrTemplate


class _Differs(Exception):
    """The values do not line up as one template."""


@functools.lru_cache(maxsize=65536)
def _parse(text: str) -> Node | None:
    """The tree of a slot text the import wrote; None for one it cannot read back.
    Cached: the same texts are compared many times (the tree is never changed)."""
    stack: list[list] = [[]]
    pos = 0
    for m in TOKEN.finditer(text):
        if m.start() != pos:
            return None
        pos = m.end()
        if m.group(1):
            stack.append([])
        elif m.group(2):
            if len(stack) < 2:
                return None
            done = stack.pop()
            stack[-1].append(done)
        elif m.group(3) is not None:
            stack[-1].append(Str(re.sub(r"\\(.)", r"\1", m.group(3))))
        else:
            stack[-1].append(m.group(4))
    if pos != len(text.rstrip()) or len(stack) != 1 or len(stack[0]) != 1:
        return None
    tree = stack[0][0]
    return tree if _show(tree) == text else None


def _show(n: Node) -> str:
    if isinstance(n, list):
        return "(" + " ".join(_show(c) for c in n) + ")"
    if isinstance(n, Str):
        return string_text(n.value)
    return n


def _variable(word: str) -> bool:
    return word.lower() in SIDE_WORDS or word.isdigit()


def _key(n: Node) -> str:
    """The text with number signs and side words left out: mirrored values agree."""
    if isinstance(n, list):
        return "(" + " ".join(_key(c) for c in n) + ")"
    if isinstance(n, Str):
        words = WORD.findall(n.value)
        return repr(["\0" if _variable(w) else w for w in words])
    return n.lstrip("-") if NUMBER.fullmatch(n) else n


def _unify(nodes: list[Node], hint: str = "mirror") -> Template:
    first = nodes[0]
    if isinstance(first, list):
        if not all(isinstance(n, list) and len(n) == len(first) for n in nodes):
            raise _Differs
        hints = [f"mirror_{c}" for c in "xyz"] if len(first) == 3 else ["mirror"] * len(first)
        return [_unify([n[i] for n in nodes], hints[i]) for i in range(len(first))]  # type: ignore[index]
    if all(n == first for n in nodes):
        return first
    if isinstance(first, Str):
        if not all(isinstance(n, Str) for n in nodes):
            raise _Differs
        words = [WORD.findall(n.value) for n in nodes if isinstance(n, Str)]
        if any(len(w) != len(words[0]) for w in words):
            raise _Differs
        pieces: list[str | StrHole] = []
        for column in zip(*words):
            if all(w == column[0] for w in column):
                if pieces and isinstance(pieces[-1], str):
                    pieces[-1] += column[0]
                else:
                    pieces.append(column[0])
            elif all(_variable(w) for w in column):
                sides = all(w.lower() in SIDE_WORDS for w in column)
                pieces.append(StrHole(tuple(column), "side" if sides else "variant"))
            else:
                raise _Differs
        return StrTemplate(tuple(pieces))
    if not (isinstance(first, str) and NUMBER.fullmatch(first)):
        raise _Differs
    values = [float(n) for n in nodes if isinstance(n, str)]
    if len(values) != len(nodes) or any(abs(v) != abs(values[0]) for v in values):
        raise _Differs
    if all(v == values[0] for v in values):  # 0 and -0
        return first
    return NumHole(first, tuple(1 if v == values[0] else -1 for v in values), hint)


def _holes(t: Template, found: list) -> list:
    if isinstance(t, list):
        for c in t:
            _holes(c, found)
    elif isinstance(t, NumHole):
        found.append(t)
    elif isinstance(t, StrTemplate):
        found += [p for p in t.pieces if isinstance(p, StrHole)]
    return found


def _render(t: Template, names: dict) -> str:
    if isinstance(t, list):
        parts: list[str] = []
        for c in t:
            if isinstance(c, StrTemplate) and t and t[0] == "strcat":
                parts += _pieces(c, names)  # spliced into the strcat it is in
            else:
                parts.append(_render(c, names))
        return "(" + " ".join(parts) + ")"
    if isinstance(t, Str):
        return string_text(t.value)
    if isinstance(t, StrTemplate):
        return "(strcat " + " ".join(_pieces(t, names)) + ")"
    if isinstance(t, NumHole):
        params, negate = names[t.pattern]
        constant = t.constant
        if negate:
            constant = constant[1:] if constant.startswith("-") else "-" + constant
        factors = [f"(the '{p})" for p in params]
        if constant == "1" and len(factors) == 1:
            return factors[0]
        return "(* " + " ".join(factors) + f" {constant})"
    return t


def _pieces(t: StrTemplate, names: dict) -> list[str]:
    return [string_text(p) if isinstance(p, str) else f"(the '{names[p.values]})" for p in t.pieces]


# --- parameters ------------------------------------------------------------------


class Params:
    """The parameters each object sets for the frames it is a kind of. A sign
    parameter is 1 in the frame that uses it; only the mirrored objects set -1."""

    def __init__(self, objects: dict[str, dict[str, str]]) -> None:
        self.objects = objects
        self.values: dict[str, dict[str, str]] = {}  # object -> parameter -> value text
        self.signs: set[str] = set()  # the sign parameters' names

    def plan(
        self, members: list[str], holes: list
    ) -> tuple[dict, list[tuple[str, str, str]], list[str]]:
        """Names for the holes (pattern or values -> parameter), and the parameter
        slots the objects would gain: (object, name, value), "1"s included."""
        new: dict[str, dict[str, str]] = {}  # the plan's own parameters
        names: dict = {}
        signs: dict[str, tuple[int, ...]] = {}  # the sign parameters the plan uses

        def has(m: str, p: str) -> str | None:
            return new.get(p, {}).get(m) or self.values.get(m, {}).get(p)

        def existing(values: tuple[str, ...], sign: bool) -> str | None:
            for p in list(self.values.get(members[0], {})) + list(new):
                if (p in self.signs or p in signs) != sign:
                    continue
                if all(has(m, p) == v for m, v in zip(members, values)):
                    return p
            return None

        def fresh(base: str, values: tuple[str, ...]) -> str:
            name, k = base, 2
            while (
                any(has(m, name) is not None or name in self.objects[m] for m in members)
                or name in SLOTS
                or name in ("a-kind-of", "children", "parents", "joint_name")
            ):
                name, k = f"{base}_{k}", k + 1
            new[name] = dict(zip(members, values))
            return name

        for h in holes:
            if isinstance(h, StrHole):
                if h.values not in names:
                    texts = tuple(string_text(v) for v in h.values)
                    names[h.values] = existing(texts, False) or fresh(h.hint, texts)
                continue
            if h.pattern in names:
                continue
            texts = tuple(str(s) for s in h.pattern)
            negated = tuple(str(-s) for s in h.pattern)
            p = existing(texts, True)
            if p is not None:
                names[h.pattern] = ([p], False)
            elif (p := existing(negated, True)) is not None:
                names[h.pattern] = ([p], True)
            else:
                pair = next(
                    (
                        (a, b)
                        for a in signs
                        for b in signs
                        if a < b and tuple(x * y for x, y in zip(signs[a], signs[b])) == h.pattern
                    ),
                    None,
                )
                if pair is not None:
                    names[h.pattern] = (list(pair), False)
                    continue
                p = fresh(h.hint, texts)
                names[h.pattern] = ([p], False)
            signs[p] = tuple(int(has(m, p) or 0) for m in members)
        added = [(m, p, v) for p, vals in new.items() for m, v in vals.items()]
        return names, added, list(signs)

    def cost(self, added: list[tuple[str, str, str]], signs: list[str]) -> int:
        """The program text the parameters add: the -1s and strings the objects set,
        and the frame's `(p 1)` for each sign parameter."""
        sign = self.signs | set(signs)
        own = sum(len(p) + len(v) + 4 for _, p, v in added if not (p in sign and v == "1"))
        return own + sum(len(p) + 5 for p in signs)

    def commit(self, added: list[tuple[str, str, str]], signs: list[str]) -> None:
        self.signs |= set(signs)
        for m, p, v in added:
            self.values.setdefault(m, {})[p] = v

    def own(self, m: str) -> dict[str, str]:
        """The parameter slots object `m` writes (a sign of 1 is the frame's)."""
        return {
            p: v for p, v in self.values.get(m, {}).items() if not (p in self.signs and v == "1")
        }


# --- factoring ------------------------------------------------------------------


def factor(objects: dict[str, dict[str, str]], taken: set[str]) -> list[Frame]:
    """Frames for `objects` (name -> slot texts): the slots they take over are removed
    from the objects, whose `a-kind-of` (and parameters) are written; `taken` holds
    the names a frame must not have. Frames come most general first."""
    clusters = _clusters(objects)
    estimate = Params(objects)
    saving = {g: _plan(list(g), c, estimate, 10)[0] for g, c in clusters.items()}
    best: tuple[int, dict[str, dict[str, str]], list[Frame]] | None = None
    # two orders: the most general first (the slots all joints share before those
    # of the hips), or the biggest saving first; the shorter program is kept
    for order in (
        sorted(clusters, key=lambda g: (-len(g), -saving[g])),
        sorted(clusters, key=lambda g: -saving[g]),
    ):
        trial = {name: dict(slots) for name, slots in objects.items()}
        frames = _greedy(trial, clusters, order, taken)
        size = sum(_size(f.name, f.slots) for f in frames)
        size += sum(_size(name, slots) for name, slots in trial.items())
        if best is None or size < best[0]:
            best = (size, trial, frames)
    assert best is not None
    for name, slots in best[1].items():
        objects[name] = slots
    return best[2]


def _size(name: str, slots: dict[str, str]) -> int:
    return len(name) + 3 + sum(len(k) + len(v) + 6 for k, v in slots.items())


def _clusters(objects: dict[str, dict[str, str]]) -> dict[tuple[str, ...], dict[str, list[str]]]:
    """Member tuple -> slot -> the members' texts, for each group of objects that
    write a slot the same or mirrored."""
    clusters: dict[tuple[str, ...], dict[str, list[str]]] = {}
    groups: dict[str, list[set[str]]] = {}  # slot -> its groups
    for slot in SLOTS:
        exact: dict[str, list[str]] = {}
        mirrored: dict[str, list[str]] = {}
        for name, slots in objects.items():
            if slot in slots:
                text = slots[slot]
                exact.setdefault(text, []).append(name)
                tree = _parse(text)
                mirrored.setdefault(_key(tree) if tree is not None else text, []).append(name)
        for group in (*exact.values(), *mirrored.values()):
            if len(group) >= 2:
                clusters.setdefault(tuple(group), {})[slot] = [objects[m][slot] for m in group]
                groups.setdefault(slot, []).append(set(group))
    # a frame also takes the slots its objects share with others (the feet's black
    # colour, which the IMU has too)
    for key, cluster in clusters.items():
        members = set(key)
        for slot, sets in groups.items():
            if slot not in cluster and any(members <= g for g in sets):
                cluster[slot] = [objects[m][slot] for m in key]
    return clusters


def _greedy(
    objects: dict[str, dict[str, str]],
    clusters: dict[tuple[str, ...], dict[str, list[str]]],
    order: list[tuple[str, ...]],
    taken: set[str],
) -> list[Frame]:
    params = Params(objects)
    frames: list[Frame] = []
    used = set(taken)
    # twice: a cluster too small to pay for itself may pay once frames inside it exist
    for group in order + order:
        members = list(group)
        if any(f.members == members for f in frames):
            continue
        live = {
            s: vs
            for s, vs in clusters[group].items()
            if all(objects[m].get(s) == v for m, v in zip(members, vs))
        }
        if not set(live) & set(PART_SLOTS):
            continue
        name = _frame_name(members, live, used)
        # the frames inside this one will name it, in place of their objects
        inside = [f for f in frames if set(f.members) <= set(members)]
        outer = [f for f in inside if not any(set(f.members) < set(g.members) for g in inside)]
        covered = set().union(*(f.members for f in outer))
        refs = len(outer) + len(set(members) - covered)
        saving, texts, added, signs = _plan(members, live, params, len(name), refs)
        if saving <= 0 or not set(texts) & set(PART_SLOTS):
            continue
        used.add(name)
        params.commit(added, signs)
        frames.append(Frame(name, members, {**{p: "1" for p in signs}, **texts}))
        for m in members:
            for slot in texts:
                del objects[m][slot]
    for m in params.values:
        objects[m].update(params.own(m))
    return _inheritance(frames, objects)


def _plan(
    members: list[str],
    cluster: dict[str, list[str]],
    params: Params,
    name_length: int,
    refs: int | None = None,
) -> tuple[int, dict[str, str], list[tuple[str, str, str]], list[str]]:
    """The saving of a frame for `cluster` (slot -> the members' texts), its slot
    texts, the parameter slots it adds and the sign parameters it uses; `refs` is
    the number of a-kind-of entries that will name it."""
    templates: dict[str, Template] = {}
    for slot, texts in cluster.items():
        trees = [_parse(t) for t in texts]
        try:
            if any(t is None for t in trees):
                raise _Differs
            templates[slot] = _unify([t for t in trees if t is not None])
        except _Differs:
            if all(t == texts[0] for t in texts):
                templates[slot] = texts[0]
    holes: list = []
    for t in templates.values():
        _holes(t, holes)
    names, added, signs = params.plan(members, holes)
    slots = {s: _render(t, names) for s, t in templates.items()}
    before = sum(len(s) + len(t) + 4 for s in slots for t in cluster[s])
    after = sum(len(s) + len(t) + 4 for s, t in slots.items())
    refs = len(members) if refs is None else refs  # the a-kind-of entries naming it
    after += name_length + 6 + refs * (name_length + 1) + 16
    after += params.cost(added, signs)
    return before - after, slots, added, signs


def _inheritance(frames: list[Frame], objects: dict[str, dict[str, str]]) -> list[Frame]:
    """Each frame a kind of its smallest bigger frames, each object of its most
    specific ones; most general first."""
    sets = {f.name: set(f.members) for f in frames}
    ancestors: dict[str, set[str]] = {}
    for f in frames:
        bigger = [g.name for g in frames if sets[f.name] < sets[g.name]]
        f.parents = [g for g in bigger if not any(sets[h] < sets[g] for h in bigger)]
        ancestors[f.name] = set(bigger)
    for f in frames:
        if f.parents:
            f.slots["a-kind-of"] = "(" + " ".join(name_text(p) for p in f.parents) + ")"
    for m in objects:
        kinds = [f.name for f in frames if m in sets[f.name]]
        direct = [k for k in kinds if not any(k in ancestors[o] for o in kinds)]
        if direct:
            objects[m]["a-kind-of"] = "(" + " ".join(name_text(k) for k in direct) + ")"
    return sorted(frames, key=lambda f: -len(f.members))


def _frame_name(members: list[str], slots: dict[str, list[str]], used: set[str]) -> str:
    """The members' common suffix or prefix (the leg-independent part of their names,
    FL_KFE and HR_KFE -> KFE), else what the frame holds; made unique."""
    prefix = os.path.commonprefix(members)
    suffix = os.path.commonprefix([m[::-1] for m in members])[::-1]
    stem = max((prefix, suffix), key=len).strip("_-./ ")
    if len(stem) < 2 or not all(c.isalnum() or c in "_-" for c in stem):
        joint = slots.get("joint", ["common"])
        stem = joint[0] if all(j == joint[0] for j in joint) else "common"
    what = "part" if "draw" in slots or "inertial" in slots else "look"
    if what == "look" and set(slots) - {"color", "collision"}:
        what = "joint"
    base = f"{stem}_{what}"
    name, k = base, 2
    while name in used:
        name, k = f"{base}_{k}", k + 1
    return name
