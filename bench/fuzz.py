#!/usr/bin/env python3
"""Fuzzer of `robosim compile` and `robosim check`: generated and mutated programs.

    python bench/fuzz.py [--n 100000] [--seed 0] [--timeout 5] [--workers K] [--keep DIR]
                         [--robosim DIR] [--clock cpu|wall] [--shrink-time 900]
                         [--shrink-tests 3000] [--memory-mb 4096] [--no-geometry]

Inputs. Input i of seed S is made from `random.Random(f"{S}:{i}")` alone, so a seed gives the
same inputs whatever the number of workers. About half come from a grammar-based generator over
the whole language (objects, slots, a-kind-of, children/parents, placement, joints, physics,
colours, `draw`/`collision` with every drawing command and `mesh`, every built-in function and
special form with arguments of every kind: small and extreme numbers, 309- and 16,000-digit
integers, strings, symbols, nil, nested and quoted data; includes; odd object names; deep
nesting, long `(the ...)` chains, doublings, many undefined names; non-UTF-8 bytes). The rest
are byte- and token-level mutations of robots/*.lsp, the prelude and generated programs. The
mesh and include files the programs name (a valid STL, a one-triangle STL, garbage named .stl
and .glb, ...) are written beside the program, and one folder up for "../" names.

Runs. Each input runs in-process through click's CliRunner in a pool of worker processes (one
per core): `compile FILE -o OUT`, the written URDF through Pinocchio, then `check FILE`. Each
command has the time limit (--timeout), counted in the worker's CPU time by default (--clock
cpu: other work on a shared machine does not make a run slow; 4x the limit of wall time stops it
too); a worker past it has its Python stack dumped (faulthandler on SIGUSR1, which names where
it hung), is killed and replaced. The Pinocchio load has 12 limits (its time is not robosim's)
and loads geometry only for URDFs of up to 300 links (it is quadratic beyond). Workers run
with ROBOSIM_DEBUG=1 (so robosim's own "internal error" net prints the traceback) and an
address-space limit (--memory-mb), so a runaway allocation is a MemoryError, not the machine's
memory.

Classes, per run:
  traceback    result.exception is set and is not SystemExit (CliRunner catches exceptions
               itself), "internal error" on stderr, exit status 3 (or any status but 0/1/2), or
               a worker killed by a signal; distinct by exception type + innermost robosim frame
  hang/slow    over the time limit; distinct by command + the robosim function it was in
  no location  exit 1, but the first error line (warnings before it are skipped) starts with
               neither `FILE:LINE:COL: error:` nor `FILE: error:`; distinct by message shape
  pinocchio    compile exited 0 but Pinocchio refused the URDF (`buildModelFromXML`, then the
               visual and collision geometry unless --no-geometry); distinct by message
  ok           everything else (a located error is ok)
Counted too, not failures: exit-0 URDFs that are wrong whether or not Pinocchio takes them
(not well-formed XML, inf/nan, a zero axis, a primitive of zero size, a mass or inertia that is
not positive, two links or joints of one name); errors placed in the prelude with nothing in the
program; check and compile disagreeing on one input; runs that print Python warnings; Pinocchio
loads over their own limit.

Reproducers. At the end the smallest input of each distinct failure is shrunk (top-level forms,
list nodes and tokens deleted, lists replaced by a part of themselves, long atoms halved, bytes
deleted) while it keeps its class and key, within --shrink-time seconds in all. `--keep DIR`
saves every failure: the shrunk and the original program, the files they name, and info.txt
(the command, what happened, the traceback). The summary table ends the run; exit status 1 when
any failure class is non-zero.

The robosim imported is the one under --robosim DIR (default: this repository). While others
edit the working tree, fuzz a snapshot: `git archive HEAD | tar -x -C /tmp/snap`, --robosim
/tmp/snap.
"""

from __future__ import annotations

import argparse
import faulthandler
import itertools
import multiprocessing as mp
import os
import random
import re
import resource
import shutil
import signal
import struct
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from multiprocessing.connection import wait as wait_for
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))  # see bench/common.py
from common import print_summary, row  # noqa: E402

PROGRAM = "fuzz.lsp"  # the program's name in its folder
PRELUDE = REPO / "robosim_cli" / "language" / "prelude.lsp"  # the worker's, once it imports
FAILURES = ("traceback", "hang", "noloc", "pinocchio")
INFO = ("suspect", "prelude", "disagree", "pywarn", "pinslow")
CLASS_TITLES = {
    "traceback": "tracebacks",
    "hang": "hangs/slow",
    "noloc": "errors without a location",
    "pinocchio": "Pinocchio-refused exit-0 URDFs",
    "suspect": "exit-0 URDFs that are wrong, Pinocchio or not",
    "prelude": "errors placed in the prelude, nothing in the program",
    "disagree": "check and compile disagree",
    "pywarn": "runs with Python warnings on stderr",
    "pinslow": "Pinocchio loads over their limit (Pinocchio's time)",
}
PINOCCHIO_LIMIT = 12  # the Pinocchio load's limit, in time limits: its time is not robosim's
GEOMETRY_LINKS = 300  # Pinocchio's geometry loading is slow beyond some hundred links
BACKSTOP = 4  # with --clock cpu, a run is also stopped after this many limits of wall time

# ============================================================================ vocabulary

# fmt: off
# name:min:max of every built-in and special form (* for any number), as the README has them
BUILTIN_ARITY = {
    name: (int(lo), None if hi == "*" else int(hi))
    for name, lo, hi in (spec.split(":") for spec in """
        list:0:* car:1:1 cdr:1:1 cadr:1:1 caddr:1:1 nth:2:2 last:1:1 length:1:1 append:0:*
        reverse:1:1 mapcar:2:* +:0:* -:0:* *:0:* /:0:* float:1:1 fix:1:1 abs:1:1 min:1:*
        max:1:* rem:1:* sqrt:1:1 expt:2:2 exp:1:1 log:1:1 sin:1:1 cos:1:1 atan:1:2 1+:1:1
        1-:1:1 =:1:* /=:1:* <:1:* >:1:* <=:1:* >=:1:* and:0:* or:0:* not:1:1 if:2:3 cond:0:*
        progn:0:* strcat:0:* the:1:2 quote:1:1""".split())
}
PRELUDE_KINDS = {  # prelude frame -> the slots it reads
    "basedraw": (), "box0": ("width", "length", "height"), "cyl": ("radius", "depth"),
    "rect": ("center", "width", "height"), "sphere0": ("radius",),
    "cone0": ("radius", "depth"), "marker": (),
}
SIZE_SLOTS = ("width", "length", "height", "radius", "depth")
USER_SLOTS = ("s0", "s1", "s2", "tip", "half")
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")
BAD_JOINT_TYPES = ("floating", "planar", "hinge", '"revolute"', "5", "nil", "()", "(revolute)")
ODD_NAMES = tuple(
    "world world_ world_to_robot world_to_world ../x ../../escaped a/b ./a a\x01b a\x7fb "
    "bell\x07 esc\x1b[31m a\x00b \u81c2 caf\u00e9 - + 1+ nil t pi quote include the "
    "basedraw box0 marker . .. a&b a<b> con base_link _ a:b".split()
) + ("x" * 300, "y" * 5000)
SYMBOLS = tuple(
    "a foo x nil t pi quote the command mesh include world revolute box0 + 1+ |a| a.b "
    "\u00f1 \u03b1 width".split()
)
STRINGS = ('""', '"abc"', '"box"', '"c"', '"C"', '"\\""', '"\\\\"', '"a\\nb"', '"\\t"',
           '"\\q"', '"\u00e9\u81c2"', '"a\x00b"', '"line"', '"sphere"', '"1"', '" "')
