"""Differential run: the commands of an old revision and of this working tree, byte for byte.

    python bench/differential.py [--old REV] [--jobs 2] [-k TEXT] [--keep] [--list]

Checks issue 19's "behaviour is unchanged": every command line of CASES runs twice, once
with the code of --old (default 0dc2898, the last commit before the restructuring), checked
out with `git worktree add --detach` into a temporary folder and removed at the end, and once
with the code of this working tree (the folder above bench/, uncommitted changes included).

Each run is `python -m robosim_cli.cli ARGS` in a fresh folder of its own holding a copy of
the working tree's tracked robots/ files and the case's input files (identical for both
sides), stdin /dev/null, the same environment for both: LC_ALL=C.UTF-8, PYTHONHASHSEED=0,
ROBOSIM_DEBUG and ROS_PACKAGE_PATH unset. The code is chosen by PYTHONPATH: a small
sitecustomize.py (generated per side) puts the side's code root first and maps the packages
of its pyproject.toml's [tool.setuptools.package-dir] (robosim_cli.grammar -> grammar/,
robosim_cli.robots -> robots/) to that root; without it the editable install's finder would
hand the old code the working tree's grammar and bundled robots. A first run of each side
checks where robosim_cli and those packages come from.

Compared, byte for byte: the exit status, stdout, stderr and every file in the run's folder
afterwards (paths and bytes; __pycache__ left out). Before comparing, the run's folder and
the side's code root are replaced by <DIR> and <CODE> in all of them (the folders of the two
sides have paths of the same length, so tables aligned on a path stay comparable). No other
normalisation: none of the formats written embeds a time (PNG from Matplotlib carries only
its Software key; GLB, STL, OBJ, PLY, CSV, NPY, URDF and .lsp none), and no command prints
one. `robosim view` is a server and is left out.

Prints one line per command (`same`, or `DIFFERENT: exit|stdout|stderr|file X`), a short
unified diff of each difference, and `N commands, M same`; exits 1 when any differs.
"""

from __future__ import annotations

import argparse
import difflib
import io
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import tomllib

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OLD = "0dc2898"
TIMEOUT_S = 300
DIFF_LINES = 40
# workspace's stderr line `4000 samples in 0.01 s (266,888 samples/s) on 1 worker (this
# process)`, and `(started in 1.23 s)` after a cluster's name: wall-clock figures.
TIMINGS = [
    (
        re.compile(rb"(\d samples in )\d+\.\d+ s \((?:[\d,]+|inf) samples/s\)"),
        rb"\1<T> s (<R> samples/s)",
    ),
    (re.compile(rb"\(started in \d+\.\d+ s\)"), rb"(started in <T> s)"),
]


@dataclass(frozen=True)
class Case:
    """One command line (without `robosim`) and the files it needs beside robots/."""

    args: tuple[str, ...]
    files: dict[str, bytes] = field(default_factory=dict)

    @property
    def text(self) -> str:
        return shlex.join(["robosim", *self.args])


def case(line: str, **files: bytes | str) -> Case:
    """A Case from a shell-like line; keyword names are file names with '.' written '_'."""
    named = {_file_name(k): v.encode() if isinstance(v, str) else v for k, v in files.items()}
    return Case(tuple(shlex.split(line)), named)


def _file_name(key: str) -> str:
    stem, _, ext = key.rpartition("_")
    return f"{stem}.{ext}"


def _npy(rows: list[list[float]]) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.array(rows, dtype=float))
    return buf.getvalue()


# -- the inputs the cases write ---------------------------------------------------------

