"""Every example of the README that runs a command is run here, and the output it
shows is compared with what the command prints, line by line.

How the README is read (README.md, and every .md under docs/, its subfolders too:
docs/commands/ holds a page per command):

- A fenced block whose lines start with `$ ` is a terminal session. Each `$ ` line
  (with its `\\` continuations) is a command; the lines after it, up to the next
  `$ ` line or the end of the block, are what it prints (trailing blank lines
  aside). A command that shows no lines is run, but its output is not compared.
- In a ```sh block every line is a command (a `\\` continues it) that shows no
  output. The lines that start with `robosim` are run; the others (`pip`, `npm`,
  `ssh`) are not robosim commands and are listed in NOT_RUN, with the reason.
  NOT_RUN also holds the one `robosim` command that cannot run here. The test
  `test_what_is_not_run_is_exactly_the_expected_set` fails when the README gains
  or loses a line that is not run, so no example slips through unseen.
- Other blocks (```lisp programs, diagnostics shown without a command) are not
  examples.

How an example runs:

- Each block is one terminal session in a fresh folder of its own, in which
  `robots/` is a copy of the repository's (so `robosim compile robots/x.lsp`
  writes beside the copy, never into the repository). Its commands run in the
  order of the README: an example that runs alone (`-k`) first runs the
  commands before it in its block, as a user would have.
- A command runs through `bash -o pipefail -c`, exactly as written (`&&`, `|` and
  `# comments` as a shell reads them), in a whole process of its own: `robosim`
  is the console script pip installed for this interpreter (its folder first on
  PATH), `python` this interpreter. Not click's CliRunner: what a user sees
  includes the interpreter's start, the console script and the streams.
  stderr goes into the same pipe as stdout, and PYTHONUNBUFFERED=1 makes every
  write reach it when it is made, so the lines come in the order a terminal
  shows them. Standard output is a pipe, not a terminal: no progress lines,
  as in the README. LC_ALL=C.UTF-8 (system messages in English), no
  ROBOSIM_DEBUG, no ROS_PACKAGE_PATH.
- Files: `$ cat NAME` with the file's text shown below it is how the README
  gives a file that no command makes (a program, a URDF, a CSV). When NAME does
  not exist yet, the harness writes that text to NAME, then runs `cat NAME`
  (which prints it back); a file that a command wrote is shown by `cat` and
  compared like any output. A file that is not text is made by a command in
  the README (`python -c ...`).
- Exit status: 1 when the shown output has `error:` in it, 2 when a line starts
  with click's `Error:` (a usage error), else 0.
- The comparison is exact, line for line, numbers in full. The one placeholder
  is `…` (U+2026, docs/index.md says so under "Reading the examples"): in a shown
  line it matches any text within that line (an absolute path that depends on
  where Python keeps its packages, a timing). Nothing else is loosened.
- `robosim view` serves until Ctrl+C. Its examples that should exit 0 run on a
  free port instead of the README's (`--port FREE` added or replacing the
  README's; the README's port in the shown output is read as FREE), so a view
  running on this machine cannot make them fail. The harness waits until the
  view has printed its `... (Ctrl+C to stop)` line and its page answers (at
  most VIEW_WAIT s), then sends SIGINT to its process group, as Ctrl+C in a
  terminal does, and expects exit 0.
  `--open` opens `$BROWSER`, which the harness sets to `true`: a browser that
  opens nothing, so no window opens and nothing waits for one.
- Every command has a ceiling of COMMAND_CEILING s, so a hang fails the test
  instead of the run; no test asserts on time.
"""

from __future__ import annotations

import http.client
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import sysconfig
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("**/*.md"))]
COMMAND_CEILING = 600.0  # s: a hang fails here, well before CI's cap
VIEW_WAIT = 300.0  # s: a ceiling; a loaded 2-core machine serves paper_robot in about 4 s
ANY = "…"

# Lines of sh blocks and `$` commands that are not run, and why. Exactly these.
NOT_RUN = {
    "python3 -m venv .venv && . .venv/bin/activate": (
        "makes and activates a virtual environment; the suite already runs in one"
    ),
    "pip install -e . && robosim demo": (
        "installs robosim into the environment this suite runs in; `robosim demo` "
        "itself runs from the overview block"
    ),
    "npm ci --prefix tests/js && python -m pip install -e '.[test]' && python -m pytest -q": (
        "the whole suite, this file included: .ci/run runs it, and "
        "tests/test_ci_command.py checks that it is the README's line"
    ),
    "ssh -L 8080:127.0.0.1:8080 HOST": "logs in to another machine",
    "robosim workspace ur5_robot --frame tool0 --samples 1e9 --scheduler tcp://10.0.0.5:8786": (
        "sends the work to a Dask cluster on another machine (10.0.0.5 is an example "
        "address); tests/test_workspace.py runs --scheduler on a local cluster"
    ),
}