NUMBER_LIKE = tuple(
    "1+ 1- 1e 1e+ 1.2.3 --1 +-1 . -. +. 1e5.5 0x1F nan inf -inf NaN 1_000 "
    "\u0661\u0662\u0663 \uff11\uff12 1/2 1,5 + - 1. -0. 00 007".split()
)
BIG309 = "1" + "0" * 308  # larger than any double
EXTREMES = tuple(
    "1e308 -1e308 1.7976931348623157e308 1.7e308 1e309 -1e309 1e-320 5e-324 -5e-324 4.9e-324 "
    "1e-310 2e-16 1e-20 1e39 1e155 -1e155 1e200 1e-160 9007199254740993 18446744073709551616 "
    "10000000000000001 0 -0 0.0 -0.0 1e999 1e-999 123456789012345678901234567890 .5 -.5 +3 "
    "1E5 +.5e+3 3. 1e0".split()
) + (BIG309, "-" + BIG309, "9" * 308)
READABLE_EXTREMES = tuple(x for x in EXTREMES if abs(float(x)) <= sys.float_info.max)
DRAW_COMMANDS = ("box", "cylinder", "sphere", "cone", "line")
ODD_COMMANDS = ('"_box"', '"BOX"', '"_line"', '"torus"', '""', '"_"', "5", "nil", "'box", "box")
MESH_NAMES = tuple(
    '"cube.stl" "cube.stl" "tri.stl" "garbage.stl" "garbage.glb" "fake.glb" "empty.stl" '
    '"tetra.obj" "ascii.stl" "missing.stl" "../cube.stl" "sub/../cube.stl" "a\x00b.stl" '
    '"cube" "cube.STL" "" "/" "." "cube.stl/" ".." "lib.lsp" "notes.txt" 5 nil'.split()
) + ('"' + "m" * 300 + '.stl"',)
MESH_SCALES = ("0.001", "1", "0.5", "1e-20", "1e300", "5e-324", "(1 2 3)", "(1 0 1)", "-1",
               "0", '"x"', "(1 2)", "'(0.1 0.1 0.1)", "(list 1 1 1)", "1e308")
INCLUDE_NAMES = tuple(
    '"lib.lsp" "missing.lsp" "self.lsp" "bad.lsp" "nonutf8.lsp" "loop_a.lsp" "cube.stl" '
    '"../lib.lsp" "a\x00b.lsp" "" "." "sub/../lib.lsp" 5 lib'.split()
) + ('"' + "i" * 300 + '.lsp"', '"lib.lsp" "lib.lsp"', "", f'"{PROGRAM}"')
MAPCAR_FUNCS = tuple("'+ '- '* '/ 'sin 'car 'list 'float 'strcat '1+ 'max 'not 'nosuch 'the "
                     "'quote 'if + 'expt '= '<".split())
LIST_LITERALS = ("()", "nil", "'(1 2 3)", "(1 2 3)", "'(a b c)", "'(1 (2 3) \"x\")", "'()",
                 "(list)")
BAD_DRAWS = ("nil", "5", '"box"', "(list (command \"sphere\" '(0 0 0) 1))", "(progn)",
             "(command)", "(progn 5)")
BAD_AXES = ("(0 0 0)", "(1e200 0 0)", "(1e-320 0 0)", "(1e308 1e308 0)", "(0 0)", "(1 0 0 0)", "x")
BAD_LIMITS = ("(90 -90)", "(0 0)", "(1)", "(1 2 3)", "(-1e308 1e308)", "nil")
BAD_AMOUNTS = ("0", "-1", "1e308", "5e-324", "1e-320", '"x"', "nil")  # velocity ... mass
BAD_INERTIAS = ("(1.7e308 1.7e308 1.7e308)", "(1 1 5)", "(0 0 0)", "(-1 1 1)",
                "(2e-16 3e-16 4e-16)", "(1 2)", "(1 5 0 1 0 1)", "(1e308 0 0 1e308 0 1e308)")
BAD_COLORS = ("(300 0 0)", "(-1 0 0)", "(1 1)", "(1 1 1 1 1)", '("red" 0 0)', "red", "nil")
BAD_SLOTS = ("(width1)", "(width 1 2)", "((x) 1)", '("s" 1)', "5", "(a-kind-of box0)",
             '(a-kind-of ("x"))', "(children (1 2))", "(parents nosuch)", "()", "(draw)",
             "(children)")
SLOTS = ("model_point", "local_point", "rotatex", "rotatey", "rotatez", "joint", "axis",
         "limits", "velocity", "effort", "mimic", "density", "mass", "inertia", "com", "color",
         "collision", "draw", *SIZE_SLOTS, *USER_SLOTS)
# for mutations
WRAPS = (("(list ", ")"), ("'", ""), ("(progn ", " 1)"), ("(+ ", " 1)"), ("(the ", ")"),
         ("(quote ", ")"), ("(", ")"), ("(car ", ")"))
INTERESTING_TOKENS = (
    "(", ")", "'", '"', ";", "\\", "nil", "t", "pi", "()", "(the 'width)", "(the 'x 'nosuch)",
    "1e308", "-1e308", "5e-324", "1e-320", BIG309, "0", "-0", "1e39", "1e155", "1e200", '""',
    '"c"', "(command \"box\" '(0 0 0) '(1 1 1))", '(mesh "tri.stl")', '(mesh "garbage.stl" 1)',
    '(mesh "garbage.glb")', '(include "self.lsp")', "world_to_robot", "world_", "../x",
    "a\x00b", "a\x01b", '(= 1 "a")', "(mapcar 'sin '(1 2) '(3 4))", "(progn)", "(cond)",
    "'(1 2 3)", "(list 1 2 3)", "(1 2 3)", "(0 0 0)", "a-kind-of", "children", "parents",
    "(joint fixed)", "(mimic arm1)", "(axis (0 0 0))", "(limits (1 -1))",
) + NUMBER_LIKE[:10] + tuple(BUILTIN_ARITY)
INTERESTING_BYTES = (b"\x00", b"\xff", b"\xfe", b"\xc3\x28", b"\xe2\x82", b"\x80", b"\r", b"\t",
                     b"\x0b", b"\x0c", b"\x1c", b"\x85", b"\xc2\xa0", b"\xef\xbb\xbf", b"\\",
                     b'"', b"'", b"(", b")", b";", b"e", b"9" * 20)
# fmt: on
TYPES = ("num", "int", "str", "list", "point", "bool", "any", "sym")


# ============================================================================ files


def _stl(triangles) -> bytes:
    out = bytearray(b"robosim fuzz".ljust(80, b"\0"))
    out += struct.pack("<I", len(triangles))
    for tri in triangles:
        out += struct.pack("<3f", 0.0, 0.0, 0.0)
        for v in tri:
            out += struct.pack("<3f", *v)
        out += b"\0\0"
    return bytes(out)


def _cube(s: float = 0.1):
    v = [((i & 1) * s, (i >> 1 & 1) * s, (i >> 2 & 1) * s) for i in range(8)]
    faces = "023 031 457 476 015 054 267 273 046 062 137 175".split()  # outward, two a side
    return [tuple(v[int(i)] for i in f) for f in faces]


def _assets() -> tuple[dict[str, bytes], dict[str, bytes]]:
    """The files programs name: beside the program, and one folder up."""
    junk = random.Random(1234)
    garbage = bytes(junk.randrange(256) for _ in range(700))
    here = {
        "cube.stl": _stl(_cube()),
        "tri.stl": _stl([((0, 0, 0), (1, 0, 0), (0, 1, 0))]),
        "garbage.stl": garbage,
        "garbage.glb": garbage[::-1],
        "fake.glb": b"glTF\x02\x00\x00\x00" + garbage[:100],
        "empty.stl": b"",
        "ascii.stl": b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        b"vertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
        "tetra.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        "notes.txt": b"not a mesh\n",
        "lib.lsp": b"; templates for includers\n"
        b"(fz_tpl (a-kind-of (cyl)) (radius 0.1) (depth 0.5))\n"
        b"(fz_box (a-kind-of (box0)) (width 0.2) (length 0.3) (height 0.1))\n",
        "self.lsp": b'(include "self.lsp")\n(fz_self (width 1))\n',
        "bad.lsp": b"(fz_bad (width 1)\n",
        "nonutf8.lsp": b"; caf\xe9\n(fz_nu (width 1))\n",
        "loop_a.lsp": b'(include "loop_b.lsp")\n',
        "loop_b.lsp": b'(include "loop_a.lsp")\n',
    }
    up = {"cube.stl": here["cube.stl"], "lib.lsp": b"(fz_up (a-kind-of (sphere0)) (radius 0.1))\n"}
    return here, up


