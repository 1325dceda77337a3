"""Whole programs: objects with slots of every kind, templates, includes, structural mistakes
and the stress forms (the big and the deep); and input i of seed S, generated or mutated."""

from __future__ import annotations

import random
import re

from .expressions import Expressions
from .files import REPO, Case
from .mutations import encode_oddly, mutate
from .vocabulary import (
    BAD_AMOUNTS,
    BAD_AXES,
    BAD_COLORS,
    BAD_INERTIAS,
    BAD_JOINT_TYPES,
    BAD_LIMITS,
    BAD_SLOTS,
    BIG309,
    INCLUDE_NAMES,
    JOINT_TYPES,
    ODD_NAMES,
    PRELUDE_KINDS,
    SIZE_SLOTS,
    SLOTS,
)


class Gen(Expressions):
    """Random programs over the whole language, built on Expressions."""

    # -- slots and objects ---------------------------------------------------------------

    def slot_value(self, slot: str, d: int) -> str:
        r, p = self.r, self.p
        if slot in ("model_point", "local_point", "com", "center"):
            return self.expr_or("coord", "point", d)
        if slot.startswith("rotate"):
            return self.number("angle") if p(0.7) else self.expr("num", d)
        if slot == "joint":
            jt = self.pick(JOINT_TYPES) if self.clean or p(0.8) else self.pick(BAD_JOINT_TYPES)
            self.prismatic = jt == "prismatic"
            return jt
        if slot == "axis":
            if not self.odd(0.2):
                return self.pick(("(0 0 1)", "(1 0 0)", "(0 1 0)", "(0 0 -1)", "(1 1 0)"))
            return self.pick(BAD_AXES + (self.expr("point", d),))
        if slot == "limits":
            if not self.odd(0.2):
                lo = r.choice((-180, -90, -45, 0, -1, -3.14, -0.5))
                hi = r.choice((180, 90, 45, 10, 1, 3.14, 0.15))
                return f"({lo} {hi})"
            return self.pick(BAD_LIMITS + (f"({self.expr('num', d)} {self.expr('num', d)})",))
        if slot in ("velocity", "effort", "density", "mass"):
            if not self.odd(0.15):
                return self.pick(("1", "2.5", "100", "1000", "2700", "0.1", "10"))
            return self.pick(BAD_AMOUNTS) if p(0.5) else self.expr("num", d)
        if slot == "inertia":
            if not self.odd(0.2):
                return self.pick(("(1 1 1)", "(0.1 0.2 0.25)", "(1 0 0 1 0 1)", "(1e-9 1e-9 1e-9)"))
            return self.pick(BAD_INERTIAS + (self.expr("point", d),))
        if slot == "mimic":
            other = self.pick(sorted(self.movable) or self.names)
            if not self.odd(0.3) and (self.movable or not self.clean):
                return self.pick((other, f"({other} 2 0)", f"({other} 0.5 10)", f"({other} -1)"))
            odd = f"({other} {self.number()} {self.number('angle')})"
            return self.pick(("nosuch", odd, f"({other})", "5", "nil", f"({other} 1 0 9)", '"x"'))
        if slot == "color":
            if not self.odd(0.2):
                vals = [f"{r.random():.2f}" for _ in range(r.choice((3, 3, 4)))]
                if p(0.2) and not self.clean:
                    vals = [str(r.randrange(256)) for _ in vals]
                return "(" + " ".join(vals) + ")"
            return self.pick(BAD_COLORS + (self.expr("point", d),))
        if slot == "collision":
            return "nil" if p(0.3) else self.draw(d)
        if slot == "draw":
            return self.draw(d)
        if slot in SIZE_SLOTS:
            return self.number("size") if p(0.75) else self.size_expr(d)
        return self.expr("any", d)

    def obj(
        self,
        name: str,
        kinds: list[str],
        children: list[str] | None,
        parents: list[str] | None,
        d: int,
    ) -> str:
        slots: list[str] = []
        if kinds:
            slots.append(f"(a-kind-of ({' '.join(kinds)}))")
        if children is not None:
            slots.append(f"(children ({' '.join(children)}))")
        if parents:
            slots.append(f"(parents ({' '.join(parents)}))")
        self.refs, self.prismatic = set(), False
        wanted = [s for k in kinds for s in PRELUDE_KINDS.get(k, ())]
        if not kinds and self.p(0.6):
            wanted.append("draw")
        for s in dict.fromkeys(wanted):
            if not self.p(self.wrong):
                slots.append(f"({s} {self.slot_value(s, d)})")
        for s in self.r.sample(SLOTS, self.r.randrange(0, 6)):
            if s not in wanted:
                slots.append(f"({s} {self.slot_value(s, d)})")
        if self.p(self.wrong / 4):  # malformed slots (they stop a program before evaluation)
            slots.append(self.pick(BAD_SLOTS))
        if self.clean:
            for k in sorted(self.refs):
                slots.append(f"({k} {self.number('size')})")
            if self.refs:
                self.kslots[name] = set(self.refs)
            if self.prismatic and not any(x.startswith("(limits") for x in slots):
                slots.append("(limits (0 0.1))")
        self.r.shuffle(slots)
        sep = self.pick(("\n  ", " ", "\n\t", "\r\n  "))
        return "(" + name + sep + sep.join(slots) + ")"

    def name(self, i: int) -> str:
        if self.odd(0.04, 0.1):
            return self.pick(ODD_NAMES)
        return self.pick(("o", "arm", "link_", "L")) + str(i)

    def program(self) -> tuple[str, dict[str, bytes]]:
        r = self.r
        n = r.choice((1, 2, 3, 3, 4, 5, 6, 8)) if not self.p(0.03) else r.choice((20, 60))
        if self.clean:
            n = max(n, 2)  # one object and a template would make no robot
        names: list[str] = []
        for i in range(n):
            nm = self.name(i)
            names.append(nm if nm not in names else f"o{i}")
        self.names = names
        templates = [f"t{i}" for i in range(r.choice((0, 0, 1, 2)))]
        parent = {i: r.randrange(i) for i in range(1, n)}
        if not self.clean and self.p(0.1):  # structural mistakes
            x = r.randrange(4)
            if x == 0 and n > 2:
                parent[1] = n - 1  # a cycle through the root's subtree
            elif x == 1 and n > 1:
                parent.pop(r.randrange(1, n))  # an orphan: several roots
        mode = r.choice(("children", "children", "both") + (() if self.clean else ("parents",)))
        kids: dict[int, list[str]] = {i: [] for i in range(n)}
        for c, pa in parent.items():
            kids[pa].append(names[c])
        if not self.clean and self.p(0.05):
            kids[0].append(self.pick(("ghost", "Arm1", names[-1], "o0")))
        depth = r.choice((1, 2, 3, 4))
        forms: list[str] = []
        extra: dict[str, bytes] = {}
        for k, t in enumerate(templates):
            allowed = templates if not self.clean else templates[:k]
            kinds = [self.pick(list(PRELUDE_KINDS) + allowed)] if self.p(0.7) else []
            forms.append(self.obj(t, [k for k in kinds if k != t], None, None, depth))
        for i, nm in enumerate(names):
            pool = list(PRELUDE_KINDS) + templates
            kinds = r.sample(pool, r.choice((0, 1, 1, 1, 2)))
            if not self.clean and self.p(0.02):
                kinds.append(self.pick(("nosuch", "cylinder", nm, names[0], "Box0")))
            children = kids[i] if mode in ("children", "both") else None
            if children is not None and not children and self.p(0.5) and n > 1:
                children = None
            parents = [names[parent[i]]] if i in parent and mode in ("parents", "both") else None
            forms.append(self.obj(nm, kinds, children, parents, depth))
            if (
                i > 0
                and "marker" not in kinds
                and "(joint fixed" not in forms[-1]
                and "(joint" not in "".join(f for f in forms if f.startswith("(t"))
            ):
                self.movable.add(nm)
        if self.p(0.1):
            inc = '"lib.lsp"' if self.clean else self.pick(INCLUDE_NAMES)
            forms.insert(r.randrange(len(forms) + 1), f"(include {inc})")
        if self.p(0.05):  # templates from a file of this input's own
            sub = Gen(random.Random(r.random()), clean=self.clean)
            lib = [
                sub.obj(t, r.sample(list(PRELUDE_KINDS), 1), None, None, 2) for t in ("it0", "it1")
            ]
            extra["inc0.lsp"] = "\n".join(lib).encode("utf-8")
            forms.insert(0, '(include "inc0.lsp")')
            for k in range(1, len(forms)):
                m = re.match(r"\((?:o|arm|link_|L)\d+", forms[k])
                if m and "(a-kind-of" not in forms[k] and self.p(0.5):
                    forms[k] = f"{m.group()} (a-kind-of (it{r.randrange(2)})){forms[k][m.end() :]}"
        if not self.clean and self.p(0.05):
            forms.insert(
                r.randrange(len(forms) + 1),
                self.pick(("5", '"top"', "()", "((a) (b))", "'x", "(include)", "x")),
            )
        if self.p(0.2):
            forms.insert(
                0, self.pick(("; a generated robot", ";; \u81c2 caf\u00e9", "; (((")) + "\n"
            )
        if self.p(0.03):
            stress = self.stress(names[0])
            forms.extend(stress)
        sep = self.pick(("\n", "\n\n", " ", "\r\n", "\n\f\n"))
        return sep.join(forms) + self.pick(("\n", "", "\n; end")), extra

    # -- stress: the big and the deep ----------------------------------------------------

    def deep(self, d: int) -> str:
        """An expression nested d levels deep that gives a number."""
        x = self.r.randrange(4)
        if x == 0:
            return "(+ 1 " * d + "0" + ")" * d
        if x == 1:
            return "(1+ " * d + "0" + ")" * d
        if x == 2:
            return "(car (list " * d + "1" + "))" * d
        return "(if t " * d + "1" + " 0)" * d

    def stress(self, root: str) -> list[str]:
        """Objects that stress one thing, hung under `root` or standing alone."""
        D = self.r.choice((100, 500, 999, 1000, 1001, 1200, 2000, 5000))
        x = self.r.randrange(12)
        if x < 4:
            return self.stress_deep(root, D, x)
        kinds = (
            self.stress_slot_chain,
            self.stress_object_chain,
            self.stress_doublings,
            self.stress_undefined,
            self.stress_huge,
            self.stress_links,
            self.stress_long,
            self.stress_wide,
        )
        return kinds[x - 4](root)

    def stress_deep(self, root: str, D: int, x: int) -> list[str]:
        """Deep expressions used by placement (x 0), deep data printed in an error (1 to 3)."""
        if x == 0:
            return [f"(deep (parents ({root})) (model_point (list 0 0 {self.deep(D)})))"]
        if x == 1:
            data = "(" * D + "1" + ")" * D
            return [f"(deep (parents ({root})) (s0 {data}) (model_point (the 's0)))"]
        if x == 2:
            return [f"(deep (parents ({root})) (s0 {chr(39) * D}x) (rotatex (the 's0)))"]
        data = "'" + "(" * D + "1" + ")" * D
        return [f"(deep (parents ({root})) (s0 {data}) (local_point (the 's0)))"]

    def stress_slot_chain(self, root: str) -> list[str]:
        """A chain of slots in one object."""
        r = self.r
        n = r.choice((300, 1000, 1500))
        body = r.choice(("(list (the 's{}))", "(+ 1 (the 's{}))", "(the 's{})"))
        slots = ["(s0 1)"] + [f"(s{k} {body.format(k - 1)})" for k in range(1, n)]
        use = r.choice(
            (
                f"(model_point (list 0 0 (the 's{n - 1})))",
                f"(rotatex (the 's{n - 1}))",
                f'(draw (command "sphere" (the \'s{n - 1}) 1))',
            )
        )
        return [f"(chain (parents ({root})) {' '.join(slots)} {use})"]

    def stress_object_chain(self, root: str) -> list[str]:
        """A chain of (the 'x 'prev) between objects."""
        n = self.r.choice((50, 300, 1000, 1200))
        out = [f"(c0 (parents ({root})) (x 1) (a-kind-of (cyl)) (radius 0.1) (depth 0.1))"]
        for k in range(1, n):
            out.append(
                f"(c{k} (parents (c{k - 1})) (a-kind-of (cyl)) (radius 0.1) (depth 0.1) "
                f"(x (+ 1 (the 'x 'c{k - 1}))) (model_point (list 0 0 (the 'x))))"
            )
        return out

    def stress_doublings(self, root: str) -> list[str]:
        """A slot that doubles the one before it, n times."""
        r = self.r
        n = r.choice((20, 25, 30, 40))
        op, seed = r.choice((("append", "(1 2)"), ("list", "(1 2)"), ("strcat", '"ab"')))
        slots = [f"(d0 {seed})"] + [
            f"(d{k} ({op} (the 'd{k - 1}) (the 'd{k - 1})))" for k in range(1, n + 1)
        ]
        use = r.choice(
            (
                f"(rotatex (the 'd{n}))",
                f"(model_point (the 'd{n}))",
                f"(s0 (length (the 'd{n})))",
                f"(color (the 'd{n}))",
            )
        )
        return [f"(dbl (parents ({root})) {' '.join(slots)} {use})"]

    def stress_undefined(self, root: str) -> list[str]:
        """Many undefined names."""
        r = self.r
        n = r.choice((100, 1000, 3000))
        ghosts = " ".join(f"g{k}x" for k in range(n))
        missing = " ".join(f"(the 'q{k})" for k in range(n))
        return [
            r.choice(
                (
                    f"(many (parents ({root})) (children ({ghosts})))",
                    f"(many (a-kind-of ({ghosts})))",
                    f"(many (parents ({root})) (s0 (list {missing})))",
                )
            )
        ]

    def stress_huge(self, root: str) -> list[str]:
        """Huge numbers in every place."""
        big, big3 = self.huge_digits(), f"(list {BIG309} 0 0)"
        return [
            self.r.choice(
                (
                    f"(big (parents ({root})) (rotatex {big}))",
                    f"(big (parents ({root})) (model_point ({big} 0 0)))",
                    f"(big (parents ({root})) (model_point (mapcar '+ {big3} {big3})))",
                    f"(big (parents ({root})) (s0 (* {big} {big})))",
                )
            )
        ]

    def stress_links(self, root: str) -> list[str]:
        """Many links."""
        n = self.r.choice((300, 1000, 3000))
        out = [f"(m0 (parents ({root})) (a-kind-of (cyl)) (radius 0.05) (depth 0.2))"]
        out += [
            f"(m{k} (parents (m{k - 1})) (a-kind-of (cyl)) (radius 0.05) (depth 0.2) "
            f"(model_point (0 0 0.2)) (rotatez 10))"
            for k in range(1, n)
        ]
        return out

    def stress_long(self, root: str) -> list[str]:
        """Long strings and names."""
        r = self.r
        n = r.choice((1000, 10000, 100000))
        return [
            f'(long (parents ({root})) (s0 (strcat "{"a" * n}" "b")) (rotatex (the \'s0)))',
            f"({'n' * n} (parents ({root})))",
        ][r.randrange(2) :]

    def stress_wide(self, root: str) -> list[str]:
        """A wide list printed in an error."""
        n = self.r.choice((1000, 20000))
        return [f"(wide (parents ({root})) (model_point (list {' '.join(['1'] * n)})))"]