@dataclass(frozen=True)
class Example:
    document: str  # README.md, docs/x.md
    line: int  # of the command, in the document
    section: str  # the heading above it
    block: int  # the line of the block's opening fence
    command: str  # as bash reads it (continuations joined)
    shown: tuple[str, ...] | None  # the output the README shows, None if none
    session: bool  # a `$` line (else a line of an sh block)

    @property
    def label(self) -> str:
        return f"{self.section}: {strip_comment(self.command)}"


# -- reading the documents ------------------------------------------------------------

FENCE = re.compile(r"^(\s*)```(\S*)\s*$")


def strip_comment(command: str) -> str:
    """The command without a trailing `# comment` (a # outside quotes, after a space)."""
    quote = None
    for i, c in enumerate(command):
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or command[i - 1].isspace()):
            return command[:i].rstrip()
    return command.rstrip()


def _blocks(path: Path):
    """(opening line, language, lines without the fence's indent, their line numbers,
    the heading above) for each fenced block of a Markdown file."""
    lines = path.read_text(encoding="utf-8").splitlines()
    heading, i = "", 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            if lines[i].startswith("## ") or lines[i].startswith("### "):
                heading = lines[i].lstrip("#").strip().replace("`", "")
            elif lines[i].startswith("# "):
                heading = "Overview"  # the document's title
            i += 1
            continue
        indent, lang, start = m.group(1), m.group(2), i + 1
        body, numbers = [], []
        i += 1
        while i < len(lines) and not FENCE.match(lines[i]):
            text = lines[i]
            body.append(text[len(indent) :] if text.startswith(indent) else text.lstrip())
            numbers.append(i + 1)
            i += 1
        i += 1
        yield start, lang, body, numbers, heading


def _joined(body: list[str], k: int) -> tuple[str, int]:
    """The command starting at body[k], `\\` continuations joined; the next index."""
    parts = [body[k]]
    while parts[-1].endswith("\\") and k + 1 < len(body):
        k += 1
        parts[-1] = parts[-1][:-1].rstrip()
        parts.append(body[k].strip())
    return " ".join(parts), k + 1


def _session(body, numbers) -> list[tuple[int, str, tuple[str, ...] | None]]:
    out = []
    k = 0
    while k < len(body):
        if not body[k].startswith("$ "):
            k += 1
            continue
        line = numbers[k]
        command, k = _joined(body, k)
        shown = []
        while k < len(body) and not body[k].startswith("$ "):
            shown.append(body[k])
            k += 1
        while shown and not shown[-1].strip():
            shown.pop()
        out.append((line, command[2:].strip(), tuple(shown) if shown else None))
    return out


def _script(body, numbers) -> list[tuple[int, str, None]]:
    out = []
    k = 0
    while k < len(body):
        if not body[k].strip():
            k += 1
            continue
        line = numbers[k]
        command, k = _joined(body, k)
        out.append((line, command.strip(), None))
    return out


def all_commands() -> list[Example]:
    """Every command line of the documents, run or not."""
    found = []
    for path in DOCUMENTS:
        name = str(path.relative_to(ROOT))
        for start, lang, body, numbers, heading in _blocks(path):
            session = any(b.startswith("$ ") for b in body)
            if session:
                commands = _session(body, numbers)
            elif lang in ("sh", "bash", "shell"):
                commands = _script(body, numbers)
            else:
                continue
            section = heading.split(":")[0].strip() or name
            for line, command, shown in commands:
                found.append(Example(name, line, section, start, command, shown, session))
    return found


def is_run(example: Example) -> bool:
    """A `$` command, or an sh line that starts with robosim, unless NOT_RUN has it."""
    if strip_comment(example.command) in NOT_RUN:
        return False
    return example.session or example.command.startswith("robosim ")


def examples() -> list[Example]:
    return [e for e in all_commands() if is_run(e)]