ASSETS, PARENT_ASSETS = _assets()


@dataclass
class Case:
    program: bytes
    files: dict[str, bytes] = field(default_factory=dict)  # per-input files beside it
    origin: str = "gen"


# ============================================================================ generator


class Gen:
    """Random programs over the whole language. `clean` programs mostly make sense (so that
    many compile and reach Pinocchio); the others take wrong kinds and counts of arguments."""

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
        r = self.r
        D = r.choice((100, 500, 999, 1000, 1001, 1200, 2000, 5000))
        x = r.randrange(12)
        if x == 0:  # deep expressions used by placement
            return [f"(deep (parents ({root})) (model_point (list 0 0 {self.deep(D)})))"]
        if x == 1:  # deep data, printed in an error
            data = "(" * D + "1" + ")" * D
            return [f"(deep (parents ({root})) (s0 {data}) (model_point (the 's0)))"]
        if x == 2:
            return [f"(deep (parents ({root})) (s0 {chr(39) * D}x) (rotatex (the 's0)))"]
        if x == 3:
            data = "'" + "(" * D + "1" + ")" * D
            return [f"(deep (parents ({root})) (s0 {data}) (local_point (the 's0)))"]
        if x == 4:  # a chain of slots in one object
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
        if x == 5:  # a chain of (the 'x 'prev) between objects
            n = r.choice((50, 300, 1000, 1200))
            out = [f"(c0 (parents ({root})) (x 1) (a-kind-of (cyl)) (radius 0.1) (depth 0.1))"]
            for k in range(1, n):
                out.append(
                    f"(c{k} (parents (c{k - 1})) (a-kind-of (cyl)) (radius 0.1) (depth 0.1) "
                    f"(x (+ 1 (the 'x 'c{k - 1}))) (model_point (list 0 0 (the 'x))))"
                )
            return out
        if x == 6:  # doublings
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
        if x == 7:  # many undefined names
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
        if x == 8:  # huge numbers in every place
            big, big3 = self.huge_digits(), f"(list {BIG309} 0 0)"
            return [
                r.choice(
                    (
                        f"(big (parents ({root})) (rotatex {big}))",
                        f"(big (parents ({root})) (model_point ({big} 0 0)))",
                        f"(big (parents ({root})) (model_point (mapcar '+ {big3} {big3})))",
                        f"(big (parents ({root})) (s0 (* {big} {big})))",
                    )
                )
            ]
        if x == 9:  # many links
            n = r.choice((300, 1000, 3000))
            out = [f"(m0 (parents ({root})) (a-kind-of (cyl)) (radius 0.05) (depth 0.2))"]
            out += [
                f"(m{k} (parents (m{k - 1})) (a-kind-of (cyl)) (radius 0.05) (depth 0.2) "
                f"(model_point (0 0 0.2)) (rotatez 10))"
                for k in range(1, n)
            ]
            return out
        if x == 10:  # long strings and names
            n = r.choice((1000, 10000, 100000))
            return [
                f'(long (parents ({root})) (s0 (strcat "{"a" * n}" "b")) (rotatex (the \'s0)))',
                f"({'n' * n} (parents ({root})))",
            ][r.randrange(2) :]
        n = r.choice((1000, 20000))  # a wide list printed in an error
        return [f"(wide (parents ({root})) (model_point (list {' '.join(['1'] * n)})))"]


# ============================================================================ mutator

TOKEN_RE = re.compile(r"""\s+|;[^\n\r]*|"(?:\\.|[^"\\])*"?|[()']|[^\s()'";]+""", re.S)


def tokens(text: str) -> list[str]:
    """Lossless tokens of a latin-1 view of the bytes (whitespace and comments kept)."""
    return TOKEN_RE.findall(text)


def atom_indices(toks: list[str]) -> list[int]:
    return [i for i, t in enumerate(toks) if not t.isspace() and t not in "()'" and t[0] != ";"]


def form_spans(toks: list[str]) -> list[tuple[int, int]]:
    """[start, end) token spans of every balanced (...) form."""
    spans, stack = [], []
    for i, t in enumerate(toks):
        if t == "(":
            stack.append(i)
        elif t == ")" and stack:
            spans.append((stack.pop(), i + 1))
    return spans


def _latin(s: str) -> str:
    """Text as the latin-1 view of its UTF-8 bytes, the form mutations work on."""
    return s.encode("utf-8").decode("latin-1")


def mutate(rng: random.Random, data: bytes, donor: bytes) -> bytes:
    """1 to 8 byte- and token-level mutations; `donor` lends forms for crossover."""
    text = data.decode("latin-1")
    for _ in range(min(8, 1 + int(rng.expovariate(0.6)))):
        toks = tokens(text)
        atoms = atom_indices(toks)
        spans = form_spans(toks)
        op = rng.randrange(16)
        if op == 0 and atoms:  # replace an atom
            toks[rng.choice(atoms)] = _latin(rng.choice(INTERESTING_TOKENS))
        elif op == 1 and toks:  # delete a token
            del toks[rng.randrange(len(toks))]
        elif op == 2 and toks:  # duplicate a token
            i = rng.randrange(len(toks))
            toks.insert(i, toks[i])
        elif op == 3 and len(atoms) > 1:  # swap two atoms
            i, j = rng.sample(atoms, 2)
            toks[i], toks[j] = toks[j], toks[i]
        elif op == 4 and spans:  # delete a form
            s, e = rng.choice(spans)
            del toks[s:e]
        elif op == 5 and spans:  # duplicate a form
            s, e = rng.choice(spans)
            toks[e:e] = [" "] + toks[s:e]
        elif op == 6 and spans:  # copy a form of the donor (or itself) somewhere
            dt = tokens(donor.decode("latin-1"))
            ds = form_spans(dt) or spans
            s, e = rng.choice(ds)
            part = (dt if form_spans(dt) else toks)[s:e]
            i = rng.randrange(len(toks) + 1)
            toks[i:i] = [" "] + part + [" "]
        elif op == 7 and spans:  # wrap a form
            s, e = rng.choice(spans)
            head, tail = rng.choice(WRAPS)
            n = 1 if rng.random() < 0.9 else rng.choice((100, 1000))
            toks[s:e] = [head * n] + toks[s:e] + [tail * n]
        elif op == 8 and spans:  # replace a form by a generated expression
            s, e = rng.choice(spans)
            g = Gen(rng, clean=False)
            toks[s:e] = [_latin(g.expr(rng.choice(TYPES), 3))]
        elif op == 9 and atoms:  # an extreme number
            nums = [i for i in atoms if re.match(r"[-+]?\.?\d", toks[i])] or atoms
            toks[rng.choice(nums)] = (
                rng.choice(EXTREMES) if rng.random() < 0.9 else Gen(rng, False).huge_digits()
            )
        elif op == 10:  # insert an interesting token
            toks.insert(
                rng.randrange(len(toks) + 1), " " + _latin(rng.choice(INTERESTING_TOKENS)) + " "
            )
        else:  # byte level
            b = bytearray("".join(toks).encode("latin-1"))
            k = rng.randrange(6)
            if k == 0 and b:
                i = rng.randrange(len(b))
                b[i] ^= 1 << rng.randrange(8)
            elif k == 1:
                b[rng.randrange(len(b) + 1) : 0] = bytes([rng.randrange(256)])
            elif k == 2 and b:
                i = rng.randrange(len(b))
                del b[i : i + rng.randrange(1, 16)]
            elif k == 3:
                i = rng.randrange(len(b) + 1)
                b[i:i] = rng.choice(INTERESTING_BYTES)
            elif k == 4 and b:
                del b[rng.randrange(len(b)) :]
            elif b:
                i = rng.randrange(len(b))
                b[i:i] = b[i : i + rng.randrange(1, 64)]
            text = b.decode("latin-1")
            continue
        text = "".join(toks)
    return text.encode("latin-1")


