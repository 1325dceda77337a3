"""Start-up structure: the plain classes that stand in for dataclasses
(robosim_cli/language/record.py), the primitives loaded by need
(robosim_cli/primitives/__init__.py, language/commands.py) and difflib left unloaded
while no slot a program adds is near a known one (model/links.py), and no XML parser
while no URDF is read (sources/urdf_xml.py).

Each plain class is held against the dataclass it replaces, built here from its fields:
the same repr, equality and hash (or none), its __init__ taking exactly its fields, and
it survives pickling (batches hand robots to worker processes). No timings here
(bench/bench_startup.py measures start-up): which modules a run imports, in a fresh
interpreter.
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib
import inspect
import pickle
import random
import string
import subprocess
import sys
from pathlib import Path

import pytest
from test_cli_startup import loaded_modules

from robosim_cli import primitives
from robosim_cli.language import commands, objects, program, reader, values
from robosim_cli.language.record import FrozenRecord, Record
from robosim_cli.model import closures, compile, links, structure, urdf
from robosim_cli.sources import meshes, packages, source, urdf_closures

ROBOTS = Path(__file__).resolve().parent.parent / "robots"

# Each plain class, and whether the dataclass it replaces was frozen (hashable).
PLAIN = [
    (reader.Num, True),
    (reader.Str, True),
    (reader.Sym, True),
    (reader.Lst, True),
    (values.Symbol, True),
    (values.Drawing, True),
    (objects.SlotDef, True),
    (objects.ObjectDef, True),
    (objects.Program, False),
    (objects.ResolvedObject, True),
    (program.LoadedProgram, False),
    (links.LinkSpec, True),
    (closures.ClosureSpec, True),
    (structure.Structure, True),
    (urdf.UrdfDocument, False),
    (compile.Compiled, False),
    (meshes.MissingMesh, True),
    (urdf_closures.Closure, True),
    (urdf_closures.Closures, True),
    (packages.Crawl, True),
    (source.RobotSource, True),
]


def pair(cls: type[Record], frozen: bool, values: tuple) -> tuple[Record, object]:
    """An instance of `cls` and of the dataclass of its fields, from the same values."""
    twin = dataclasses.make_dataclass(cls.__name__, cls.FIELDS, frozen=frozen)
    kwargs = dict(zip(cls.FIELDS, values))
    return cls(**kwargs), twin(**kwargs)


@pytest.mark.parametrize(("cls", "frozen"), PLAIN, ids=[c.__name__ for c, _ in PLAIN])
def test_a_plain_class_behaves_as_its_dataclass(cls, frozen):
    params = list(inspect.signature(cls.__init__).parameters)[1:]
    assert params == list(cls.FIELDS)
    assert isinstance(cls, type) and issubclass(cls, FrozenRecord) == frozen
    given = tuple(f"v{i}" for i in range(len(cls.FIELDS)))
    mine, twin = pair(cls, frozen, given)
    assert repr(mine) == repr(twin)
    assert [getattr(mine, f) for f in cls.FIELDS] == list(given)
    same, _ = pair(cls, frozen, given)
    other, _ = pair(cls, frozen, (*given[:-1], "changed"))
    assert mine == same and mine != other and not (mine != same)
    assert mine != twin  # another class, as two dataclasses of one name are unequal
    if frozen:
        assert hash(mine) == hash(twin) == hash(same)
    else:
        with pytest.raises(TypeError):
            hash(mine)
    back = pickle.loads(pickle.dumps(mine))
    assert type(back) is cls and back == mine


def test_a_link_keeps_a_dict_for_mended_copies():
    # model/replay.py `mended` copies a kept link through its __dict__.
    link = links.LinkSpec(name="a", pos="p")
    assert link.__dict__ == {f: getattr(link, f) for f in links.LinkSpec.FIELDS}


def test_the_command_table_names_each_primitive_by_its_own_kind():
    classes = [primitives.Box, primitives.Cylinder, primitives.Cone, primitives.Sphere]
    kinds = [cls.kind for cls in (*classes, primitives.Polyline)]
    assert list(commands.COMMANDS) == kinds
    for name, module_name in primitives.LAZY.items():
        module = importlib.import_module(f"robosim_cli.primitives.{module_name}")
        assert getattr(module, name) is getattr(primitives, name)
        assert getattr(module, name).__name__ == name
    with pytest.raises(AttributeError):
        primitives.Nothing  # noqa: B018


@pytest.mark.parametrize("name", ["box", "cylinder", "cone", "sphere"])
def test_each_command_makes_its_kind(name):
    args = {"box": ((0, 0, 0), (1, 1, 1)), "sphere": ((0, 0, 0), 1)}.get(name, ((0, 0, 0), 1, 2))
    made = commands.make_command((name, *args)).primitives
    assert [type(p).__name__ for p in made] == [
        {"box": "Box", "cylinder": "Cylinder", "cone": "Cone", "sphere": "Sphere"}[name]
    ]
    assert made[0].kind == name


def loaded_primitives(*args: str) -> set[str]:
    """The robosim_cli.primitives modules a fresh interpreter holds after `robosim ARGS`."""
    return {m for m in loaded_modules(*args) if m.startswith("robosim_cli.primitives")}


def test_fk_loads_only_the_primitives_its_program_draws():
    # paper_robot.lsp draws boxes (box0) and cylinders (cyl) of the prelude.
    loaded = loaded_primitives("fk", str(ROBOTS / "paper_robot.lsp"), "--joint", "arm1=45")
    kinds = {m.rsplit(".", 1)[1] for m in loaded - {"robosim_cli.primitives"}}
    assert kinds == {"base", "mass", "rotation", "box", "cylinder"}


def test_a_program_drawing_other_kinds_loads_them(tmp_path):
    prog = tmp_path / "r.lsp"
    prog.write_text(
        '(r (draw (progn (command "sphere" \'(0 0 0) 1)'
        " (place '(0 0 0) '(0 0 0) (command \"cone\" '(0 0 0) 1 2)))))\n"
    )
    loaded = loaded_primitives("fk", str(prog))
    kinds = {m.rsplit(".", 1)[1] for m in loaded - {"robosim_cli.primitives"}}
    assert {"sphere", "cone", "placed", "line"} <= kinds
    assert "mesh" not in kinds


def test_a_misspelt_slot_is_found_as_difflib_finds_it():
    rng = random.Random(24)
    words = {"width", "height", "length", "depth", "radius", "densty", "colour", "x"}
    for known in links.KNOWN_SLOTS:
        for _ in range(40):
            w = list(known)
            for _ in range(rng.randint(1, 3)):
                i, c = rng.randrange(len(w) + 1), rng.choice(string.ascii_lowercase + "_-")
                op = rng.randrange(3)
                if op == 0 and i < len(w):
                    w[i] = c
                elif op == 1:
                    w.insert(i, c)
                elif i < len(w):
                    del w[i]
            words.add("".join(w) or "x")
    found = 0
    for word in sorted(words - set(links.KNOWN_SLOTS)):
        close = difflib.get_close_matches(word, links.KNOWN_SLOTS, n=1, cutoff=0.85)
        assert links.misspelling_of(word) == (close[0] if close else None), word
        found += bool(close)
    assert 100 < found < len(words) - 100  # both answers are well exercised


def test_fk_of_a_program_loads_neither_difflib_nor_an_xml_parser():
    # No slot of paper_robot.lsp is near a known one, and its URDF is built, not read.
    code = (
        "import contextlib, io, sys\n"
        "from robosim_cli.cli import cli\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    cli(['fk', {str(ROBOTS / 'paper_robot.lsp')!r}], standalone_mode=False)\n"
        "print([m in sys.modules for m in ('difflib', 'xml.etree.ElementTree', 'pyexpat')])\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip().splitlines()[-1] == "[False, False, False]"