PAPER = (ROOT / "robots" / "paper_robot.lsp").read_text(encoding="utf-8")
BAD_SYNTAX = "(robot (a-kind-of (box0)) (width 2)\n"
UNKNOWN_SLOT = "(robot (a-kind-of (box0)) (width 2) (length (the 'lenght)) (height 1))\n"
UNKNOWN_FRAME = (
    "(robot (a-kind-of (box0 nosuchframe)) (width 2) (length 1) (height 1))\n"
    "(robot (children (arm)))\n"
)
TABLE = (
    "(table (a-kind-of (box0)) (width 0.6) (length 1) (height 0.05)\n"
    "  (model_point (0.3 -0.5 -0.06)))\n"
)
ARM_URDF = """<robot name="arm">
  <link name="base"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="link1"/>
  <link name="link2"><collision><origin xyz="0.9 0 0"/>
    <geometry><sphere radius="0.1"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
</robot>
"""
BASE_URDF = """<robot name="base">
  <link name="world"/>
  <link name="body"/>
  <link name="arm"/>
  <link name="plate"/>
  <joint name="free" type="floating"><parent link="world"/><child link="body"/></joint>
  <joint name="j" type="revolute">
    <parent link="body"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="slide" type="planar"><parent link="arm"/><child link="plate"/>
    <axis xyz="0 0 1"/></joint>
</robot>
"""
SCARA_Q = "arm1,arm2,quill,tool\n0,0,0,0\n30,-45,0.05,90\n-100,120,0.15,-360\n"
SCARA_Q_BAD = "arm1,arm2,quill,tool\n0,0,0,0\n30,-45,0.5,90\n"
TARGETS = "x,y,z,roll,pitch,yaw\n0.4,0.2,0.3,180,0,90\n0.4,0.1,0.3,180,0,90\n0.4,0,0.3,180,0,90\n"
TARGETS_FAR = "x,y,z\n0.4,0.2,0.3\n3,0,0\n"
UR5_Q = _npy([[0, -1.0, 1.0, 0, 0.5, 0], [0.3, -1.2, 1.4, -0.2, 0.1, 0.7]])
UR5_Q_DEG = _npy([[0, -60, 60, 0, 30, 0], [20, -70, 80, -10, 5, 40]])
POSES = _npy([[0.4, 0.2, 0.3, 1, 0, 0, 0], [0.4, 0.1, 0.3, 1, 0, 0, 0]])
UR5_J = "-j shoulder_lift_joint=-60,elbow_joint=60,wrist_2_joint=45"
PANDA_J = "-j panda_joint4=-90,panda_joint6=90"


# -- the command lines --------------------------------------------------------------------


def _language_cases() -> list[Case]:
    """compile, check, show and the top-level options."""
    return [
        case("--help"),
        case("--version"),
        case("nosuchcommand"),
        case("compile robots/paper_robot.lsp"),
        case("compile robots/scara.lsp -o -"),
        case("compile robots/six_axis.lsp -o build/six_axis.urdf"),
        case("compile robots/mobile_lift.lsp -o mobile.urdf"),
        case("compile robots/paper_robot.lsp --root arm3 -o -"),
        case("compile robots/paper_robot.lsp -o robots/paper_robot.lsp"),
        case("compile", robot_lsp=PAPER),
        case("compile"),
        case("compile missing.lsp"),
        case("compile bad.lsp -o bad.urdf", bad_lsp=BAD_SYNTAX),
        case("check robots/paper_table4.lsp"),
        case("check robots/paper_table2.lsp"),
        case("check robots/six_axis.lsp"),
        case("check robots/paper_robot.lsp --root nosuch"),
        case("check bad.lsp", bad_lsp=BAD_SYNTAX),
        case("check slot.lsp", slot_lsp=UNKNOWN_SLOT),
        case("check frame.lsp", frame_lsp=UNKNOWN_FRAME),
        case("check", a_lsp=PAPER, b_lsp=PAPER),
        case("show robots/paper_robot.lsp arm4"),
        case("show robots/paper_robot.lsp arm4 draw model_point --format json"),
        case("show arm4 draw", robot_lsp=PAPER),
        case("show robots/paper_robot.lsp nosuch"),
        case("show robots/paper_robot.lsp arm4 nosuchslot"),
    ]