def encode_oddly(rng: random.Random, data: bytes) -> bytes:
    """A program that is not (only) UTF-8, or UTF-8 with odd line ends."""
    x = rng.randrange(7)
    if x == 0:
        i = rng.randrange(len(data) + 1)
        return data[:i] + rng.choice((b"\xff", b"\xc3\x28", b"\x80", b"\xed\xa0\x80")) + data[i:]
    if x == 1:
        return b"\xef\xbb\xbf" + data
    if x == 2:
        return data.decode("utf-8", "replace").encode("utf-16")
    if x == 3:
        return data.decode("utf-8", "replace").encode("latin-1", "replace")
    if x == 4:
        return data.replace(b"\n", b"\r")
    if x == 5:
        return b"; caf\xe9 latin-1 comment\n" + data
    return data + b'\n(fz_e (s0 "caf\xe9"))'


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


# ============================================================================ the worker

HEADLINE_SKIP = re.compile(r"^(?:\S.*?: )?(?:warning|note): |^\S.*?:\d+: \w*Warning: ")
LOCATED = re.compile(r"^\S.*?:\d+:\d+: error: |^\S.*?: error: ")
PYWARNING = re.compile(r"^\S.*?:\d+: \w*Warning: ", re.M)
INTERNAL = re.compile(r"^(?:\S+: )?internal error:? *(.*)", re.M)


def urdf_suspects(text: str) -> list[tuple[str, str]]:
    """What is wrong in a URDF that Pinocchio may still take: (what, where) pairs."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        return [("XML that is not well-formed", str(exc))]
    found: dict[str, str] = {}

    def nums(v: str | None) -> list[float]:
        try:
            return [float(x) for x in (v or "").split()]
        except ValueError:
            return []

    names: dict[tuple[str, str], int] = {}
    for el in root.iter():
        if el.tag in ("link", "joint") and el.get("name") is not None:
            k = (el.tag, el.get("name"))
            names[k] = names.get(k, 0) + 1
            if names[k] == 2:
                found.setdefault(f"two {el.tag}s of one name", el.get("name"))
        for attr, value in el.attrib.items():
            if re.search(r"\b(?:inf|nan)\b", value, re.I):
                found.setdefault("a non-finite number", f"<{el.tag} {attr}={value!r}>")
        v = nums(el.get("xyz")) if el.tag == "axis" else []
        if len(v) == 3 and not any(v):
            found.setdefault("a zero axis", f"<axis xyz={el.get('xyz')!r}>")
        sizes = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",)}
        for attr in sizes.get(el.tag, ()):
            if any(x <= 0 for x in nums(el.get(attr))):
                found.setdefault(
                    "a primitive of zero or negative size", f"<{el.tag} {attr}={el.get(attr)!r}>"
                )
        if el.tag == "mass" and any(x <= 0 for x in nums(el.get("value"))):
            found.setdefault("a mass that is not positive", f"<mass value={el.get('value')!r}>")
        if el.tag == "inertia" and any(
            x <= 0 for a in ("ixx", "iyy", "izz") for x in nums(el.get(a))
        ):
            found.setdefault("an inertia that is not positive", str(el.attrib))
    return list(found.items())


def normalise(message: str, case_dir: str = "") -> str:
    """A message's shape: paths, quoted names and numbers replaced, so runs that differ only
    in those count as one distinct failure."""
    m = message.splitlines()[0] if message.strip() else "(empty)"
    if case_dir:
        m = m.replace(case_dir + os.sep, "").replace(case_dir, "")
    m = re.sub(r"'[^']*'|\"[^\"]*\"", "'X'", m)
    m = re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "N", m)
    m = re.sub(r"/\S+", "PATH", m)
    return m[:100]


def shape(message: str) -> str:
    """A message up to its first detail: 'no robot found', "'X' expects numbers", ..."""
    return re.split(r": | \(|; |, got | got ", message)[0]


def error_headline(stderr: str) -> str:
    for line in stderr.splitlines():
        if line.startswith("  ") or not line.strip() or HEADLINE_SKIP.match(line):
            continue
        return line
    return ""


def where_in_robosim(frames: list[tuple[str, int, str]], exc_type: str) -> str:
    """The innermost robosim frame of a traceback's (file, line, function) frames, outermost
    first; for a RecursionError, where the limit struck is arbitrary: the robosim function
    that recurses most."""

    def name(f, with_line: bool = True) -> str:
        k = f[0].rfind(f"{os.sep}robosim_cli{os.sep}")
        rel = f[0][k + 1 :] if k >= 0 else os.path.basename(f[0])
        return f"{rel}:{f[1]} in {f[2]}" if with_line else f"{rel} in {f[2]}"

    ours = [f for f in frames if f"{os.sep}robosim_cli{os.sep}" in f[0]]
    if exc_type == "RecursionError" and ours:
        counts: dict[str, int] = {}
        for f in ours:
            counts[name(f, False)] = counts.get(name(f, False), 0) + 1
        return max(counts, key=lambda k: counts[k])
    return name(ours[-1]) if ours else (name(frames[-1]) if frames else "?")


def traceback_key(exc: BaseException, tb) -> tuple[str, str]:
    """(key, text) of an exception CliRunner caught."""
    frames = [(f.filename, f.lineno, f.name) for f in traceback.extract_tb(tb)]
    where = where_in_robosim(frames, type(exc).__name__)
    lines = "".join(traceback.format_exception(type(exc), exc, tb)).splitlines()
    if len(lines) > 60:
        lines = lines[:20] + ["  ..."] + lines[-30:]
    return f"{type(exc).__name__} at {where}", "\n".join(lines)[:6000]


def internal_error_key(stderr: str, exit_code: int, case_dir: str) -> str:
    """The key of robosim's own 'internal error' report: the exception's type and, from the
    traceback ROBOSIM_DEBUG=1 prints, its innermost robosim frame."""
    m = INTERNAL.search(stderr)
    exc_type = m.group(1).split(":")[0].strip() if m else ""
    tb_text = (
        stderr[stderr.rfind("Traceback (most recent call last):") :]
        if "Traceback (most recent call last):" in stderr
        else ""
    )
    frames = [
        (f, int(n), fn) for f, n, fn in re.findall(r'File "([^"]+)", line (\d+), in (\S+)', tb_text)
    ]
    if exc_type and frames:
        return (
            f"{exc_type} at {where_in_robosim(frames, exc_type)} (internal error, exit {exit_code})"
        )
    what = normalise(m.group(1) if m else error_headline(stderr), case_dir)
    return f"internal error, exit {exit_code}: {what}"


class Runner:
    """robosim's CLI in this process, one input at a time (lives in a worker)."""

    def __init__(self, wdir: Path, timeout: float, geometry: bool, clock: str) -> None:
        from click.testing import CliRunner

        from robosim_cli.cli import cli

        self.cli, self.runner = cli, CliRunner()
        self.wdir, self.timeout, self.geometry, self.clock = wdir, timeout, geometry, clock
        try:
            import robosim_cli.errors as errors

            self.source_cache = getattr(errors, "_source_cache", None)
        except ImportError:
            self.source_cache = None
        import pinocchio

        self.pin = pinocchio
        self.case_dir = wdir / "x" / "y" / "case"

    def prepare(self, case: Case) -> Path:
        os.chdir(self.wdir.parent)
        shutil.rmtree(self.wdir, ignore_errors=True)
        (self.case_dir / "out").mkdir(parents=True)
        for name, data in PARENT_ASSETS.items():
            (self.case_dir.parent / name).write_bytes(data)
        for name, data in {**ASSETS, **case.files}.items():
            (self.case_dir / name).write_bytes(data)
        (self.case_dir / PROGRAM).write_bytes(case.program)
        os.chdir(self.case_dir)
        return self.case_dir / PROGRAM

    def invoke(self, args: list[str]) -> dict:
        import warnings

        if isinstance(self.source_cache, dict):
            self.source_cache.clear()  # the same file name holds a new program every time
        t0, c0 = time.perf_counter(), time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            res = self.runner.invoke(self.cli, args)
        elapsed = time.perf_counter() - t0
        spent = time.process_time() - c0 if self.clock == "cpu" else elapsed
        try:
            stderr = res.stderr
        except ValueError:
            stderr = res.output
        rec = {
            "elapsed": elapsed,
            "exit": res.exit_code,
            "stderr": stderr[:4000],
            "pywarn": bool(PYWARNING.search(stderr[:100000])),
        }
        exc = res.exception
        case_dir = str(self.case_dir)
        if exc is not None and not isinstance(exc, SystemExit):
            key, detail = traceback_key(exc, res.exc_info[2] if res.exc_info else None)
            return {**rec, "cls": "traceback", "key": key, "detail": detail}
        if INTERNAL.search(stderr) or res.exit_code == 3:
            tb_at = stderr.find("Traceback (most recent call last):")
            detail = stderr[tb_at:] if tb_at >= 0 else stderr
            if len(detail) > 6000:
                detail = detail[:2000] + "\n  ...\n" + detail[-4000:]
            return {
                **rec,
                "cls": "traceback",
                "detail": detail,
                "key": internal_error_key(stderr, res.exit_code, case_dir),
            }
        if res.exit_code not in (0, 1, 2):
            return {
                **rec,
                "cls": "traceback",
                "key": f"exit status {res.exit_code}",
                "detail": stderr[:6000],
            }
        if spent > self.timeout:
            return {
                **rec,
                "cls": "hang",
                "key": f"{args[0]}: slow (done, but over {self.timeout:g} s)",
                "detail": f"{spent:.1f} s ({self.clock})\n{stderr[:2000]}",
            }
        if res.exit_code == 1:
            head = error_headline(stderr)
            if not LOCATED.match(head):
                # the message up to its first detail: "error: no robot found", ...
                key = shape(normalise(head, case_dir).removeprefix("error: "))
                return {**rec, "cls": "noloc", "key": "error: " + key, "detail": stderr[:3000]}
            if head.startswith(str(PRELUDE)) and f"{args[1]}:" not in stderr:
                rec["prelude"] = "error: " + shape(normalise(head.split(": error: ", 1)[-1]))
        return {**rec, "cls": "ok", "key": "", "detail": ""}

    def pinocchio(self, out: Path) -> dict:
        t0 = time.perf_counter()
        rec = {"exit": 0, "stderr": "", "pywarn": False}
        case_dir = str(self.case_dir)
        if not out.is_file():
            return {
                **rec,
                "elapsed": 0.0,
                "cls": "pinocchio",
                "key": "exit 0 but no URDF written",
                "detail": "",
            }
        try:
            text = out.read_bytes().decode("utf-8")
            odd = urdf_suspects(text)
            if odd:  # Pinocchio may take it, but it is not what a URDF should say
                rec["suspect"] = "URDF with " + " and ".join(what for what, _ in odd)
                rec["suspect_detail"] = "\n".join(where for _, where in odd)[:2000]
            model = self.pin.buildModelFromXML(text)
            if self.geometry and text.count("<link ") <= GEOMETRY_LINKS:
                for kind in (self.pin.GeometryType.VISUAL, self.pin.GeometryType.COLLISION):
                    try:
                        self.pin.buildGeomFromUrdf(
                            model, str(out), kind, package_dirs=[str(out.parent)]
                        )
                    except Exception as exc:
                        raise RuntimeError(f"{kind.name.lower()} geometry: {exc}") from exc
        except Exception as exc:  # noqa: BLE001 - any refusal is the finding
            detail = f"{type(exc).__name__}: {exc}"
            return {
                **rec,
                "elapsed": time.perf_counter() - t0,
                "cls": "pinocchio",
                "key": normalise(detail, case_dir),
                "detail": detail[:3000],
            }
        return {**rec, "elapsed": time.perf_counter() - t0, "cls": "ok", "key": "", "detail": ""}