# ============================================================================ inputs


def seed_programs() -> list[tuple[str, bytes]]:
    """robots/*.lsp and the prelude, for mutation."""
    out = [(f"robots/{p.name}", p.read_bytes()) for p in sorted((REPO / "robots").glob("*.lsp"))]
    prelude = REPO / "robosim_cli" / "language" / "prelude.lsp"
    if prelude.is_file():
        out.append(("prelude.lsp", prelude.read_bytes()))
    return out


def make_case(seed: int, i: int, seeds: list[tuple[str, bytes]]) -> Case:
    rng = random.Random(f"{seed}:{i}")
    x = rng.random()
    if x < 0.5 or not seeds:
        g = Gen(rng, clean=rng.random() < 0.4)
        text, extra = g.program()
        data = text.encode("utf-8")
        origin = "generated" + ("" if "(deep " not in text and len(data) < 20000 else " (stress)")
        if rng.random() < 0.03:
            data, origin = encode_oddly(rng, data), origin + " (odd encoding)"
        return Case(data, extra, origin)
    if x < 0.8:
        name, data = rng.choice(seeds)
        origin = f"mutated {name}"
    else:
        text, _ = Gen(rng, clean=rng.random() < 0.5).program()
        data, origin = text.encode("utf-8"), "mutated generated"
    donor = rng.choice(seeds)[1] if seeds else data
    return Case(mutate(rng, data, donor), {}, origin)