def _kinematics_cases() -> list[Case]:
    """fk, joints, robots, dyn."""
    return [
        case("fk robots/paper_robot.lsp --joint arm1=45"),
        case("fk ur5_robot -j shoulder_pan_joint=30,elbow_joint=-60 --frame tool0 -o pose.json"),
        case("fk panda --jacobian panda_hand --frame panda_hand"),
        case("fk ur5_robot --frame tool0 --format json"),
        case("fk robots/paper_robot.lsp --rad -j arm1=0.5 -o pose.csv"),
        case("fk -j arm1=45 --format csv", robot_lsp=PAPER),
        case("fk robots/scara.lsp --batch q.csv -o poses.csv", q_csv=SCARA_Q),
        case("fk robots/scara.lsp --batch q.csv -o poses.csv", q_csv=SCARA_Q_BAD),
        case("fk ur5_robot --batch q.npy --frame tool0 -o poses.npy", q_npy=UR5_Q),
        case("fk ur5_robot --batch q.npy --deg --frame tool0 -o -", q_npy=UR5_Q_DEG),
        case("fk ur5_robot --batch q.npy", q_npy=UR5_Q),
        case("fk robots/paper_robot.lsp -j arm1=1000"),
        case("fk robots/paper_robot.lsp -j nosuch=1"),
        case("joints tiago_no_hand"),
        case("joints base.urdf", base_urdf=BASE_URDF),
        case("joints robots/scara.lsp --format json"),
        case("joints ur5_robot --rad"),
        case("robots"),
        case("robots --format json"),
        case("dyn robots/scara.lsp -j arm1=30,quill=0.1"),
        case("dyn ur5_robot -j shoulder_lift_joint=-90 --format json"),
        case("dyn robots/paper_robot.lsp -j arm2=90"),
        case("dyn robots/scara.lsp --root nosuch"),
    ]


def _ik_cases() -> list[Case]:
    return [
        case('ik ur5_robot --frame tool0 --target "0.4 0.2 0.3" --rpy "180 0 90"'),
        case('ik robots/scara.lsp --frame quill --target "0.3 0.2 0.4"'),
        case('ik panda --frame panda_hand --target "0.5 0 0.4" --quat "1 0 0 0" --format json'),
        case(
            'ik robots/six_axis.lsp --frame tcp --target "0.5 0.2 0.5" --rpy "0 90 0" -j turret=30'
        ),
        case('ik ur5_robot --frame tool0 --target "0.4 0.2 0.3" --format csv --seed 3 --rad'),
        case("ik ur5_robot --frame tool0 --batch targets.csv -o q.csv", targets_csv=TARGETS),
        case("ik ur5_robot --frame tool0 --batch poses.npy -o q.npy", poses_npy=POSES),
        case("ik ur5_robot --frame tool0 --batch far.csv -o - --strict", far_csv=TARGETS_FAR),
        case('ik ur5_robot --frame tool0 --target "3 0 0" --rpy "180 0 90"'),
        case('ik robots/scara.lsp --frame tool --target "0.3 0.2 0.15" --rpy "10 20 30"'),
        case('ik robots/scara.lsp --frame tool --target "0.3 0.2 0.15" --rpy "0 0 30"'),
        case('ik ur5_robot --frame nosuch --target "0.4 0 0.3"'),
        case('ik ur5_robot --frame tool0 --target "0.4 0.2"'),
        case('ik ur5_robot --frame tool0 --target "0.4 0.2 0.3" --rpy "0 0 0" --quat "0 0 0 1"'),
    ]


