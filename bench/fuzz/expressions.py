"""Random expressions and drawings over the whole language, by the kind of value they should
give: the part of the generator the mutator uses too (generators.Gen builds programs on it)."""

from __future__ import annotations

import random

from .vocabulary import (
    BAD_DRAWS,
    BIG309,
    BUILTIN_ARITY,
    DRAW_COMMANDS,
    EXTREMES,
    LIST_LITERALS,
    MAPCAR_FUNCS,
    MESH_NAMES,
    MESH_SCALES,
    NUMBER_LIKE,
    ODD_COMMANDS,
    READABLE_EXTREMES,
    SIZE_SLOTS,
    STRINGS,
    SYMBOLS,
    TYPES,
    USER_SLOTS,
)


class Expressions:
    """Random expressions and drawings. `clean` ones mostly make sense (so that many programs
    compile and reach Pinocchio); the others take wrong kinds and counts of arguments."""

    def __init__(self, rng: random.Random, clean: bool) -> None:
        self.r = rng
        self.clean = clean
        self.wrong = 0.0 if clean else rng.choice((0.03, 0.08, 0.2))
        self.names: list[str] = ["o0"]
        self.slot_names = list(SIZE_SLOTS + USER_SLOTS)
        self.budget = 1 if clean and rng.random() < 0.5 else 0  # clean: oddities it may carry
        self.refs: set[str] = set()  # clean: the k-slots the object being made reads
        self.movable: set[str] = set()  # objects made so far that are likely movable joints
        self.kslots: dict[str, set[str]] = {}  # clean: the k-slots each object defines

    # -- small helpers -------------------------------------------------------------------

    def p(self, x: float) -> bool:
        return self.r.random() < x

    def pick(self, seq):
        return self.r.choice(seq)

    def odd(self, p: float, p_clean: float = 0.1) -> bool:
        """Whether to take something odd here: with probability p in a program that takes
        wrong things; a clean program carries at most its budget of oddities (one or none)."""
        if not self.clean:
            return self.p(p)
        if self.budget and self.p(p_clean):
            self.budget -= 1
            return True
        return False

    def call(self, name: str, *args: str) -> str:
        return "(" + " ".join((name, *args)) + ")"

    def n_args(self, name: str, want: int) -> int:
        lo, hi = BUILTIN_ARITY[name]
        if self.p(self.wrong / 2):
            return self.r.randrange(0, 5)
        return max(lo, want if hi is None else min(want, hi))

    # -- literals --------------------------------------------------------------------

    def number(self, kind: str = "any") -> str:
        r = self.r
        x = r.random()
        if self.clean and not self.odd(0, 0.02) or not self.clean and x < 0.6:
            if kind == "angle":
                return str(r.choice((0, 0, 30, 45, 90, -90, 180, r.randrange(-360, 361))))
            if kind == "size":
                return r.choice(
                    ("0.1", "0.2", "0.5", "1", "2", "0.05", f"{r.uniform(0.01, 2):.3g}")
                )
            if kind == "coord":
                return r.choice(("0", "0", "0.1", "-0.2", "1", "0.5", f"{r.uniform(-1, 1):.3g}"))
            return r.choice((str(r.randrange(-10, 11)), f"{r.uniform(-5, 5):.4g}", "0.5", "2.0"))
        if self.clean:  # extreme, but still a number robosim reads
            return r.choice(READABLE_EXTREMES)
        # one number robosim cannot read stops the whole program at the reader: keep them rare
        if x < 0.9:
            return r.choice(READABLE_EXTREMES)
        if x < 0.96:
            return r.choice(NUMBER_LIKE)
        if x < 0.997:
            return str(r.randrange(10**40, 10**60))
        if x < 0.9985:
            return r.choice(EXTREMES)
        return self.huge_digits()

    def huge_digits(self) -> str:
        n = self.r.choice((309, 400, 4300, 5000, 16000, 16000, 30000))
        sign = self.pick(("", "-", "+"))
        digits = "".join(self.r.choices("0123456789", k=n)).lstrip("0") or "1"
        tail = self.pick(("", "", ".5", "e-300", ".", "e5"))
        return sign + digits + tail

    def string(self) -> str:
        if self.p(0.02):
            return '"' + "s" * self.r.choice((1000, 10000, 100000)) + '"'
        return self.pick(STRINGS)

    def datum(self, d: int) -> str:
        """Data as written inside a quote: numbers, strings, symbols, nested lists."""
        x = self.r.random()
        if d <= 0 or x < 0.5:
            return self.pick((self.number(), self.string(), self.pick(SYMBOLS), "()", "nil"))
        return "(" + " ".join(self.datum(d - 1) for _ in range(self.r.randrange(0, 4))) + ")"

    def literal(self, t: str) -> str:
        if t in ("num", "int"):
            if t == "num":
                return self.number()
            return self.pick(
                ("0", "1", "2", "3", "-1", "7") + (() if self.clean else (BIG309, "5000000000"))
            )
        if t == "str":
            return self.string()
        if t == "list":
            return self.pick(LIST_LITERALS + ("'" + self.datum(3),))
        if t == "point":
            return self.point_literal()
        if t == "bool":
            return self.pick(("t", "nil", "()"))
        if t == "sym":
            return "'" + self.pick(SYMBOLS)
        return self.literal(self.pick(TYPES[:-2]))

    def point_literal(self) -> str:
        n = 3 if self.clean or self.p(0.85) else self.r.choice((0, 1, 2, 4))
        q = "'" if self.p(0.3) else ""
        return q + "(" + " ".join(self.number("coord") for _ in range(n)) + ")"

    # -- expressions by the kind of value they should give ----------------------------------

    def expr(self, t: str, d: int) -> str:
        if d <= 0 or self.p(0.4):
            return self.literal(t)
        if self.p(self.wrong):
            t = self.pick(TYPES)
        return getattr(self, "e_" + t)(d - 1)

    def args(self, name: str, t: str, want: int, d: int) -> list[str]:
        return [self.expr(t, d) for _ in range(self.n_args(name, want))]

    def the(self, kind: str = "num") -> str:
        if self.clean:  # only numeric slots that exist: k0..k2, defined where read
            if kind not in ("num", "int"):
                return self.literal(kind)
            if self.kslots and self.p(0.3):
                obj = self.pick(sorted(self.kslots))
                return f"(the '{self.pick(sorted(self.kslots[obj]))} '{obj})"
            k = self.pick(("k0", "k1", "k2"))
            self.refs.add(k)
            return f"(the '{k})"
        slot = self.pick(self.slot_names)
        if self.p(0.05):
            slot = self.pick(("nosuch", "width1", "a-kind-of", "children", "draw", "model_point"))
        form = f"(the '{slot}"
        if self.p(0.3):
            form += f" '{self.pick(self.names + ['nosuch', 'box0'])}"
        if self.p(self.wrong / 2):
            form = self.pick(("(the", "(the " + slot, "(the 5", f"(the '{slot} 'a 'b"))
        return form + ")"

    def control(self, t: str, d: int) -> str:
        """if, cond, progn whose values are of kind t."""
        form = self.r.randrange(3)
        if form == 0:
            parts = [self.expr("bool", d), self.expr(t, d)]
            if self.p(0.7):
                parts.append(self.expr(t, d))
            return self.call("if", *parts)
        if form == 1:
            clauses = [
                f"({self.expr('bool', d)} {self.expr(t, d)})" for _ in range(self.r.randrange(0, 3))
            ]
            return self.call("cond", *clauses, f"(t {self.expr(t, d)})")
        return self.call(
            "progn", *[self.expr("any", d) for _ in range(self.r.randrange(0, 2))], self.expr(t, d)
        )

    def e_num(self, d: int) -> str:
        r = self.r
        x = r.randrange(14)
        if x == 0:
            op = self.pick(("+", "-", "*", "/"))
            return self.call(op, *self.args(op, "num", r.randrange(0, 4), d))
        if x == 1:
            op = self.pick(("float", "fix", "abs", "sqrt", "exp", "log", "sin", "cos", "1+", "1-"))
            return self.call(op, *self.args(op, "num", 1, d))
        if x == 2:
            op = self.pick(("min", "max", "rem"))
            return self.call(op, *self.args(op, "num", r.randrange(1, 4), d))
        if x == 3:
            return self.call("expt", *self.args("expt", "num", 2, d))
        if x == 4:
            return self.call("atan", *self.args("atan", "num", r.randrange(1, 3), d))
        if x == 5:
            return self.call("length", self.expr("list", d))
        if x == 6:
            op = self.pick(("car", "last", "cadr", "caddr"))
            return self.call(
                op, self.expr(self.pick(("list", "point") if not self.clean else ("point",)), d)
            )
        if x == 7:
            index = self.pick(("0", "1", "2")) if self.clean else self.expr("int", d)
            return self.call("nth", index, self.expr("point", d))
        if x == 8:
            return self.control("num", d)
        if x in (9, 10):
            return self.the()
        if x == 11:
            return self.pick(("pi", "(float pi)", "(* 2 pi)"))
        if x == 12:
            return self.call("+", self.expr("num", d), self.the())
        return self.call(self.pick(("*", "/")), self.the(), self.expr("num", d))

    def e_int(self, d: int) -> str:
        x = self.r.randrange(5)
        if x == 0:
            return self.call("fix", self.expr("num", d))
        if x == 1:
            return self.call("length", self.expr("list", d))
        if x == 2:
            return self.call("rem", *self.args("rem", "int", 2, d))
        if x == 3:
            op = self.pick(("+", "*", "-", "/", "expt"))
            return self.call(op, *self.args(op, "int", 2, d))
        return self.literal("int")

    def e_str(self, d: int) -> str:
        x = self.r.randrange(4)
        if x == 0:
            return self.call("strcat", *self.args("strcat", "str", self.r.randrange(0, 4), d))
        if x == 1:
            return self.call("car", self.call("list", self.expr("str", d)))
        if x == 2:
            return self.control("str", d)
        return self.the("str")

    def e_list(self, d: int) -> str:
        r = self.r
        x = r.randrange(10)
        if x == 0:
            return self.call("list", *[self.expr("any", d) for _ in range(r.randrange(0, 4))])
        if x == 1:
            return "'" + self.datum(min(d, 4))
        if x == 2:
            return self.call("append", *self.args("append", "list", r.randrange(0, 3), d))
        if x == 3:
            return self.call(self.pick(("reverse", "cdr")), self.expr("list", d))
        if x == 4:
            fn = self.pick(MAPCAR_FUNCS)
            n = 1 if fn in ("'sin", "'car", "'float", "'1+", "'not") and self.p(0.7) else 2
            if self.p(self.wrong):
                n = r.randrange(0, 4)
            return self.call("mapcar", fn, *[self.expr("point", d) for _ in range(n)])
        if x == 5:  # a data list: elements evaluated, names stay names
            return "(" + " ".join(self.expr("any", d) for _ in range(r.randrange(1, 4))) + ")"
        if x == 6:
            return self.control("list", d)
        if x == 7:
            return self.the("list")
        if x == 8:
            return self.call("quote", self.datum(3))
        return self.pick(("nil", "()", "'()"))

    def e_point(self, d: int) -> str:
        r = self.r
        n = 3 if not self.p(self.wrong) else r.choice((0, 1, 2, 4))
        x = r.randrange(8)
        if x == 0:
            return "(" + " ".join(self.expr("num", d) for _ in range(n)) + ")"
        if x == 1:
            return self.call("list", *[self.expr("num", d) for _ in range(n)])
        if x == 2:
            return self.call(
                "mapcar",
                self.pick(("'+", "'-", "'*", "'max")),
                self.expr("point", d),
                self.expr("point", d),
            )
        if x == 3:
            return self.call("reverse", self.expr("point", d))
        if x == 4:
            return self.call(
                "cdr",
                self.call("list", self.expr("num", d), *[self.expr("num", d) for _ in range(n)]),
            )
        if x == 5:
            return self.control("point", d)
        if x == 6:
            return self.the("point")
        return self.point_literal()

    def e_bool(self, d: int) -> str:
        r = self.r
        x = r.randrange(6)
        if x < 3:
            op = self.pick(("=", "/=", "<", ">", "<=", ">="))
            kinds = ("num", "num", "str", "any") if not self.clean else ("num",)
            return self.call(
                op, *[self.expr(self.pick(kinds), d) for _ in range(r.randrange(1, 4))]
            )
        if x == 3:
            op = self.pick(("and", "or"))
            return self.call(op, *[self.expr("bool", d) for _ in range(r.randrange(0, 3))])
        if x == 4:
            return self.call("not", self.expr("any", d))
        return self.pick(("t", "nil", "(quote t)"))

    def e_any(self, d: int) -> str:
        return self.expr(self.pick(TYPES[:-2]), d)

    def e_sym(self, d: int) -> str:
        sym = self.pick(SYMBOLS)
        return self.pick(
            (f"'{sym}", f"(quote {sym})", "'" + self.datum(2), "(quote)", "(quote a b)")
        )

    # -- drawings ------------------------------------------------------------------------

    def command(self, d: int) -> str:
        kind = self.pick(DRAW_COMMANDS)
        if self.p(self.wrong / 2):
            return self.call(
                "command",
                self.pick(ODD_COMMANDS),
                *[self.expr("any", d) for _ in range(self.r.randrange(0, 3))],
            )
        num, pt = (lambda k: self.expr_or(k, "num", d)), (lambda: self.expr_or("coord", "point", d))
        if kind == "box":
            args = [pt(), pt()]
        elif kind in ("cylinder", "cone"):
            args = [pt(), num("size"), num("size")]
        elif kind == "sphere":
            args = [pt(), num("size")]
        else:
            if self.clean:
                args = [pt() for _ in range(self.r.randrange(2, 5))]
                args.append('"c"' if len(args) > 2 and self.p(0.5) else '""')
            else:
                args = [pt() for _ in range(self.r.randrange(1, 5))]
                args.append(
                    self.pick(('""', '""', '"c"', '"C"', '"x"')) if not self.p(0.05) else ""
                )
        if self.p(self.wrong):
            # wrong counts, kinds and degenerate sizes
            x = self.r.randrange(4)
            if x == 0 and args:
                args.pop(self.r.randrange(len(args)))
            elif x == 1:
                args.append(self.expr("any", d))
            elif x == 2 and args:
                args[self.r.randrange(len(args))] = self.expr("any", d)
            else:
                args = (
                    ["'(0 0 0)", "'(0 0 0)"]
                    if kind == "box"
                    else args[:1] + ["0", "0"][: len(args) - 1]
                )
        return self.call("command", f'"{kind}"', *args)

    def expr_or(self, num_kind: str, t: str, d: int) -> str:
        """Mostly a sensible literal (so drawings often succeed), sometimes an expression."""
        if self.p(0.6):
            return (
                self.number(num_kind)
                if t == "num"
                else ("(" + " ".join(self.number("coord") for _ in range(3)) + ")")
            )
        return self.size_expr(d) if num_kind == "size" else self.expr(t, d)

    def size_expr(self, d: int) -> str:
        """An expression for a size: in a clean program one that is positive."""
        e = self.expr("num", d)
        return f"(+ 0.01 (abs {e}))" if self.clean else e

    def mesh(self) -> str:
        name = (
            self.pick(('"cube.stl"', '"tetra.obj"', '"../cube.stl"'))
            if not self.odd(1, 0.3)
            else self.pick(MESH_NAMES)
        )
        if self.p(0.7):
            scale = self.pick(MESH_SCALES[:3]) if not self.odd(1, 0.3) else self.pick(MESH_SCALES)
            return f"(mesh {name} {scale})"
        return f"(mesh {name})" if not self.p(self.wrong) else f"(mesh {name} 1 2)"

    def draw(self, d: int) -> str:
        x = self.r.random()
        if x < 0.5:
            return self.command(d)
        if x < 0.75:
            parts = [
                self.command(d) if self.p(0.85) else self.mesh()
                for _ in range(self.r.randrange(1, 5))
            ]
            return self.call("progn", *parts)
        if x < 0.85:
            return self.mesh()
        if x < 0.9 or not self.odd(1, 0.3):
            return self.call("if", self.expr("bool", d), self.command(d), self.command(d))
        return self.pick(BAD_DRAWS + (self.the(),))