def worker_main(conn, wid: int, cfg: dict) -> None:
    """A pool worker: reads (tag, case, stages), reports each stage's start and result."""
    root = Path(cfg["root"])
    wdir = root / f"w{wid}"
    log = open(root / f"w{wid}.log", "a", buffering=1)
    os.dup2(log.fileno(), 2)  # C++ chatter of urdfdom and Pinocchio, and any worker trouble
    faulthandler.enable(log)
    dump = open(root / f"w{wid}.stack", "w", buffering=1)
    faulthandler.register(signal.SIGUSR1, file=dump, all_threads=False)
    sys.path.insert(0, cfg["robosim"])
    os.environ["ROBOSIM_DEBUG"] = "1"  # robosim's last net prints the traceback too
    global PRELUDE
    import robosim_cli

    PRELUDE = Path(robosim_cli.__file__).parent / "language" / "prelude.lsp"
    if cfg["memory_mb"]:
        limit = cfg["memory_mb"] * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    sys.setrecursionlimit(1000)
    runner = Runner(wdir, cfg["timeout"], cfg["geometry"], cfg["clock"])
    conn.send(("ready", sys.modules["robosim_cli"].__file__))
    while True:
        msg = conn.recv()
        if msg is None:
            return
        tag, case, stages = msg
        program = runner.prepare(case)
        out = runner.case_dir / "out" / "fuzz.urdf"
        compiled_ok = False
        for stage in stages:
            if stage == "pinocchio" and not compiled_ok:
                continue
            conn.send(("start", stage))
            if stage == "compile":
                rec = runner.invoke(["compile", str(program), "-o", str(out)])
                compiled_ok = rec["exit"] == 0 and rec["cls"] == "ok"
            elif stage == "check":
                rec = runner.invoke(["check", str(program)])
            else:
                rec = runner.pinocchio(out)
            conn.send(("result", {**rec, "stage": stage}))
        conn.send(("done",))


# ============================================================================ the pool