def _path_cases() -> list[Case]:
    return [
        case(
            f'path ur5_robot --frame tool0 {UR5_J} --via "0.5 0.3 0.3" --via "0.5 -0.2 0.3"'
            " -o path.csv"
        ),
        case(f'path ur5_robot --frame tool0 {UR5_J} --via "0.4 0.2 0.4 180 0 90" --check'),
        case(
            'path robots/scara.lsp --frame quill -j arm2=60 --via-joints "arm1=90"'
            ' --via "0.2 0.3 0.45" -o path.glb'
        ),
        case('path ur5_robot --frame tool0 --via "0.4 0 0.5" --speed 0.5 --render path.png'),
        case('path ur5_robot --frame tool0 --via "0.4 0 0.5" -o path.npy -o path.glb -o -'),
        case("path arm.urdf --frame link2 --via-joints j2=180 --check", arm_urdf=ARM_URDF),
        case("path arm.urdf --frame link2 --via-joints j2=180 -o -", arm_urdf=ARM_URDF),
        case(
            f'path panda --frame panda_hand {PANDA_J} --via "0.5 0.1 0.02" --world table.lsp'
            " --check",
            table_lsp=TABLE,
        ),
        case(
            f'path panda --frame panda_hand {PANDA_J} --via "0.5 0.1 0.3" --world table.lsp'
            " -o path.glb",
            table_lsp=TABLE,
        ),
        case(
            'path ur5_robot --frame tool0 --via "0.4 0 0.5" --world table.lsp --world table.lsp',
            table_lsp=TABLE,
        ),
        case('path ur5_robot --frame tool0 --via "0.4 0 0.4 90"'),
        case('path ur5_robot --frame tool0 --via "3 0 0.5"'),
    ]


def _workspace_cases() -> list[Case]:
    one = "--workers 1"
    return [
        case(f"workspace robots/scara.lsp --frame tcp --samples 4000 --voxel 0.02 {one}"),
        case(
            f"workspace robots/scara.lsp --frame quill --samples 2000 --seed 7 --format json {one}"
        ),
        case(f"workspace ur5_robot --frame tool0 --samples 3000 {one} -o ws.ply"),
        case(f"workspace ur5_robot --frame tool0 --samples 2000 --seed 1 {one} -o ws.csv"),
        case(f"workspace robots/six_axis.lsp --frame tcp --samples 2000 {one} -o ws.npy"),
        case(
            "workspace panda --frame panda_hand --joints panda_joint1,panda_joint2,panda_joint4"
            f" -j panda_joint6=90 --samples 2000 {one}"
        ),
        case(f"workspace robots/scara.lsp --frame quill --samples 2000 --dexterous 0.01 {one}"),
        case(f"workspace robots/scara.lsp --frame quill --samples 2000 --render ws.png {one}"),
        case("workspace robots/scara.lsp --frame tcp --samples 4000 --workers 2"),
        case("workspace robots/scara.lsp --frame quill --samples abc"),
        case("workspace robots/scara.lsp --frame quill --samples 1e16"),
        case(f"workspace robots/scara.lsp --frame quill --samples 1000 {one} -o ws.txt"),
    ]


def _drawing_cases() -> list[Case]:
    """export, render, import, demo."""
    return [
        case("export robots/paper_robot.lsp -j arm1=45 -o pose.glb"),
        case("export robots/paper_robot.lsp"),
        case("export robots/scara.lsp -o scara.stl"),
        case("export robots/six_axis.lsp -o six.obj"),
        case("export robots/scara.lsp -o scara.ply --sections 12"),
        case("export robots/paper_robot.lsp --sweep arm1=0:90:3 --fps 15 -o sweep.glb"),
        case("export robots/paper_robot.lsp --sweep arm4=0:180:3 -o frames/pose_%03d.stl"),
        case("export robots/paper_robot.lsp --part arm3 -o arm3.gltf"),
        case("export ur5_robot -o ur5.glb"),
        case("export robots/paper_robot.lsp -o pose.xyz"),
        case("export robots/paper_robot.lsp --from nosuch -o x.glb"),
        case('render robots/paper_robot.lsp --pose "" --pose arm1=45 --sections 12 -o paper.png'),
        case("render robots/six_axis.lsp --from wrist1 --labels --sections 12 -o wrist.png"),
        case("render robots/paper_robot.lsp -o fig.svg"),
        case("import arm.urdf", arm_urdf=ARM_URDF),
        case("import ur5_robot --flat -o -"),
        case("import solo12"),
        case("import iris"),
        case("import base.urdf -o base.lsp", base_urdf=BASE_URDF),
        case("import nosuch_robot"),
        case("demo --out-dir out"),
    ]


