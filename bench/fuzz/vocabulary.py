"""The language's words, and the odd values the generator and the mutator put in them."""

from __future__ import annotations

import sys

PROGRAM = "fuzz.lsp"  # the program's name in its folder

# fmt: off
# name:min:max of every built-in and special form (* for any number), as docs/language.md has them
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
# fmt: on
TYPES = ("num", "int", "str", "list", "point", "bool", "any", "sym")