def cpu_seconds(pid: int) -> float | None:
    """A process's CPU time (user + system) from /proc; None where there is no /proc."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


@dataclass
class Worker:
    wid: int
    proc: mp.Process
    conn: object
    ready: bool = False
    job: tuple | None = None  # (tag, case, stages)
    stage: str = ""
    deadline: float = 0.0  # wall clock
    limit: float = 0.0  # of the stage running
    t0: float = 0.0  # when it started (wall)
    cpu0: float | None = None  # the worker's CPU seconds then (None: wall clock only)
    results: list = field(default_factory=list)


class Pool:
    """Worker processes, each running one input at a time under a time limit per stage;
    a worker past the limit is killed (after a stack dump) and replaced."""

    def __init__(self, n: int, cfg: dict) -> None:
        self.cfg = cfg
        self.ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
        self.workers = [self._spawn(i) for i in range(n)]
        self.announced = False

    def _spawn(self, wid: int) -> Worker:
        ours, theirs = self.ctx.Pipe()
        proc = self.ctx.Process(target=worker_main, args=(theirs, wid, self.cfg), daemon=True)
        proc.start()
        theirs.close()
        return Worker(wid, proc, ours, deadline=time.monotonic() + 120)

    def _replace(self, w: Worker) -> None:
        try:
            w.proc.kill()
        except OSError:
            pass
        w.proc.join(5)
        w.conn.close()
        self.workers[self.workers.index(w)] = self._spawn(w.wid)

    def stage_limit(self, stage: str) -> float:
        return self.cfg["timeout"] * (PINOCCHIO_LIMIT if stage == "pinocchio" else 1)

    def _hung(self, w: Worker, cpu: float | None) -> dict:
        """The record of a stage past its limit: where it was (a stack dump), then killed."""
        wall = time.monotonic() - w.t0
        stack_file = Path(self.cfg["root"]) / f"w{w.wid}.stack"
        where = ""
        try:
            os.kill(w.proc.pid, signal.SIGUSR1)
            time.sleep(0.3)
            dump = stack_file.read_text(errors="replace")
            frames = re.findall(r'File "([^"]+)", line (\d+) in (\S+)', dump)
            ours = [f for f in frames if f"{os.sep}robosim_cli{os.sep}" in f[0]]
            named = [f for f in ours if not f[2].startswith("<")] or ours  # not <genexpr>
            if named:  # most recent call first
                f = named[0]
                where = f" in {f[0][f[0].rfind('robosim_cli') :]} {f[2]}"
            lines = dump.splitlines()
            detail = "\n".join(lines[:25] + ["  ..."] + lines[-15:] if len(lines) > 40 else lines)
        except OSError:
            detail = ""
        try:
            stack_file.write_text("")
        except OSError:
            pass
        clock = f"{cpu:.1f} s of CPU, {wall:.1f} s wall" if cpu is not None else f"{wall:.1f} s"
        return {
            "stage": w.stage,
            "cls": "pinslow" if w.stage == "pinocchio" else "hang",
            "key": f"{w.stage}: over {w.limit:g} s{where}",
            "detail": f"stopped after {clock}\n{detail}",
            "exit": None,
            "stderr": "",
            "elapsed": wall,
            "pywarn": False,
        }

    def run(self, jobs, on_done, tick=None) -> None:
        """Run every job of the iterator; on_done(job, results) for each, in completion order."""
        jobs = iter(jobs)
        exhausted = False
        while True:
            for w in self.workers:
                if w.ready and w.job is None and not exhausted:
                    job = next(jobs, None)
                    if job is None:
                        exhausted = True
                        break
                    w.job, w.results, w.stage = job, [], "setup"
                    w.deadline = time.monotonic() + 60
                    w.conn.send(job)
            busy = [w for w in self.workers if w.job is not None or not w.ready]
            if exhausted and not any(w.job is not None for w in self.workers):
                return
            now = time.monotonic()
            timeout = max(0.0, min(w.deadline for w in busy) - now) if busy else 1.0
            if any(w.cpu0 is not None for w in busy):
                timeout = min(timeout, 0.2)  # look at the CPU clocks this often
            ready = wait_for([w.conn for w in busy], timeout=min(timeout, 1.0))
            for w in list(self.workers):
                if w.conn not in ready:
                    continue
                try:
                    msg = w.conn.recv()
                except (EOFError, OSError):
                    self._died(w, on_done)
                    continue
                if msg[0] == "ready":
                    w.ready = True
                    if not self.announced:
                        self.announced = True
                        print(f"robosim_cli imported from {Path(msg[1]).parent}", file=sys.stderr)
                elif msg[0] == "start":
                    w.stage, w.limit, w.t0 = msg[1], self.stage_limit(msg[1]), time.monotonic()
                    w.cpu0 = cpu_seconds(w.proc.pid) if self.cfg["clock"] == "cpu" else None
                    w.deadline = w.t0 + w.limit * (BACKSTOP if w.cpu0 is not None else 1)
                elif msg[0] == "result":
                    w.results.append(msg[1])
                    w.deadline, w.cpu0 = time.monotonic() + 60, None
                elif msg[0] == "done":
                    job, results = w.job, w.results
                    w.job, w.results, w.stage, w.cpu0 = None, [], "", None
                    on_done(job, results)
            now = time.monotonic()
            for w in list(self.workers):
                cpu = None
                if w.cpu0 is not None and w.job is not None:
                    used = cpu_seconds(w.proc.pid)
                    cpu = None if used is None else used - w.cpu0
                over_cpu = cpu is not None and cpu > w.limit
                if (now > w.deadline or over_cpu) and (w.job is not None or not w.ready):
                    if w.job is None:
                        raise SystemExit(f"worker {w.wid} did not start; see {self.cfg['root']}")
                    job, results = w.job, w.results + [self._hung(w, cpu)]
                    self._replace(w)
                    on_done(job, results)
            if tick:
                tick()

    def _died(self, w: Worker, on_done) -> None:
        w.proc.join(5)
        code = w.proc.exitcode
        if w.job is None:
            raise SystemExit(f"worker {w.wid} died at start (exit {code}); see {self.cfg['root']}")
        how = (
            f"signal {signal.Signals(-code).name}"
            if code is not None and code < 0
            else f"exit {code}"
        )
        log = Path(self.cfg["root"]) / f"w{w.wid}.log"
        try:
            detail = log.read_text(errors="replace")[-4000:]
        except OSError:
            detail = ""
        rec = {
            "stage": w.stage,
            "cls": "traceback",
            "key": f"worker died ({how}) in {w.stage}",
            "detail": detail,
            "exit": code,
            "stderr": "",
            "elapsed": 0.0,
            "pywarn": False,
        }
        job, results = w.job, w.results + [rec]
        self._replace(w)
        on_done(job, results)

    def map(self, jobs: list) -> list[list[dict]]:
        out: dict[int, list] = {}
        self.run(
            ((k, case, stages) for k, (case, stages) in enumerate(jobs)),
            lambda job, results: out.__setitem__(job[0], results),
        )
        return [out[k] for k in range(len(jobs))]

    def close(self) -> None:
        for w in self.workers:
            try:
                w.conn.send(None)
            except OSError:
                pass
        for w in self.workers:
            w.proc.join(2)
            if w.proc.is_alive():
                w.proc.kill()
                w.proc.join()


# ============================================================================ findings


@dataclass
class Finding:
    cls: str
    key: str
    stage: str
    count: int
    case: Case
    detail: str
    stderr: str
    shrunk: Case | None = None
    shrink_tests: int = 0


class Findings:
    def __init__(self) -> None:
        self.runs = {c: 0 for c in (*FAILURES, "ok", *INFO)}
        self.total_runs = 0
        self.inputs = 0
        self.by_key: dict[tuple[str, str], Finding] = {}

    def _note(self, cls: str, key: str, stage: str, case: Case, detail: str, stderr: str) -> None:
        f = self.by_key.get((cls, key))
        if f is None:
            self.by_key[(cls, key)] = Finding(cls, key, stage, 1, case, detail, stderr)
            return
        f.count += 1
        if len(case.program) + sum(map(len, case.files.values())) < len(f.case.program) + sum(
            map(len, f.case.files.values())
        ):
            f.case, f.detail, f.stderr, f.stage = case, detail, stderr, stage

    def add(self, case: Case, results: list[dict]) -> None:
        self.inputs += 1
        by_stage = {}
        for rec in results:
            self.total_runs += 1
            by_stage[rec["stage"]] = rec
            self.runs[rec["cls"]] += 1
            if rec["cls"] != "ok":
                self._note(rec["cls"], rec["key"], rec["stage"], case, rec["detail"], rec["stderr"])
            if rec.get("suspect"):
                self.runs["suspect"] += 1
                self._note("suspect", rec["suspect"], rec["stage"], case, rec["suspect_detail"], "")
            if rec.get("prelude"):
                self.runs["prelude"] += 1
                self._note(
                    "prelude", rec["prelude"], rec["stage"], case, rec["stderr"], rec["stderr"]
                )
            if rec.get("pywarn"):
                self.runs["pywarn"] += 1
                line = PYWARNING.search(rec["stderr"])
                self._note(
                    "pywarn",
                    normalise(rec["stderr"][line.start() :] if line else "?"),
                    rec["stage"],
                    case,
                    rec["stderr"],
                    rec["stderr"],
                )
        c, k = by_stage.get("compile"), by_stage.get("check")
        if (
            c
            and k
            and c["cls"] in ("ok", "noloc")
            and k["cls"] in ("ok", "noloc")
            and (c["exit"] == 0) != (k["exit"] == 0)
        ):
            self.runs["disagree"] += 1
            failed = c if c["exit"] else k
            key = f"{failed['stage']} fails, the other exits 0: " + normalise(
                error_headline(failed["stderr"])
            )
            self._note("disagree", key, failed["stage"], case, failed["stderr"], failed["stderr"])

    def of(self, cls: str) -> list[Finding]:
        return sorted((f for f in self.by_key.values() if f.cls == cls), key=lambda f: -f.count)


# ============================================================================ shrinking


def _nodes(toks: list[str]):
    """Spans of every datum: [start, end) token ranges (a quote prefix included), each with the
    spans of its elements; parents before children."""
    nodes, stack, quote = [], [[]], None
    open_at: list[int] = []
    for i, t in enumerate(toks):
        if t.isspace() or t.startswith(";"):
            continue
        if t == "'":
            quote = i if quote is None else quote
            continue
        if t == "(":
            open_at.append(i if quote is None else quote)
            stack.append([])
        elif t == ")" and len(stack) > 1:
            kids = stack.pop()
            node = (open_at.pop(), i + 1, kids)
            nodes.append(node)
            stack[-1].append(node)
        else:
            node = (i if quote is None else quote, i + 1, [])
            stack[-1].append(node)
            if t != ")":
                nodes.append(node)
        quote = None
    nodes.sort(key=lambda n: (n[0], -n[1]))
    return nodes, stack[0]


def _compact(toks: list[str]) -> str:
    """The tokens with one space between them and one top-level form a line."""
    out, depth = [], 0
    for t in toks:
        if t.isspace():
            continue
        if t.startswith(";"):
            out.append(t + "\n")
            continue
        if out and not out[-1].endswith(("(", "'", "\n")) and t != ")":
            out.append(" ")
        out.append(t)
        depth += (t == "(") - (t == ")")
        if depth <= 0 and t not in ("'",):
            depth = 0
            out.append("\n")
    return "".join(out)


def shrink_candidates(text: str):
    """Smaller variants of a program, the biggest cuts first, as thunks (a big program has
    thousands; only those tried are built)."""
    toks = tokens(text)
    if "".join(toks) != text:
        toks = list(text)
    nodes, top = _nodes(toks)
    join = "".join

    def cut(s: int, e: int, keep: tuple[int, int] | None = None):
        middle = toks[keep[0] : keep[1]] if keep else []
        return lambda: join(toks[:s] + middle + toks[e:])

    yield lambda: _compact(toks)
    size = len(top) // 2  # top-level forms, in halves, quarters, ..., ones
    while size >= 1:
        for k in range(0, len(top), size):
            part = top[k : k + size]
            yield cut(part[0][0], part[-1][1])
        size //= 2
    for _, _, kids in nodes:  # half of a list's elements deleted
        if len(kids) >= 4:
            h = len(kids) // 2
            yield cut(kids[0][0], kids[h - 1][1])
            yield cut(kids[h][0], kids[-1][1])
    for s, e, _ in nodes:  # a datum deleted
        yield cut(s, e)
    for s, e, kids in nodes:  # a list replaced by one of its elements, or by one deep inside
        chain, node = [], (s, e, kids)
        while node[2]:
            node = max(node[2], key=lambda n: n[1] - n[0])
            chain.append(node)
        if len(chain) >= 4:
            c = chain[len(chain) // 2]
            yield cut(s, e, (c[0], c[1]))
        for c in kids[:8]:
            yield cut(s, e, (c[0], c[1]))
    for i, t in enumerate(toks):  # long atoms halved
        if len(t) > 12 and not t.isspace():
            half = t[: len(t) // 2] + ('"' if t.startswith('"') else "")
            yield lambda i=i, half=half: join(toks[:i] + [half] + toks[i + 1 :])
    if len(text) < 3000:  # bytes, last
        size = max(1, len(text) // 8)
        while size >= 1:
            for k in range(0, len(text), size):
                yield lambda k=k, size=size: text[:k] + text[k + size :]
            size //= 4


def shrink(pool: Pool, f: Finding, deadline: float, max_tests: int) -> None:
    """Smaller inputs with the same class and key, greedily: the first smaller one that keeps
    the failure wins, and the search goes on from it."""
    stages = (
        ["compile", "pinocchio"]
        if f.cls in ("pinocchio", "suspect")
        else (["compile", "check"] if f.cls == "disagree" else [f.stage])
    )
    want = (f.cls, f.key)
    if f.cls == "pywarn":
        return

    def keeps(recs: list[dict]) -> bool:
        if f.cls == "disagree":
            c = next((r for r in recs if r["stage"] == "compile"), None)
            k = next((r for r in recs if r["stage"] == "check"), None)
            return (
                bool(c and k)
                and (c["exit"] == 0) != (k["exit"] == 0)
                and f.key.startswith((c if c["exit"] else k)["stage"])
            )
        if f.cls in ("suspect", "prelude"):
            return any(r.get(f.cls) == f.key for r in recs)
        return any((r["cls"], r["key"]) == want for r in recs)

    best = f.case
    text = best.program.decode("latin-1")
    n = len(pool.workers)
    tests, start = 0, 0
    # files the program may not need
    for name in list(best.files):
        trial = Case(best.program, {k: v for k, v in best.files.items() if k != name}, best.origin)
        tests += 1
        if keeps(pool.map([(trial, stages)])[0]):
            best = trial
    progress = False
    while tests < max_tests and time.monotonic() < deadline:
        batch, where = [], []
        for thunk in itertools.islice(shrink_candidates(text), start, None):
            c = thunk()
            if c != text and len(c) <= len(text):
                batch.append(c)
                where.append(start)
            start += 1
            if len(batch) == n:
                break
        if not batch:
            if not progress:
                break
            start, progress = 0, False  # once more from the biggest cuts, until nothing helps
            continue
        trials = [Case(c.encode("latin-1"), best.files, best.origin) for c in batch]
        results = pool.map([(t, stages) for t in trials])
        tests += len(batch)
        hit = next((k for k, r in enumerate(results) if keeps(r)), None)
        if hit is not None:
            best, text, progress = trials[hit], batch[hit], True
            start = where[hit]  # the cut made, the next one now stands there
    pretty = _compact(tokens(text))
    if pretty != text and time.monotonic() < deadline:
        trial = Case(pretty.encode("latin-1"), best.files, best.origin)
        tests += 1
        if keeps(pool.map([(trial, stages)])[0]):
            best = trial
    f.shrunk, f.shrink_tests = best, tests


# ============================================================================ reports


def show_text(data: bytes, limit: int = 800) -> str:
    """A program for a terminal: control and non-UTF-8 bytes escaped, long ones elided."""
    text = data.decode("utf-8", "backslashreplace")
    text = "".join(c if c in "\n\t" or c.isprintable() else repr(c)[1:-1] for c in text)
    if len(text) > limit:
        text = text[: limit // 2] + f"\n... ({len(data)} bytes in all) ...\n" + text[-limit // 4 :]
    return text


def command_of(f: Finding) -> str:
    if f.stage == "check":
        return f"robosim check {PROGRAM}"
    out = f"robosim compile {PROGRAM} -o out/fuzz.urdf"
    return out + (" && load out/fuzz.urdf in Pinocchio" if f.stage == "pinocchio" else "")


def keep(findings: Findings, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for cls in (*FAILURES, *INFO):
        items = findings.of(cls)
        if not items:
            continue
        cdir = folder / cls
        cdir.mkdir(exist_ok=True)
        for name, data in PARENT_ASSETS.items():
            (cdir / name).write_bytes(data)
        for k, f in enumerate(items, 1):
            slug = re.sub(r"[^A-Za-z0-9]+", "_", f.key)[:60].strip("_")
            d = cdir / f"{k:03d}_{slug}"
            d.mkdir(exist_ok=True)
            case = f.shrunk or f.case
            for name, data in {**ASSETS, **case.files}.items():
                (d / name).write_bytes(data)
            (d / PROGRAM).write_bytes(case.program)
            (d / "original.lsp").write_bytes(f.case.program)
            (d / "info.txt").write_text(
                f"class: {CLASS_TITLES.get(cls, cls)}\nkey: {f.key}\nruns: {f.count}\n"
                f"origin: {f.case.origin}\ncommand: {command_of(f)}  (in this folder)\n"
                f"shrunk: {len(f.case.program)} -> {len(case.program)} bytes "
                f"in {f.shrink_tests} tests\n\n--- detail ---\n{f.detail}\n\n"
                f"--- stderr (original) ---\n{f.stderr}\n",
                errors="backslashreplace",
            )


def report(findings: Findings, wall: float, note: str) -> int:
    rows = [
        row("inputs", f"{findings.inputs}"),
        row("runs (compile, Pinocchio load, check)", f"{findings.total_runs}"),
    ]
    for cls in FAILURES:
        items = findings.of(cls)
        runs = findings.runs[cls]
        if cls == "traceback":
            measured = f"{len(items)} distinct ({runs} runs)"
        elif cls == "pinocchio":
            measured = f"{runs} URDFs ({len(items)} distinct)"
        else:
            measured = f"{runs} runs ({len(items)} distinct)"
        rows.append(row(CLASS_TITLES[cls], measured, "0", runs == 0))
    rows.append(row("ok runs", f"{findings.runs['ok']}"))
    for cls in INFO:
        rows.append(
            row(
                CLASS_TITLES[cls] + " (info)",
                f"{findings.runs[cls]} ({len(findings.of(cls))} distinct)",
            )
        )
    rate = findings.inputs / wall if wall else 0.0
    rows.append(row("wall time", f"{wall:.0f} s ({rate:.1f} inputs/s)"))
    print()
    for cls in (*FAILURES, *INFO):
        items = findings.of(cls)
        if not items:
            continue
        print(f"== {CLASS_TITLES[cls]}: {len(items)} distinct ==")
        for f in items:
            case = f.shrunk or f.case
            print(f"-- [{f.count} runs] {f.key}")
            print(f"   command: {command_of(f)}   origin: {f.case.origin}")
            if case.files:
                print(f"   with files: {', '.join(case.files)}")
            what = f.detail.strip().splitlines()
            if what and cls == "traceback":
                print(f"   {what[-1][:300]}")
            elif cls in ("noloc", "disagree"):
                print("   stderr: " + (error_headline(f.stderr) or "(empty)")[:300])
            elif cls in ("pinocchio", "suspect"):
                print("   " + f.detail[:300].replace("\n", "\n   "))
            print(
                "   program"
                + (f" (shrunk from {len(f.case.program)} bytes)" if f.shrunk else "")
                + ":"
            )
            print("     " + show_text(case.program).replace("\n", "\n     "))
        print()
    return print_summary(note, rows)


# ============================================================================ main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--n", type=int, default=100_000, help="inputs (default 100000)")
    ap.add_argument("--seed", type=int, default=0, help="same seed, same inputs (default 0)")
    ap.add_argument("--timeout", type=float, default=5.0, help="seconds per run (default 5)")
    ap.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="worker processes (default: one per core)",
    )
    ap.add_argument(
        "--keep",
        type=Path,
        default=None,
        metavar="DIR",
        help="save every failure's reproducer here",
    )
    ap.add_argument(
        "--robosim",
        type=Path,
        default=REPO,
        metavar="DIR",
        help="the folder holding the robosim_cli to fuzz (default: this repository)",
    )
    ap.add_argument(
        "--shrink-time",
        type=float,
        default=900.0,
        help="seconds for shrinking reproducers in all; 0 to skip (default 900)",
    )
    ap.add_argument(
        "--shrink-tests", type=int, default=3000, help="runs per reproducer at most (default 3000)"
    )
    ap.add_argument(
        "--memory-mb",
        type=int,
        default=4096,
        help="address-space limit of a worker, MB (default 4096; 0: none)",
    )
    ap.add_argument(
        "--clock",
        choices=("cpu", "wall"),
        default="cpu",
        help="what the time limit counts: the worker's CPU time (default: a busy machine does "
        f"not make runs slow; {BACKSTOP}x the limit of wall time stops a run too) or wall time",
    )
    ap.add_argument(
        "--no-geometry",
        action="store_true",
        help="Pinocchio loads the model only, not its visual and collision geometry",
    )
    args = ap.parse_args(argv)

    seeds = seed_programs()
    root = Path(tempfile.mkdtemp(prefix="robosim-fuzz-"))
    cfg = {
        "root": str(root),
        "robosim": str(args.robosim.resolve()),
        "timeout": args.timeout,
        "memory_mb": args.memory_mb,
        "geometry": not args.no_geometry,
        "clock": args.clock,
    }
    print(
        f"robosim fuzz: {args.n} inputs, seed {args.seed}, {args.workers} workers, "
        f"{args.timeout:g} s per run, robosim from {cfg['robosim']}, work folder {root}",
        file=sys.stderr,
    )
    findings = Findings()
    stages = ["compile", "pinocchio", "check"]
    t0 = time.monotonic()
    last = [0.0]
    tty = sys.stderr.isatty()

    def progress(final: bool = False) -> None:
        now = time.monotonic()
        if not final and now - last[0] < (1.0 if tty else 15.0):
            return
        last[0] = now
        rate = findings.inputs / max(now - t0, 1e-9)
        r = findings.runs
        line = (
            f"{findings.inputs}/{args.n} inputs, {rate:.1f}/s; tracebacks {r['traceback']} "
            f"({len(findings.of('traceback'))} distinct), hangs {r['hang']}, "
            f"no location {r['noloc']}, Pinocchio refused {r['pinocchio']}, ok {r['ok']}"
        )
        print(
            ("\r" + line + "\x1b[K") if tty else line,
            end="\n" if final or not tty else "",
            file=sys.stderr,
            flush=True,
        )

    pool = Pool(args.workers, cfg)
    interrupted = False
    try:
        try:
            jobs = ((i, make_case(args.seed, i, seeds), stages) for i in range(args.n))
            pool.run(jobs, lambda job, results: findings.add(job[1], results), progress)
        except KeyboardInterrupt:
            interrupted = True
            print("\ninterrupted: reporting what ran", file=sys.stderr)
        wall = time.monotonic() - t0
        progress(final=True)
        if args.shrink_time > 0 and not interrupted:
            deadline = time.monotonic() + args.shrink_time
            todo = [
                f for cls in FAILURES + ("suspect", "prelude", "disagree") for f in findings.of(cls)
            ]
            todo.sort(key=lambda f: f.cls == "hang")  # the slow ones last
            for k, f in enumerate(todo, 1):
                now = time.monotonic()
                if now > deadline:
                    break
                # a fair share of the time left, and the time of those that needed less
                mine = min(deadline, now + max(20.0, 2 * (deadline - now) / (len(todo) - k + 1)))
                try:
                    shrink(pool, f, mine, args.shrink_tests)
                except KeyboardInterrupt:
                    break
                print(
                    f"shrunk {k}/{len(todo)} in {time.monotonic() - now:.0f} s, {f.shrink_tests} "
                    f"runs, {len(f.case.program)} -> {len((f.shrunk or f.case).program)} bytes: "
                    f"{f.cls} {f.key[:70]}",
                    file=sys.stderr,
                )
    finally:
        pool.close()
    if args.keep:
        keep(findings, args.keep)
        print(f"reproducers in {args.keep}", file=sys.stderr)
    shutil.rmtree(root, ignore_errors=True)
    note = f"{findings.inputs} inputs, seed {args.seed}, {args.timeout:g} s limit"
    return report(findings, wall, note)


if __name__ == "__main__":
    sys.exit(main())