def all_cases() -> list[Case]:
    return (
        _language_cases()
        + _kinematics_cases()
        + _ik_cases()
        + _path_cases()
        + _workspace_cases()
        + _drawing_cases()
    )


# -- the two sides ------------------------------------------------------------------------

SITECUSTOMIZE = '''"""Generated by bench/differential.py: robosim's packages from {root!r}."""
import os
import sys
from importlib.machinery import ModuleSpec
from importlib.util import spec_from_file_location

MAPPING = {mapping!r}


class _Mapped:
    @classmethod
    def find_spec(cls, fullname, path=None, target=None):
        folder = MAPPING.get(fullname)
        if folder is None:
            return None
        init = os.path.join(folder, "__init__.py")
        if os.path.isfile(init):
            return spec_from_file_location(fullname, init, submodule_search_locations=[folder])
        spec = ModuleSpec(fullname, None, is_package=True)
        spec.submodule_search_locations = [folder]
        return spec


sys.meta_path.insert(0, _Mapped)
'''


@dataclass
class Side:
    """Where one side's code is and how its commands are run."""

    label: str
    code: Path
    runs: Path
    env: dict[str, str]

    def folder(self, index: int) -> Path:
        return self.runs / f"{index:03d}"


def package_dirs(code: Path) -> dict[str, str]:
    """pyproject.toml's [tool.setuptools.package-dir] of `code`, as absolute folders."""
    project = code / "pyproject.toml"
    if not project.is_file():
        return {}
    table = tomllib.loads(project.read_text(encoding="utf-8"))
    dirs = table.get("tool", {}).get("setuptools", {}).get("package-dir", {})
    return {name: str(code / folder) for name, folder in dirs.items() if name}


def make_side(label: str, code: Path, base: Path) -> Side:
    shim = base / f"shim-{label}"
    shim.mkdir()
    text = SITECUSTOMIZE.format(root=str(code), mapping=package_dirs(code))
    (shim / "sitecustomize.py").write_text(text, encoding="utf-8")
    env = dict(os.environ)
    for name in ("ROBOSIM_DEBUG", "ROS_PACKAGE_PATH", "PYTHONSTARTUP", "PYTHONINSPECT"):
        env.pop(name, None)
    env.update(LC_ALL="C.UTF-8", PYTHONHASHSEED="0", PYTHONPATH=f"{shim}{os.pathsep}{code}")
    runs = base / label
    runs.mkdir()
    return Side(label, code, runs, env)


WHERE = (
    "import importlib, sys\n"
    "for name in sys.argv[1:]:\n"
    "    print(name, importlib.import_module(name).__file__)\n"
)


def check_side(side: Side) -> None:
    """Exit when robosim_cli or a mapped package of `side` is imported from elsewhere."""
    names = ["robosim_cli", "robosim_cli.cli", *package_dirs(side.code)]
    proc = subprocess.run(
        [sys.executable, "-c", WHERE, *names],
        cwd=side.runs,
        env=side.env,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        check=False,
    )
    wrong = [
        line
        for line in proc.stdout.splitlines()
        if not line.split(" ", 1)[1].startswith(str(side.code))
    ]
    if proc.returncode != 0 or wrong or not proc.stdout:
        sys.exit(f"{side.label} side imports the wrong code:\n{proc.stdout}{proc.stderr}{wrong}")
    print(f"{side.label}: code from {side.code}")


# -- running and comparing ------------------------------------------------------------------


@dataclass
class Outcome:
    exit: str
    stdout: bytes
    stderr: bytes
    files: dict[str, bytes]
    seconds: float