def _ids(found: list[Example]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for e in found:
        label = e.label if len(e.label) <= 110 else e.label[:107] + "..."
        seen[label] = seen.get(label, 0) + 1
        out.append(label if seen[label] == 1 else f"{label} #{seen[label]}")
    return out


EXAMPLES = examples()


# -- what an example should give ---------------------------------------------------------


def expected_exit(example: Example) -> int:
    shown = example.shown or ()
    if any(line.startswith("Error:") for line in shown):
        return 2
    if any("error:" in line for line in shown):
        return 1
    return 0


def line_matches(shown: str, printed: str) -> bool:
    if ANY not in shown:
        return shown == printed
    pattern = ".*".join(re.escape(part) for part in shown.split(ANY))
    return re.fullmatch(pattern, printed) is not None


def compare(shown: tuple[str, ...], printed: str) -> str | None:
    """None when the printed text is the shown one, else a readable difference."""
    lines = printed.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if len(lines) == len(shown) and all(map(line_matches, shown, lines)):
        return None
    width = max(len(shown), len(lines))
    rows = []
    for k in range(width):
        a = shown[k] if k < len(shown) else "<no line>"
        b = lines[k] if k < len(lines) else "<no line>"
        mark = "  " if k < min(len(shown), len(lines)) and line_matches(a, b) else "!!"
        rows.append(f"{mark} README : {a}\n{mark} printed: {b}")
    return "\n".join(rows)


# -- running ---------------------------------------------------------------------------------


def environment() -> dict[str, str]:
    """A user's shell: the folder where pip put this interpreter's `robosim` script
    and the interpreter's own folder (`python`) first on PATH."""
    env = {k: v for k, v in os.environ.items() if k not in ("ROBOSIM_DEBUG", "ROS_PACKAGE_PATH")}
    scripts = sysconfig.get_path("scripts")
    assert shutil.which("robosim", path=scripts), (
        f"no robosim script in {scripts}: pip install -e ."
    )
    folders = dict.fromkeys([scripts, str(Path(sys.executable).parent)])
    env["PATH"] = os.pathsep.join([*folders, env.get("PATH", "")])
    env["PYTHONUNBUFFERED"] = "1"
    env["LC_ALL"] = "C.UTF-8"
    env["BROWSER"] = "true"
    return env


def run_shell(command: str, cwd: Path) -> tuple[int, str]:
    proc = subprocess.run(
        ["bash", "-o", "pipefail", "-c", command],
        cwd=cwd,
        env=environment(),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        timeout=COMMAND_CEILING,
    )
    return proc.returncode, proc.stdout.decode("utf-8", "replace")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


VIEW = re.compile(r"\brobosim view\b")
PORT = re.compile(r"--port[ =](\d+)")
HOST = re.compile(r"--host[ =](\S+)")
READY = "(Ctrl+C to stop)"  # the end of the line `robosim view: NAME at URL (Ctrl+C to stop)`


def _answers(host: str, port: int) -> bool:
    try:
        conn = http.client.HTTPConnection(host, port, timeout=30)
        conn.request("GET", "/")
        ok = conn.getresponse().status == 200
        conn.close()
        return ok
    except OSError:
        return False


def _ready(log: Path, host: str, port: int) -> bool:
    """The view has said where it serves (it does so once its page is set up, after
    the server has started) and its page answers."""
    said = READY in log.read_text(encoding="utf-8", errors="replace")
    return said and _answers(host, port)


def run_view(command: str, cwd: Path, port: int) -> tuple[int, str]:
    """A `robosim view` command: served on `port`, stopped with Ctrl+C (SIGINT to its
    process group, as a terminal sends it) once its page answers."""
    command = PORT.sub(f"--port {port}", command)
    if f"--port {port}" not in command:
        command = VIEW.sub(f"robosim view --port {port}", command, count=1)
    m = HOST.search(strip_comment(command))
    host = m.group(1).strip("'\"") if m else "127.0.0.1"
    log = cwd / f".view-{port}.log"
    with log.open("wb") as out:
        proc = subprocess.Popen(
            ["bash", "-o", "pipefail", "-c", command],
            cwd=cwd,
            env=environment(),
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            deadline = time.monotonic() + VIEW_WAIT
            while proc.poll() is None and not _ready(log, host, port):
                if time.monotonic() > deadline:
                    raise AssertionError(f"the page did not answer within {VIEW_WAIT} s")
                time.sleep(0.2)
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
            code = proc.wait(timeout=VIEW_WAIT)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    return code, log.read_text(encoding="utf-8", errors="replace")


def readme_port(command: str) -> int:
    m = PORT.search(command)
    return int(m.group(1)) if m else 8080


def run_example(example: Example, cwd: Path) -> tuple[int, str, tuple[str, ...] | None]:
    """(exit status, what it printed, the output to compare it with)."""
    command, shown = example.command, example.shown
    m = re.fullmatch(r"cat (\S+)", command)
    if m and shown is not None and not (cwd / m.group(1)).exists():
        target = cwd / m.group(1)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text("\n".join(shown) + "\n", encoding="utf-8")
    if VIEW.search(command) and expected_exit(example) == 0:
        port = free_port()
        old = f":{readme_port(command)}"
        if shown is not None:
            shown = tuple(line.replace(old, f":{port}") for line in shown)
        code, printed = run_view(command, cwd, port)
        return code, printed, shown
    code, printed = run_shell(command, cwd)
    return code, printed, shown


class Sessions:
    """One fresh folder per block, and how many of its commands have run there."""

    def __init__(self, factory: pytest.TempPathFactory) -> None:
        self.factory = factory
        self.folders: dict[tuple[str, int], tuple[Path, list[Example]]] = {}

    def before(self, example: Example) -> Path:
        """The block's folder, with every command before `example` run in it."""
        key = (example.document, example.block)
        if key not in self.folders:
            folder = self.factory.mktemp(f"block{example.block}")
            shutil.copytree(
                ROOT / "robots",
                folder / "robots",
                ignore=shutil.ignore_patterns("*.urdf", "*_meshes", "__pycache__"),
            )
            self.folders[key] = (folder, [])
        folder, done = self.folders[key]
        block = [e for e in EXAMPLES if (e.document, e.block) == key]
        for earlier in block[: block.index(example)]:
            if earlier not in done:
                run_example(earlier, folder)
                done.append(earlier)
        done.append(example)
        return folder


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    return Sessions(tmp_path_factory)


@pytest.mark.parametrize("example", EXAMPLES, ids=_ids(EXAMPLES))
def test_readme_example(example: Example, sessions: Sessions):
    folder = sessions.before(example)
    code, printed, shown = run_example(example, folder)
    where = f"{example.document}:{example.line}: $ {example.command}"
    want = expected_exit(example)
    assert code == want, f"{where}\nexit {code}, expected {want}; it printed:\n{printed}"
    assert "Traceback (most recent call last)" not in printed, f"{where}\n{printed}"
    if shown is not None:
        difference = compare(shown, printed)
        assert difference is None, f"{where}\n{difference}"


def test_what_is_not_run_is_exactly_the_expected_set():
    not_run = {strip_comment(e.command) for e in all_commands() if not is_run(e)}
    assert not_run == set(NOT_RUN), (
        f"not run but not listed: {sorted(not_run - set(NOT_RUN))}; "
        f"listed but no longer in the README: {sorted(set(NOT_RUN) - not_run)}"
    )


def test_the_readme_examples_are_found():
    """The reader finds the README's sessions and sh blocks (a parser that found
    nothing would pass every example)."""
    labels = {e.label for e in EXAMPLES}
    # docs/commands/fk.md's first example, and one of the README's
    assert "Usage: robosim fk robots/paper_robot.lsp --joint arm1=45" in labels
    assert "The commands: robosim demo" in labels
    documents = {e.document for e in EXAMPLES}
    assert {"README.md", "docs/commands/fk.md", "docs/commands/ik.md"} <= documents
    assert len(EXAMPLES) >= 60
    assert sum(e.shown is not None for e in EXAMPLES) >= 15


def test_the_reader_and_the_comparison_on_a_document_of_their_own(tmp_path):
    """What the harness takes from a document, and what counts as the same output."""
    doc = tmp_path / "x.md"
    doc.write_text(
        "# t\n\n## Kinematics: `fk`\n\n"
        "  ```\n  $ robosim fk a.lsp \\\n      -j a=1   # a comment\n  link  x\n\n"
        "  $ cat b.csv\n  x,y\n  ```\n\n"
        '```sh\nrobosim dyn a.lsp   # "quoted # kept"\npip install x\n```\n\n'
        "```lisp\n(a (b 1))\n```\n",
        encoding="utf-8",
    )
    blocks = list(_blocks(doc))
    assert [(start, lang, heading) for start, lang, _, _, heading in blocks] == [
        (5, "", "Kinematics: fk"),
        (14, "sh", "Kinematics: fk"),
        (19, "lisp", "Kinematics: fk"),
    ]
    _, _, body, numbers, _ = blocks[0]
    assert _session(body, numbers) == [
        (6, "robosim fk a.lsp -j a=1   # a comment", ("link  x",)),
        (10, "cat b.csv", ("x,y",)),
    ]
    _, _, body, numbers, _ = blocks[1]
    assert [c for _, c, _ in _script(body, numbers)] == [
        'robosim dyn a.lsp   # "quoted # kept"',
        "pip install x",
    ]
    assert strip_comment('robosim dyn a.lsp   # "quoted # kept"') == "robosim dyn a.lsp"
    assert strip_comment('robosim ik --target "1 # 2"') == 'robosim ik --target "1 # 2"'
    # … matches any text within one line, and only there
    assert line_matches("wrote … in … s", "wrote a.glb in 0.42 s")
    assert not line_matches("wrote … in … s", "wrote a.glb in 0.42 ms")
    assert compare(("a …", "b"), "a x\nb\n\n") is None
    assert compare(("a …",), "a x\nb\n") is not None  # a line more is a difference
    assert compare(("a", "b"), "b\na\n") is not None  # and so is another order
    one = Example("x.md", 1, "s", 1, "robosim x", ("f.lsp:1:2: error: bad",), True)
    usage = Example("x.md", 1, "s", 1, "robosim x", ("Usage: robosim x", "Error: no"), True)
    quiet = Example("x.md", 1, "s", 1, "robosim x", None, False)
    assert [expected_exit(e) for e in (one, usage, quiet)] == [1, 2, 0]