def tracked_robots() -> list[str]:
    out = subprocess.run(
        ["git", "ls-files", "-z", "--", "robots"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout
    return [p for p in out.decode().split("\0") if p and (ROOT / p).is_file()]


def prepare(folder: Path, item: Case, robots: list[str]) -> None:
    folder.mkdir()
    for rel in robots:
        dest = folder / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(ROOT / rel, dest)
    for name, data in item.files.items():
        (folder / name).write_bytes(data)


def normaliser(side: Side, folder: Path) -> list[tuple[bytes, bytes]]:
    """Longest first: the run's folder and the code root, as given and resolved."""
    pairs = {}
    for path, mark in ((folder, b"<DIR>"), (side.code, b"<CODE>")):
        for variant in {str(path), str(path.resolve())}:
            pairs[os.fsencode(variant)] = mark
    return sorted(pairs.items(), key=lambda kv: -len(kv[0]))


def normalise(data: bytes, pairs: list[tuple[bytes, bytes]]) -> bytes:
    for old, new in pairs:
        data = data.replace(old, new)
    return data


def untime(text: bytes) -> bytes:
    """The one clock reading a command prints: workspace's `N samples in T s (R samples/s)`."""
    for pattern, mark in TIMINGS:
        text = pattern.sub(mark, text)
    return text


def snapshot(folder: Path, pairs: list[tuple[bytes, bytes]]) -> dict[str, bytes]:
    """Every entry below `folder`: a file's normalised bytes, a folder or a link marked."""
    found: dict[str, bytes] = {}
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder).as_posix()
        if "__pycache__" in path.relative_to(folder).parts:
            continue
        if path.is_symlink():
            found[rel] = b"<symlink to " + normalise(os.fsencode(os.readlink(path)), pairs) + b">"
        elif path.is_dir():
            found[rel + "/"] = b"<folder>"
        else:
            found[rel] = normalise(path.read_bytes(), pairs)
    return found


def run_case(side: Side, index: int, item: Case, robots: list[str]) -> Outcome:
    folder = side.folder(index)
    prepare(folder, item, robots)
    pairs = normaliser(side, folder)
    cmd = [sys.executable, "-m", "robosim_cli.cli", *item.args]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(
            cmd,
            cwd=folder,
            env=side.env,
            stdin=subprocess.DEVNULL,
            capture_output=True,
            timeout=TIMEOUT_S,
            check=False,
        )
        status, out, err = str(proc.returncode), proc.stdout, proc.stderr
    except subprocess.TimeoutExpired as exc:
        status, out, err = f"timeout after {TIMEOUT_S} s", exc.stdout or b"", exc.stderr or b""
    out, err = untime(normalise(out, pairs)), untime(normalise(err, pairs))
    return Outcome(status, out, err, snapshot(folder, pairs), time.perf_counter() - t0)


def differences(old: Outcome, new: Outcome) -> list[tuple[str, bytes, bytes]]:
    """(what, old bytes, new bytes) for each part that differs."""
    found = []
    if old.exit != new.exit:
        found.append(("exit", old.exit.encode(), new.exit.encode()))
    for what in ("stdout", "stderr"):
        if getattr(old, what) != getattr(new, what):
            found.append((what, getattr(old, what), getattr(new, what)))
    for name in sorted(set(old.files) | set(new.files)):
        a, b = old.files.get(name), new.files.get(name)
        if a is None or b is None:
            found.append((f"file {name} (only {'new' if a is None else 'old'})", b"", b""))
        elif a != b:
            found.append((f"file {name}", a, b))
    return found


def show_diff(what: str, a: bytes, b: bytes) -> Iterator[str]:
    """A unified diff of text, or the sizes and first differing byte of binary data."""
    if a == b:  # a file on one side only: its name says it all
        return
    try:
        ta, tb = a.decode("utf-8"), b.decode("utf-8")
    except UnicodeDecodeError:
        at = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        yield f"    {what}: binary, {len(a)} vs {len(b)} bytes, first difference at byte {at}"
        return
    lines = list(
        difflib.unified_diff(
            ta.splitlines(), tb.splitlines(), f"old {what}", f"new {what}", n=1, lineterm=""
        )
    )
    for line in lines[:DIFF_LINES]:
        yield "    " + line
    if len(lines) > DIFF_LINES:
        yield f"    ... {len(lines) - DIFF_LINES} more diff lines"


# -- the run ----------------------------------------------------------------------------------


def add_worktree(rev: str, dest: Path) -> None:
    for attempt in range(10):
        proc = subprocess.run(
            ["git", "worktree", "add", "--detach", str(dest), rev],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=False,
        )
        if proc.returncode == 0:
            return
        if "index.lock" not in proc.stderr or attempt == 9:
            sys.exit(f"git worktree add failed:\n{proc.stderr}")
        time.sleep(2)


def remove_worktree(dest: Path) -> None:
    subprocess.run(
        ["git", "worktree", "remove", "--force", str(dest)],
        cwd=ROOT,
        capture_output=True,
        check=False,
    )
    if dest.exists():
        shutil.rmtree(dest, ignore_errors=True)
    subprocess.run(["git", "worktree", "prune"], cwd=ROOT, capture_output=True, check=False)


def report(index: int, item: Case, old: Outcome, new: Outcome) -> bool:
    """Print the case's line (and diffs); True when the two sides are the same."""
    found = differences(old, new)
    if not found:
        print(f"[{index:03d}] same       {item.text}", flush=True)
        return True
    print(f"[{index:03d}] DIFFERENT: {', '.join(w for w, _, _ in found)}    {item.text}")
    for what, a, b in found:
        for line in show_diff(what, a, b):
            print(line)
    sys.stdout.flush()
    return False


def run_all(sides: tuple[Side, Side], items: list[Case], jobs: int) -> int:
    robots = tracked_robots()
    same = 0
    took: list[tuple[float, str]] = []
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures: list[tuple[Future[Outcome], Future[Outcome]]] = [
            (
                pool.submit(run_case, sides[0], i, item, robots),
                pool.submit(run_case, sides[1], i, item, robots),
            )
            for i, item in enumerate(items)
        ]
        for i, (item, (old, new)) in enumerate(zip(items, futures)):
            same += report(i, item, old.result(), new.result())
            took.append((old.result().seconds + new.result().seconds, item.text))
    slow = ", ".join(f"{t:.1f} s {text}" for t, text in sorted(took, reverse=True)[:3])
    print(f"slowest (both sides): {slow}")
    print(f"{len(items)} commands, {same} same")
    return 0 if same == len(items) else 1


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--old", default=DEFAULT_OLD, help=f"old revision (default {DEFAULT_OLD})")
    ap.add_argument(
        "--new", default=None, help="new revision (default: the working tree, as it is)"
    )
    ap.add_argument("--jobs", type=int, default=2, help="commands at a time (default 2)")
    ap.add_argument("-k", dest="match", default="", help="only command lines containing TEXT")
    ap.add_argument("--keep", action="store_true", help="keep the run folders (printed)")
    ap.add_argument("--list", action="store_true", help="print the command lines and exit")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    items = [c for c in all_cases() if args.match in c.text]
    if args.list:
        for i, item in enumerate(items):
            print(f"[{i:03d}] {item.text}")
        return 0
    base = Path(tempfile.mkdtemp(prefix="robosim-diff-"))
    trees = [base / "code-old"] + ([base / "code-new"] if args.new else [])
    start = time.perf_counter()
    try:
        for tree, rev in zip(trees, (args.old, args.new)):
            add_worktree(rev, tree)
        sides = (
            make_side("old", trees[0], base),
            make_side("new", trees[-1] if args.new else ROOT, base),
        )
        for side in sides:
            check_side(side)
        new = args.new or f"the working tree {ROOT}"
        print(f"old: {args.old}; new: {new}; inputs: robots/ of {ROOT}", flush=True)
        status = run_all(sides, items, args.jobs)
    finally:
        for tree in trees:
            remove_worktree(tree)
        if args.keep:
            print(f"run folders kept in {base}")
        else:
            shutil.rmtree(base, ignore_errors=True)
    print(f"{time.perf_counter() - start:.0f} s")
    return status


if __name__ == "__main__":
    sys.exit(main())
